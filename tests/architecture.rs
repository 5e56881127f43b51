//! The rooms of the library import in one direction: no two folders import each other, `plant`
//! and `control` import neither the other, and `ui` is imported by `app` alone.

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
