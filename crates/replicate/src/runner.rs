//! Running the subjects: all cores, deterministic for a base seed whatever
//! the number of threads (each subject's seed is derived from the base
//! seed, its environment, its strategy and its index), resumable (every
//! finished subject is appended to `subjects.jsonl` at once), and
//! shardable (`--shard i/N` runs every N-th subject).

use std::collections::HashSet;
use std::fs::{File, OpenOptions};
use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{mpsc, Arc};

use actr_engine::Output;
use maze::Maze;
use navigation::{Strategy, SubjectConfig};
use serde::{Deserialize, Serialize};

use crate::record::{RunRow, SubjectRecord};

#[derive(Debug, thiserror::Error)]
pub enum ReplicateError {
    #[error("unknown environment {0} (maze1-edge, maze1-center, maze2-edge, maze2-center)")]
    UnknownEnv(String),
    #[error("{path}: {message}")]
    Data { path: String, message: String },
    #[error("{path}: {source}")]
    Io {
        path: String,
        source: std::io::Error,
    },
    #[error("subject {env}/{strategy}/{subject}: {message}")]
    Subject {
        env: String,
        strategy: String,
        subject: usize,
        message: String,
    },
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> ReplicateError + '_ {
    move |source| ReplicateError::Io {
        path: path.display().to_string(),
        source,
    }
}

/// What to replicate.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ReplicateConfig {
    pub envs: Vec<String>,
    pub strategies: Vec<String>,
    /// Subjects per environment and strategy (the paper: 100).
    pub subjects: usize,
    /// ACT-R time per subject, s (the paper: 4000).
    pub time_s: f64,
    pub base_seed: u64,
    /// Only every `n`-th job, starting at `i`: (i, n).
    pub shard: Option<(usize, usize)>,
    /// The model file (`None`: the bundled model) and the fingerprint of
    /// its text: a changed model is another replication.
    #[serde(default)]
    pub model_file: Option<String>,
    #[serde(default)]
    pub model_fingerprint: String,
    /// The `--set NAME=VALUE`s, in order.
    #[serde(default)]
    pub settings: Vec<String>,
    /// The cognav version that ran it.
    #[serde(default)]
    pub version: String,
    /// The model itself (not recorded; its fingerprint is).
    #[serde(skip)]
    pub model: Option<Arc<navigation::ModelSource>>,
}

impl Default for ReplicateConfig {
    fn default() -> Self {
        ReplicateConfig {
            envs: maze::ENVIRONMENTS.iter().map(|s| s.to_string()).collect(),
            strategies: Strategy::ALL.iter().map(|s| s.name().to_string()).collect(),
            subjects: 100,
            time_s: 4000.0,
            base_seed: 1,
            shard: None,
            model_file: None,
            model_fingerprint: navigation::bundled().fingerprint(),
            settings: Vec::new(),
            version: env!("CARGO_PKG_VERSION").to_string(),
            model: None,
        }
    }
}

/// One subject to run.
#[derive(Clone, Debug, PartialEq)]
pub struct Job {
    pub env: String,
    pub strategy: Strategy,
    pub subject: usize,
}

/// SplitMix64: a subject's seed from the base seed and its coordinates.
fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The seed of a subject's ACT-R random stream (a 32-bit seed, as
/// `:seed (s 0)` takes it with `init_genrand`).
pub fn subject_seed(base: u64, env: &str, strategy: Strategy, subject: usize) -> u64 {
    let mut h = mix(base);
    for b in env.bytes().chain(strategy.name().bytes()) {
        h = mix(h ^ u64::from(b));
    }
    mix(h ^ subject as u64) & 0xFFFF_FFFF
}

impl ReplicateConfig {
    /// Every job of the replication, in a fixed order, then this shard's.
    pub fn jobs(&self) -> Result<Vec<Job>, ReplicateError> {
        let mut all = Vec::new();
        for env in &self.envs {
            if maze::environment(env).is_none() {
                return Err(ReplicateError::UnknownEnv(env.clone()));
            }
            for s in &self.strategies {
                let strategy = Strategy::from_name(s).ok_or_else(|| ReplicateError::Data {
                    path: "--strategy".into(),
                    message: format!("unknown strategy {s} ({})", Strategy::names()),
                })?;
                for subject in 0..self.subjects {
                    all.push(Job {
                        env: env.clone(),
                        strategy,
                        subject,
                    });
                }
            }
        }
        Ok(match self.shard {
            Some((i, n)) => all
                .into_iter()
                .enumerate()
                .filter(|(k, _)| k % n == i)
                .map(|(_, j)| j)
                .collect(),
            None => all,
        })
    }
}

