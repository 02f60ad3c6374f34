//! Executing a model file's top-level forms, as ACT-R does when it loads
//! the file: `clear-all`, `define-model` and the commands inside it, then
//! commands such as `run`, `goal-focus`, `mod-focus`, `trigger-reward`.

use actr_reader::{Sexpr, SexprKind, Span};

use crate::chunk::{ChunkId, ChunkType};
use crate::error::EngineError;
use crate::kernel::{Action, Kernel};
use crate::model::{Model, ModuleFactory, StopReason};
use crate::module::{Modifier, ModuleId, Request, SlotSpec};
use crate::params::{SetOutcome, ACCEPTED_WITHOUT_EFFECT};
use crate::procedural::{ev, UtilityOffset};
use crate::production::{number_value, Compiler};
use crate::random::ActrRandom;
use crate::sched::Priority;
use crate::symbols::SlotId;
use crate::trace::{Level, Output};
use crate::value::Value;

fn err(span: Span, msg: impl Into<String>) -> EngineError {
    EngineError::load(span, msg)
}

/// Host functions an engine registers before loading models.
pub type HostFactory = Box<dyn Fn() -> crate::eval::HostCommand + Send>;
pub type OffsetFactory = Box<dyn Fn() -> UtilityOffset + Send>;

/// Options that override what a model file says.
#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    pub trace_detail: Option<Level>,
    pub quiet: bool,
}

/// Runs model files. Holds what the host registered (modules, commands,
/// utility offsets), which every model the file defines gets.
pub struct Engine {
    pub model: Option<Model>,
    output: Option<Output>,
    pub options: RunOptions,
    module_factories: Vec<ModuleFactory>,
    host_factories: Vec<(String, HostFactory)>,
    offset_factories: Vec<(String, OffsetFactory)>,
    /// The current model's `define-model` form, evaluated again by `reset`.
    definition: Option<Sexpr>,
}

impl Engine {
    pub fn new(output: Output) -> Engine {
        Engine {
            model: None,
            output: Some(output),
            options: RunOptions::default(),
            module_factories: Vec::new(),
            host_factories: Vec::new(),
            offset_factories: Vec::new(),
            definition: None,
        }
    }

    /// Register a module type; each model gets a fresh instance.
    pub fn register_module(&mut self, f: ModuleFactory) {
        self.module_factories.push(f);
    }

    /// Register a host command callable from `!eval!` / `!bind!`.
    pub fn register_command(&mut self, name: &str, f: HostFactory) {
        self.host_factories.push((name.to_ascii_uppercase(), f));
    }

    /// Register a function a model can name in `(sgp :utility-offsets …)`.
    pub fn register_utility_offset(&mut self, name: &str, f: OffsetFactory) {
        self.offset_factories.push((name.to_ascii_uppercase(), f));
    }

    /// Read and execute every top-level form of a model file's text.
    pub fn load_str(&mut self, source: &str) -> Result<(), EngineError> {
        let forms = actr_reader::read_all(source)?;
        self.load_forms(&forms)
    }

    /// Execute forms already read (a model file read once and run many
    /// times, as the replication does).
    pub fn load_forms(&mut self, forms: &[Sexpr]) -> Result<(), EngineError> {
        for f in forms {
            self.eval_top(f)?;
        }
        Ok(())
    }

    fn model(&mut self, span: Span) -> Result<&mut Model, EngineError> {
        self.model
            .as_mut()
            .ok_or_else(|| err(span, "no model is defined yet (use define-model first)"))
    }

    fn new_model(&mut self, name: &str) -> Model {
        let output = self
            .model
            .take()
            .map(|m| m.k.output)
            .or_else(|| self.output.take())
            .unwrap_or_else(Output::sink);
        let user = self.module_factories.iter().map(|f| f()).collect();
        let mut m = Model::new(name, output, user);
        for (n, f) in &self.host_factories {
            m.hosts.insert(n.clone(), f());
        }
        for (n, f) in &self.offset_factories {
            m.offsets.insert(n.clone(), f());
        }
        m.k.quiet = self.options.quiet;
        m.k.detail_override = self.options.trace_detail;
        m
    }

    /// Execute one top-level form.
    pub fn eval_top(&mut self, form: &Sexpr) -> Result<(), EngineError> {
        let items = form.as_list().ok_or_else(|| {
            err(
                form.span,
                format!("expected a command form but found {form}"),
            )
        })?;
        let head = items.first().and_then(Sexpr::as_symbol).ok_or_else(|| {
            err(
                form.span,
                format!("expected a command form but found {form}"),
            )
        })?;
        let args = &items[1..];
        match head {
            "CLEAR-ALL" => {
                if let Some(m) = self.model.take() {
                    self.output = Some(m.k.output);
                }
                self.definition = None;
                Ok(())
            }
            "DEFINE-MODEL" => {
                let name = args
                    .first()
                    .and_then(Sexpr::as_symbol)
                    .ok_or_else(|| err(form.span, "define-model needs a model name"))?;
                let model = self.new_model(name);
                self.model = Some(model);
                self.definition = Some(form.clone());
                for f in &args[1..] {
                    if f.as_str().is_some() {
                        continue; // documentation
                    }
                    self.eval_command(f)?;
                }
                Ok(())
            }
            "IN-PACKAGE" | "REQUIRE" | "DECLAIM" => Ok(()),
            _ => self.eval_command(form),
        }
    }

