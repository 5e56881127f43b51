//! `skidpad run`: a headless run at full speed, with a summary and optional CSV.

use std::fs::File;
use std::io::BufWriter;
use std::path::PathBuf;
use std::time::Instant;

use anyhow::Context;
use clap::Args;

use skidpad::scenario::RobotConfig;
use skidpad::sim::{CsvWriter, Sim, Summary};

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
}

/// Runs the scenario, prints the summary; on divergence the CSV keeps every row up to it.
pub fn run(args: &RunArgs) -> Result<(), CliError> {
    let extra: Vec<String> = args
        .duration
        .map(|d| format!("duration={d}"))
        .into_iter()
        .collect();
    let scenario = args.scenario.load(&extra)?;
    let mut csv = match &args.csv {
        Some(path) => {
            let file = File::create(path)
                .with_context(|| format!("cannot write the CSV file {}", path.display()))?;
            Some(CsvWriter::new(BufWriter::new(file)).context("cannot write the CSV header")?)
        }
        None => None,
    };
    let tau_max = match &scenario.robot {
        RobotConfig::DiffDrive(r) => Some(r.tau_max),
        RobotConfig::SkidSteer(_) => None,
    };
    let mut sim = Sim::new(&scenario);
    let mut summary = Summary::new(tau_max);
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
    print_summary(&scenario.name, &summary, wall);
    if let Some(path) = &args.csv {
        println!(
            "  telemetry              {} ({} rows)",
            path.display(),
            summary.rows()
        );
    }
    outcome.map_err(CliError::Diverged)
}

fn print_summary(name: &str, s: &Summary, wall: f64) {
    let simulated = s.last_time();
    let factor = if wall > 0.0 {
        simulated / wall
    } else {
        f64::INFINITY
    };
    println!(
        "{name}: {simulated:.3} s simulated in {wall:.3} s wall time ({factor:.0}× real time)"
    );
    println!("  final position error   {:.4} m", s.final_position_error());
    println!("  RMS position error     {:.4} m", s.rms_position_error());
    println!("  max position error     {:.4} m", s.max_position_error());
    match s.saturation_percent() {
        Some(p) => println!("  torque saturation      {p:.2} % of steps"),
        None => println!("  torque saturation      n/a (velocity-driven plant)"),
    }
    println!(
        "  max |v_x ω|            {:.3} m/s²",
        s.max_velocity_product()
    );
}
