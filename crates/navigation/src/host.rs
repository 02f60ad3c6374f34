//! The navigation model's Lisp functions, provided by the host as ACT-R
//! host commands (as the paper's model had them as Lisp defuns): compass
//! arithmetic, the weighing of a junction's ways, and the bookkeeping of a
//! run with the rating function (policy iteration: each junction way used
//! in a run is rated by the time from its last use to the goal, keeping the
//! better value).

use std::sync::{Arc, Mutex};

use actr_engine::{ChunkId, Engine, Kernel, Value};
use maze::{Maze, PathRecorder};

use crate::Strategy;

/// The performance value of a way that leads to a dead end: never taken
/// again.
pub const DEAD_END: f64 = 10_000.0;

/// The "very poor" value of a purged branch or a way that closed a loop:
/// taken again only when nothing better is left (junctions with the same
/// distances are confused, so such a mark can be wrong).
pub const VERY_POOR: f64 = 5_000.0;

/// The model's free parameters (docs/navigation.md gives the reasons).
#[derive(Clone, Debug)]
pub struct NavParams {
    /// Seconds: the best known way is taken with probability
    /// `1 / (1 + performance / exploit_scale_s)` when there are also new ways.
    pub exploit_scale_s: f64,
    /// Random-walk strategy: utility noise `:egs`.
    pub random_egs: f64,
    /// Random-walk strategy: reward at the goal and at a dead end.
    pub goal_reward: f64,
    pub dead_end_reward: f64,
    /// Gaussian strategy: centres of the offsets for right, straight, left.
    pub gaussian_centres: [f32; 3],
    /// Gaussian strategy: the act-r-noise s around the centres.
    pub gaussian_s: f32,
}

impl Default for NavParams {
    fn default() -> Self {
        NavParams {
            exploit_scale_s: 60.0,
            random_egs: 1.0,
            goal_reward: 100.0,
            dead_end_reward: -20.0,
            gaussian_centres: [4.0, 2.0, 0.0],
            gaussian_s: 0.5,
        }
    }
}

/// One completed run, from the start to the goal.
#[derive(Clone, Debug)]
pub struct RunRecord {
    /// 1-based.
    pub index: usize,
    /// Model time when the run started and when the goal was reached (s).
    pub start_s: f64,
    pub goal_s: f64,
    /// Distance walked, in cells × cell size (as the shortest path).
    pub walked_cm: f64,
    pub shortest_cm: f64,
    pub pao: f64,
}

/// One decision at a junction.
#[derive(Clone, Debug)]
pub struct Decision {
    /// The run it belongs to (1-based).
    pub run: usize,
    pub time_s: f64,
    /// The junction's signature: distance classes north, east, south, west.
    pub signature: [i64; 4],
    /// The compass direction taken.
    pub turn: String,
    /// Whether the way taken is the one a right-hand perimeter strategy
    /// takes (the first open of right, straight, left).
    pub perimeter: bool,
    /// How many of right, straight and left were open (a real choice
    /// needs at least two).
    pub choices: usize,
    /// What the weighing said: explore, exploit, purge or loop.
    pub choice: String,
}

/// Puts the simulated robot back at the start; returns the start heading
/// (north, east, …) and the path walked since the last call.
pub type Restart = Box<dyn FnMut() -> (String, Option<PathRecorder>) + Send>;

/// What the host functions share.
pub struct NavState {
    maze: Arc<Maze>,
    strategy: Strategy,
    params: NavParams,
    restart: Option<Restart>,
    run: usize,
    run_start_ms: u64,
    /// This run's decisions: (signature, turn, time ms).
    taken: Vec<([i64; 4], String, u64)>,
    /// Each junction entered in this run: its signature, the way it was
    /// first entered by, and the decision at another junction that led
    /// into it (its parent in the search).
    entries: Vec<Entry>,
    last_choice: String,
    junctions: Junctions,
    pub runs: Vec<RunRecord>,
    pub all_decisions: Vec<Decision>,
    /// The distance computation at each goal: (run, junction signature,
    /// counted steps to the goal).
    pub goal_distances: Vec<(usize, [i64; 4], i64)>,
    pub paths: Vec<PathRecorder>,
}

