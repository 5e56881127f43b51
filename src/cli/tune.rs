//! `skidpad tune`: gains that hold across conditions (docs/model.md L), written as a scenario.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, anyhow};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};

use skidpad::sweep::Metric;
use skidpad::tune::{
    Aggregate, Conditions, Knob, Objective, Optimiser, Outcome, Over, Settings, Space, search,
};

use super::chart::{self, Chart, ChartPoint, ChartSeries};
use super::{CliError, ScenarioArgs, interrupt, output};

/// Arguments of `skidpad tune`.
#[derive(Debug, Args)]
pub struct TuneArgs {
    #[command(flatten)]
    scenario: ScenarioArgs,
    /// A searched key and its box: KEY=LO:HI, or KEY=LO:HI:log for a logarithmic coordinate
    /// (repeat for several). A vector key moves all its elements; key[i] moves one.
    #[arg(long = "param", value_name = "KEY=LO:HI[:log]", value_parser = Knob::parse, required = true)]
    params: Vec<Knob>,
    /// A condition axis: KEY=v1,v2,… (repeat; every candidate runs their cartesian product,
    /// with the same values and seeds).
    #[arg(long = "over", value_name = "KEY=v1,v2,…", value_parser = Over::parse)]
    over: Vec<Over>,
    /// The metric of one run, minimised.
    #[arg(long, value_enum, default_value = "rms_e_pos")]
    metric: Metric,
    /// The error metrics count from this time on [s] (the same as --set metric_from=SECONDS).
    #[arg(long, value_name = "SECONDS", allow_negative_numbers = true)]
    metric_from: Option<f64>,
    /// How the conditions combine: mean, max (the worst case) or cvar:F (the mean of the worst
    /// fraction F).
    #[arg(long, value_name = "mean|max|cvar:F", value_parser = Aggregate::parse, default_value = "mean")]
    aggregate: Aggregate,
    /// How many candidates to score (each runs every condition).
    #[arg(long, value_name = "N", default_value_t = 100, value_parser = clap::value_parser!(u32).range(1..=100_000))]
    budget: u32,
    /// Seed of the optimiser's random numbers (restarts, the swarm).
    #[arg(long, value_name = "S", default_value_t = 0)]
    seed: u64,
    /// The optimiser.
    #[arg(long, value_enum, default_value = "nelder-mead")]
    optimiser: Optimiser,
    /// The tuned scenario (TOML) to write.
    #[arg(long, value_name = "tuned.toml")]
    out: PathBuf,
    /// Also write the per-condition table of the start and the tuned gains.
    #[arg(long, value_name = "T.csv")]
    report: Option<PathBuf>,
    /// Also draw the best aggregate against the candidates scored.
    #[arg(long, value_name = "C.png")]
    chart: Option<PathBuf>,
}

/// Runs the search and writes what it found.
pub fn tune(args: &TuneArgs) -> Result<(), CliError> {
    let out = Some(args.out.clone());
    output::check_all(
        &[
            output::File::new(&out, "--out", "tuned scenario", &["toml"]),
            output::File::new(&args.report, "--report", "report", &["csv"]),
            output::File::new(&args.chart, "--chart", "chart", &["png"]),
        ],
        &args.scenario.inputs(),
    )?;
    if args.metric == Metric::IcrInBand {
        return Err(anyhow!(
            "--metric icr_in_band is a share to maximise; tune minimises: allowed rms_e_pos, \
             max_e_pos, final_e_pos, saturation_pct, max_v_omega"
        )
        .into());
    }
    refuse_twice(args)?;
    let base = args
        .scenario
        .load(&ScenarioArgs::metric_window(args.metric_from))?;
    let space = Space::new(args.params.clone(), &base)?;
    let conditions = Conditions::new(args.over.clone()).map_err(|e| anyhow!(e))?;
    let objective = Objective::new(
        base,
        space,
        conditions.overrides(),
        args.metric,
        args.aggregate,
    )?;
    let settings = Settings {
        optimiser: args.optimiser,
        budget: args.budget as usize,
        seed: args.seed,
        params: args.params.iter().map(|k| k.spec.clone()).collect(),
        over: args
            .over
            .iter()
            .map(|o| format!("{}={}", o.key, o.values.join(",")))
            .collect(),
    };
    let unit = args.metric.unit().trim_matches(['[', ']']);
    let bar = ProgressBar::new(settings.budget as u64);
    bar.set_style(
        ProgressStyle::with_template(
            "{bar:40.cyan/blue} {pos}/{len} candidates ({elapsed}, ~{eta} left) {msg}",
        )
        .expect("the template is valid"),
    );
    interrupt::install()?;
    let started = Instant::now();
    let on_progress = |p: skidpad::tune::Progress| {
        bar.set_position(p.evaluations as u64);
        bar.set_message(format!("best {} {}", short(p.best), unit));
    };
    let stop = || interrupt::pending().is_some();
    let candidates = search(
        &objective,
        settings.optimiser,
        settings.budget,
        settings.seed,
        &on_progress,
        &stop,
    );
    bar.finish_and_clear();
    let wall = started.elapsed().as_secs_f64();
    let scored = candidates.len();
    let runs: usize = scored * objective.conditions.len();
    let diverged: usize = candidates.iter().map(|c| c.diverged).sum();
    let Some(outcome) = Outcome::of(candidates) else {
        return Err(CliError::DivergedAt(format!(
            "every one of the {scored} candidates diverged in some condition ({diverged} of \
             {runs} runs): widen or move the box"
        )));
    };
    // What was found is written even when a signal stopped the search.
    write_outputs(args, &objective, &settings, &outcome)?;
    print_summary(args, &objective, &outcome, wall, diverged, runs);
    if let Some(signal) = interrupt::pending() {
        return Err(CliError::Interrupted {
            signal,
            message: format!(
                "stopped by {} after {scored} of {} candidates; {} holds the best so far",
                signal.name(),
                settings.budget,
                args.out.display()
            ),
        });
    }
    Ok(())
}

