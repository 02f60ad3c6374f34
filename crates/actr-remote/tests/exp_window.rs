//! The experiment-window commands beyond text: buttons (a click calls the
//! client's action command back during the run), lines, changing and
//! removing items.

mod common;

use common::{ev, ok, Client};

/// A model that reaches for the mouse, points at the window's button and
/// clicks it.
const CLICKER: &str = r#"(clear-all)
(define-model clicker
  (sgp :v nil :needs-mouse t)
  (chunk-type task step)
  (define-chunks (m1 isa task step 1))
  (p reach =goal> step 1 ?manual> state free ==> =goal> step 2
     +manual> cmd hand-to-mouse +visual-location> kind oval)
  (p point =goal> step 2 =visual-location> kind oval ?manual> state free ==>
     =goal> step 3 +manual> cmd move-cursor loc =visual-location)
  (p click =goal> step 3 ?manual> state free ==> =goal> step 4
     +manual> cmd click-mouse)
  (goal-focus m1))
"#;

fn load_clicker(c: &mut Client, tag: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("actr-remote-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let model = dir.join("clicker.lisp");
    std::fs::write(&model, CLICKER).expect("model file");
    let path = serde_json::to_string(&model.to_string_lossy()).expect("path");
    assert_eq!(
        ev(c, 1, &format!(r#"["load-act-r-model", false, {path}]"#)),
        ok(1, "[true]")
    );
    dir
}

#[test]
fn a_click_on_a_button_calls_its_action_with_its_params() {
    let addr = common::start_server();
    let mut c = Client::connect(addr);
    let dir = load_clicker(&mut c, "button");
    c.call(r#"{"method": "add", "params": ["pressed", "pressed"], "id": 2}"#);
    ev(
        &mut c,
        3,
        r#"["open-exp-window", false, "panel", [["visible", false]]]"#,
    );
    assert_eq!(
        ev(
            &mut c,
            4,
            r#"["add-button-to-exp-window", false, ["vision", "exp-window", "panel"], [["text", "go"], ["x", 150], ["y", 120], ["width", 40], ["height", 20], ["action", ["pressed", 3, "go"]]]]"#
        ),
        ok(4, r#"[["panel","BUTTON-VDI-0"]]"#)
    );
    ev(
        &mut c,
        5,
        r#"["install-device", false, ["vision", "exp-window", "panel"]]"#,
    );
    c.send(r#"{"method": "evaluate", "params": ["run", false, 4], "id": 6}"#);
    // The action's params follow the model, raw (strings stay strings).
    assert_eq!(
        c.recv().unwrap(),
        r#"{"method": "evaluate", "params": ["pressed","CLICKER",3,"go"], "id": 1}"#
    );
    // The click happens inside the run: the clock stands at the click.
    let time = ev(&mut c, 7, r#"["mp-time-ms", false]"#);
    assert!(
        time != ok(7, "[0]") && time.starts_with(r#"{"result": ["#),
        "{time}"
    );
    c.send(r#"{"id": 1, "result": [true], "error": null}"#);
    let reply = c.recv().unwrap();
    assert!(reply.ends_with(r#""error": null, "id": 6}"#), "{reply}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_removed_button_is_not_clicked() {
    let addr = common::start_server();
    let mut c = Client::connect(addr);
    let dir = load_clicker(&mut c, "removed");
    c.call(r#"{"method": "add", "params": ["pressed", "pressed"], "id": 2}"#);
    ev(
        &mut c,
        3,
        r#"["open-exp-window", false, "panel", [["visible", false]]]"#,
    );
    ev(
        &mut c,
        4,
        r#"["add-button-to-exp-window", false, "panel", [["x", 150], ["y", 120], ["action", "pressed"]]]"#,
    );
    ev(
        &mut c,
        5,
        r#"["install-device", false, ["vision", "exp-window", "panel"]]"#,
    );
    // An item the window does not have: [null], nothing removed.
    assert_eq!(
        ev(
            &mut c,
            6,
            r#"["remove-items-from-exp-window", false, "panel", ["panel", "BUTTON-VDI-0"], ["panel", "VV-7"]]"#
        ),
        ok(6, "[null]")
    );
    assert_eq!(
        ev(
            &mut c,
            7,
            r#"["remove-items-from-exp-window", false, "panel", ["panel", "BUTTON-VDI-0"]]"#
        ),
        ok(7, "[true]")
    );
    // No button to find: the run ends without calling the action.
    let reply = ev(&mut c, 8, r#"["run", false, 4]"#);
    assert!(reply.ends_with(r#""error": null, "id": 8}"#), "{reply}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn lines_and_text_are_added_changed_and_removed() {
    let addr = common::start_server();
    let mut c = Client::connect(addr);
    let dir = load_clicker(&mut c, "lines");
    ev(
        &mut c,
        2,
        r#"["open-exp-window", false, "w", [["visible", false]]]"#,
    );
    ev(
        &mut c,
        3,
        r#"["install-device", false, ["vision", "exp-window", "w"]]"#,
    );
    assert_eq!(
        ev(
            &mut c,
            4,
            r#"["add-line-to-exp-window", false, "w", [10, 20], [110, 20]]"#
        ),
        ok(4, r#"[["w","VV-0"]]"#)
    );
    assert_eq!(
        ev(
            &mut c,
            5,
            r#"["add-line-to-exp-window", false, "w", [10, 40], [60, 40], "red"]"#
        ),
        ok(5, r#"[["w","VV-1"]]"#)
    );
    // null keeps that end; the result is the line as given.
    assert_eq!(
        ev(
            &mut c,
            6,
            r#"["modify-line-for-exp-window", false, ["w", "VV-0"], null, [150, 20]]"#
        ),
        ok(6, r#"[["w","VV-0"]]"#)
    );
    assert_eq!(
        ev(
            &mut c,
            7,
            r#"["modify-line-for-exp-window", false, ["w", "VV-9"], null, null]"#
        ),
        ok(7, "[null]")
    );
    let text = ev(
        &mut c,
        8,
        r#"["add-text-to-exp-window", false, "w", "a", [["x", 50], ["y", 100]]]"#,
    );
    let id = text
        .split(r#""TEXT-VDI-"#)
        .nth(1)
        .and_then(|rest| rest.split('"').next())
        .unwrap_or_else(|| panic!("{text}"))
        .to_string();
    let item = format!(r#"["w","TEXT-VDI-{id}"]"#);
    assert_eq!(
        ev(
            &mut c,
            9,
            &format!(r#"["modify-text-for-exp-window", false, {item}, [["text", "b"]]]"#)
        ),
        ok(9, &format!("[{item}]"))
    );
    assert_eq!(
        ev(
            &mut c,
            10,
            &format!(
                r#"["modify-text-for-exp-window", false, {item}, [["x", 80], ["color", "blue"]]]"#
            )
        ),
        ok(10, &format!("[{item}]"))
    );
    // A line is not a text item.
    assert_eq!(
        ev(
            &mut c,
            11,
            r#"["modify-text-for-exp-window", false, ["w", "VV-1"], [["text", "x"]]]"#
        ),
        ok(11, "[null]")
    );
    assert_eq!(
        ev(
            &mut c,
            12,
            &format!(
                r#"["remove-items-from-exp-window", false, "w", ["w", "VV-0"], ["w", "VV-1"], {item}]"#
            )
        ),
        ok(12, "[true]")
    );
    // Removed items are gone.
    assert_eq!(
        ev(
            &mut c,
            13,
            r#"["modify-line-for-exp-window", false, ["w", "VV-0"], null, null]"#
        ),
        ok(13, "[null]")
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// Answer every call with `[true]` until the reply to `id` comes; the
/// calls' params after the private name and the model.
fn answer_until_reply(c: &mut Client, id: u32) -> (Vec<serde_json::Value>, String) {
    let mut calls = Vec::new();
    loop {
        let msg = c.recv().unwrap();
        let v: serde_json::Value = serde_json::from_str(&msg).expect("json");
        if v.get("method").is_none() {
            assert_eq!(v["id"], id, "{msg}");
            return (calls, msg);
        }
        c.send(&format!(
            r#"{{"id": {}, "result": [true], "error": null}}"#,
            v["id"]
        ));
        calls.push(v["params"][2].clone());
    }
}

#[test]
fn a_window_handler_hears_of_a_visible_windows_changes() {
    let mut c = common::choice_rt_client();
    // Not a command yet: null.
    assert_eq!(
        ev(&mut c, 2, r#"["add-virtual-window-handler", false, "vv"]"#),
        ok(2, "[null]")
    );
    c.call(r#"{"method": "add", "params": ["vv", "vv"], "id": 3}"#);
    assert_eq!(
        ev(&mut c, 4, r#"["add-virtual-window-handler", false, "vv"]"#),
        ok(4, "[true]")
    );
    c.send(r#"{"method": "evaluate", "params": ["visible-virtuals-available?", false], "id": 5}"#);
    let (calls, reply) = answer_until_reply(&mut c, 5);
    assert_eq!(calls, [serde_json::json!(["check"])]);
    assert_eq!(reply, ok(5, "[true]"));
    c.send(r#"{"method": "evaluate", "params": ["open-exp-window", false, "Seen", [["visible", true], ["x", 10], ["y", 20], ["width", 200], ["height", 100]]], "id": 6}"#);
    let (calls, reply) = answer_until_reply(&mut c, 6);
    // No "no handler" warning: the handler draws it.
    assert_eq!(
        calls,
        [
            serde_json::json!(["check"]),
            serde_json::json!(["open", "Seen", 10, 20, 200, 100])
        ]
    );
    assert_eq!(reply, ok(6, r#"[["vision","exp-window","Seen"]]"#));
    c.send(r#"{"method": "evaluate", "params": ["add-text-to-exp-window", false, "Seen", "hi", [["x", 5], ["y", 6], ["color", "blue"], ["font-size", 14]]], "id": 7}"#);
    let (calls, reply) = answer_until_reply(&mut c, 7);
    let name = serde_json::from_str::<serde_json::Value>(&reply).unwrap()["result"][0][1].clone();
    assert_eq!(
        calls,
        [serde_json::json!([
            "text", "Seen", name, 5, 6, "hi", "blue", 14
        ])]
    );
    c.send(r#"{"method": "evaluate", "params": ["add-line-to-exp-window", false, "Seen", [1, 2], [3, 4]], "id": 8}"#);
    let (calls, reply) = answer_until_reply(&mut c, 8);
    let line = serde_json::from_str::<serde_json::Value>(&reply).unwrap()["result"][0][1].clone();
    assert_eq!(
        calls,
        [serde_json::json!([
            "line", "Seen", line, 1, 2, 3, 4, "black"
        ])]
    );
    c.send(&format!(
        r#"{{"method": "evaluate", "params": ["remove-items-from-exp-window", false, "Seen", {line}], "id": 9}}"#
    ));
    let (calls, _) = answer_until_reply(&mut c, 9);
    assert_eq!(calls, [serde_json::json!(["remove", "Seen", line])]);
    c.send(r#"{"method": "evaluate", "params": ["clear-exp-window", false, "Seen"], "id": 10}"#);
    let (calls, _) = answer_until_reply(&mut c, 10);
    assert_eq!(calls, [serde_json::json!(["remove", "Seen", name])]);
    // A person's click on a button calls its action.
    c.call(r#"{"method": "add", "params": ["pressed", "pressed"], "id": 11}"#);
    c.send(r#"{"method": "evaluate", "params": ["add-button-to-exp-window", false, "Seen", [["text", "ok"], ["x", 50], ["y", 50], ["width", 40], ["height", 20], ["action", ["pressed", 7]]]], "id": 12}"#);
    let (calls, reply) = answer_until_reply(&mut c, 12);
    let button = serde_json::from_str::<serde_json::Value>(&reply).unwrap()["result"][0][1].clone();
    assert_eq!(
        calls,
        [serde_json::json!([
            "button", "Seen", button, 50, 50, 40, 20, "ok", "gray"
        ])]
    );
    c.send(r#"{"method": "evaluate", "params": ["visible-virtual-window-mouse-click", false, "Seen", 60, 55], "id": 13}"#);
    let (calls, reply) = answer_until_reply(&mut c, 13);
    assert_eq!(reply, ok(13, "[true]"));
    assert_eq!(
        calls,
        [
            serde_json::json!(["click", "Seen", button]),
            serde_json::json!(7)
        ]
    );
    // Removed: a new visible window is not drawn.
    assert_eq!(
        ev(
            &mut c,
            14,
            r#"["remove-virtual-window-handler", false, "vv"]"#
        ),
        ok(14, "[true]")
    );
    assert_eq!(
        ev(&mut c, 15, r#"["visible-virtuals-available?", false]"#),
        ok(15, "[null]")
    );
}

/// A model file in the style of a tutorial unit: `clear-all`, then a model
/// that only looks at the screen.
fn looker(name: &str) -> String {
    format!("(clear-all)\n(define-model {name} (sgp :v nil))\n")
}

/// Two task scripts run one after the other against one server, each
/// loading its own model file (with `clear-all`) and opening its own
/// window: the second script's commands without a window name must find
/// its window, since `clear-all` closed the first script's (a reset does
/// not close them).
#[test]
fn clear_all_in_a_loaded_model_file_closes_the_windows() {
    let addr = common::start_server();
    let mut c = Client::connect(addr);
    let dir = std::env::temp_dir().join(format!("actr-remote-clear-all-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let load = |c: &mut Client, id: u32, name: &str| {
        let model = dir.join(format!("{name}.lisp"));
        std::fs::write(&model, looker(name)).expect("model file");
        let path = serde_json::to_string(&model.to_string_lossy()).expect("path");
        ev(c, id, &format!(r#"["load-act-r-model", false, {path}]"#))
    };
    assert_eq!(load(&mut c, 1, "first"), ok(1, "[true]"));
    ev(
        &mut c,
        2,
        r#"["open-exp-window", false, "First task", [["visible", false]]]"#,
    );
    // A reset keeps the window: a command without a window still finds it.
    assert_eq!(ev(&mut c, 3, r#"["reset", false]"#), ok(3, "[true]"));
    assert_eq!(
        ev(&mut c, 4, r#"["clear-exp-window", false, null]"#),
        ok(4, "[true]")
    );
    assert_eq!(load(&mut c, 5, "second"), ok(5, "[true]"));
    ev(
        &mut c,
        6,
        r#"["open-exp-window", false, "Second task", [["visible", false]]]"#,
    );
    assert_eq!(
        ev(&mut c, 7, r#"["clear-exp-window", false, null]"#),
        ok(7, "[true]")
    );
    let added = ev(
        &mut c,
        8,
        r#"["add-text-to-exp-window", false, null, "x", [["x", 10], ["y", 10]]]"#,
    );
    assert!(added.contains(r#"[["Second task","TEXT-VDI-"#), "{added}");
    // The first window is gone: naming it is a warning and nil.
    assert_eq!(
        ev(&mut c, 9, r#"["clear-exp-window", false, "First task"]"#),
        ok(9, "[null]")
    );
    let _ = std::fs::remove_dir_all(&dir);
}
