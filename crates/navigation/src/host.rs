//! What the host gives the navigation model, and what it observes.
//!
//! The model calls only the host commands of [`HOST_COMMANDS`]: none
//! chooses a way, draws a random number or reads the run's history from
//! outside declarative memory. The strategies' utility offsets
//! ([`EXPLORE_OR_EXPLOIT`], [`GAUSSIAN_PERIMETER`]) are ACT-R's
//! `:utility-offsets` hook: arithmetic on a production's utility with
//! ACT-R's own noise (`act-r-noise`, from the model's random stream); the
//! choice stays ACT-R's conflict resolution.
//!
//! The decisions are read back from the model's `junction-use` chunks in
//! declarative memory after the run ([`decisions`]): observation only.

use std::sync::{Arc, Mutex};

use actr_engine::{ChunkId, Engine, Kernel, Value};
use maze::{Maze, PathRecorder};

use crate::settings::NavParams;

/// The host commands the model file may call, and why each is not
/// cognition (docs/navigation.md lists them from here; a test checks the
/// model file against this list).
pub const HOST_COMMANDS: &[(&str, &str)] = &[
    (
        "restart",
        "the experimenter, not the subject: puts the robot back at the start (facing the start \
         heading, which it returns, as the experimenter tells the subject), records the run \
         that ended at the goal",
    ),
    (
        "goal-distances",
        "arithmetic of the paper's distance computation (shortest sums of the counted steps \
         stored in waypoint chunks); no decision uses its result",
    ),
];

/// The utility offset that weighs exploring against exploiting.
pub const EXPLORE_OR_EXPLOIT: &str = "explore-or-exploit";
/// The gaussian perimeter strategy's utility offsets.
pub const GAUSSIAN_PERIMETER: &str = "gaussian-perimeter";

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

/// One decision at a junction, as the model's `junction-use` chunk
/// records it.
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
    /// What the model chose: EXPLORE (a new way), EXPLOIT (the best known
    /// way), PURGE or LOOP.
    pub choice: String,
    /// Whether exploring and exploiting competed (a new way and a good
    /// known way were both there): an exploration decision.
    pub weighed: bool,
    /// Whether there was a real choice of way (two or more of right,
    /// straight and left open).
    pub real_choice: bool,
}

/// Puts the simulated robot back at the start; returns the start heading
/// (north, east, …) and the path walked since the last call.
pub type Restart = Box<dyn FnMut() -> (String, Option<PathRecorder>) + Send>;

/// What the host records of a subject.
pub struct NavState {
    maze: Arc<Maze>,
    restart: Option<Restart>,
    run: usize,
    run_start_ms: u64,
    pub runs: Vec<RunRecord>,
    /// The distance computation at each goal: (run, junction signature,
    /// counted steps to the goal).
    pub goal_distances: Vec<(usize, [i64; 4], i64)>,
    /// The waypoints' edges read so far (for the distance computation).
    waypoints: WaypointEdges,
    pub paths: Vec<PathRecorder>,
    pub(crate) paths_kept: crate::PathsKept,
    pub(crate) observer: Option<Arc<dyn crate::SubjectObserver>>,
    /// The observer's error that stopped the run.
    pub(crate) observer_error: Option<crate::ObserverError>,
}

impl NavState {
    pub fn new(maze: Arc<Maze>, restart: Option<Restart>) -> NavState {
        NavState {
            maze,
            restart,
            run: 0,
            run_start_ms: 0,
            runs: Vec::new(),
            goal_distances: Vec::new(),
            waypoints: WaypointEdges::default(),
            paths: Vec::new(),
            paths_kept: crate::PathsKept::All,
            observer: None,
            observer_error: None,
        }
    }
}

type Args<'a> = &'a [Option<Value>];
type HostResult = Result<Option<Value>, String>;

const DIRS: [&str; 4] = ["NORTH", "EAST", "SOUTH", "WEST"];

fn number_of(v: Option<Value>) -> Option<f64> {
    v.and_then(Value::as_number)
}

fn int_of(v: Option<Value>) -> Result<i64, String> {
    number_of(v)
        .map(|x| x as i64)
        .ok_or_else(|| "a number was expected".to_string())
}

fn signature(args: Args<'_>) -> Result<[i64; 4], String> {
    Ok([
        int_of(args[0])?,
        int_of(args[1])?,
        int_of(args[2])?,
        int_of(args[3])?,
    ])
}

