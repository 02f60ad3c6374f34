//! A choice-reaction experiment written in Rust: a window shows X or O,
//! the model presses "f" for X and "j" for O, the task records each
//! response time and shows the next letter half a second later.
//!
//! `cargo run -p actr-engine --example choice_reaction` prints the trials;
//! the engine's tests run the same experiment (`tests/it/tasks.rs`).

use std::sync::{Arc, Mutex};

use actr_engine::{
    Engine, EngineError, ItemId, Output, Signal, Task, TaskContext, WindowId, WindowSpec,
};

/// The model: attend the letter, read it, press its key.
pub const MODEL: &str = r#"
(clear-all)
(define-model choice
  (sgp :v nil :seed (12 34))
  (chunk-type task state)
  (define-chunks (g isa task state attend))
  (p attend
     =goal> state attend
     =visual-location> kind text
     ?visual> state free
     ==>
     =goal> state read
     +visual> cmd move-attention screen-pos =visual-location)
  (p press-f
     =goal> state read
     =visual> value "X"
     ?manual> state free
     ==>
     =goal> state attend
     +manual> cmd press-key key "f")
  (p press-j
     =goal> state read
     =visual> value "O"
     ?manual> state free
     ==>
     =goal> state attend
     +manual> cmd press-key key "j")
  (goal-focus g))
"#;

/// One trial's result.
#[derive(Clone, Debug, PartialEq)]
pub struct Trial {
    pub stimulus: &'static str,
    pub key: String,
    /// From the letter's onset to the key press, in ms of model time.
    pub rt_ms: u64,
}

/// The experiment: `trials` letters, each shown until a key is pressed.
pub struct ChoiceTask {
    trials: usize,
    window: Option<WindowId>,
    shown: Option<(ItemId, &'static str, u64)>,
    results: Arc<Mutex<Vec<Trial>>>,
}

/// The code of the task's own "next trial" event.
const NEXT_TRIAL: u64 = 1;

impl ChoiceTask {
    pub fn new(trials: usize, results: Arc<Mutex<Vec<Trial>>>) -> ChoiceTask {
        ChoiceTask {
            trials,
            window: None,
            shown: None,
            results,
        }
    }

    fn show_letter(&mut self, task: &mut TaskContext) {
        let Some(w) = self.window else { return };
        // The model's random stream, so the model's :seed fixes the letters.
        let letter = if task.random(2) == 0 { "X" } else { "O" };
        let item = task.add_text(w, letter, 140, 140, "black");
        self.shown = Some((item, letter, task.now_ms()));
    }
}

impl Task for ChoiceTask {
    fn start(&mut self, task: &mut TaskContext) {
        let spec = WindowSpec {
            title: "choice".into(),
            ..WindowSpec::default()
        };
        // Installing the window gives the model its keyboard.
        self.window = Some(task.open_window(&spec));
        self.show_letter(task);
    }

    fn signal(&mut self, task: &mut TaskContext, signal: Signal) {
        match signal {
            Signal::Key(key) => {
                let (Some(w), Some((_, letter, onset))) = (self.window, self.shown.take()) else {
                    return; // a key with no letter on the screen
                };
                task.clear_window(w);
                let mut results = self.results.lock().unwrap_or_else(|e| e.into_inner());
                results.push(Trial {
                    stimulus: letter,
                    key: key.to_string(),
                    rt_ms: task.now_ms() - onset,
                });
                if results.len() < self.trials {
                    task.schedule(500, NEXT_TRIAL);
                }
            }
            Signal::Event(NEXT_TRIAL) => self.show_letter(task),
            _ => {}
        }
    }
}

/// Run the experiment for `trials` trials; the trace goes to `output`.
pub fn run_experiment(trials: usize, output: Output) -> Result<Vec<Trial>, EngineError> {
    let mut engine = Engine::new(output);
    engine.load_str(MODEL)?;
    let results = Arc::new(Mutex::new(Vec::new()));
    let model = engine
        .model_mut()
        .ok_or_else(|| EngineError::Runtime("the model file defines no model".into()))?;
    model.add_task(Box::new(ChoiceTask::new(trials, Arc::clone(&results))));
    model.run(trials as f64 * 2.0);
    let trials = results.lock().unwrap_or_else(|e| e.into_inner()).clone();
    Ok(trials)
}

#[allow(dead_code)] // the tests include this file for `run_experiment`
fn main() -> Result<(), EngineError> {
    for (i, t) in run_experiment(10, Output::sink())?.iter().enumerate() {
        println!(
            "trial {:>2}: {} -> {:<2} {:>4} ms",
            i + 1,
            t.stimulus,
            t.key,
            t.rt_ms
        );
    }
    Ok(())
}
