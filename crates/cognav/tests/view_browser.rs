//! `cognav view` as a browser shows it. The test starts `cognav view` on
//! a subject (a short run in maze 1), loads the page in Debian's headless
//! Chromium over WebDriver (`common/webdriver.rs`), presses play, pauses,
//! steps to the next junction and checks that the trace line, the
//! buffers and the robot's position the page shows are the run's at that
//! step, as a plain replay of the same run's saved log (`navigate --save`)
//! gives them. The screenshot must show a drawing and the page no script
//! error; Ctrl-C stops the server.
//!
//! `COGNAV_VIEW_PNG=FILE` keeps the screenshot (`docs/img/view.png`).
//!
//! Outside CI a missing `chromium` or `chromedriver` makes the browser test
//! report as ignored (build.rs); in CI (`CI` set) it runs and fails.

use std::collections::BTreeMap;
use std::io::{BufRead, BufReader};
use std::os::unix::process::CommandExt;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use navigation::{Record, RunLog};
use serde_json::{json, Value};

#[path = "common/webdriver.rs"]
mod webdriver;
use webdriver::*;

const SUBJECT: [&str; 8] = [
    "--maze",
    "maze1-edge",
    "--seed",
    "3",
    "--time",
    "120",
    "--strategy",
    "gaussian",
];

