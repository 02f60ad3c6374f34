//! A model: the kernel, its modules and the procedural system, and the run
//! loop that executes events in order.

use crate::buffer::BufferId;
use crate::declarative::DeclarativeModule;
use crate::error::EngineError;
use crate::eval::HostCommand;
use crate::goal::GoalModule;
use crate::imaginal::ImaginalModule;
use crate::kernel::{Action, Event, Kernel};
use crate::module::{Module, ModuleId, Request};
use crate::procedural::{ev, Hosts, Modules, Procedural, UtilityOffset, UtilityOffsets};
use crate::sched::Priority;
use crate::symbols::SymbolId;
use crate::trace::{Level, Output};
use crate::value::Value;
use crate::vision::VisionModule;

/// Chunks ACT-R defines in every model (not in declarative memory).
pub const PREDEFINED_CHUNKS: &[&str] = &[
    "ASSIGN-FINST",
    "BLACK",
    "BLUE",
    "BOX",
    "BROWN",
    "BUSY",
    "CHAR-PRIMITIVE",
    "CLEAR",
    "CLEAR-ALL-FINSTS",
    "CLEAR-SCENE-CHANGE",
    "CLICK-MOUSE",
    "CLOCKWISE",
    "COUNTERCLOCKWISE",
    "CURRENT",
    "CURRENT-DISTANCE",
    "CURRENT-X",
    "CURRENT-Y",
    "CYAN",
    "DARK-BLUE",
    "DARK-CYAN",
    "DARK-GRAY",
    "DARK-GREEN",
    "DARK-MAGENTA",
    "DARK-RED",
    "DARK-YELLOW",
    "DIGIT",
    "EMPTY",
    "ERROR",
    "EXECUTE",
    "EXTERNAL",
    "FAILURE",
    "FIND-LOCATION",
    "FIND-SOUND",
    "FREE",
    "FULL",
    "GRAY",
    "GREEN",
    "HAND-TO-HOME",
    "HAND-TO-JOYSTICK1",
    "HAND-TO-JOYSTICK2",
    "HAND-TO-KEYPAD",
    "HAND-TO-MOUSE",
    "HIGH",
    "HIGHEST",
    "INDEX",
    "INTERNAL",
    "LEFT",
    "LIGHT-BLUE",
    "LIGHT-GRAY",
    "LINE",
    "LOW",
    "LOWEST",
    "MAGENTA",
    "MIDDLE",
    "MOVE-ATTENTION",
    "MOVE-CURSOR",
    "NEW",
    "OVAL",
    "PECK",
    "PECK-RECOIL",
    "PINK",
    "PINKIE",
    "POINT-HAND-AT-KEY",
    "PREPARE",
    "PRESS-KEY",
    "PUNCH",
    "PURPLE",
    "RED",
    "REQUESTED",
    "RIGHT",
    "RING",
    "SELF",
    "SET-AUDLOC-DEFAULT",
    "SET-VISLOC-DEFAULT",
    "SOUND",
    "SPEAK",
    "SPEECH",
    "START-TRACKING",
    "SUBVOCALIZE",
    "TEXT",
    "THUMB",
    "TONE",
    "UNREQUESTED",
    "WHITE",
    "WORD",
    "YELLOW",
];

/// Why a run ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StopReason {
    NoEvents,
    TimeLimit,
    Break,
}

/// Makes a fresh instance of a user module (models are rebuilt on reset).
pub type ModuleFactory = Box<dyn Fn() -> Box<dyn Module + Send> + Send>;

pub struct Model {
    pub k: Kernel,
    pub modules: Modules,
    pub procedural: Procedural,
    pub hosts: Hosts,
    pub offsets: UtilityOffsets,
    /// Events executed (for benchmarks).
    pub events: u64,
    /// Pace model time to the wall clock, as ACT-R's real-time mode does
    /// (for a real robot); otherwise run as fast as possible.
    pub real_time: bool,
    /// Modules that want to hear of every buffer clear.
    clear_listeners: Vec<ModuleId>,
}