    /// Execute a model command (inside define-model or at top level).
    pub fn eval_command(&mut self, form: &Sexpr) -> Result<(), EngineError> {
        let items = form.as_list().ok_or_else(|| {
            err(
                form.span,
                format!("expected a command form but found {form}"),
            )
        })?;
        let head = items
            .first()
            .and_then(Sexpr::as_symbol)
            .ok_or_else(|| {
                err(
                    form.span,
                    format!("expected a command form but found {form}"),
                )
            })?
            .to_string();
        let args = &items[1..];
        let has_cmd: Vec<String> = self.host_factories.iter().map(|(n, _)| n.clone()).collect();
        let span = form.span;
        if !KNOWN_COMMANDS.contains(&head.as_str()) {
            return Err(err(
                span,
                format!("{} is not a command cognav knows", head.to_lowercase()),
            ));
        }
        let m = match head.as_str() {
            "CLEAR-ALL" | "DEFINE-MODEL" => return self.eval_top(form),
            // The model starts again: its definition is evaluated anew, at
            // time 0; what top-level commands did after it is gone.
            "RESET" => {
                let definition = self
                    .definition
                    .clone()
                    .ok_or_else(|| err(span, "reset needs a model (use define-model first)"))?;
                return self.eval_top(&definition);
            }
            _ => self.model(span)?,
        };
        match head.as_str() {
            "SGP" => sgp(m, args, span),
            "SPP" => spp(m, args, span),
            "CHUNK-TYPE" => chunk_type(&mut m.k, args, span),
            "ADD-DM" => {
                for c in define_chunks(&mut m.k, args)? {
                    m.k.dm_add(c);
                }
                Ok(())
            }
            "DEFINE-CHUNKS" => define_chunks(&mut m.k, args).map(|_| ()),
            "P" | "P*" => {
                let query_items = |b: crate::buffer::BufferId| -> Vec<String> {
                    let _ = b;
                    Vec::new()
                };
                let _ = query_items;
                production(m, form, args, &has_cmd)
            }
            "GOAL-FOCUS" => {
                let c = chunk_arg(&m.k, args.first(), span)?;
                m.goal_focus(c)
            }
            "MOD-FOCUS" => {
                let slots = slot_pairs(&mut m.k, args, span)?;
                let spec = m.k.store_spec(Request {
                    slots,
                    ..Request::default()
                });
                m.k.schedule(
                    0,
                    Priority::MAX,
                    ev(
                        ModuleId::GOAL,
                        Level::Medium,
                        Action::GoalModification(spec),
                    ),
                );
                Ok(())
            }
            "RUN" | "RUN-FULL-TIME" => {
                let x = args
                    .first()
                    .ok_or_else(|| err(span, "run needs a time in seconds"))?;
                let secs = x
                    .as_f64()
                    .ok_or_else(|| err(x.span, format!("run needs a time in seconds, not {x}")))?;
                if secs < 0.0 {
                    return Err(err(args[0].span, "run needs a non-negative time"));
                }
                let reason = m.run(secs);
                if head == "RUN-FULL-TIME" && reason != StopReason::TimeLimit {
                    // run-full-time always advances the clock the full amount.
                }
                Ok(())
            }
            "RUN-UNTIL-TIME" => {
                let x = args
                    .first()
                    .ok_or_else(|| err(span, "run-until-time needs a time in seconds"))?;
                let t = x.as_f64().ok_or_else(|| {
                    err(
                        x.span,
                        format!("run-until-time needs a time in seconds, not {x}"),
                    )
                })?;
                if t < 0.0 {
                    return Err(err(x.span, "run-until-time needs a non-negative time"));
                }
                let limit = crate::time::seconds_to_ms(t).max(0) as u64;
                m.run_until(Some(limit));
                Ok(())
            }
            "TRIGGER-REWARD" => {
                let x = args
                    .first()
                    .ok_or_else(|| err(span, "trigger-reward needs a reward"))?;
                let v = match &x.kind {
                    SexprKind::Number(n) => number_value(n),
                    SexprKind::Symbol(s) if s == "NIL" => {
                        return Err(err(x.span, "nil is not a valid reward"))
                    }
                    SexprKind::String(s) => Value::Str(m.k.names.string(s)),
                    _ => Value::Symbol(m.k.names.symbol(&x.to_string())),
                };
                m.trigger_reward(v);
                Ok(())
            }
            "PDISABLE" | "PENABLE" => {
                for a in args {
                    let name = a
                        .as_symbol()
                        .ok_or_else(|| err(a.span, format!("{a} is not a production name")))?;
                    let sym = m.k.names.symbol(name);
                    let i = m
                        .production_index(sym)
                        .ok_or_else(|| err(a.span, format!("no production named {name}")))?;
                    m.procedural.productions[i].enabled = head == "PENABLE";
                }
                Ok(())
            }
            "SET-SIMILARITIES" => set_similarities(&mut m.k, args),
            "SET-BASE-LEVELS" => set_base_levels(&mut m.k, args),
            "SET-ALL-BASE-LEVELS" => set_all_base_levels(&mut m.k, args, span),
            "SDP" => sdp(&mut m.k, args, span),
            "DM" => print_dm(&mut m.k, args),
            "SDM" => print_sdm(&mut m.k, args, span),
            "BUFFER-CHUNK" => print_buffer_chunks(&mut m.k, args),
            "ADD-VISICON-FEATURES"
            | "MODIFY-VISICON-FEATURES"
            | "DELETE-VISICON-FEATURES"
            | "DELETE-ALL-VISICON-FEATURES" => crate::vision::command(m, &head, args, span),
            _ => Err(err(
                span,
                format!("{} is not a command cognav knows", head.to_lowercase()),
            )),
        }
    }
}

