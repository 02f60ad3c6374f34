//! NxtRobot over the in-memory emulated brick: sensors, drive commands,
//! turns by tacho count, polling rates, keep-alive and stopping on drop.

use nxt::protocol::{op, OutputMode, RunState};
use nxt::{
    BrickConfig, EmulatedBrick, EmulatorLink, NxtConfig, NxtRobot, Physical, Shared, StaticBody,
};
use robot::{Color, MotionCommand, MotionState, Robot, Touch};

type Link = Shared<EmulatorLink<StaticBody>>;

fn setup(sensors: [Physical; 4], config: BrickConfig) -> (Link, NxtRobot<Link>) {
    let brick = EmulatedBrick::with_config(StaticBody::new(sensors), config);
    let link = Shared::new(EmulatorLink::new(brick));
    let robot = NxtRobot::connect(link.clone(), NxtConfig::default()).expect("connect");
    (link, robot)
}

fn default_setup() -> (Link, NxtRobot<Link>) {
    setup(
        [
            Physical::Touch { pressed: true },
            Physical::Touch { pressed: false },
            Physical::Floor(Color::Red),
            Physical::Sonar { cm: 37 },
        ],
        BrickConfig::default(),
    )
}

#[test]
fn reads_every_sensor() {
    let (_link, mut robot) = default_setup();
    assert_eq!(
        robot.touch().unwrap(),
        Touch {
            left: true,
            right: false
        }
    );
    assert_eq!(robot.color().unwrap(), Color::Red);
    assert_eq!(robot.distance_cm().unwrap(), 37);
    assert_eq!(robot.firmware().firmware_minor, 29);
}

#[test]
fn sensors_follow_the_body() {
    let (link, mut robot) = default_setup();
    link.lock().brick_mut().body_mut().sensors[3] = Physical::Sonar { cm: 255 };
    link.lock().brick_mut().body_mut().sensors[1] = Physical::Touch { pressed: true };
    assert_eq!(robot.distance_cm().unwrap(), robot::NO_ECHO_CM);
    assert!(robot.touch().unwrap().right);
}

#[test]
fn colour_is_polled_at_most_every_50_ms() {
    let (link, mut robot) = default_setup();
    robot.advance_to(1000).unwrap();
    assert_eq!(robot.color().unwrap(), Color::Red);
    link.lock().brick_mut().body_mut().sensors[2] = Physical::Floor(Color::Green);
    robot.advance_to(1049).unwrap();
    assert_eq!(robot.color().unwrap(), Color::Red, "cached within 50 ms");
    robot.advance_to(1050).unwrap();
    assert_eq!(robot.color().unwrap(), Color::Green);
}

#[test]
fn drive_commands_set_both_motors() {
    let (link, mut robot) = default_setup();
    robot.command(MotionCommand::Forward).unwrap();
    {
        let mut l = link.lock();
        for p in [1, 2] {
            let s = l.brick_mut().output_setting(p).unwrap();
            assert_eq!(s.power, 50);
            assert!(s
                .mode
                .contains(OutputMode::MOTOR_ON | OutputMode::REGULATED));
            assert_eq!(s.run_state, RunState::RUNNING);
            // Never open-ended: the brick stops by itself if the link goes.
            assert_eq!(s.tacho_limit, NxtConfig::default().drive_limit_deg);
        }
        assert_eq!(
            l.brick_mut().output_setting(0).unwrap().power,
            0,
            "A unused"
        );
    }
    assert_eq!(robot.motion().unwrap(), MotionState::Driving);
    // Model time in the pollers' 50 ms steps: the limit is renewed on the
    // way, so the drive goes on past one limit's worth.
    for t in (50..=1000).step_by(50) {
        robot.advance_to(t).unwrap();
    }
    let tacho = link.lock().brick_mut().body_mut().clone();
    let mut body = tacho;
    use nxt::EmulatedBody;
    assert_eq!(
        body.motor(1).tacho,
        450,
        "900°/s at 100 → 450° in 1 s at 50"
    );
    robot.command(MotionCommand::Backward).unwrap();
    assert_eq!(
        link.lock().brick_mut().output_setting(2).unwrap().power,
        -50
    );
    robot.command(MotionCommand::Stop).unwrap();
    let s = link.lock().brick_mut().output_setting(1).unwrap();
    assert_eq!(s.power, 0);
    assert!(s.mode.contains(OutputMode::BRAKE));
    assert_eq!(robot.motion().unwrap(), MotionState::Idle);
}