impl Model {
    /// A model with the built-in modules and the given user modules.
    pub fn new(name: &str, output: Output, user_modules: Vec<Box<dyn Module + Send>>) -> Model {
        let mut k = Kernel::new(output);
        k.model_name = name.to_string();
        let mut modules: Modules = Vec::new();
        let builtins: Vec<(&str, Option<Box<dyn Module + Send>>)> = vec![
            ("PROCEDURAL", None),
            ("UTILITY", None),
            ("DECLARATIVE", Some(Box::new(DeclarativeModule::default()))),
            ("GOAL", Some(Box::new(GoalModule))),
            ("IMAGINAL", Some(Box::new(ImaginalModule::default()))),
            ("VISION", Some(Box::new(VisionModule::default()))),
            ("------", None),
        ];
        for (name, m) in builtins {
            k.module_names.push(name.to_string());
            modules.push(m);
        }
        // Buffers of the standard build that cognav does not model, unless a
        // user module provides them.
        let user_buffers: Vec<String> = user_modules
            .iter()
            .flat_map(|m| m.buffers().into_iter().map(|b| b.name))
            .collect();
        let stubs = crate::stubs::UnmodelledModule::standard()
            .into_iter()
            .map(|s| Box::new(s) as Box<dyn Module + Send>);
        for stub in crate::modules::standard().into_iter().chain(stubs) {
            if stub
                .buffers()
                .iter()
                .any(|b| user_buffers.contains(&b.name))
            {
                continue;
            }
            k.module_names.push(stub.name().to_string());
            modules.push(Some(stub));
        }
        for m in user_modules {
            k.module_names.push(m.name().to_ascii_uppercase());
            modules.push(Some(m));
        }
        for (i, m) in modules.iter().enumerate() {
            if let Some(m) = m {
                for def in m.buffers() {
                    k.add_buffer(ModuleId(i as u32), &def);
                }
            }
        }
        for name in PREDEFINED_CHUNKS {
            let sym = k.names.symbol(name);
            k.chunks.create(sym, Vec::new());
        }
        define_builtin_types(&mut k);
        let mut model = Model {
            k,
            modules,
            procedural: Procedural::default(),
            hosts: Hosts::default(),
            offsets: UtilityOffsets::default(),
            events: 0,
            real_time: false,
            clear_listeners: Vec::new(),
        };
        model.clear_listeners = model
            .modules
            .iter()
            .enumerate()
            .filter(|(_, m)| m.as_ref().is_some_and(|m| m.wants_buffer_clears()))
            .map(|(i, _)| ModuleId(i as u32))
            .collect();
        for i in 0..model.modules.len() {
            if let Some(mut m) = model.modules[i].take() {
                m.reset(&mut model.k, ModuleId(i as u32));
                model.modules[i] = Some(m);
            }
        }
        // The first conflict resolution, at time 0.
        model.k.schedule(
            0,
            Priority::MIN,
            ev(
                ModuleId::PROCEDURAL,
                Level::Medium,
                Action::ConflictResolution,
            ),
        );
        model
    }