/// The commands a model file may use.
const KNOWN_COMMANDS: &[&str] = &[
    "CLEAR-ALL",
    "DEFINE-MODEL",
    "SGP",
    "SPP",
    "CHUNK-TYPE",
    "ADD-DM",
    "DEFINE-CHUNKS",
    "P",
    "P*",
    "GOAL-FOCUS",
    "MOD-FOCUS",
    "RUN",
    "RUN-FULL-TIME",
    "RUN-UNTIL-TIME",
    "TRIGGER-REWARD",
    "PDISABLE",
    "PENABLE",
    "SET-SIMILARITIES",
    "SET-BASE-LEVELS",
    "SET-ALL-BASE-LEVELS",
    "SDP",
    "DM",
    "SDM",
    "BUFFER-CHUNK",
    "ADD-VISICON-FEATURES",
    "MODIFY-VISICON-FEATURES",
    "DELETE-VISICON-FEATURES",
    "DELETE-ALL-VISICON-FEATURES",
    "RESET",
];

fn production(
    m: &mut Model,
    form: &Sexpr,
    args: &[Sexpr],
    commands: &[String],
) -> Result<(), EngineError> {
    let items: Vec<(crate::buffer::BufferId, Vec<String>)> =
        m.k.buffers
            .iter()
            .enumerate()
            .map(|(i, b)| {
                let items = m
                    .modules
                    .get(b.module.0 as usize)
                    .and_then(|x| x.as_ref())
                    .map(|x| x.query_items().iter().map(|s| s.to_string()).collect())
                    .unwrap_or_default();
                (crate::buffer::BufferId(i as u32), items)
            })
            .collect();
    let query_items = move |b: crate::buffer::BufferId| -> Vec<String> {
        items
            .iter()
            .find(|(id, _)| *id == b)
            .map(|(_, v)| v.clone())
            .unwrap_or_default()
    };
    let hosts: Vec<String> = commands
        .iter()
        .cloned()
        .chain(m.hosts.keys().cloned())
        .collect();
    let has = move |name: &str| hosts.iter().any(|h| h == name);
    let p = {
        let mut c = Compiler {
            k: &mut m.k,
            query_items: &query_items,
            commands: &has,
        };
        c.production(form, args)?
    };
    m.procedural.add(p, &mut m.k);
    Ok(())
}

fn chunk_arg(k: &Kernel, x: Option<&Sexpr>, span: Span) -> Result<ChunkId, EngineError> {
    let x = x.ok_or_else(|| err(span, "a chunk name is needed"))?;
    let name = x
        .as_symbol()
        .ok_or_else(|| err(x.span, format!("{x} is not a chunk name")))?;
    k.names
        .find_symbol(name)
        .and_then(|s| k.chunks.find(s))
        .ok_or_else(|| err(x.span, format!("chunk {name} is not defined")))
}

/// A slot value in a chunk definition: symbols become chunks.
fn chunk_value(k: &mut Kernel, x: &Sexpr) -> Result<Option<Value>, EngineError> {
    Ok(match &x.kind {
        SexprKind::Symbol(s) if s == "NIL" => None,
        SexprKind::Symbol(s) if s == "T" => Some(Value::Symbol(k.sym_t)),
        SexprKind::Symbol(s) => Some(Value::Chunk(k.chunk_for_name(s))),
        SexprKind::Number(n) => Some(number_value(n)),
        SexprKind::String(s) => Some(Value::Str(k.names.string(s))),
        SexprKind::List(l) if l.is_empty() => None,
        _ => return Err(err(x.span, format!("{x} is not a valid slot value"))),
    })
}

