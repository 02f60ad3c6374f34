//! Unit tests of the simulated robot.

use std::sync::Arc;

use crate::*;

/// Cells of 50 cm, patches of 20 cm (columns 0–3, rows 0–2):
/// (0,0) start facing east, a dead end (red); (1,0) straight; (2,0) a
/// junction (green); (3,0) a curve (red); (3,2) the goal (blue).
const SIM: &str = "\
name: sim
cell: 50
patch: 20

+---+---+---+---+
| >             |
+---+---+   +   +
|           |   |
+   +---+---+   +
|             G |
+---+---+---+---+
";

fn maze() -> Arc<Maze> {
    Arc::new(Maze::parse(SIM).unwrap())
}

fn robot() -> SimRobot {
    SimRobot::new(maze())
}

fn at(r: &mut SimRobot, x: f64, y: f64, heading: f64) {
    r.place(Pose {
        x_cm: x,
        y_cm: y,
        heading_deg: heading,
    });
}

#[test]
fn sensors_read_the_geometry_at_the_start() {
    let mut r = robot();
    assert_eq!(
        r.pose(),
        Some(Pose {
            x_cm: 25.0,
            y_cm: 25.0,
            heading_deg: 90.0
        })
    );
    // Ultrasonic 10 cm ahead of the axle, at x = 35; the east outer wall
    // at x = 200 along the open top row.
    assert_eq!(r.distance_cm().unwrap(), 165);
    // The colour sensor 4 cm ahead, at x = 29: the red patch of the dead
    // end (x from 15 to 35).
    assert_eq!(r.color().unwrap(), Color::Red);
    assert_eq!(r.touch().unwrap(), Touch::default());
    assert_eq!(r.motion().unwrap(), MotionState::Idle);
    // Facing west: the wall at x = 0 is 25 − 10 = 15 cm from the sensor.
    at(&mut r, 25.0, 25.0, 270.0);
    assert_eq!(r.distance_cm().unwrap(), 15);
    assert_eq!(
        r.touch().unwrap(),
        Touch::default(),
        "bumper 13 cm from the wall"
    );
}

#[test]
fn nothing_is_seen_through_walls() {
    let mut r = robot();
    // (1,0) facing south: the wall under it at y = 50, not (1,1) beyond.
    at(&mut r, 75.0, 25.0, 180.0);
    assert_eq!(r.distance_cm().unwrap(), 15);
    // From (1,1) facing north, the same wall from the other side.
    at(&mut r, 75.0, 75.0, 0.0);
    assert_eq!(r.distance_cm().unwrap(), 15);
    // (1,1) facing east: open to (2,1), then the wall east of (2,1) at x = 150.
    at(&mut r, 75.0, 75.0, 90.0);
    assert_eq!(r.distance_cm().unwrap(), 65);
    // (2,0) facing south: open into (2,1), its south wall at y = 100.
    at(&mut r, 125.0, 25.0, 180.0);
    assert_eq!(r.distance_cm().unwrap(), 65);
    // A slanted look from (2,0) to the south-south-east: into (2,1), then
    // the wall between (2,1) and (3,1) at x = 150.
    at(&mut r, 125.0, 25.0, 160.0);
    let d = f64::from(r.distance_cm().unwrap());
    let expect = ((150.0 - 125.0) / 160f64.to_radians().sin() - 10.0).round();
    assert_eq!(d, expect);
}

#[test]
fn colours_at_a_junction_and_at_the_goal() {
    let mut r = robot();
    at(&mut r, 125.0, 25.0, 90.0);
    assert_eq!(r.color().unwrap(), Color::Green);
    at(&mut r, 125.0, 25.0, 180.0);
    assert_eq!(r.color().unwrap(), Color::Green);
    at(&mut r, 175.0, 125.0, 90.0);
    assert_eq!(r.color().unwrap(), Color::Blue);
    // The straight cell (1,0) has no patch.
    at(&mut r, 75.0, 25.0, 90.0);
    assert_eq!(r.color().unwrap(), Color::White);
    // Between patches: sensor at x = 39 → white.
    at(&mut r, 35.0, 25.0, 90.0);
    assert_eq!(r.color().unwrap(), Color::White);
}

