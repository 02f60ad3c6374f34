//! How fast one simulated subject runs: `cargo run --release -p navigation --example speed`.

use std::sync::Arc;
use std::time::Instant;

use actr_engine::Output;
use navigation::{run_subject, Strategy, SubjectConfig};

fn main() {
    let t = Instant::now();
    let mut firings = 0;
    let mut n = 0;
    for env in maze::ENVIRONMENTS {
        let m = Arc::new(maze::environment(env).expect("shipped"));
        for s in Strategy::ALL {
            for seed in 1..=(std::env::var("SEEDS")
                .ok()
                .and_then(|s| s.parse().ok())
                .unwrap_or(3))
            {
                let r = run_subject(m.clone(), &SubjectConfig::new(s, seed), Output::sink())
                    .expect("runs");
                firings += r.firings;
                n += 1;
            }
        }
    }
    let e = t.elapsed().as_secs_f64();
    println!("{n} subjects × 4000 s in {e:.2} s: {:.1} ms per subject, {:.0} firings per subject, {:.0} firings/s", e * 1000.0 / n as f64, firings as f64 / n as f64, firings as f64 / e);
}