#[test]
fn turns_end_by_tacho_count() {
    let (link, mut robot) = default_setup();
    let limit = robot.config().geometry.turn_limit(90.0);
    assert_eq!(limit, 193, "90° × 12 cm / 5.6 cm");
    robot.command(MotionCommand::TurnLeft).unwrap();
    {
        let mut l = link.lock();
        let left = l.brick_mut().output_setting(1).unwrap();
        let right = l.brick_mut().output_setting(2).unwrap();
        assert_eq!((left.power, right.power), (-30, 30));
        assert_eq!((left.tacho_limit, right.tacho_limit), (limit, limit));
    }
    assert_eq!(
        robot.motion().unwrap(),
        MotionState::Turning { until: None }
    );
    // 30 % of 900°/s = 270°/s: 193° take about 715 ms.
    let mut t = 0;
    while robot.motion().unwrap() != MotionState::Idle {
        t += 50;
        assert!(t < 5000, "the turn never ended");
        robot.advance_to(t).unwrap();
    }
    assert!((700..=800).contains(&t), "turn ended at {t} ms");
    let mut l = link.lock();
    let s = l.brick_mut().output_setting(1).unwrap();
    assert_eq!(s.power, 0);
    assert!(s.mode.contains(OutputMode::BRAKE), "held after the turn");
    use nxt::EmulatedBody;
    assert_eq!(l.brick_mut().body_mut().motor(1).tacho, -193);
    assert_eq!(l.brick_mut().body_mut().motor(2).tacho, 193);
}

#[test]
fn turn_around_is_twice_the_angle() {
    let (link, mut robot) = default_setup();
    robot.command(MotionCommand::TurnAround).unwrap();
    let s = link.lock().brick_mut().output_setting(1).unwrap();
    assert_eq!(s.tacho_limit, 386);
    assert_eq!(
        s.power, 30,
        "turning around to the right: left wheel forward"
    );
}

#[test]
fn motor_polls_are_rate_limited() {
    let (link, mut robot) = default_setup();
    link.lock().record = true;
    robot.command(MotionCommand::TurnRight).unwrap();
    let polls = |l: &Link| {
        l.lock()
            .sent()
            .iter()
            .filter(|t| t[1] == op::GET_OUTPUT_STATE)
            .count()
    };
    let before = polls(&link);
    for _ in 0..10 {
        robot.motion().unwrap();
    }
    assert_eq!(polls(&link), before, "no new poll within the same 50 ms");
    robot.advance_to(50).unwrap();
    robot.motion().unwrap();
    assert_eq!(polls(&link), before + 2, "one poll of each motor");
}

#[test]
fn keep_alive_keeps_the_brick_awake() {
    let config = BrickConfig {
        sleep_timeout_ms: Some(60_000),
        ..BrickConfig::default()
    };
    let (link, mut robot) = setup(
        [
            Physical::Touch { pressed: false },
            Physical::Touch { pressed: false },
            Physical::Floor(Color::White),
            Physical::Sonar { cm: 80 },
        ],
        config.clone(),
    );
    // Ten minutes of model time, the engine advancing every second.
    for s in 1..=600u64 {
        robot.advance_to(s * 1000).unwrap();
    }
    assert!(!link.lock().brick().is_asleep());
    assert_eq!(robot.color().unwrap(), Color::White);

    // Without keep-alive the same brick switches itself off.
    let mut brick = EmulatedBrick::with_config(StaticBody::default(), config);
    brick.advance(60_001);
    assert!(brick.is_asleep());
    assert_eq!(brick.handle(&[0x00, op::GET_BATTERY_LEVEL]), None);
}

#[test]
fn dropping_the_robot_stops_all_motors() {
    let (link, mut robot) = default_setup();
    robot.command(MotionCommand::Forward).unwrap();
    assert_eq!(link.lock().brick_mut().output_setting(1).unwrap().power, 50);
    drop(robot);
    let mut l = link.lock();
    for p in 0..3 {
        let s = l.brick_mut().output_setting(p).unwrap();
        assert_eq!(s.power, 0, "port {p}");
        assert!(s.mode.contains(OutputMode::BRAKE), "port {p}");
    }
}

#[test]
fn stop_handle_stops_from_another_thread() {
    let (link, mut robot) = default_setup();
    robot.command(MotionCommand::Forward).unwrap();
    let handle = robot.stop_handle();
    std::thread::spawn(move || handle.stop_all().unwrap())
        .join()
        .unwrap();
    assert_eq!(link.lock().brick_mut().output_setting(2).unwrap().power, 0);
    drop(robot);
}