#[test]
fn time_passes_only_when_told() {
    let mut r = robot();
    r.command(MotionCommand::Forward).unwrap();
    for _ in 0..100 {
        let _ = (r.color(), r.distance_cm(), r.touch(), r.motion());
    }
    assert_eq!(r.now(), 0);
    assert_eq!(r.true_pose().x_cm, 25.0);
    r.advance_to(0).unwrap();
    assert_eq!(r.true_pose().x_cm, 25.0);
    r.advance_to(1000).unwrap();
    assert_eq!(r.now(), 1000);
    assert_eq!(r.true_pose().x_cm, 50.0, "25 cm/s for one second");
    assert_eq!(r.true_pose().y_cm, 25.0);
    assert!(r.advance_to(999).is_err(), "time never goes backwards");
    assert_eq!(r.now(), 1000);
    r.command(MotionCommand::Stop).unwrap();
    r.advance_to(5000).unwrap();
    assert_eq!(r.true_pose().x_cm, 50.0);
    assert_eq!(r.motion().unwrap(), MotionState::Idle);
    assert_eq!(r.odometer_cm(), 25.0);
}

#[test]
fn driving_into_a_wall_presses_both_touch_sensors() {
    let mut r = robot();
    r.command(MotionCommand::Forward).unwrap();
    // The bumper (12 cm ahead) meets the east wall at x = 200 when the
    // axle is at 188: 163 cm from the start, 6520 ms.
    r.advance_to(6519).unwrap();
    assert_eq!(r.touch().unwrap(), Touch::default());
    assert!(!r.stalled());
    r.advance_to(6520).unwrap();
    assert_eq!(r.true_pose().x_cm, 188.0);
    assert_eq!(
        r.touch().unwrap(),
        Touch {
            left: true,
            right: true
        }
    );
    assert!(r.stalled());
    assert_eq!(r.motion().unwrap(), MotionState::Driving, "motors still on");
    r.advance_to(20_000).unwrap();
    assert_eq!(r.true_pose().x_cm, 188.0, "the wall holds");
    assert_eq!(r.distance_cm().unwrap(), 2);
    // Backing off releases the bumper.
    r.command(MotionCommand::Backward).unwrap();
    r.advance_to(20_040).unwrap();
    assert_eq!(r.true_pose().x_cm, 187.0);
    assert_eq!(r.touch().unwrap(), Touch::default());
    assert!((r.odometer_cm() - 164.0).abs() < 1e-9);
}

#[test]
fn one_side_of_the_bumper() {
    let mut r = robot();
    // In (2,1), 20 cm west of its centre line, facing north: the bumper's
    // left corner (x = 105 − 7 = 98) is under the wall south of (1,0) at
    // y = 50, its middle and right corner are in the opening to (2,0).
    at(&mut r, 105.0, 75.0, 0.0);
    r.command(MotionCommand::Forward).unwrap();
    r.advance_to(10_000).unwrap();
    assert!(r.stalled());
    assert_eq!(r.true_pose().y_cm, 62.0, "bumper at y = 50");
    assert_eq!(
        r.touch().unwrap(),
        Touch {
            left: true,
            right: false
        }
    );
}

#[test]
fn backing_into_a_wall_stops_without_touch() {
    let mut r = robot();
    r.command(MotionCommand::Backward).unwrap();
    r.advance_to(10_000).unwrap();
    // The tail (10 cm behind) at the west wall: axle at x = 10.
    assert_eq!(r.true_pose().x_cm, 10.0);
    assert!(r.stalled());
    assert_eq!(r.touch().unwrap(), Touch::default());
}

#[test]
fn turns_end_exactly_at_their_angle() {
    let mut r = robot();
    r.advance_to(100).unwrap();
    r.command(MotionCommand::TurnRight).unwrap();
    assert_eq!(
        r.motion().unwrap(),
        MotionState::Turning { until: Some(700) }
    );
    r.advance_to(400).unwrap();
    assert_eq!(r.true_pose().heading_deg, 135.0);
    r.advance_to(699).unwrap();
    assert!(matches!(r.motion().unwrap(), MotionState::Turning { .. }));
    r.advance_to(700).unwrap();
    assert_eq!(r.true_pose().heading_deg, 180.0);
    assert_eq!(r.motion().unwrap(), MotionState::Idle);
    assert_eq!((r.true_pose().x_cm, r.true_pose().y_cm), (25.0, 25.0));
    r.command(MotionCommand::TurnAround).unwrap();
    assert_eq!(
        r.motion().unwrap(),
        MotionState::Turning { until: Some(1900) }
    );
    r.advance_to(5000).unwrap();
    assert_eq!(r.true_pose().heading_deg, 0.0);
    r.command(MotionCommand::TurnLeft).unwrap();
    r.advance_to(5600).unwrap();
    assert_eq!(r.true_pose().heading_deg, 270.0);
    assert_eq!(r.cell_and_heading(), Some((Cell::new(0, 0), Dir::West)));
    // A command replaces a turn under way.
    r.command(MotionCommand::TurnRight).unwrap();
    r.advance_to(5900).unwrap();
    r.command(MotionCommand::Stop).unwrap();
    r.advance_to(7000).unwrap();
    assert_eq!(r.true_pose().heading_deg, 315.0);
}

