//! Output files are checked before any work is done: a run that cannot write its result should
//! fail in a millisecond, not after an hour, and no input is ever truncated by its own output.

use std::fs::OpenOptions;
use std::path::{Path, PathBuf};

use anyhow::anyhow;

use super::CliError;

/// Standard output, for `--csv -`.
const STDOUT: &str = "-";

/// True for the path `-`, which names standard output.
pub fn is_stdout(path: &Path) -> bool {
    path == Path::new(STDOUT)
}

/// Checks that `path`, given with `flag`, can take the `what` (such as "CSV file"): not a folder, in a folder that
/// exists and can be written, with one of `extensions` (any if empty), and not one of `inputs`.
/// Nothing is truncated: an existing file is opened for appending, a new one made and removed.
fn check(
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
    if is_stdout(path) {
        return fail(
            "standard output (-) takes only the CSV of `run --csv -` and `replay --csv -`; give a \
             file name"
                .into(),
        );
    }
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
    if let Some(input) = inputs.iter().find(|input| same_file(path, input)) {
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

/// One output a verb is asked to write.
pub struct File<'a> {
    /// Where it goes.
    pub path: &'a Path,
    /// The flag that named it, such as `--csv`.
    pub flag: &'a str,
    /// What it is, such as "CSV file".
    pub what: &'a str,
    /// The file name endings allowed (any if empty).
    pub extensions: &'a [&'a str],
}

impl<'a> File<'a> {
    /// The output `path` of `flag`, if the flag was given; see [`check_all`].
    pub fn new(
        path: &'a Option<PathBuf>,
        flag: &'a str,
        what: &'a str,
        extensions: &'a [&'a str],
    ) -> Option<Self> {
        path.as_deref().map(|path| Self {
            path,
            flag,
            what,
            extensions,
        })
    }
}

/// Checks every output with [`check`] against every input, and that no two outputs are the same
/// file, before any work is done.
pub fn check_all(outputs: &[Option<File<'_>>], inputs: &[&Path]) -> Result<(), CliError> {
    let outputs: Vec<&File<'_>> = outputs.iter().flatten().collect();
    for (i, out) in outputs.iter().enumerate() {
        check(out.path, out.flag, out.what, out.extensions, inputs)?;
        if let Some(other) = outputs[..i].iter().find(|o| same_file(o.path, out.path)) {
            return Err(CliError::BadInput(anyhow!(
                "{}: cannot write the {} {}: the {} ({}) goes there too",
                out.flag,
                out.what,
                out.path.display(),
                other.what,
                other.flag
            )));
        }
    }
    Ok(())
}

/// Whether two paths name the same file: by canonical path where both exist, by their text with
/// the folder made absolute where one does not exist yet.
fn same_file(a: &Path, b: &Path) -> bool {
    let resolve = |p: &Path| {
        p.canonicalize().unwrap_or_else(|_| {
            let parent = p.parent().filter(|d| !d.as_os_str().is_empty());
            let folder = parent
                .unwrap_or(Path::new("."))
                .canonicalize()
                .unwrap_or_else(|_| parent.unwrap_or(Path::new(".")).to_path_buf());
            folder.join(p.file_name().unwrap_or_default())
        })
    };
    resolve(a) == resolve(b)
}

/// Writes a file whole or not at all: `write` fills a temporary file beside `path`, which is
/// then renamed over it, so that a kill mid-write (a signal, a full disk) never leaves a torn
/// file where a reader expects a whole one.
pub fn write_whole(
    path: &Path,
    write: impl FnOnce(&Path) -> anyhow::Result<()>,
) -> anyhow::Result<()> {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    // The temporary name keeps the extension, which the image encoder reads.
    let partial = path
        .with_file_name(format!(".{name}.partial.{}", std::process::id()))
        .with_extension(path.extension().unwrap_or_default());
    let written = write(&partial).and_then(|()| {
        std::fs::rename(&partial, path).map_err(|e| {
            anyhow!(
                "cannot move {} to {}: {e}",
                partial.display(),
                path.display()
            )
        })
    });
    if written.is_err() {
        let _ = std::fs::remove_file(&partial);
    }
    written
}