/// Run one subject and summarise it as a record.
pub fn run_job(
    job: &Job,
    config: &ReplicateConfig,
    maze: Arc<Maze>,
) -> Result<SubjectRecord, ReplicateError> {
    let seed = subject_seed(config.base_seed, &job.env, job.strategy, job.subject);
    let mut sc = SubjectConfig::new(job.strategy, seed);
    sc.time_s = config.time_s;
    if let Some(m) = &config.model {
        sc.model = m.clone();
    }
    sc.settings =
        navigation::Settings::parse(config.settings.iter().map(String::as_str)).map_err(|e| {
            ReplicateError::Data {
                path: "settings".into(),
                message: e.to_string(),
            }
        })?;
    let result = navigation::run_subject(maze.clone(), &sc, Output::sink()).map_err(|e| {
        ReplicateError::Subject {
            env: job.env.clone(),
            strategy: job.strategy.name().into(),
            subject: job.subject,
            message: e.to_string(),
        }
    })?;
    let (w, h) = (maze.width(), maze.height());
    let mut visits = vec![0u32; w * h];
    for p in &result.paths {
        let mut last = None;
        for c in p.cells(&maze).into_iter().flatten() {
            if Some(c) != last {
                if let Some(v) = visits.get_mut(c.row * w + c.col) {
                    *v += 1;
                }
                last = Some(c);
            }
        }
    }
    let runs = result
        .runs
        .iter()
        .map(|r| RunRow {
            run: r.index,
            start_s: r.start_s,
            goal_s: r.goal_s,
            walked_cm: r.walked_cm,
            shortest_cm: r.shortest_cm,
            pao: r.pao,
        })
        .collect();
    let d = &result.decisions;
    Ok(SubjectRecord {
        env: job.env.clone(),
        strategy: job.strategy.name().to_string(),
        subject: job.subject,
        seed,
        runs,
        // Only decisions with a real choice (two or more of right,
        // straight, left open) say anything about a perimeter preference.
        decisions: d.iter().filter(|x| x.choices >= 2).count(),
        perimeter_decisions: d.iter().filter(|x| x.perimeter && x.choices >= 2).count(),
        explore_decisions: d.iter().filter(|x| x.choice == "EXPLORE").count(),
        exploit_decisions: d.iter().filter(|x| x.choice == "EXPLOIT").count(),
        visits,
        width: w,
        height: h,
        firings: result.firings,
    })
}

/// The file of finished subjects in an output folder.
pub fn subjects_file(out: &Path) -> PathBuf {
    out.join("subjects.jsonl")
}

fn config_file(out: &Path) -> PathBuf {
    out.join("replication.json")
}

/// Read the subjects finished so far (a line cut off by a kill is
/// ignored; it will be run again).
pub fn read_subjects(path: &Path) -> Result<Vec<SubjectRecord>, ReplicateError> {
    let file = match File::open(path) {
        Ok(f) => f,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => return Err(io(path)(e)),
    };
    let mut out = Vec::new();
    let lines: Vec<String> = BufReader::new(file)
        .lines()
        .collect::<Result<_, _>>()
        .map_err(io(path))?;
    let n = lines.len();
    for (i, line) in lines.into_iter().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        match serde_json::from_str::<SubjectRecord>(&line) {
            Ok(r) => out.push(r),
            Err(_) if i + 1 == n => {} // the last line, cut off mid-write
            Err(e) => {
                return Err(ReplicateError::Data {
                    path: format!("{}:{}", path.display(), i + 1),
                    message: format!("not a subject record: {e}"),
                })
            }
        }
    }
    Ok(out)
}

