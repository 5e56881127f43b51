//! `skidpad run`: a headless run at full speed, with a summary and optional CSV and MCAP
//! telemetry; with `--compare`, a second variant of the same scenario and a side-by-side summary.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Context;
use clap::Args;

use skidpad::plant::SolverReport;
use skidpad::scenario::Scenario;
use skidpad::sim::{self, CsvWriter, Divergence, McapWriter, Row, Selection, Sim, Summary};
use skidpad::sweep::{self, Accumulator, Assertion, SweepRow};

use super::interrupt::{self, Signal};
use super::progress::Progress;
use super::{CliError, ScenarioArgs, output, size};

/// Arguments of `skidpad run`.
#[derive(Debug, Args)]
pub struct RunArgs {
    #[command(flatten)]
    scenario: ScenarioArgs,
    /// Write the telemetry table (docs/model.md F) to this CSV file; `-` for standard output (the summary
    /// then goes to standard error).
    #[arg(long, value_name = "FILE")]
    csv: Option<PathBuf>,
    /// Write the telemetry as MCAP (Foxglove, PlotJuggler, rerun) to this file.
    #[arg(long, value_name = "FILE")]
    mcap: Option<PathBuf>,
    /// Keep only these telemetry columns, comma-separated (for example t,x,y,e_pos).
    #[arg(long, value_name = "A,B,...")]
    columns: Option<String>,
    /// Keep every N-th row (the first and the last are always kept).
    #[arg(long, value_name = "N", default_value_t = 1)]
    every: u64,
    /// Run even past the size limits (an hour of simulation, or a 20 GB CSV).
    #[arg(long)]
    force: bool,
    /// Also run a variant with this override (repeat for several); its CSV goes to
    /// FILE.variant.csv, and the summary compares the two.
    #[arg(long, value_name = "KEY=VALUE")]
    compare: Vec<String>,
    /// The RMS and max position errors count from this time on [s] (the start's offset from the
    /// reference is not tracking error); the same as --set metric_from=SECONDS.
    #[arg(long, value_name = "SECONDS", allow_negative_numbers = true)]
    metric_from: Option<f64>,
    /// Print the summary as one JSON object.
    #[arg(long)]
    json: bool,
    /// Fail (exit 1) unless the run's metric holds, e.g. 'rms_e_pos < 0.001' (repeat for
    /// several); metrics: rms_e_pos, max_e_pos, final_e_pos, saturation_pct, max_v_omega,
    /// icr_in_band.
    #[arg(long = "assert", value_name = "EXPR", value_parser = Assertion::parse, conflicts_with = "compare")]
    assert: Vec<Assertion>,
}

/// One finished, diverged or interrupted run.
struct Outcome {
    summary: Summary,
    /// The metrics `--assert` checks.
    metrics: SweepRow,
    wall: f64,
    diverged: Option<Divergence>,
    /// The signal that stopped the run before its end.
    interrupted: Option<Signal>,
    solver: SolverReport,
    /// Rows written to each telemetry file (`--every` keeps fewer than it simulated).
    rows_written: u64,
    /// `--csv -` whose reader closed standard output before the end.
    reader_gone: bool,
}