/// A slot value in a search specification: like [`chunk_value`], but a
/// symbol that names no chunk stays a symbol (a search creates nothing).
fn spec_value(k: &mut Kernel, x: &Sexpr) -> Result<Option<Value>, EngineError> {
    match x.as_symbol() {
        Some(s) if s != "NIL" && s != "T" => Ok(Some(
            match k.names.find_symbol(s).and_then(|sym| k.chunks.find(sym)) {
                Some(c) => Value::Chunk(c),
                None => Value::Symbol(k.names.symbol(s)),
            },
        )),
        _ => chunk_value(k, x),
    }
}

fn slot_pairs(k: &mut Kernel, args: &[Sexpr], span: Span) -> Result<Vec<SlotSpec>, EngineError> {
    if !args.len().is_multiple_of(2) {
        return Err(err(span, "slots and values must come in pairs"));
    }
    let mut out = Vec::new();
    for pair in args.chunks(2) {
        let slot = pair[0]
            .as_symbol()
            .ok_or_else(|| err(pair[0].span, format!("{} is not a slot name", pair[0])))?;
        let slot = k.names.slot(slot);
        let value = chunk_value(k, &pair[1])?;
        out.push(SlotSpec {
            modifier: Modifier::Eq,
            slot,
            value,
        });
    }
    Ok(out)
}

pub(crate) fn sgp(m: &mut Model, args: &[Sexpr], span: Span) -> Result<(), EngineError> {
    let mut i = 0;
    while i < args.len() {
        let kx = &args[i];
        let name = kx
            .as_keyword()
            .ok_or_else(|| {
                err(
                    kx.span,
                    format!("{kx} is not a parameter name (parameters start with :)"),
                )
            })?
            .to_string();
        let Some(v) = args.get(i + 1) else {
            // A lone name reads the parameter; nothing to set.
            return Ok(());
        };
        i += 2;
        let bad = |msg: String| {
            err(
                v.span,
                format!(
                    "bad value {v} for parameter :{}: {msg}",
                    name.to_lowercase()
                ),
            )
        };
        if name == "SEED" {
            let list = v
                .as_list()
                .ok_or_else(|| bad("must be a list of two integers".into()))?;
            let nums: Vec<i64> = list.iter().filter_map(Sexpr::as_i64).collect();
            match nums.as_slice() {
                [a, b] if *a >= 0 && *b >= 0 && list.len() == 2 => {
                    m.k.rng = ActrRandom::new(*a as u64, *b as u64);
                }
                _ => return Err(bad("must be a list of two non-negative integers".into())),
            }
            continue;
        }
        // Source spreads of buffers (:ga, :imaginal-activation, …).
        let spread_buffer =
            m.k.buffers
                .iter()
                .position(|b| b.spread_param.as_deref() == Some(name.as_str()));
        if let Some(b) = spread_buffer {
            let x = v
                .as_number()
                .map(|n| n.as_f32())
                .ok_or_else(|| bad("must be a number".into()))?;
            m.k.buffers[b].spread = x;
            continue;
        }
        if name == "UTILITY-OFFSETS" {
            for f in crate::params::name_list(v).map_err(bad)? {
                if !m.offsets.contains_key(&f) {
                    return Err(bad(format!(
                        "{} is not a registered utility-offset function",
                        f.to_lowercase()
                    )));
                }
            }
        }
        match m.k.params.set(&name, v).map_err(bad)? {
            SetOutcome::Set => {
                if name == "UL" && m.k.params.ul && !m.k.params.esc {
                    // As the reference: learning needs :esc t (checked at run).
                }
                continue;
            }
            SetOutcome::Unknown => {}
        }
        let mut handled = false;
        for idx in 0..m.modules.len() {
            if let Some(mut module) = m.modules[idx].take() {
                let r = module.set_param(&mut m.k, &name, v);
                m.modules[idx] = Some(module);
                if let Some(r) = r {
                    r.map_err(bad)?;
                    handled = true;
                    break;
                }
            }
        }
        if handled || ACCEPTED_WITHOUT_EFFECT.contains(&name.as_str()) {
            continue;
        }
        m.k.warn(&format!(
            "Parameter :{} is not the name of a valid parameter",
            name
        ));
    }
    let _ = span;
    Ok(())
}

