use super::svg::*;
use super::*;
use crate::human::{compare, parse_human};
use crate::measures::summarize;
use crate::record::RunRow;
use crate::runner::MissingGroup;
use crate::store::{Session, Source};
use maze::Maze;

/// A synthetic subject (a test fixture, not a simulation result).
fn subject(env: &str, strategy: &str, i: usize, walked: &[f64]) -> SubjectRecord {
    let m = maze::environment(env).unwrap();
    let shortest = m.shortest_cm().unwrap();
    let mut t = 0.0;
    let runs = walked
        .iter()
        .enumerate()
        .map(|(k, &w)| {
            let start = t;
            t += w / 10.0;
            RunRow {
                run: k + 1,
                start_s: start,
                goal_s: t,
                walked_cm: w,
                shortest_cm: shortest,
                pao: maze::pao(w, shortest),
            }
        })
        .collect();
    let mut visits = vec![0u32; m.width() * m.height()];
    for (k, v) in visits.iter_mut().enumerate() {
        *v = ((k + i) % 5) as u32;
    }
    SubjectRecord {
        env: env.into(),
        strategy: strategy.into(),
        subject: i,
        seed: 1000 + i as u64,
        runs,
        decisions: 10 + i,
        perimeter_decisions: 4 + i,
        explore_decisions: 3,
        exploit_decisions: 2 + i,
        explore_choice_decisions: 3,
        explore_perimeter_decisions: i.min(3),
        first_run_perimeter: Some(i.is_multiple_of(2)),
        visits,
        width: m.width(),
        height: m.height(),
        firings: 99,
    }
}

fn fixture() -> (Vec<SubjectRecord>, Summary, Vec<(String, Maze)>) {
    let s = maze::environment("maze1-edge")
        .unwrap()
        .shortest_cm()
        .unwrap();
    let mut records = vec![];
    // Given out of order on purpose.
    for i in (0..3).rev() {
        let f = 1.0 + i as f64 * 0.1;
        records.push(subject(
            "maze1-edge",
            "gaussian",
            i,
            &[3.0 * s * f, 2.0 * s, 1.5 * s, 1.5 * s, 1.5 * s],
        ));
        records.push(subject(
            "maze1-edge",
            "random",
            i,
            &[4.0 * s * f, 3.0 * s * f],
        ));
        records.push(subject(
            "maze2-center",
            "gaussian",
            i,
            &[2000.0, 1000.0 + 50.0 * i as f64],
        ));
    }
    records.push(subject("maze2-center", "deterministic", 0, &[]));
    let summary = summarize(&records, 4000.0);
    let mazes = ["maze1-edge", "maze2-center"]
        .iter()
        .map(|n| (n.to_string(), maze::environment(n).unwrap()))
        .collect();
    (records, summary, mazes)
}

fn meta(base_seed: u64) -> ReportMeta {
    ReportMeta {
        program: "0.1.0".into(),
        base_seed,
        time_s: 4000.0,
        subjects_per_group: 3,
        expected_subjects: 48,
        missing: vec![MissingGroup {
            env: "maze2-center".into(),
            strategy: "deterministic".into(),
            expected: 3,
            present: 1,
        }],
        sources: vec![Source {
            dir: "shards/0".into(),
            shard: Some((0, 2)),
            subjects: 10,
            sessions: vec![Session {
                subjects_run: 10,
                subjects_found: 0,
                wall_s: 2.5,
                threads: 2,
            }],
        }],
    }
}

