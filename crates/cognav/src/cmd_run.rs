//! `cognav run FILE`: load an ACT-R model file and execute its forms,
//! printing what ACT-R prints (trace and output on stdout, warnings on
//! stderr).

use std::path::PathBuf;
use std::process::ExitCode;

use actr_engine::{Engine, Level, Output};
use anyhow::Context;

use crate::exit::bad_input;

#[derive(clap::Args)]
pub struct RunArgs {
    /// The model file (Lisp, as ACT-R loads it).
    pub file: PathBuf,
    /// Override the model's :trace-detail (low, medium or high).
    #[arg(long, value_name = "LEVEL")]
    pub trace_detail: Option<String>,
    /// Silence the trace (model output and warnings still print).
    #[arg(short, long)]
    pub quiet: bool,
    /// Give the model the robot's modules (nxt-motor, nxt-visual,
    /// nxt-distance, nxt-touched) and the navigation host commands, on the
    /// simulator in this maze (a built-in environment or a maze file).
    #[arg(long, value_name = "MAZE")]
    pub robot: Option<String>,
    /// After loading, run the model for this many seconds of ACT-R time
    /// (for files without a `run` form of their own, such as
    /// models/navigation.lisp).
    #[arg(long, value_name = "SECONDS")]
    pub time: Option<f64>,
}

pub fn run(args: RunArgs) -> anyhow::Result<ExitCode> {
    let bytes = std::fs::read(&args.file)
        .with_context(|| format!("cannot read {}", args.file.display()))?;
    let source = match String::from_utf8(bytes) {
        Ok(s) => s,
        Err(e) => {
            let good = &e.as_bytes()[..e.utf8_error().valid_up_to()];
            let text = String::from_utf8_lossy(good);
            let line = text.matches('\n').count() + 1;
            let col = text.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
            return Err(bad_input(format!(
                "{}:{line}:{col}: the file is not UTF-8 text (invalid byte here)",
                args.file.display()
            )));
        }
    };
    let mut engine = match &args.robot {
        None => Engine::new(Output::stdio()),
        Some(spec) => robot_engine(spec)?,
    };
    if let Some(d) = &args.trace_detail {
        let level = Level::from_name(&d.to_ascii_uppercase()).ok_or_else(|| {
            bad_input(format!(
                "--trace-detail must be low, medium or high, not {d}"
            ))
        })?;
        engine.options.trace_detail = Some(level);
    }
    engine.options.quiet = args.quiet;
    engine.load_str(&source).map_err(|e| {
        let text = e.to_string();
        let robot_model = text.contains("NXT-") || text.contains("utility-offset function");
        let hint = if args.robot.is_none() && robot_model {
            " (this model uses the robot's modules: run it with --robot MAZE, or use `cognav navigate`)"
        } else {
            ""
        };
        bad_input(format!("{}:{e}{hint}", args.file.display()))
    })?;
    if let Some(t) = args.time {
        if !(t > 0.0 && t.is_finite()) {
            return Err(bad_input(format!(
                "--time must be a positive number of seconds, not {t}"
            )));
        }
        let model = engine
            .model
            .as_mut()
            .ok_or_else(|| bad_input(format!("{} defines no model to run", args.file.display())))?;
        model.run(t);
    }
    Ok(ExitCode::SUCCESS)
}

/// An engine with the robot's modules over the simulator in a maze, and
/// the navigation host commands.
fn robot_engine(spec: &str) -> anyhow::Result<Engine> {
    use std::sync::{Arc, Mutex};
    let maze = Arc::new(crate::cmd_navigate::load_maze(spec)?);
    let params = navigation::NavParams::default();
    let sim = Arc::new(Mutex::new(maze::SimRobot::with_config(
        maze.clone(),
        navigation::sim_config(&params),
    )));
    let restart: navigation::host::Restart = {
        let sim = sim.clone();
        let maze = maze.clone();
        Box::new(move || {
            let mut s = sim.lock().unwrap_or_else(|e| e.into_inner());
            let path = s.take_path();
            s.reset_to_start();
            (maze.start_heading().name().to_string(), path)
        })
    };
    let state = Arc::new(Mutex::new(navigation::host::NavState::new(
        maze,
        Some(restart),
    )));
    Ok(navigation::engine_for(
        sim,
        &state,
        &params,
        navigation::Strategy::Gaussian,
        Output::stdio(),
    ))
}