/// Register a command that works on the shared state.
fn with_state(
    engine: &mut Engine,
    state: &Arc<Mutex<NavState>>,
    name: &str,
    f: fn(&mut NavState, &mut Kernel, Args<'_>) -> HostResult,
) {
    let state = state.clone();
    engine.register_command(
        name,
        Box::new(move || {
            let state = state.clone();
            Box::new(move |k: &mut Kernel, a: Args<'_>| {
                let mut st = state.lock().unwrap_or_else(|e| e.into_inner());
                f(&mut st, k, a)
            })
        }),
    );
}

/// Register the host commands of [`HOST_COMMANDS`].
pub fn register(engine: &mut Engine, state: &Arc<Mutex<NavState>>) {
    with_state(engine, state, "RESTART", restart);
    // Distance computation: from the waypoints in memory, the counted
    // distance (in steps) of every known junction to the goal.
    with_state(engine, state, "GOAL-DISTANCES", |st, k, a| {
        let last = signature(a)?;
        let to_goal =
            steps_of(k, a.get(4).copied().flatten()).ok_or("steps must be a number chunk")?;
        let distances = goal_distances(k, &mut st.waypoints, last, to_goal);
        let run = st.run;
        let slots = GoalDistanceSlots::new(k);
        for (sig, d) in &distances {
            st.goal_distances.push((run, *sig, *d));
            store_goal_distance(k, &slots, *sig, *d);
        }
        Ok(Some(Value::Symbol(k.symbol_t())))
    });
}

fn restart(st: &mut NavState, k: &mut Kernel, _a: Args<'_>) -> HostResult {
    let heading = st.maze.start_heading().name().to_ascii_uppercase();
    let (heading, path) = match st.restart.as_mut() {
        Some(f) => {
            let (h, p) = f();
            (h.to_ascii_uppercase(), p)
        }
        None => {
            // A real robot cannot be put back: the subject ends at the goal.
            if st.run > 0 {
                k.schedule_break(actr_engine::ModuleId::PROCEDURAL, 0);
            }
            (heading, None)
        }
    };
    if st.run > 0 {
        // The run that just ended at the goal.
        let shortest = st.maze.shortest_cm().unwrap_or(0.0);
        // As PathRecorder::grid_length_cm, keeping the cells.
        let cells = path.as_ref().map(|p| p.cells(&st.maze));
        let walked = cells
            .as_deref()
            .map(|c| PathRecorder::steps_of_cells(c) as f64 * f64::from(st.maze.cell_cm()))
            .unwrap_or(0.0);
        let run = RunRecord {
            index: st.run,
            start_s: st.run_start_ms as f64 / 1000.0,
            goal_s: k.now() as f64 / 1000.0,
            walked_cm: walked,
            shortest_cm: shortest,
            pao: if shortest > 0.0 {
                maze::pao(walked, shortest)
            } else {
                0.0
            },
        };
        if let Some(o) = &st.observer {
            let walked = path
                .as_ref()
                .zip(cells.as_deref())
                .map(|(path, cells)| crate::observe::Walked { path, cells });
            if let Err(e) = o.run_completed(&run, walked) {
                // The watcher failed (its file cannot be written): stop
                // now rather than compute what would be lost.
                st.observer_error.get_or_insert(e);
                k.schedule_break(actr_engine::ModuleId::PROCEDURAL, 0);
            }
        }
        st.runs.push(run);
        if let Some(p) = path {
            let kept = st.paths_kept;
            kept.keep(&mut st.paths, p);
        }
    }
    // The robot sees a new scene at the start.
    k.clear_visicon();
    st.run += 1;
    st.run_start_ms = k.now();
    Ok(Some(Value::Chunk(k.chunk_for_name(&heading))))
}