fn tmp(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("cognav-report-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn runs_csv_has_the_documented_columns_sorted() {
    let (records, _, _) = fixture();
    let csv = runs_csv(&records);
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some(RUNS_HEADER));
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    let total: usize = records.iter().map(|r| r.runs.len()).sum();
    assert_eq!(rows.len(), total);
    assert!(rows.iter().all(|r| r.len() == 10));
    // Parse back and compare with the records.
    for r in &rows {
        let subject: usize = r[2].parse().unwrap();
        let rec = records
            .iter()
            .find(|x| x.env == r[0] && x.strategy == r[1] && x.subject == subject)
            .unwrap();
        assert_eq!(r[3].parse::<u64>().unwrap(), rec.seed);
        let run: usize = r[4].parse().unwrap();
        let row = &rec.runs[run - 1];
        let nums: Vec<f64> = r[5..].iter().map(|x| x.parse().unwrap()).collect();
        assert_eq!(
            nums,
            vec![
                row.start_s,
                row.goal_s,
                row.walked_cm,
                row.shortest_cm,
                row.pao
            ]
        );
    }
    let keys: Vec<(String, String, usize, usize)> = rows
        .iter()
        .map(|r| {
            (
                r[0].into(),
                r[1].into(),
                r[2].parse().unwrap(),
                r[4].parse().unwrap(),
            )
        })
        .collect();
    let mut sorted = keys.clone();
    sorted.sort();
    assert_eq!(keys, sorted);
    assert_eq!(keys[0], ("maze1-edge".into(), "gaussian".into(), 0, 1));
}

#[test]
fn summary_json_parses_back() {
    let (_, summary, _) = fixture();
    let meta = meta(7);
    let text = summary_json(&summary, None, &meta).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(v["meta"]["base_seed"], 7);
    assert_eq!(v["meta"]["time_s"], 4000.0);
    assert_eq!(v["meta"]["subjects_per_group"], 3);
    assert_eq!(v["meta"]["sources"][0]["sessions"][0]["wall_s"], 2.5);
    assert_eq!(v["meta"]["missing"][0]["present"], 1);
    assert_eq!(v["summary"]["claims"][0]["verdict"], "not-comparable");
    assert_eq!(v["summary"]["subjects"], summary.subjects);
    assert_eq!(
        v["summary"]["groups"].as_array().unwrap().len(),
        summary.groups.len()
    );
    assert_eq!(
        v["summary"]["claims"][0]["paper"],
        summary.claims[0].paper.as_str()
    );
    assert!(v["human"].is_null());
    // With human data (a made-up test fixture).
    let h = parse_human("env,run,mean_pao\nmaze1-edge,1,150\nmaze1-edge,2,90\n", "t").unwrap();
    let fits = compare(&summary, &h);
    let text = summary_json(&summary, Some((&h, &fits)), &meta).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(v["human"]["data"]["curves"][0][0], "maze1-edge");
    assert_eq!(v["human"]["fits"].as_array().unwrap().len(), fits.len());
    assert_eq!(v["human"]["fits"][0]["n"], 2);
}

#[test]
fn claims_table_is_aligned_and_per_strategy() {
    let (_, summary, _) = fixture();
    let t = claims_table(&summary);
    let lines: Vec<&str> = t.lines().collect();
    assert_eq!(lines.len(), summary.claims.len() + 2);
    assert!(lines[0].starts_with("claim"));
    let col = lines[0].find("verdict").unwrap();
    for (line, c) in lines[2..].iter().zip(&summary.claims) {
        assert!(line.starts_with(&c.claim));
        let chars: Vec<char> = line.chars().collect();
        let at: String = chars[col..].iter().collect();
        assert_eq!(at, c.verdict.text(), "{line}");
    }
    // Every strategy of the records has its own settled-share claim.
    for s in ["deterministic", "random", "gaussian"] {
        assert!(
            summary
                .claims
                .iter()
                .any(|c| c.strategy == s && c.paper == "84 %"),
            "{s}"
        );
    }
}

