//! `cognav serve` end to end: it writes the discovery files clients read,
//! answers over TCP on loopback, and removes the files on Ctrl-C.

use std::io::{Read, Write};
use std::net::TcpStream;
use std::path::PathBuf;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("cognav-serve-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn call(stream: &mut TcpStream, request: &str) -> String {
    stream.write_all(request.as_bytes()).unwrap();
    stream.write_all(&[4]).unwrap();
    let mut reply = Vec::new();
    let mut byte = [0u8; 1];
    while stream.read(&mut byte).unwrap() == 1 && byte[0] != 4 {
        reply.push(byte[0]);
    }
    String::from_utf8(reply).unwrap()
}

#[test]
fn serve_writes_discovery_files_answers_and_cleans_up_on_ctrl_c() {
    let dir = tmp("discovery");
    let mut child = Command::new(env!("CARGO_BIN_EXE_cognav"))
        .args(["serve", "--port", "0", "--quiet", "--discovery-dir"])
        .arg(&dir)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("cognav serve starts");
    let port_file = dir.join("act-r-port-num.txt");
    let address_file = dir.join("act-r-address.txt");
    // Each file appears whole (renamed into place), the address first: once
    // the port file is there, both can be read. The deadline only guards
    // against a hang.
    let start = Instant::now();
    while !port_file.exists() {
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "no port file after 60 s"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    // Written without a trailing newline: actr.py uses the line unstripped.
    let port = std::fs::read_to_string(&port_file).expect("port file");
    assert_eq!(std::fs::read_to_string(&address_file).unwrap(), "127.0.0.1");
    let port: u16 = port
        .parse()
        .unwrap_or_else(|e| panic!("{port:?} is not a bare port number: {e}"));
    let mut s = TcpStream::connect(("127.0.0.1", port)).unwrap();
    s.set_read_timeout(Some(Duration::from_secs(20))).unwrap();
    assert_eq!(
        call(
            &mut s,
            r#"{"method": "evaluate", "params": ["act-r-version"], "id": 1}"#
        ),
        r#"{"result": ["7.27.7-<3260:2022-07-19>"], "error": null, "id": 1}"#
    );
    // Ctrl-C: the files go, the server ends successfully.
    unsafe {
        libc::kill(child.id() as i32, libc::SIGINT);
    }
    let status = child.wait().unwrap();
    assert!(status.success(), "{status:?}");
    assert!(!port_file.exists() && !address_file.exists());
}

#[test]
fn a_host_that_is_not_ipv4_is_bad_input() {
    let out = Command::new(env!("CARGO_BIN_EXE_cognav"))
        .args(["serve", "--host", "localhost:1"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
}