#[test]
fn turning_in_a_cell_centre_tells_walls_from_ways() {
    // At the junction (2,0): west and east open, south open, north a wall.
    let mut r = robot();
    at(&mut r, 125.0, 25.0, 0.0);
    let mut seen = Vec::new();
    for _ in 0..4 {
        seen.push(r.distance_cm().unwrap());
        r.command(MotionCommand::TurnRight).unwrap();
        let MotionState::Turning { until: Some(t) } = r.motion().unwrap() else {
            panic!()
        };
        r.advance_to(t).unwrap();
    }
    let closed = f64::from(r.maze().cell_cm()) / 2.0 - r.body().ultrasonic_ahead_cm;
    assert_eq!(seen, [closed as u8, 65, 65, 115]);
    assert_eq!(r.true_pose().heading_deg, 0.0);
}

#[test]
fn ultrasonic_range_is_the_nxts() {
    let long = "name: long\ncell: 50\n\n+---+---+---+---+---+---+---+\n| >                       G |\n+---+---+---+---+---+---+---+\n";
    let mut r = SimRobot::new(Arc::new(Maze::parse(long).unwrap()));
    // 350 cm long: from x = 35 the wall is 315 cm away, beyond 255.
    assert_eq!(r.distance_cm().unwrap(), NO_ECHO_CM);
    at(&mut r, 125.0, 25.0, 90.0);
    assert_eq!(r.distance_cm().unwrap(), 215);
    at(&mut r, 85.0, 25.0, 90.0);
    assert_eq!(
        r.distance_cm().unwrap(),
        NO_ECHO_CM,
        "255 cm is beyond the range"
    );
    at(&mut r, 86.0, 25.0, 90.0);
    assert_eq!(r.distance_cm().unwrap(), 254);
}

#[test]
fn next_change_is_exact() {
    let m = maze();
    let mut r = SimRobot::new(m.clone());
    r.command(MotionCommand::Forward).unwrap();
    let mut events = Vec::new();
    let mut colour = r.color().unwrap();
    while let Some(t) = r.next_change_at() {
        r.advance_to(t - 1).unwrap();
        assert_eq!(r.color().unwrap(), colour, "no change before {t}");
        assert!(!r.touch().unwrap().any());
        r.advance_to(t).unwrap();
        let c = r.color().unwrap();
        assert!(c != colour || r.touch().unwrap().any(), "a change at {t}");
        colour = c;
        events.push((t, c));
        assert!(events.len() < 20);
    }
    // The sensor is 4 cm ahead of the axle. It leaves the red start patch
    // when it passes x = 35 (axle 31, 240 ms, so the first ms past is 241);
    // green from x = 115 (axle 111, 3440 ms) to 135 (4241 ms); red from 165
    // (axle 161, 5440 ms); leaves red at 185 (6241 ms); the wall at 6520 ms.
    assert_eq!(
        events,
        [
            (241, Color::White),
            (3440, Color::Green),
            (4241, Color::White),
            (5440, Color::Red),
            (6241, Color::White),
            (6520, Color::White)
        ]
    );
    assert!(r.stalled());
}

