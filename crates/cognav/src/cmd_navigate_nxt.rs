//! `cognav navigate --nxt DEVICE`: the navigation model on a brick (real,
//! or the emulator's pseudo-terminal).
//!
//! * Safety: every catchable signal and any panic stop the motors first
//!   (`nxt::safety`); every drive command carries a tacho limit, so a lost
//!   link cannot leave the motors running (docs/nxt.md).
//! * Truth: a robot failure (a lost link) ends the run with exit status 1
//!   and says whether the brick confirmed the emergency stop. The figures
//!   printed are what is known on a brick: the times, and the distance
//!   driven as the wheels' rotation counters measure it (odometry). PAO
//!   needs the path in maze cells, which a brick does not know: "–".
//! * Progress: a bar on standard error (run, model time, distance driven),
//!   when standard error is a terminal.

use std::process::ExitCode;
use std::sync::{Arc, Mutex, MutexGuard};

use anyhow::Context;
use navigation::SubjectConfig;
use nxt::{NxtConfig, NxtRobot, Transport};
use robot::{Color, Millis, MotionCommand, MotionState, Robot, Touch};

use crate::cmd_navigate::NavigateArgs;
use crate::exit::bad_input;
use crate::out::outln;

type Brick = NxtRobot<Box<dyn Transport>>;

/// What the run has shown so far, for the progress bar and the report.
#[derive(Default)]
struct Watch {
    now_ms: Millis,
    odometer_cm: f64,
    /// The first robot failure.
    failure: Option<String>,
    /// The outcome of the emergency stop after a failure.
    stop: Option<Result<(), String>>,
}

/// The brick as the model drives it, noting failures and stop outcomes.
struct Watched {
    robot: Brick,
    watch: Arc<Mutex<Watch>>,
}

fn lock<T: ?Sized>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|p| p.into_inner())
}

impl Watched {
    fn note<T>(&mut self, r: robot::Result<T>) -> robot::Result<T> {
        let mut w = lock(&self.watch);
        w.now_ms = self.robot.now();
        w.odometer_cm = self.robot.odometer_cm();
        if let Err(e) = &r {
            w.failure.get_or_insert_with(|| e.to_string());
        }
        r
    }
}

impl Robot for Watched {
    fn command(&mut self, motion: MotionCommand) -> robot::Result<()> {
        let r = self.robot.command(motion);
        self.note(r)
    }
    fn motion(&mut self) -> robot::Result<MotionState> {
        let r = self.robot.motion();
        self.note(r)
    }
    fn touch(&mut self) -> robot::Result<Touch> {
        let r = self.robot.touch();
        self.note(r)
    }
    fn color(&mut self) -> robot::Result<Color> {
        let r = self.robot.color();
        self.note(r)
    }
    fn distance_cm(&mut self) -> robot::Result<u8> {
        let r = self.robot.distance_cm();
        self.note(r)
    }
    fn advance_to(&mut self, now: Millis) -> robot::Result<()> {
        let r = self.robot.advance_to(now);
        self.note(r)
    }
    fn now(&self) -> Millis {
        self.robot.now()
    }
    fn emergency_stop(&mut self) -> robot::Result<()> {
        let r = self.robot.emergency_stop();
        lock(&self.watch).stop = Some(r.as_ref().map(|_| ()).map_err(|e| e.to_string()));
        r
    }
}

/// The progress bar (standard error, a terminal only): the run, the model
/// time and the distance driven by odometry. A brick subject has one run:
/// it ends at the goal.
fn progress(watch: Arc<Mutex<Watch>>, time_s: f64) -> crate::progress::Ticker {
    let total_ms = (time_s * 1000.0) as u64;
    crate::progress::Ticker::start(total_ms, move || {
        let (now, cm) = {
            let w = lock(&watch);
            (w.now_ms, w.odometer_cm)
        };
        let time = crate::progress::model_time(now, total_ms);
        (now, format!("run 1, {time}, driven {cm:.0} cm"))
    })
}

/// How far the wheels may turn on their own once the link is gone.
fn safety_note(config: &NxtConfig) -> String {
    let deg = config.drive_limit_deg;
    let cm = config.geometry.wheel_degrees_for_distance(1.0);
    format!(
        "the brick's own safety ends a drive after at most {deg}° of wheel rotation ({:.1} cm)",
        f64::from(deg) / cm
    )
}

