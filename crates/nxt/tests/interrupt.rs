//! Ctrl-C stops the motors: a child process drives an emulated brick over a
//! pseudo-terminal with `stop_on_signals` installed, gets SIGINT, and must
//! leave every motor stopped (power 0, brake) and exit with status 130.
//! The timeouts only guard against a hang.

use std::io::{BufRead, BufReader};
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{mpsc, Arc};
use std::time::{Duration, Instant};

use nxt::protocol::OutputMode;
use nxt::pty::{serve, Pty};
use nxt::{BtSerial, EmulatedBody, EmulatedBrick, NxtConfig, NxtRobot, StaticBody};
use robot::{MotionCommand, Robot};

const CHILD_ENV: &str = "NXT_INTERRUPT_TEST_CHILD";

/// The controller: drive forward, then wait to be interrupted.
fn child(path: &str) -> ! {
    let link = BtSerial::open(path).expect("open pty");
    // A reply timeout generous enough for a loaded machine (the brick does
    // answer; the subject is the signal, not the timeout).
    let config = NxtConfig {
        link: nxt::LinkPolicy {
            timeout: Duration::from_secs(10),
            ..nxt::LinkPolicy::default()
        },
        ..NxtConfig::default()
    };
    let mut robot = NxtRobot::connect(link, config).expect("connect");
    nxt::safety::stop_on_signals(robot.stop_handle()).expect("handler");
    robot.command(MotionCommand::Forward).unwrap();
    // Ready once the brick reports that motor B has turned (on a loaded
    // machine the brick could otherwise see the stop before any turning).
    let started = Instant::now();
    while robot
        .with_brick(|b| b.get_output_state(nxt::protocol::OutputPort::B))
        .unwrap()
        .rotation_count
        == 0
    {
        assert!(
            started.elapsed() < Duration::from_secs(30),
            "motor B never turned"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    // The harness has printed "test … " without a newline before this.
    println!("ready");
    loop {
        std::thread::sleep(Duration::from_millis(50));
    }
}

#[test]
fn ctrl_c_stops_the_motors() {
    if let Ok(path) = std::env::var(CHILD_ENV) {
        child(&path);
    }
    let pty = Pty::open().unwrap();
    let path = pty.path().to_path_buf();
    let stop = Arc::new(AtomicBool::new(false));
    let s = stop.clone();
    let server = std::thread::spawn(move || {
        let mut brick = EmulatedBrick::new(StaticBody::default());
        serve(&mut brick, &pty, &s, |_| {}).unwrap();
        brick
    });

    let mut child = Command::new(std::env::current_exe().unwrap())
        .args([
            "--exact",
            "ctrl_c_stops_the_motors",
            "--nocapture",
            "--test-threads=1",
        ])
        .env(CHILD_ENV, &path)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let out = child.stdout.take().unwrap();
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        for line in BufReader::new(out).lines().map_while(Result::ok) {
            if line.trim_end().ends_with("ready") {
                let _ = tx.send(());
            }
        }
    });
    if rx.recv_timeout(Duration::from_secs(60)).is_err() {
        let _ = child.kill();
        let mut err = String::new();
        use std::io::Read;
        let _ = child.stderr.take().unwrap().read_to_string(&mut err);
        panic!("the controller never got ready:\n{err}");
    }

    let _ = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status();
    let deadline = Instant::now() + Duration::from_secs(30);
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if Instant::now() > deadline {
            let _ = child.kill();
            panic!("the controller did not exit after SIGINT");
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    // The child has exited, so its stop telegram is on the line: serving
    // ends only after reading what was written before `stop` (nxt::pty).
    stop.store(true, Ordering::Release);
    let mut brick = server.join().unwrap();

    assert_eq!(status.code(), Some(130), "exit status after Ctrl-C");
    assert!(
        brick.body_mut().motor(1).tacho != 0,
        "motor B never ran, so the test shows nothing"
    );
    for p in 0..3 {
        let s = brick.output_setting(p).unwrap();
        assert_eq!(s.power, 0, "motor {p} still has power after Ctrl-C");
        assert!(s.mode.contains(OutputMode::BRAKE), "motor {p} not braked");
    }
}
