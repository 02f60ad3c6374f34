//! The navigation model of the paper, run as one simulated subject.
//!
//! The model itself is an ordinary ACT-R model file, `models/navigation.lisp`
//! (bundled at build time, or any file: [`ModelSource`]); it makes every
//! navigation decision with ACT-R's own machinery. This crate gives it:
//! * a body: the robot modules of crate `actr-robot` over a
//!   [`maze::SimRobot`] (or any [`robot::Robot`], e.g. the NXT brick);
//! * the few host commands it calls ([`host::HOST_COMMANDS`]) and the
//!   strategies' utility offsets;
//! * the strategies of the paper ([`strategy`]) and the named parameters
//!   ([`settings`]);
//! * the runner ([`run_subject`]) that records every completed run and,
//!   from declarative memory, every decision; it runs a copy of the model
//!   file compiled once (`compiled.rs`), not the file loaded again.

use std::sync::{Arc, Mutex};

use actr_engine::{Engine, Model, Output};
use maze::{Maze, PathRecorder, SimConfig, SimRobot};

mod compiled;
pub mod host;
pub mod observe;
pub mod record;
pub mod settings;
pub mod source;
pub mod strategy;

pub use host::{Decision, RunRecord, HOST_COMMANDS};
pub use observe::{Clock, ObserverError, PathsKept, SubjectObserver, Walked};
pub use record::{Header, LogError, Record, RunLog};
pub use settings::{NavParams, Settings, SettingsError, NAV_PARAMETERS};
pub use source::{fingerprint, ModelSource, BUNDLED_MODEL};
pub use strategy::{PaperClaim, Setting, Strategy, STRATEGIES};

/// The bundled model file (kept for callers of the old name).
pub const MODEL: &str = BUNDLED_MODEL;