pub(crate) fn spp(m: &mut Model, args: &[Sexpr], span: Span) -> Result<(), EngineError> {
    // (spp (p1 :u 1) (p2 :u 2)) form.
    if !args.is_empty()
        && args.iter().all(|a| {
            a.as_list()
                .is_some_and(|l| l.get(1).is_some_and(|x| x.as_keyword().is_some()))
        })
    {
        for a in args {
            let l = a.as_list().unwrap_or_default();
            spp(m, l, a.span)?;
        }
        return Ok(());
    }
    let first = args
        .first()
        .ok_or_else(|| err(span, "spp needs a production name"))?;
    let names: Vec<&Sexpr> = match &first.kind {
        SexprKind::Symbol(_) => vec![first],
        SexprKind::List(l) => l.iter().collect(),
        _ => return Err(err(first.span, format!("{first} is not a production name"))),
    };
    let mut targets = Vec::new();
    for n in names {
        let name = n
            .as_symbol()
            .ok_or_else(|| err(n.span, format!("{n} is not a production name")))?;
        let sym = m.k.names.symbol(name);
        let i = m
            .production_index(sym)
            .ok_or_else(|| err(n.span, format!("no production named {name}")))?;
        targets.push(i);
    }
    let rest = &args[1..];
    if !rest.len().is_multiple_of(2) {
        return Err(err(span, "spp parameters and values must come in pairs"));
    }
    for pair in rest.chunks(2) {
        let key = pair[0].as_keyword().ok_or_else(|| {
            err(
                pair[0].span,
                format!("{} is not a production parameter", pair[0]),
            )
        })?;
        let v = &pair[1];
        let bad = |msg: &str| {
            err(
                v.span,
                format!(
                    "bad value {v} for production parameter :{}: {msg}",
                    key.to_lowercase()
                ),
            )
        };
        for &i in &targets {
            let p = &mut m.procedural.productions[i];
            match key {
                "U" => {
                    p.u = v
                        .as_number()
                        .ok_or_else(|| bad("must be a number"))?
                        .as_f32()
                }
                "AT" => {
                    let s = v.as_f64().ok_or_else(|| bad("must be a number"))?;
                    if s < 0.0 {
                        return Err(bad("must be non-negative"));
                    }
                    p.at_ms = crate::time::seconds_to_ms(s).max(0) as u64;
                }
                "REWARD" => {
                    p.reward = if v.is_nil() {
                        None
                    } else {
                        Some(
                            v.as_number()
                                .ok_or_else(|| bad("must be a number or nil"))?
                                .as_f32(),
                        )
                    }
                }
                "FIXED-UTILITY" => p.fixed_utility = !v.is_nil(),
                _ => {
                    return Err(err(
                        pair[0].span,
                        format!(":{} is not a production parameter", key.to_lowercase()),
                    ))
                }
            }
        }
    }
    Ok(())
}

fn chunk_type(k: &mut Kernel, args: &[Sexpr], span: Span) -> Result<(), EngineError> {
    let first = args
        .first()
        .ok_or_else(|| err(span, "chunk-type needs a name"))?;
    let (name, parents) = match &first.kind {
        SexprKind::Symbol(s) => (s.clone(), Vec::new()),
        SexprKind::List(l) => {
            let name = l
                .first()
                .and_then(Sexpr::as_symbol)
                .ok_or_else(|| err(first.span, "chunk-type needs a name"))?
                .to_string();
            let mut parents = Vec::new();
            for opt in &l[1..] {
                let o = opt.as_list().unwrap_or_default();
                match o {
                    [k, p] if k.is_keyword("INCLUDE") => {
                        let pn = p
                            .as_symbol()
                            .ok_or_else(|| err(p.span, format!("{p} is not a chunk type")))?;
                        parents.push((pn.to_string(), p.span));
                    }
                    _ => {
                        return Err(err(
                            opt.span,
                            format!("{opt} is not a chunk-type option (only (:include type))"),
                        ))
                    }
                }
            }
            (name, parents)
        }
        _ => return Err(err(first.span, format!("{first} is not a chunk-type name"))),
    };
    let mut slots: Vec<(SlotId, Option<Value>)> = Vec::new();
    for (pn, pspan) in parents {
        let sym = k.names.symbol(&pn);
        let t = k
            .chunks
            .find_type(sym)
            .ok_or_else(|| err(pspan, format!("chunk type {pn} is not defined")))?;
        for s in k.chunks.chunk_type(t).slots.clone() {
            if !slots.iter().any(|x| x.0 == s.0) {
                slots.push(s);
            }
        }
    }
    for x in &args[1..] {
        match &x.kind {
            SexprKind::String(_) => {}
            SexprKind::Symbol(s) => {
                let slot = k.names.slot(s);
                if !slots.iter().any(|x| x.0 == slot) {
                    slots.push((slot, None));
                }
            }
            SexprKind::List(l) => match l.as_slice() {
                [s, d] if s.as_symbol().is_some() => {
                    let slot = k.names.slot(s.as_symbol().unwrap_or_default());
                    let d = chunk_value(k, d)?;
                    if let Some(e) = slots.iter_mut().find(|x| x.0 == slot) {
                        e.1 = d;
                    } else {
                        slots.push((slot, d));
                    }
                }
                _ => {
                    return Err(err(
                        x.span,
                        format!("{x} is not a slot (a name or (name default))"),
                    ))
                }
            },
            _ => return Err(err(x.span, format!("{x} is not a slot name"))),
        }
    }
    let sym = k.names.symbol(&name);
    k.chunks.define_type(ChunkType { name: sym, slots });
    Ok(())
}

