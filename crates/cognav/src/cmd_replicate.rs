//! `cognav replicate` and `cognav merge`: the paper's evaluation.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use replicate::human::{self, HumanData, HumanFit};
use replicate::report::{self, ReportMeta};
use replicate::runner::{self, ReplicateConfig};
use replicate::{summarize, SubjectRecord};

use crate::exit::bad_input;

#[derive(clap::Args)]
pub struct ReplicateArgs {
    /// Subjects per environment and strategy (the paper: 100).
    #[arg(long, default_value_t = 100)]
    pub subjects: usize,
    /// ACT-R time per subject in seconds (the paper: 4000).
    #[arg(long, default_value_t = 4000.0)]
    pub time: f64,
    /// Only these environments (repeatable): maze1-edge, maze1-center,
    /// maze2-edge, maze2-center.
    #[arg(long = "env", value_name = "ENV")]
    pub envs: Vec<String>,
    /// Only these strategies (repeatable; crates/navigation/src/strategy.rs):
    /// deterministic, random, gaussian.
    #[arg(long = "strategy", value_name = "STRATEGY")]
    pub strategies: Vec<String>,
    /// The base seed; every subject's seed is derived from it.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// The report folder (also holds the finished subjects, so a killed
    /// run started again with the same --out continues).
    #[arg(long, default_value = "report")]
    pub out: PathBuf,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Run only shard I of N (e.g. 3/10): every N-th subject. Merge the
    /// shards' folders with `cognav merge`.
    #[arg(long, value_name = "I/N")]
    pub shard: Option<String>,
    /// Human data to compare with (CSV: env,run,mean_pao; docs/replication.md).
    #[arg(long, value_name = "FILE.csv")]
    pub human: Option<PathBuf>,
    /// The model file (default: the bundled models/navigation.lisp).
    #[arg(long, value_name = "FILE")]
    pub model: Option<PathBuf>,
    /// Set an ACT-R (`:egs=0.5`) or navigation (`explore-scale=120`)
    /// parameter for every subject. Repeatable.
    #[arg(long = "set", value_name = "NAME=VALUE")]
    pub set: Vec<String>,
}

#[derive(clap::Args)]
pub struct MergeArgs {
    /// The folders of the shards (each written by `replicate --shard`).
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    /// Where to write the merged report.
    #[arg(long, default_value = "report")]
    pub out: PathBuf,
    /// Human data to compare with.
    #[arg(long, value_name = "FILE.csv")]
    pub human: Option<PathBuf>,
}

fn parse_shard(s: &str) -> anyhow::Result<(usize, usize)> {
    let (i, n) = s
        .split_once('/')
        .ok_or_else(|| bad_input(format!("--shard must be I/N, e.g. 0/4, not {s}")))?;
    let i: usize = i
        .trim()
        .parse()
        .map_err(|_| bad_input(format!("--shard: {i} is not a number")))?;
    let n: usize = n
        .trim()
        .parse()
        .map_err(|_| bad_input(format!("--shard: {n} is not a number")))?;
    if n == 0 || i >= n {
        return Err(bad_input(format!(
            "--shard {s}: I must be below N (shards are 0/N … N-1/N)"
        )));
    }
    Ok((i, n))
}

/// A progress line on standard error.
struct Progress {
    start: Instant,
    last: Option<Instant>,
    tty: bool,
    last_decile: usize,
}

impl Progress {
    fn new() -> Progress {
        Progress {
            start: Instant::now(),
            last: None,
            tty: std::io::stderr().is_terminal(),
            last_decile: usize::MAX,
        }
    }

    fn update(&mut self, done: usize, total: usize) {
        let elapsed = self.start.elapsed().as_secs_f64();
        if self.tty {
            if self.last.is_some_and(|t| t.elapsed().as_millis() < 100) && done < total {
                return;
            }
            self.last = Some(Instant::now());
            let width = 30;
            let filled = (done * width)
                .checked_div(total)
                .unwrap_or(width)
                .min(width);
            eprint!(
                "\r[{}{}] {done}/{total} subjects, {elapsed:.1} s",
                "#".repeat(filled),
                ".".repeat(width - filled)
            );
            if done == total {
                eprintln!();
            }
        } else {
            let decile = (done * 10).checked_div(total).unwrap_or(10);
            if decile != self.last_decile {
                self.last_decile = decile;
                eprintln!("{done}/{total} subjects, {elapsed:.1} s");
            }
        }
    }
}

fn load_human(path: Option<&Path>) -> anyhow::Result<Option<HumanData>> {
    path.map(|p| human::load_human(p).map_err(bad_input))
        .transpose()
}

