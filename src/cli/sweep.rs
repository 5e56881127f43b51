//! `skidpad sweep`: run a grid of parameter values in parallel, or merge shard files.

use std::collections::BTreeSet;
use std::fs::OpenOptions;
use std::io::BufWriter;
use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, anyhow};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};

use skidpad::sweep::{
    self, Assertion, Grid, Metric, Provenance, Shard, SweepRow, TableWriter, Vary,
};

use super::chart::{self, Chart};
use super::jobs::{self, Emit, Job};
use super::{CliError, ScenarioArgs, interrupt, output};

/// Arguments of `skidpad sweep`.
#[derive(Debug, Args)]
pub struct SweepArgs {
    /// The scenario (omit with --merge, whose tables name theirs).
    #[arg(required_unless_present = "merge", conflicts_with = "merge")]
    scenario: Option<String>,
    /// Override a scenario field for every run, e.g. --set controller.kind=computed_torque
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// The error metrics count from this time on [s] (the same as --set metric_from=SECONDS).
    #[arg(long, value_name = "SECONDS", allow_negative_numbers = true)]
    metric_from: Option<f64>,
    /// Simulated time of every run [s], overriding the scenario's `duration`.
    #[arg(long, value_name = "SECONDS", allow_negative_numbers = true)]
    duration: Option<f64>,
    /// A varied key: KEY=START:STOP:COUNT (evenly spaced), KEY=START:STOP:COUNT:log
    /// (geometric) or KEY=V1,V2,… (these values); repeat for a grid, the first varies slowest.
    #[arg(long, value_name = "KEY=START:STOP:COUNT[:log]|KEY=V1,V2,…", value_parser = Vary::parse)]
    vary: Vec<Vary>,
    /// Run only the K-th of N deterministic slices of the combinations; `auto` reads them from a
    /// Slurm job array or an indexed Kubernetes Job (with --shards N).
    #[arg(long, value_name = "K/N|auto", value_parser = parse_shard)]
    shard: Option<ShardArg>,
    /// The number of slices: for --shard auto under a Kubernetes indexed Job, and for --emit.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=100_000))]
    shards: Option<u32>,
    /// Print a job script that runs this sweep in --shards slices on a cluster and merges them,
    /// instead of running it: `slurm` (an sbatch array and a merge job after it) or `parallel`
    /// (a GNU parallel line).
    #[arg(long, value_enum, requires = "shards", conflicts_with_all = ["merge", "shard", "resume"])]
    emit: Option<Emit>,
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
    /// Draw the chart's value axis on a logarithmic scale.
    #[arg(long, requires = "plot")]
    log_y: bool,
    /// The metric the chart shows.
    #[arg(long, value_enum, default_value = "rms_e_pos")]
    metric: Metric,
    /// Fail (exit 1) unless every run's metric holds, e.g. 'rms_e_pos < 0.01' (repeat for
    /// several); the runs that fail are listed.
    #[arg(long = "assert", value_name = "EXPR", value_parser = Assertion::parse, conflicts_with = "merge")]
    assert: Vec<Assertion>,
}

/// `--shard`: a fixed slice, or `auto` from the scheduler's variables.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ShardArg {
    /// `--shard K/N`.
    Fixed(Shard),
    /// `--shard auto`.
    Auto,
}

fn parse_shard(text: &str) -> Result<ShardArg, String> {
    if text.trim() == "auto" {
        Ok(ShardArg::Auto)
    } else {
        Shard::parse(text)
            .map(ShardArg::Fixed)
            .map_err(|e| format!("{e}, or auto"))
    }
}

/// The shard to run and, for `--shard auto`, where it came from.
fn resolve_shard(args: &SweepArgs) -> Result<(Shard, Option<String>), CliError> {
    match args.shard {
        None => Ok((Shard::ALL, None)),
        Some(ShardArg::Fixed(shard)) => Ok((shard, None)),
        Some(ShardArg::Auto) => {
            let env = |name: &str| std::env::var(name).ok();
            let shards = args.shards.map(|n| n as usize);
            let (shard, from) = Shard::from_scheduler(&env, shards).map_err(|e| anyhow!(e))?;
            Ok((shard, Some(from)))
        }
    }
}

