//! Output files are checked before any work is done: a run that cannot write its result should
//! fail in a millisecond, not after an hour, and no input is ever truncated by its own output.

use std::fs::OpenOptions;
use std::path::Path;

use anyhow::anyhow;

use super::CliError;

/// Checks that `path`, given with `flag`, can take the `what` (such as "CSV file"): not a folder, in a folder that
/// exists and can be written, with one of `extensions` (any if empty), and not one of `inputs`.
/// Nothing is truncated: an existing file is opened for appending, a new one made and removed.
pub fn check(
    path: &Path,
    flag: &str,
    what: &str,
    extensions: &[&str],
    inputs: &[&Path],
) -> Result<(), CliError> {
    let shown = path.display();
    let fail = |why: String| {
        Err(CliError::BadInput(anyhow!(
            "{flag}: cannot write the {what} {shown}: {why}"
        )))
    };
    if path.is_dir() {
        return fail("it is a folder; give a file name".into());
    }
    if !extensions.is_empty() {
        let extension = path
            .extension()
            .map(|e| e.to_string_lossy().to_lowercase())
            .unwrap_or_default();
        if !extensions.contains(&extension.as_str()) {
            return fail(format!(
                "the file name must end in .{}",
                extensions.join(" or .")
            ));
        }
    }
    let same = |input: &&&Path| match (path.canonicalize(), input.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    };
    if let Some(input) = inputs.iter().find(same) {
        return fail(format!(
            "it is also an input ({}); writing it would destroy it",
            input.display()
        ));
    }
    let parent = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    if !parent.is_dir() {
        return fail(format!("the folder {} does not exist", parent.display()));
    }
    let probe = if path.exists() {
        OpenOptions::new().append(true).open(path).map(drop)
    } else {
        OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(path)
            .map(drop)
            .and_then(|()| std::fs::remove_file(path))
    };
    probe.or_else(|e| fail(e.to_string()))
}