#[derive(Debug, thiserror::Error)]
pub enum NavError {
    #[error("the navigation model: {0}")]
    Model(#[from] actr_engine::EngineError),
    #[error("{path}: {message}")]
    ModelText { path: String, message: String },
    #[error("{0}")]
    Setup(String),
    /// The subject's observer stopped it (e.g. its path file could not be
    /// written).
    #[error(transparent)]
    Observer(ObserverError),
}

/// The longest ACT-R time a subject is run for, in seconds (250 times the
/// paper's 4000 s). A subject's memory grows with its simulated time (about
/// 0.5 KB per second, mostly the chunks its model keeps: docs/cli.md),
/// so a longer run is refused rather than run out of memory.
pub const MAX_TIME_S: f64 = 1.0e6;

/// One simulated subject.
#[derive(Clone, Debug)]
pub struct SubjectConfig {
    pub strategy: Strategy,
    pub seed: u64,
    /// ACT-R time to run, in seconds (the paper: 4000).
    pub time_s: f64,
    /// The model file.
    pub model: Arc<ModelSource>,
    /// Navigation and ACT-R parameters over the defaults.
    pub settings: Settings,
    /// Print the ACT-R trace (to the given output).
    pub trace: bool,
    /// Pace model time to the wall clock (a real robot).
    pub real_time: bool,
    /// Which walked paths the result keeps.
    pub paths_kept: PathsKept,
    /// Told of each completed run while the subject runs (a path file, a
    /// summary of the paths).
    pub observer: Option<Arc<dyn SubjectObserver>>,
    /// Where the model time is stored while the subject runs (a progress
    /// display).
    pub clock: Option<Clock>,
}

impl SubjectConfig {
    pub fn new(strategy: Strategy, seed: u64) -> SubjectConfig {
        SubjectConfig {
            strategy,
            seed,
            time_s: 4000.0,
            model: bundled(),
            settings: Settings::default(),
            trace: false,
            real_time: false,
            paths_kept: PathsKept::All,
            observer: None,
            clock: None,
        }
    }
}

/// The bundled model, parsed once per process.
pub fn bundled() -> Arc<ModelSource> {
    static BUNDLED: std::sync::OnceLock<Arc<ModelSource>> = std::sync::OnceLock::new();
    BUNDLED
        .get_or_init(|| Arc::new(ModelSource::bundled()))
        .clone()
}

/// What one subject did.
#[derive(Clone, Debug)]
pub struct SubjectResult {
    pub strategy: Strategy,
    pub seed: u64,
    /// Completed runs, start to goal, in order.
    pub runs: Vec<RunRecord>,
    /// Every junction decision.
    pub decisions: Vec<Decision>,
    /// Production firings (for speed figures).
    pub firings: u64,
    /// The walked path of each completed run (when recorded), or of the
    /// first and the last ([`SubjectConfig::paths_kept`]).
    pub paths: Vec<PathRecorder>,
    /// The distance computation at each goal: (run, junction signature,
    /// counted steps to the goal).
    pub goal_distances: Vec<(usize, [i64; 4], i64)>,
    /// The model's chunks at the end: all that the engine holds (buffer
    /// copies, visicon features, …) and those in declarative memory. A
    /// subject's memory grows with them (docs/cli.md).
    pub chunks: usize,
    pub dm_chunks: usize,
    /// Of the chunks, those that hold slots of their own (not merged into
    /// a DM chunk, not freed as unreachable), and the slot values all hold.
    pub holding_slots: usize,
    pub slot_values: usize,
}

/// The simulator's settings for a subject.
pub fn sim_config(p: &NavParams) -> SimConfig {
    let mut c = SimConfig::default();
    c.body.speed_cm_s = p.speed_cm_s;
    c.body.turn_deg_s = p.turn_deg_s;
    c
}

/// The experimenter's `restart` on the simulator: the walked path is
/// handed over and the robot is put back at the start, facing its heading.
pub fn restart_at_start(sim: &Arc<Mutex<SimRobot>>, maze: &Arc<Maze>) -> host::Restart {
    let sim = sim.clone();
    let maze = maze.clone();
    Box::new(move || {
        let mut s = sim.lock().unwrap_or_else(|e| e.into_inner());
        let path = s.take_path();
        s.reset_to_start();
        (maze.start_heading().name().to_string(), path)
    })
}

/// Run one simulated subject in a maze with the exact simulator.
pub fn run_subject(
    maze: Arc<Maze>,
    config: &SubjectConfig,
    output: Output,
) -> Result<SubjectResult, NavError> {
    let sim = Arc::new(Mutex::new(SimRobot::with_config(
        maze.clone(),
        sim_config(&config.settings.nav),
    )));
    let shared: actr_robot::SharedRobot = sim.clone();
    let restart = restart_at_start(&sim, &maze);
    let body = sim_config(&config.settings.nav);
    run_observed(
        maze,
        shared,
        Some(restart),
        config,
        output,
        None,
        Some(&body),
    )
}

/// An engine with the robot's modules and the navigation host registered,
/// ready to load a model file (also for `cognav run FILE --robot`).
pub fn engine_for(
    robot: actr_robot::SharedRobot,
    state: &Arc<Mutex<host::NavState>>,
    params: &NavParams,
    strategy: Strategy,
    output: Output,
) -> Engine {
    let mut engine = Engine::new(output);
    let link = actr_robot::RobotLink::new(robot, actr_robot::RobotModulesConfig::default());
    link.register(&mut engine);
    host::register(&mut engine, state);
    host::register_offsets(&mut engine, params, strategy);
    engine
}

/// The strategy's settings, then the user's, on a loaded model.
fn apply_settings(model: &mut Model, config: &SubjectConfig) -> Result<(), NavError> {
    model.set_seed(config.seed);
    let p = &config.settings.nav;
    host::set_goal_constants(model.kernel_mut(), p).map_err(NavError::Setup)?;
    for s in config.strategy.settings(p) {
        match s {
            Setting::Param(n, v) => model.set_parameter(n, &v)?,
            Setting::Production(prod, n, v) => model.set_production_parameter(prod, n, &v)?,
        }
    }
    for (n, v) in &config.settings.actr {
        model.set_parameter(n, v)?;
    }
    Ok(())
}

/// Run the model on any robot (the simulator, or a real brick when
/// `restart` is `None`: then the subject's run ends at the goal).
pub fn run_with_robot(
    maze: Arc<Maze>,
    robot: actr_robot::SharedRobot,
    restart: Option<host::Restart>,
    config: &SubjectConfig,
    output: Output,
) -> Result<SubjectResult, NavError> {
    run_observed(maze, robot, restart, config, output, None, None)
}

/// [`run_subject`], with the run's event log ([`record`]).
pub fn record_subject(
    maze: Arc<Maze>,
    config: &SubjectConfig,
    output: Output,
) -> Result<(SubjectResult, RunLog), NavError> {
    let sim = Arc::new(Mutex::new(SimRobot::with_config(
        maze.clone(),
        sim_config(&config.settings.nav),
    )));
    let shared: actr_robot::SharedRobot = sim.clone();
    let restart = restart_at_start(&sim, &maze);
    record_with_robot(maze, shared, Some(restart), "simulator", config, output)
}

/// [`run_with_robot`], with the run's event log ([`record`]); `kind`
/// names the robot in the log's header.
pub fn record_with_robot(
    maze: Arc<Maze>,
    robot: actr_robot::SharedRobot,
    restart: Option<host::Restart>,
    kind: &str,
    config: &SubjectConfig,
    output: Output,
) -> Result<(SubjectResult, RunLog), NavError> {
    let estimated = robot
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .pose()
        .is_none();
    let mut recorder = record::Recorder::new(&maze, config, kind, estimated);
    let robot = recorder.tap_robot(robot, &maze, &config.settings.nav);
    let output = recorder.tap_output(output, config.trace);
    let result = run_observed(maze, robot, restart, config, output, Some(&recorder), None)?;
    Ok((result, recorder.finish()))
}

/// Run a subject; `body`: the simulator's settings when the robot is a
/// fresh `SimRobot` at the start, which lets the subject run a copy of the
/// model compiled once for that body ([`compiled`]) — a robot of another
/// kind, or one a recorder taps, loads the file.
fn run_observed(
    maze: Arc<Maze>,
    robot: actr_robot::SharedRobot,
    restart: Option<host::Restart>,
    config: &SubjectConfig,
    output: Output,
    recorder: Option<&record::Recorder>,
    body: Option<&SimConfig>,
) -> Result<SubjectResult, NavError> {
    let mut nav = host::NavState::new(maze.clone(), restart);
    nav.observer = config.observer.clone();
    nav.paths_kept = config.paths_kept;
    let state = Arc::new(Mutex::new(nav));
    let robot = observe::observed(robot, config.clock.as_ref());
    let mut engine = engine_for(robot, &state, &config.settings.nav, config.strategy, output);
    // A recorder reads the trace, so the engine prints it (to the
    // recorder, and on only if asked).
    engine.options.quiet = !config.trace && recorder.is_none();
    let model = match body {
        Some(body) => config
            .model
            .templates
            .load(&mut engine, &maze, body, config)?,
        None => {
            engine.load_forms(config.model.forms())?;
            engine
                .model_mut()
                .ok_or_else(|| NavError::Setup("the model file defines no model".into()))?
        }
    };
    apply_settings(model, config)?;
    model.set_real_time(config.real_time);
    // Nothing here looks up a chunk by a name it read in the trace, and
    // the host keeps only DM chunks: the model may give back what the
    // robot's views leave behind (docs/cli.md).
    model.free_unreachable_chunks();
    if let Some(r) = recorder {
        r.watch(model, &state);
    }
    model.run(config.time_s);
    let firings = model.firings();
    let store = model.kernel().chunks();
    let (chunks, dm_chunks) = (store.len(), model.kernel().dm().len());
    let (holding_slots, slot_values) = (store.holding_slots(), store.slot_values());
    let decisions = host::decisions(model.kernel());
    let mut st = state.lock().unwrap_or_else(|e| e.into_inner());
    if let Some(e) = st.observer_error.take() {
        return Err(NavError::Observer(e));
    }
    Ok(SubjectResult {
        strategy: config.strategy,
        seed: config.seed,
        runs: std::mem::take(&mut st.runs),
        decisions,
        firings,
        paths: std::mem::take(&mut st.paths),
        goal_distances: std::mem::take(&mut st.goal_distances),
        chunks,
        dm_chunks,
        holding_slots,
        slot_values,
    })
}