pub fn run(
    args: &NavigateArgs,
    maze: Arc<maze::Maze>,
    mut config: SubjectConfig,
) -> anyhow::Result<ExitCode> {
    let device = args.nxt.as_deref().unwrap_or_default();
    if args.svg.is_some() || args.paths.is_some() {
        return Err(bad_input(
            "--svg and --paths need the simulator's path; a brick's path in the maze is not known",
        ));
    }
    config.real_time = true;
    let log_file = args
        .save
        .as_deref()
        .map(crate::cmd_navigate::create_log)
        .transpose()?;
    let link = crate::cmd_nxt::open_link("--nxt", device)?;
    let describe = link.describe();
    let defaults = NxtConfig::default();
    let nxt_config = NxtConfig {
        link: nxt::LinkPolicy {
            timeout: std::time::Duration::from_millis(args.link_timeout_ms.max(1)),
            ..defaults.link
        },
        ..defaults
    };
    let robot = NxtRobot::connect(link, nxt_config)
        .with_context(|| format!("cannot connect to the brick on {describe}"))?;
    let handle = robot.stop_handle();
    nxt::safety::stop_on_signals(handle.clone()).context("cannot install the signal handler")?;
    nxt::safety::stop_on_panic(handle);

    let watch = Arc::new(Mutex::new(Watch::default()));
    let watched = Arc::new(Mutex::new(Watched {
        robot,
        watch: watch.clone(),
    }));
    let shared: actr_robot::SharedRobot = watched.clone();
    // The trace is progress enough.
    let progress = (!config.trace).then(|| progress(watch.clone(), config.time_s));
    let output = crate::out::engine_output();
    let written = output.status();
    let result = match &args.save {
        // The same run, with its event log (poses dead-reckoned).
        Some(_) => {
            navigation::record_with_robot(maze.clone(), shared, None, "robot", &config, output)
                .map(|(r, log)| (r, Some(log)))
        }
        None => navigation::run_with_robot(maze.clone(), shared, None, &config, output)
            .map(|r| (r, None)),
    };
    drop(progress);

    // Whatever happened, the motors stop now; the brick must confirm it.
    let mut w = lock(&watched);
    let failed = lock(&watch).failure.clone();
    let final_stop = w.robot.emergency_stop();
    let odometer = if failed.is_none() && final_stop.is_ok() {
        w.robot.read_odometer_cm().ok()
    } else {
        None
    };
    drop(w);
    let earlier = lock(&watch).stop.clone();
    let stop = StopReport::new(&final_stop, earlier, &nxt_config);
    // The log first: whatever follows, what was recorded is kept.
    let result = match result {
        Ok((r, Some(log))) => {
            if let (Some(path), Some(file)) = (&args.save, log_file) {
                if let Err(e) = crate::cmd_navigate::save_log(path, file, &log) {
                    crate::out::errln!("{}", stop.text);
                    return Err(e);
                }
            }
            Ok(r)
        }
        Ok((r, None)) => Ok(r),
        Err(e) => Err(e),
    };
    // A closed or full standard output ends the run (nobody reads its
    // trace): the motors are stopped above; say so, and exit as every
    // command does on a closed pipe.
    if let Err(e) = crate::out::check(&written) {
        crate::out::errln!("{}", stop.text);
        return Err(e.into());
    }
    let result = match result {
        Ok(r) => r,
        Err(e) => {
            crate::out::errln!("{}", stop.text);
            return Err(e.into());
        }
    };
    let header = format!(
        "# {} on the brick at {describe}, strategy {}, seed {}, at most {} s of ACT-R time \
         paced to the wall clock",
        maze.name(),
        config.strategy,
        config.seed,
        config.time_s
    );
    print_runs(&header, &result.runs, odometer, failed.is_some())?;
    if let Some(failure) = failed {
        crate::out::errln!("error: the run ended on a robot failure: {failure}");
        crate::out::errln!("{}", stop.text);
        return Ok(ExitCode::from(1));
    }
    if !stop.confirmed {
        crate::out::errln!("error: {}", stop.text);
        return Ok(ExitCode::from(1));
    }
    Ok(ExitCode::SUCCESS)
}

/// What is known on a brick: the times, and the distance driven by odometry
/// (a brick subject has one run, so the whole odometer is that run's).
fn print_runs(
    header: &str,
    runs: &[navigation::RunRecord],
    odometer: Option<f64>,
    failed: bool,
) -> anyhow::Result<()> {
    outln!("{header}")?;
    outln!(
        "{:>4} {:>12} {:>12} {:>10} {:>8}",
        "run",
        "start (s)",
        "goal (s)",
        "driven cm",
        "PAO"
    )?;
    for r in runs {
        let driven = match odometer {
            Some(cm) if runs.len() == 1 => format!("{cm:.0}"),
            _ => "–".to_string(),
        };
        outln!(
            "{:>4} {:>12.3} {:>12.3} {:>10} {:>8}",
            r.index,
            r.start_s,
            r.goal_s,
            driven,
            "–"
        )?;
    }
    if runs.is_empty() {
        let why = if failed {
            "before the robot failed"
        } else {
            "in the time given"
        };
        outln!("(no run reached the goal {why})")?;
    }
    outln!(
        "# driven cm: straight driving measured by the wheels' rotation counters (odometry); \
         PAO needs the path in maze cells, which a brick does not know"
    )?;
    Ok(())
}

/// Whether the brick confirmed that the motors are stopped, in words.
struct StopReport {
    confirmed: bool,
    text: String,
}

impl StopReport {
    /// Confirmed if the brick confirmed the stop after a failure
    /// (`earlier`) or at the end: after a failure the run ends, so no motor
    /// command follows that stop.
    fn new(
        last: &robot::Result<()>,
        earlier: Option<Result<(), String>>,
        config: &NxtConfig,
    ) -> StopReport {
        let confirmed = last.is_ok() || matches!(earlier, Some(Ok(())));
        // Worded as nxt::safety words it: on a closed pipe the SIGPIPE
        // handler and this path race to say it, and either may win.
        let text = if confirmed {
            "the motors were stopped (the brick confirmed it)".to_string()
        } else {
            let why = match (last, &earlier) {
                (Err(e), _) => e.to_string(),
                (Ok(()), Some(Err(e))) => e.clone(),
                _ => String::new(),
            };
            format!(
                "the stop was NOT confirmed ({why}); {}",
                safety_note(config)
            )
        };
        StopReport { confirmed, text }
    }
}
