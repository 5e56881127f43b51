//! `skidpad snapshots SUITE.toml`: a manifest of screenshot regressions, rendered and compared
//! with their goldens under the policy of skidpad's own (`app::golden`), with a table on the
//! terminal and a JUnit report for CI.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, anyhow};
use clap::Args;
use rayon::prelude::*;
use serde::Deserialize;

use skidpad::app::Shooter;
use skidpad::app::golden::{self, Policy, Verdict};
use skidpad::sim::{Session, Status};

use super::shot::{parse_size, view_override};
use super::{CliError, ScenarioArgs, output};

/// Arguments of `skidpad snapshots`.
#[derive(Debug, Args)]
pub struct SnapshotsArgs {
    /// The manifest: a TOML file of [[snapshot]] entries.
    suite: PathBuf,
    /// Also write the results as JUnit XML, which CI systems read.
    #[arg(long, value_name = "FILE.xml")]
    junit: Option<PathBuf>,
    /// Write every frame as its golden instead of comparing (as UPDATE_SNAPSHOTS=1).
    #[arg(long)]
    update: bool,
}

/// A manifest: its entries, each one frame to compare.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Suite {
    snapshot: Vec<Entry>,
}

/// One entry of a manifest.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Entry {
    /// Its name in the table and the report.
    name: String,
    /// A scenario file (relative to the manifest) or a built-in name.
    scenario: String,
    /// Overrides, as `--set`.
    #[serde(default)]
    sets: Vec<String>,
    /// Simulated time of the frame [s].
    at: f64,
    /// WIDTHxHEIGHT in pixels.
    #[serde(default = "default_size")]
    size: String,
    /// The plots to show (the scenario's view if unset).
    plots: Option<Vec<String>>,
    /// The scene layers to turn on (the scenario's view if unset).
    layers: Option<Vec<String>>,
    /// The golden PNG, relative to the manifest.
    expect: PathBuf,
    /// The per-pixel YIQ threshold (0.6 by default).
    tolerance: Option<f32>,
    /// The failed-pixel budget (20 by default).
    budget: Option<usize>,
}

fn default_size() -> String {
    "1280x720".to_string()
}

/// The outcome of one entry.
#[derive(Debug)]
enum Outcome {
    Match,
    Written,
    Mismatch {
        failed: usize,
        budget: usize,
        diff: PathBuf,
    },
    Failed(String),
}

impl Outcome {
    fn passed(&self) -> bool {
        matches!(self, Self::Match | Self::Written)
    }

    fn text(&self) -> String {
        match self {
            Self::Match => "match".into(),
            Self::Written => "written".into(),
            Self::Mismatch { failed, budget, .. } => format!("MISMATCH ({failed} > {budget} px)"),
            Self::Failed(why) => format!("FAILED: {why}"),
        }
    }
}

/// Reads the manifest, naming the file, the entry and the key of anything wrong in it.
fn read_suite(path: &Path) -> Result<Suite, CliError> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read the manifest {}", path.display()))?;
    let table: toml::Table = text
        .parse()
        .map_err(|e: toml::de::Error| anyhow!("{}: {e}", path.display()))?;
    let suite: Suite =
        serde_path_to_error::deserialize(toml::Value::Table(table)).map_err(|e| {
            anyhow!(
                "{}: {} at {} (keys of an entry: name, scenario, sets, at, size, plots, layers, \
             expect, tolerance, budget)",
                path.display(),
                e.inner(),
                e.path()
            )
        })?;
    if suite.snapshot.is_empty() {
        return Err(anyhow!("{}: no [[snapshot]] entries", path.display()).into());
    }
    // A golden is a PNG: `--update` can then never write over a scenario or the manifest.
    for (i, entry) in suite.snapshot.iter().enumerate() {
        let png = entry
            .expect
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("png"));
        if !png {
            return Err(anyhow!(
                "{}: snapshot[{i}].expect = {:?}: the golden must be a .png file",
                path.display(),
                entry.expect.display().to_string()
            )
            .into());
        }
    }
    Ok(suite)
}

/// `skidpad snapshots`: simulates every entry in parallel, renders and compares each.
pub fn snapshots(args: &SnapshotsArgs) -> Result<(), CliError> {
    let junit = Some(args.junit.clone()).flatten();
    output::check_all(
        &[output::File::new(
            &junit,
            "--junit",
            "JUnit report",
            &["xml"],
        )],
        &[args.suite.as_path()],
    )?;
    let suite = read_suite(&args.suite)?;
    let base = args.suite.parent().unwrap_or(Path::new("."));
    let update = args.update || std::env::var_os("UPDATE_SNAPSHOTS").is_some();
    let started = Instant::now();
    // The entries run in parallel, each worker thread with a GPU device of its own.
    let results: Vec<(&Entry, Outcome, std::time::Duration, String)> = suite
        .snapshot
        .par_iter()
        .map_init(
            || Shooter::new().map_err(|e| e.to_string()),
            |shooter, entry| {
                let clock = Instant::now();
                let (outcome, adapter) = match shooter {
                    Err(why) => (Outcome::Failed(format!("no GPU: {why}")), String::new()),
                    Ok(shooter) => {
                        let outcome = match prepare(entry, base) {
                            Err(why) => Outcome::Failed(why),
                            Ok((mut session, size)) => {
                                compare(shooter, &mut session, size, entry, base, update)
                            }
                        };
                        (outcome, shooter.adapter_name())
                    }
                };
                (entry, outcome, clock.elapsed(), adapter)
            },
        )
        .collect();
    let width = results
        .iter()
        .map(|(e, ..)| e.name.len())
        .max()
        .unwrap_or(4)
        .max(4);
    emit!("{:<width$}  result", "name");
    for (entry, outcome, ..) in &results {
        emit!("{:<width$}  {}", entry.name, outcome.text());
        if let Outcome::Mismatch { diff, .. } = outcome {
            emit!("{:<width$}  the changes: {}", "", diff.display());
        }
    }
    let failed = results.iter().filter(|(_, o, ..)| !o.passed()).count();
    let adapter = results.iter().map(|r| r.3.as_str()).find(|a| !a.is_empty());
    emit!(
        "{} of {} snapshots passed on {} in {:.1} s",
        results.len() - failed,
        results.len(),
        adapter.unwrap_or("no GPU"),
        started.elapsed().as_secs_f64()
    );
    if let Some(path) = &args.junit {
        write_junit(path, &args.suite, &results)?;
    }
    if failed > 0 {
        return Err(CliError::AssertionsFailed(vec![format!(
            "{failed} of {} snapshots failed",
            results.len()
        )]));
    }
    Ok(())
}

