//! `cognav navigate`, `replicate` and `merge` end to end through the binary.

use std::path::PathBuf;
use std::process::Command;

fn cognav(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_cognav"))
        .args(args)
        .output()
        .expect("cognav runs")
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("cognav-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn bad_arguments_exit_with_status_2_and_one_message() {
    for args in [
        &["navigate", "--maze", "maze1-edge", "--strategy", "nope"][..],
        &["navigate", "--maze", "no-such-maze"][..],
        &["navigate", "--maze", "maze1-edge", "--time=-3"][..],
        &["replicate", "--shard", "3/2"][..],
        &["replicate", "--shard", "x"][..],
        &["replicate", "--env", "maze9"][..],
        &["replicate", "--strategy", "lazy"][..],
        &["replicate", "--subjects", "0"][..],
        &["merge", "/nonexistent-cognav-dir"][..],
    ] {
        let out = cognav(args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
        assert!(err.starts_with("error: "), "{args:?}: {err}");
    }
}

#[test]
fn navigate_prints_the_runs() {
    let out = cognav(&[
        "navigate",
        "--maze",
        "maze1-edge",
        "--strategy",
        "deterministic",
        "--time",
        "400",
    ]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("run    start (s)"), "{text}");
    // The deterministic first run in maze 1 reaches the goal in about 165 s.
    assert!(
        text.lines().any(|l| l.trim_start().starts_with("1 ")),
        "{text}"
    );
}

#[test]
fn replicate_writes_the_documented_files_and_merge_repeats_the_report() {
    let out = tmp("replicate");
    let o = out.to_string_lossy().to_string();
    let common = [
        "--subjects",
        "2",
        "--time",
        "300",
        "--env",
        "maze2-edge",
        "--strategy",
        "gaussian",
    ];
    let mut args = vec!["replicate"];
    args.extend(common);
    args.extend(["--out", &o]);
    let r = cognav(&args);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let stdout = String::from_utf8_lossy(&r.stdout);
    assert!(stdout.contains("84 %"), "the claims table: {stdout}");
    let csv = std::fs::read_to_string(out.join("runs.csv")).expect("runs.csv");
    assert_eq!(
        csv.lines().next(),
        Some("env,strategy,subject,seed,run,start_s,goal_s,walked_cm,shortest_cm,pao")
    );
    let json: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(out.join("summary.json")).expect("summary.json"),
    )
    .expect("JSON");
    for key in ["meta", "summary"] {
        assert!(json.get(key).is_some(), "summary.json has {key}");
    }
    assert!(json["summary"]["claims"]
        .as_array()
        .is_some_and(|c| c.len() >= 6));
    assert!(std::fs::read_to_string(out.join("index.html"))
        .expect("index.html")
        .contains("<svg"));

    // The same replication as two shards, merged.
    let mut parts = Vec::new();
    for i in 0..2 {
        let d = tmp(&format!("shard{i}"));
        let ds = d.to_string_lossy().to_string();
        let shard = format!("{i}/2");
        let mut args = vec!["replicate"];
        args.extend(common);
        args.extend(["--shard", &shard, "--out", &ds]);
        assert!(cognav(&args).status.success());
        parts.push(ds);
    }
    let merged = tmp("merged");
    let m = merged.to_string_lossy().to_string();
    let mut args = vec!["merge"];
    args.extend(parts.iter().map(String::as_str));
    args.extend(["--out", &m]);
    let r = cognav(&args);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert_eq!(
        std::fs::read_to_string(merged.join("runs.csv")).expect("merged runs.csv"),
        csv,
        "merged shards give the same runs"
    );
}