    pub fn module<T: 'static>(&self) -> Option<&T> {
        self.modules
            .iter()
            .flatten()
            .find_map(|m| m.as_any().downcast_ref::<T>())
    }

    pub fn module_mut<T: 'static>(&mut self) -> Option<&mut T> {
        self.modules
            .iter_mut()
            .flatten()
            .find_map(|m| m.as_any_mut().downcast_mut::<T>())
    }

    /// The id of the (first) module of type `T`.
    pub fn module_id<T: 'static>(&self) -> Option<ModuleId> {
        self.modules
            .iter()
            .position(|m| m.as_ref().is_some_and(|m| m.as_any().is::<T>()))
            .map(|i| ModuleId(i as u32))
    }

    pub fn add_host_command(&mut self, name: &str, f: HostCommand) {
        self.hosts.insert(name.to_ascii_uppercase(), f);
    }

    pub fn add_utility_offset(&mut self, name: &str, f: UtilityOffset) {
        self.offsets.insert(name.to_ascii_uppercase(), f);
    }

    fn stop_line(&mut self, reason: &str) {
        if self.k.would_trace(Level::Low) {
            self.k
                .trace_line(ModuleId::NONE, &format!("Stopped because {reason}"));
        }
    }

    /// Run until `limit_ms` (absolute model time), no events are left, or a
    /// break. Events exactly at the limit run.
    pub fn run_until(&mut self, limit_ms: Option<u64>) -> StopReason {
        let wall_start = std::time::Instant::now();
        let model_start = self.k.now;
        let pace = |t: u64| {
            let target =
                wall_start + std::time::Duration::from_millis(t.saturating_sub(model_start));
            let now = std::time::Instant::now();
            if target > now {
                std::thread::sleep(target - now);
            }
        };
        loop {
            let Some(t) = self.k.queue.next_time() else {
                self.stop_line("no events left to process");
                return StopReason::NoEvents;
            };
            if let Some(limit) = limit_ms {
                if t > limit {
                    if self.real_time {
                        pace(limit);
                    }
                    self.k.now = limit;
                    self.stop_line("time limit reached");
                    return StopReason::TimeLimit;
                }
            }
            if self.real_time {
                pace(t);
            }
            let Some((t, event)) = self.k.queue.pop() else {
                continue;
            };
            self.k.now = t;
            self.execute(event);
            if self.k.break_requested {
                self.k.break_requested = false;
                self.stop_line("a break event was reached");
                return StopReason::Break;
            }
        }
    }

    /// `(run seconds)`.
    pub fn run(&mut self, seconds: f64) -> StopReason {
        let ms = crate::time::seconds_to_ms(seconds).max(0) as u64;
        let limit = self.k.now + ms;
        self.run_until(Some(limit))
    }

    fn detail_text(&self, event: &Event) -> Option<String> {
        let k = &self.k;
        let bname = |b: BufferId| k.buffer(b).name.as_str();
        let pname = |p: u32| {
            k.names
                .symbol_name(self.procedural.productions[p as usize].name)
        };
        Some(match &event.action {
            Action::ConflictResolution => "CONFLICT-RESOLUTION".into(),
            Action::ProductionSelected(p) => format!("PRODUCTION-SELECTED {}", pname(*p)),
            Action::BufferRead(b) => format!("BUFFER-READ-ACTION {}", bname(*b)),
            Action::QueryBuffer(b) => format!("QUERY-BUFFER-ACTION {}", bname(*b)),
            Action::ProductionFired(p) => format!("PRODUCTION-FIRED {}", pname(*p)),
            Action::ModBuffer { buffer, .. } | Action::ModuleModBuffer { buffer, .. } => {
                format!("MOD-BUFFER-CHUNK {}", bname(*buffer))
            }
            Action::OverwriteBuffer { buffer, .. } => {
                format!("OVERWRITE-BUFFER-CHUNK {}", bname(*buffer))
            }
            Action::EraseBuffer(b) => format!("ERASE-BUFFER {}", bname(*b)),
            Action::ModRequest { buffer, .. } => format!("MODULE-MOD-REQUEST {}", bname(*buffer)),
            Action::Request { buffer, .. } => format!("MODULE-REQUEST {}", bname(*buffer)),
            Action::ClearBuffer(b) => format!("CLEAR-BUFFER {}", bname(*b)),
            Action::SetBufferChunk {
                buffer,
                chunk,
                requested,
            } => format!(
                "SET-BUFFER-CHUNK {} {}{}",
                bname(*buffer),
                k.names.symbol_name(k.chunks.own_name(*chunk)),
                if *requested { "" } else { " NIL" }
            ),
            Action::SetBufferFromSpec { buffer, .. } => {
                format!("SET-BUFFER-CHUNK-FROM-SPEC {} ", bname(*buffer))
            }
            Action::GoalModification(_) => "GOAL-MODIFICATION".into(),
            Action::TriggerReward(v) => format!("TRIGGER-REWARD {}", k.prin1(*v)),
            Action::PropagateReward(v) => format!("PROPAGATE-REWARD {}", k.prin1(*v)),
            Action::Module { .. } => return event.detail.as_deref().map(str::to_string),
            Action::Break => "BREAK-EVENT".into(),
        })
    }

    fn with_module(&mut self, id: ModuleId, f: impl FnOnce(&mut dyn Module, &mut Kernel)) {
        let i = id.0 as usize;
        if let Some(mut m) = self.modules.get_mut(i).and_then(Option::take) {
            f(m.as_mut(), &mut self.k);
            self.modules[i] = Some(m);
        }
    }

    /// Execute one event.
    pub fn execute(&mut self, event: Event) {
        self.events += 1;
        let was_waiting = self.procedural.waiting;
        if self.k.would_trace(event.level) {
            if let Some(text) = self.detail_text(&event) {
                self.k.trace_line(event.module, &text);
            }
        }
        match event.action {
            Action::ConflictResolution => {
                self.procedural.waiting = false;
                self.procedural.conflict_resolution(
                    &mut self.k,
                    &self.modules,
                    &mut self.hosts,
                    &mut self.offsets,
                );
            }
            Action::ProductionSelected(_) | Action::BufferRead(_) | Action::QueryBuffer(_) => {}
            Action::ProductionFired(p) => self.procedural.fire(p, &mut self.k, &mut self.hosts),
            Action::ModBuffer { buffer, spec } | Action::ModuleModBuffer { buffer, spec } => {
                let req = self.k.take_spec(spec);
                self.k.mod_buffer_chunk(buffer, &req.slots);
                self.k.recycle_spec(req);
                if matches!(event.action, Action::ModuleModBuffer { .. }) {
                    self.with_module(event.module, |m, k| {
                        m.scheduled_action_done(k, event.module, buffer)
                    });
                }
            }
            Action::OverwriteBuffer { buffer, spec } => {
                let req = self.k.take_spec(spec);
                let slots = req.filled_slots().collect();
                self.k.recycle_spec(req);
                self.k.erase_buffer(buffer);
                self.k.set_buffer_from_slots(buffer, slots);
                self.k.buffer_mut(buffer).requested = false;
            }
            Action::EraseBuffer(b) => self.k.erase_buffer(b),
            Action::ModRequest { buffer, spec } | Action::Request { buffer, spec } => {
                let req: Request = self.k.take_spec(spec);
                let module = self.k.buffer(buffer).module;
                let is_mod = matches!(event.action, Action::ModRequest { .. });
                let mut result = Ok(());
                self.with_module(module, |m, k| {
                    result = if is_mod {
                        m.mod_request(k, module, buffer, &req)
                    } else {
                        m.request(k, module, buffer, &req)
                    };
                });
                if let Err(e) = result {
                    self.k.warn(&e.to_string());
                }
                self.k.recycle_spec(req);
            }
            Action::ClearBuffer(b) => {
                self.k.clear_buffer(b);
            }
            Action::SetBufferChunk {
                buffer,
                chunk,
                requested,
            } => {
                self.k.set_buffer_chunk(buffer, chunk, requested);
            }
            Action::SetBufferFromSpec { buffer, spec } => {
                let req = self.k.take_spec(spec);
                let slots = req.filled_slots().collect();
                self.k.recycle_spec(req);
                self.k.set_buffer_from_slots(buffer, slots);
                self.with_module(event.module, |m, k| {
                    m.scheduled_action_done(k, event.module, buffer)
                });
            }
            Action::GoalModification(spec) => {
                let req = self.k.take_spec(spec);
                if let Some(goal) = self.k.find_buffer("GOAL") {
                    self.k.mod_buffer_chunk(goal, &req.slots);
                }
                self.k.recycle_spec(req);
            }
            Action::TriggerReward(v) => {
                self.k.schedule(
                    0,
                    Priority::MAX,
                    ev(ModuleId::UTILITY, Level::Medium, Action::PropagateReward(v)),
                );
            }
            Action::PropagateReward(v) => self.procedural.propagate_reward(&mut self.k, v),
            Action::Module { code, arg } => {
                let id = event.module;
                self.with_module(id, |m, k| m.event(k, id, code, arg));
            }
            Action::Break => self.k.break_requested = true,
        }
        if !self.k.cleared.is_empty() {
            let mut cleared = std::mem::take(&mut self.k.cleared);
            for &(buffer, chunk) in &cleared {
                for i in 0..self.clear_listeners.len() {
                    let id = self.clear_listeners[i];
                    self.with_module(id, |m, k| m.buffer_cleared(k, buffer, chunk));
                }
            }
            cleared.clear();
            if self.k.cleared.is_empty() {
                self.k.cleared = cleared;
            }
        }
        if was_waiting && !event.maintenance && self.procedural.waiting {
            self.procedural.waiting = false;
            self.k.schedule(
                0,
                Priority::MIN,
                ev(
                    ModuleId::PROCEDURAL,
                    Level::Medium,
                    Action::ConflictResolution,
                ),
            );
        }
    }

    /// `(goal-focus chunk)`.
    pub fn goal_focus(&mut self, chunk: crate::chunk::ChunkId) -> Result<(), EngineError> {
        let goal = self
            .k
            .find_buffer("GOAL")
            .ok_or_else(|| EngineError::Runtime("no goal buffer".into()))?;
        self.k
            .schedule_set_buffer_chunk(ModuleId::GOAL, 0, Priority::MAX, goal, chunk, false);
        Ok(())
    }

    /// `(trigger-reward r)`.
    pub fn trigger_reward(&mut self, reward: Value) {
        self.k.schedule(
            0,
            Priority::MAX,
            ev(
                ModuleId::UTILITY,
                Level::Medium,
                Action::PropagateReward(reward),
            ),
        );
    }

    /// The production named `name`.
    pub fn production_index(&self, name: SymbolId) -> Option<usize> {
        self.procedural.find(name).map(|i| i as usize)
    }
}