/// Loads an entry's scenario and runs it to its time.
fn prepare(entry: &Entry, base: &Path) -> Result<(Session, [u32; 2]), String> {
    let size = parse_size(&entry.size)?;
    let file = base.join(&entry.scenario);
    let scenario = if file.is_file() {
        file.to_string_lossy().into_owned()
    } else {
        entry.scenario.clone()
    };
    let view: Vec<String> = [("plots", &entry.plots), ("layers", &entry.layers)]
        .into_iter()
        .filter_map(|(key, list)| list.as_ref().map(|l| view_override(key, &l.join(","))))
        .collect();
    let s = ScenarioArgs::named(scenario, entry.sets.clone())
        .load(&view)
        .map_err(|e| match e {
            CliError::BadInput(e) => format!("{e:#}"),
            _ => "the scenario does not load".to_string(),
        })?;
    if !(0.0..=s.duration).contains(&entry.at) {
        return Err(format!(
            "at = {} s is outside the run (0 to {} s)",
            entry.at, s.duration
        ));
    }
    let mut session = Session::new(s);
    session.run_until(entry.at);
    if let Status::Diverged(why) = &session.status {
        return Err(format!("the simulation {why}"));
    }
    Ok((session, size))
}

/// Renders a prepared entry and compares it with (or writes) its golden.
fn compare(
    shooter: &mut Shooter,
    session: &mut Session,
    size: [u32; 2],
    entry: &Entry,
    base: &Path,
    update: bool,
) -> Outcome {
    let golden = base.join(&entry.expect);
    let image = match shooter.render(session, size, true) {
        Ok(image) => image,
        Err(e) => return Outcome::Failed(format!("rendering failed: {e}")),
    };
    if update {
        let written = output::write_whole(&golden, |tmp| {
            image
                .save(tmp)
                .with_context(|| format!("cannot write {}", golden.display()))
        });
        return match written {
            Ok(()) => Outcome::Written,
            Err(e) => Outcome::Failed(format!("{e:#}")),
        };
    }
    if !golden.is_file() {
        return Outcome::Failed(format!(
            "no golden {}; write it with --update",
            golden.display()
        ));
    }
    let policy = Policy {
        threshold: entry.tolerance.unwrap_or(Policy::DEFAULT_THRESHOLD),
        budget: entry.budget.unwrap_or(Policy::DEFAULT_BUDGET),
    };
    match golden::compare(&image, &golden, policy) {
        Ok(Verdict::Match) => Outcome::Match,
        Ok(Verdict::Mismatch { failed, diff }) => Outcome::Mismatch {
            failed,
            budget: policy.budget,
            diff,
        },
        Ok(Verdict::SizeMismatch { expected, actual }) => Outcome::Failed(format!(
            "the golden is {}×{}, the frame {}×{}",
            expected.0, expected.1, actual.0, actual.1
        )),
        Err(e) => Outcome::Failed(e),
    }
}

/// Writes the results as one JUnit test suite, a test case per entry.
fn write_junit(
    path: &Path,
    suite_path: &Path,
    results: &[(&Entry, Outcome, std::time::Duration, String)],
) -> Result<(), CliError> {
    use quick_junit::{NonSuccessKind, Report, TestCase, TestCaseStatus, TestSuite};
    let mut suite = TestSuite::new(suite_path.display().to_string());
    for (entry, outcome, time, _) in results {
        let status = if outcome.passed() {
            TestCaseStatus::success()
        } else {
            let mut status = TestCaseStatus::non_success(NonSuccessKind::Failure);
            status.set_message(outcome.text());
            status
        };
        let mut case = TestCase::new(entry.name.clone(), status);
        case.set_time(*time);
        suite.add_test_case(case);
    }
    let mut report = Report::new("skidpad snapshots");
    report.add_test_suite(suite);
    output::write_whole(path, |tmp| {
        let file = std::fs::File::create(tmp)
            .with_context(|| format!("cannot write the JUnit report {}", path.display()))?;
        report
            .serialize(std::io::BufWriter::new(file))
            .map_err(|e| anyhow!("cannot write the JUnit report {}: {e}", path.display()))
    })?;
    Ok(())
}
