//! Human data to compare the model with.
//!
//! **The data of Buechner, Hölscher & Wiener (2009) are not public.** The
//! paper compares its model with their human learning curves (its Fig. 6
//! and 7), but those numbers were never published in a form we can reach,
//! so cognav ships none and invents none. Whoever has them (or any other
//! human data on the same environments) can supply them with
//! `cognav replicate --human FILE.csv`; the report then draws the human
//! curves beside the model's and gives the fit per environment and
//! strategy.
//!
//! # File format
//!
//! A CSV file (UTF-8, comma-separated, no quoting) with the header
//! `env,run,mean_pao` (columns in any order; other columns are ignored),
//! then one row per environment and run index:
//!
//! ```text
//! # comment lines start with '#'; blank lines are skipped
//! env,run,mean_pao
//! maze1-edge,1,<mean PAO of the first solution, in %>
//! maze1-edge,2,<mean PAO of the second solution, in %>
//! ```
//!
//! * `env`: one of [`maze::ENVIRONMENTS`] (`maze1-edge`, `maze1-center`,
//!   `maze2-edge`, `maze2-center`);
//! * `run`: the consecutive solution, 1-based;
//! * `mean_pao`: the mean percentage above optimum over the human subjects
//!   for that run, a finite number.
//!
//! Each (env, run) pair may appear once. Errors name `FILE:line:column`.
//!
//! # The fit
//!
//! [`compare`] pairs the human mean PAO with the model's mean PAO at the
//! run indices present in both and computes ACT-R's `correlation` and
//! `mean-deviation` (as in ACT-R's tutorial support functions): Pearson's
//! r of the two lists, 0 when either list has no variance (ACT-R then
//! divides by 1 instead of 0 and gets the covariance, which is 0), and the
//! root of the mean squared difference.

use std::path::Path;

use serde::Serialize;

use crate::measures::Summary;

/// Mean PAO per environment and run index, as people walked it.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct HumanData {
    /// (environment, [(run index, mean PAO)]): environments in the order
    /// they first appear in the file, points sorted by run index.
    pub curves: Vec<(String, Vec<(usize, f64)>)>,
}

impl HumanData {
    /// The human curve of an environment, if the data have one.
    pub fn curve(&self, env: &str) -> Option<&[(usize, f64)]> {
        self.curves
            .iter()
            .find(|(e, _)| e == env)
            .map(|(_, c)| c.as_slice())
    }
}

/// How well a model curve fits the human one.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct HumanFit {
    pub env: String,
    pub strategy: String,
    /// Number of run indices compared.
    pub n: usize,
    /// ACT-R's `correlation` (Pearson r; 0 when a variance is 0).
    pub correlation: f64,
    /// ACT-R's `mean-deviation` (root mean square deviation).
    pub mean_deviation: f64,
}

/// Why a human data file could not be read; prints as `FILE: …` or
/// `FILE:line:column: …`.
#[derive(Debug, thiserror::Error)]
pub enum HumanError {
    #[error("{path}: cannot read: {source}")]
    Io {
        path: String,
        source: std::io::Error,
    },
    #[error("{path}:{line}:{column}: {message}")]
    Parse {
        path: String,
        line: usize,
        column: usize,
        message: String,
    },
}

/// Read a human data file (format in the module docs).
pub fn load_human(path: &Path) -> Result<HumanData, HumanError> {
    let name = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|source| HumanError::Io {
        path: name.clone(),
        source,
    })?;
    match String::from_utf8(bytes) {
        Ok(text) => parse_human(&text, &name),
        Err(e) => {
            let valid = &e.as_bytes()[..e.utf8_error().valid_up_to()];
            let valid = String::from_utf8_lossy(valid);
            let line = valid.matches('\n').count() + 1;
            let column = valid.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
            Err(HumanError::Parse {
                path: name,
                line,
                column,
                message: "not UTF-8 text".into(),
            })
        }
    }
}

/// A comma-separated field of a line: its text (trimmed) and its 1-based
/// column.
fn fields(line: &str) -> Vec<(&str, usize)> {
    let mut out = Vec::new();
    let mut start = 0;
    for part in line.split(',') {
        let lead = part.len() - part.trim_start().len();
        let column = line[..start + lead].chars().count() + 1;
        out.push((part.trim(), column));
        start += part.len() + 1;
    }
    out
}

