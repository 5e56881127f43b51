//! The rooms of the library import in one direction: no two folders import each other, `plant`
//! and `control` import neither the other, and `ui` is imported by `app` alone. Inside a folder,
//! the files import in one direction too: no circle of sibling files.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

const ROOMS: [&str; 11] = [
    "app", "cli", "control", "plant", "render", "robot", "scenario", "sim", "sweep", "tune", "ui",
];

/// For every room, the other rooms its source files name as `crate::room`.
fn imports() -> BTreeMap<&'static str, BTreeSet<&'static str>> {
    let mut graph = BTreeMap::new();
    for room in ROOMS {
        let mut used = BTreeSet::new();
        let mut stack = vec![Path::new("src").join(room)];
        while let Some(dir) = stack.pop() {
            for entry in std::fs::read_dir(&dir).unwrap() {
                let path = entry.unwrap().path();
                if path.is_dir() {
                    stack.push(path);
                    continue;
                }
                let text = std::fs::read_to_string(&path).unwrap();
                for other in ROOMS.iter().filter(|r| **r != room) {
                    if text.contains(&format!("crate::{other}"))
                        || text.contains(&format!("skidpad::{other}"))
                    {
                        used.insert(*other);
                    }
                }
            }
        }
        graph.insert(room, used);
    }
    graph
}

#[test]
fn no_two_rooms_import_each_other() {
    let graph = imports();
    for (room, used) in &graph {
        for other in used {
            assert!(
                !graph[other].contains(room),
                "{room} and {other} import each other"
            );
        }
    }
}

#[test]
fn plant_and_control_stay_apart_and_only_app_imports_ui() {
    let graph = imports();
    assert!(!graph["plant"].contains("control"), "plant imports control");
    assert!(!graph["control"].contains("plant"), "control imports plant");
    for (room, used) in &graph {
        if *room != "app" {
            assert!(!used.contains("ui"), "{room} imports ui");
        }
        assert!(
            !used.contains("app") || *room == "cli",
            "{room} imports app"
        );
    }
    assert!(
        graph["scenario"].is_empty(),
        "scenario, the first room, imports {:?}",
        graph["scenario"]
    );
}

/// The code of a file without its comments and its tests: what it imports.
fn code_of(path: &Path) -> String {
    let text = std::fs::read_to_string(path).unwrap();
    let text = text.split("#[cfg(test)]").next().unwrap_or_default();
    text.lines()
        .filter(|l| !l.trim_start().starts_with("//"))
        .collect::<Vec<_>>()
        .join("\n")
}

/// The sibling modules that `code` names through `super::` or `crate::<folder>::`, among `names`.
fn siblings_named(code: &str, folder: &str, names: &BTreeSet<String>) -> BTreeSet<String> {
    let mut found = BTreeSet::new();
    let crate_path = format!("crate::{folder}::");
    for prefix in ["super::", crate_path.as_str()] {
        for (at, _) in code.match_indices(prefix) {
            let rest = &code[at + prefix.len()..];
            // `super::{a, b::c}` names several; `super::a::…` one.
            let body = match rest.strip_prefix('{') {
                Some(group) => group.split('}').next().unwrap_or_default(),
                None => rest,
            };
            for item in body.split(',') {
                let name: String = item
                    .trim()
                    .chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_')
                    .collect();
                if names.contains(&name) {
                    found.insert(name);
                }
                if !rest.starts_with('{') {
                    break;
                }
            }
        }
    }
    found
}

/// Every folder under `src/` with the import graph of its sibling files (mod.rs aside).
fn folders(dir: &Path, graphs: &mut Vec<(String, BTreeMap<String, BTreeSet<String>>)>) {
    let mut files = BTreeMap::new();
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            folders(&path, graphs);
            files.insert(
                path.file_name().unwrap().to_string_lossy().into_owned(),
                path.join("mod.rs"),
            );
        } else if path.extension().is_some_and(|e| e == "rs") && !path.ends_with("mod.rs") {
            files.insert(
                path.file_stem().unwrap().to_string_lossy().into_owned(),
                path,
            );
        }
    }
    let folder = dir
        .strip_prefix("src")
        .unwrap()
        .to_string_lossy()
        .replace('/', "::");
    let names: BTreeSet<String> = files.keys().cloned().collect();
    let graph = files
        .iter()
        .filter(|(_, path)| path.is_file())
        .map(|(name, path)| {
            let mut used = siblings_named(&code_of(path), &folder, &names);
            used.remove(name);
            (name.clone(), used)
        })
        .collect();
    graphs.push((folder, graph));
}

#[test]
fn no_circle_of_files_inside_a_folder() {
    let mut graphs = Vec::new();
    folders(Path::new("src"), &mut graphs);
    assert!(graphs.len() > 10, "found only {} folders", graphs.len());
    for (folder, graph) in &graphs {
        // A circle is a path from a file back to itself: search from each file.
        for start in graph.keys() {
            let mut path = vec![start.clone()];
            let mut stack = vec![(start.clone(), 0usize)];
            let mut seen = BTreeSet::new();
            while let Some((file, depth)) = stack.pop() {
                path.truncate(depth);
                path.push(file.clone());
                for next in &graph[&file] {
                    assert!(
                        next != start,
                        "src/{folder}: the files {} import each other in a circle",
                        path.join(" → ") + " → " + start
                    );
                    if graph.contains_key(next) && seen.insert(next.clone()) {
                        stack.push((next.clone(), depth + 1));
                    }
                }
            }
        }
    }
}

#[test]
fn the_circle_search_finds_a_planted_circle() {
    let names: BTreeSet<String> = ["jobs", "sweep"].map(String::from).into();
    let code = "use super::{chart, jobs::{self, Emit}};\nfn f() { super::sweep::run(); }";
    assert_eq!(
        siblings_named(code, "cli", &names),
        names,
        "both spellings name a sibling"
    );
}