/// `define-chunks` / `add-dm`: create the chunks (names first, so they can
/// refer to each other), then fill their slots.
fn define_chunks(k: &mut Kernel, args: &[Sexpr]) -> Result<Vec<ChunkId>, EngineError> {
    let mut made = Vec::new();
    let mut pending = Vec::new();
    for spec in args {
        let (name, body): (Option<&str>, &[Sexpr]) = match &spec.kind {
            SexprKind::Symbol(s) => (Some(s.as_str()), &[]),
            SexprKind::List(l) => match l.first() {
                Some(f) if f.as_symbol().is_some_and(|s| s != "ISA") => (f.as_symbol(), &l[1..]),
                Some(_) => (None, &l[..]),
                None => return Err(err(spec.span, "an empty chunk definition")),
            },
            _ => return Err(err(spec.span, format!("{spec} is not a chunk definition"))),
        };
        let body = match body.first() {
            Some(d) if d.as_str().is_some() => &body[1..],
            _ => body,
        };
        let id = match name {
            Some(n) => {
                let sym = k.names.symbol(n);
                match k.chunks.find(sym) {
                    Some(existing) => {
                        let pre = crate::model::PREDEFINED_CHUNKS.contains(&n);
                        if !pre || !body.is_empty() {
                            k.warn(&format!(
                                "Chunk {n} already exists; its slots are being redefined."
                            ));
                        }
                        existing
                    }
                    None => k.chunks.create(sym, Vec::new()),
                }
            }
            None => {
                let sym = k.chunks.new_name(&mut k.names, "CHUNK");
                k.chunks.create(sym, Vec::new())
            }
        };
        made.push(id);
        pending.push((id, body, spec.span));
    }
    for (id, body, span) in pending {
        let mut items = body;
        let mut defaults: Vec<(SlotId, Value)> = Vec::new();
        let mut declared: Option<Vec<SlotId>> = None;
        if items.first().is_some_and(|x| x.is_symbol("ISA")) {
            let t = items
                .get(1)
                .ok_or_else(|| err(items[0].span, "isa without a chunk type"))?;
            let tn = t
                .as_symbol()
                .ok_or_else(|| err(t.span, format!("{t} is not a chunk type")))?;
            let sym = k.names.symbol(tn);
            let ty = k
                .chunks
                .find_type(sym)
                .ok_or_else(|| err(t.span, format!("chunk type {tn} is not defined")))?;
            let ct = k.chunks.chunk_type(ty).clone();
            declared = Some(ct.slots.iter().map(|s| s.0).collect());
            defaults = ct
                .slots
                .iter()
                .filter_map(|&(s, d)| d.map(|d| (s, d)))
                .collect();
            items = &items[2..];
        }
        if !items.len().is_multiple_of(2) {
            return Err(err(span, "slots and values must come in pairs"));
        }
        let mut slots = defaults;
        for pair in items.chunks(2) {
            let sname = pair[0]
                .as_symbol()
                .ok_or_else(|| err(pair[0].span, format!("{} is not a slot name", pair[0])))?;
            let slot = k.names.slot(sname);
            if let Some(decl) = &declared {
                if !decl.contains(&slot) {
                    k.warn(&format!(
                        "Slot {sname} is not in the chunk type; adding it as a new slot."
                    ));
                }
            }
            let v = chunk_value(k, &pair[1])?;
            slots.retain(|x| x.0 != slot);
            if let Some(v) = v {
                slots.push((slot, v));
            }
        }
        slots.sort_by_key(|x| x.0);
        k.chunks.chunk_mut(id).slots = slots;
    }
    Ok(made)
}

fn sim_value(k: &mut Kernel, x: &Sexpr) -> Result<Value, EngineError> {
    chunk_value(k, x)?.ok_or_else(|| err(x.span, "nil has no similarity"))
}

fn set_similarities(k: &mut Kernel, args: &[Sexpr]) -> Result<(), EngineError> {
    for a in args {
        match a.as_list() {
            Some([x, y, s]) => {
                let s = s
                    .as_number()
                    .ok_or_else(|| err(s.span, format!("{s} is not a similarity value")))?
                    .as_f32();
                let vx = sim_value(k, x)?;
                let vy = sim_value(k, y)?;
                let kx = crate::chunk::ValueKey::of(vx, &k.chunks, &k.names);
                let ky = crate::chunk::ValueKey::of(vy, &k.chunks, &k.names);
                k.dm.similarities.insert((kx, ky), s);
                k.dm.similarities.insert((ky, kx), s);
            }
            _ => return Err(err(a.span, format!("{a} is not (chunk chunk similarity)"))),
        }
    }
    Ok(())
}

