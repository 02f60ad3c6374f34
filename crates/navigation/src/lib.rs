//! The navigation model of the paper, run as one simulated subject.
//!
//! The model itself is an ordinary ACT-R model file, `models/navigation.lisp`
//! (compiled into this crate). This crate gives it:
//! * a body: the robot modules of crate `actr-robot` over a
//!   [`maze::SimRobot`] (or any [`robot::Robot`], e.g. the NXT brick);
//! * its Lisp functions ([`host`]): compass arithmetic, the weighing of a
//!   junction's ways, the run's bookkeeping and the rating function;
//! * the three strategies of the paper ([`Strategy`]);
//! * the runner ([`run_subject`]) that records every completed run: when
//!   the goal was reached, the distance walked and its PAO.

use std::sync::{Arc, Mutex};

use actr_engine::{Engine, Output};
use maze::{Maze, PathRecorder, SimConfig, SimRobot};

pub mod host;

pub use host::{Decision, NavParams, RunRecord};

/// The model file.
pub const MODEL: &str = include_str!("../../../models/navigation.lisp");

/// The strategies of the paper's evaluation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Strategy {
    /// A fixed utility bonus: turning right more than going straight,
    /// going straight more than turning left.
    Deterministic,
    /// Equal utilities with utility noise and learning: a reward at the
    /// goal, a penalty at every dead end.
    RandomWalk,
    /// `:utility-offsets` adding `act-r-noise` (s = 0.5) around 4, 2 and 0
    /// for right, straight and left.
    Gaussian,
}

impl Strategy {
    pub const ALL: [Strategy; 3] = [
        Strategy::Deterministic,
        Strategy::RandomWalk,
        Strategy::Gaussian,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Strategy::Deterministic => "deterministic",
            Strategy::RandomWalk => "random",
            Strategy::Gaussian => "gaussian",
        }
    }

    pub fn from_name(name: &str) -> Option<Strategy> {
        match name.to_ascii_lowercase().as_str() {
            "deterministic" | "perimeter" => Some(Strategy::Deterministic),
            "random" | "random-walk" => Some(Strategy::RandomWalk),
            "gaussian" => Some(Strategy::Gaussian),
            _ => None,
        }
    }

    /// The ACT-R commands that set this strategy up after the model file
    /// is loaded (see docs/navigation.md for the reasons of each value).
    pub fn commands(self, p: &NavParams) -> String {
        match self {
            // No activation noise either: the strategy is deterministic, so
            // its counting makes no errors.
            Strategy::Deterministic => "(sgp :ans nil) (spp explore-right :u 2) (spp explore-straight :u 1) (spp explore-left :u 0)".into(),
            Strategy::RandomWalk => format!(
                "(sgp :egs {} :ul t) (spp rate-junctions :reward {}) (spp dead-end :reward {})",
                p.random_egs, p.goal_reward, p.dead_end_reward
            ),
            Strategy::Gaussian => "(sgp :utility-offsets gaussian-perimeter)".into(),
        }
    }
}

impl std::fmt::Display for Strategy {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

#[derive(Debug, thiserror::Error)]
pub enum NavError {
    #[error("the navigation model: {0}")]
    Model(#[from] actr_engine::EngineError),
    #[error("{0}")]
    Setup(String),
}

/// The model file, read once per process.
fn model_forms() -> Result<&'static [actr_reader::Sexpr], NavError> {
    static FORMS: std::sync::OnceLock<Result<Vec<actr_reader::Sexpr>, String>> =
        std::sync::OnceLock::new();
    FORMS
        .get_or_init(|| {
            actr_reader::read_all(MODEL).map_err(|e| format!("models/navigation.lisp:{e}"))
        })
        .as_deref()
        .map_err(|e| NavError::Setup(e.clone()))
}

/// The longest ACT-R time a subject is run for, in seconds (250 times the
/// paper's 4000 s). A subject's memory grows with its simulated time (about
/// 0.3 KB per second, mostly the chunks its model creates: docs/cli.md),
/// so a longer run is refused rather than run out of memory.
pub const MAX_TIME_S: f64 = 1.0e6;

/// One simulated subject.
#[derive(Clone, Debug)]
pub struct SubjectConfig {
    pub strategy: Strategy,
    pub seed: u64,
    /// ACT-R time to run, in seconds (the paper: 4000).
    pub time_s: f64,
    pub params: NavParams,
    /// Print the ACT-R trace (to the given output).
    pub trace: bool,
    /// Pace model time to the wall clock (a real robot).
    pub real_time: bool,
}

impl SubjectConfig {
    pub fn new(strategy: Strategy, seed: u64) -> SubjectConfig {
        SubjectConfig {
            strategy,
            seed,
            time_s: 4000.0,
            params: NavParams::default(),
            trace: false,
            real_time: false,
        }
    }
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
    /// The walked path of each completed run (when recorded).
    pub paths: Vec<PathRecorder>,
    /// The distance computation at each goal: (run, junction signature,
    /// counted steps to the goal).
    pub goal_distances: Vec<(usize, [i64; 4], i64)>,
}

/// Run one simulated subject in a maze with the exact simulator.
pub fn run_subject(
    maze: Arc<Maze>,
    config: &SubjectConfig,
    output: Output,
) -> Result<SubjectResult, NavError> {
    let sim = Arc::new(Mutex::new(SimRobot::with_config(
        maze.clone(),
        SimConfig::default(),
    )));
    let shared: actr_robot::SharedRobot = sim.clone();
    let restart: host::Restart = {
        let sim = sim.clone();
        let maze = maze.clone();
        Box::new(move || {
            let mut s = sim.lock().unwrap_or_else(|e| e.into_inner());
            let path = s.take_path();
            s.reset_to_start();
            (maze.start_heading().name().to_string(), path)
        })
    };
    run_with_robot(maze, shared, Some(restart), config, output)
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
    let mut engine = Engine::new(output);
    engine.options.quiet = !config.trace;
    let link = actr_robot::RobotLink::new(robot, actr_robot::RobotModulesConfig::default());
    link.register(&mut engine);
    let state = Arc::new(Mutex::new(host::NavState::new(
        maze.clone(),
        config.strategy,
        config.params.clone(),
        restart,
    )));
    host::register(&mut engine, &state);
    engine.load_forms(model_forms()?)?;
    // The seed as `(sgp :seed (seed 0))` sets it, but typed: a u64 above
    // i64::MAX is no Lisp fixnum.
    engine
        .model_mut()
        .ok_or_else(|| NavError::Setup("the model file defines no model".into()))?
        .k
        .rng = actr_engine::random::ActrRandom::new(config.seed, 0);
    engine.load_str(&config.strategy.commands(&config.params))?;
    let model = engine
        .model_mut()
        .ok_or_else(|| NavError::Setup("the model file defines no model".into()))?;
    model.real_time = config.real_time;
    model.run(config.time_s);
    let firings = model.procedural.firings;
    let mut st = state.lock().unwrap_or_else(|e| e.into_inner());
    Ok(SubjectResult {
        strategy: config.strategy,
        seed: config.seed,
        runs: std::mem::take(&mut st.runs),
        decisions: std::mem::take(&mut st.all_decisions),
        firings,
        paths: std::mem::take(&mut st.paths),
        goal_distances: std::mem::take(&mut st.goal_distances),
    })
}