/// Register the utility offset functions a strategy may name.
pub fn register_offsets(engine: &mut Engine, p: &NavParams, strategy: crate::Strategy) {
    // Explore or exploit: EXPLOIT gets -w·ln(best / scale) plus act-r-noise
    // s, so it wins over EXPLORE (offset 0) with probability
    // 1 / (1 + (best / scale)^(w/s)) when no other noise is on: the better
    // the best known way, the likelier the conservative choice.
    let (scale, w) = (p.explore_scale_s, p.explore_weight);
    let s = strategy.explore_noise(p) as f32;
    engine.register_utility_offset(
        EXPLORE_OR_EXPLOIT,
        Box::new(move || {
            let mut slots = None;
            Box::new(move |k: &mut Kernel, production| {
                if k.names().symbol_name(production) != "EXPLOIT" {
                    return None;
                }
                let (goal, best) = *slots.get_or_insert_with(|| {
                    (k.find_buffer("GOAL"), k.names_mut().slot("BEST-PERF"))
                });
                let c = k.buffer_chunk(goal?)?;
                let perf = number_of(k.chunks().chunk(c).get(best))?.max(1e-3);
                let offset = -w * (perf / scale).ln();
                Some(offset as f32 + k.rng_mut().noise(s))
            })
        }),
    );
    let (centres, s) = (p.gaussian_centres, p.gaussian_s as f32);
    engine.register_utility_offset(
        GAUSSIAN_PERIMETER,
        Box::new(move || {
            Box::new(move |k: &mut Kernel, production| {
                let i = crate::strategy::EXPLORE_PRODUCTIONS
                    .iter()
                    .position(|p| *p == k.names().symbol_name(production))?;
                Some(centres[i] as f32 + k.rng_mut().noise(s))
            })
        }),
    );
}

/// The model's constants in its first goal chunk (see the model file).
pub fn set_goal_constants(k: &mut Kernel, p: &NavParams) -> Result<(), String> {
    let sym = k.names_mut().symbol("FIRST-GOAL");
    let goal = k
        .chunks()
        .find(sym)
        .ok_or("the model has no FIRST-GOAL chunk")?;
    for (slot, x) in [
        ("WALL-CM", p.wall_cm),
        ("DEAD-END", p.dead_end),
        ("VERY-POOR", p.very_poor),
        ("LOOP-MARK", p.loop_mark),
        // 0 switches the rule off: no run has that many purges.
        (
            "ESCAPE-AFTER",
            if p.escape_after > 0.0 {
                p.escape_after
            } else {
                1e9
            },
        ),
    ] {
        let s = k.names_mut().slot(slot);
        let v = if x.fract() == 0.0 {
            Value::Int(x as i64)
        } else {
            Value::Float(x)
        };
        k.chunks_mut().chunk_mut(goal).set(s, Some(v));
    }
    Ok(())
}

fn name_of(k: &Kernel, v: Option<Value>) -> Option<String> {
    match v? {
        Value::Chunk(c) => Some(k.chunk_name(c).to_string()),
        Value::Symbol(s) => Some(k.names().symbol_name(s).to_string()),
        _ => None,
    }
}

fn rotate(dir: &str, quarter_turns: usize) -> Option<&'static str> {
    let i = DIRS.iter().position(|d| *d == dir)?;
    Some(DIRS[(i + quarter_turns) % 4])
}

/// The decisions of a subject, from the `junction-use` chunks in
/// declarative memory (and the last one, if still in the imaginal
/// buffer), in order.
pub fn decisions(k: &Kernel) -> Vec<Decision> {
    let slot = |n: &str| k.names().find_slot(n);
    let (Some(trip), Some(order)) = (slot("TRIP"), slot("ORDER")) else {
        return Vec::new();
    };
    let mut uses: Vec<ChunkId> = k.dm().with_slot(trip).to_vec();
    if let Some(c) = k.find_buffer("IMAGINAL").and_then(|b| k.buffer_chunk(b)) {
        if k.chunks().chunk(c).get(trip).is_some() {
            uses.push(c);
        }
    }
    let get = |c: ChunkId, n: &str| slot(n).and_then(|s| k.chunks().chunk(c).get(s));
    let mut out: Vec<(i64, i64, Decision)> = Vec::new();
    for c in uses {
        let ch = k.chunks().chunk(c);
        let (Some(t), Some(o)) = (number_of(ch.get(trip)), number_of(ch.get(order))) else {
            continue;
        };
        let mut sig = [0i64; 4];
        for (i, d) in ["AT-NORTH", "AT-EAST", "AT-SOUTH", "AT-WEST"]
            .iter()
            .enumerate()
        {
            sig[i] = number_of(get(c, d)).unwrap_or(0.0) as i64;
        }
        let turn = name_of(k, get(c, "TURN")).unwrap_or_default();
        let from = name_of(k, get(c, "FROM"));
        // The right-hand perimeter choice, from the arrival heading.
        let (perimeter, choices) = match from.as_deref().and_then(|b| rotate(b, 2)) {
            Some(heading) => {
                let open = |d: &str| {
                    DIRS.iter()
                        .position(|x| *x == d)
                        .is_some_and(|i| sig[i] > 0)
                };
                let order: Vec<&str> = [1, 0, 3]
                    .iter()
                    .filter_map(|q| rotate(heading, *q))
                    .collect();
                let choices = order.iter().filter(|d| open(d)).count();
                (
                    order.into_iter().find(|d| open(d)) == Some(turn.as_str()),
                    choices,
                )
            }
            None => (false, 0),
        };
        out.push((
            t as i64,
            o as i64,
            Decision {
                run: t as usize,
                time_s: number_of(get(c, "TIME")).unwrap_or(0.0),
                signature: sig,
                turn,
                perimeter,
                choices,
                choice: name_of(k, get(c, "CHOICE")).unwrap_or_default(),
                weighed: name_of(k, get(c, "WEIGHED")).as_deref() == Some("YES"),
                real_choice: choices >= 2,
            },
        ));
    }
    out.sort_by_key(|(t, o, _)| (*t, *o));
    out.dedup_by_key(|(t, o, _)| (*t, *o));
    out.into_iter().map(|(_, _, d)| d).collect()
}

