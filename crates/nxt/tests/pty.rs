//! The real Bluetooth framing over a real pseudo-terminal: BtSerial against
//! the served emulated brick, and against a fake brick that misbehaves.
//! Timeouts here are failure guards only; nothing asserts on durations.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::Duration;

use nxt::protocol::{frame_bt, Deframer, OutputMode};
use nxt::pty::{serve, Pty};
use nxt::{
    Brick, BtSerial, EmulatedBrick, LinkPolicy, NxtConfig, NxtError, NxtRobot, Physical, StaticBody,
};
use robot::{Color, MotionCommand, Robot, Touch};

/// Pseudo-terminal numbers are reused as soon as one is closed, so a test
/// whose robot reconnects by path after its brick went away could reach
/// another test's brick. The tests here therefore take turns.
fn one_at_a_time() -> std::sync::MutexGuard<'static, ()> {
    static PTYS: std::sync::Mutex<()> = std::sync::Mutex::new(());
    PTYS.lock().unwrap_or_else(|e| e.into_inner())
}

/// The product's link policy with a reply timeout generous enough for a
/// loaded machine: these bricks do answer, and a reply more than the
/// default 1 s late must not fail a test whose subject is not the timeout.
fn patient() -> LinkPolicy {
    LinkPolicy {
        timeout: Duration::from_secs(10),
        ..LinkPolicy::default()
    }
}

struct Served {
    path: std::path::PathBuf,
    stop: Arc<AtomicBool>,
    thread: JoinHandle<EmulatedBrick<StaticBody>>,
}

fn serve_brick(sensors: [Physical; 4]) -> Served {
    let pty = Pty::open().expect("pty");
    let path = pty.path().to_path_buf();
    let stop = Arc::new(AtomicBool::new(false));
    let s = stop.clone();
    let thread = std::thread::spawn(move || {
        let mut brick = EmulatedBrick::new(StaticBody::new(sensors));
        serve(&mut brick, &pty, &s, |_| {}).expect("serve");
        brick
    });
    Served { path, stop, thread }
}

impl Served {
    fn finish(self) -> EmulatedBrick<StaticBody> {
        self.stop.store(true, Ordering::Release);
        self.thread.join().expect("server thread")
    }
}

#[test]
fn nxt_robot_over_bluetooth_framing() {
    let _turn = one_at_a_time();
    let served = serve_brick([
        Physical::Touch { pressed: false },
        Physical::Touch { pressed: true },
        Physical::Floor(Color::Yellow),
        Physical::Sonar { cm: 64 },
    ]);
    let link = BtSerial::open(&served.path).expect("open pty slave");
    let config = NxtConfig {
        link: patient(),
        ..NxtConfig::default()
    };
    let mut robot = NxtRobot::connect(link, config).expect("connect");
    assert_eq!(
        robot.touch().unwrap(),
        Touch {
            left: false,
            right: true
        }
    );
    assert_eq!(robot.color().unwrap(), Color::Yellow);
    assert_eq!(robot.distance_cm().unwrap(), 64);
    robot.command(MotionCommand::Forward).unwrap();
    // Make sure the brick has seen the motor command before dropping.
    robot.with_brick(|b| b.battery_mv()).unwrap();
    drop(robot);
    let mut brick = served.finish();
    for p in 0..3 {
        let s = brick.output_setting(p).unwrap();
        assert_eq!(s.power, 0, "motor {p} stopped on drop");
        assert!(s.mode.contains(OutputMode::BRAKE));
    }
}

#[test]
fn garbage_on_the_line_is_survived() {
    let _turn = one_at_a_time();
    let served = serve_brick([Physical::Nothing; 4]);
    let mut brick = Brick::with_policy(BtSerial::open(&served.path).unwrap(), patient());
    assert_eq!(brick.battery_mv().unwrap(), 8123);
    {
        use std::io::Write;
        let mut raw = std::fs::OpenOptions::new()
            .write(true)
            .open(&served.path)
            .unwrap();
        // An impossible length prefix, then a frame the brick ignores
        // (a reply telegram is never answered).
        raw.write_all(&[0xFF, 0xFF, 0x13, 0x37]).unwrap();
        raw.write_all(&frame_bt(&[0x02, 0x0B, 0x00, 0x00, 0x00]))
            .unwrap();
    }
    // The brick resynchronises; the client retries if a request was lost.
    assert_eq!(brick.battery_mv().unwrap(), 8123);
    assert_eq!(brick.keep_alive().unwrap(), 600_000);
    drop(brick);
    served.finish();
}

/// A fake brick that answers every request with `reply(request)`.
fn fake_brick(reply: fn(&[u8]) -> Vec<u8>) -> (std::path::PathBuf, Arc<AtomicBool>) {
    let pty = Pty::open().unwrap();
    let path = pty.path().to_path_buf();
    let stop = Arc::new(AtomicBool::new(false));
    let s = stop.clone();
    std::thread::spawn(move || {
        let mut d = Deframer::new();
        let mut buf = [0u8; 256];
        while !s.load(Ordering::Relaxed) {
            let n = pty
                .read_timeout(&mut buf, Duration::from_millis(20))
                .unwrap();
            d.push(&buf[..n]);
            while let Some(Ok(t)) = d.next_telegram() {
                let r = reply(&t);
                if !r.is_empty() {
                    pty.write_all(&r).unwrap();
                }
            }
        }
    });
    (path, stop)
}

