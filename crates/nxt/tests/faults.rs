//! Faults on the link: truncated replies, a wrong echoed opcode, an error
//! status, garbage bytes, a reply that never comes, a lost link. Each gives
//! a typed error, a retry where that is sensible, the motors stopped, and no
//! panic.

use nxt::protocol::{op, OutputMode, Status};
use nxt::{
    Brick, BrickConfig, EmulatedBrick, EmulatorLink, Fault, NxtConfig, NxtError, NxtRobot,
    Physical, Shared, StaticBody,
};
use robot::{Color, MotionCommand, Robot, RobotError};

type Link = Shared<EmulatorLink<StaticBody>>;

fn link() -> Link {
    let body = StaticBody::new([
        Physical::Touch { pressed: false },
        Physical::Touch { pressed: false },
        Physical::Floor(Color::Blue),
        Physical::Sonar { cm: 55 },
    ]);
    let l = Shared::new(EmulatorLink::new(EmulatedBrick::with_config(
        body,
        BrickConfig::default(),
    )));
    l.lock().record = true;
    l
}

/// A robot driving forward, over a link that is then given `fault`.
fn driving() -> (Link, NxtRobot<Link>) {
    let l = link();
    let mut robot = NxtRobot::connect(l.clone(), NxtConfig::default()).unwrap();
    robot.command(MotionCommand::Forward).unwrap();
    assert_eq!(l.lock().brick_mut().output_setting(1).unwrap().power, 50);
    (l, robot)
}

fn assert_motors_stopped(l: &Link) {
    let mut l = l.lock();
    for p in 0..3 {
        let s = l.brick_mut().output_setting(p).unwrap();
        assert_eq!(s.power, 0, "motor {p} still has power");
        assert!(s.mode.contains(OutputMode::BRAKE), "motor {p} not braked");
    }
}

fn count(l: &Link, opcode: u8) -> usize {
    l.lock().sent().iter().filter(|t| t[1] == opcode).count()
}

#[test]
fn a_truncated_reply_is_retried() {
    let l = link();
    let mut b = Brick::new(l.clone());
    l.lock().inject(Fault::Truncate(3));
    assert_eq!(b.battery_mv().unwrap(), 8123);
    assert_eq!(count(&l, op::GET_BATTERY_LEVEL), 2, "sent again once");
}