/// The number a number chunk (`N12`) stands for.
fn steps_of(k: &Kernel, v: Option<Value>) -> Option<i64> {
    match v? {
        Value::Chunk(c) => k.chunk_name(c).strip_prefix('N')?.parse().ok(),
        Value::Int(i) => Some(i),
        _ => None,
    }
}

/// The waypoint edges between junctions, read from declarative memory
/// (the newest waypoint of each pair of junctions counts), kept between
/// goals: waypoints only join DM, so each goal reads only the new ones.
#[derive(Default)]
pub(crate) struct WaypointEdges {
    /// How many chunks of DM's `FROM-NORTH` list were read, and the last
    /// of them (a list that no longer starts with them is read again).
    read: usize,
    last_read: Option<ChunkId>,
    /// (junction, junction, steps), in the order the pairs first appeared.
    edges: Vec<([i64; 4], [i64; 4], i64)>,
}

/// The slots a waypoint is read by.
struct WaypointSlots {
    steps: actr_engine::SlotId,
    from: [actr_engine::SlotId; 4],
    to: [actr_engine::SlotId; 4],
}

impl WaypointSlots {
    fn find(k: &Kernel) -> Option<WaypointSlots> {
        let slot = |n: &str| k.names().find_slot(n);
        let four = |names: [&str; 4]| -> Option<[actr_engine::SlotId; 4]> {
            Some([
                slot(names[0])?,
                slot(names[1])?,
                slot(names[2])?,
                slot(names[3])?,
            ])
        };
        Some(WaypointSlots {
            steps: slot("STEPS")?,
            from: four(["FROM-NORTH", "FROM-EAST", "FROM-SOUTH", "FROM-WEST"])?,
            to: four(["TO-NORTH", "TO-EAST", "TO-SOUTH", "TO-WEST"])?,
        })
    }
}

impl WaypointEdges {
    /// Bring the edges up to date with the waypoints in DM.
    fn update(&mut self, k: &Kernel, slots: &WaypointSlots) {
        let list = k.dm().with_slot(slots.from[0]);
        let still_prefix = self.read <= list.len()
            && (self.read == 0 || Some(list[self.read - 1]) == self.last_read);
        if !still_prefix {
            *self = WaypointEdges::default();
        }
        let sig_of = |c: ChunkId, of: &[actr_engine::SlotId; 4]| -> Option<[i64; 4]> {
            let ch = k.chunks().chunk(c);
            let mut out = [0i64; 4];
            for (o, s) in out.iter_mut().zip(of) {
                *o = number_of(ch.get(*s))? as i64;
            }
            Some(out)
        };
        for &c in &list[self.read..] {
            let (Some(a), Some(b), Some(w)) = (
                sig_of(c, &slots.from),
                sig_of(c, &slots.to),
                steps_of(k, k.chunks().chunk(c).get(slots.steps)),
            ) else {
                continue;
            };
            match self
                .edges
                .iter_mut()
                .find(|(x, y, _)| (*x == a && *y == b) || (*x == b && *y == a))
            {
                Some(e) => e.2 = w,
                None => self.edges.push((a, b, w)),
            }
        }
        self.read = list.len();
        self.last_read = list.last().copied();
    }
}