/// The same subject's log, from `navigate --save`.
fn saved_log(work: &std::path::Path) -> RunLog {
    let path = work.join("run.jsonl");
    let out = Command::new(env!("CARGO_BIN_EXE_cognav"))
        .arg("navigate")
        .args(SUBJECT)
        .arg("--save")
        .arg(&path)
        .output()
        .expect("cognav runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let file = std::fs::File::open(&path).unwrap();
    RunLog::read_from(BufReader::new(file)).expect("the saved log reads")
}

/// Each buffer's chunk (or `failure`) and slots, by name.
type Buffers = BTreeMap<String, (Option<String>, Vec<(String, String)>)>;

/// The trace lines of a log, and after each (by its index) the buffers
/// (chunk, slots) and the model time: a plain replay.
struct Replay {
    lines: Vec<(u64, String)>,
    buffers: Vec<Buffers>,
    poses: Vec<(u64, f64, f64, bool)>,
}

fn replay(log: &RunLog) -> Replay {
    let mut r = Replay {
        lines: Vec::new(),
        buffers: Vec::new(),
        poses: Vec::new(),
    };
    let mut now = Buffers::new();
    for rec in &log.records {
        match rec {
            Record::Trace { t, d, .. } => {
                if !r.lines.is_empty() {
                    r.buffers.push(now.clone());
                }
                r.lines.push((*t, d.clone()));
            }
            Record::Buffer {
                b,
                chunk,
                whole,
                slots,
                failure,
                ..
            } => {
                let e = now.entry(b.clone()).or_default();
                e.0 = if *failure {
                    Some("failure".into())
                } else {
                    chunk.clone()
                };
                if *whole {
                    e.1.clear();
                }
                for (n, v) in slots {
                    let at = e.1.iter().position(|(s, _)| s == n);
                    match (at, v) {
                        (Some(i), Some(v)) => e.1[i].1 = v.clone(),
                        (None, Some(v)) => e.1.push((n.clone(), v.clone())),
                        (Some(i), None) => {
                            e.1.remove(i);
                        }
                        (None, None) => {}
                    }
                }
            }
            Record::Pose { t, x, y, jump, .. } => r.poses.push((*t, *x, *y, *jump)),
            _ => {}
        }
    }
    r.buffers.push(now);
    r
}

impl Replay {
    /// Where the robot is at `t`: between two logged poses, on the line.
    fn pose(&self, t: u64) -> (f64, f64) {
        let i = self.poses.partition_point(|p| p.0 <= t);
        let a = self.poses[i - 1];
        match self.poses.get(i) {
            Some(b) if !b.3 => {
                let f = (t - a.0) as f64 / (b.0 - a.0) as f64;
                (a.1 + f * (b.1 - a.1), a.2 + f * (b.2 - a.2))
            }
            _ => (a.1, a.2),
        }
    }
}

/// The `cognav view` server, stopped with Ctrl-C (SIGINT) at the end.
struct View {
    child: Group,
    url: String,
}

impl View {
    fn start() -> View {
        let mut child = Group(
            Command::new(env!("CARGO_BIN_EXE_cognav"))
                .arg("view")
                .args(SUBJECT)
                .stdin(Stdio::null())
                .stdout(Stdio::piped())
                .stderr(Stdio::inherit())
                .process_group(0)
                .spawn()
                .expect("cognav view starts"),
        );
        let mut first = String::new();
        let stdout = child.0.stdout.take().unwrap();
        BufReader::new(stdout).read_line(&mut first).unwrap();
        let url = first.trim().to_string();
        assert!(
            url.starts_with("http://127.0.0.1:") && url.ends_with('/'),
            "the first line is not the address: {first:?}"
        );
        View { child, url }
    }

    /// Ctrl-C: the server stops, with status 0.
    fn interrupt(mut self) {
        // SAFETY: kill(2) on the child this test started.
        unsafe {
            libc::kill(self.child.0.id() as i32, libc::SIGINT);
        }
        let start = Instant::now();
        loop {
            if let Some(status) = self.child.0.try_wait().unwrap() {
                assert!(status.success(), "cognav view after Ctrl-C: {status}");
                return;
            }
            assert!(
                start.elapsed() < Duration::from_secs(60),
                "cognav view still running 60 s after Ctrl-C"
            );
            std::thread::sleep(Duration::from_millis(50));
        }
    }
}

fn click(browser: &Browser, css: &str) {
    let e = browser.cmd(
        "POST",
        "/element",
        Some(json!({"using": "css selector", "value": css})),
    );
    let id = e
        .as_object()
        .and_then(|o| o.values().next())
        .and_then(Value::as_str)
        .unwrap_or_else(|| panic!("no element {css}: {e}"))
        .to_string();
    browser.cmd("POST", &format!("/element/{id}/click"), Some(json!({})));
}

/// Polls `script` until it returns something `done` accepts.
fn wait_for(browser: &Browser, script: &str, what: &str, done: impl Fn(&Value) -> bool) -> Value {
    let start = Instant::now();
    loop {
        let v = browser.script(script);
        if done(&v) {
            return v;
        }
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "{what}: still {v} after 60 s"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
}

/// The step shown once the page is settled (not playing, no step request
/// in flight, none waiting), else null: `view` and `following` are
/// app.js's own state (crates/viewer/assets/app.js).
const SETTLED: &str = "return !view.playing && !view.busy && !following && view.wanted === null \
     && document.body.dataset.shownStep !== undefined \
     ? Number(document.body.dataset.shownStep) : null";

/// What the page shows: the step, the current trace line, the buffers and
/// the robot, and the errors it collected.
const SHOWN: &str = r#"
const robot = document.getElementById('robot');
const buffers = {};
for (const b of document.querySelectorAll('.buffer[data-buffer]')) {
  buffers[b.dataset.buffer] = {
    head: b.querySelector('h3').textContent,
    slots: Array.from(b.querySelectorAll('tr')).map(tr =>
      Array.from(tr.querySelectorAll('td')).map(td => td.textContent)),
  };
}
const line = document.getElementById('current-line');
return {
  step: Number(document.body.dataset.shownStep),
  line: line ? line.textContent : null,
  buffers,
  robot: [Number(robot.dataset.x), Number(robot.dataset.y)],
  errors: window.__cognavErrors === undefined ? null : window.__cognavErrors,
  status: document.getElementById('status').textContent,
  width: document.documentElement.scrollWidth,
  height: document.documentElement.scrollHeight,
};
"#;

#[test]
#[cfg_attr(
    chromium_missing,
    ignore = "needs Debian's chromium and chromedriver (apt-get install chromium chromium-driver, then touch crates/cognav/build.rs); required in CI"
)]
fn the_page_shows_the_runs_trace_buffers_and_robot_at_the_first_junction() {
    require_tools();
    let work = work_dir("view");
    let log = saved_log(&work);
    let data = replay(&log);
    let view = View::start();
    let browser = Browser::start(&work);
    browser.open_url(&view.url);
    let shown_step = "return document.body.dataset.shownStep === undefined ? null : Number(document.body.dataset.shownStep)";
    wait_for(&browser, shown_step, "the first step shown", |v| {
        v == &json!(0)
    });
    click(&browser, "#play");
    wait_for(&browser, shown_step, "playing", |v| {
        v.as_u64().is_some_and(|s| s > 0)
    });
    click(&browser, "#play"); // pause
    let paused = wait_for(
        &browser,
        "return document.getElementById('play').textContent",
        "paused",
        |v| v.as_str().is_some_and(|s| s.contains("play")),
    );
    assert!(paused.as_str().unwrap().contains("play"));
    // Paused, the page may still finish the step request in flight: wait
    // until none is (then the step shown stays).
    let from = wait_for(&browser, SETTLED, "the page settling after pause", |v| {
        v.is_u64()
    })
    .as_u64()
    .unwrap() as usize;
    click(&browser, "#next-junction");
    // The first junction after the step play reached (on a loaded machine
    // play may have run past the run's first one).
    let expected = (from + 1..data.lines.len())
        .find(|&i| data.lines[i].1 == "PRODUCTION-FIRED SEE-JUNCTION")
        .unwrap_or_else(|| panic!("no junction in the run after step {from}"));
    // The step is marked shown once it is drawn; settled, nothing redraws it.
    wait_for(&browser, SETTLED, "the junction's step", |v| {
        v.as_u64() == Some(expected as u64)
    });
    let shown = browser.script(SHOWN);
    assert_eq!(shown["errors"], json!([]), "{shown}");
    assert_eq!(shown["status"], json!(""), "{shown}");
    assert_eq!(shown["step"], json!(expected));

    // The trace line: its time and text.
    let (t, text) = &data.lines[expected];
    let line = shown["line"].as_str().expect("a current trace line");
    let time = format!("{}.{:03}", t / 1000, t % 1000);
    assert!(
        line.contains(&time) && line.contains(text.as_str()),
        "{line:?} is not {time} {text}"
    );
    // The buffers: every one that holds a chunk, with its slots in order.
    let shown_buffers = shown["buffers"].as_object().unwrap();
    let expected_buffers: Vec<_> = data.buffers[expected]
        .iter()
        .filter(|(_, (chunk, _))| chunk.is_some())
        .collect();
    assert!(!expected_buffers.is_empty());
    assert_eq!(shown_buffers.len(), expected_buffers.len(), "{shown}");
    for (name, (chunk, slots)) in expected_buffers {
        let b = &shown_buffers[name.as_str()];
        assert_eq!(
            b["head"],
            json!(format!("{name}: {}", chunk.as_deref().unwrap())),
            "{name}"
        );
        let want: Vec<Value> = slots.iter().map(|(s, v)| json!([s, v])).collect();
        assert_eq!(b["slots"], json!(want), "{name}");
    }
    let goal = &shown_buffers["GOAL"]["slots"];
    assert!(
        goal.as_array()
            .unwrap()
            .contains(&json!(["STATE", "MEASURE-FRONT"])),
        "{goal}"
    );
    // The robot: where the run's poses put it at that moment (0.1 cm).
    let (x, y) = data.pose(*t);
    let robot = shown["robot"].as_array().unwrap();
    let (rx, ry) = (robot[0].as_f64().unwrap(), robot[1].as_f64().unwrap());
    assert!(
        (rx - x).abs() <= 0.06 && (ry - y).abs() <= 0.06,
        "robot shown at {rx} {ry}, the run has it at {x:.2} {y:.2}"
    );

    // The screenshot: the page as drawn, not empty.
    let (w, h) = (
        shown["width"].as_f64().unwrap().max(1.0),
        shown["height"].as_f64().unwrap().clamp(1.0, 5000.0),
    );
    let png = page_screenshot(&browser, w, h, 1.0);
    let image = decode_png(&png);
    let px = image.pixels(0.0, 0.0, w, h);
    assert!(is_drawn(&px), "the page looks empty: {px:?}");
    if let Some(path) = std::env::var_os("COGNAV_VIEW_PNG") {
        std::fs::write(&path, &png).expect("write the screenshot");
    }
    drop(browser);
    view.interrupt();
    let _ = std::fs::remove_dir_all(&work);
}

#[test]
fn view_refuses_other_than_loopback_and_a_file_that_is_not_a_run() {
    let run = |args: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_cognav"))
            .arg("view")
            .args(args)
            .stdin(Stdio::null())
            .output()
            .expect("cognav runs")
    };
    let o = run(&["--bind", "0.0.0.0", "--maze", "maze1-edge", "--time", "5"]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("--allow-remote"), "{err}");
    let dir = work_dir("view-bad");
    let bad = dir.join("bad.jsonl");
    std::fs::write(&bad, "{\"format\":\"something else\"}\n").unwrap();
    let o = run(&[bad.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("not a cognav run log"), "{err}");
    let o = run(&[bad.to_str().unwrap(), "--maze", "maze1-edge"]);
    assert_eq!(o.status.code(), Some(2), "a run file and a subject at once");
    let o = run(&[]);
    assert_eq!(o.status.code(), Some(2), "neither a run nor a subject");
    let _ = std::fs::remove_dir_all(&dir);
}
