//! Every `skidpad` command in the README and the user guide runs, as written, and exits 0: each
//! `sh` block's commands (continuation lines joined) are run by bash in a folder of their page's
//! own, in order, so that a later command finds the files an earlier one wrote. Synopses with
//! placeholders are `text` blocks; `skidpad` and `skidpad open` (the window) are tested by the
//! window tests, and other programs (cargo, pip, bash) by CI itself.
//!
//! The README's picture is also checked against what its command draws.

use std::path::{Path, PathBuf};
use std::process::Command;

/// The pages whose commands a user copies.
fn pages() -> Vec<PathBuf> {
    let mut pages = vec![PathBuf::from("README.md"), PathBuf::from("docs/web.md")];
    let mut guide: Vec<PathBuf> = std::fs::read_dir("docs/guide")
        .expect("docs/guide exists")
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    guide.sort();
    pages.extend(guide);
    pages
}

/// The shell commands of a page's `sh` blocks, continuation lines joined.
fn commands(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut in_sh = false;
    let mut current = String::new();
    for line in text.lines() {
        let fence = line.trim_start();
        if fence.starts_with("```") {
            in_sh = !in_sh && fence.trim_start_matches('`').trim() == "sh";
            continue;
        }
        if !in_sh {
            continue;
        }
        match line.trim_end().strip_suffix('\\') {
            Some(head) => {
                current.push_str(head);
                current.push(' ');
            }
            None => {
                current.push_str(line);
                out.push(std::mem::take(&mut current).trim().to_string());
            }
        }
    }
    out
}

/// The command's program, past `NAME=value` assignments.
fn program(command: &str) -> &str {
    command
        .split_whitespace()
        .find(|w| !w.contains('='))
        .unwrap_or_default()
}

/// True for a command this test runs: skidpad's, except the window.
fn runs_here(command: &str) -> bool {
    let words: Vec<&str> = command
        .split_whitespace()
        .skip_while(|w| w.contains('='))
        .collect();
    matches!(words.first(), Some(p) if p.ends_with("skidpad"))
        && !matches!(words.get(1), None | Some(&"open") | Some(&"#"))
}

/// A folder for one page, with what its commands expect to find: a user's scenario and the
/// folders its outputs go to.
fn workdir(page: &Path) -> PathBuf {
    let name = page.file_stem().unwrap().to_string_lossy().into_owned();
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("guide_{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    for sub in ["goldens", "docs/images", "ci"] {
        std::fs::create_dir_all(dir.join(sub)).unwrap();
    }
    let mine = skidpad::scenario::builtin_source("ellipse_ice").unwrap();
    std::fs::write(dir.join("my_robot.toml"), mine).unwrap();
    dir
}

fn run(command: &str, dir: &Path) -> std::process::Output {
    let bin = Path::new(env!("CARGO_BIN_EXE_skidpad"));
    let path = format!(
        "{}:{}",
        bin.parent().unwrap().display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let command = command.replace("target/release/skidpad", "skidpad");
    Command::new("bash")
        .args(["-c", &format!("set -o pipefail; {command}")])
        .current_dir(dir)
        .env("PATH", path)
        .env("WGPU_BACKEND", "vulkan")
        .env_remove("UPDATE_SNAPSHOTS")
        .output()
        .expect("bash runs")
}

#[test]
fn the_command_search_reads_blocks_as_a_user_copies_them() {
    let text = "```text\nskidpad run SCENARIO\n```\n```sh\nskidpad sweep a \\\n  --vary b=1:2:2\n\
                cargo build\nA=1 skidpad run x # note\nskidpad\n```\n";
    let found = commands(text);
    assert_eq!(found[0], "skidpad sweep a    --vary b=1:2:2");
    assert_eq!(program(&found[2]), "skidpad");
    let run: Vec<&String> = found.iter().filter(|c| runs_here(c)).collect();
    assert_eq!(run.len(), 2, "{found:?}");
}

#[test]
fn every_command_of_the_readme_and_the_guide_runs() {
    let mut ran = 0;
    let mut failures = Vec::new();
    for page in pages() {
        let text = std::fs::read_to_string(&page).unwrap();
        let dir = workdir(&page);
        for command in commands(&text).into_iter().filter(|c| runs_here(c)) {
            let out = run(&command, &dir);
            ran += 1;
            if !out.status.success() {
                failures.push(format!(
                    "{}: `{command}` exited {:?}:\n{}",
                    page.display(),
                    out.status.code(),
                    String::from_utf8_lossy(&out.stderr)
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
    assert!(
        ran >= 20,
        "only {ran} commands found: is the block language still `sh`?"
    );
}

#[test]
fn the_readme_picture_is_what_its_command_draws() {
    let readme = std::fs::read_to_string("README.md").unwrap();
    let command = commands(&readme)
        .into_iter()
        .find(|c| c.contains("docs/images/window.png"))
        .expect("the README gives the command that draws its picture");
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("guide_picture");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("docs/images")).unwrap();
    let out = run(&command, &dir);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    std::fs::copy("docs/images/window.png", dir.join("golden.png")).unwrap();
    let out = run(
        "skidpad compare docs/images/window.png --expect golden.png",
        &dir,
    );
    assert!(
        out.status.success(),
        "docs/images/window.png is not what `{command}` draws now (run it to update the \
         picture):\n{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}
