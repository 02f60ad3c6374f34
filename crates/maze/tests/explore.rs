//! End to end: a robot that knows only its sensors — as the paper's model —
//! finds the goal in every shipped environment. It drives until the floor
//! colour changes, stops (200 ms later) on the patch, turns to the four
//! directions measuring the ultrasonic distance, and picks a way. This
//! checks that the markings and the geometry carry what the ACT-R model
//! needs, and shows how long exploring takes.

use std::sync::Arc;

use maze::{pao, Color, Maze, MotionCommand, MotionState, Noise, Rng, Robot, SimConfig, SimRobot};

const POLL_MS: u64 = 50;
/// Stop this long after the poll that saw the change (so 200–250 ms after
/// the sensor reached the patch): inside the window `maze check` prints.
const REACTION_MS: u64 = 200;
const WALL_BELOW_CM: u8 = 40;

#[derive(Clone, Copy)]
enum Strategy {
    /// Right hand on the wall: right, straight, left, back.
    RightHand,
    /// A random open way other than back, back only at a dead end.
    Random,
}

struct Outcome {
    found_at_ms: u64,
    decisions: usize,
    walked_cm: f64,
}

fn turn(r: &mut SimRobot, cmd: MotionCommand) {
    r.command(cmd).unwrap();
    let MotionState::Turning { until: Some(t) } = r.motion().unwrap() else {
        panic!("a simulated turn knows its end");
    };
    r.advance_to(t).unwrap();
}

fn explore(
    maze: &Arc<Maze>,
    config: SimConfig,
    strategy: Strategy,
    seed: u64,
    limit_ms: u64,
) -> Option<Outcome> {
    let mut r = SimRobot::with_config(maze.clone(), config);
    let mut rng = Rng::new(seed);
    let mut last = r.color().unwrap();
    let mut decisions = 0;
    r.command(MotionCommand::Forward).unwrap();
    loop {
        let t = r.now() + POLL_MS;
        if t > limit_ms {
            return None;
        }
        r.advance_to(t).unwrap();
        let bumped = r.touch().unwrap().any();
        let c = r.color().unwrap();
        if !bumped && (c == last || c == Color::White) {
            // Nothing new, or back on plain floor (a "false alarm").
            last = c;
            continue;
        }
        let t = r.now() + REACTION_MS;
        r.advance_to(t).unwrap();
        r.command(MotionCommand::Stop).unwrap();
        if r.color().unwrap() == Color::Blue {
            let walked = r.path().unwrap().grid_length_cm(maze);
            return Some(Outcome {
                found_at_ms: r.now(),
                decisions,
                walked_cm: walked,
            });
        }
        if bumped {
            // Back off a little before turning.
            r.command(MotionCommand::Backward).unwrap();
            let t = r.now() + 400;
            r.advance_to(t).unwrap();
            r.command(MotionCommand::Stop).unwrap();
        }
        // Front, right, back, left.
        let mut open = [false; 4];
        for (k, o) in open.iter_mut().enumerate() {
            *o = r.distance_cm().unwrap() >= WALL_BELOW_CM;
            if k < 3 {
                turn(&mut r, MotionCommand::TurnRight);
            }
        }
        turn(&mut r, MotionCommand::TurnRight);
        decisions += 1;
        let choice = match strategy {
            Strategy::RightHand => [1, 0, 3, 2].into_iter().find(|&k| open[k]).unwrap_or(2),
            Strategy::Random => {
                let ways: Vec<usize> = [0, 1, 3].into_iter().filter(|&k| open[k]).collect();
                if ways.is_empty() {
                    2
                } else {
                    ways[(rng.next_u64() % ways.len() as u64) as usize]
                }
            }
        };
        match choice {
            1 => turn(&mut r, MotionCommand::TurnRight),
            2 => turn(&mut r, MotionCommand::TurnAround),
            3 => turn(&mut r, MotionCommand::TurnLeft),
            _ => {}
        }
        last = r.color().unwrap();
        r.command(MotionCommand::Forward).unwrap();
    }
}

fn shipped() -> Vec<(String, Arc<Maze>)> {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../mazes");
    ["maze1-edge", "maze1-center", "maze2-edge", "maze2-center"]
        .into_iter()
        .map(|n| {
            let text = std::fs::read_to_string(format!("{dir}/{n}.maze")).unwrap();
            (n.to_string(), Arc::new(Maze::parse(&text).unwrap()))
        })
        .collect()
}

#[test]
fn a_sensor_only_robot_finds_every_goal() {
    for (name, maze) in shipped() {
        let shortest = maze.shortest_cm().unwrap();
        // The right hand on the wall finds goals at the edge.
        if name.ends_with("edge") {
            let o = explore(
                &maze,
                SimConfig::default(),
                Strategy::RightHand,
                0,
                4_000_000,
            )
            .unwrap_or_else(|| panic!("{name}: right hand"));
            assert!(o.walked_cm >= shortest);
            eprintln!(
                "{name}: right hand: goal after {:.0} s, {} decisions, walked {} cm, PAO {:.0}",
                o.found_at_ms as f64 / 1000.0,
                o.decisions,
                o.walked_cm,
                pao(o.walked_cm, shortest)
            );
        }
        // Random choices find every goal within the paper's 4000 s.
        let mut times = Vec::new();
        for seed in 1..=10 {
            let o = explore(
                &maze,
                SimConfig::default(),
                Strategy::Random,
                seed,
                4_000_000,
            )
            .unwrap_or_else(|| panic!("{name}: random walk {seed}"));
            assert!(o.walked_cm >= shortest, "{name}");
            times.push(o.found_at_ms as f64 / 1000.0);
        }
        times.sort_by(f64::total_cmp);
        eprintln!(
            "{name}: random walk: goal after {:.0}–{:.0} s (median {:.0})",
            times[0], times[9], times[5]
        );
        // Exploring takes the robot minutes, not seconds.
        assert!(times[5] > 120.0, "{name}: {times:?}");
    }
}

#[test]
fn sensor_noise_alone_does_not_stop_it() {
    for (name, maze) in shipped().into_iter().filter(|(n, _)| n.ends_with("edge")) {
        for seed in 1..=3 {
            let noise = Noise {
                ultrasonic_sd_cm: 2.0,
                ultrasonic_dropout: 0.02,
                color_error: 0.002,
                ..Noise::none()
            };
            let config = SimConfig {
                noise,
                seed,
                ..SimConfig::default()
            };
            let o = explore(&maze, config, Strategy::RightHand, seed, 4_000_000);
            assert!(o.is_some(), "{name}, noise seed {seed}");
        }
    }
}

#[test]
fn full_noise_is_reproducible() {
    // Drift and turn slip add up: a robot that never realigns (as the
    // paper's model) ends up scraping along walls — the reason the paper
    // evaluated on an exact simulator. A seed gives the same world again.
    let (_, maze) = shipped().remove(0);
    let run = |seed| {
        let config = SimConfig {
            noise: Noise::typical(),
            seed,
            ..SimConfig::default()
        };
        explore(&maze, config, Strategy::RightHand, 0, 300_000)
            .map(|o| (o.found_at_ms, o.decisions))
    };
    assert_eq!(run(5), run(5));
}
