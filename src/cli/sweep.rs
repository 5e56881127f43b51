//! `skidpad sweep`: run a grid of parameter values in parallel, or merge shard files.

use std::collections::BTreeSet;
use std::fs::OpenOptions;
use std::io::BufWriter;
use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, anyhow};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};

use skidpad::sweep::{self, Grid, Metric, Provenance, Shard, TableWriter, Vary};

use super::{CliError, ScenarioArgs, output};

/// Arguments of `skidpad sweep`.
#[derive(Debug, Args)]
pub struct SweepArgs {
    /// The scenario (omit with --merge).
    #[arg(required_unless_present = "merge")]
    scenario: Option<String>,
    /// Override a scenario field for every run, e.g. --set controller.kind=computed_torque
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Simulated time of every run [s], overriding the scenario's `duration`.
    #[arg(long, value_name = "SECONDS", allow_negative_numbers = true)]
    duration: Option<f64>,
    /// A varied key: key=start:stop:count (repeat for a grid; the first varies slowest).
    #[arg(long, value_name = "KEY=START:STOP:COUNT", value_parser = Vary::parse)]
    vary: Vec<Vary>,
    /// Run only the K-th of N deterministic slices of the combinations.
    #[arg(long, value_name = "K/N", value_parser = Shard::parse)]
    shard: Option<Shard>,
    /// With --out: keep the rows already in that table and run only the missing combinations.
    #[arg(long, requires = "out", conflicts_with = "merge")]
    resume: bool,
    /// With --merge: join the shards that are there and list the combinations that are not.
    #[arg(long, requires = "merge")]
    allow_partial: bool,
    /// Join these shard CSV files into --out instead of running.
    #[arg(long, num_args = 1.., value_name = "FILE.csv", conflicts_with_all = ["vary", "shard"])]
    merge: Vec<PathBuf>,
    /// Where the table goes (standard output if omitted).
    #[arg(long, value_name = "FILE.csv")]
    out: Option<PathBuf>,
    /// Also draw a chart of --metric against the first varied key into this PNG.
    #[arg(long, value_name = "FILE.png", conflicts_with = "merge")]
    plot: Option<PathBuf>,
    /// The metric the chart shows.
    #[arg(long, value_enum, default_value = "rms_e_pos")]
    metric: Metric,
}

/// Runs or merges.
pub fn sweep(args: &SweepArgs) -> Result<(), CliError> {
    let inputs: Vec<&std::path::Path> = args.merge.iter().map(PathBuf::as_path).collect();
    if let Some(path) = &args.out {
        output::check(path, "--out", "sweep table", &[], &inputs)?;
    }
    if let Some(path) = &args.plot {
        output::check(path, "--plot", "chart", &["png"], &inputs)?;
    }
    if !args.merge.is_empty() {
        return merge(args);
    }
    let name = args.scenario.clone().unwrap_or_default();
    let scenario = ScenarioArgs {
        duration: args.duration,
        ..ScenarioArgs::named(name.clone(), args.set.clone())
    }
    .load(&[])?;
    if args.vary.is_empty() {
        return Err(anyhow!("give at least one --vary key=start:stop:count").into());
    }
    let grid = Grid::new(args.vary.clone()).map_err(|e| anyhow!(e))?;
    let shard = args.shard.unwrap_or(Shard::ALL);
    let provenance = Provenance::new(&scenario, &grid, shard);
    let done = match (&args.out, args.resume) {
        (Some(path), true) if path.exists() => resumed(path, &provenance)?,
        _ => BTreeSet::new(),
    };
    let total = (0..grid.len())
        .filter(|i| shard.contains(*i) && !done.contains(i))
        .count();
    let bar = ProgressBar::new(total as u64);
    bar.set_style(
        ProgressStyle::with_template(
            "{bar:40.cyan/blue} {pos}/{len} runs ({elapsed}, ~{eta} left)",
        )
        .expect("the template is valid"),
    );
    let started = Instant::now();
    // Rows go to the table as they finish: a sweep killed by its time limit keeps them.
    let out: Box<dyn std::io::Write> = match &args.out {
        Some(path) => Box::new(BufWriter::new(
            OpenOptions::new()
                .create(true)
                .append(!done.is_empty())
                .write(true)
                .truncate(done.is_empty())
                .open(path)
                .with_context(|| format!("cannot write the sweep table {}", path.display()))?,
        )),
        None => Box::new(std::io::stdout()),
    };
    let mut table = TableWriter::new(out, &grid, &provenance, done.is_empty())
        .context("writing the sweep table failed")?;
    let mut rows = Vec::new();
    let mut write_error = None;
    sweep::run_streaming(&scenario, &grid, shard, &done, &mut |row| {
        bar.inc(1);
        if write_error.is_none() {
            write_error = table.row(&row).err();
        }
        rows.push(row);
    })?;
    bar.finish_and_clear();
    if let Some(e) = write_error {
        return Err(anyhow!("writing the sweep table failed: {e}").into());
    }
    let wall = started.elapsed().as_secs_f64();
    if let Some(path) = &args.plot {
        plot(path, &grid, &rows, args.metric, &name)?;
    }
    let diverged = rows.iter().filter(|r| r.diverged_at.is_some()).count();
    let kept = if done.is_empty() {
        String::new()
    } else {
        format!(", {} kept from the table", done.len())
    };
    eprintln!(
        "{name}: {} runs (shard {shard} of {} combinations{kept}) in {wall:.2} s, {:.1} runs/s, {diverged} diverged",
        rows.len(),
        grid.len(),
        rows.len() as f64 / wall.max(1e-9)
    );
    Ok(())
}

