//! `skidpad shot`: simulate headless up to a time and write the frame the window would show.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, anyhow};
use clap::Args;

use skidpad::app::Shooter;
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
    #[arg(long, value_name = "FILE.png")]
    out: PathBuf,
    /// Image size in pixels, WIDTHxHEIGHT.
    #[arg(long, value_name = "WxH", default_value = "1280x720", value_parser = parse_size)]
    size: [u32; 2],
    /// Only the scene, with its scale bar and legends, without the panels and plots.
    #[arg(long, conflicts_with = "plots")]
    no_ui: bool,
    /// The plots to show, comma-separated (error, x_icr, disturbance, torque, gamma, slip,
    /// velocity, kinematic), instead of the scenario's view.
    #[arg(long, value_name = "A,B,...")]
    plots: Option<String>,
    /// The scene layers to turn on, comma-separated (trail, icr, forces); the others are off.
    #[arg(long, value_name = "A,B,...")]
    layers: Option<String>,
}

/// `--plots a,b` as the override `view.plots=["a", "b"]` (an empty list for "").
fn view_override(key: &str, list: &str) -> String {
    let names: Vec<String> = list
        .split(',')
        .map(str::trim)
        .filter(|n| !n.is_empty())
        .map(|n| format!("{n:?}"))
        .collect();
    format!("view.{key}=[{}]", names.join(", "))
}

/// Parses "1280x720" into [1280, 720], each side 16 to 8192 pixels.
fn parse_size(text: &str) -> Result<[u32; 2], String> {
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
    let out = Some(args.out.clone());
    output::check_all(
        &[output::File::new(&out, "--out", "PNG file", &["png"])],
        &args.scenario.inputs(),
    )?;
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
    if args
        .out
        .extension()
        .is_none_or(|e| !e.eq_ignore_ascii_case("png"))
    {
        return Err(anyhow!("--out {}: the file must end in .png", args.out.display()).into());
    }
    let mut session = Session::new(scenario);
    session.run_until(args.at);
    let mut shooter = Shooter::new()?;
    let image = shooter
        .render(&mut session, args.size, !args.no_ui)
        .map_err(|e| anyhow!("rendering on {} failed: {e}", shooter.adapter_name()))?;
    image
        .save(&args.out)
        .with_context(|| format!("cannot write the PNG file {}", args.out.display()))?;
    emit!(
        "wrote {} ({}×{} at t = {:.3} s, {}) in {:.2} s",
        args.out.display(),
        args.size[0],
        args.size[1],
        session.time(),
        shooter.adapter_name(),
        started.elapsed().as_secs_f64()
    );
    match &session.status {
        Status::Diverged(why) => Err(CliError::DivergedAt(why.clone())),
        _ => Ok(()),
    }
}