/// Parse the text of a human data file; `path` names it in errors.
pub fn parse_human(text: &str, path: &str) -> Result<HumanData, HumanError> {
    let err = |line: usize, column: usize, message: String| HumanError::Parse {
        path: path.to_string(),
        line,
        column,
        message,
    };
    let mut header: Option<(usize, usize, usize, usize)> = None; // env, run, pao, line
    let mut data = HumanData::default();
    // (env, run) → line of its first row.
    let mut seen: std::collections::BTreeMap<(String, usize), usize> = Default::default();
    let mut last_line = 0;
    for (i, raw) in text.lines().enumerate() {
        let lineno = i + 1;
        last_line = lineno;
        let line = raw.strip_suffix('\r').unwrap_or(raw);
        let line = line.strip_prefix('\u{feff}').unwrap_or(line);
        if line.trim().is_empty() || line.trim_start().starts_with('#') {
            continue;
        }
        let fs = fields(line);
        let Some((ie, ir, ip, _)) = header else {
            let find = |name: &str| fs.iter().position(|(f, _)| *f == name);
            let mut missing = Vec::new();
            for name in ["env", "run", "mean_pao"] {
                if find(name).is_none() {
                    missing.push(name);
                }
            }
            if !missing.is_empty() {
                return Err(err(
                    lineno,
                    1,
                    format!(
                        "the header must name the columns env,run,mean_pao; missing {}",
                        missing.join(", ")
                    ),
                ));
            }
            header = Some((
                find("env").unwrap_or(0),
                find("run").unwrap_or(0),
                find("mean_pao").unwrap_or(0),
                lineno,
            ));
            continue;
        };
        let end_column = line.chars().count() + 1;
        let get = |idx: usize, name: &str| {
            fs.get(idx).copied().ok_or_else(|| {
                err(
                    lineno,
                    end_column,
                    format!(
                        "missing column {name} (expected {} fields, found {})",
                        ie.max(ir).max(ip) + 1,
                        fs.len()
                    ),
                )
            })
        };
        let (env, env_col) = get(ie, "env")?;
        let (run, run_col) = get(ir, "run")?;
        let (pao, pao_col) = get(ip, "mean_pao")?;
        if !maze::ENVIRONMENTS.contains(&env) {
            return Err(err(
                lineno,
                env_col,
                format!(
                    "unknown environment {env:?} (known: {})",
                    maze::ENVIRONMENTS.join(", ")
                ),
            ));
        }
        let run: usize = match run.parse() {
            Ok(r) if r >= 1 => r,
            _ => {
                return Err(err(
                    lineno,
                    run_col,
                    format!("run must be a whole number from 1 on, not {run:?}"),
                ))
            }
        };
        let pao: f64 = match pao.parse::<f64>() {
            Ok(p) if p.is_finite() => p,
            _ => {
                return Err(err(
                    lineno,
                    pao_col,
                    format!("mean_pao must be a finite number, not {pao:?}"),
                ))
            }
        };
        if let Some(first) = seen.insert((env.to_string(), run), lineno) {
            return Err(err(
                lineno,
                env_col,
                format!("duplicate row for {env} run {run} (first on line {first})"),
            ));
        }
        match data.curves.iter_mut().find(|(e, _)| e == env) {
            Some((_, c)) => c.push((run, pao)),
            None => data.curves.push((env.to_string(), vec![(run, pao)])),
        }
    }
    if header.is_none() {
        return Err(err(
            last_line.max(1),
            1,
            "no header line env,run,mean_pao".into(),
        ));
    }
    if data.curves.is_empty() {
        return Err(err(last_line.max(1), 1, "no data rows".into()));
    }
    for (_, c) in &mut data.curves {
        c.sort_by_key(|&(run, _)| run);
    }
    Ok(data)
}

fn mean(xs: &[f64]) -> f64 {
    xs.iter().sum::<f64>() / xs.len().max(1) as f64
}

/// ACT-R's `correlation` of two lists of equal length: Pearson's r, 0 when
/// either list has no variance (or the lists are empty). Only the first
/// `min(len)` elements are used.
pub fn correlation(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    if n == 0 {
        return 0.0;
    }
    let (ma, mb) = (mean(a), mean(b));
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        let (dx, dy) = (x - ma, y - mb);
        sab += dx * dy;
        saa += dx * dx;
        sbb += dy * dy;
    }
    if saa <= 0.0 || sbb <= 0.0 {
        0.0
    } else {
        (sab / (saa * sbb).sqrt()).clamp(-1.0, 1.0)
    }
}

/// ACT-R's `mean-deviation` of two lists: the square root of the mean
/// squared difference (0 for empty lists). Only the first `min(len)`
/// elements are used.
pub fn mean_deviation(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    if n == 0 {
        return 0.0;
    }
    let ss: f64 = a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum();
    (ss / n as f64).sqrt()
}