/// Runs the scenario (and its variant), prints the summary; on divergence the CSV keeps every
/// row up to it and the exit code is 1; on SIGINT or SIGTERM the files are closed whole and the
/// exit code is 130 or 143.
pub fn run(args: &RunArgs) -> Result<(), CliError> {
    let selection = Selection::parse(args.columns.as_deref(), args.every)
        .map_err(|e| CliError::BadInput(anyhow::anyhow!(e)))?;
    let csv_to_stdout = args.csv.as_deref().is_some_and(output::is_stdout);
    if csv_to_stdout && !args.compare.is_empty() {
        return Err(CliError::BadInput(anyhow::anyhow!(
            "--csv -: standard output takes one run; with --compare give a file, whose variant \
             goes to FILE.variant.csv"
        )));
    }
    let outputs = Outputs {
        csv: args.csv.clone(),
        mcap: args.mcap.clone(),
        selection,
    };
    let variant_outputs = Outputs {
        csv: outputs.csv.as_deref().map(variant_path),
        mcap: outputs.mcap.as_deref().map(variant_path),
        selection: outputs.selection.clone(),
    };
    // Standard output needs no check; a file does.
    let csv_file = outputs.csv.clone().filter(|_| !csv_to_stdout);
    let mut files = vec![
        output::File::new(&csv_file, "--csv", "CSV file", &[]),
        output::File::new(&outputs.mcap, "--mcap", "MCAP file", &["mcap"]),
    ];
    if !args.compare.is_empty() {
        files.push(output::File::new(
            &variant_outputs.csv,
            "--csv",
            "variant's CSV file",
            &[],
        ));
        files.push(output::File::new(
            &variant_outputs.mcap,
            "--mcap",
            "variant's MCAP file",
            &["mcap"],
        ));
    }
    output::check_all(&files, &args.scenario.inputs())?;
    let window = ScenarioArgs::metric_window(args.metric_from);
    let scenario = args.scenario.load(&window)?;
    size::RunSize::of(&scenario, args.every).check(args.csv.is_some(), args.force)?;
    let variant = if args.compare.is_empty() {
        None
    } else {
        let overrides: Vec<String> = window.iter().chain(&args.compare).cloned().collect();
        Some(args.scenario.load(&overrides)?)
    };
    interrupt::install()?;
    let base = simulate(&scenario, &outputs)?;
    let Some(variant) = variant.filter(|_| base.interrupted.is_none()) else {
        let report = if args.json {
            vec![summary_json(&scenario.name, &base, &outputs).to_string()]
        } else {
            summary_lines(&scenario.name, &base, &outputs)
        };
        for line in report {
            if csv_to_stdout {
                eprintln!("{line}");
            } else {
                emit!("{line}");
            }
        }
        if let Some(signal) = base.interrupted {
            return Err(stopped(signal, &base, &outputs, scenario.duration));
        }
        if let Some(d) = base.diverged {
            return Err(CliError::Diverged(d));
        }
        return check_assertions(&args.assert, &base.metrics);
    };
    let other = simulate(&variant, &variant_outputs)?;
    if args.json {
        let both = serde_json::json!({
            "compare": args.compare,
            "base": summary_json(&scenario.name, &base, &outputs),
            "variant": summary_json(&variant.name, &other, &variant_outputs),
        });
        emit!("{both}");
    } else {
        print_comparison(&scenario.name, &args.compare, &base, &other);
        let pairs = [
            (&outputs.csv, &variant_outputs.csv),
            (&outputs.mcap, &variant_outputs.mcap),
        ];
        for (a, b) in pairs {
            if let (Some(a), Some(b)) = (a, b) {
                emit!(
                    "telemetry: {} and {} ({} rows each)",
                    a.display(),
                    b.display(),
                    base.rows_written
                );
            }
        }
    }
    if let Some(signal) = other.interrupted {
        return Err(stopped(signal, &other, &variant_outputs, variant.duration));
    }
    match (base.diverged, other.diverged) {
        (Some(d), _) => Err(CliError::Diverged(d)),
        (None, Some(d)) => Err(CliError::DivergedAt(format!(
            "variant ({}) {d}; the base run did not",
            args.compare.join(", ")
        ))),
        _ => Ok(()),
    }
}

/// Checks every `--assert` against the run's metrics: exit 1 naming each that failed, with its
/// value; exit 2 for one whose metric has no value here.
fn check_assertions(assertions: &[Assertion], metrics: &SweepRow) -> Result<(), CliError> {
    let broken = sweep::broken(assertions, metrics)
        .map_err(|no_value| CliError::BadInput(anyhow::anyhow!("{no_value}")))?;
    if broken.is_empty() {
        Ok(())
    } else {
        Err(CliError::AssertionsFailed(broken))
    }
}

/// FILE.csv → FILE.variant.csv (FILE.mcap → FILE.variant.mcap)
fn variant_path(path: &Path) -> PathBuf {
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let extension = path
        .extension()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "csv".into());
    path.with_file_name(format!("{stem}.variant.{extension}"))
}

/// Where a run's telemetry goes, and what of it.
struct Outputs {
    csv: Option<PathBuf>,
    mcap: Option<PathBuf>,
    selection: Selection,
}

/// The open telemetry files of one run.
struct Writers {
    csv: Option<CsvWriter<BufWriter<Box<dyn Write>>>>,
    mcap: Option<McapWriter<BufWriter<File>>>,
    /// The CSV went to standard output and its reader closed it (`--csv - | head`).
    reader_gone: bool,
}

