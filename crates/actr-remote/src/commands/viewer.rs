//! Visible virtual windows for viewers: `add-virtual-window-handler`
//! registers a client's command that draws windows (the reference's
//! protocol: the command is called with one list, an action and its
//! parameters). A visible window is drawn when a handler that displays
//! answers `check` with true; the handlers then hear of everything done to
//! the window: `open`, `text`, `button`, `line`, `remove`, `click`,
//! `close`. Changes are queued while the window table is locked and sent
//! when the command that made them is done.

use serde_json::Value as Json;

use super::{schedule, truthy, Agi, Env, ItemKind, ItemRec, Reply};
use crate::server::{lock, Nested};
use crate::table::Implementation;
use crate::value::ActValue;

/// A registered handler: its command and whether it displays windows (a
/// handler that does not is told of the windows others display).
pub(super) struct Handler {
    command: String,
    displays: bool,
}

fn s(text: &str) -> ActValue {
    ActValue::Str(text.to_string())
}

/// The action that shows `item` in the window titled `title`.
pub(super) fn item_action(title: &str, item: &ItemRec) -> Vec<ActValue> {
    let (t, n) = (s(title), s(&item.name));
    match &item.kind {
        ItemKind::Text {
            text,
            x,
            y,
            color,
            font_size,
        } => vec![
            s("text"),
            t,
            n,
            ActValue::Int(*x),
            ActValue::Int(*y),
            s(text),
            s(color),
            ActValue::Int(*font_size),
        ],
        ItemKind::Button { spec, .. } => vec![
            s("button"),
            t,
            n,
            ActValue::Int(spec.x),
            ActValue::Int(spec.y),
            ActValue::Int(spec.width),
            ActValue::Int(spec.height),
            s(&spec.text),
            s(&spec.color),
        ],
        ItemKind::Line { from, to, color } => vec![
            s("line"),
            t,
            n,
            ActValue::Int(from.0),
            ActValue::Int(from.1),
            ActValue::Int(to.0),
            ActValue::Int(to.1),
            s(color),
        ],
    }
}

/// The action that takes item `name` off the window titled `title`.
pub(super) fn remove_action(title: &str, name: &str) -> Vec<ActValue> {
    vec![s("remove"), s(title), s(name)]
}

impl Agi {
    /// Queue, for the viewers of window `w`, that item `i` changed: it is
    /// taken off and shown anew.
    pub(super) fn notice_changed(&mut self, w: usize, i: usize) {
        let title = self.windows[w].spec.title.clone();
        let item = &self.windows[w].items[i];
        let (remove, show) = (remove_action(&title, &item.name), item_action(&title, item));
        self.notice(w, remove);
        self.notice(w, show);
    }
    /// Queue `action` for the viewers of window `w` (none: nothing).
    pub(super) fn notice(&mut self, w: usize, action: Vec<ActValue>) {
        let viewers = &self.windows[w].viewers;
        if !viewers.is_empty() {
            self.notices.push((viewers.clone(), action));
        }
    }
}

/// `add-virtual-window-handler command {displays}`: `[true]`, or `[null]`
/// when no command has that name.
pub(super) fn add_handler(env: &mut Env, args: &[Json]) -> Reply {
    let Some(command) = args.first().and_then(Json::as_str) else {
        return Ok(vec![ActValue::Nil]);
    };
    let hub = env.hub();
    if lock(&hub.table).implementation(command).is_none() {
        return Ok(vec![ActValue::Nil]);
    }
    let displays = args.get(1).is_none_or(|d| truthy(Some(d)));
    lock(&hub.agi).handlers.push(Handler {
        command: command.to_string(),
        displays,
    });
    Ok(vec![ActValue::True])
}

/// `remove-virtual-window-handler command`: `[true]`, or `[null]` when it
/// was no handler.
pub(super) fn remove_handler(env: &mut Env, args: &[Json]) -> Reply {
    let command = args.first().and_then(Json::as_str).unwrap_or_default();
    let hub = env.hub();
    let mut agi = lock(&hub.agi);
    let before = agi.handlers.len();
    agi.handlers.retain(|h| h.command != command);
    for w in &mut agi.windows {
        w.viewers.retain(|v| v != command);
    }
    Ok(vec![if agi.handlers.len() < before {
        ActValue::True
    } else {
        ActValue::Nil
    }])
}