impl NavState {
    pub fn new(
        maze: Arc<Maze>,
        strategy: Strategy,
        params: NavParams,
        restart: Option<Restart>,
    ) -> NavState {
        NavState {
            maze,
            strategy,
            params,
            restart,
            run: 0,
            run_start_ms: 0,
            taken: Vec::new(),
            entries: Vec::new(),
            last_choice: String::new(),
            junctions: Junctions::default(),
            runs: Vec::new(),
            all_decisions: Vec::new(),
            goal_distances: Vec::new(),
            paths: Vec::new(),
        }
    }
}

#[derive(Clone, Debug)]
struct Entry {
    signature: [i64; 4],
    back: String,
    parent: Option<([i64; 4], String)>,
}

type Args<'a> = &'a [Option<Value>];
type HostResult = Result<Option<Value>, String>;

const DIRS: [&str; 4] = ["NORTH", "EAST", "SOUTH", "WEST"];

fn name_of(k: &Kernel, v: Option<Value>) -> Result<String, String> {
    match v {
        Some(Value::Chunk(c)) => Ok(k.chunk_name(c).to_string()),
        Some(Value::Symbol(s)) => Ok(k.names.symbol_name(s).to_string()),
        other => Err(format!("a name was expected, not {other:?}")),
    }
}

fn number_of(v: Option<Value>) -> Option<f64> {
    v.and_then(Value::as_number)
}

fn int_of(v: Option<Value>) -> Result<i64, String> {
    number_of(v)
        .map(|x| x as i64)
        .ok_or_else(|| "a number was expected".to_string())
}

fn chunk(k: &mut Kernel, name: &str) -> Option<Value> {
    Some(Value::Chunk(k.chunk_for_name(name)))
}

fn rotate(dir: &str, quarter_turns: usize) -> Result<&'static str, String> {
    let i = DIRS
        .iter()
        .position(|d| *d == dir)
        .ok_or_else(|| format!("{dir} is not a compass direction"))?;
    Ok(DIRS[(i + quarter_turns) % 4])
}

fn signature(args: Args<'_>) -> Result<[i64; 4], String> {
    Ok([
        int_of(args[0])?,
        int_of(args[1])?,
        int_of(args[2])?,
        int_of(args[3])?,
    ])
}

/// The junction chunks of declarative memory by signature and turn, so that
/// finding one is a hash look-up instead of a search of DM. It catches up
/// with DM on each use: DM only grows (chunks are appended, never removed),
/// and a junction chunk's signature and turn never change once it is in DM
/// (only its performance does), so a chunk indexed stays right.
#[derive(Default)]
pub struct Junctions {
    /// DM members already looked at.
    scanned: usize,
    /// The first (oldest) DM chunk for each (signature, resolved turn), as
    /// a search of DM in insertion order finds it.
    first: actr_engine::symbols::FxHashMap<([i64; 4], ChunkId), ChunkId>,
    /// NORTH, EAST, SOUTH, WEST, TURN.
    slots: Option<[actr_engine::symbols::SlotId; 5]>,
}

impl Junctions {
    fn slots(&mut self, k: &mut Kernel) -> [actr_engine::symbols::SlotId; 5] {
        *self.slots.get_or_insert_with(|| {
            [
                k.names.slot(DIRS[0]),
                k.names.slot(DIRS[1]),
                k.names.slot(DIRS[2]),
                k.names.slot(DIRS[3]),
                k.names.slot("TURN"),
            ]
        })
    }

    /// The signature and resolved turn of a chunk, if it has all five slots
    /// with whole numbers and a chunk.
    fn key_of(
        k: &Kernel,
        slots: &[actr_engine::symbols::SlotId; 5],
        c: ChunkId,
    ) -> Option<([i64; 4], ChunkId)> {
        let ch = k.chunks.chunk(c);
        let mut sig = [0i64; 4];
        for (i, s) in slots[..4].iter().enumerate() {
            let x = ch.get(*s)?.as_number()?;
            if x.fract() != 0.0 {
                return None;
            }
            sig[i] = x as i64;
        }
        let turn = ch.get(slots[4])?.as_chunk()?;
        Some((sig, k.chunks.resolve(turn)))
    }

