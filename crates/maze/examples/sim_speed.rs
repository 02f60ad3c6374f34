//! How fast is the simulator? Drives `SUBJECTS` random-walking robots for
//! 4000 s of model time each in a shipped maze, polling the sensors every
//! 50 ms as the paper's vision module does, and prints the wall time.
//!
//! `cargo run --release -p maze --example sim_speed [SUBJECTS] [polled|events]`
//! `events` advances straight to `SimRobot::next_change_at` instead of polling.

use std::sync::Arc;
use std::time::Instant;

use maze::{Color, Maze, MotionCommand, MotionState, Rng, Robot, SimRobot};

fn turn(r: &mut SimRobot, cmd: MotionCommand) {
    r.command(cmd).unwrap();
    if let MotionState::Turning { until: Some(t) } = r.motion().unwrap() {
        r.advance_to(t).unwrap();
    }
}

fn main() {
    let subjects: u64 = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(1200);
    let events = std::env::args().nth(2).as_deref() == Some("events");
    let text = include_str!("../../../mazes/maze1-center.maze");
    let maze = Arc::new(Maze::parse(text).unwrap());
    let start = Instant::now();
    let (mut calls, mut goals) = (0u64, 0u64);
    for s in 0..subjects {
        let mut r = SimRobot::new(maze.clone());
        let mut rng = Rng::new(s);
        let mut last = r.color().unwrap();
        r.command(MotionCommand::Forward).unwrap();
        while r.now() < 4_000_000 {
            let t = if events {
                r.next_change_at()
                    .map_or(r.now() + 50, |t| t.max(r.now() + 1))
            } else {
                r.now() + 50
            };
            r.advance_to(t).unwrap();
            calls += 1;
            let bumped = r.touch().unwrap().any();
            let c = r.color().unwrap();
            if !bumped && (c == last || c == Color::White) {
                last = c;
                continue;
            }
            let t = r.now() + 200;
            r.advance_to(t).unwrap();
            r.command(MotionCommand::Stop).unwrap();
            if r.color().unwrap() == Color::Blue {
                goals += 1;
                r.reset_to_start();
            }
            let mut open = [false; 4];
            for o in open.iter_mut() {
                *o = r.distance_cm().unwrap() >= 40;
                turn(&mut r, MotionCommand::TurnRight);
            }
            let ways: Vec<usize> = [0, 1, 3].into_iter().filter(|&k| open[k]).collect();
            let k = if ways.is_empty() {
                2
            } else {
                ways[(rng.next_u64() % ways.len() as u64) as usize]
            };
            match k {
                1 => turn(&mut r, MotionCommand::TurnRight),
                2 => turn(&mut r, MotionCommand::TurnAround),
                3 => turn(&mut r, MotionCommand::TurnLeft),
                _ => {}
            }
            last = r.color().unwrap();
            r.command(MotionCommand::Forward).unwrap();
        }
    }
    let dt = start.elapsed().as_secs_f64();
    println!(
        "{subjects} subjects x 4000 s ({}): {dt:.2} s wall, {calls} advance+read rounds ({:.0} ns each), {goals} goals",
        if events { "event-driven" } else { "polled every 50 ms" },
        dt * 1e9 / calls as f64
    );
}