#[test]
fn ports_are_configurable() {
    let body = StaticBody::new([
        Physical::Sonar { cm: 12 },
        Physical::Floor(Color::Yellow),
        Physical::Touch { pressed: false },
        Physical::Touch { pressed: true },
    ]);
    let link = Shared::new(EmulatorLink::new(EmulatedBrick::new(body)));
    let mut config = NxtConfig::default();
    config.ports.ultrasonic = nxt::InputPort::S1;
    config.ports.color = nxt::InputPort::S2;
    config.ports.left_touch = nxt::InputPort::S3;
    config.ports.right_touch = nxt::InputPort::S4;
    config.ports.left_motor = nxt::OutputPort::A;
    config.ports.right_motor = nxt::OutputPort::B;
    let mut robot = NxtRobot::connect(link.clone(), config).unwrap();
    assert_eq!(robot.distance_cm().unwrap(), 12);
    assert_eq!(robot.color().unwrap(), Color::Yellow);
    assert_eq!(
        robot.touch().unwrap(),
        Touch {
            left: false,
            right: true
        }
    );
    robot.command(MotionCommand::Forward).unwrap();
    let mut l = link.lock();
    assert_eq!(l.brick_mut().output_setting(0).unwrap().power, 50);
    assert_eq!(l.brick_mut().output_setting(1).unwrap().power, 50);
    assert_eq!(l.brick_mut().output_setting(2).unwrap().power, 0);
}

#[test]
fn a_blocked_turn_is_stopped_and_reported() {
    let (link, mut robot) = default_setup();
    // A body whose motors do not move (a wheel held against a wall).
    link.lock().brick_mut().body_mut().deg_per_s_at_full = 0.0;
    robot.command(MotionCommand::TurnLeft).unwrap();
    let mut t = 0;
    let err = loop {
        t += 50;
        robot.advance_to(t).unwrap();
        match robot.motion() {
            Ok(MotionState::Turning { .. }) => assert!(t <= 10_000, "never reported"),
            Ok(other) => panic!("{other:?}"),
            Err(e) => break e,
        }
    };
    assert!(err.to_string().contains("turn not finished"), "{err}");
    assert_eq!(t, 10_000);
    assert_eq!(link.lock().brick_mut().output_setting(1).unwrap().power, 0);
    assert_eq!(robot.motion().unwrap(), MotionState::Idle);
}

/// The brick's own safety: with nobody talking to it (the link gone) a
/// drive ends by itself at its tacho limit, as the firmware does.
#[test]
fn a_drive_ends_at_its_tacho_limit_when_nobody_renews_it() {
    let (link, mut robot) = default_setup();
    robot.command(MotionCommand::Forward).unwrap();
    let limit = NxtConfig::default().drive_limit_deg as i32;
    {
        // Time passes on the brick alone: no telegram arrives.
        let mut l = link.lock();
        let b = l.brick_mut();
        let start = b.body_mut().motor(1).tacho;
        for t in (100..=10_000).step_by(100) {
            b.advance(t);
        }
        use nxt::EmulatedBody;
        for p in [1, 2] {
            let m = b.body_mut().motor(p);
            assert!(!m.running, "motor {p} still running after 10 s alone");
            assert_eq!(m.tacho - start, limit, "motor {p} ran past its limit");
            let s = b.output_setting(p).unwrap();
            assert_eq!(s.power, 0);
            assert_eq!(s.run_state, RunState::IDLE);
        }
    }
}

/// While the link lives the limit is renewed, never stacked: after a long
/// drive a lost link still leaves at most one limit's worth to run.
#[test]
fn a_renewed_drive_keeps_at_most_one_limit_pending() {
    let (link, mut robot) = default_setup();
    robot.command(MotionCommand::Forward).unwrap();
    for t in (50..=20_000).step_by(50) {
        robot.advance_to(t).unwrap();
    }
    use nxt::EmulatedBody;
    let limit = NxtConfig::default().drive_limit_deg as i32;
    let mut l = link.lock();
    let b = l.brick_mut();
    let before = b.body_mut().motor(1).tacho;
    assert!(before > 20 * limit, "the drive stalled at {before}°");
    assert!(b.body_mut().motor(1).running);
    for t in (20_100..=40_000).step_by(100) {
        b.advance(t);
    }
    let ran = b.body_mut().motor(1).tacho - before;
    assert!(!b.body_mut().motor(1).running);
    assert!(
        ran > 0 && ran <= limit,
        "ran {ran}° after the link went (limit {limit}°)"
    );
}