    fn catch_up(&mut self, k: &mut Kernel) {
        let slots = self.slots(k);
        while let Some(&c) = k.dm.members.get(self.scanned) {
            self.scanned += 1;
            if let Some(key) = Self::key_of(k, &slots, c) {
                self.first.entry(key).or_insert(c);
            }
        }
    }

    /// The junction chunk for a signature and a turn: the one being built
    /// in the imaginal buffer, or the one in declarative memory.
    fn find(&mut self, k: &mut Kernel, sig: [i64; 4], turn: &str) -> Option<ChunkId> {
        let turn = k.chunk_for_name(turn);
        let slots = self.slots(k);
        let wanted = Some((sig, k.chunks.resolve(turn)));
        if let Some(b) = k.find_buffer("IMAGINAL") {
            if let Some(c) = k.buffer_chunk(b) {
                if Self::key_of(k, &slots, c) == wanted {
                    return Some(c);
                }
            }
        }
        self.catch_up(k);
        let found = wanted.and_then(|key| self.first.get(&key).copied());
        debug_assert_eq!(
            found,
            search_dm(k, &slots, sig, turn),
            "junction index out of date"
        );
        found
    }
}

/// The junction chunk in DM by a search of DM (what the index stands for;
/// debug builds check the index against it).
fn search_dm(
    k: &Kernel,
    slots: &[actr_engine::symbols::SlotId; 5],
    sig: [i64; 4],
    turn: ChunkId,
) -> Option<ChunkId> {
    use actr_engine::module::{Modifier, Request, SlotSpec};
    let mut request = Request::default();
    for (i, &slot) in slots[..4].iter().enumerate() {
        request.slots.push(SlotSpec {
            modifier: Modifier::Eq,
            slot,
            value: Some(Value::Int(sig[i])),
        });
    }
    request.slots.push(SlotSpec {
        modifier: Modifier::Eq,
        slot: slots[4],
        value: Some(Value::Chunk(turn)),
    });
    k.exact_matches(&request).into_iter().next()
}

fn performance_of(k: &Kernel, c: ChunkId) -> Option<f64> {
    let slot = k.names.find_slot("PERFORMANCE")?;
    number_of(k.chunks.chunk(c).get(slot))
}

fn set_performance(k: &mut Kernel, c: ChunkId, perf: f64) {
    let slot = k.names.slot("PERFORMANCE");
    let value = Some(Value::Float(f64::from(perf as f32)));
    if k.chunks.chunk(c).in_dm() {
        k.dm_set_slot(c, slot, value);
    } else {
        k.chunks.chunk_mut(c).set(slot, value);
    }
}

/// Register a host command that works on the shared navigation state (each
/// model gets its own instance of the command, all sharing `state`).
fn with_state<F>(engine: &mut Engine, state: &Arc<Mutex<NavState>>, name: &str, f: F)
where
    F: Fn(&mut NavState, &mut Kernel, Args<'_>) -> HostResult + Clone + Send + 'static,
{
    let state = state.clone();
    engine.register_command(
        name,
        Box::new(move || {
            let state = state.clone();
            let f = f.clone();
            Box::new(move |k: &mut Kernel, a: Args<'_>| -> HostResult {
                let mut st = state.lock().unwrap_or_else(|e| e.into_inner());
                f(&mut st, k, a)
            })
        }),
    );
}

