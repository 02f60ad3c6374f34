//! Progress on standard error (issue 15): a bar on a terminal, nothing
//! from `navigate` when standard error is not one, a plain line log from
//! `replicate` (so CI logs show progress).

use std::process::Command;

#[path = "common/terminal.rs"]
mod terminal;
use terminal::on_a_terminal;

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

#[test]
fn a_long_navigate_shows_the_run_and_the_model_time_on_a_terminal() {
    let args = [
        "navigate",
        "--maze",
        "maze2-center",
        "--seed",
        "2",
        "--time",
        "30000",
    ];
    let (status, seen) = on_a_terminal(&args);
    assert!(status.success(), "{seen}");
    assert!(seen.contains("/30000 s of ACT-R time"), "{seen:?}");
    assert!(
        seen.contains("run ") && seen.contains(", last PAO "),
        "{seen:?}"
    );

    // Not a terminal: nothing on standard error.
    let o = Command::new(env!("CARGO_BIN_EXE_cognav"))
        .args(&args[..args.len() - 1])
        .arg("3000")
        .env("TERM", "xterm")
        .output()
        .expect("cognav runs");
    assert!(o.status.success());
    assert_eq!(text(&o.stderr), "");
}

#[test]
fn replicate_shows_a_bar_on_a_terminal_and_lines_in_a_log() {
    let out = std::env::temp_dir().join(format!("cognav-progress-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let args = [
        "replicate",
        "--subjects",
        "2",
        "--time",
        "300",
        "--env",
        "maze1-edge",
        "--out",
        out.to_str().unwrap(),
    ];
    let (status, seen) = on_a_terminal(&args);
    assert!(status.success(), "{seen}");
    assert!(seen.contains("/6 subjects"), "{seen:?}");
    // The bar: its filled part and its estimate.
    assert!(seen.contains('#') && seen.contains("to go"), "{seen:?}");
    let _ = std::fs::remove_dir_all(&out);

    let o = Command::new(env!("CARGO_BIN_EXE_cognav"))
        .args(args)
        .output()
        .expect("cognav runs");
    assert!(o.status.success());
    let err = text(&o.stderr);
    // The first line comes at once; its time is the wall clock's (0.0 s,
    // or more on a loaded machine).
    assert!(
        err.lines()
            .next()
            .is_some_and(|l| l.starts_with("0/6 subjects, ") && l.ends_with(" s")),
        "{err}"
    );
    assert!(
        err.lines().any(|l| l.starts_with("6/6 subjects, ")),
        "{err}"
    );
    assert!(!err.contains('\r') && !err.contains('\u{1b}'), "{err:?}");
    let _ = std::fs::remove_dir_all(&out);
}