#[test]
fn write_report_writes_valid_looking_files_deterministically() {
    let (records, summary, mazes) = fixture();
    let h = parse_human(
            "# test fixture, made up\nenv,run,mean_pao\nmaze1-edge,1,150\nmaze1-edge,2,90\nmaze1-edge,3,60\n",
            "t",
        )
        .unwrap();
    let fits = compare(&summary, &h);
    let meta = meta(42);
    let (a, b) = (tmp("a"), tmp("b"));
    write_report(&a, &records, &summary, &mazes, Some((&h, &fits)), &meta).unwrap();
    // Records in another order give the same files.
    let mut rev = records.clone();
    rev.reverse();
    write_report(&b, &rev, &summary, &mazes, Some((&h, &fits)), &meta).unwrap();
    let mut names: Vec<String> = std::fs::read_dir(&a)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    for n in [
        "index.html",
        "runs.csv",
        "summary.json",
        "shares.svg",
        "curve-maze1-edge.svg",
        "curve-maze2-center.svg",
        "heat-maze1-edge-gaussian.svg",
        "heat-maze2-center-deterministic.svg",
    ] {
        assert!(names.iter().any(|x| x == n), "{n} missing in {names:?}");
    }
    assert!(!names.iter().any(|n| n.ends_with(".tmp")), "{names:?}");
    for n in &names {
        assert_eq!(
            std::fs::read(a.join(n)).unwrap(),
            std::fs::read(b.join(n)).unwrap(),
            "{n} differs"
        );
    }
    let html = std::fs::read_to_string(a.join("index.html")).unwrap();
    assert!(html.starts_with("<!DOCTYPE html>"));
    assert!(html.trim_end().ends_with("</html>"));
    assert_eq!(
        html.matches("<svg ").count(),
        html.matches("</svg>").count()
    );
    // 2 curves, shares, 4 heat maps.
    assert_eq!(html.matches("<svg ").count(), 7);
    for c in &summary.claims {
        assert!(html.contains(&esc(&c.claim)));
        assert!(html.contains(&esc(&c.ours)));
    }
    assert!(
        html.contains("stroke-dasharray=\"6 4\""),
        "human curve dashed"
    );
    assert!(!html.contains("<script"));
    assert!(!html.contains("href=\"http") && !html.contains("src="));
    for n in names.iter().filter(|n| n.ends_with(".svg")) {
        let svg = std::fs::read_to_string(a.join(n)).unwrap();
        assert!(svg.starts_with("<svg xmlns=\"http://www.w3.org/2000/svg\""));
        assert!(svg.trim_end().ends_with("</svg>"));
        assert!(!svg.contains("NaN") && !svg.contains("inf"), "{n}");
        assert!(html.contains(&svg), "{n} inlined");
    }
    // A second write over the first is fine and identical.
    let before = std::fs::read(a.join("summary.json")).unwrap();
    write_report(&a, &records, &summary, &mazes, Some((&h, &fits)), &meta).unwrap();
    assert_eq!(before, std::fs::read(a.join("summary.json")).unwrap());
    // Without human data: the note that the data are not public.
    let c = tmp("c");
    write_report(&c, &records, &summary, &mazes, None, &meta).unwrap();
    let html = std::fs::read_to_string(c.join("index.html")).unwrap();
    assert!(html.contains("are not public"));
    assert!(!html.contains("stroke-dasharray=\"6 4\""));
    for d in [a, b, c] {
        std::fs::remove_dir_all(d).unwrap();
    }
}

#[test]
fn empty_summary_still_writes_a_page() {
    let summary = summarize(&[], 4000.0);
    let d = tmp("empty");
    write_report(&d, &[], &summary, &[], None, &ReportMeta::default()).unwrap();
    let csv = std::fs::read_to_string(d.join("runs.csv")).unwrap();
    assert_eq!(csv, format!("{RUNS_HEADER}\n"));
    assert!(std::fs::read_to_string(d.join("index.html"))
        .unwrap()
        .contains("</html>"));
    std::fs::remove_dir_all(d).unwrap();
}

#[test]
fn heat_maps_share_one_scale_and_show_unvisited_cells() {
    let (_, summary, mazes) = fixture();
    let input = PlotInput {
        summary: &summary,
        mazes: &mazes,
        human: None,
    };
    let figs = super::plot_heat::figures(&input);
    assert_eq!(figs.len(), summary.heat.len());
    let vmax = summary
        .heat
        .iter()
        .flat_map(|h| h.visits.iter().copied())
        .fold(0.0, f64::max);
    let top = format!(">{}</text>", num(vmax, 1));
    for f in &figs {
        assert!(
            f.svg.contains(&top),
            "{} lacks the shared top {top}",
            f.file
        );
        assert!(f.svg.contains("not visited"), "{}", f.file);
    }
    // The fixture's visits are (k + i) % 5: some cells are 0.
    assert!(figs[0]
        .svg
        .contains(&format!("fill=\"{}\"", super::plot_heat::UNVISITED)));
}