/// One retry, no reconnect, and [`patient`]'s timeout, since these fake
/// bricks do answer.
fn quick() -> LinkPolicy {
    LinkPolicy {
        retries: 1,
        reconnects: 0,
        ..patient()
    }
}

#[test]
fn a_truncated_frame_is_a_typed_error() {
    let _turn = one_at_a_time();
    // Battery reply with 1 of its 2 data bytes.
    let (path, stop) = fake_brick(|_| frame_bt(&[0x02, 0x0B, 0x00, 0xBB]));
    let mut b = Brick::with_policy(BtSerial::open(&path).unwrap(), quick());
    match b.battery_mv() {
        Err(NxtError::Truncated {
            expected: 5,
            got: 4,
            ..
        }) => {}
        other => panic!("{other:?}"),
    }
    stop.store(true, Ordering::Relaxed);
}

#[test]
fn a_zero_length_prefix_is_a_framing_error() {
    let _turn = one_at_a_time();
    let (path, stop) = fake_brick(|_| vec![0x00, 0x00, 0x02]);
    let mut b = Brick::with_policy(BtSerial::open(&path).unwrap(), quick());
    match b.battery_mv() {
        Err(NxtError::Framing(m)) => assert!(m.contains("length prefix 0"), "{m}"),
        other => panic!("{other:?}"),
    }
    stop.store(true, Ordering::Relaxed);
}

#[test]
fn a_wrong_opcode_and_an_error_status_over_the_pty() {
    let _turn = one_at_a_time();
    let (path, stop) = fake_brick(|t| match t[1] {
        0x0B => frame_bt(&[0x02, 0x0D, 0x00, 0xC0, 0x27, 0x09, 0x00]),
        _ => frame_bt(&[0x02, t[1], 0xEC]),
    });
    let mut b = Brick::with_policy(BtSerial::open(&path).unwrap(), quick());
    match b.battery_mv() {
        Err(NxtError::WrongOpcode {
            expected: 0x0B,
            got: 0x0D,
        }) => {}
        other => panic!("{other:?}"),
    }
    let e = b.keep_alive().unwrap_err();
    assert_eq!(e.status(), Some(nxt::Status::NO_ACTIVE_PROGRAM));
    stop.store(true, Ordering::Relaxed);
}

#[test]
fn a_reply_that_never_comes_times_out() {
    let _turn = one_at_a_time();
    // A pseudo-terminal nobody answers on.
    let pty = Pty::open().unwrap();
    let policy = LinkPolicy {
        timeout: Duration::from_millis(200),
        ..quick()
    };
    let mut b = Brick::with_policy(BtSerial::open(pty.path()).unwrap(), policy);
    match b.firmware_version() {
        Err(NxtError::Timeout { opcode: 0x88, .. }) => {}
        other => panic!("{other:?}"),
    }
    // A no-reply command still goes out (the stop, for instance).
    b.stop_all_motors().unwrap();
    let mut buf = [0u8; 64];
    let mut got = Vec::new();
    while got.len() < 2 * (2 + 2) + 14 {
        let n = pty.read_timeout(&mut buf, Duration::from_secs(5)).unwrap();
        assert!(n > 0, "nothing arrived");
        got.extend_from_slice(&buf[..n]);
    }
    // Two tries of GET FIRMWARE VERSION, then the stop on all ports.
    assert_eq!(&got[..8], &[2, 0, 0x01, 0x88, 2, 0, 0x01, 0x88]);
    assert_eq!(
        &got[8..],
        &[12, 0, 0x80, 0x04, 0xFF, 0, 0x07, 1, 0, 0x20, 0, 0, 0, 0]
    );
}

#[test]
fn a_link_lost_mid_run_is_a_typed_error_and_the_robot_does_not_panic() {
    let _turn = one_at_a_time();
    let served = serve_brick([
        Physical::Touch { pressed: false },
        Physical::Touch { pressed: false },
        Physical::Floor(Color::White),
        Physical::Sonar { cm: 30 },
    ]);
    let policy = LinkPolicy {
        timeout: Duration::from_millis(300),
        ..LinkPolicy::default()
    };
    let config = NxtConfig {
        link: policy,
        ..NxtConfig::default()
    };
    let mut robot = NxtRobot::connect(BtSerial::open(&served.path).unwrap(), config).unwrap();
    robot.command(MotionCommand::Forward).unwrap();
    // The brick goes away (the server ends and its pseudo-terminal closes).
    drop(served.finish());
    let e = robot.touch().unwrap_err();
    assert!(matches!(e, robot::RobotError::Link(_)), "{e:?}");
    // Stopping over a dead link reports an error rather than panicking.
    let _ = robot.emergency_stop();
    drop(robot);
}
