//! `cognav navigate`: one simulated subject of the paper's experiment, or
//! the same model on a real brick.

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;

use anyhow::Context;
use navigation::{ModelSource, Settings, Strategy, SubjectConfig};

use crate::exit::bad_input;
use crate::out::outln;

/// One subject: the maze, the strategy, the model and its settings, the
/// seed and the time (`navigate` and `view` take the same).
#[derive(clap::Args, Clone)]
pub struct SubjectArgs {
    /// A maze file, or a built-in environment (maze1-edge, maze1-center,
    /// maze2-edge, maze2-center).
    #[arg(long)]
    pub maze: String,
    /// The strategy (crates/navigation/src/strategy.rs).
    #[arg(long, value_enum, default_value_t = Strategy::Gaussian)]
    pub strategy: Strategy,
    /// The model file (default: the bundled models/navigation.lisp).
    #[arg(long, value_name = "FILE")]
    pub model: Option<PathBuf>,
    /// Set a parameter: an ACT-R parameter (`:egs=0.5`) or a navigation
    /// parameter (`explore-scale=120`; docs/navigation.md lists them).
    /// Repeatable.
    #[arg(long = "set", value_name = "NAME=VALUE")]
    pub set: Vec<String>,
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// ACT-R time in seconds.
    #[arg(long, default_value_t = 4000.0)]
    pub time: f64,
}

impl SubjectArgs {
    /// The maze and the subject's settings; bad input if any is wrong.
    pub fn subject(&self) -> anyhow::Result<(Arc<maze::Maze>, SubjectConfig)> {
        let (model, settings) = model_and_settings(self.model.as_deref(), &self.set)?;
        if !(self.time > 0.0 && self.time.is_finite()) {
            return Err(bad_input(format!(
                "--time must be a positive number of seconds, not {}",
                self.time
            )));
        }
        if self.time > navigation::MAX_TIME_S {
            return Err(bad_input(format!(
                "--time {} is beyond the limit of {} s (a subject keeps about 0.5 KB per simulated second: docs/cli.md)",
                self.time,
                navigation::MAX_TIME_S
            )));
        }
        let maze = Arc::new(load_maze(&self.maze)?);
        let mut config = SubjectConfig::new(self.strategy, self.seed);
        config.model = model;
        config.settings = settings;
        config.time_s = self.time;
        Ok((maze, config))
    }
}

#[derive(clap::Args)]
pub struct NavigateArgs {
    #[command(flatten)]
    pub subject: SubjectArgs,
    /// Print the ACT-R trace.
    #[arg(long)]
    pub trace: bool,
    /// Draw the maze with the first and the last completed run's path.
    #[arg(long, value_name = "OUT")]
    pub svg: Option<PathBuf>,
    /// Write every completed run's walked path into this file as the run
    /// ends, in the format `cognav maze render --path` reads (a comment
    /// names each run).
    #[arg(long, value_name = "FILE")]
    pub paths: Option<PathBuf>,
    /// Save the run's event log (trace, poses, buffers, memory, utilities,
    /// runs) for `cognav view RUN` (docs/view.md).
    #[arg(long, value_name = "RUN")]
    pub save: Option<PathBuf>,
    /// Run on a real brick instead of the simulator: a serial device
    /// (`/dev/rfcomm0`, the emulator's pseudo-terminal) or `usb` / `usb:N`,
    /// as `nxt probe --port` takes; model time is paced to the wall clock
    /// and the run ends at the goal (see docs/nxt.md).
    #[arg(long, value_name = "DEVICE")]
    pub nxt: Option<String>,
    /// At the end, print on stderr what the simulated subject keeps: its chunks,
    /// those in declarative memory, those holding slots, and the slot
    /// values (docs/cli.md, "What a subject keeps per simulated second").
    #[arg(long)]
    pub memory: bool,
    /// With --nxt: how long to wait for each of the brick's replies, in
    /// milliseconds, before the request is retried (as `nxt probe
    /// --timeout-ms`).
    #[arg(long, default_value_t = 1000, value_name = "MS", requires = "nxt")]
    pub link_timeout_ms: u64,
}

pub fn load_maze(spec: &str) -> anyhow::Result<maze::Maze> {
    Ok(crate::input::load_maze(spec)?.0)
}

