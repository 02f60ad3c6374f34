//! The remote test kit end to end: `cognav serve` runs, the Python client
//! of `python/cognav_actr` drives complete experiments in the tutorial's
//! style (`python/experiments/`), and each experiment's results and trace
//! equal those of the same experiment written here in Rust against the
//! engine directly (same seed, same calls, same trace).
//!
//! Needs `python3`; without it the tests say so and pass, in CI (`CI` set)
//! they fail.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use actr_engine::{Engine, Model, Output, Signal, Task, TaskContext, WindowId, WindowSpec};
use serde_json::{json, Value as Json};

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn python_available() -> bool {
    let ok = Command::new("python3")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    if !ok {
        assert!(
            std::env::var_os("CI").is_none(),
            "python3 is needed for the remote test kit in CI"
        );
        eprintln!("python3 not found: the remote test kit did not run");
    }
    ok
}

/// `cognav serve` on a free port; stopped when dropped.
struct Served {
    child: Child,
    port: u16,
    _dir: PathBuf,
}

impl Served {
    fn start(name: &str) -> Served {
        let dir = std::env::temp_dir().join(format!("cognav-kit-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let child = Command::new(env!("CARGO_BIN_EXE_cognav"))
            .args(["serve", "--port", "0", "--quiet", "--discovery-dir"])
            .arg(&dir)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("cognav serve starts");
        let port_file = dir.join("act-r-port-num.txt");
        let start = Instant::now();
        let port = loop {
            if let Some(p) = std::fs::read_to_string(&port_file)
                .ok()
                .and_then(|t| t.parse().ok())
            {
                break p;
            }
            assert!(start.elapsed() < Duration::from_secs(30), "no port file");
            std::thread::sleep(Duration::from_millis(20));
        };
        Served {
            child,
            port,
            _dir: dir,
        }
    }

    /// Run an experiment script of `python/experiments` against the server;
    /// its JSON report.
    fn run_python(&self, script: &str, args: &[&str]) -> Json {
        let out = Command::new("python3")
            .arg(repo().join("python/experiments").join(script))
            .arg(self.port.to_string())
            .args(args)
            .output()
            .expect("python3 runs");
        assert!(
            out.status.success(),
            "{script} failed: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        serde_json::from_slice(&out.stdout).unwrap_or_else(|e| {
            panic!(
                "{script} printed no JSON report ({e}): {}",
                String::from_utf8_lossy(&out.stdout)
            )
        })
    }
}

impl Drop for Served {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

// ----- the same experiments, in process --------------------------------------

#[derive(Clone, Default)]
struct Shared(Arc<Mutex<Vec<u8>>>);

impl Write for Shared {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.0.lock().unwrap().extend_from_slice(buf);
        Ok(buf.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

type Presses = Arc<Mutex<Vec<(String, u64)>>>;

/// The task of the in-process experiments: records each key with its time
/// (as the Python scripts' output-key monitors do); for the letter demo it
/// clears the window inside the callback, for the paired associates it
/// rewards the first key of a test trial (10 for the expected digit).
struct KeyTask {
    presses: Presses,
    clear: Option<WindowId>,
    expected: Expected,
}

type Expected = Arc<Mutex<Option<String>>>;

impl Task for KeyTask {
    fn signal(&mut self, tc: &mut TaskContext, signal: Signal) {
        if let Signal::Key(key) = signal {
            let mut presses = self.presses.lock().unwrap();
            presses.push((key.to_string(), tc.now_ms()));
            if let Some(w) = self.clear {
                tc.clear_window(w);
            }
            if presses.len() == 1 {
                if let Some(expected) = self.expected.lock().unwrap().as_deref() {
                    let reward = if expected == key { 10 } else { 0 };
                    tc.trigger_reward(actr_engine::Value::Int(reward));
                }
            }
        }
    }
}

/// A model loaded and reset as `load-act-r-model` and `reset` do, with
/// the window calls the scripts make.
struct InProcess {
    engine: Engine,
    trace: Shared,
    presses: Presses,
    expected: Expected,
    task_added: bool,
    window: Option<WindowId>,
    runs: Vec<Json>,
}

impl InProcess {
    fn load(file: &Path) -> InProcess {
        let trace = Shared::default();
        let mut engine = Engine::new(Output::new(
            Box::new(trace.clone()),
            Box::new(trace.clone()),
        ));
        engine
            .load_str(&std::fs::read_to_string(file).unwrap())
            .unwrap();
        let mut p = InProcess {
            engine,
            trace,
            presses: Presses::default(),
            expected: Expected::default(),
            task_added: false,
            window: None,
            runs: Vec::new(),
        };
        p.command("(reset)");
        p
    }

    fn command(&mut self, text: &str) {
        let form = actr_reader::read_all(text).unwrap();
        self.engine.eval_command(&form[0]).unwrap();
    }

    fn model(&mut self) -> &mut Model {
        self.engine.model_mut().unwrap()
    }

    fn random(&mut self, limit: u64) -> u64 {
        self.model().with_task_context(|tc| tc.random(limit))
    }

    fn now(&mut self) -> u64 {
        self.model().with_task_context(|tc| tc.now_ms())
    }

    /// `install-device` of a window with these items.
    fn install_window(&mut self, spec: WindowSpec, items: &[(&str, i64, i64)]) {
        let w = self.model().with_task_context(|tc| {
            let w = tc.open_window(&spec);
            for (text, x, y) in items {
                tc.add_text(w, text, *x, *y, "black");
            }
            w
        });
        self.window = Some(w);
    }

    fn add_text(&mut self, text: &str, x: i64, y: i64) {
        let w = self.window.unwrap();
        self.model()
            .with_task_context(|tc| tc.add_text(w, text, x, y, "black"));
    }

    fn clear(&mut self) {
        let w = self.window.unwrap();
        self.model().with_task_context(|tc| tc.clear_window(w));
    }

    /// `run` (or `run-full-time`): its reply's elapsed ms and event count.
    fn run(&mut self, seconds: f64, full_time: bool, clear_on_key: bool) {
        if !self.task_added {
            let task = KeyTask {
                presses: self.presses.clone(),
                clear: self.window.filter(|_| clear_on_key),
                expected: self.expected.clone(),
            };
            self.model().add_task(Box::new(task));
            self.task_added = true;
        }
        let (t0, e0) = (self.now(), self.model().reference_event_count());
        if full_time {
            self.model().run_full_time(seconds);
        } else {
            self.model().run(seconds);
        }
        let (t1, e1) = (self.now(), self.model().reference_event_count());
        self.runs.push(json!([t1 - t0, e1 - e0]));
    }

    fn trace_lines(&self) -> Vec<String> {
        String::from_utf8(self.trace.0.lock().unwrap().clone())
            .unwrap()
            .lines()
            .map(str::to_string)
            .collect()
    }

    fn take_presses(&mut self) -> Vec<(String, u64)> {
        std::mem::take(&mut *self.presses.lock().unwrap())
    }
}

/// A run reply `[elapsed, events, null]` as `[elapsed ms, events]`.
fn run_replies(report: &Json) -> Vec<Json> {
    report["runs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| {
            let ms = (r[0].as_f64().unwrap() * 1000.0).round() as u64;
            json!([ms, r[1]])
        })
        .collect()
}

fn trace_of(report: &Json) -> Vec<String> {
    report["trace"]
        .as_array()
        .unwrap()
        .iter()
        .map(|l| l.as_str().unwrap().to_string())
        .collect()
}

/// The first line where two traces differ, for a readable failure.
fn assert_same_trace(served: &[String], in_process: &[String]) {
    if let Some(i) =
        (0..served.len().max(in_process.len())).find(|&i| served.get(i) != in_process.get(i))
    {
        panic!(
            "the traces differ at line {}:\n  served:     {:?}\n  in process: {:?}",
            i + 1,
            served.get(i),
            in_process.get(i)
        );
    }
}

fn window(title: &str, width: i64, height: i64) -> WindowSpec {
    WindowSpec {
        title: title.into(),
        x: 300,
        y: 300,
        width,
        height,
    }
}

const LETTERS: [&str; 21] = [
    "B", "C", "D", "F", "G", "H", "J", "K", "L", "M", "N", "P", "Q", "R", "S", "T", "V", "W", "X",
    "Y", "Z",
];

#[test]
fn unit2_style_letter_demo_through_python_equals_the_engine() {
    if !python_available() {
        return;
    }
    let served = Served::start("letter");
    let report = served.run_python("letter.py", &[]);

    let mut p = InProcess::load(&repo().join("python/experiments/letter-model.lisp"));
    let letter = LETTERS[p.random(LETTERS.len() as u64) as usize];
    p.install_window(
        window("Letter recognition", 300, 300),
        &[(letter, 125, 150)],
    );
    p.run(10.0, false, true);
    let presses = p.take_presses();

    assert_eq!(report["letter"], letter);
    // The model read the letter and pressed its key.
    assert_eq!(presses.len(), 1);
    assert_eq!(presses[0].0, letter.to_ascii_lowercase());
    assert_eq!(report["presses"], json!([[presses[0].0, presses[0].1]]));
    assert_eq!(run_replies(&report), p.runs);
    let trace = trace_of(&report);
    assert!(trace
        .iter()
        .any(|l| l.ends_with(&format!("output-key LETTER {}", presses[0].0))));
    assert_same_trace(&trace, &p.trace_lines());
}

const KEY_FOR: [(&str, &str); 2] = [("X", "d"), ("O", "k")];

/// Mean RT of correct responses per letter after a repeat or a switch, as
/// choice.py computes them.
fn choice_means(rows: &[(String, Option<String>, Option<u64>)]) -> Vec<f64> {
    let mut out = Vec::new();
    for (letter, key) in KEY_FOR {
        for repeat in [true, false] {
            let rts: Vec<f64> = rows
                .windows(2)
                .filter(|w| {
                    w[1].0 == letter
                        && w[1].1.as_deref() == Some(key)
                        && (w[0].0 == w[1].0) == repeat
                })
                .map(|w| w[1].2.unwrap() as f64)
                .collect();
            out.push(if rts.is_empty() {
                0.0
            } else {
                rts.iter().sum::<f64>() / rts.len() as f64
            });
        }
    }
    out
}

#[test]
fn choice_experiment_of_many_trials_through_python_equals_the_engine() {
    if !python_available() {
        return;
    }
    const TRIALS: usize = 60;
    let served = Served::start("choice");
    let report = served.run_python("choice.py", &[&TRIALS.to_string()]);

    let mut p = InProcess::load(&repo().join("tests/remote/choice-rt-model.lisp"));
    p.install_window(window("Choice reaction", 400, 300), &[]);
    let mut rows = Vec::new();
    for _ in 0..TRIALS {
        let letter = ["X", "O"][p.random(2) as usize];
        p.clear();
        p.run(0.5, true, false);
        p.add_text(letter, 190, 140);
        let onset = p.now();
        p.take_presses();
        p.run(3.0, false, false);
        let first = p.take_presses().into_iter().next();
        rows.push((
            letter.to_string(),
            first.as_ref().map(|(k, _)| k.clone()),
            first.map(|(_, t)| t - onset),
        ));
    }
    let expected_rows: Vec<Json> = rows.iter().map(|(l, k, rt)| json!([l, k, rt])).collect();
    assert_eq!(report["rows"].as_array().unwrap(), &expected_rows);
    // Every trial answered, and mostly right (the retrieval is noisy but the
    // mappings are strong).
    let correct = rows
        .iter()
        .filter(|(l, k, _)| {
            KEY_FOR
                .iter()
                .any(|(x, y)| x == l && k.as_deref() == Some(*y))
        })
        .count();
    assert!(correct >= TRIALS * 9 / 10, "{correct}/{TRIALS} correct");
    assert_eq!(run_replies(&report), p.runs);
    assert_same_trace(&trace_of(&report), &p.trace_lines());

    // The data comparison the script made through `correlation` and
    // `mean-deviation`: the same means, the reference's single-float
    // statistics.
    let means = choice_means(&rows);
    let served_means: Vec<f64> = report["means"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    assert_eq!(served_means, means);
    let m32: Vec<f32> = means.iter().map(|&m| m as f32).collect();
    let data = [680.0, 760.0, 690.0, 770.0];
    let fit = [
        actr_remote::stats::correlation(&m32, &data),
        actr_remote::stats::mean_deviation(&m32, &data),
    ];
    let served_fit: Vec<f32> = report["fit"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap() as f32)
        .collect();
    assert_eq!(served_fit, fit);
}

const PAIRS: [(&str, &str); 6] = [
    ("lamp", "3"),
    ("fork", "8"),
    ("moss", "1"),
    ("tide", "6"),
    ("bell", "4"),
    ("crow", "9"),
];

/// common.py's shuffle: Fisher-Yates on the model's random stream.
fn shuffle(p: &mut InProcess) -> Vec<(&'static str, &'static str)> {
    let mut items = PAIRS.to_vec();
    for i in (1..items.len()).rev() {
        let j = p.random(i as u64 + 1) as usize;
        items.swap(i, j);
    }
    items
}

#[test]
fn paired_associate_experiment_through_python_equals_the_engine() {
    if !python_available() {
        return;
    }
    const ROUNDS: u64 = 3;
    let served = Served::start("paired");
    let report = served.run_python("paired.py", &[&ROUNDS.to_string()]);

    let mut p = InProcess::load(&repo().join("tests/remote/paired-reward-model.lisp"));
    p.install_window(window("Paired associates", 400, 300), &[]);
    let mut rows = Vec::new();
    for block in 1..=ROUNDS {
        for (word, digit) in shuffle(&mut p) {
            p.clear();
            p.add_text(word, 100, 150);
            p.add_text(digit, 250, 150);
            p.command("(mod-focus phase study state start)");
            p.run(2.5, true, false);
        }
        for (word, digit) in shuffle(&mut p) {
            p.clear();
            p.add_text(word, 100, 150);
            p.command("(mod-focus phase test state start)");
            p.take_presses();
            *p.expected.lock().unwrap() = Some(digit.to_string());
            let onset = p.now();
            p.run(3.0, true, false);
            let first = p.take_presses().into_iter().next();
            rows.push(json!([
                block,
                word,
                digit,
                first.as_ref().map(|(k, _)| k.clone()),
                first.map(|(_, t)| t - onset)
            ]));
        }
    }
    assert_eq!(report["rows"].as_array().unwrap(), &rows);
    // Every test trial got a response, and some digit was recalled.
    assert!(rows.iter().all(|r| !r[3].is_null()), "{rows:?}");
    assert!(
        rows.iter().any(|r| r[2] == r[3]),
        "nothing recalled: {rows:?}"
    );
    assert_eq!(run_replies(&report), p.runs);
    assert_same_trace(&trace_of(&report), &p.trace_lines());
}

/// The button task: each click of the model calls the button's action (a
/// client command with the trial as its param) inside the run; the action
/// removes the button and adds the next one; with none left the model's
/// search fails and the run ends before its time.
#[test]
fn button_task_through_python_calls_the_action_on_each_click() {
    if !python_available() {
        return;
    }
    let served = Served::start("button");
    let report = served.run_python("button.py", &[]);
    let clicks = report["clicks"].as_array().expect("clicks");
    let trials: Vec<i64> = clicks.iter().filter_map(|c| c[0].as_i64()).collect();
    assert_eq!(trials, [1, 2, 3, 4], "{report}");
    let times: Vec<i64> = clicks.iter().filter_map(|c| c[1].as_i64()).collect();
    assert!(times.windows(2).all(|w| w[0] < w[1]), "{times:?}");
    let trace = trace_of(&report);
    let presses = trace.iter().filter(|l| l.contains("CLICK-MOUSE")).count();
    assert_eq!(presses, 4, "{trace:#?}");
    assert!(
        trace.iter().any(|l| l.contains("find-loc-failure")),
        "{trace:#?}"
    );
    let elapsed = report["runs"][0][0].as_f64().expect("elapsed");
    assert!(elapsed < 30.0, "{report}");
}
