//! Whether the nxt-python client is importable, for the test that drives
//! the emulated brick with it: outside CI a missing client makes that test
//! report as ignored with the reason (libtest cannot ignore at run time);
//! in CI (`CI` set) the test always runs, and fails without the client.
//! Checked when the crate is built: after installing nxt-python, `touch
//! crates/cognav/build.rs` (or set CI) to check again.

use std::process::{Command, Stdio};

fn main() {
    println!("cargo::rustc-check-cfg=cfg(nxt_python_missing)");
    println!("cargo::rerun-if-changed=build.rs");
    println!("cargo::rerun-if-env-changed=CI");
    if std::env::var_os("CI").is_some() {
        return;
    }
    let importable = Command::new("python3")
        .args(["-c", "import nxt, nxt.backend.devfile, nxt.locator"])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if !importable {
        println!("cargo::rustc-cfg=nxt_python_missing");
    }
}