impl Writers {
    fn create(o: &Outputs, scenario: &Scenario) -> Result<Self, CliError> {
        let open = |path: &Path, what: &str| {
            File::create(path)
                .map(BufWriter::new)
                .with_context(|| format!("cannot write the {what} file {}", path.display()))
        };
        let open_csv = |path: &Path| -> anyhow::Result<BufWriter<Box<dyn Write>>> {
            if output::is_stdout(path) {
                return Ok(BufWriter::new(Box::new(std::io::stdout())));
            }
            let file = File::create(path)
                .with_context(|| format!("cannot write the CSV file {}", path.display()))?;
            Ok(BufWriter::new(Box::new(file)))
        };
        let csv = match &o.csv {
            Some(path) => Some(
                CsvWriter::with_selection(open_csv(path)?, o.selection.clone())
                    .context("cannot write the CSV header")?,
            ),
            None => None,
        };
        let mcap = match &o.mcap {
            Some(path) => Some(
                McapWriter::new(open(path, "MCAP")?, scenario, &o.selection)
                    .with_context(|| format!("cannot start the MCAP file {}", path.display()))?,
            ),
            None => None,
        };
        Ok(Self {
            csv,
            mcap,
            reader_gone: false,
        })
    }

    fn write(&mut self, row: &Row) -> anyhow::Result<()> {
        if let Some(w) = self.csv.as_mut()
            && let Err(e) = w.write(row)
        {
            if e.kind() != std::io::ErrorKind::BrokenPipe {
                return Err(e).context("writing the CSV file failed");
            }
            // The reader has what it wanted; the run goes on for its summary.
            self.csv = None;
            self.reader_gone = true;
        }
        if let Some(w) = self.mcap.as_mut() {
            w.write(row).context("writing the MCAP file failed")?;
        }
        Ok(())
    }

    fn finish(&mut self) -> anyhow::Result<()> {
        if let Some(w) = self.csv.as_mut() {
            match w.flush() {
                Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => self.reader_gone = true,
                flushed => flushed.context("cannot flush the CSV file")?,
            }
        }
        if let Some(w) = self.mcap.as_mut() {
            w.finish().context("cannot finish the MCAP file")?;
        }
        Ok(())
    }
}

/// Runs the scenario to its end, to a divergence or to a SIGINT/SIGTERM, whichever comes first,
/// and closes the telemetry files whole in every case.
fn simulate(scenario: &Scenario, outputs: &Outputs) -> Result<Outcome, CliError> {
    let mut writers = Writers::create(outputs, scenario)?;
    let mut sim = Sim::new(scenario);
    let mut metrics = Accumulator::new(scenario);
    let mut progress = Progress::new(sim.total_steps() + 1);
    let mut write_error = None;
    let mut interrupted = None;
    let started = Instant::now();
    let outcome = loop {
        if sim.is_finished() {
            break Ok(());
        }
        if let Some(signal) = interrupt::pending() {
            interrupted = Some(signal);
            break Ok(());
        }
        let row = match sim.step() {
            Ok(row) => row,
            Err(d) => break Err(d),
        };
        metrics.add(&row);
        if write_error.is_none() {
            write_error = writers.write(&row).err();
        }
        progress.update(metrics.summary().rows(), row.t);
    };
    let wall = started.elapsed().as_secs_f64();
    progress.finish();
    if let Some(e) = write_error {
        return Err(e.into());
    }
    writers.finish()?;
    let summary = metrics.summary().clone();
    let diverged = outcome.err();
    Ok(Outcome {
        rows_written: outputs.selection.rows_kept(summary.rows()),
        reader_gone: writers.reader_gone,
        summary,
        metrics: metrics.finish(0, Vec::new(), diverged.clone()),
        wall,
        diverged,
        interrupted,
        solver: sim.solver_report(),
    })
}

/// The error of a run that a signal stopped: where it stopped, and what its files hold.
fn stopped(signal: Signal, o: &Outcome, outputs: &Outputs, duration: f64) -> CliError {
    let files: Vec<String> = outputs
        .csv
        .iter()
        .chain(&outputs.mcap)
        .filter(|p| !output::is_stdout(p))
        .map(|p| p.display().to_string())
        .collect();
    let kept = if files.is_empty() {
        String::new()
    } else {
        format!(
            "; {} closed whole, with the {} rows up to it",
            files.join(" and "),
            o.rows_written
        )
    };
    CliError::Interrupted {
        signal,
        message: format!(
            "stopped by {} at t = {:.3} s of {duration} s simulated{kept}",
            signal.name(),
            o.summary.last_time()
        ),
    }
}

