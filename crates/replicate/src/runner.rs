//! Running the subjects: all cores, deterministic for a base seed whatever
//! the number of threads (each subject's seed is derived from the base
//! seed, its environment, its strategy and its index), resumable (every
//! finished subject is appended to `subjects.jsonl` at once, and a kill at
//! any moment loses none: see [`crate::store`]), exclusive (one process per
//! folder), and shardable (`--shard i/N` runs every N-th subject).

use std::collections::HashSet;
use std::io::Write;
use std::path::Path;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{mpsc, Arc, Mutex};
use std::time::Instant;

use actr_engine::Output;
use maze::Maze;
use navigation::{Strategy, SubjectConfig};

use crate::record::{RunRow, SubjectRecord};
pub use crate::settings::ReplicateConfig;
use crate::settings::{differences, MAX_THREADS};
use crate::store::{self, OutLock, Session, SubjectsFile};
pub use crate::store::{read_subjects, subjects_file};

#[derive(Debug, thiserror::Error)]
pub enum ReplicateError {
    #[error("unknown environment {0} (a maze file, or maze1-edge, maze1-center, maze2-edge, maze2-center)")]
    UnknownEnv(String),
    #[error("{0}")]
    Settings(String),
    #[error("{path}: {message}")]
    Data { path: String, message: String },
    /// The OS error is part of the message, not a `source`: printed once.
    #[error("{path}: {error}")]
    Io { path: String, error: std::io::Error },
    #[error("{path} is in use by {holder} (one replicate or merge per folder at a time)")]
    Locked { path: String, holder: String },
    #[error("{path} holds a replication with other settings ({}); choose another output folder, or delete it", changes.join("; "))]
    Differs { path: String, changes: Vec<String> },
    #[error("{path} holds subjects.jsonl but no replication.json: the settings its subjects were made with are unknown, so they are not adopted; choose another output folder, or delete it")]
    NoSettings { path: String },
    #[error("subject {env}/{strategy}/{subject}: {message}")]
    Subject {
        env: String,
        strategy: String,
        subject: usize,
        message: String,
    },
}

impl ReplicateError {
    /// Whether the error is the user's input (arguments, a folder of
    /// another replication, a folder in use), not a failure while running.
    pub fn is_bad_input(&self) -> bool {
        !matches!(
            self,
            ReplicateError::Io { .. } | ReplicateError::Subject { .. }
        )
    }
}