/// Runs or merges.
pub fn sweep(args: &SweepArgs) -> Result<(), CliError> {
    let name = args.scenario.clone().unwrap_or_default();
    let scenario_args = ScenarioArgs {
        duration: args.duration,
        ..ScenarioArgs::named(name.clone(), args.set.clone())
    };
    let inputs: Vec<&std::path::Path> = args
        .merge
        .iter()
        .map(PathBuf::as_path)
        .chain(scenario_args.inputs())
        .collect();
    output::check_all(
        &[
            output::File::new(&args.out, "--out", "sweep table", &[]),
            output::File::new(&args.plot, "--plot", "chart", &["png"]),
        ],
        &inputs,
    )?;
    if !args.merge.is_empty() {
        return merge(args);
    }
    if args.vary.is_empty() {
        return Err(anyhow!("give at least one --vary: {}", sweep::VARY_FORMS).into());
    }
    refuse_fixed_and_varied(args)?;
    let window = ScenarioArgs::metric_window(args.metric_from);
    let scenario = scenario_args.load(&window)?;
    let grid = Grid::new(args.vary.clone()).map_err(|e| anyhow!(e))?;
    if let Some(emit) = args.emit {
        let job = Job {
            scenario: &name,
            set: &args.set,
            duration: args.duration,
            metric_from: args.metric_from,
            vary: args.vary.iter().map(|v| v.spec.as_str()).collect(),
            out: args.out.as_deref(),
            shards: args.shards.unwrap_or(1),
        };
        emit!("{}", jobs::script(emit, &job));
        return Ok(());
    }
    let (shard, shard_from) = resolve_shard(args)?;
    let provenance = match shard_from {
        Some(from) => Provenance::new(&scenario, &grid, shard).with_shard_from(from),
        None => Provenance::new(&scenario, &grid, shard),
    };
    let done = match (&args.out, args.resume) {
        (Some(path), true) if path.exists() => resumed(path, &provenance)?,
        _ => BTreeSet::new(),
    };
    // Every combination is validated before the table is opened: a bad value leaves no file.
    let jobs = sweep::plan(&scenario, &grid, shard, &done)?;
    let total = jobs.len();
    let bar = ProgressBar::new(total as u64);
    bar.set_style(
        ProgressStyle::with_template(
            "{bar:40.cyan/blue} {pos}/{len} runs ({elapsed}, ~{eta} left)",
        )
        .expect("the template is valid"),
    );
    let started = Instant::now();
    interrupt::install()?;
    // Rows go to the table as they finish: a sweep stopped by a signal keeps them.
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
    let stop = || interrupt::pending().is_some();
    sweep::run_jobs(jobs, &stop, &mut |row| {
        bar.inc(1);
        if write_error.is_none() {
            write_error = table.row(&row).err();
        }
        rows.push(row);
    });
    bar.finish_and_clear();
    if let Some(e) = write_error {
        return Err(anyhow!("writing the sweep table failed: {e}").into());
    }
    if let Some(signal) = interrupt::pending() {
        let resume = match &args.out {
            Some(path) => format!(
                "; {} holds them, and --resume runs the {} left",
                path.display(),
                total - rows.len()
            ),
            None => String::new(),
        };
        return Err(CliError::Interrupted {
            signal,
            message: format!(
                "stopped by {} after {} of {total} runs{resume}",
                signal.name(),
                rows.len()
            ),
        });
    }
    let wall = started.elapsed().as_secs_f64();
    if let Some(path) = &args.plot {
        let key = &grid.axes[0].key;
        let chart = Chart {
            title: format!("{name}: {} against {key}", args.metric.name()),
            x_label: chart::key_label(key),
            metric: args.metric,
            series: chart::from_rows(&grid, &rows, args.metric, "").map_err(|e| anyhow!(e))?,
            log_y: args.log_y,
        };
        for line in chart::render(&chart, path)? {
            eprintln!("{line}");
        }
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
    check_rows(&args.assert, &grid, &rows)
}

/// Checks every `--assert` against every run: exit 1 listing the runs that fail (a diverged run
/// fails every assertion), exit 2 for a metric with no value in this sweep.
fn check_rows(assertions: &[Assertion], grid: &Grid, rows: &[SweepRow]) -> Result<(), CliError> {
    if assertions.is_empty() {
        return Ok(());
    }
    let mut failed = Vec::new();
    for row in rows {
        let values: Vec<String> = grid
            .axes
            .iter()
            .zip(&row.values)
            .map(|(axis, v)| format!("{}={v}", axis.key))
            .collect();
        let run = format!("run {} ({})", row.index, values.join(", "));
        if let Some(t) = row.diverged_at {
            failed.push(format!(
                "{run}: diverged at t = {t} s, so no assertion holds"
            ));
            continue;
        }
        let broken = sweep::broken(assertions, row).map_err(|no_value| anyhow!("{no_value}"))?;
        failed.extend(broken.into_iter().map(|b| format!("{run}: {b}")));
    }
    if failed.is_empty() {
        Ok(())
    } else {
        Err(CliError::AssertionsFailed(failed))
    }
}

/// A key both fixed with `--set` (or `--duration`, `--metric-from`) and varied with `--vary`
/// would lose its fixed value without a word: refuse it.
fn refuse_fixed_and_varied(args: &SweepArgs) -> Result<(), CliError> {
    let fixed: Vec<(String, &str)> = args
        .set
        .iter()
        .filter_map(|s| {
            s.split_once('=')
                .map(|(k, _)| (k.trim().to_string(), "--set"))
        })
        .chain(
            args.duration
                .map(|_| ("duration".to_string(), "--duration")),
        )
        .chain(
            args.metric_from
                .map(|_| ("metric_from".to_string(), "--metric-from")),
        )
        .collect();
    for vary in &args.vary {
        if let Some((key, flag)) = fixed.iter().find(|(k, _)| *k == vary.key) {
            return Err(anyhow!(
                "--vary {}: {key} is also fixed by {flag}; give it one of the two",
                vary.spec
            )
            .into());
        }
    }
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

/// Arguments of `skidpad plot`.
#[derive(Debug, Args)]
pub struct PlotArgs {
    /// Sweep tables (from `skidpad sweep --out`) to draw on one chart.
    #[arg(required = true, num_args = 1.., value_name = "FILE.csv")]
    tables: Vec<PathBuf>,
    /// The metric to draw.
    #[arg(long, value_enum, default_value = "rms_e_pos")]
    metric: Metric,
    /// The PNG file to write.
    #[arg(long, value_name = "FILE.png")]
    out: PathBuf,
    /// Draw the value axis on a logarithmic scale.
    #[arg(long)]
    log_y: bool,
}

/// `skidpad plot`: overlays existing sweep tables, which must vary the same first key.
pub fn plot(args: &PlotArgs) -> Result<(), CliError> {
    let inputs: Vec<&std::path::Path> = args.tables.iter().map(PathBuf::as_path).collect();
    let out = Some(args.out.clone());
    output::check_all(
        &[output::File::new(&out, "--out", "chart", &["png"])],
        &inputs,
    )?;
    let mut series = Vec::new();
    let mut first_key: Option<String> = None;
    for path in &args.tables {
        let table = sweep::read_rows(path).map_err(|e| anyhow!(e))?;
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let (key, lines) = chart::from_table(&table, args.metric, &name).map_err(|e| anyhow!(e))?;
        match &first_key {
            Some(k) if *k != key => {
                return Err(anyhow!(
                    "{}: it varies {key} first, the first table varies {k}: one chart needs one x axis",
                    path.display()
                )
                .into());
            }
            Some(_) => {}
            None => first_key = Some(key),
        }
        series.extend(lines);
    }
    let key = first_key.unwrap_or_default();
    let chart = Chart {
        title: format!("{} against {key}", args.metric.name()),
        x_label: chart::key_label(&key),
        metric: args.metric,
        series,
        log_y: args.log_y,
    };
    for line in chart::render(&chart, &args.out)? {
        eprintln!("{line}");
    }
    emit!("wrote {}", args.out.display());
    Ok(())
}