/// Set a chunk's references as `set-base-levels` does (spec §3.3).
fn apply_base_level(k: &mut Kernel, c: ChunkId, level: f64, creation: Option<f64>) {
    let now = k.now as i64;
    let bll = k.params.bll;
    let ol = k.params.ol;
    let Some(info) = k.chunks.chunk_mut(c).dm.as_deref_mut() else {
        return;
    };
    if let Some(t) = creation {
        info.creation = crate::time::seconds_to_ms(t);
    }
    if bll.is_none() {
        info.base_level = Some(level as f32);
        return;
    }
    info.ref_count = level;
    let n = level.max(0.0) as usize;
    let keep = match ol {
        crate::params::OptimizedLearning::On => 0,
        crate::params::OptimizedLearning::Off => n,
        crate::params::OptimizedLearning::Hybrid(kk) => n.min(kk as usize),
    };
    let span = (now - info.creation) as f64;
    info.refs = (0..keep)
        .map(|j| info.creation + (j as f64 * span / n as f64).round() as i64)
        .rev()
        .collect();
    if matches!(ol, crate::params::OptimizedLearning::Hybrid(_)) {
        // Keep the most recent references.
        let all: Vec<i64> = (0..n)
            .map(|j| info.creation + (j as f64 * span / n as f64).round() as i64)
            .rev()
            .collect();
        info.refs = all.into_iter().take(keep).collect();
    }
}

fn set_base_levels(k: &mut Kernel, args: &[Sexpr]) -> Result<(), EngineError> {
    for a in args {
        let l = a
            .as_list()
            .ok_or_else(|| err(a.span, format!("{a} is not (chunk level [creation-time])")))?;
        let (c, level, creation) = match l {
            [c, lv] => (c, lv, None),
            [c, lv, t] => (c, lv, Some(t)),
            _ => {
                return Err(err(
                    a.span,
                    format!("{a} is not (chunk level [creation-time])"),
                ))
            }
        };
        let id = chunk_arg(k, Some(c), a.span)?;
        let level = level
            .as_f64()
            .ok_or_else(|| err(level.span, "the level must be a number"))?;
        let creation = match creation {
            Some(t) => Some(
                t.as_f64()
                    .ok_or_else(|| err(t.span, "the creation time must be a number"))?,
            ),
            None => None,
        };
        apply_base_level(k, id, level, creation);
    }
    Ok(())
}

fn set_all_base_levels(k: &mut Kernel, args: &[Sexpr], span: Span) -> Result<(), EngineError> {
    let level = args
        .first()
        .and_then(Sexpr::as_f64)
        .ok_or_else(|| err(span, "set-all-base-levels needs a level"))?;
    let creation = match args.get(1) {
        Some(t) => Some(
            t.as_f64()
                .ok_or_else(|| err(t.span, "the creation time must be a number"))?,
        ),
        None => None,
    };
    for c in k.dm.members.clone() {
        apply_base_level(k, c, level, creation);
    }
    Ok(())
}

fn sdp(k: &mut Kernel, args: &[Sexpr], span: Span) -> Result<(), EngineError> {
    let first = args.first().ok_or_else(|| err(span, "sdp needs a chunk"))?;
    let chunks: Vec<ChunkId> = match &first.kind {
        SexprKind::List(l) => l
            .iter()
            .map(|x| chunk_arg(k, Some(x), x.span))
            .collect::<Result<_, _>>()?,
        _ => vec![chunk_arg(k, Some(first), span)?],
    };
    let rest = &args[1..];
    if !rest.len().is_multiple_of(2) {
        return Ok(()); // a read of parameters: nothing to set
    }
    for pair in rest.chunks(2) {
        let key = pair[0].as_keyword().ok_or_else(|| {
            err(
                pair[0].span,
                format!("{} is not a chunk parameter", pair[0]),
            )
        })?;
        let v = &pair[1];
        for &c in &chunks {
            let num = || -> Result<f64, EngineError> {
                v.as_f64().ok_or_else(|| {
                    err(v.span, format!("bad value {v} for :{}", key.to_lowercase()))
                })
            };
            match key {
                "BASE-LEVEL" => {
                    let x = num()?;
                    if k.params.bll.is_some() {
                        apply_base_level(k, c, x, None);
                    } else if let Some(info) = k.chunks.chunk_mut(c).dm.as_deref_mut() {
                        info.base_level = Some(x as f32);
                    }
                }
                "CREATION-TIME" => {
                    let x = num()?;
                    if let Some(info) = k.chunks.chunk_mut(c).dm.as_deref_mut() {
                        info.creation = crate::time::seconds_to_ms(x);
                    }
                }
                "REFERENCE-COUNT" => {
                    let x = num()?;
                    if let Some(info) = k.chunks.chunk_mut(c).dm.as_deref_mut() {
                        info.ref_count = x;
                    }
                }
                "PERMANENT-NOISE" => {
                    let x = num()?;
                    k.chunks.chunk_mut(c).permanent_noise = Some(x as f32);
                }
                "REFERENCE-LIST" => {
                    let l = v
                        .as_list()
                        .ok_or_else(|| err(v.span, "the reference list must be a list of times"))?;
                    let refs = l
                        .iter()
                        .map(|t| {
                            t.as_f64()
                                .map(crate::time::seconds_to_ms)
                                .ok_or_else(|| err(t.span, "a reference time must be a number"))
                        })
                        .collect::<Result<Vec<_>, _>>()?;
                    if let Some(info) = k.chunks.chunk_mut(c).dm.as_deref_mut() {
                        info.refs = refs;
                    }
                }
                _ => {
                    return Err(err(
                        pair[0].span,
                        format!(":{} is not a chunk parameter", key.to_lowercase()),
                    ))
                }
            }
        }
    }
    Ok(())
}