/// A key both searched and held by `--over` or `--set` would lose one of its values.
fn refuse_twice(args: &TuneArgs) -> Result<(), CliError> {
    let set: Vec<&str> = args
        .scenario
        .set
        .iter()
        .filter_map(|s| s.split_once('=').map(|(k, _)| k.trim()))
        .collect();
    for knob in &args.params {
        let base = skidpad::scenario::params::base_key(&knob.key);
        if let Some(over) = args
            .over
            .iter()
            .find(|o| o.key == knob.key || o.key == base)
        {
            return Err(anyhow!(
                "--param {}: {} is also a condition (--over {}); give it one of the two",
                knob.spec,
                knob.key,
                over.key
            )
            .into());
        }
        if set.contains(&knob.key.as_str()) {
            return Err(anyhow!(
                "--param {}: {} is also fixed by --set; give it one of the two",
                knob.spec,
                knob.key
            )
            .into());
        }
    }
    Ok(())
}

fn write_outputs(
    args: &TuneArgs,
    objective: &Objective,
    settings: &Settings,
    outcome: &Outcome,
) -> Result<(), CliError> {
    let text = outcome.tuned_toml(objective, settings)?;
    output::write_whole(&args.out, |path| {
        std::fs::write(path, &text).with_context(|| format!("cannot write {}", path.display()))
    })?;
    if let Some(path) = &args.report {
        output::write_whole(path, |tmp| {
            let mut w = csv::Writer::from_path(tmp)
                .with_context(|| format!("cannot write {}", tmp.display()))?;
            for row in outcome.report_rows(objective) {
                w.write_record(row)?;
            }
            w.flush()?;
            Ok(())
        })?;
    }
    if let Some(path) = &args.chart {
        let best = skidpad::tune::best_so_far(&outcome.candidates);
        let points = best
            .iter()
            .enumerate()
            .map(|(i, &b)| ChartPoint {
                x: (i + 1) as f64,
                y: b.is_finite().then_some(b),
                diverged: !b.is_finite(),
            })
            .collect();
        let chart = Chart {
            title: format!(
                "{}: the best {} over {} conditions against the candidates scored",
                objective.base.name,
                objective.aggregate,
                objective.conditions.len()
            ),
            x_label: "candidates scored".to_string(),
            metric: objective.metric,
            series: vec![ChartSeries {
                label: format!("best so far ({})", settings.optimiser.name()),
                points,
            }],
            log_y: false,
        };
        for line in chart::render(&chart, path)? {
            eprintln!("{line}");
        }
    }
    Ok(())
}

fn print_summary(
    args: &TuneArgs,
    objective: &Objective,
    outcome: &Outcome,
    wall: f64,
    diverged: usize,
    runs: usize,
) {
    let unit = objective.metric.unit().trim_matches(['[', ']']);
    let (start, tuned, best) = (
        outcome.start(),
        outcome.tuned(),
        &outcome.candidates[outcome.best],
    );
    let conditions = match objective.conditions.len() {
        1 => "1 condition".to_string(),
        n => format!("{n} conditions"),
    };
    emit!(
        "{}: {} candidates × {conditions} = {runs} runs in {wall:.1} s ({diverged} diverged)",
        objective.base.name,
        outcome.candidates.len(),
    );
    emit!(
        "  start  {}: {} {} {unit}",
        Outcome::describe(objective, start),
        objective.aggregate,
        short(start.score)
    );
    emit!(
        "  best   {}: {} {unit}",
        Outcome::describe(objective, best),
        short(best.score)
    );
    if outcome.chosen != outcome.best {
        emit!(
            "  tuned  {}: {} {unit} — the least aggressive of the {} candidates within 2 % of the best",
            Outcome::describe(objective, tuned),
            short(tuned.score),
            outcome.near_best()
        );
    } else {
        emit!("  tuned  the best: no candidate within 2 % of it is less aggressive");
    }
    let threads = rayon::current_num_threads().max(1);
    let threads_text = if threads == 1 {
        "1 thread".to_string()
    } else {
        format!("{threads} threads")
    };
    let conditions = objective.conditions.len();
    // Nelder–Mead asks for one point at a time, whose runs fill at most one core each.
    let idle = if args.optimiser == Optimiser::NelderMead && !conditions.is_multiple_of(threads) {
        format!(
            " (Nelder–Mead scores one candidate at a time, and a candidate's {conditions} \
             run{} cannot keep {threads} cores busy; --optimiser particle-swarm scores its \
             particles together)",
            if conditions == 1 { "" } else { "s" }
        )
    } else {
        String::new()
    };
    emit!(
        "  simulating took {:.1} % of the wall time on {threads_text}{idle}",
        100.0 * outcome.sim_seconds() / (wall * threads as f64).max(1e-9)
    );
    emit!("wrote {}", args.out.display());
}

/// Four significant digits, or ∞.
fn short(v: f64) -> String {
    if v.is_finite() {
        format!("{v:.4e}")
            .parse::<f64>()
            .map_or_else(|_| v.to_string(), |x| x.to_string())
    } else {
        "∞ (diverged)".to_string()
    }
}
