//! `skidpad run`: a headless run at full speed, with a summary and optional CSV; with
//! `--compare`, a second variant of the same scenario and a side-by-side summary.

use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Context;
use clap::Args;

use skidpad::scenario::Scenario;
use skidpad::sim::{CsvWriter, Divergence, Sim, Summary};

use super::progress::Progress;
use super::{CliError, ScenarioArgs};

/// Arguments of `skidpad run`.
#[derive(Debug, Args)]
pub struct RunArgs {
    #[command(flatten)]
    scenario: ScenarioArgs,
    /// Write the telemetry table (SPEC F) to this CSV file.
    #[arg(long, value_name = "FILE")]
    csv: Option<PathBuf>,
    /// Simulated time [s], overriding the scenario's `duration`.
    #[arg(long, value_name = "SECONDS", allow_negative_numbers = true)]
    duration: Option<f64>,
    /// Also run a variant with this override (repeat for several); its CSV goes to
    /// FILE.variant.csv, and the summary compares the two.
    #[arg(long, value_name = "KEY=VALUE")]
    compare: Vec<String>,
}

/// One finished (or diverged) run.
struct Outcome {
    summary: Summary,
    wall: f64,
    diverged: Option<Divergence>,
}

/// Runs the scenario (and its variant), prints the summary; on divergence the CSV keeps every
/// row up to it and the exit code is 1.
pub fn run(args: &RunArgs) -> Result<(), CliError> {
    let extra: Vec<String> = args
        .duration
        .map(|d| format!("duration={d}"))
        .into_iter()
        .collect();
    let scenario = args.scenario.load(&extra)?;
    let variant = if args.compare.is_empty() {
        None
    } else {
        let overrides: Vec<String> = extra.iter().chain(&args.compare).cloned().collect();
        Some(args.scenario.load(&overrides)?)
    };
    let base = simulate(&scenario, args.csv.as_deref())?;
    let Some(variant) = variant else {
        print_summary(&scenario.name, &base);
        if let Some(path) = &args.csv {
            emit!(
                "  telemetry              {} ({} rows)",
                path.display(),
                base.summary.rows()
            );
        }
        return base.diverged.map_or(Ok(()), |d| Err(CliError::Diverged(d)));
    };
    let variant_csv = args.csv.as_deref().map(variant_path);
    let other = simulate(&variant, variant_csv.as_deref())?;
    print_comparison(&scenario.name, &args.compare, &base, &other);
    if let (Some(a), Some(b)) = (&args.csv, &variant_csv) {
        emit!("telemetry: {} and {}", a.display(), b.display());
    }
    match (base.diverged, other.diverged) {
        (Some(d), _) | (None, Some(d)) => Err(CliError::Diverged(d)),
        _ => Ok(()),
    }
}

/// FILE.csv → FILE.variant.csv
fn variant_path(path: &Path) -> PathBuf {
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!("{stem}.variant.csv"))
}

fn simulate(scenario: &Scenario, csv_path: Option<&Path>) -> Result<Outcome, CliError> {
    let mut csv = match csv_path {
        Some(path) => {
            let file = File::create(path)
                .with_context(|| format!("cannot write the CSV file {}", path.display()))?;
            Some(CsvWriter::new(BufWriter::new(file)).context("cannot write the CSV header")?)
        }
        None => None,
    };
    let mut sim = Sim::new(scenario);
    let mut summary = Summary::for_scenario(scenario);
    let mut progress = Progress::new(sim.total_steps() + 1);
    let mut write_error = None;
    let started = Instant::now();
    let outcome = sim.run(|row| {
        summary.add(row);
        if let Some(w) = csv.as_mut()
            && write_error.is_none()
        {
            write_error = w.write(row).err();
        }
        progress.update(summary.rows(), row.t);
    });
    let wall = started.elapsed().as_secs_f64();
    progress.finish();
    if let Some(w) = csv.as_mut() {
        w.flush().context("cannot flush the CSV file")?;
    }
    if let Some(e) = write_error {
        return Err(anyhow::Error::new(e)
            .context("writing the CSV file failed")
            .into());
    }
    Ok(Outcome {
        summary,
        wall,
        diverged: outcome.err(),
    })
}

fn print_summary(name: &str, o: &Outcome) {
    let s = &o.summary;
    let simulated = s.last_time();
    let factor = if o.wall > 0.0 {
        simulated / o.wall
    } else {
        f64::INFINITY
    };
    emit!(
        "{name}: {simulated:.3} s simulated in {:.3} s wall time ({factor:.0}× real time)",
        o.wall
    );
    emit!("  final position error   {:.4} m", s.final_position_error());
    emit!("  RMS position error     {:.4} m", s.rms_position_error());
    emit!("  max position error     {:.4} m", s.max_position_error());
    match s.saturation_percent() {
        Some(p) => emit!("  torque saturation      {p:.2} % of steps"),
        None => emit!("  torque saturation      n/a (velocity-driven plant)"),
    }
    emit!(
        "  max |v_x ω|            {:.3} m/s²",
        s.max_velocity_product()
    );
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