/// Draws `metric` against the first varied key (one line per value of the other keys' combination)
/// through the offscreen renderer.
fn plot(
    path: &std::path::Path,
    grid: &Grid,
    rows: &[sweep::SweepRow],
    metric: Metric,
    name: &str,
) -> Result<(), CliError> {
    let value = |r: &sweep::SweepRow| metric.of(r);
    let inner = grid.len() / grid.axes[0].values.len();
    let mut lines: Vec<Vec<[f64; 2]>> = vec![Vec::new(); inner.max(1)];
    for r in rows {
        if let Some(v) = value(r).filter(|v| v.is_finite()) {
            lines[r.index % inner.max(1)].push([r.values[0], v]);
        }
    }
    let key = grid.axes[0].key.clone();
    let y_label = format!("{} {}", metric.name(), metric.unit());
    let title = format!("{name}: {} against {key}", metric.name());
    let mut shooter = skidpad::app::Shooter::new()?;
    let image = shooter
        .render_ui([1200, 700], |ui| {
            ui.heading(&title);
            egui_plot::Plot::new("sweep")
                .x_axis_label(key.as_str())
                .y_axis_label(y_label.as_str())
                .legend(egui_plot::Legend::default())
                .show(ui, |p| {
                    for (i, points) in lines.iter().enumerate() {
                        let label = if inner > 1 {
                            format!("combination {}", i + 1)
                        } else {
                            metric.name().to_string()
                        };
                        let color = skidpad::render::palette::SERIES[i % 6];
                        p.line(
                            egui_plot::Line::new(
                                label.clone(),
                                egui_plot::PlotPoints::from(points.clone()),
                            )
                            .color(color)
                            .width(2.5),
                        );
                        p.points(
                            egui_plot::Points::new(
                                label,
                                egui_plot::PlotPoints::from(points.clone()),
                            )
                            .color(color)
                            .radius(4.0),
                        );
                    }
                });
        })
        .map_err(|e| anyhow!("drawing the chart failed: {e}"))?;
    image
        .save(path)
        .with_context(|| format!("cannot write the chart {}", path.display()))?;
    Ok(())
}

/// The combinations already in the table at `path`, which must be of this same sweep and shard.
fn resumed(path: &std::path::Path, provenance: &Provenance) -> Result<BTreeSet<usize>, CliError> {
    let table = sweep::read_rows(path).map_err(|e| anyhow!(e))?;
    let found = table.provenance.ok_or_else(|| {
        anyhow!(
            "--resume: {} has no provenance line, so it cannot be continued",
            path.display()
        )
    })?;
    found
        .same_sweep(provenance)
        .map_err(|why| anyhow!("--resume: {} is another sweep: {why}", path.display()))?;
    if found.shard != provenance.shard {
        return Err(anyhow!(
            "--resume: {} holds shard {}, not {}",
            path.display(),
            found.shard,
            provenance.shard
        )
        .into());
    }
    Ok(table
        .records
        .iter()
        .filter_map(|r| r.first()?.parse().ok())
        .collect())
}

fn merge(args: &SweepArgs) -> Result<(), CliError> {
    let inputs: Vec<&std::path::Path> = args.merge.iter().map(PathBuf::as_path).collect();
    // Every input is read before the output is opened.
    let mut merged = Vec::new();
    let report = sweep::merge(&inputs, &mut merged, args.allow_partial).map_err(|e| anyhow!(e))?;
    match &args.out {
        Some(path) => std::fs::write(path, &merged)
            .with_context(|| format!("cannot write the merged table {}", path.display()))?,
        None => std::io::Write::write_all(&mut std::io::stdout(), &merged)
            .context("writing the merged table failed")?,
    }
    eprintln!("merged {} rows from {} files", report.rows, inputs.len());
    if !report.missing.is_empty() {
        let shown: Vec<String> = report
            .missing
            .iter()
            .take(20)
            .map(usize::to_string)
            .collect();
        let more = report.missing.len().saturating_sub(20);
        eprintln!(
            "warning: {} combinations are missing: {}{}",
            report.missing.len(),
            shown.join(", "),
            if more > 0 {
                format!(" and {more} more")
            } else {
                String::new()
            }
        );
    }
    Ok(())
}