/// The model (`--model`, default the bundled one) and the `--set`s: bad
/// input if either is wrong.
pub fn model_and_settings(
    model: Option<&std::path::Path>,
    set: &[String],
) -> anyhow::Result<(Arc<ModelSource>, Settings)> {
    let model = match model {
        Some(path) => Arc::new(ModelSource::from_file(path).map_err(bad_input)?),
        None => navigation::bundled(),
    };
    let settings = Settings::parse(set.iter().map(String::as_str))
        .map_err(|e| bad_input(format!("--set: {e}")))?;
    Ok((model, settings))
}

/// The file of a run's event log (`--save`), made before the run so that
/// an unwritable path fails at once, not after it.
pub fn create_log(path: &std::path::Path) -> anyhow::Result<std::fs::File> {
    std::fs::File::create(path).with_context(|| format!("cannot write {}", path.display()))
}

/// Write a run's event log into its file.
pub fn save_log(
    path: &std::path::Path,
    file: std::fs::File,
    log: &navigation::RunLog,
) -> anyhow::Result<()> {
    log.write_to(std::io::BufWriter::new(file))
        .with_context(|| format!("cannot write {}", path.display()))
}

pub fn run(args: NavigateArgs) -> anyhow::Result<ExitCode> {
    let (maze, mut config) = args.subject.subject()?;
    let strategy = config.strategy;
    config.trace = args.trace;
    if args.nxt.is_some() {
        return crate::cmd_navigate_nxt::run(&args, maze, config);
    }
    let about = format!(
        "navigate --maze {} --strategy {strategy} --seed {} --time {}",
        args.subject.maze, args.subject.seed, args.subject.time
    );
    let watch = crate::navigate_watch::NavigateWatch::new(args.paths.as_deref(), &about)?;
    config.observer = Some(watch.clone());
    config.clock = Some(watch.clock.clone());
    config.paths_kept = navigation::PathsKept::FirstAndLast;
    // The trace is progress enough.
    let progress = (!args.trace).then(|| watch.progress(args.subject.time));
    let output = crate::out::engine_output();
    let written = output.status();
    let result = match &args.save {
        Some(path) => {
            let file = create_log(path)?;
            let recorded = navigation::record_subject(maze.clone(), &config, output);
            drop(progress);
            let (result, log) = recorded?;
            save_log(path, file, &log)?;
            result
        }
        None => {
            let result = navigation::run_subject(maze.clone(), &config, output);
            drop(progress);
            result?
        }
    };
    crate::out::check(&written)?;
    if args.memory {
        use std::io::Write as _;
        let _ = writeln!(
            std::io::stderr(),
            "memory: {} chunks, {} in declarative memory, {} holding slots, {} slot values",
            result.chunks,
            result.dm_chunks,
            result.holding_slots,
            result.slot_values
        );
    }
    // The picture first: a closed or full stdout must not lose it.
    if let Some(out) = &args.svg {
        let first = "run 1".to_string();
        let last = format!("run {}", result.runs.len());
        let mut paths: Vec<(&maze::PathRecorder, &str, &str)> = Vec::new();
        if let Some(p) = result.paths.first() {
            paths.push((p, "#e15759", &first));
        }
        if result.paths.len() > 1 {
            if let Some(p) = result.paths.last() {
                paths.push((p, "#4e79a7", &last));
            }
        }
        std::fs::write(out, maze::draw::svg_paths(&maze, &paths))
            .with_context(|| format!("cannot write {}", out.display()))?;
    }
    outln!(
        "# {} subject, strategy {}, seed {}, {} s of ACT-R time",
        maze.name(),
        strategy,
        config.seed,
        config.time_s
    )?;
    outln!(
        "{:>4} {:>12} {:>12} {:>10} {:>8}",
        "run",
        "start (s)",
        "goal (s)",
        "walked cm",
        "PAO"
    )?;
    for r in &result.runs {
        outln!(
            "{:>4} {:>12.3} {:>12.3} {:>10.0} {:>8.1}",
            r.index,
            r.start_s,
            r.goal_s,
            r.walked_cm,
            r.pao
        )?;
    }
    if result.runs.is_empty() {
        outln!("(no run reached the goal in the time given)")?;
    }
    Ok(ExitCode::SUCCESS)
}