/// Register the host functions with an engine.
pub fn register(engine: &mut Engine, state: &Arc<Mutex<NavState>>) {
    // Compass arithmetic.
    for (name, turns) in [("RIGHT-OF", 1usize), ("BACK-OF", 2), ("LEFT-OF", 3)] {
        engine.register_command(
            name,
            Box::new(move || {
                Box::new(move |k: &mut Kernel, a: Args<'_>| -> HostResult {
                    let d = name_of(k, a.first().copied().flatten())?;
                    let r = rotate(&d, turns)?;
                    Ok(chunk(k, r))
                })
            }),
        );
    }
    engine.register_command(
        "DIRECTION-OF",
        Box::new(|| {
            Box::new(|k: &mut Kernel, a: Args<'_>| -> HostResult {
                let rel = name_of(k, a.first().copied().flatten())?;
                let i = ["RIGHT", "STRAIGHT", "LEFT", "BACK"]
                    .iter()
                    .position(|r| *r == rel)
                    .ok_or_else(|| format!("{rel} is not right, straight, left or back"))?;
                Ok(a.get(i + 1).copied().flatten())
            })
        }),
    );
    // Weighing a junction's ways.
    with_state(engine, state, "WEIGH-WAYS", |st, k, a| {
        let dists: Vec<i64> = (0..3)
            .map(|i| int_of(a.get(i).copied().flatten()))
            .collect::<Result<_, _>>()?;
        let perfs: Vec<Option<f64>> = (3..6)
            .map(|i| number_of(a.get(i).copied().flatten()))
            .collect();
        let new = (0..3).any(|i| dists[i] > 0 && perfs[i].is_none());
        let rated = |lo: f64, hi: f64| -> Vec<f64> {
            perfs
                .iter()
                .flatten()
                .copied()
                .filter(|&p| p >= lo && p < hi)
                .collect()
        };
        let good = rated(0.0, VERY_POOR);
        let poor = rated(VERY_POOR, DEAD_END);
        let unrated_taken = perfs.iter().flatten().any(|&p| p < 0.0);
        let best = good.iter().copied().fold(f64::INFINITY, f64::min);
        let choice = if new && !good.is_empty() {
            if st.strategy == Strategy::Deterministic {
                "EXPLOIT"
            } else {
                let p_exploit = 1.0 / (1.0 + best / st.params.exploit_scale_s);
                if f64::from(k.rng.random_float(1.0)) < p_exploit {
                    "EXPLOIT"
                } else {
                    "EXPLORE"
                }
            }
        } else if new {
            "EXPLORE"
        } else if !good.is_empty() {
            "EXPLOIT"
        } else if unrated_taken {
            "LOOP"
        } else if !poor.is_empty() {
            // Nothing better left: the least bad way.
            "EXPLOIT"
        } else {
            "PURGE"
        };
        st.last_choice = choice.to_string();
        Ok(chunk(k, choice))
    });
    engine.register_command(
        "RELATIVE-OF",
        Box::new(|| {
            Box::new(|k: &mut Kernel, a: Args<'_>| -> HostResult {
                let way = name_of(k, a.first().copied().flatten())?;
                for (i, rel) in ["RIGHT", "STRAIGHT", "LEFT", "BACK"].iter().enumerate() {
                    if name_of(k, a.get(i + 1).copied().flatten())? == way {
                        return Ok(chunk(k, rel));
                    }
                }
                Err(format!("{way} is none of the four ways"))
            })
        }),
    );
    with_state(engine, state, "PURGE-BRANCH", |st, k, a| {
        let sig = signature(a)?;
        let back = name_of(k, a.get(4).copied().flatten())?;
        // The way taken at the junction before, which led into
        // this dead branch, is a dead end too.
        let entry = st.entries.iter().find(|e| e.signature == sig).cloned();
        if let Some((s, turn)) = entry.as_ref().and_then(|e| e.parent.clone()) {
            if let Some(c) = st.junctions.find(k, s, &turn) {
                set_performance(k, c, VERY_POOR);
            }
        }
        // Leave by the way this junction was first entered in
        // this run. If that is the way just come (junctions with
        // the same distances are confused), take another open
        // way at random so that the robot cannot be caught
        // between a junction and a dead end.
        let entry = match entry.map(|e| e.back) {
            Some(e) if e != back => e,
            _ => {
                let others: Vec<&str> = DIRS
                    .iter()
                    .enumerate()
                    .filter(|&(i, d)| sig[i] > 0 && *d != back)
                    .map(|(_, d)| *d)
                    .collect();
                if others.is_empty() {
                    back
                } else if st.strategy == Strategy::Deterministic {
                    others[0].to_string()
                } else {
                    let i = k.rng.random_int(others.len() as u64) as usize;
                    others[i].to_string()
                }
            }
        };
        Ok(chunk(k, &entry))
    });
    with_state(engine, state, "BEST-KNOWN", |st, k, a| {
        let rels = ["RIGHT", "STRAIGHT", "LEFT"];
        let perfs: Vec<Option<f64>> = (0..3)
            .map(|i| number_of(a.get(i).copied().flatten()))
            .collect();
        let mut best: Option<(f64, &str)> = None;
        for (i, rel) in rels.iter().enumerate() {
            if let Some(p) = perfs[i] {
                if (0.0..VERY_POOR).contains(&p) && best.is_none_or(|(b, _)| p < b) {
                    best = Some((p, rel));
                }
            }
        }
        if let Some((_, rel)) = best {
            return Ok(chunk(k, rel));
        }
        // Only very poor ways are left: the deterministic strategy
        // takes the first (right before straight before left), the
        // others one at random, so as not to circle for ever.
        let poor: Vec<&str> = rels
            .iter()
            .enumerate()
            .filter(|&(i, _)| perfs[i].is_some_and(|p| (VERY_POOR..DEAD_END).contains(&p)))
            .map(|(_, r)| *r)
            .collect();
        let rel = match poor.len() {
            0 => return Err("no rated way to take".into()),
            1 => poor[0],
            _ if st.strategy == Strategy::Deterministic => poor[0],
            n => poor[k.rng.random_int(n as u64) as usize],
        };
        Ok(chunk(k, rel))
    });
    with_state(engine, state, "NEW-WAY-P", |st, k, a| {
        let sig = signature(a)?;
        let turn = name_of(k, a.get(4).copied().flatten())?;
        let t = k.sym_t;
        Ok(st
            .junctions
            .find(k, sig, &turn)
            .is_none()
            .then_some(Value::Symbol(t)))
    });
    // Bookkeeping of the run.
    with_state(engine, state, "USE-JUNCTION", |st, k, a| {
        let sig = signature(a)?;
        let turn = name_of(k, a.get(4).copied().flatten())?;
        let back = a
            .get(5)
            .copied()
            .flatten()
            .map(|v| name_of(k, Some(v)))
            .transpose()?;
        // The right-hand perimeter choice, from the arrival heading.
        let (perimeter, choices) = match &back {
            Some(b) => {
                let heading = rotate(b, 2)?;
                let open = |d: &str| {
                    DIRS.iter()
                        .position(|x| *x == d)
                        .is_some_and(|i| sig[i] > 0)
                };
                let order = [rotate(heading, 1)?, heading, rotate(heading, 3)?];
                let choices = order.iter().filter(|d| open(d)).count();
                (
                    order.into_iter().find(|d| open(d)) == Some(turn.as_str()),
                    choices,
                )
            }
            None => (false, 0),
        };
        let decision = Decision {
            run: st.run,
            time_s: k.now as f64 / 1000.0,
            signature: sig,
            turn: turn.clone(),
            perimeter,
            choices,
            choice: st.last_choice.clone(),
        };
        st.all_decisions.push(decision);
        if let Some(b) = back {
            if !st.entries.iter().any(|e| e.signature == sig) {
                let parent = st
                    .taken
                    .iter()
                    .rev()
                    .find(|(s, _, _)| *s != sig)
                    .map(|(s, t, _)| (*s, t.clone()));
                st.entries.push(Entry {
                    signature: sig,
                    back: b,
                    parent,
                });
            }
        }
        st.taken.push((sig, turn, k.now));
        Ok(Some(Value::Symbol(k.sym_t)))
    });
    with_state(engine, state, "MARK-DEAD-END", |st, k, _a| {
        if let Some((sig, turn, _)) = st.taken.last().cloned() {
            if let Some(c) = st.junctions.find(k, sig, &turn) {
                set_performance(k, c, DEAD_END);
            }
        }
        Ok(Some(Value::Symbol(k.sym_t)))
    });
    with_state(engine, state, "MARK-LOOP", |st, k, _a| {
        // The last way taken that is not rated yet.
        for (sig, turn, _) in st.taken.iter().rev() {
            if let Some(c) = st.junctions.find(k, *sig, turn) {
                if performance_of(k, c).is_some_and(|p| p < 0.0) {
                    set_performance(k, c, VERY_POOR);
                    break;
                }
            }
        }
        Ok(Some(Value::Symbol(k.sym_t)))
    });
    with_state(engine, state, "RATE-RUN", |st, k, _a| {
        let now = k.now;
        // Policy iteration: each way's value is the time from its
        // last use in this run to the goal; keep the better one.
        let mut last_use: Vec<([i64; 4], String, u64)> = Vec::new();
        for (sig, turn, t) in &st.taken {
            match last_use
                .iter_mut()
                .find(|(s, tr, _)| s == sig && tr == turn)
            {
                Some(e) => e.2 = *t,
                None => last_use.push((*sig, turn.clone(), *t)),
            }
        }
        for (sig, turn, t) in last_use {
            if let Some(c) = st.junctions.find(k, sig, &turn) {
                let new = (now - t) as f64 / 1000.0;
                match performance_of(k, c) {
                    Some(old) if old >= DEAD_END => {}
                    Some(old) if old >= 0.0 && old <= new => {}
                    _ => set_performance(k, c, new),
                }
            }
        }
        Ok(Some(Value::Symbol(k.sym_t)))
    });
    with_state(engine, state, "RESTART", |st, k, _a| {
        let heading = st.maze.start_heading().name().to_ascii_uppercase();
        let (heading, path) = match st.restart.as_mut() {
            Some(f) => {
                let (h, p) = f();
                (h.to_ascii_uppercase(), p)
            }
            None => {
                // A real robot cannot be put back: the subject
                // ends at the goal.
                if st.run > 0 {
                    k.schedule_break(actr_engine::ModuleId::PROCEDURAL, 0);
                }
                (heading, None)
            }
        };
        if st.run > 0 {
            // The run that just ended at the goal.
            let shortest = st.maze.shortest_cm().unwrap_or(0.0);
            let walked = path
                .as_ref()
                .map(|p| p.grid_length_cm(&st.maze))
                .unwrap_or(0.0);
            let record = RunRecord {
                index: st.run,
                start_s: st.run_start_ms as f64 / 1000.0,
                goal_s: k.now as f64 / 1000.0,
                walked_cm: walked,
                shortest_cm: shortest,
                pao: if shortest > 0.0 {
                    maze::pao(walked, shortest)
                } else {
                    0.0
                },
            };
            st.runs.push(record);
            if let Some(p) = path {
                st.paths.push(p);
            }
        }
        // The robot sees a new scene at the start.
        k.clear_visicon();
        st.run += 1;
        st.run_start_ms = k.now;
        st.taken.clear();
        st.entries.clear();
        Ok(chunk(k, &heading))
    });
    // Distance computation: from the waypoints in memory, the counted
    // distance (in steps) of every known junction to the goal.
    with_state(engine, state, "GOAL-DISTANCES", |st, k, a| {
        let last = signature(a)?;
        let to_goal =
            steps_of(k, a.get(4).copied().flatten()).ok_or("steps must be a number chunk")?;
        let distances = goal_distances(k, last, to_goal);
        let run = st.run;
        for (sig, d) in &distances {
            st.goal_distances.push((run, *sig, *d));
            store_goal_distance(k, *sig, *d);
        }
        Ok(Some(Value::Symbol(k.sym_t)))
    });
    // The gaussian perimeter strategy's utility offsets.
    {
        let state = state.clone();
        engine.register_utility_offset(
            "GAUSSIAN-PERIMETER",
            Box::new(move || {
                let (centres, s) = {
                    let st = state.lock().unwrap_or_else(|e| e.into_inner());
                    (st.params.gaussian_centres, st.params.gaussian_s)
                };
                Box::new(move |k: &mut Kernel, production| {
                    let i = match k.names.symbol_name(production) {
                        "EXPLORE-RIGHT" => 0,
                        "EXPLORE-STRAIGHT" => 1,
                        "EXPLORE-LEFT" => 2,
                        _ => return None,
                    };
                    Some(centres[i] + k.rng.noise(s))
                })
            }),
        );
    }
}