/// The fit of each model curve to the human curve of its environment: for
/// each environment of the human data (in their order) and each strategy
/// the summary has for it (in the summary's order), over the run indices
/// present in both. Pairs with no common run index are left out.
pub fn compare(summary: &Summary, human: &HumanData) -> Vec<HumanFit> {
    let mut fits = Vec::new();
    for (env, points) in &human.curves {
        for curve in summary.curves.iter().filter(|c| &c.env == env) {
            let (mut model, mut people) = (Vec::new(), Vec::new());
            for &(run, pao) in points {
                if let Some(p) = curve
                    .points
                    .iter()
                    .find(|p| p.run == run && p.n > 0 && p.mean_pao.is_finite())
                {
                    model.push(p.mean_pao);
                    people.push(pao);
                }
            }
            if model.is_empty() {
                continue;
            }
            fits.push(HumanFit {
                env: env.clone(),
                strategy: curve.strategy.clone(),
                n: model.len(),
                correlation: correlation(&model, &people),
                mean_deviation: mean_deviation(&model, &people),
            });
        }
    }
    fits
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::measures::{Curve, CurvePoint};

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-12
    }

    #[test]
    fn correlation_and_mean_deviation_worked_by_hand() {
        // Proportional: r = 1; differences 1, 2, 3 → √(14/3).
        assert!(close(correlation(&[1., 2., 3.], &[2., 4., 6.]), 1.0));
        assert!(close(
            mean_deviation(&[1., 2., 3.], &[2., 4., 6.]),
            (14.0f64 / 3.0).sqrt()
        ));
        // Reversed: r = −1; differences 2, 0, 2 → √(8/3).
        assert!(close(correlation(&[1., 2., 3.], &[3., 2., 1.]), -1.0));
        assert!(close(
            mean_deviation(&[1., 2., 3.], &[3., 2., 1.]),
            (8.0f64 / 3.0).sqrt()
        ));
        // Deviations (−1.5, −.5, .5, 1.5) and (−1.5, .5, −.5, 1.5):
        // Σdxdy = 4, Σdx² = Σdy² = 5 → r = 0.8; differences 0, 1, 1, 0 → √.5.
        assert!(close(
            correlation(&[1., 2., 3., 4.], &[1., 3., 2., 4.]),
            0.8
        ));
        assert!(close(
            mean_deviation(&[1., 2., 3., 4.], &[1., 3., 2., 4.]),
            0.5f64.sqrt()
        ));
        // No variance in one list: 0, as ACT-R gives.
        assert_eq!(correlation(&[1., 2., 3.], &[5., 5., 5.]), 0.0);
        assert!(close(
            mean_deviation(&[1., 2., 3.], &[5., 5., 5.]),
            ((16.0 + 9.0 + 4.0) / 3.0f64).sqrt()
        ));
        assert_eq!(correlation(&[], &[]), 0.0);
        assert_eq!(mean_deviation(&[], &[]), 0.0);
        // Identical lists.
        assert!(close(correlation(&[10., 40., 20.], &[10., 40., 20.]), 1.0));
        assert_eq!(mean_deviation(&[10., 40., 20.], &[10., 40., 20.]), 0.0);
    }

    // A test fixture, made up: not human data.
    const FIXTURE: &str = "# test fixture, made-up numbers\n\
        env,run,mean_pao\n\
        \n\
        maze1-edge,2,40\n\
        maze1-edge,1,100\n\
        maze2-center, 1 , 55.5\r\n";

    #[test]
    fn parses_the_documented_format() {
        let h = parse_human(FIXTURE, "h.csv").unwrap();
        assert_eq!(
            h.curves,
            vec![
                ("maze1-edge".to_string(), vec![(1, 100.0), (2, 40.0)]),
                ("maze2-center".to_string(), vec![(1, 55.5)]),
            ]
        );
        assert_eq!(h.curve("maze2-center"), Some(&[(1, 55.5)][..]));
        assert_eq!(h.curve("maze1-center"), None);
        // Columns in another order, an extra column.
        let h2 = parse_human("mean_pao,note,run,env\n7,x,3,maze1-center\n", "h").unwrap();
        assert_eq!(
            h2.curves,
            vec![("maze1-center".to_string(), vec![(3, 7.0)])]
        );
    }

    fn parse_err(text: &str) -> String {
        parse_human(text, "h.csv").unwrap_err().to_string()
    }

    #[test]
    fn errors_name_file_line_column() {
        assert_eq!(
            parse_err("env,run,mean_pao\nmaze1-edge,1,abc\n"),
            "h.csv:2:14: mean_pao must be a finite number, not \"abc\""
        );
        assert_eq!(
            parse_err("env,run,mean_pao\nmaze1-edge,1,inf\n"),
            "h.csv:2:14: mean_pao must be a finite number, not \"inf\""
        );
        assert_eq!(
            parse_err("# c\nenv,run,mean_pao\nmaze1-edge,0,5\n"),
            "h.csv:3:12: run must be a whole number from 1 on, not \"0\""
        );
        assert_eq!(
            parse_err("env,run,mean_pao\nmaze1-edge,x1,5\n"),
            "h.csv:2:12: run must be a whole number from 1 on, not \"x1\""
        );
        assert_eq!(
            parse_err("env,run,mean_pao\nmaze3-edge,1,5\n"),
            "h.csv:2:1: unknown environment \"maze3-edge\" (known: maze1-edge, maze1-center, maze2-edge, maze2-center)"
        );
        assert_eq!(
            parse_err("env,run\nmaze1-edge,1\n"),
            "h.csv:1:1: the header must name the columns env,run,mean_pao; missing mean_pao"
        );
        assert_eq!(
            parse_err("env,run,mean_pao\nmaze1-edge,1\n"),
            "h.csv:2:13: missing column mean_pao (expected 3 fields, found 2)"
        );
        assert_eq!(
            parse_err("env,run,mean_pao\nmaze1-edge,1,5\n#\nmaze1-edge,1,6\n"),
            "h.csv:4:1: duplicate row for maze1-edge run 1 (first on line 2)"
        );
        assert_eq!(
            parse_err("# only a comment\n"),
            "h.csv:1:1: no header line env,run,mean_pao"
        );
        assert_eq!(parse_err(""), "h.csv:1:1: no header line env,run,mean_pao");
        assert_eq!(parse_err("env,run,mean_pao\n"), "h.csv:1:1: no data rows");
    }

    #[test]
    fn load_names_the_file() {
        let e = load_human(Path::new("/nonexistent/h.csv")).unwrap_err();
        assert!(e.to_string().starts_with("/nonexistent/h.csv: cannot read"));
        let dir = std::env::temp_dir().join(format!("cognav-human-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("h.csv");
        std::fs::write(&p, FIXTURE).unwrap();
        assert_eq!(load_human(&p).unwrap(), parse_human(FIXTURE, "x").unwrap());
        std::fs::write(&p, b"env,run,mean_pao\nmaze1-edge,1,\xff\n").unwrap();
        let e = load_human(&p).unwrap_err().to_string();
        assert!(e.ends_with(":2:14: not UTF-8 text"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    fn point(run: usize, n: usize, mean_pao: f64) -> CurvePoint {
        CurvePoint {
            run,
            n,
            mean_pao,
            sd_pao: 0.0,
            median_pao: mean_pao,
            q1_pao: mean_pao,
            q3_pao: mean_pao,
        }
    }

    #[test]
    fn compare_pairs_common_run_indices() {
        let summary = Summary {
            subjects: 0,
            groups: vec![],
            curves: vec![
                Curve {
                    env: "maze1-edge".into(),
                    strategy: "gaussian".into(),
                    points: vec![point(1, 3, 1.0), point(2, 3, 2.0), point(3, 1, 3.0)],
                },
                Curve {
                    env: "maze1-edge".into(),
                    strategy: "random".into(),
                    points: vec![point(1, 3, 5.0)],
                },
                Curve {
                    env: "maze2-edge".into(),
                    strategy: "gaussian".into(),
                    points: vec![point(1, 3, 5.0)],
                },
            ],
            heat: vec![],
            claims: vec![],
            perimeter: vec![],
            sensitivity: vec![],
            time_s: 4000.0,
        };
        // Test fixture, made up: human runs 1, 3, 4 (4 not in the model).
        let human = HumanData {
            curves: vec![("maze1-edge".into(), vec![(1, 2.0), (3, 6.0), (4, 100.0)])],
        };
        let fits = compare(&summary, &human);
        assert_eq!(fits.len(), 2);
        assert_eq!(fits[0].strategy, "gaussian");
        assert_eq!(fits[0].n, 2);
        // Model (1, 3) vs human (2, 6): r = 1, differences 1, 3 → √5.
        assert!(close(fits[0].correlation, 1.0));
        assert!(close(fits[0].mean_deviation, 5.0f64.sqrt()));
        // One common index: no variance, r = 0; difference 3.
        assert_eq!(fits[1].strategy, "random");
        assert_eq!((fits[1].n, fits[1].correlation), (1, 0.0));
        assert!(close(fits[1].mean_deviation, 3.0));
    }
}