/// The chunk types ACT-R defines in every model that models name with
/// `isa` (the vision module's, and `chunk`). Slot defaults such as
/// `(cmd move-attention)` make `+visual> isa move-attention …` work.
fn define_builtin_types(k: &mut Kernel) {
    use crate::chunk::ChunkType;
    type SlotDefault<'a> = (&'a str, Option<&'a str>);
    let types: &[(&str, &[SlotDefault])] = &[
        ("CHUNK", &[]),
        (
            "VISUAL-LOCATION",
            &[
                ("SCREEN-X", None),
                ("SCREEN-Y", None),
                ("DISTANCE", None),
                ("KIND", None),
                ("COLOR", None),
                ("VALUE", None),
                ("HEIGHT", None),
                ("WIDTH", None),
                ("SIZE", None),
            ],
        ),
        (
            "VISUAL-OBJECT",
            &[
                ("SCREEN-POS", None),
                ("VALUE", None),
                ("STATUS", None),
                ("COLOR", None),
                ("HEIGHT", None),
                ("WIDTH", None),
            ],
        ),
        (
            "TEXT",
            &[
                ("SCREEN-POS", None),
                ("VALUE", None),
                ("STATUS", None),
                ("COLOR", None),
                ("HEIGHT", None),
                ("WIDTH", None),
            ],
        ),
        (
            "MOVE-ATTENTION",
            &[
                ("CMD", Some("MOVE-ATTENTION")),
                ("SCREEN-POS", None),
                ("SCALE", None),
            ],
        ),
        ("CLEAR", &[("CMD", Some("CLEAR"))]),
        ("START-TRACKING", &[("CMD", Some("START-TRACKING"))]),
        ("VISION-COMMAND", &[("CMD", None)]),
    ];
    for (name, slots) in types {
        let name = k.names.symbol(name);
        let slots = slots
            .iter()
            .map(|(s, d)| {
                let slot = k.names.slot(s);
                let default = d.map(|d| {
                    let sym = k.names.symbol(d);
                    crate::value::Value::Chunk(
                        k.chunks
                            .find(sym)
                            .unwrap_or_else(|| k.chunks.create(sym, Vec::new())),
                    )
                });
                (slot, default)
            })
            .collect();
        k.chunks.define_type(ChunkType { name, slots });
    }
}
