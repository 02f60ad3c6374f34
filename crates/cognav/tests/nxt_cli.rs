//! `cognav nxt emulate --pty` and `cognav nxt probe`, end to end: the
//! emulator binary serves a pseudo-terminal, and a real client talks to it —
//! nxt-python (an independent implementation of the protocol, installed from
//! PyPI) and our own probe.
//!
//! Timeouts here only guard against a hang; nothing asserts on durations.

use std::io::{BufRead, BufReader, Read};
use std::path::PathBuf;
use std::process::{Child, Command, ExitStatus, Output, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_cognav");

fn repo_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// A running `cognav nxt emulate --pty …`, stopped with SIGINT on drop.
struct Emulator {
    child: Child,
    pty: String,
}

impl Emulator {
    fn start(args: &[&str]) -> Emulator {
        let mut child = Command::new(BIN)
            .args(["nxt", "emulate", "--pty"])
            .args(args)
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("start cognav nxt emulate");
        let stdout = child.stdout.take().unwrap();
        let (tx, rx) = mpsc::channel();
        std::thread::spawn(move || {
            let mut line = String::new();
            let _ = BufReader::new(stdout).read_line(&mut line);
            let _ = tx.send(line);
        });
        let line = rx
            .recv_timeout(Duration::from_secs(60))
            .expect("the emulator printed no first line");
        let pty = line.trim_end().to_string();
        assert!(
            pty.starts_with("/dev/"),
            "first line should be the pty path alone, got {line:?}"
        );
        Emulator { child, pty }
    }

    /// Stop it with SIGINT, as Ctrl-C would; its exit status and stderr.
    fn stop(mut self) -> (ExitStatus, String) {
        let status = interrupt_and_wait(&mut self.child);
        let mut err = String::new();
        if let Some(mut e) = self.child.stderr.take() {
            let _ = e.read_to_string(&mut err);
        }
        std::mem::forget(self);
        (status, err)
    }
}

fn interrupt_and_wait(child: &mut Child) -> ExitStatus {
    let _ = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status();
    let deadline = Instant::now() + Duration::from_secs(30);
    loop {
        if let Some(s) = child.try_wait().expect("wait") {
            return s;
        }
        if Instant::now() > deadline {
            let _ = child.kill();
            return child.wait().expect("wait");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

impl Drop for Emulator {
    fn drop(&mut self) {
        interrupt_and_wait(&mut self.child);
    }
}

/// Run a command to completion, killing it after `guard`.
fn run_guarded(cmd: &mut Command, guard: Duration) -> Output {
    let mut child = cmd
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn");
    let mut out = child.stdout.take().unwrap();
    let mut err = child.stderr.take().unwrap();
    let t_out = std::thread::spawn(move || {
        let mut s = Vec::new();
        let _ = out.read_to_end(&mut s);
        s
    });
    let t_err = std::thread::spawn(move || {
        let mut s = Vec::new();
        let _ = err.read_to_end(&mut s);
        s
    });
    let deadline = Instant::now() + guard;
    let status = loop {
        if let Some(s) = child.try_wait().expect("wait") {
            break s;
        }
        if Instant::now() > deadline {
            let _ = child.kill();
            panic!("{cmd:?} did not finish within {guard:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    Output {
        status,
        stdout: t_out.join().unwrap(),
        stderr: t_err.join().unwrap(),
    }
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// Whether python3 can import nxt-python. When CI is set, a missing module
/// fails the test; elsewhere the test says so and is skipped.
fn nxt_python_available() -> bool {
    let ok = Command::new("python3")
        .args(["-c", "import nxt, nxt.backend.devfile, nxt.locator"])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .map(|s| s.success())
        .unwrap_or(false);
    if !ok {
        let msg = "python3 cannot import nxt-python: run `python3 -m pip install nxt-python` \
                   (CI installs it in .ci/run)";
        if std::env::var_os("CI").is_some() {
            panic!("{msg}");
        }
        eprintln!("NOTICE: skipping the nxt-python check: {msg}");
    }
    ok
}

#[test]
#[cfg_attr(
    nxt_python_missing,
    ignore = "nxt-python is not installed (python3 -m pip install nxt-python, then touch crates/cognav/build.rs); required in CI"
)]
fn nxt_python_drives_the_emulated_brick() {
    if !nxt_python_available() {
        return;
    }
    let emu = Emulator::start(&["--floor", "green", "--distance", "42", "--pressed", "left"]);
    let script = repo_root().join("tests/nxt-python/check_emulator.py");
    let out = run_guarded(
        Command::new("python3").arg(&script).arg(&emu.pty).args([
            "--floor",
            "green",
            "--distance",
            "42",
            "--pressed",
            "left",
        ]),
        Duration::from_secs(120),
    );
    let (status, err) = emu.stop();
    assert!(
        out.status.success(),
        "nxt-python check failed ({}):\n{}\n{}\nemulator stderr:\n{err}",
        out.status,
        text(&out.stdout),
        text(&out.stderr)
    );
    assert!(
        text(&out.stdout).contains("checks passed"),
        "{}",
        text(&out.stdout)
    );
    assert!(
        status.success(),
        "emulator exit after SIGINT: {status}\n{err}"
    );
    assert!(err.contains("emulator stopped"), "{err}");
}

#[test]
fn probe_reads_the_emulated_brick() {
    let emu = Emulator::start(&["--floor", "red", "--distance", "77", "--pressed", "right"]);
    let out = run_guarded(
        Command::new(BIN).args(["nxt", "probe", "--port", &emu.pty]),
        Duration::from_secs(60),
    );
    let stdout = text(&out.stdout);
    assert!(out.status.success(), "{stdout}\n{}", text(&out.stderr));
    for line in [
        "brick: NXT (00:16:53:01:02:03)",
        "firmware: 1.29 (protocol 1.124)",
        "battery: 8123 mV",
        "touch left (port 1): released",
        "touch right (port 2): pressed",
        "colour (port 3): red",
        "ultrasonic (port 4): 77 cm",
    ] {
        assert!(stdout.contains(line), "missing {line:?} in:\n{stdout}");
    }
    drop(emu);
}

#[test]
fn probe_with_other_ports() {
    let emu = Emulator::start(&["--ultrasonic", "1", "--left-touch", "4", "--distance", "9"]);
    let out = run_guarded(
        Command::new(BIN).args([
            "nxt",
            "probe",
            "--port",
            &emu.pty,
            "--ultrasonic",
            "1",
            "--left-touch",
            "4",
        ]),
        Duration::from_secs(60),
    );
    let stdout = text(&out.stdout);
    assert!(out.status.success(), "{stdout}\n{}", text(&out.stderr));
    assert!(stdout.contains("ultrasonic (port 1): 9 cm"), "{stdout}");
    assert!(stdout.contains("touch left (port 4): released"), "{stdout}");
}

#[test]
fn emulate_carries_a_maze() {
    let dir = std::env::temp_dir().join(format!("cognav-nxt-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("corridor.maze");
    std::fs::write(
        &file,
        "name: corridor\ncell: 50\n\n+---+---+---+\n| >       G |\n+---+---+---+\n",
    )
    .unwrap();
    let emu = Emulator::start(&["--maze", file.to_str().unwrap()]);
    let out = run_guarded(
        Command::new(BIN).args(["nxt", "probe", "--port", &emu.pty]),
        Duration::from_secs(60),
    );
    let stdout = text(&out.stdout);
    assert!(out.status.success(), "{stdout}\n{}", text(&out.stderr));
    // The robot stands in the corridor facing east: both bumpers free, a
    // colour under it, and the end wall within the corridor's length.
    assert!(stdout.contains("touch left (port 1): released"), "{stdout}");
    assert!(
        stdout.contains("touch right (port 2): released"),
        "{stdout}"
    );
    let cm: u32 = stdout
        .lines()
        .find_map(|l| l.strip_prefix("ultrasonic (port 4): "))
        .and_then(|v| v.strip_suffix(" cm"))
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("no distance in:\n{stdout}"));
    assert!(cm > 0 && cm <= 150, "distance {cm} cm in a 150 cm corridor");
    drop(emu);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_input_exits_with_status_2() {
    let cases: &[&[&str]] = &[
        &["nxt", "emulate"],
        &["nxt", "emulate", "--pty", "--maze", "/nonexistent/maze.txt"],
        &["nxt", "emulate", "--pty", "--floor", "purple"],
        &["nxt", "emulate", "--pty", "--color-sensor", "7"],
        &["nxt", "emulate", "--pty", "--left-motor", "D"],
        &["nxt", "probe", "--port", "/nonexistent/rfcomm0"],
        &["nxt", "probe", "--port", "usb:x"],
    ];
    for args in cases {
        let out = run_guarded(Command::new(BIN).args(*args), Duration::from_secs(30));
        assert_eq!(
            out.status.code(),
            Some(2),
            "{args:?}: {}{}",
            text(&out.stdout),
            text(&out.stderr)
        );
        assert!(
            text(&out.stdout).is_empty(),
            "{args:?} printed {}",
            text(&out.stdout)
        );
    }
}

#[test]
fn probe_of_a_vanished_emulator_fails_cleanly() {
    // Once the emulator has exited its pseudo-terminal is gone. (A device
    // that exists but never answers is tested in crates/nxt/tests/pty.rs.)
    let emu = Emulator::start(&[]);
    let pty = emu.pty.clone();
    let (status, _) = emu.stop();
    assert!(status.success());
    let out = run_guarded(
        Command::new(BIN).args(["nxt", "probe", "--port", &pty, "--timeout-ms", "200"]),
        Duration::from_secs(30),
    );
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stdout));
    assert!(
        !text(&out.stderr).contains("panicked"),
        "{}",
        text(&out.stderr)
    );
}
