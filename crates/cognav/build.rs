//! Whether the optional tools of two end-to-end tests are here: the
//! nxt-python client (the test that drives the emulated brick with it) and
//! Debian's headless Chromium with its ChromeDriver (the test that renders
//! the replication report). Outside CI a missing tool makes its test report
//! as ignored with the reason (libtest cannot ignore at run time); in CI
//! (`CI` set) the tests always run, and fail without the tool (`.ci/run`
//! installs both). Checked when the crate is built: after installing one,
//! `touch crates/cognav/build.rs` (or set CI) to check again.

use std::process::{Command, Stdio};

fn main() {
    println!("cargo::rustc-check-cfg=cfg(nxt_python_missing)");
    println!("cargo::rustc-check-cfg=cfg(chromium_missing)");
    println!("cargo::rerun-if-changed=build.rs");
    println!("cargo::rerun-if-env-changed=CI");
    if std::env::var_os("CI").is_some() {
        return;
    }
    if !succeeds(
        "python3",
        &["-c", "import nxt, nxt.backend.devfile, nxt.locator"],
    ) {
        println!("cargo::rustc-cfg=nxt_python_missing");
    }
    if !succeeds("chromium", &["--version"]) || !succeeds("chromedriver", &["--version"]) {
        println!("cargo::rustc-cfg=chromium_missing");
    }
}

fn succeeds(program: &str, args: &[&str]) -> bool {
    Command::new(program)
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}
