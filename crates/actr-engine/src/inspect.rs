//! Inspection commands a model file or a user at the prompt calls: `pp`,
//! `whynot` and `print-visicon`. They only read the model.
//!
//! The spec names these commands but gives no output format, so the lines
//! printed here are cognav's own (format not verified against ACT-R); what
//! they report (a production's definition, whether it matches now, the
//! visicon's features) is ACT-R's.

use actr_reader::Sexpr;

use crate::error::EngineError;
use crate::model::Model;

/// The productions named by `args` (all, in definition order, when none is
/// named); an unknown name gives ACT-R's kind of warning and is skipped.
fn named_productions(m: &mut Model, args: &[Sexpr], command: &str) -> Vec<usize> {
    if args.is_empty() {
        return (0..m.procedural.productions.len()).collect();
    }
    let mut out = Vec::new();
    for a in args {
        let a = match a.as_list() {
            Some([q, inner]) if q.is_symbol("QUOTE") => inner,
            _ => a,
        };
        let found = a
            .as_symbol()
            .and_then(|s| m.k.names.find_symbol(s))
            .and_then(|s| m.procedural.find(s));
        match found {
            Some(i) => out.push(i as usize),
            None => m.k.warn(&format!(
                "{command} called with {a} which is not a production"
            )),
        }
    }
    out
}

/// `(pp {name ...})`: print each production as it was defined.
pub(crate) fn pp(m: &mut Model, args: &[Sexpr]) -> Result<(), EngineError> {
    for i in named_productions(m, args, "pp") {
        let text = m.procedural.productions[i].source.clone();
        m.k.command_output(&text);
    }
    Ok(())
}

/// `(whynot {name ...})`: say of each production whether it matches the
/// current buffers and module states (what conflict resolution would test
/// now), and which are disabled.
pub(crate) fn whynot(m: &mut Model, args: &[Sexpr]) -> Result<(), EngineError> {
    for i in named_productions(m, args, "whynot") {
        let name =
            m.k.names
                .symbol_name(m.procedural.productions[i].name)
                .to_string();
        let verdict = if !m.procedural.productions[i].enabled {
            "is disabled"
        } else if m
            .procedural
            .matches_now(i, &mut m.k, &m.modules, &mut m.hosts)
        {
            "matches"
        } else {
            "does NOT match"
        };
        m.k.command_output(&format!("Production {name} {verdict}"));
    }
    Ok(())
}

/// `(print-visicon)`: each visicon feature, its location chunk with its
/// slots and the slots its object gets when attended.
pub(crate) fn print_visicon(m: &mut Model) -> Result<(), EngineError> {
    let mut text = String::new();
    for f in &m.k.visicon.features {
        text.push_str(&m.k.printed_chunk(f.location));
        for &(slot, v) in &f.object_slots {
            text.push_str(&format!(
                "   object {}  {}\n",
                m.k.names.slot_name(slot),
                m.k.prin1(v)
            ));
        }
    }
    if !text.is_empty() {
        text.pop();
        m.k.command_output(&text);
    }
    Ok(())
}