/// Run every job not yet in `out` on `threads` threads, appending each
/// finished subject to `out/subjects.jsonl`. Returns all records of this
/// replication (or shard), sorted.
pub fn run_all(
    config: &ReplicateConfig,
    out: &Path,
    threads: usize,
    mut progress: impl FnMut(usize, usize),
) -> Result<Vec<SubjectRecord>, ReplicateError> {
    std::fs::create_dir_all(out).map_err(io(out))?;
    // The folder belongs to one replication: refuse to mix two.
    let cfg_path = config_file(out);
    match std::fs::read_to_string(&cfg_path) {
        Ok(text) => {
            let mut old: ReplicateConfig =
                serde_json::from_str(&text).map_err(|e| ReplicateError::Data {
                    path: cfg_path.display().to_string(),
                    message: e.to_string(),
                })?;
            // The model itself is not recorded; its fingerprint is compared.
            old.model = config.model.clone();
            if &old != config {
                let what = if old.model_fingerprint != config.model_fingerprint {
                    "another model (its text differs)"
                } else if old.settings != config.settings {
                    "other --set parameters"
                } else if old.version != config.version {
                    "another cognav version"
                } else {
                    "other settings"
                };
                return Err(ReplicateError::Data {
                    path: out.display().to_string(),
                    message: format!(
                        "holds a replication with {what}; choose another --out, or delete it"
                    ),
                });
            }
        }
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            let text = serde_json::to_string_pretty(config).unwrap_or_default();
            std::fs::write(&cfg_path, text).map_err(io(&cfg_path))?;
        }
        Err(e) => return Err(io(&cfg_path)(e)),
    }
    let jobs = config.jobs()?;
    let path = subjects_file(out);
    let mut records = read_subjects(&path)?;
    let wanted: HashSet<(String, String, usize)> = jobs
        .iter()
        .map(|j| (j.env.clone(), j.strategy.name().to_string(), j.subject))
        .collect();
    records.retain(|r| wanted.contains(&r.key()));
    let done: HashSet<_> = records.iter().map(|r| r.key()).collect();
    let todo: Vec<Job> = jobs
        .into_iter()
        .filter(|j| !done.contains(&(j.env.clone(), j.strategy.name().to_string(), j.subject)))
        .collect();
    // Rewrite the file without a cut-off last line before appending.
    {
        let mut f = File::create(&path).map_err(io(&path))?;
        for r in &records {
            let line = serde_json::to_string(r).unwrap_or_default();
            writeln!(f, "{line}").map_err(io(&path))?;
        }
        f.sync_all().map_err(io(&path))?;
    }
    let total = records.len() + todo.len();
    progress(records.len(), total);
    let mazes: Vec<(String, Arc<Maze>)> = config
        .envs
        .iter()
        .filter_map(|e| maze::environment(e).map(|m| (e.clone(), Arc::new(m))))
        .collect();
    let next = AtomicUsize::new(0);
    let (tx, rx) = mpsc::channel::<Result<SubjectRecord, ReplicateError>>();
    let mut file = OpenOptions::new()
        .append(true)
        .open(&path)
        .map_err(io(&path))?;
    let mut first_error = None;
    std::thread::scope(|scope| {
        for _ in 0..threads.max(1) {
            let tx = tx.clone();
            let (next, todo, mazes) = (&next, &todo, &mazes);
            scope.spawn(move || loop {
                let i = next.fetch_add(1, Ordering::Relaxed);
                let Some(job) = todo.get(i) else { break };
                let maze = mazes
                    .iter()
                    .find(|(n, _)| *n == job.env)
                    .map(|(_, m)| m.clone())
                    .expect("jobs only name known environments");
                if tx.send(run_job(job, config, maze)).is_err() {
                    break;
                }
            });
        }
        drop(tx);
        for result in rx {
            match result {
                Ok(r) => {
                    let line = serde_json::to_string(&r).unwrap_or_default();
                    if let Err(e) = writeln!(file, "{line}").and_then(|_| file.flush()) {
                        first_error.get_or_insert(io(&path)(e));
                    }
                    records.push(r);
                    progress(records.len(), total);
                }
                Err(e) => {
                    first_error.get_or_insert(e);
                }
            }
        }
    });
    if let Some(e) = first_error {
        return Err(e);
    }
    records.sort_by_key(|r| r.key());
    Ok(records)
}
