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
    /// Only the scene, without the panels and plots.
    #[arg(long)]
    no_ui: bool,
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
    output::check(&args.out, "--out", "PNG file", &["png"], &[])?;
    let started = Instant::now();
    let scenario = args.scenario.load(&[])?;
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
