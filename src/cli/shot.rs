//! `skidpad shot`: simulate headless up to a time and write the frame the window would show.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, anyhow};
use clap::Args;

use skidpad::app::Shooter;
use skidpad::app::golden::{self, Policy, Verdict};
use skidpad::scenario::{VIEW_LAYERS, VIEW_PLOTS};
use skidpad::sim::{Session, Status};

use super::{CliError, ScenarioArgs, output};

/// Arguments of `skidpad shot`.
#[derive(Debug, Args)]
pub struct ShotArgs {
    #[command(flatten)]
    scenario: ScenarioArgs,
    /// Simulated time of the frame [s].
    #[arg(long, value_name = "SECONDS", allow_negative_numbers = true)]
    at: f64,
    /// The PNG file to write.
    #[arg(long, value_name = "FILE.png", required_unless_present = "expect")]
    out: Option<PathBuf>,
    /// Compare the frame with this golden PNG: exit 0 on a match, 1 on a mismatch (writing
    /// GOLDEN.diff.png), 2 where the golden is missing.
    #[arg(long, value_name = "GOLDEN.png")]
    expect: Option<PathBuf>,
    /// With --expect: the per-pixel YIQ distance above which a pixel fails (0 to 1000).
    #[arg(long, value_name = "F", requires = "expect", default_value_t = Policy::DEFAULT_THRESHOLD)]
    tolerance: f32,
    /// With --expect: how many failed pixels still match.
    #[arg(long, value_name = "PIXELS", requires = "expect", default_value_t = Policy::DEFAULT_BUDGET)]
    budget: usize,
    /// With --expect: write the frame as the golden instead of comparing (as UPDATE_SNAPSHOTS=1).
    #[arg(long, requires = "expect")]
    update: bool,
    /// Image size in pixels, WIDTHxHEIGHT.
    #[arg(long, value_name = "WxH", default_value = "1280x720", value_parser = parse_size)]
    size: [u32; 2],
    /// Only the scene, with its scale bar and legends, without the panels and plots.
    #[arg(long, conflicts_with = "plots")]
    no_ui: bool,
    /// The plots to show, comma-separated (error, x_icr, disturbance, torque, gamma, slip,
    /// velocity, kinematic, friction_law), instead of the scenario's view.
    #[arg(long, value_name = "A,B,...", value_parser = plot_names)]
    plots: Option<String>,
    /// The scene layers to turn on, comma-separated (trail, icr, forces); the others are off.
    #[arg(long, value_name = "A,B,...", value_parser = layer_names)]
    layers: Option<String>,
}

/// `--plots`: names of [`VIEW_PLOTS`], comma-separated.
fn plot_names(list: &str) -> Result<String, String> {
    names_of(list, "plot", &VIEW_PLOTS)
}

/// `--layers`: names of [`VIEW_LAYERS`], comma-separated.
fn layer_names(list: &str) -> Result<String, String> {
    names_of(list, "layer", &VIEW_LAYERS)
}

/// `list` if each of its comma-separated names is one of `allowed`.
fn names_of(list: &str, what: &str, allowed: &[&str]) -> Result<String, String> {
    for name in list.split(',').map(str::trim).filter(|n| !n.is_empty()) {
        if !allowed.contains(&name) {
            return Err(format!(
                "no {what} is called {name:?}: allowed {}",
                allowed.join(", ")
            ));
        }
    }
    Ok(list.to_string())
}

/// `--plots a,b` as the override `view.plots=["a", "b"]` (an empty list for "").
pub(super) fn view_override(key: &str, list: &str) -> String {
    let names: Vec<String> = list
        .split(',')
        .map(str::trim)
        .filter(|n| !n.is_empty())
        .map(|n| format!("{n:?}"))
        .collect();
    format!("view.{key}=[{}]", names.join(", "))
}

/// Parses "1280x720" into [1280, 720], each side 16 to 8192 pixels.
pub(super) fn parse_size(text: &str) -> Result<[u32; 2], String> {
    let err =
        || format!("--size {text:?}: expected WIDTHxHEIGHT, each 16 to 8192 pixels, e.g. 1280x720");
    let (w, h) = text.split_once(['x', 'X']).ok_or_else(err)?;
    let side = |s: &str| {
        s.trim()
            .parse::<u32>()
            .ok()
            .filter(|v| (16..=8192).contains(v))
    };
    Ok([side(w).ok_or_else(err)?, side(h).ok_or_else(err)?])
}

