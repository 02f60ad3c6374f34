//! The same drive commands, sent to the maze's simulated robot directly and
//! through the protocol to the emulated brick carrying it, end at the same
//! pose — and the carried robot's sensors read its maze through the brick.

use std::sync::Arc;

use maze::{Maze, SimRobot};
use nxt::{
    BrickConfig, DriveGeometry, EmulatedBrick, EmulatorLink, NxtConfig, NxtRobot, PortMap,
    RobotBody, Shared,
};
use robot::{Millis, MotionCommand, MotionState, Robot};

const MAZE: &str = "\
name: pose test
cell: 50

+---+---+---+---+
| >             |
+---+---+   +   +
|           |   |
+   +---+---+   +
|             G |
+---+---+---+---+
";

const STEP: Millis = 50;

/// The script: drive for a while, or turn until the turn is over.
const SCRIPT: &[(MotionCommand, Millis)] = &[
    (MotionCommand::Forward, 3000),
    (MotionCommand::Stop, 500),
    (MotionCommand::TurnRight, 0),
    (MotionCommand::Forward, 2000),
    (MotionCommand::TurnLeft, 0),
    (MotionCommand::Backward, 700),
    (MotionCommand::TurnAround, 0),
    (MotionCommand::Forward, 1200),
    (MotionCommand::Stop, 100),
];

/// Run the script on any robot, advancing model time in steps of 50 ms;
/// returns the commands with their times.
fn run(robot: &mut dyn Robot) -> Vec<(Millis, MotionCommand)> {
    let mut log = Vec::new();
    let mut t = robot.now();
    for &(command, duration) in SCRIPT {
        log.push((t, command));
        robot.command(command).unwrap();
        if command.has_end() {
            loop {
                t += STEP;
                robot.advance_to(t).unwrap();
                if robot.motion().unwrap() == MotionState::Idle {
                    break;
                }
                assert!(t < 100_000, "turn never ended");
            }
        } else {
            let end = t + duration;
            while t < end {
                t += STEP;
                robot.advance_to(t).unwrap();
            }
        }
    }
    log
}

fn maze() -> Arc<Maze> {
    Arc::new(Maze::parse(MAZE).expect("maze parses"))
}

fn geometry(sim: &SimRobot) -> DriveGeometry {
    DriveGeometry {
        wheel_diameter_cm: sim.body().wheel_diameter_cm,
        track_cm: sim.body().track_cm,
    }
}

#[test]
fn direct_and_through_the_protocol_end_at_the_same_pose() {
    let mut direct = SimRobot::new(maze());
    let direct_log = run(&mut direct);

    let carried = SimRobot::new(maze());
    let g = geometry(&carried);
    let body = RobotBody::new(carried, PortMap::default(), g);
    let link = Shared::new(EmulatorLink::new(EmulatedBrick::with_config(
        body,
        BrickConfig::default(),
    )));
    let config = NxtConfig {
        geometry: g,
        ..NxtConfig::default()
    };
    let mut nxt = NxtRobot::connect(link.clone(), config).unwrap();
    let nxt_log = run(&mut nxt);
    assert_eq!(direct_log, nxt_log, "the script ran at the same times");

    let l = link.lock();
    let body = l.brick().body();
    assert_eq!(body.last_error(), None);
    // The carried robot was given exactly the script's motions, at the
    // same times (the brake after each turn is no new motion, and nor is the
    // brake that ends a motion at the instant the next one starts).
    let given: Vec<_> = body
        .commands()
        .iter()
        .enumerate()
        .filter(|&(i, &(t, c))| {
            let next = body.commands().get(i + 1);
            !(c == MotionCommand::Stop && next.is_some_and(|&(tn, _)| tn == t))
        })
        .map(|(_, &c)| c)
        .collect();
    assert_eq!(given, direct_log);
    let a = direct.pose().unwrap();
    let b = body.robot().pose().unwrap();
    assert_eq!(a, b, "same pose");
    // The script did move the robot.
    assert_ne!(a, maze().start_pose());
}

#[test]
fn the_carried_robot_sensors_read_its_maze() {
    let mut direct = SimRobot::new(maze());
    let carried = SimRobot::new(maze());
    let g = geometry(&carried);
    let body = RobotBody::new(carried, PortMap::default(), g);
    let link = EmulatorLink::new(EmulatedBrick::new(body));
    let mut nxt = NxtRobot::connect(
        link,
        NxtConfig {
            geometry: g,
            ..NxtConfig::default()
        },
    )
    .unwrap();
    let mut t = 0;
    for command in [
        MotionCommand::Forward,
        MotionCommand::Stop,
        MotionCommand::TurnRight,
        MotionCommand::Forward,
    ] {
        direct.command(command).unwrap();
        nxt.command(command).unwrap();
        for _ in 0..15 {
            t += STEP;
            direct.advance_to(t).unwrap();
            nxt.advance_to(t).unwrap();
            // The NXT robot polls its turn; keep the direct one in step.
            let _ = nxt.motion().unwrap();
            assert_eq!(
                nxt.touch().unwrap(),
                direct.touch().unwrap(),
                "touch at {t}"
            );
            assert_eq!(
                nxt.distance_cm().unwrap(),
                direct.distance_cm().unwrap(),
                "distance at {t}"
            );
            assert_eq!(
                nxt.color().unwrap(),
                direct.color().unwrap(),
                "colour at {t}"
            );
        }
    }
}

/// The carried robot honours a drive's tacho limit: with no telegram after
/// the forward command it stops after one limit's distance, however coarse
/// the steps its world moves in.
#[test]
fn the_carried_robot_stops_at_the_drive_limit() {
    let maze = Arc::new(Maze::parse(MAZE).unwrap());
    let sim = SimRobot::new(maze);
    let geometry = DriveGeometry {
        wheel_diameter_cm: sim.body().wheel_diameter_cm,
        track_cm: sim.body().track_cm,
    };
    let body = RobotBody::new(sim, PortMap::default(), geometry);
    let brick = EmulatedBrick::with_config(body, BrickConfig::default());
    let link = Shared::new(EmulatorLink::new(brick));
    let mut robot = NxtRobot::connect(link.clone(), NxtConfig::default()).unwrap();
    robot.command(MotionCommand::Forward).unwrap();
    let mut l = link.lock();
    let b = l.brick_mut();
    let start = b.body().robot().odometer_cm();
    for t in [1000, 2000, 5000] {
        b.advance(t);
    }
    let driven = b.body().robot().odometer_cm() - start;
    let limit_cm = f64::from(NxtConfig::default().drive_limit_deg) / 360.0
        * std::f64::consts::PI
        * geometry.wheel_diameter_cm;
    assert!(
        (driven - limit_cm).abs() < 0.5,
        "drove {driven:.2} cm on one limit of {limit_cm:.2} cm"
    );
    assert_eq!(b.output_setting(1).unwrap().power, 0);
}
