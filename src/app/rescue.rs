//! What the window saves when it must close before the user could: a signal (Ctrl-C in its
//! terminal, SIGTERM) or a lost GPU device. The session record, which `skidpad replay` runs again
//! bit for bit, goes to a fresh file in the working directory; edits still waiting for a reset
//! are not in that record, so the scenario with them is saved beside it. No file is overwritten.

use std::path::{Path, PathBuf};

use crate::sim::Session;

/// Saves `session` in `dir` as `NAME.rescued.session.toml` (and `NAME.rescued.toml` where edits
/// wait for a reset), numbering the name (`NAME.rescued-2…`) past files that exist. Returns the
/// files written, or why nothing could be.
pub fn rescue(session: &Session, dir: &Path) -> Result<Vec<PathBuf>, String> {
    let record = session.record().to_toml()?;
    let scenario = if session.reset_needed {
        Some(session.scenario_toml().map_err(|e| e.to_string())?)
    } else {
        None
    };
    let stem = file_stem(&session.scenario.name);
    for n in 1..1000 {
        let tag = if n == 1 {
            "rescued".to_string()
        } else {
            format!("rescued-{n}")
        };
        let session_path = dir.join(format!("{stem}.{tag}.session.toml"));
        let scenario_path = dir.join(format!("{stem}.{tag}.toml"));
        if session_path.exists() || scenario_path.exists() {
            continue;
        }
        let mut written = vec![write_new(&session_path, &record)?];
        if let Some(text) = &scenario {
            written.push(write_new(&scenario_path, text)?);
        }
        return Ok(written);
    }
    Err(format!(
        "{} holds 999 rescued sessions of {stem} already",
        dir.display()
    ))
}

/// A scenario's name as a file name: letters, digits, '-' and '_' kept, anything else '_'.
fn file_stem(name: &str) -> String {
    let stem: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect();
    if stem.is_empty() {
        "session".into()
    } else {
        stem
    }
}

/// Writes `text` to `path`, which must not exist yet (another process may have made it since).
fn write_new(path: &Path, text: &str) -> Result<PathBuf, String> {
    use std::io::Write;
    let mut file = std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(path)
        .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    file.write_all(text.as_bytes())
        .and_then(|()| file.sync_all())
        .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    Ok(path.to_path_buf())
}

/// One line for the user: where the session went and how to run it again, or why it is lost.
pub fn describe(session: &Session, saved: &Result<Vec<PathBuf>, String>) -> String {
    let t = session.time();
    match saved {
        Ok(files) => {
            let mut text = match session.user_law() {
                None => format!(
                    "the session (t = {t:.3} s) is saved in {0}; `skidpad replay {0}` runs it \
                     again",
                    files[0].display()
                ),
                // The user's law lives in the user's code, and the record cannot hold it.
                Some(_) => format!(
                    "the session (t = {t:.3} s) is saved in {}: the scenario and its edits, \
                     without your controller",
                    files[0].display()
                ),
            };
            if let Some(scenario) = files.get(1) {
                text.push_str(&format!(
                    ", and {} holds the edits that waited for a reset",
                    scenario.display()
                ));
            }
            text
        }
        Err(why) => format!("the session (t = {t:.3} s) could not be saved: {why}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario;

    #[test]
    fn edits_waiting_for_a_reset_are_saved_beside_the_record_and_nothing_is_overwritten() {
        let dir = std::env::temp_dir().join(format!("skidpad-rescue-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let mut session = Session::new(scenario::load("seed000_s0", &[]).unwrap());
        session.run_until(0.2);
        let first = rescue(&session, &dir).unwrap();
        assert_eq!(first, [dir.join("seed000_s0.rescued.session.toml")]);
        // robot.mc needs a reset: the record cannot hold it, so the scenario is saved too.
        session.edit("robot.mc=20.0".into());
        session.run_until(0.3);
        assert!(session.reset_needed);
        let second = rescue(&session, &dir).unwrap();
        assert_eq!(
            second,
            [
                dir.join("seed000_s0.rescued-2.session.toml"),
                dir.join("seed000_s0.rescued-2.toml")
            ]
        );
        let scenario_text = std::fs::read_to_string(&second[1]).unwrap();
        assert!(scenario_text.contains("mc = 20.0"), "{scenario_text}");
        let record = std::fs::read_to_string(&first[0]).unwrap();
        assert!(
            record.contains("until = 0.2"),
            "the first file stays: {record}"
        );
        assert!(describe(&session, &Ok(second)).contains("waited for a reset"));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