#[test]
fn the_path_is_recorded_as_vertices() {
    let mut r = robot();
    r.command(MotionCommand::Forward).unwrap();
    for t in (0..=4000).step_by(50) {
        r.advance_to(t).unwrap();
    }
    r.command(MotionCommand::TurnRight).unwrap();
    r.advance_to(4600).unwrap();
    r.command(MotionCommand::Forward).unwrap();
    r.advance_to(5600).unwrap();
    r.command(MotionCommand::Stop).unwrap();
    let p = r.path().unwrap().clone();
    let pts: Vec<(u64, f64, f64, f64)> = p
        .points()
        .iter()
        .map(|q| (q.t, q.pose.x_cm, q.pose.y_cm, q.pose.heading_deg))
        .collect();
    assert_eq!(
        pts,
        [
            (0, 25.0, 25.0, 90.0),
            (4000, 125.0, 25.0, 90.0),
            (4600, 125.0, 25.0, 180.0),
            (5600, 125.0, 50.0, 180.0)
        ]
    );
    assert_eq!(p.length_cm(), 125.0);
    assert_eq!(r.odometer_cm(), 125.0);
    let m = r.maze();
    assert_eq!(p.cell_steps(m), 3, "(0,0) (1,0) (2,0) (2,1)");
    assert_eq!(p.grid_length_cm(m), 150.0);
    // Put back at the start: a jump, not a walk.
    r.reset_to_start();
    r.command(MotionCommand::Forward).unwrap();
    r.advance_to(6600).unwrap();
    let p = r.path().unwrap().clone();
    assert_eq!(p.length_cm(), 150.0);
    assert_eq!(p.cell_steps(r.maze()), 4);
    let text = p.to_text();
    let back = PathRecorder::parse(&text).unwrap();
    assert_eq!(back, p);
}

#[test]
fn noise_is_seeded_and_off_by_default() {
    let m = maze();
    let run = |cfg: SimConfig| {
        let mut r = SimRobot::with_config(m.clone(), cfg);
        r.command(MotionCommand::Forward).unwrap();
        r.advance_to(2000).unwrap();
        r.command(MotionCommand::TurnRight).unwrap();
        r.advance_to(2600).unwrap();
        let d: Vec<u8> = (0..20).map(|_| r.distance_cm().unwrap()).collect();
        (r.true_pose(), d)
    };
    let exact = run(SimConfig::default());
    assert_eq!(
        exact.0,
        Pose {
            x_cm: 75.0,
            y_cm: 25.0,
            heading_deg: 180.0
        }
    );
    let noisy = |seed| {
        run(SimConfig {
            noise: Noise::typical(),
            seed,
            ..SimConfig::default()
        })
    };
    let a = noisy(7);
    assert_eq!(a, noisy(7), "same seed, same world");
    assert_ne!(a, noisy(8));
    assert_ne!(a.0, exact.0);
    assert!(
        (a.0.x_cm - 75.0).abs() < 10.0 && (a.0.y_cm - 25.0).abs() < 3.0,
        "{:?}",
        a.0
    );
    assert!((a.0.heading_deg - 180.0).abs() < 10.0);
    assert!(a.1.iter().any(|&d| d != a.1[0]), "readings vary: {:?}", a.1);
    assert_eq!(exact.1, vec![15; 20]);
}

#[test]
fn a_drifting_robot_still_stops_at_walls() {
    let m = maze();
    for seed in 0..20 {
        let mut cfg = SimConfig {
            seed,
            ..SimConfig::default()
        };
        cfg.noise.drift_sd_deg_per_m = 8.0;
        let mut r = SimRobot::with_config(m.clone(), cfg);
        r.command(MotionCommand::Forward).unwrap();
        for t in (0..=10_000).step_by(50) {
            r.advance_to(t).unwrap();
        }
        assert!(r.stalled(), "seed {seed}");
        assert!(r.touch().unwrap().any());
        // Nowhere is the bumper beyond a wall (drifting, the heading turns
        // a little between 2 cm pieces, which at a glancing angle may push a
        // corner a fraction of a millimetre into it: allow 0.5 cm measured
        // along the heading).
        let p = r.true_pose();
        let ahead = r.body().bumper_ahead_cm;
        let (hx, hy) = heading_vector(p.heading_deg);
        for s in [-7.0, 0.0, 7.0] {
            let q = Pose {
                x_cm: p.x_cm - hy * s,
                y_cm: p.y_cm + hx * s,
                ..p
            };
            let d = m.ray_from_pose(&q, 0.0, 1000.0).unwrap();
            assert!(d >= ahead - 0.5, "seed {seed}: {p:?} {d}");
        }
        assert!(
            p.x_cm > 100.0 && p.y_cm > 5.0 && p.y_cm < 60.0,
            "seed {seed}: {p:?}"
        );
    }
}