/// Dijkstra over the waypoints in declarative memory, from the goal: each
/// known junction with its counted steps to the goal, in the order the
/// search reached them.
fn goal_distances(
    k: &Kernel,
    cache: &mut WaypointEdges,
    last: [i64; 4],
    to_goal: i64,
) -> Vec<([i64; 4], i64)> {
    let Some(slots) = WaypointSlots::find(k) else {
        return Vec::new();
    };
    cache.update(k, &slots);
    shortest_steps(&cache.edges, last, to_goal)
}

/// Dijkstra's search over `edges` from `start` (at distance `d0`): the
/// nodes in the order they were first reached, with their distances. The
/// next node settled is the first unsettled one of least distance in that
/// order.
fn shortest_steps(
    edges: &[([i64; 4], [i64; 4], i64)],
    start: [i64; 4],
    d0: i64,
) -> Vec<([i64; 4], i64)> {
    // Nodes by number; each node's edges (other end, steps) in edge order.
    let mut nodes: Vec<[i64; 4]> = vec![start];
    let node_of = |n: [i64; 4], nodes: &mut Vec<[i64; 4]>| -> usize {
        match nodes.iter().position(|&x| x == n) {
            Some(i) => i,
            None => {
                nodes.push(n);
                nodes.len() - 1
            }
        }
    };
    let ends: Vec<(usize, usize, i64)> = edges
        .iter()
        .map(|&(a, b, w)| (node_of(a, &mut nodes), node_of(b, &mut nodes), w))
        .collect();
    let mut adjacent: Vec<Vec<(usize, i64)>> = vec![Vec::new(); nodes.len()];
    for &(a, b, w) in &ends {
        adjacent[a].push((b, w));
        if b != a {
            adjacent[b].push((a, w));
        }
    }
    // The search's list: (node, distance, settled), and each node's place.
    let mut dist: Vec<(usize, i64, bool)> = vec![(0, d0, false)];
    let mut place: Vec<Option<usize>> = vec![None; nodes.len()];
    place[0] = Some(0);
    loop {
        let mut next: Option<usize> = None;
        for (i, &(_, d, settled)) in dist.iter().enumerate() {
            if !settled && next.is_none_or(|j| d < dist[j].1) {
                next = Some(i);
            }
        }
        let Some(i) = next else { break };
        dist[i].2 = true;
        let (node, d) = (dist[i].0, dist[i].1);
        for &(other, w) in &adjacent[node] {
            let nd = d + w;
            match place[other] {
                Some(p) if dist[p].1 <= nd => {}
                Some(p) => dist[p].1 = nd,
                None => {
                    place[other] = Some(dist.len());
                    dist.push((other, nd, false));
                }
            }
        }
    }
    dist.into_iter().map(|(n, d, _)| (nodes[n], d)).collect()
}

/// The slots of a `goal-distance` chunk, named once per computation (it
/// stores one chunk per known junction).
struct GoalDistanceSlots {
    at: [actr_engine::SlotId; 4],
    steps: actr_engine::SlotId,
}

impl GoalDistanceSlots {
    fn new(k: &mut Kernel) -> GoalDistanceSlots {
        GoalDistanceSlots {
            at: ["AT-NORTH", "AT-EAST", "AT-SOUTH", "AT-WEST"].map(|n| k.names_mut().slot(n)),
            steps: k.names_mut().slot("STEPS"),
        }
    }
}

/// Remember a junction's distance to the goal as a `goal-distance` chunk.
fn store_goal_distance(k: &mut Kernel, names: &GoalDistanceSlots, sig: [i64; 4], d: i64) {
    let mut slots = Vec::with_capacity(5);
    slots.extend(names.at.iter().zip(sig).map(|(s, v)| (*s, Value::Int(v))));
    slots.push((names.steps, Value::Int(d)));
    // A distance already known merges into its chunk (a reference), as a
    // cleared buffer copy would: the new chunk's slots are given back.
    let c = k.new_chunk("GOAL-DISTANCE", slots);
    k.dm_store(c);
}
