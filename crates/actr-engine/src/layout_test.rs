//! The layout's rules, as each folder's `mod.rs` states them, checked on
//! the sources: the kernel names nothing above it (but the three stores it
//! holds for the perceptual modules and the devices), the procedural
//! system and the modules never the loader, nothing but the loader the
//! loader.

use std::path::{Path, PathBuf};

/// The folder an item named `crate::FIRST::…` lives in (the flat paths
/// that lib.rs keeps are mapped to their folders).
fn folder_of(first: &str) -> &str {
    match first {
        "kernel" | "buffer" | "chunk" | "dm" | "module" | "params" | "random" | "retrieval"
        | "sched" | "symbols" | "time" | "trace" | "value" | "module_any" | "module_copy"
        // The module contract's trait, named by `module_copy!` as a user's
        // crate names it.
        | "Module" => "kernel",
        "loader" | "inspect" | "typed" => "loader",
        "procedural" | "eval" | "format" | "production" => "procedural",
        "modules" | "declarative" | "goal" | "imaginal" | "vision" => "modules",
        other => other,
    }
}

/// What files of each folder may name besides their own folder and
/// `crate::error`.
fn allowed(folder: &str) -> &'static [&'static str] {
    match folder {
        "kernel" => &[],
        "procedural" => &["kernel"],
        "modules" => &["kernel", "devices", "model"],
        "devices" => &["kernel", "modules", "model"],
        "model.rs" => &["kernel", "procedural", "modules", "devices"],
        _ => &["kernel", "procedural", "modules", "devices", "model"],
    }
}

/// The kernel's exceptions: the stores it holds but never calls into.
const KERNEL_HOLDS: &[&str] = &[
    "crate::vision::Visicon",
    "crate::devices::Devices",
    "crate::modules::audio::Audicon",
];

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).expect("the source folder") {
        let path = entry.expect("an entry").path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// Every `crate::…` path a file names outside comments that its folder
/// may not name, as `file:line: path`.
fn violations(src: &Path) -> Vec<String> {
    let mut files = Vec::new();
    rust_files(src, &mut files);
    let mut found = Vec::new();
    for file in files {
        let rel = file.strip_prefix(src).expect("under src");
        if rel == Path::new("layout_test.rs") {
            continue; // names paths in its own strings
        }
        let folder = match rel.components().count() {
            1 => rel.to_str().expect("a UTF-8 name").to_string(),
            _ => rel
                .components()
                .next()
                .unwrap()
                .as_os_str()
                .to_str()
                .unwrap()
                .to_string(),
        };
        let text = std::fs::read_to_string(&file).expect("a source file");
        for (i, line) in text.lines().enumerate() {
            if line.trim_start().starts_with("//") {
                continue;
            }
            for (at, _) in line.match_indices("crate::") {
                let path: String = line[at..]
                    .chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_' || *c == ':')
                    .collect();
                let first = path["crate::".len()..].split("::").next().unwrap_or("");
                if first.is_empty() {
                    continue; // a `crate::{…}` group of root names, or text
                }
                let target = folder_of(first);
                let own = target == folder || format!("{target}.rs") == folder;
                let ok = own
                    || target == "error"
                    || allowed(&folder).contains(&target)
                    || (folder == "kernel" && KERNEL_HOLDS.iter().any(|h| path.starts_with(h)));
                if !ok {
                    found.push(format!("{}:{}: {path}", rel.display(), i + 1));
                }
            }
        }
    }
    found
}

#[test]
fn each_folder_names_only_what_its_doc_allows() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let found = violations(&src);
    assert!(
        found.is_empty(),
        "paths across the layout's rules:\n{}",
        found.join("\n")
    );
}

#[test]
fn a_kernel_file_naming_the_loader_is_found() {
    let dir = std::env::temp_dir().join(format!("actr-layout-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("kernel")).unwrap();
    std::fs::write(dir.join("kernel/x.rs"), "use crate::loader::spec_value;\n").unwrap();
    std::fs::write(dir.join("kernel/y.rs"), "// crate::loader in a comment\n").unwrap();
    let found = violations(&dir);
    std::fs::remove_dir_all(&dir).unwrap();
    assert_eq!(
        found,
        vec!["kernel/x.rs:1: crate::loader::spec_value".to_string()]
    );
}
