//! One build of the dependencies for everything the README builds: `cargo build --release` (what
//! `cargo run --release` and `cargo install --locked --path .` compile), `cargo test --release
//! --workspace` (scripts/test) and the Python front's own build (what maturin compiles for `pip
//! install ./python`) give every crate the same features, so no crate is compiled twice.
//!
//! The builds are asked for their artifacts (`--message-format=json`): a crate that a later build
//! compiles again shows up as a library whose hash the earlier builds did not make. After scripts/test's own build each
//! command finds everything fresh and takes seconds.

use std::collections::{BTreeMap, BTreeSet};
use std::process::Command;

/// The artifacts of one cargo command: for each package and target, the files it made.
fn artifacts(args: &[&str]) -> Artifacts {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_string());
    let output = Command::new(cargo)
        .args(args)
        .arg("--message-format=json")
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("cargo runs");
    assert!(
        output.status.success(),
        "cargo {} failed:\n{}",
        args.join(" "),
        String::from_utf8_lossy(&output.stderr)
    );
    let mut found = BTreeMap::new();
    for line in String::from_utf8_lossy(&output.stdout).lines() {
        let Ok(message) = serde_json::from_str::<serde_json::Value>(line) else {
            continue;
        };
        // The dependencies, not the workspace's own crates (whose files cargo reports as the
        // copies it puts in target/release, by another name in each build).
        if message["reason"] != "compiler-artifact"
            || message["package_id"]
                .as_str()
                .is_some_and(|id| id.starts_with("path+"))
        {
            continue;
        }
        let key = format!(
            "{} {} ({})",
            message["package_id"].as_str().unwrap_or_default(),
            message["target"]["name"].as_str().unwrap_or_default(),
            message["target"]["kind"]
        );
        let files = message["filenames"].as_array().cloned().unwrap_or_default();
        found
            .entry(key)
            .or_insert_with(BTreeSet::new)
            .extend(files.iter().filter_map(|f| f.as_str()).map(file_name));
    }
    found
}

fn file_name(path: &str) -> String {
    path.rsplit('/').next().unwrap_or(path).to_string()
}

/// The hashed libraries among a target's files (`libserde-1a2b….rlib`, a proc macro's `.so`);
/// not the unhashed copies cargo puts beside them, nor test binaries.
fn libraries(files: &BTreeSet<String>) -> BTreeSet<String> {
    files
        .iter()
        .filter(|f| f.ends_with(".rlib") || f.ends_with(".so"))
        .filter(|f| f.contains('-'))
        .cloned()
        .collect()
}

/// For each package and target, the files one build made.
type Artifacts = BTreeMap<String, BTreeSet<String>>;

/// The crates that a later build compiled again: a library whose hash the earlier builds did not
/// make, of a target they did build. (One build may hold two of a crate, one for the host's build
/// scripts and proc macros and one for the target, with their own features: that is one build's
/// business, not a second build.)
fn built_again(builds: &[(String, Artifacts)]) -> Vec<String> {
    let mut made = Artifacts::new();
    let mut again = Vec::new();
    for (command, found) in builds {
        for (key, files) in found {
            let libraries = libraries(files);
            if let Some(before) = made.get(key)
                && !libraries.is_subset(before)
            {
                again.push(format!(
                    "{key}: `{command}` built {libraries:?}, earlier {before:?}"
                ));
            }
        }
        for (key, files) in found {
            made.entry(key.clone())
                .or_default()
                .extend(libraries(files));
        }
    }
    again
}

#[test]
fn a_crate_compiled_again_is_found_and_a_host_copy_is_not() {
    let build = |files: &[(&str, &[&str])]| -> Artifacts {
        files
            .iter()
            .map(|(key, names)| {
                (
                    key.to_string(),
                    names.iter().map(|n| n.to_string()).collect(),
                )
            })
            .collect()
    };
    let first = build(&[
        ("serde", &["libserde-aa.rlib", "libserde-aa.rmeta"]),
        ("libc", &["liblibc-h1.rlib", "liblibc-t1.rlib"]),
    ]);
    let same = build(&[
        ("serde", &["libserde-aa.rlib"]),
        ("libc", &["liblibc-t1.rlib"]),
    ]);
    let other = build(&[
        ("serde", &["libserde-bb.rlib"]),
        ("criterion", &["libcriterion-cc.rlib"]),
    ]);
    assert!(built_again(&[("a".into(), first.clone()), ("b".into(), same)]).is_empty());
    let again = built_again(&[("a".into(), first), ("b".into(), other)]);
    assert_eq!(again.len(), 1, "{again:?}");
    assert!(again[0].starts_with("serde: `b` built"), "{again:?}");
}

#[test]
fn the_readme_builds_share_every_dependency() {
    if cfg!(debug_assertions) {
        // The check compares release builds: under a debug `cargo test` it would compile the
        // whole tree again. scripts/test runs it in release.
        eprintln!("skipped: run with --release (scripts/test does)");
        return;
    }
    let builds = [
        vec!["build", "--release"],
        vec!["test", "--release", "--workspace", "--no-run"],
        vec!["build", "--release", "--package", "skidpad-python"],
    ];

    let found: Vec<(String, Artifacts)> = builds
        .iter()
        .map(|args| {
            let found = artifacts(args);
            assert!(
                found.len() > 100,
                "cargo {} reported only {} artifacts",
                args.join(" "),
                found.len()
            );
            (format!("cargo {}", args.join(" ")), found)
        })
        .collect();
    let twice = built_again(&found);
    assert!(
        twice.is_empty(),
        "{} crates are built twice, with different features (name them in the root \
         Cargo.toml's pins):\n{}",
        twice.len(),
        twice.join("\n")
    );
}