/// Ask the displaying handlers whether they will draw a visible window
/// (`check`): the viewers of a new window, the ones that answered true and
/// the handlers that do not display; none when nobody answered true.
pub(super) fn check(env: &mut Env) -> Vec<String> {
    let handlers: Vec<(String, bool)> = lock(&env.hub().agi)
        .handlers
        .iter()
        .map(|h| (h.command.clone(), h.displays))
        .collect();
    let (displayers, listeners): (Vec<_>, Vec<_>) =
        handlers.into_iter().partition(|&(_, displays)| displays);
    let mut viewers: Vec<String> = displayers
        .into_iter()
        .map(|(command, _)| command)
        .filter(|command| {
            call(env, command, vec![s("check")])
                .is_some_and(|r| r.first().is_some_and(|v| truthy(Some(v))))
        })
        .collect();
    if !viewers.is_empty() {
        viewers.extend(listeners.into_iter().map(|(command, _)| command));
    }
    viewers
}

/// Send the queued actions to their viewers, in order.
pub(super) fn flush(env: &mut Env) {
    loop {
        let notices = std::mem::take(&mut lock(&env.hub().agi).notices);
        if notices.is_empty() {
            return;
        }
        for (viewers, action) in notices {
            for v in viewers {
                call(env, &v, action.clone());
            }
        }
    }
}

/// Call handler `command` with `action`; its reply's values. A handler
/// whose call fails is dropped (the reference does so too).
fn call(env: &mut Env, command: &str, action: Vec<ActValue>) -> Option<Vec<Json>> {
    let hub = env.hub();
    let implementation = lock(&hub.table).implementation(command).cloned();
    let Some(Implementation::Client { owner, private }) = implementation else {
        return None;
    };
    let model = hub.current_model();
    let args = [ActValue::List(action)];
    let result = match env {
        Env::Top(_) => hub.call_from_engine(owner, &private, model, &args, &mut Nested::Defer),
        Env::Task { tc, .. } => {
            hub.call_from_engine(owner, &private, model, &args, &mut Nested::Task(tc))
        }
    };
    match result {
        Ok(values) => Some(values),
        Err(e) => {
            hub.log(format_args!(
                "window handler {command} failed ({e}); it is removed"
            ));
            let mut agi = lock(&hub.agi);
            agi.handlers.retain(|h| h.command != command);
            for w in &mut agi.windows {
                w.viewers.retain(|v| v != command);
            }
            None
        }
    }
}

/// `visible-virtual-window-mouse-click title x y`: a person's click at
/// window coordinates; a button there has its action called. `[true]`.
pub(super) fn mouse_click(env: &mut Env, args: &[Json]) -> Reply {
    let (x, y) = match (
        args.get(1).and_then(Json::as_f64),
        args.get(2).and_then(Json::as_f64),
    ) {
        (Some(x), Some(y)) => (x.round() as i64, y.round() as i64),
        _ => {
            env.warn("visible-virtual-window-mouse-click needs a window title, an x and a y");
            return Ok(vec![ActValue::Nil]);
        }
    };
    let hub = env.hub();
    let hit = {
        let mut agi = lock(&hub.agi);
        let Some(w) = agi.find(args.first()) else {
            return Ok(vec![ActValue::Nil]);
        };
        let found = agi.windows[w]
            .items
            .iter()
            .rev()
            .find_map(|it| match &it.kind {
                ItemKind::Button { spec, action }
                    if (spec.x..=spec.x + spec.width).contains(&x)
                        && (spec.y..=spec.y + spec.height).contains(&y) =>
                {
                    Some((it.name.clone(), action.clone()))
                }
                _ => None,
            });
        if let Some((name, _)) = &found {
            let title = agi.windows[w].spec.title.clone();
            agi.notice(w, vec![s("click"), s(&title), s(name)]);
        }
        found.and_then(|(_, action)| action)
    };
    // The viewers hear of the click before the action runs, as for a
    // model's click.
    flush(env);
    if let Some((command, params)) = hit {
        let hub = env.hub();
        env.with_tc(|tc| schedule::call_command(&hub, tc, &command, &params));
    }
    Ok(vec![ActValue::True])
}