/// The summary of one run, line by line.
fn summary_lines(name: &str, o: &Outcome, outputs: &Outputs) -> Vec<String> {
    let s = &o.summary;
    let simulated = s.last_time();
    let factor = if o.wall > 0.0 {
        simulated / o.wall
    } else {
        f64::INFINITY
    };
    let window = format!("(t ≥ {} s)", s.window_from());
    let mut lines = vec![
        format!(
            "{name}: {simulated:.3} s simulated in {:.3} s wall time ({factor:.0}× real time)",
            o.wall
        ),
        format!("  final position error   {:.4} m", s.final_position_error()),
        format!(
            "  RMS position error     {:.4} m {window}",
            s.rms_position_error()
        ),
        format!(
            "  max position error     {:.4} m {window}",
            s.max_position_error()
        ),
        match s.saturation_percent() {
            Some(p) => format!("  torque saturation      {p:.2} % of steps"),
            None => "  torque saturation      n/a (velocity-driven plant)".to_string(),
        },
        format!(
            "  max |v_x ω|            {:.3} m/s²",
            s.max_velocity_product()
        ),
    ];
    if o.solver.steps > 0 {
        lines.push(format!(
            "  friction solve         {:.2} Newton iterations a step",
            o.solver.iterations as f64 / o.solver.steps as f64
        ));
    }
    if let Some(first) = o.solver.first {
        lines.push(format!(
            "  friction solve         {} steps did not converge (D10), the first at t = {first:.3} s",
            o.solver.unconverged
        ));
    }
    for path in outputs.csv.iter().chain(&outputs.mcap) {
        let written = if o.reader_gone && output::is_stdout(path) {
            "its reader closed standard output before the end".to_string()
        } else {
            format!("{} rows", o.rows_written)
        };
        lines.push(format!(
            "  telemetry              {} ({written})",
            path.display()
        ));
    }
    lines
}

/// The summary of one run as one JSON object, in SI units: the library's, with what this run
/// wrote and whether a signal stopped it.
fn summary_json(name: &str, o: &Outcome, outputs: &Outputs) -> serde_json::Value {
    let mut map = sim::summary_json(name, &o.summary, o.wall, &o.solver, o.diverged.as_ref());
    let written = (outputs.csv.is_some() || outputs.mcap.is_some()).then_some(o.rows_written);
    let path = |p: &Option<PathBuf>| p.as_ref().map(|p| p.display().to_string());
    map.insert("rows_written".into(), written.into());
    map.insert("interrupted".into(), o.interrupted.map(Signal::name).into());
    map.insert("csv".into(), path(&outputs.csv).into());
    map.insert("mcap".into(), path(&outputs.mcap).into());
    serde_json::Value::Object(map)
}

fn print_comparison(name: &str, changes: &[String], a: &Outcome, b: &Outcome) {
    emit!("{name}: base against variant ({})", changes.join(", "));
    emit!("                          {:>12} {:>12}", "base", "variant");
    let row = |label: &str, f: &dyn Fn(&Summary) -> String| {
        emit!("  {label:<22} {:>12} {:>12}", f(&a.summary), f(&b.summary));
    };
    row("simulated [s]", &|s| format!("{:.3}", s.last_time()));
    row("final error [m]", &|s| {
        format!("{:.4}", s.final_position_error())
    });
    row("RMS error [m]", &|s| {
        format!("{:.4}", s.rms_position_error())
    });
    row("max error [m]", &|s| {
        format!("{:.4}", s.max_position_error())
    });
    row("saturation [%]", &|s| {
        s.saturation_percent()
            .map_or("n/a".into(), |p| format!("{p:.2}"))
    });
    row("max |v_x ω| [m/s²]", &|s| {
        format!("{:.3}", s.max_velocity_product())
    });
    for (label, o) in [("base", a), ("variant", b)] {
        if let Some(d) = &o.diverged {
            emit!("  {label} {d}");
        }
    }
}
