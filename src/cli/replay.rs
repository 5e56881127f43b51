//! `skidpad replay`: runs a saved session (scenario, edits, end time) again, bit for bit.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::PathBuf;

use anyhow::Context;
use clap::Args;

use skidpad::sim::CsvWriter;
use skidpad::sim::{Session, SessionRecord};

use super::{CliError, interrupt, output};

/// Arguments of `skidpad replay`.
#[derive(Debug, Args)]
pub struct ReplayArgs {
    /// A session file saved from the window ("Save session").
    session: PathBuf,
    /// Write the replayed telemetry to this CSV file (`-`: standard output, with the summary on
    /// standard error).
    #[arg(long, value_name = "FILE")]
    csv: Option<PathBuf>,
}

/// Replays the session and writes its CSV.
pub fn replay(args: &ReplayArgs) -> Result<(), CliError> {
    let to_stdout = args.csv.as_deref().is_some_and(output::is_stdout);
    let file_out = if to_stdout { &None } else { &args.csv };
    output::check_all(
        &[output::File::new(file_out, "--csv", "CSV file", &[])],
        &[args.session.as_path()],
    )?;
    let origin = args.session.display().to_string();
    let text = std::fs::read_to_string(&args.session)
        .with_context(|| format!("cannot read the session file {origin}"))?;
    let record = SessionRecord::from_toml(&origin, &text)?;
    let session =
        Session::replay_record(&record).map_err(|e| anyhow::anyhow!("session {origin}: {e}"))?;
    let mut stopped = None;
    if let Some(path) = &args.csv {
        interrupt::install()?;
        let sink: Box<dyn Write> = if to_stdout {
            Box::new(std::io::stdout())
        } else {
            Box::new(
                File::create(path)
                    .with_context(|| format!("cannot write the CSV file {}", path.display()))?,
            )
        };
        let mut w = CsvWriter::new(BufWriter::new(sink)).context("cannot write the CSV header")?;
        for (written, row) in session.history().rows().enumerate() {
            if let Some(signal) = interrupt::pending() {
                stopped = Some((signal, row.t, written));
                break;
            }
            w.write(&row).context("writing the CSV file failed")?;
        }
        w.flush().context("cannot flush the CSV file")?;
    }
    if let (Some((signal, t, written)), Some(path)) = (stopped, &args.csv) {
        return Err(CliError::Interrupted {
            signal,
            message: format!(
                "stopped by {} while writing t = {t:.3} s; {} closed whole, with its first \
                 {written} rows",
                signal.name(),
                path.display()
            ),
        });
    }
    let summary = format!(
        "{}: replayed {} edits to t = {:.3} s ({} rows)",
        record.scenario.name,
        record.edits.len(),
        session.time(),
        session.history().len()
    );
    if to_stdout {
        eprintln!("{summary}");
    } else {
        emit!("{summary}");
    }
    Ok(())
}