pub(crate) fn io(path: &Path) -> impl FnOnce(std::io::Error) -> ReplicateError + '_ {
    move |error| ReplicateError::Io {
        path: path.display().to_string(),
        error,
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
        self.validate()?;
        let mut all = Vec::new();
        for env in &self.envs {
            for &strategy in &self.strategies {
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

/// How often a subject's completed runs entered each cell (row-major),
/// counted as each run ends.
#[derive(Debug)]
struct Visits {
    maze: Arc<Maze>,
    counts: Mutex<Vec<u32>>,
}

impl Visits {
    fn new(maze: Arc<Maze>) -> Visits {
        let cells = maze.width() * maze.height();
        Visits {
            maze,
            counts: Mutex::new(vec![0; cells]),
        }
    }
}

impl navigation::SubjectObserver for Visits {
    fn run_completed(
        &self,
        _run: &navigation::RunRecord,
        walked: Option<navigation::Walked<'_>>,
    ) -> Result<(), navigation::ObserverError> {
        let Some(walked) = walked else { return Ok(()) };
        let w = self.maze.width();
        let mut counts = self.counts.lock().unwrap_or_else(|e| e.into_inner());
        let mut last = None;
        for &c in walked.cells.iter().flatten() {
            if Some(c) != last {
                if let Some(v) = counts.get_mut(c.row * w + c.col) {
                    *v += 1;
                }
                last = Some(c);
            }
        }
        Ok(())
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
    // The heat map's counts are made as each run ends: the subject keeps
    // two paths, not one per run.
    let visits = Arc::new(Visits::new(maze.clone()));
    sc.observer = Some(visits.clone());
    sc.paths_kept = navigation::PathsKept::FirstAndLast;
    let result = navigation::run_subject(maze.clone(), &sc, Output::sink()).map_err(|e| {
        ReplicateError::Subject {
            env: job.env.clone(),
            strategy: job.strategy.name().into(),
            subject: job.subject,
            message: e.to_string(),
        }
    })?;
    let (w, h) = (maze.width(), maze.height());
    let visits = std::mem::take(&mut *visits.counts.lock().unwrap_or_else(|e| e.into_inner()));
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
    // Only decisions with a real choice (two or more of right, straight,
    // left open) say anything about a perimeter preference. An
    // exploration decision is one the weighing made "explore".
    let real = |x: &&navigation::Decision| x.choices >= 2;
    let explore = |x: &&navigation::Decision| x.choice == "EXPLORE";
    let first: Vec<&navigation::Decision> = d.iter().filter(real).filter(|x| x.run == 1).collect();
    let first_run_perimeter =
        (!result.runs.is_empty() && !first.is_empty()).then(|| first.iter().all(|x| x.perimeter));
    Ok(SubjectRecord {
        env: job.env.clone(),
        strategy: job.strategy.name().to_string(),
        subject: job.subject,
        seed,
        runs,
        decisions: d.iter().filter(real).count(),
        perimeter_decisions: d.iter().filter(real).filter(|x| x.perimeter).count(),
        explore_decisions: d.iter().filter(explore).count(),
        exploit_decisions: d.iter().filter(|x| x.choice == "EXPLOIT").count(),
        explore_choice_decisions: d.iter().filter(real).filter(explore).count(),
        explore_perimeter_decisions: d
            .iter()
            .filter(real)
            .filter(explore)
            .filter(|x| x.perimeter)
            .count(),
        first_run_perimeter,
        visits,
        width: w,
        height: h,
        firings: result.firings,
    })
}

/// A replication folder opened for running: locked for this process,
/// its settings checked against the config, its finished subjects read.
/// The lock is held until this is dropped (so the report can be written
/// under it too).
pub struct Replication {
    config: ReplicateConfig,
    out: std::path::PathBuf,
    _lock: OutLock,
    subjects: SubjectsFile,
    jobs: Vec<Job>,
}

/// What [`Replication::run`] did.
#[derive(Debug)]
pub struct Outcome {
    /// Every record of this replication (or shard), sorted.
    pub records: Vec<SubjectRecord>,
    /// This run's session, as appended to `sessions.jsonl`.
    pub session: Session,
}

impl Replication {
    /// Lock `out` (created if needed), check that it holds this
    /// replication or nothing, and read its finished subjects.
    pub fn open(config: &ReplicateConfig, out: &Path) -> Result<Replication, ReplicateError> {
        let jobs = config.jobs()?;
        let lock = OutLock::acquire(out)?;
        let cfg_path = store::config_file(out);
        if !check_settings(out, config)? {
            let text = serde_json::to_string_pretty(config).unwrap_or_default() + "\n";
            write_beside(&cfg_path, text.as_bytes())?;
        }
        let subjects = SubjectsFile::open(out)?;
        let wanted: HashSet<(String, String, usize)> = jobs
            .iter()
            .map(|j| (j.env.clone(), j.strategy.name().to_string(), j.subject))
            .collect();
        if let Some(r) = subjects
            .recovered
            .records
            .iter()
            .find(|r| !wanted.contains(&r.key()))
        {
            return Err(ReplicateError::Data {
                path: subjects.path.display().to_string(),
                message: format!(
                    "subject {}/{}/{} is not part of this replication",
                    r.env, r.strategy, r.subject
                ),
            });
        }
        Ok(Replication {
            config: config.clone(),
            out: out.to_path_buf(),
            _lock: lock,
            subjects,
            jobs,
        })
    }

    /// The subjects the folder already holds.
    pub fn found(&self) -> &[SubjectRecord] {
        &self.subjects.recovered.records
    }

    /// Run every job not yet finished on `threads` threads (0: all cores),
    /// appending each finished subject at once. The first failed write
    /// stops the workers and is returned; what was written stays.
    pub fn run(
        &mut self,
        threads: usize,
        mut progress: impl FnMut(usize, usize),
    ) -> Result<Outcome, ReplicateError> {
        let start = Instant::now();
        let threads = resolve_threads(threads)?;
        let mut records = self.subjects.recovered.records.clone();
        let found = records.len();
        let done: HashSet<_> = records.iter().map(|r| r.key()).collect();
        let todo: Vec<Job> = self
            .jobs
            .iter()
            .filter(|j| !done.contains(&(j.env.clone(), j.strategy.name().to_string(), j.subject)))
            .cloned()
            .collect();
        let total = found + todo.len();
        progress(found, total);
        let mut mazes: Vec<(String, Arc<Maze>)> = Vec::new();
        for e in &self.config.envs {
            let m = crate::settings::load_env(e)?;
            mazes.push((e.clone(), Arc::new(m)));
        }
        let config = &self.config;
        let compute = |job: &Job| {
            let maze = mazes
                .iter()
                .find(|(n, _)| *n == job.env)
                .map(|(_, m)| m.clone())
                .ok_or_else(|| ReplicateError::UnknownEnv(job.env.clone()))?;
            run_job(job, config, maze)
        };
        let path = self.subjects.path.clone();
        let result = run_pool(
            &todo,
            threads,
            compute,
            &mut self.subjects.file,
            &path,
            |r| {
                records.push(r);
                progress(records.len(), total);
            },
        );
        let session = Session {
            subjects_run: records.len() - found,
            subjects_found: found,
            wall_s: start.elapsed().as_secs_f64(),
            threads: threads.min(todo.len()).max(1),
        };
        records.sort_by_key(|r| r.key());
        // What the folder holds now (a second `run` runs only what is left).
        self.subjects.recovered.records = records.clone();
        result?;
        self.subjects.file.sync_data().map_err(io(&path))?;
        store::append_session(&self.out, &session)?;
        Ok(Outcome { records, session })
    }
}

/// `threads` as asked: 0 means all cores; more than [`MAX_THREADS`] is
/// refused.
pub fn resolve_threads(threads: usize) -> Result<usize, ReplicateError> {
    match threads {
        0 => Ok(std::thread::available_parallelism().map_or(1, |n| n.get())),
        n if n > MAX_THREADS => Err(ReplicateError::Settings(format!(
            "{n} threads: at most {MAX_THREADS}"
        ))),
        n => Ok(n),
    }
}

/// Whether `out` holds this replication's settings (`true`) or none and
/// no records (`false`); other settings, or records without settings,
/// are refused, naming what differs.
fn check_settings(out: &Path, config: &ReplicateConfig) -> Result<bool, ReplicateError> {
    let cfg_path = store::config_file(out);
    match store::read_bounded(&cfg_path)? {
        Some(bytes) => {
            let before: serde_json::Value =
                serde_json::from_slice(&bytes).map_err(|e| ReplicateError::Data {
                    path: cfg_path.display().to_string(),
                    message: e.to_string(),
                })?;
            let changes = differences(&before, config);
            if changes.is_empty() {
                Ok(true)
            } else {
                Err(ReplicateError::Differs {
                    path: out.display().to_string(),
                    changes,
                })
            }
        }
        None if std::fs::metadata(subjects_file(out)).is_ok_and(|m| m.len() > 0) => {
            Err(ReplicateError::NoSettings {
                path: out.display().to_string(),
            })
        }
        None => Ok(false),
    }
}

/// Run `compute` over the jobs on `threads` threads and append each
/// result to `sink` as it arrives. The first failure (a failed write or a
/// failed subject) stops the workers: they take no further job.
pub(crate) fn run_pool<C>(
    todo: &[Job],
    threads: usize,
    compute: C,
    sink: &mut dyn Write,
    path: &Path,
    mut on_record: impl FnMut(SubjectRecord),
) -> Result<(), ReplicateError>
where
    C: Fn(&Job) -> Result<SubjectRecord, ReplicateError> + Sync,
{
    let next = AtomicUsize::new(0);
    let stop = AtomicBool::new(false);
    let workers = threads.min(todo.len()).max(1);
    // Bounded: a worker waits while `workers` results are unwritten, so
    // the writer, however late it is scheduled, stops them within a few
    // subjects of a failure (and memory stays bounded).
    let (tx, rx) = mpsc::sync_channel::<Result<SubjectRecord, ReplicateError>>(workers);
    let mut first_error = None;
    std::thread::scope(|scope| {
        for _ in 0..workers {
            let tx = tx.clone();
            let (next, stop, compute) = (&next, &stop, &compute);
            scope.spawn(move || {
                while !stop.load(Ordering::Relaxed) {
                    let Some(job) = todo.get(next.fetch_add(1, Ordering::Relaxed)) else {
                        break;
                    };
                    if tx.send(compute(job)).is_err() {
                        break;
                    }
                }
            });
        }
        drop(tx);
        for result in rx.iter() {
            let failure = match result {
                Ok(r) => match store::append_record(sink, &r) {
                    Ok(()) => {
                        on_record(r);
                        None
                    }
                    Err(e) => Some(io(path)(e)),
                },
                Err(e) => Some(e),
            };
            if let Some(e) = failure {
                stop.store(true, Ordering::Relaxed);
                first_error = Some(e);
                break;
            }
        }
        drop(rx);
    });
    first_error.map_or(Ok(()), Err)
}

/// Write a file beside its final name and rename it into place, so a kill
/// leaves the old file or the new one, never half of one.
pub(crate) fn write_beside(path: &Path, bytes: &[u8]) -> Result<(), ReplicateError> {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = path.with_file_name(format!(".{name}.tmp"));
    let mut f = std::fs::File::create(&tmp).map_err(io(&tmp))?;
    f.write_all(bytes).map_err(io(&tmp))?;
    f.sync_all().map_err(io(&tmp))?;
    drop(f);
    std::fs::rename(&tmp, path).map_err(io(path))
}

/// Run every job not yet in `out` on `threads` threads (0: all cores),
/// appending each finished subject to `out/subjects.jsonl`. Returns all
/// records of this replication (or shard), sorted.
pub fn run_all(
    config: &ReplicateConfig,
    out: &Path,
    threads: usize,
    progress: impl FnMut(usize, usize),
) -> Result<Vec<SubjectRecord>, ReplicateError> {
    Ok(Replication::open(config, out)?
        .run(threads, progress)?
        .records)
}

/// A group (environment and strategy) with fewer subjects than the
/// replication asks for (a shard not run or not finished).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct MissingGroup {
    pub env: String,
    pub strategy: String,
    pub expected: usize,
    pub present: usize,
}

/// The groups of the whole replication (all shards) that lack subjects.
pub fn missing_groups(
    config: &ReplicateConfig,
    records: &[SubjectRecord],
) -> Result<Vec<MissingGroup>, ReplicateError> {
    let whole = ReplicateConfig {
        shard: None,
        ..config.clone()
    };
    let have: HashSet<_> = records.iter().map(|r| r.key()).collect();
    let mut out: Vec<MissingGroup> = Vec::new();
    for j in whole.jobs()? {
        let (env, strategy) = (j.env.clone(), j.strategy.name().to_string());
        let present = have.contains(&(env.clone(), strategy.clone(), j.subject));
        match out.last_mut() {
            Some(g) if g.env == env && g.strategy == strategy => {
                g.expected += 1;
                g.present += usize::from(present);
            }
            _ => out.push(MissingGroup {
                env,
                strategy,
                expected: 1,
                present: usize::from(present),
            }),
        }
    }
    out.retain(|g| g.present < g.expected);
    Ok(out)
}

/// Put records from several folders together: a subject found twice with
/// the same record counts once; with different records it is refused.
pub fn merge_records(
    parts: Vec<(String, Vec<SubjectRecord>)>,
) -> Result<Vec<SubjectRecord>, ReplicateError> {
    let mut all: std::collections::BTreeMap<(String, String, usize), (String, SubjectRecord)> =
        std::collections::BTreeMap::new();
    for (source, records) in parts {
        for r in records {
            match all.get(&r.key()) {
                Some((_, old)) if *old == r => {}
                Some((first, _)) => {
                    return Err(ReplicateError::Data {
                        path: source,
                        message: format!(
                            "subject {}/{}/{} differs from the one in {first}",
                            r.env, r.strategy, r.subject
                        ),
                    })
                }
                None => {
                    all.insert(r.key(), (source.clone(), r));
                }
            }
        }
    }
    Ok(all.into_values().map(|(_, r)| r).collect())
}

/// Make `out` the folder of the merged replication: its settings (the
/// whole replication, no shard), the union of its records with what it
/// already holds, and the sessions of the shards. Each file is written
/// beside and renamed (a kill leaves the old file or the new one), and
/// only ever grows: nothing `out` held is dropped. A folder of another
/// replication is refused. Returns every record `out` now holds, sorted.
pub fn write_merged(
    out: &Path,
    config: &ReplicateConfig,
    records: Vec<SubjectRecord>,
    sessions: &[Session],
) -> Result<Vec<SubjectRecord>, ReplicateError> {
    std::fs::create_dir_all(out).map_err(io(out))?;
    let cfg_path = store::config_file(out);
    let subjects_path = subjects_file(out);
    check_settings(out, config)?;
    let held = read_subjects(&subjects_path)?;
    let all = merge_records(vec![
        (subjects_path.display().to_string(), held),
        ("the shards".to_string(), records),
    ])?;
    let mut old_sessions = store::read_sessions(out);
    for s in sessions {
        if !old_sessions.contains(s) {
            old_sessions.push(s.clone());
        }
    }
    let lines = |items: &mut dyn Iterator<Item = Result<String, serde_json::Error>>| {
        let mut text = String::new();
        for line in items {
            text.push_str(&line.map_err(|e| ReplicateError::Data {
                path: out.display().to_string(),
                message: e.to_string(),
            })?);
            text.push('\n');
        }
        Ok::<String, ReplicateError>(text)
    };
    let cfg_text = serde_json::to_string_pretty(config).unwrap_or_default() + "\n";
    write_beside(&cfg_path, cfg_text.as_bytes())?;
    let subjects = lines(&mut all.iter().map(serde_json::to_string))?;
    write_beside(&subjects_path, subjects.as_bytes())?;
    let sessions = lines(&mut old_sessions.iter().map(serde_json::to_string))?;
    write_beside(&store::sessions_file(out), sessions.as_bytes())?;
    Ok(all)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The heat map's counts, made as each run ends, are those of every
    /// completed run's path (which the subject no longer keeps).
    #[test]
    fn visits_count_every_completed_run() {
        use navigation::SubjectObserver as _;
        let config = ReplicateConfig {
            time_s: 1500.0,
            ..ReplicateConfig::default()
        };
        let maze = Arc::new(maze::environment("maze2-center").unwrap());
        let job = Job {
            env: "maze2-center".into(),
            strategy: Strategy::Gaussian,
            subject: 0,
        };
        let record = run_job(&job, &config, maze.clone()).unwrap();
        let mut sc = SubjectConfig::new(
            job.strategy,
            subject_seed(config.base_seed, &job.env, job.strategy, 0),
        );
        sc.time_s = config.time_s;
        let all = navigation::run_subject(maze.clone(), &sc, Output::sink()).unwrap();
        assert!(all.paths.len() > 3, "{} runs", all.paths.len());
        let visits = Visits::new(maze);
        for (run, path) in all.runs.iter().zip(&all.paths) {
            let cells = path.cells(&visits.maze);
            let walked = navigation::Walked {
                path,
                cells: &cells,
            };
            visits.run_completed(run, Some(walked)).unwrap();
        }
        let expected = visits.counts.into_inner().unwrap();
        assert!(expected.iter().sum::<u32>() > 0);
        assert_eq!(record.visits, expected);
    }

    /// A writer that accepts `n` writes, then fails as a full disk does.
    struct FullAfter {
        n: usize,
        lines: Vec<u8>,
    }

    impl Write for FullAfter {
        fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
            if self.n == 0 {
                return Err(std::io::Error::from_raw_os_error(28));
            }
            self.n -= 1;
            self.lines.extend_from_slice(buf);
            Ok(buf.len())
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }

    fn jobs(n: usize) -> Vec<Job> {
        (0..n)
            .map(|subject| Job {
                env: "maze1-edge".into(),
                strategy: Strategy::Gaussian,
                subject,
            })
            .collect()
    }

    fn fake(job: &Job) -> SubjectRecord {
        SubjectRecord {
            env: job.env.clone(),
            strategy: job.strategy.name().into(),
            subject: job.subject,
            seed: job.subject as u64,
            runs: vec![],
            decisions: 0,
            perimeter_decisions: 0,
            explore_decisions: 0,
            exploit_decisions: 0,
            explore_choice_decisions: 0,
            explore_perimeter_decisions: 0,
            first_run_perimeter: None,
            visits: vec![],
            width: 0,
            height: 0,
            firings: 0,
        }
    }

    #[test]
    fn the_first_failed_write_stops_the_workers_and_is_reported_once() {
        let todo = jobs(200);
        let computed = AtomicUsize::new(0);
        let mut sink = FullAfter {
            n: 3,
            lines: Vec::new(),
        };
        let mut kept = Vec::new();
        let err = run_pool(
            &todo,
            2,
            |j| {
                computed.fetch_add(1, Ordering::Relaxed);
                std::thread::sleep(std::time::Duration::from_millis(2));
                Ok(fake(j))
            },
            &mut sink,
            Path::new("out/subjects.jsonl"),
            |r| kept.push(r),
        )
        .expect_err("the disk is full");
        let text = err.to_string();
        assert!(text.starts_with("out/subjects.jsonl: "), "{text}");
        assert_eq!(text.matches("os error 28").count(), 1, "{text}");
        assert!(std::error::Error::source(&err).is_none(), "printed once");
        assert!(!err.is_bad_input());
        // The three written records are the ones reported as finished…
        assert_eq!(kept.len(), 3);
        let written = String::from_utf8(sink.lines).unwrap();
        assert_eq!(written.lines().count(), 3);
        // …and the workers stopped at once instead of running all 200: the
        // four the writer took, two waiting in the channel and one in hand
        // per worker at most, however the threads were scheduled.
        let n = computed.load(Ordering::Relaxed);
        assert!(
            n <= 4 + 2 + 2,
            "{n} subjects computed after the disk was full"
        );
    }

    #[test]
    fn a_failed_subject_stops_the_workers() {
        let todo = jobs(100);
        let computed = AtomicUsize::new(0);
        let err = run_pool(
            &todo,
            2,
            |j| {
                computed.fetch_add(1, Ordering::Relaxed);
                if j.subject == 5 {
                    Err(ReplicateError::Settings("boom".into()))
                } else {
                    std::thread::sleep(std::time::Duration::from_millis(2));
                    Ok(fake(j))
                }
            },
            &mut Vec::new(),
            Path::new("x"),
            |_| {},
        )
        .expect_err("fails");
        assert_eq!(err.to_string(), "boom");
        assert!(computed.load(Ordering::Relaxed) < 30);
    }

    #[test]
    fn threads_zero_means_all_cores_and_absurd_counts_are_refused() {
        assert!(resolve_threads(0).unwrap() >= 1);
        assert_eq!(resolve_threads(3).unwrap(), 3);
        let e = resolve_threads(100_000).unwrap_err().to_string();
        assert!(e.contains("at most 256"), "{e}");
    }
}