fn finish(
    records: &[SubjectRecord],
    out: &Path,
    human: Option<&HumanData>,
    meta: &ReportMeta,
) -> anyhow::Result<()> {
    let summary = summarize(records);
    println!("{}", report::claims_table(&summary));
    let fits: Vec<HumanFit> = human
        .map(|h| human::compare(&summary, h))
        .unwrap_or_default();
    if let Some(_h) = human {
        println!(
            "{:<16} {:<14} {:>4} {:>12} {:>15}",
            "environment", "strategy", "runs", "correlation", "mean deviation"
        );
        for f in &fits {
            println!(
                "{:<16} {:<14} {:>4} {:>12.3} {:>15.3}",
                f.env, f.strategy, f.n, f.correlation, f.mean_deviation
            );
        }
    }
    let mazes: Vec<(String, maze::Maze)> = summary
        .groups
        .iter()
        .map(|g| g.env.clone())
        .collect::<std::collections::BTreeSet<_>>()
        .into_iter()
        .filter_map(|e| maze::environment(&e).map(|m| (e, m)))
        .collect();
    report::write_report(
        out,
        records,
        &summary,
        &mazes,
        human.map(|h| (h, fits.as_slice())),
        meta,
    )?;
    println!("report: {}", out.join("index.html").display());
    Ok(())
}

pub fn run(args: ReplicateArgs) -> anyhow::Result<ExitCode> {
    if args.subjects == 0 {
        return Err(bad_input("--subjects must be at least 1"));
    }
    if !(args.time > 0.0 && args.time.is_finite()) {
        return Err(bad_input(format!(
            "--time must be a positive number of seconds, not {}",
            args.time
        )));
    }
    let human = load_human(args.human.as_deref())?;
    let mut config = ReplicateConfig {
        subjects: args.subjects,
        time_s: args.time,
        base_seed: args.seed,
        shard: args.shard.as_deref().map(parse_shard).transpose()?,
        ..ReplicateConfig::default()
    };
    let (model, _) = crate::cmd_navigate::model_and_settings(args.model.as_deref(), &args.set)?;
    config.model_file = args.model.as_ref().map(|p| p.display().to_string());
    config.model_fingerprint = model.fingerprint();
    config.model = Some(model);
    config.settings = args.set.clone();
    if !args.envs.is_empty() {
        for e in &args.envs {
            if maze::environment(e).is_none() {
                return Err(bad_input(format!(
                    "unknown environment {e} (maze1-edge, maze1-center, maze2-edge, maze2-center)"
                )));
            }
        }
        config.envs = args.envs.clone();
    }
    if !args.strategies.is_empty() {
        for s in &args.strategies {
            if navigation::Strategy::from_name(s).is_none() {
                return Err(bad_input(format!(
                    "unknown strategy {s} ({})",
                    navigation::Strategy::names()
                )));
            }
        }
        config.strategies = args.strategies.clone();
    }
    let threads = args
        .threads
        .unwrap_or_else(|| {
            std::thread::available_parallelism()
                .map(|n| n.get())
                .unwrap_or(1)
        })
        .max(1);
    let start = Instant::now();
    let mut progress = Progress::new();
    let records = runner::run_all(&config, &args.out, threads, |d, t| progress.update(d, t))?;
    let elapsed = start.elapsed().as_secs_f64();
    if let Some((i, n)) = config.shard {
        println!(
            "shard {i}/{n}: {} subjects in {} ({elapsed:.1} s); merge the shards with `cognav merge DIR… --out report`",
            records.len(),
            args.out.display()
        );
        return Ok(ExitCode::SUCCESS);
    }
    let meta = ReportMeta {
        base_seed: config.base_seed,
        time_s: config.time_s,
        subjects_per_group: config.subjects,
        elapsed_s: elapsed,
        threads,
    };
    finish(&records, &args.out, human.as_ref(), &meta)?;
    eprintln!(
        "{} subjects in {elapsed:.1} s on {threads} threads",
        records.len()
    );
    Ok(ExitCode::SUCCESS)
}

pub fn merge(args: MergeArgs) -> anyhow::Result<ExitCode> {
    let human = load_human(args.human.as_deref())?;
    let mut base: Option<ReplicateConfig> = None;
    let mut records: Vec<SubjectRecord> = Vec::new();
    for dir in &args.dirs {
        let cfg_path = dir.join("replication.json");
        let text = std::fs::read_to_string(&cfg_path)
            .map_err(|e| bad_input(format!("{}: not a replication folder ({e})", dir.display())))?;
        let mut cfg: ReplicateConfig = serde_json::from_str(&text)
            .map_err(|e| bad_input(format!("{}: {e}", cfg_path.display())))?;
        cfg.shard = None;
        match &base {
            None => base = Some(cfg),
            Some(b) if *b != cfg => {
                return Err(bad_input(format!(
                    "{}: a replication with other settings than {}",
                    dir.display(),
                    args.dirs[0].display()
                )))
            }
            Some(_) => {}
        }
        records.extend(runner::read_subjects(&runner::subjects_file(dir))?);
    }
    let config = base.ok_or_else(|| bad_input("no folders given"))?;
    records.sort_by_key(|r| r.key());
    records.dedup_by(|a, b| a.key() == b.key());
    let expected = config.jobs()?.len();
    if records.len() < expected {
        eprintln!(
            "warning: {} of {expected} subjects are missing (a shard not run or not finished); the report covers the rest",
            expected - records.len()
        );
    }
    let meta = ReportMeta {
        base_seed: config.base_seed,
        time_s: config.time_s,
        subjects_per_group: config.subjects,
        elapsed_s: 0.0,
        threads: 0,
    };
    finish(&records, &args.out, human.as_ref(), &meta)?;
    Ok(ExitCode::SUCCESS)
}
