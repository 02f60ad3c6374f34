//! Compile once, run many: a model file compiled once
//! ([`Engine::compile`]) and copied for each subject
//! ([`Engine::instantiate`]) runs exactly as the file loaded afresh, and
//! each copy's modules keep to their own host state.

use std::sync::{Arc, Mutex};

use actr_engine::{BufferDef, BufferId, EngineError, Kernel, Module, ModuleId, Request};
use actr_engine::{CompiledModel, Engine, Output};
use actr_reader::Sexpr;

/// A file's forms, split before its first top-level `run`: what is
/// compiled, and what each copy then executes.
fn split_at_run(source: &str) -> (Vec<Sexpr>, Vec<Sexpr>) {
    let mut forms = actr_reader::read_all(source).expect("the model reads");
    let head = |f: &Sexpr| {
        f.as_list()
            .and_then(|l| l.first())
            .and_then(Sexpr::as_symbol)
            .map(str::to_string)
    };
    let at = forms
        .iter()
        .position(|f| head(f).is_some_and(|h| h.starts_with("RUN")))
        .unwrap_or(forms.len());
    let rest = forms.split_off(at);
    (forms, rest)
}

/// Trace and warnings of the forms executed by `engine`.
fn outcome(
    engine: impl FnOnce(Output) -> Result<Engine, EngineError>,
    rest: &[Sexpr],
) -> Result<(String, String), String> {
    let (out, trace, warnings) = Output::capture();
    let mut e = engine(out).map_err(|e| e.to_string())?;
    e.load_forms(rest).map_err(|e| e.to_string())?;
    Ok((trace.text(), warnings.text()))
}

fn copy_of(compiled: &CompiledModel) -> impl FnOnce(Output) -> Result<Engine, EngineError> + '_ {
    move |out| {
        let mut e = Engine::new(out);
        e.instantiate(compiled)?;
        Ok(e)
    }
}

#[test]
fn every_kit_model_runs_the_same_from_a_copy() {
    let dir = format!(
        "{}/../../tests/conformance/models",
        env!("CARGO_MANIFEST_DIR")
    );
    let mut copied = 0;
    for entry in std::fs::read_dir(&dir).expect("the kit's models") {
        let path = entry.expect("a directory entry").path();
        let source = std::fs::read_to_string(&path).expect("a model file");
        let (compiled_forms, rest) = split_at_run(&source);
        let fresh = outcome(
            |out| {
                let mut e = Engine::new(out);
                e.load_forms(&compiled_forms)?;
                Ok(e)
            },
            &rest,
        );
        let compiled = match Engine::new(Output::sink()).compile(&compiled_forms) {
            Ok(c) => c,
            // Files of several models are loaded, not compiled once.
            Err(e) if e.to_string().contains("models, not one") => continue,
            Err(e) => {
                assert!(fresh.is_err(), "{}: {e}", path.display());
                continue;
            }
        };
        copied += 1;
        for i in 0..2 {
            assert_eq!(
                outcome(copy_of(&compiled), &rest),
                fresh,
                "{}: copy {i}",
                path.display()
            );
        }
    }
    assert!(copied >= 40, "only {copied} kit models were compiled once");
}

/// A module bound to host state: it logs the time of each request to its
/// host's log, and counts requests itself (state a copy starts from).
struct Logger {
    log: Arc<Mutex<Vec<u64>>>,
    requests: u32,
}

impl Module for Logger {
    fn name(&self) -> &str {
        "LOGGER"
    }
    fn buffers(&self) -> Vec<BufferDef> {
        vec![BufferDef::new("logger")]
    }
    fn request(
        &mut self,
        k: &mut Kernel,
        _me: ModuleId,
        _buffer: BufferId,
        _request: &Request,
    ) -> Result<(), EngineError> {
        self.requests += 1;
        self.log
            .lock()
            .unwrap()
            .push(k.now() + u64::from(self.requests));
        Ok(())
    }
    fn copy_from(&mut self, template: &dyn Module) -> bool {
        match template.as_any().downcast_ref::<Logger>() {
            Some(t) => {
                // The template's state, this instance's host.
                self.requests = t.requests;
                true
            }
            None => false,
        }
    }
    actr_engine::module_any!();
}

fn logging_engine(log: &Arc<Mutex<Vec<u64>>>, out: Output) -> Engine {
    let mut e = Engine::new(out);
    let log = log.clone();
    e.register_module(Box::new(move || {
        Box::new(Logger {
            log: log.clone(),
            requests: 0,
        })
    }));
    e
}

const LOGGING: &str = "
(clear-all)
(define-model logging
  (sgp :esc t :trace-detail low)
  (chunk-type step n)
  (define-chunks (g isa step n 0) (g2 isa step n 1))
  (p ask =goal> n 0 ?logger> state free ==> +logger> isa step n 1 =goal> n 1)
  (p ask-again =goal> n 1 ==> +logger> isa step n 2 =goal> n 2)
  (goal-focus g))
";

#[test]
fn each_copy_drives_its_own_host_state() {
    let forms = actr_reader::read_all(LOGGING).unwrap();
    let template_log = Arc::new(Mutex::new(Vec::new()));
    let compiled = logging_engine(&template_log, Output::sink())
        .compile(&forms)
        .expect("compiles");
    let logs: Vec<Arc<Mutex<Vec<u64>>>> = (0..2).map(|_| Arc::default()).collect();
    for log in &logs {
        let mut e = logging_engine(log, Output::sink());
        e.instantiate(&compiled).expect("a copy").run(1.0);
    }
    assert!(
        template_log.lock().unwrap().is_empty(),
        "the template never runs"
    );
    for log in &logs {
        assert_eq!(
            *log.lock().unwrap(),
            vec![51, 102],
            "each copy logs its own requests"
        );
    }
}

#[test]
fn a_copy_needs_the_options_and_modules_it_was_compiled_with() {
    let forms = actr_reader::read_all(LOGGING).unwrap();
    let log = Arc::new(Mutex::new(Vec::new()));
    let compiled = logging_engine(&log, Output::sink())
        .compile(&forms)
        .unwrap();
    let mut quiet = logging_engine(&log, Output::sink());
    quiet.options.quiet = true;
    assert!(quiet.instantiate(&compiled).is_err(), "other options");
    assert!(
        Engine::new(Output::sink()).instantiate(&compiled).is_err(),
        "without the logger module"
    );
    let mut twice = logging_engine(&log, Output::sink());
    twice.instantiate(&compiled).unwrap();
    assert!(
        twice.instantiate(&compiled).is_err(),
        "one model per engine"
    );
}

#[test]
fn a_module_that_cannot_be_copied_is_refused_at_compile_time() {
    /// No `copy_from`: not copyable.
    struct Plain;
    impl Module for Plain {
        fn name(&self) -> &str {
            "PLAIN"
        }
        actr_engine::module_any!();
    }
    let mut e = Engine::new(Output::sink());
    e.register_module(Box::new(|| Box::new(Plain)));
    let forms = actr_reader::read_all("(clear-all) (define-model m (sgp :esc t))").unwrap();
    let err = e.compile(&forms).err().expect("refused");
    assert!(err.to_string().contains("cannot be copied"), "{err}");
}
