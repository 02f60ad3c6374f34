//! Faults: garbage, an oversized message, bad requests, unknown commands
//! and a client gone mid-run are logged and answered where they can be;
//! the server keeps serving the other clients.

mod common;

use common::Client;

const VERSION_REQ: &str = r#"{"method": "evaluate", "params": ["act-r-version"], "id": 1}"#;
const VERSION_REPLY: &str = r#"{"result": ["7.27.7-<3260:2022-07-19>"], "error": null, "id": 1}"#;

#[test]
fn bad_requests_get_error_replies_and_the_connection_stays() {
    let addr = common::start_server();
    let mut c = Client::connect(addr);
    // Garbage with no id: nothing to answer, the connection reads on.
    c.send_raw(b"\xff\xfegarbage\x04not json at all\x04[1,2]\x04");
    assert_eq!(
        c.call(r#"{"method": "frobnicate", "params": [], "id": 2}"#),
        r#"{"result": null, "error": {"message": "Invalid method \"frobnicate\". Only add, remove, evaluate, monitor, remove-monitor, check, set-name, list-connections, and list-commands are allowed."}, "id": 2}"#
    );
    assert_eq!(
        c.call(r#"{"method": "evaluate", "params": ["no-such-command", false], "id": 3}"#),
        r#"{"result": null, "error": {"message": "Command \"no-such-command\" not found in the table and cannot be executed."}, "id": 3}"#
    );
    // A fourth member: the reference would close; we answer with the id.
    let r = c.call(r#"{"method": "check", "params": ["x"], "id": 4, "jsonrpc": "2.0"}"#);
    assert!(
        r.starts_with(r#"{"result": null, "error": {"message": "message is not a JSON object"#),
        "{r}"
    );
    assert!(r.ends_with(r#""id": 4}"#), "{r}");
    // A notification gets no reply: the next message is the version's.
    c.send(r#"{"method": "check", "params": ["x"], "id": null}"#);
    assert_eq!(c.call(VERSION_REQ), VERSION_REPLY);
    // Bad arguments of an ACT-R command: a warning and nil, as the reference.
    assert_eq!(
        c.call(r#"{"method": "evaluate", "params": ["act-r-random", false, "x"], "id": 5}"#),
        r#"{"result": [null], "error": null, "id": 5}"#
    );
}

#[test]
fn an_oversized_message_is_dropped_and_the_next_one_served() {
    let addr = common::start_server();
    let mut big = Client::connect(addr);
    let mut other = Client::connect(addr);
    // 100 MB in one message, sent from another thread while we go on.
    let sender = std::thread::spawn(move || {
        let chunk = vec![b'a'; 1 << 20];
        for _ in 0..100 {
            big.send_raw(&chunk);
        }
        big.send_raw(b"\x04");
        assert_eq!(big.call(VERSION_REQ), VERSION_REPLY);
    });
    assert_eq!(other.call(VERSION_REQ), VERSION_REPLY);
    sender
        .join()
        .expect("the big client got its reply after the oversized message");
}

#[test]
fn a_client_gone_mid_run_does_not_stop_the_others() {
    let addr = common::start_server();
    let t = std::fs::read_to_string(common::fixtures().join("choice-rt.transcript")).unwrap();
    let lines: Vec<&str> = t.lines().collect();
    {
        // Replay the set-up, start a run whose trace goes to this client's
        // echo monitor, read one trace line, and hang up without replying.
        let mut c = Client::connect(addr);
        for line in &lines[..41] {
            if let Some(m) = line.strip_prefix("C>S ") {
                c.send(m);
            } else {
                c.recv().expect("set-up reply");
            }
        }
        let first = c.recv().expect("a trace line");
        assert!(first.contains("echo"), "{first}");
    }
    // The run goes on without the echo; another client is served.
    let mut c = Client::connect(addr);
    assert_eq!(c.call(VERSION_REQ), VERSION_REPLY);
    // The gone client's commands were removed with it.
    assert_eq!(
        c.call(r#"{"method": "check", "params": ["python-echo0"], "id": 2}"#),
        r#"{"result": [null], "error": null, "id": 2}"#
    );
    assert_eq!(
        c.call(r#"{"method": "evaluate", "params": ["get-time", false, true], "id": 3}"#),
        r#"{"result": [500], "error": null, "id": 3}"#
    );
}
