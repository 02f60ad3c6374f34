//! What one simulated subject produced, as stored (one JSON line per
//! subject in `subjects.jsonl`, so a killed run loses nothing and resumes).

use serde::{Deserialize, Serialize};

/// One completed run of one subject: start to goal.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunRow {
    /// 1-based index of the run (the "consecutive solution").
    pub run: usize,
    /// ACT-R time at the start and at the goal, in seconds.
    pub start_s: f64,
    pub goal_s: f64,
    /// Distance walked (cells × cell size) and the shortest path, in cm.
    pub walked_cm: f64,
    pub shortest_cm: f64,
    /// Percentage above optimum: (walked − shortest) / shortest × 100.
    pub pao: f64,
}

/// Everything one subject did in its ACT-R time.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SubjectRecord {
    /// Environment name (maze1-edge, …).
    pub env: String,
    /// Strategy name (deterministic, random, gaussian).
    pub strategy: String,
    /// 0-based index of the subject within its environment and strategy.
    pub subject: usize,
    /// The seed of its ACT-R random stream (derived from the base seed).
    pub seed: u64,
    pub runs: Vec<RunRow>,
    /// Junction decisions with a real choice (at least two of right,
    /// straight and left open), and how many of them took the right-hand
    /// perimeter way.
    pub decisions: usize,
    pub perimeter_decisions: usize,
    /// Decisions after weighing "explore a new branch" / "take the best
    /// known way".
    pub explore_decisions: usize,
    pub exploit_decisions: usize,
    /// Exploration decisions (the weighing said "explore") with a real
    /// choice, and how many of them took the perimeter way: the perimeter
    /// share among exploration decisions only.
    pub explore_choice_decisions: usize,
    pub explore_perimeter_decisions: usize,
    /// The first run as a whole trajectory: whether every decision with a
    /// real choice in it took the perimeter way (`None`: no first run, or
    /// no real choice in it).
    pub first_run_perimeter: Option<bool>,
    /// How often the robot was in each cell over all completed runs, row
    /// by row (`width × height` entries), for the heat maps.
    pub visits: Vec<u32>,
    pub width: usize,
    pub height: usize,
    /// Production firings, for speed figures.
    pub firings: u64,
}

impl SubjectRecord {
    /// The key that identifies a subject in a replication.
    pub fn key(&self) -> (String, String, usize) {
        (self.env.clone(), self.strategy.clone(), self.subject)
    }
}