#[test]
fn learning_curves_have_a_zoomed_panel_for_runs_2_on() {
    let (_, summary, _) = fixture();
    let svg = super::plot_curves::curve_svg("maze1-edge", &summary, None);
    assert!(svg.contains("every run") && svg.contains("runs 2 on (zoomed)"));
    // Run 1 is drawn only in the first panel, later runs in both.
    assert_eq!(svg.matches("gaussian run 1:").count(), 1);
    assert_eq!(svg.matches("gaussian run 2:").count(), 2);
    // Bands in both panels for gaussian (5 runs); random's 2 runs give a
    // band on the left only (one point on the right).
    assert_eq!(svg.matches("<polygon").count(), 3);
}

#[test]
fn a_curve_plot_without_a_completed_run_says_so() {
    // maze1-center: two subjects that never reached the goal.
    let records = [
        subject("maze1-center", "random", 0, &[]),
        subject("maze1-center", "gaussian", 0, &[]),
    ];
    let summary = summarize(&records, 300.0);
    let svg = super::plot_curves::curve_svg("maze1-center", &summary, None);
    assert!(svg.contains("no completed runs"), "{svg}");
    assert!(svg.contains(">random (no run)</text>"), "{svg}");
    // A plot with points has no such notes.
    let (_, summary, _) = fixture();
    let svg = super::plot_curves::curve_svg("maze1-edge", &summary, None);
    assert!(!svg.contains("no completed runs") && !svg.contains("(no run)"));
}

#[test]
fn random_walk_claim_names_an_environment_without_run_1_instead_of_nan() {
    let s = maze::environment("maze1-edge")
        .unwrap()
        .shortest_cm()
        .unwrap();
    let records = [
        subject("maze1-edge", "random", 0, &[]),
        subject("maze1-edge", "random", 1, &[]),
        subject("maze2-edge", "random", 0, &[3.0 * s]),
        subject("maze2-edge", "random", 1, &[5.0 * s]),
        subject("maze1-center", "random", 0, &[4.0 * s]),
        subject("maze1-center", "random", 1, &[4.0 * s]),
    ];
    let summary = summarize(&records, 4000.0);
    let claim = summary
        .claims
        .iter()
        .find(|c| c.doc == "random-walk")
        .expect("the random walk claim");
    assert!(!claim.ours.contains("NaN"), "{}", claim.ours);
    assert!(
        claim.ours.contains("maze1-edge – (no run 1)"),
        "{}",
        claim.ours
    );
    // The spread is the mean of the SDs of the two environments with a
    // run 1 (maze2-edge's and maze1-center's 0), not diluted by the one
    // without.
    let sd = (records[3].runs[0].pao - records[2].runs[0].pao) / std::f64::consts::SQRT_2;
    let want = format!("SD over subjects {:.0} ", sd / 2.0);
    assert!(
        claim.spread.starts_with(&want),
        "{} vs {want}",
        claim.spread
    );
}

#[test]
fn helpers() {
    assert_eq!(nice_axis(87.0), (100.0, 20.0));
    assert_eq!(nice_axis(230.0), (250.0, 50.0));
    assert_eq!(nice_axis(0.0), (10.0, 2.0));
    assert_eq!(num(-0.01, 1), "0.0");
    assert_eq!(num(f64::NAN, 1), "–");
    assert_eq!(
        super::plot_heat::heat_color(0.0),
        super::plot_heat::UNVISITED
    );
    assert_eq!(super::plot_heat::heat_color(1.0), "#800026");
    assert_eq!(super::plot_heat::heat_color(0.5), "#fd8d3c");
    assert_eq!(file_part("a b/c"), "a_b_c");
}