/// The number a number chunk (`N12`) stands for.
fn steps_of(k: &Kernel, v: Option<Value>) -> Option<i64> {
    match v? {
        Value::Chunk(c) => k.chunk_name(c).strip_prefix('N')?.parse().ok(),
        Value::Int(i) => Some(i),
        _ => None,
    }
}

/// Dijkstra over the waypoints in declarative memory (the newest waypoint
/// of each pair of junctions counts), from the goal.
fn goal_distances(k: &Kernel, last: [i64; 4], to_goal: i64) -> Vec<([i64; 4], i64)> {
    let slot = |n: &str| k.names.find_slot(n);
    let (Some(steps), Some(fnorth)) = (slot("STEPS"), slot("FROM-NORTH")) else {
        return Vec::new();
    };
    let from_slots: Vec<_> = ["FROM-NORTH", "FROM-EAST", "FROM-SOUTH", "FROM-WEST"]
        .iter()
        .filter_map(|n| slot(n))
        .collect();
    let to_slots: Vec<_> = DIRS.iter().filter_map(|n| slot(n)).collect();
    if from_slots.len() < 4 || to_slots.len() < 4 {
        return Vec::new();
    }
    let sig_of = |c: ChunkId, slots: &[actr_engine::symbols::SlotId]| -> Option<[i64; 4]> {
        let ch = k.chunks.chunk(c);
        let mut out = [0i64; 4];
        for (i, s) in slots.iter().enumerate() {
            out[i] = number_of(ch.get(*s))? as i64;
        }
        Some(out)
    };
    let mut edges: Vec<([i64; 4], [i64; 4], i64)> = Vec::new();
    for &c in k.dm.with_slot(fnorth) {
        let (Some(a), Some(b), Some(w)) = (
            sig_of(c, &from_slots),
            sig_of(c, &to_slots),
            steps_of(k, k.chunks.chunk(c).get(steps)),
        ) else {
            continue;
        };
        match edges
            .iter_mut()
            .find(|(x, y, _)| (*x == a && *y == b) || (*x == b && *y == a))
        {
            Some(e) => e.2 = w,
            None => edges.push((a, b, w)),
        }
    }
    let mut dist: Vec<([i64; 4], i64)> = vec![(last, to_goal)];
    let mut done: Vec<[i64; 4]> = Vec::new();
    while let Some((i, &(node, d))) = dist
        .iter()
        .enumerate()
        .filter(|(_, (n, _))| !done.contains(n))
        .min_by_key(|(_, (_, d))| *d)
    {
        let _ = i;
        done.push(node);
        for &(a, b, w) in &edges {
            let other = if a == node {
                b
            } else if b == node {
                a
            } else {
                continue;
            };
            let nd = d + w;
            match dist.iter_mut().find(|(n, _)| *n == other) {
                Some(e) if e.1 <= nd => {}
                Some(e) => e.1 = nd,
                None => dist.push((other, nd)),
            }
        }
    }
    dist
}

/// Remember a junction's distance to the goal as a `goal-distance` chunk.
fn store_goal_distance(k: &mut Kernel, sig: [i64; 4], d: i64) {
    let mut slots: Vec<_> = DIRS
        .iter()
        .zip(sig)
        .map(|(n, v)| (k.names.slot(n), Value::Int(v)))
        .collect();
    slots.push((k.names.slot("STEPS"), Value::Int(d)));
    let name = k.chunks.new_name(&mut k.names, "GOAL-DISTANCE");
    let c = k.chunks.create(name, slots);
    match k.dm_find_equal(c) {
        Some(existing) => k.dm_add_reference(existing),
        None => k.dm_add(c),
    }
}
