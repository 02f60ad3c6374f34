//! The navigation model end to end: what issue 6 asks the model to show.

use std::sync::{Arc, Mutex};

use actr_engine::Output;
use maze::{environment, Maze, SimRobot, ENVIRONMENTS};
use navigation::{run_subject, run_with_robot, Strategy, SubjectConfig};

fn env(name: &str) -> Arc<Maze> {
    Arc::new(environment(name).expect("a shipped environment"))
}

/// Subjects per environment and strategy in these tests (the default
/// replication has 100; `cognav replicate` checks those by hand).
const SUBJECTS: u64 = 3;

#[test]
fn every_strategy_finds_the_goal_in_every_environment_within_4000_s() {
    for name in ENVIRONMENTS {
        for strategy in Strategy::ALL {
            for seed in 1..=SUBJECTS {
                let config = SubjectConfig::new(strategy, seed);
                let r = run_subject(env(name), &config, Output::sink()).expect("the model runs");
                let first = r.runs.first().unwrap_or_else(|| {
                    panic!("{strategy} in {name}, seed {seed}: no run reached the goal in 4000 s")
                });
                assert!(first.goal_s <= 4000.0);
                assert!(
                    first.walked_cm >= first.shortest_cm,
                    "{strategy} in {name}: walked less than the shortest path"
                );
                assert!(
                    !r.decisions.is_empty(),
                    "{strategy} in {name}: no decisions read from DM"
                );
            }
        }
    }
}

/// The cells of a subject's final solution: the path its last three runs
/// take most often.
fn final_path(maze: &Maze, r: &navigation::SubjectResult) -> Vec<Option<maze::Cell>> {
    let tail: Vec<_> = r
        .paths
        .iter()
        .rev()
        .take(3)
        .map(|p| {
            let mut cells = p.cells(maze);
            cells.dedup();
            cells
        })
        .collect();
    tail.iter()
        .max_by_key(|c| tail.iter().filter(|d| d == c).count())
        .cloned()
        .unwrap_or_default()
}

#[test]
fn the_deterministic_strategy_ends_on_the_same_path_for_95_percent_of_subjects() {
    for name in ["maze1-edge", "maze2-edge"] {
        let maze = env(name);
        let results: Vec<_> = (1..=20)
            .map(|seed| {
                run_subject(
                    maze.clone(),
                    &SubjectConfig::new(Strategy::Deterministic, seed),
                    Output::sink(),
                )
                .expect("runs")
            })
            .collect();
        // The first run is completely deterministic.
        for r in &results[1..] {
            assert_eq!(
                r.runs[0].walked_cm, results[0].runs[0].walked_cm,
                "{name}: run 1 differs"
            );
        }
        let paths: Vec<_> = results.iter().map(|r| final_path(&maze, r)).collect();
        let most = paths
            .iter()
            .map(|p| paths.iter().filter(|q| *q == p).count())
            .max()
            .unwrap_or(0);
        assert!(
            most * 100 >= 95 * paths.len(),
            "{name}: only {most} of {} subjects end on the same path",
            paths.len()
        );
    }
}

#[test]
fn decisions_say_whether_they_explored_and_whether_there_was_a_choice() {
    let r = run_subject(
        env("maze1-center"),
        &SubjectConfig::new(Strategy::Gaussian, 2),
        Output::sink(),
    )
    .expect("runs");
    let d = &r.decisions;
    assert!(d.iter().any(|x| x.choice == "EXPLORE"));
    assert!(d.iter().any(|x| x.choice == "EXPLOIT"));
    assert!(
        d.iter().any(|x| x.weighed),
        "no decision weighed exploring against exploiting"
    );
    assert!(d.iter().all(|x| x.real_choice == (x.choices >= 2)));
    assert!(d.iter().all(|x| x.run >= 1 && x.run <= r.runs.len() + 1));
    assert!(d
        .windows(2)
        .all(|w| (w[0].run, w[0].time_s) <= (w[1].run, w[1].time_s)));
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
    // Without activation noise (the deterministic strategy) counting makes
    // no errors: once the solution is settled, distances stop changing.
    let settled: Vec<_> = r
        .goal_distances
        .iter()
        .filter(|g| g.0 > r.runs.len() / 2)
        .cloned()
        .collect();
    let late = navigation::SubjectResult {
        goal_distances: settled,
        ..r.clone()
    };
    assert_eq!(
        changes(&late),
        0,
        "exact counting changed a distance on a settled path"
    );
    // With activation noise, counting by retrieval errs now and then, so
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

/// The trace, warnings and firings of a subject.
fn traced(run: impl FnOnce(Output) -> navigation::SubjectResult) -> (String, String, u64) {
    let (out, trace, warnings) = Output::capture();
    let r = run(out);
    (trace.text(), warnings.text(), r.firings)
}

#[test]
fn a_subject_runs_the_same_from_the_model_compiled_once_as_from_the_file() {
    let maze = env("maze2-center");
    let mut config = SubjectConfig::new(Strategy::Gaussian, 3);
    config.time_s = 1500.0;
    config.trace = true;
    // A source of its own: compiled by the first subject here.
    config.model = Arc::new(navigation::ModelSource::bundled());
    // From the file: a robot run_subject does not know loads it.
    let loaded = traced(|out| {
        let sim = Arc::new(Mutex::new(SimRobot::with_config(
            maze.clone(),
            navigation::sim_config(&config.settings.nav),
        )));
        let restart = navigation::restart_at_start(&sim, &maze);
        run_with_robot(maze.clone(), sim, Some(restart), &config, out).expect("runs")
    });
    assert!(
        loaded.0.contains("PRODUCTION-FIRED START-RUN"),
        "{}",
        loaded.0
    );
    for subject in ["the first (compiling)", "the second"] {
        let copied = traced(|out| run_subject(maze.clone(), &config, out).expect("runs"));
        assert!(
            copied == loaded,
            "{subject} subject's copy differs from the file's run"
        );
    }
}

#[test]
fn a_model_file_that_runs_while_it_loads_runs_each_subject_on_its_own_robot() {
    let maze = env("maze2-center");
    let dir = std::env::temp_dir().join(format!("nav-runs-at-load-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("runs.lisp");
    // Seeded: the run at load comes before the subject's seed.
    let text = format!(
        "{}\n(sgp :seed (7 0))\n(run 5)\n",
        navigation::BUNDLED_MODEL
    );
    std::fs::write(&file, text).unwrap();
    let mut config = SubjectConfig::new(Strategy::Gaussian, 3);
    config.time_s = 100.0;
    config.trace = true;
    config.model = Arc::new(navigation::ModelSource::from_file(&file).unwrap());
    let loaded = traced(|out| {
        let sim = Arc::new(Mutex::new(SimRobot::with_config(
            maze.clone(),
            navigation::sim_config(&config.settings.nav),
        )));
        let restart = navigation::restart_at_start(&sim, &maze);
        run_with_robot(maze.clone(), sim, Some(restart), &config, out).expect("runs")
    });
    assert!(loaded.0.contains("NXT-MOTOR"), "{}", loaded.0);
    for _ in 0..2 {
        let r = traced(|out| run_subject(maze.clone(), &config, out).expect("runs"));
        assert!(r == loaded, "a subject's run differs from the file's");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
