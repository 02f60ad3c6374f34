//! Compile once, run many: a model file is compiled once for each body it
//! loads with ([`actr_engine::Engine::compile`]), and each simulated
//! subject runs a copy of it bound to its own robot and host state
//! ([`actr_engine::Engine::instantiate`]), instead of evaluating the file
//! again (a replication runs 1 200 subjects). The copy is the model as the
//! file left it — the subject's settings and seed are applied to it after,
//! as after a load — so a subject runs as it would from the file.

use std::sync::{Arc, Mutex};

use actr_engine::{CompiledModel, Engine, Model, Output};
use maze::{Maze, SimConfig, SimRobot};

use crate::{host, NavError, SubjectConfig};

/// What a load depends on besides the file: the maze and the simulator
/// (the touch module asks the robot at load whether it can change, and
/// plans its polling by the answer), and whether the trace prints.
struct Key {
    maze: Arc<Maze>,
    sim: SimConfig,
    quiet: bool,
}

impl Key {
    fn matches(&self, other: &Key) -> bool {
        (Arc::ptr_eq(&self.maze, &other.maze) || self.maze == other.maze)
            && self.sim == other.sim
            && self.quiet == other.quiet
    }
}

/// The most compiled models a source keeps (a replication has one per
/// environment).
const KEPT: usize = 8;

/// A model source's compiled models, by the body they were loaded with;
/// `None`: the file does not compile once (it defines several models, say),
/// so it is loaded for each subject.
#[derive(Default)]
pub(crate) struct Templates(Mutex<Vec<(Key, Option<CompiledModel>)>>);

impl std::fmt::Debug for Templates {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let n = self.0.lock().map_or(0, |t| t.len());
        write!(f, "Templates({n} compiled)")
    }
}

impl Templates {
    /// The subject's model in `engine` (the subject's registrations, no
    /// model yet): a copy of the file compiled for this body, compiled now
    /// if it is the first subject with it.
    pub(crate) fn load<'e>(
        &self,
        engine: &'e mut Engine,
        maze: &Arc<Maze>,
        sim: &SimConfig,
        config: &SubjectConfig,
    ) -> Result<&'e mut Model, NavError> {
        let key = Key {
            maze: maze.clone(),
            sim: sim.clone(),
            quiet: engine.options.quiet,
        };
        // Held while a copy is made (a fraction of a load): a template is
        // not shared between threads otherwise.
        let mut kept = self.0.lock().unwrap_or_else(|e| e.into_inner());
        let i = match kept.iter().position(|(k, _)| k.matches(&key)) {
            Some(i) => i,
            None => {
                if kept.len() == KEPT {
                    kept.remove(0);
                }
                let compiled = compile(&key, config);
                kept.push((key, compiled));
                kept.len() - 1
            }
        };
        if let Some(compiled) = &kept[i].1 {
            return Ok(engine.instantiate(compiled)?);
        }
        drop(kept);
        engine.load_forms(config.model.forms())?;
        engine
            .model_mut()
            .ok_or_else(|| NavError::Setup("the model file defines no model".into()))
    }
}

/// The file compiled with a body of its own (a robot at the start, host
/// state no subject uses); `None` if it does not compile once — then every
/// subject loads it, and meets its load error if it has one. A file that
/// runs its model while it loads is not compiled once: the run would move
/// the template's robot, not the subject's.
fn compile(key: &Key, config: &SubjectConfig) -> Option<CompiledModel> {
    let sim = Arc::new(Mutex::new(SimRobot::with_config(
        key.maze.clone(),
        key.sim.clone(),
    )));
    let state = Arc::new(Mutex::new(host::NavState::new(key.maze.clone(), None)));
    let p = &config.settings.nav;
    let mut engine = crate::engine_for(sim, &state, p, config.strategy, Output::sink());
    engine.options.quiet = key.quiet;
    engine
        .compile(config.model.forms())
        .ok()
        .filter(|c| c.model().events() == 0)
}
