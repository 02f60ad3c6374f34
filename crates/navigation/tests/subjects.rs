//! The navigation model end to end: what issue 6 asks the model to show.

use std::sync::{Arc, Mutex};

use actr_engine::Output;
use maze::{environment, Maze, SimRobot, ENVIRONMENTS};
use navigation::{run_subject, run_with_robot, Strategy, SubjectConfig};

fn env(name: &str) -> Arc<Maze> {
    Arc::new(environment(name).expect("a shipped environment"))
}

#[test]
fn every_strategy_finds_the_goal_in_every_environment_within_4000_s() {
    for name in ENVIRONMENTS {
        for strategy in Strategy::ALL {
            let config = SubjectConfig::new(strategy, 7);
            let r = run_subject(env(name), &config, Output::sink()).expect("the model runs");
            let first = r.runs.first().unwrap_or_else(|| {
                panic!("{strategy} in {name}: no run reached the goal in 4000 s")
            });
            assert!(first.goal_s <= 4000.0);
            assert!(
                first.walked_cm >= first.shortest_cm,
                "{strategy} in {name}: walked less than the shortest path"
            );
        }
    }
}

#[test]
fn the_deterministic_strategy_walks_the_identical_path_in_every_run() {
    for name in ["maze1-edge", "maze2-edge"] {
        let runs: Vec<_> = (1..=3)
            .map(|seed| {
                run_subject(
                    env(name),
                    &SubjectConfig::new(Strategy::Deterministic, seed),
                    Output::sink(),
                )
                .expect("runs")
            })
            .collect();
        // Every subject (seed) walks the same runs.
        for r in &runs[1..] {
            let a: Vec<_> = runs[0]
                .runs
                .iter()
                .map(|x| (x.goal_s, x.walked_cm))
                .collect();
            let b: Vec<_> = r.runs.iter().map(|x| (x.goal_s, x.walked_cm)).collect();
            assert_eq!(
                a, b,
                "{name}: the deterministic strategy depends on the seed"
            );
        }
        // After the first run it settles on one solution: every later run
        // walks the same distance in the same time.
        let later = &runs[0].runs[1..];
        assert!(later.len() > 3, "{name}: too few runs");
        for w in later.windows(2) {
            assert_eq!(w[0].walked_cm, w[1].walked_cm, "{name}: runs differ");
            assert!(((w[0].goal_s - w[0].start_s) - (w[1].goal_s - w[1].start_s)).abs() < 1e-9);
        }
    }
}

#[test]
fn with_learning_later_runs_are_shorter_than_the_first() {
    for strategy in [Strategy::Gaussian, Strategy::RandomWalk] {
        let mut first = 0.0;
        let mut later = 0.0;
        let mut n = 0.0;
        for name in ENVIRONMENTS {
            for seed in 1..=3 {
                let r = run_subject(
                    env(name),
                    &SubjectConfig::new(strategy, seed),
                    Output::sink(),
                )
                .expect("runs");
                if r.runs.len() < 3 {
                    continue;
                }
                first += r.runs[0].pao;
                let tail = &r.runs[r.runs.len() - 3..];
                later += tail.iter().map(|x| x.pao).sum::<f64>() / 3.0;
                n += 1.0;
            }
        }
        assert!(
            n >= 6.0,
            "{strategy}: too few subjects with several runs ({n})"
        );
        let (first, later) = (first / n, later / n);
        assert!(later < first, "{strategy}: mean PAO of the last runs {later:.1} is not below the first run's {first:.1}");
    }
}

#[test]
fn the_same_seed_gives_a_byte_identical_trace() {
    let trace = |seed| {
        let (out, text, _) = Output::capture();
        let mut config = SubjectConfig::new(Strategy::Gaussian, seed);
        config.time_s = 300.0;
        config.trace = true;
        run_subject(env("maze1-center"), &config, out).expect("runs");
        text.text()
    };
    let a = trace(11);
    assert!(a.lines().count() > 1000, "a real trace");
    assert_eq!(a, trace(11));
    assert_ne!(a, trace(12));
}

#[test]
fn the_model_runs_over_the_nxt_protocol_and_finds_the_goal() {
    use nxt::{
        BrickConfig, DriveGeometry, EmulatedBrick, EmulatorLink, NxtConfig, NxtRobot, PortMap,
        RobotBody,
    };
    let maze = env("maze2-edge");
    let carried = SimRobot::new(maze.clone());
    let g = DriveGeometry {
        wheel_diameter_cm: carried.body().wheel_diameter_cm,
        track_cm: carried.body().track_cm,
    };
    let body = RobotBody::new(carried, PortMap::default(), g);
    let link = EmulatorLink::new(EmulatedBrick::with_config(body, BrickConfig::default()));
    let robot = NxtRobot::connect(
        link,
        NxtConfig {
            geometry: g,
            ..NxtConfig::default()
        },
    )
    .expect("the emulated brick answers");
    let shared: actr_robot::SharedRobot = Arc::new(Mutex::new(robot));
    let config = SubjectConfig::new(Strategy::Deterministic, 1);
    let r = run_with_robot(maze, shared, None, &config, Output::sink())
        .expect("runs over the protocol");
    assert_eq!(r.runs.len(), 1, "one run, ended at the goal: {:?}", r.runs);
    assert!(r.runs[0].goal_s < 4000.0);
}

#[test]
fn the_distance_computation_counts_with_human_like_errors() {
    // Every goal yields a distance for each known junction, in counted steps.
    let r = run_subject(
        env("maze1-edge"),
        &SubjectConfig::new(Strategy::Deterministic, 1),
        Output::sink(),
    )
    .expect("runs");
    assert!(r.runs.len() > 3);
    assert!(!r.goal_distances.is_empty(), "no distances computed");
    assert!(r.goal_distances.iter().all(|&(_, _, d)| d >= 0));
    // Without noise (the deterministic strategy) the counts never change
    // from one goal to the next …
    let changes = |r: &navigation::SubjectResult| {
        let mut n = 0;
        for a in &r.goal_distances {
            if r.goal_distances
                .iter()
                .any(|b| b.0 == a.0 + 1 && b.1 == a.1 && b.2 != a.2)
            {
                n += 1;
            }
        }
        n
    };
    assert_eq!(changes(&r), 0, "exact counting changed a distance");
    // … with activation noise, counting by retrieval errs now and then, so
    // the distances of the same junctions change between runs.
    let noisy: usize = (1..=4)
        .map(|seed| {
            changes(
                &run_subject(
                    env("maze1-edge"),
                    &SubjectConfig::new(Strategy::Gaussian, seed),
                    Output::sink(),
                )
                .expect("runs"),
            )
        })
        .sum();
    assert!(noisy > 0, "noisy counting never erred");
}