/// Runs to `--at`, renders and writes the PNG. A divergence before then still writes the frame
/// at the divergence, then exits 1.
pub fn shot(args: &ShotArgs) -> Result<(), CliError> {
    output::check_all(
        &[
            output::File::new(&args.out, "--out", "PNG file", &["png"]),
            output::File::new(&args.expect, "--expect", "golden PNG", &["png"]),
        ],
        &args.scenario.inputs(),
    )?;
    if !(0.0..=1000.0).contains(&args.tolerance) {
        return Err(anyhow!("--tolerance {}: allowed 0 to 1000", args.tolerance).into());
    }
    let update = args.update || std::env::var_os("UPDATE_SNAPSHOTS").is_some();
    if let Some(golden) = &args.expect
        && !update
        && !golden.is_file()
    {
        return Err(anyhow!(
            "--expect {}: no such golden; write it with --update (or UPDATE_SNAPSHOTS=1)",
            golden.display()
        )
        .into());
    }
    let started = Instant::now();
    let view: Vec<String> = [("plots", &args.plots), ("layers", &args.layers)]
        .into_iter()
        .filter_map(|(key, list)| list.as_deref().map(|l| view_override(key, l)))
        .collect();
    let scenario = args.scenario.load(&view)?;
    if !(0.0..=scenario.duration).contains(&args.at) {
        return Err(anyhow!(
            "--at {} s is outside the run: allowed 0 to duration = {} s",
            args.at,
            scenario.duration
        )
        .into());
    }
    let mut session = Session::new(scenario);
    session.run_until(args.at);
    let mut shooter = Shooter::new()?;
    let image = shooter
        .render(&mut session, args.size, !args.no_ui)
        .map_err(|e| anyhow!("rendering on {} failed: {e}", shooter.adapter_name()))?;
    if let Some(out) = &args.out {
        output::write_whole(out, |tmp| {
            image
                .save(tmp)
                .with_context(|| format!("cannot write the PNG file {}", out.display()))
        })?;
        emit!(
            "wrote {} ({}×{} at t = {:.3} s, {}) in {:.2} s",
            out.display(),
            args.size[0],
            args.size[1],
            session.time(),
            shooter.adapter_name(),
            started.elapsed().as_secs_f64()
        );
    }
    if let Status::Diverged(why) = &session.status {
        return Err(CliError::DivergedAt(why.clone()));
    }
    match &args.expect {
        Some(golden) if update => {
            output::write_whole(golden, |tmp| {
                image
                    .save(tmp)
                    .with_context(|| format!("cannot write the golden {}", golden.display()))
            })?;
            emit!("wrote the golden {}", golden.display());
            Ok(())
        }
        Some(golden) => {
            let policy = Policy {
                threshold: args.tolerance,
                budget: args.budget,
            };
            let rendered = format!("rendered on {}", shooter.adapter_name());
            expect(&image, golden, policy, &rendered)
        }
        None => Ok(()),
    }
}

/// `--expect`: the frame against its golden, under the policy of skidpad's own goldens;
/// `source` says where the frame came from, for the mismatch's message.
pub(super) fn expect(
    image: &image::RgbaImage,
    golden: &std::path::Path,
    policy: Policy,
    source: &str,
) -> Result<(), CliError> {
    match golden::compare(image, golden, policy).map_err(|e| anyhow!(e))? {
        Verdict::Match => {
            emit!(
                "{} matches (at most {} pixels over {})",
                golden.display(),
                policy.budget,
                policy.threshold
            );
            Ok(())
        }
        Verdict::Mismatch { failed, diff } => Err(CliError::AssertionsFailed(vec![format!(
            "{} does not match: {failed} pixels over the threshold {}, the budget is {} \
             ({source}); the changes are marked in {}",
            golden.display(),
            policy.threshold,
            policy.budget,
            diff.display()
        )])),
        Verdict::SizeMismatch { expected, actual } => {
            Err(CliError::AssertionsFailed(vec![format!(
                "{} is {}×{}, the frame {}×{}: give --size {}x{}",
                golden.display(),
                expected.0,
                expected.1,
                actual.0,
                actual.1,
                expected.0,
                expected.1
            )]))
        }
    }
}