#[test]
fn truncated_replies_every_time_give_a_typed_error_and_stop_the_motors() {
    let (l, mut robot) = driving();
    l.lock().persistent_fault = Some(Fault::Truncate(10));
    let before = count(&l, op::GET_INPUT_VALUES);
    let e = robot.touch().unwrap_err();
    assert!(matches!(e, RobotError::Link(_)), "{e:?}");
    assert!(e.to_string().contains("truncated"), "{e}");
    assert_eq!(
        count(&l, op::GET_INPUT_VALUES) - before,
        3,
        "one try and two retries"
    );
    assert_motors_stopped(&l);

    let mut b = Brick::new(l.clone());
    match b.get_input_values(nxt::InputPort::S1) {
        Err(NxtError::Truncated {
            opcode: op::GET_INPUT_VALUES,
            expected: 16,
            got: 10,
        }) => {}
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_wrong_echoed_opcode_is_retried_then_reported() {
    let l = link();
    let mut b = Brick::new(l.clone());
    l.lock().inject(Fault::WrongOpcode(op::GET_INPUT_VALUES));
    assert_eq!(b.keep_alive().unwrap(), 600_000);

    let (l, mut robot) = driving();
    l.lock().persistent_fault = Some(Fault::WrongOpcode(0x42));
    let e = robot.distance_cm().unwrap_err();
    assert!(e.to_string().contains("echoes opcode 0x42"), "{e}");
    assert_motors_stopped(&l);
}

#[test]
fn an_error_status_is_typed_and_not_retried() {
    let l = link();
    let mut b = Brick::new(l.clone());
    l.lock().inject(Fault::Status(0xBD));
    let e = b.battery_mv().unwrap_err();
    assert_eq!(e.status(), Some(Status::REQUEST_FAILED));
    assert_eq!(
        e.to_string(),
        "brick answered GETBATTERYLEVEL with status 0xBD: request failed (e.g. file not found)"
    );
    assert_eq!(count(&l, op::GET_BATTERY_LEVEL), 1, "a refusal is final");

    let (l, mut robot) = driving();
    l.lock().inject(Fault::Status(0xC0));
    let e = robot.color().unwrap_err();
    assert!(matches!(e, RobotError::Device(_)), "{e:?}");
    assert!(
        e.to_string()
            .contains("0xC0: data contains out-of-range values"),
        "{e}"
    );
    assert_motors_stopped(&l);
}

#[test]
fn garbage_bytes_are_retried_then_reported() {
    let l = link();
    let mut b = Brick::new(l.clone());
    l.lock()
        .inject(Fault::Garbage(vec![0xFF, 0x00, 0x13, 0x37]));
    assert_eq!(b.battery_mv().unwrap(), 8123);

    let (l, mut robot) = driving();
    l.lock().persistent_fault = Some(Fault::Garbage(b"\x55\xAA hello".to_vec()));
    let e = robot.touch().unwrap_err();
    assert!(e.to_string().contains("not a reply telegram"), "{e}");
    assert_motors_stopped(&l);
    // And empty garbage.
    l.lock().persistent_fault = Some(Fault::Garbage(vec![]));
    let mut b = Brick::new(l.clone());
    assert!(matches!(
        b.battery_mv(),
        Err(NxtError::Truncated { got: 0, .. })
    ));
}

#[test]
fn a_reply_that_never_comes_times_out_and_is_retried() {
    let l = link();
    let mut b = Brick::new(l.clone());
    l.lock().inject(Fault::Drop);
    assert_eq!(b.battery_mv().unwrap(), 8123);
    assert_eq!(count(&l, op::GET_BATTERY_LEVEL), 2);

    let (l, mut robot) = driving();
    l.lock().persistent_fault = Some(Fault::Drop);
    let e = robot.distance_cm().unwrap_err();
    assert!(matches!(e, RobotError::Link(_)), "{e:?}");
    assert!(
        e.to_string().contains("no reply to LSWRITE within 1000 ms"),
        "{e}"
    );
    // The stop is sent without asking for a reply, so it still arrives.
    assert_motors_stopped(&l);
}

#[test]
fn a_lost_link_is_reopened() {
    let (l, mut robot) = driving();
    l.lock().inject(Fault::Disconnect);
    assert_eq!(robot.color().unwrap(), Color::Blue);
    assert!(l.lock().is_up());
}

#[test]
fn a_link_lost_for_good_gives_a_link_error_without_panic() {
    let (l, mut robot) = driving();
    l.lock().inject(Fault::DisconnectForever);
    let e = robot.touch().unwrap_err();
    assert!(matches!(e, RobotError::Link(_)), "{e:?}");
    assert!(e.to_string().contains("link"), "{e}");
    // Nothing more can reach the brick; every call fails cleanly.
    assert!(robot.command(MotionCommand::Stop).is_err());
    assert!(robot.emergency_stop().is_err());
    drop(robot);
}

#[test]
fn a_motor_command_with_an_error_status_stops_the_motors() {
    let l = link();
    let config = NxtConfig {
        confirm_motor_commands: true,
        ..NxtConfig::default()
    };
    let mut robot = NxtRobot::connect(l.clone(), config).unwrap();
    robot.command(MotionCommand::Forward).unwrap();
    l.lock().inject(Fault::Status(0xC0));
    // The command's first request (reading the motors before the new
    // motion) gets the error status.
    let e = robot.command(MotionCommand::Backward).unwrap_err();
    assert!(e.to_string().contains("status 0xC0"), "{e}");
    assert_motors_stopped(&l);
}

#[test]
fn a_brick_that_went_to_sleep_is_a_link_error() {
    let (l, mut robot) = driving();
    {
        let mut g = l.lock();
        let b = g.brick_mut();
        b.config_mut().sleep_timeout_ms = Some(1000);
        b.advance_firmware(10_000);
        assert!(b.is_asleep());
    }
    let e = robot.touch().unwrap_err();
    assert!(e.to_string().contains("no reply"), "{e}");
}