/// DM chunks in the order the reference keeps them (newest slot signature
/// first, newest chunk first).
fn dm_in_order(k: &Kernel) -> Vec<ChunkId> {
    let mut all = k.dm.members.clone();
    all.sort_by_key(|&c| k.visit_key(c));
    all
}

/// `(dm)` prints every chunk in DM; `(dm name ...)` the named ones that are.
fn print_dm(k: &mut Kernel, args: &[Sexpr]) -> Result<(), EngineError> {
    let chunks: Vec<ChunkId> = if args.is_empty() {
        dm_in_order(k)
    } else {
        args.iter()
            .filter_map(|a| {
                let c = k.chunks.find(k.names.find_symbol(a.as_symbol()?)?)?;
                k.chunks.chunk(k.chunks.resolve(c)).in_dm().then_some(c)
            })
            .collect()
    };
    print_chunks(k, chunks);
    Ok(())
}

fn print_chunks(k: &mut Kernel, chunks: Vec<ChunkId>) {
    for c in chunks {
        let text = k.printed_chunk(c);
        k.command_output(&text);
    }
}

/// `(sdm slot value ...)`: the DM chunks that match the specification.
fn print_sdm(k: &mut Kernel, args: &[Sexpr], span: Span) -> Result<(), EngineError> {
    if args.is_empty() {
        return print_dm(k, args);
    }
    let mut specs = Vec::new();
    let mut i = 0;
    while i < args.len() {
        let a = &args[i];
        if a.is_symbol("ISA") {
            i += 2; // a declaration only
            continue;
        }
        let modifier = a.as_symbol().and_then(Modifier::from_symbol);
        if modifier.is_some() {
            i += 1;
        }
        let (Some(slot), Some(value)) = (args.get(i), args.get(i + 1)) else {
            return Err(err(span, "sdm needs slot and value pairs"));
        };
        let name = slot
            .as_symbol()
            .ok_or_else(|| err(slot.span, format!("{slot} is not a slot name")))?;
        let value = spec_value(k, value)?;
        specs.push(SlotSpec {
            modifier: modifier.unwrap_or(Modifier::Eq),
            slot: k.names.slot(name),
            value,
        });
        i += 2;
    }
    let matching: Vec<ChunkId> = dm_in_order(k)
        .into_iter()
        .filter(|&c| specs.iter().all(|s| k.slot_matches(c, s)))
        .collect();
    print_chunks(k, matching);
    Ok(())
}

/// `(buffer-chunk name ...)`: each buffer's chunk (and the chunk it is a
/// copy of), then the chunk; with no names, the line for every buffer.
fn print_buffer_chunks(k: &mut Kernel, args: &[Sexpr]) -> Result<(), EngineError> {
    let named = !args.is_empty();
    let buffers: Vec<Option<crate::buffer::BufferId>> = if named {
        args.iter()
            .map(|a| {
                a.as_symbol()
                    .and_then(|n| k.find_buffer(&n.to_ascii_uppercase()))
            })
            .collect()
    } else {
        (0..k.buffers.len())
            .map(|i| Some(crate::buffer::BufferId(i as u32)))
            .collect()
    };
    for (i, b) in buffers.into_iter().enumerate() {
        let Some(b) = b else {
            k.warn(&format!(
                "buffer-chunk called with an invalid buffer name {}",
                args[i]
            ));
            continue;
        };
        let chunk = k.buffer(b).chunk;
        let mut line = format!(
            "{}: {} ",
            k.buffer(b).name,
            chunk.map_or("NIL".to_string(), |c| {
                k.names.symbol_name(k.chunks.own_name(c)).to_string()
            })
        );
        if let Some(src) = chunk.and_then(|c| k.chunks.chunk(c).copied_from) {
            line.push_str(&format!(
                "[{}]",
                k.names.symbol_name(k.chunks.own_name(src))
            ));
        }
        k.command_output(&line);
        if let (true, Some(c)) = (named, chunk) {
            let text = k.printed_chunk(c);
            k.command_output(&text);
        }
    }
    Ok(())
}