/// The odometer counts straight driving from the rotation counters and
/// nothing for turns on the spot.
#[test]
fn odometry_counts_straight_driving_only() {
    let (_link, mut robot) = default_setup();
    robot.command(MotionCommand::Forward).unwrap();
    for t in (50..=2000).step_by(50) {
        robot.advance_to(t).unwrap();
    }
    robot.command(MotionCommand::Stop).unwrap();
    // 2 s at 450°/s = 900° of a 5.6 cm wheel.
    let expected = 900.0 * std::f64::consts::PI * 5.6 / 360.0;
    let cm = robot.read_odometer_cm().unwrap();
    assert!((cm - expected).abs() < 1.0, "{cm} cm, expected {expected}");
    robot.command(MotionCommand::TurnLeft).unwrap();
    let mut t = 2000;
    while robot.motion().unwrap() != MotionState::Idle {
        t += 50;
        robot.advance_to(t).unwrap();
        assert!(t < 20_000, "the turn never ended");
    }
    let after = robot.read_odometer_cm().unwrap();
    assert!((after - cm).abs() < 0.5, "a turn added {} cm", after - cm);
}

/// The firmware's tacho target in the emulator: a limit moves the target by
/// its degrees in the direction of the power, adding to what a limited run
/// has left, also after a brake; running without a limit, the target
/// follows the count.
#[test]
fn a_pending_tacho_limit_is_added_to() {
    use nxt::protocol::{Command, OutputPort, OutputSetting};
    use nxt::EmulatedBody;
    let mut b = EmulatedBrick::new(StaticBody::default());
    let send = |b: &mut EmulatedBrick<StaticBody>, s: OutputSetting| {
        let t = Command::SetOutputState(s).encode(false).unwrap();
        assert!(b.handle(&t).is_none());
    };
    let run = |power, limit| OutputSetting::run(OutputPort::B, power, limit);
    let tacho = |b: &mut EmulatedBrick<StaticBody>| b.body_mut().motor(1).tacho;
    // 450°/s at power 50: 180° in 400 ms, then 100° more on top of 180 left.
    send(&mut b, run(50, 360));
    b.advance(400);
    assert_eq!(tacho(&mut b), 180);
    send(&mut b, run(50, 100));
    b.advance(10_000);
    assert_eq!(tacho(&mut b), 460, "180 left + 100 added");
    assert_eq!(b.output_setting(1).unwrap().run_state, RunState::IDLE);
    // Stopped at its target: the next limit counts from it.
    send(&mut b, run(50, 100));
    b.advance(20_000);
    assert_eq!(tacho(&mut b), 560);
    // A brake keeps the target: the braked run's 270° still count.
    send(&mut b, run(50, 360));
    b.advance(20_200);
    assert_eq!(tacho(&mut b), 650);
    send(&mut b, OutputSetting::brake(OutputPort::B));
    b.advance(20_300);
    send(&mut b, run(50, 100));
    b.advance(30_000);
    assert_eq!(tacho(&mut b), 1020, "270 left after the brake + 100");
    // Without a limit the target follows the count; the other way then
    // counts back from there.
    send(&mut b, run(50, 0));
    b.advance(30_200);
    assert_eq!(tacho(&mut b), 1110);
    send(&mut b, OutputSetting::brake(OutputPort::B));
    b.advance(30_300);
    send(&mut b, run(-50, 90));
    b.advance(40_000);
    assert_eq!(tacho(&mut b), 1020);
}

/// A braked drive leaves part of its tacho target on the firmware; the next
/// turn's limits take it into account, so each wheel turns exactly the
/// turn's travel.
#[test]
fn a_turn_after_a_braked_drive_turns_exactly() {
    use nxt::EmulatedBody;
    let (link, mut robot) = default_setup();
    let travel = NxtConfig::default().geometry.turn_limit(90.0) as i32;
    for (turn, left_sign) in [(MotionCommand::TurnRight, 1), (MotionCommand::TurnLeft, -1)] {
        robot.command(MotionCommand::Forward).unwrap();
        let mut t = robot.now();
        for _ in 0..21 {
            t += 50;
            robot.advance_to(t).unwrap();
        }
        let before = {
            let mut l = link.lock();
            let b = l.brick_mut().body_mut();
            (b.motor(1).tacho, b.motor(2).tacho)
        };
        robot.command(turn).unwrap();
        while robot.motion().unwrap() != MotionState::Idle {
            t += 50;
            robot.advance_to(t).unwrap();
            assert!(t < 100_000, "the turn never ended");
        }
        let mut l = link.lock();
        let b = l.brick_mut().body_mut();
        let (dl, dr) = (b.motor(1).tacho - before.0, b.motor(2).tacho - before.1);
        assert_eq!(dl, left_sign * travel, "left wheel in {turn:?}");
        assert_eq!(dr, -left_sign * travel, "right wheel in {turn:?}");
    }
}
