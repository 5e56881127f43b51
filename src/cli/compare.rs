//! `skidpad compare`: a PNG made elsewhere (a browser's screenshot of the web build, another
//! machine's frame) against its golden, under the policy of `shot --expect`.

use std::path::PathBuf;

use anyhow::{Context, anyhow};
use clap::Args;

use skidpad::app::golden::Policy;

use super::{CliError, output, shot};

/// Arguments of `skidpad compare`.
#[derive(Debug, Args)]
pub struct CompareArgs {
    /// The PNG to compare.
    #[arg(value_name = "IMAGE.png")]
    image: PathBuf,
    /// Its golden: exit 0 on a match, 1 on a mismatch (writing GOLDEN.diff.png), 2 where the
    /// golden is missing.
    #[arg(long, value_name = "GOLDEN.png")]
    expect: PathBuf,
    /// The per-pixel YIQ distance above which a pixel fails (0 to 1000).
    #[arg(long, value_name = "F", default_value_t = Policy::DEFAULT_THRESHOLD)]
    tolerance: f32,
    /// How many failed pixels still match.
    #[arg(long, value_name = "PIXELS", default_value_t = Policy::DEFAULT_BUDGET)]
    budget: usize,
    /// Write the image as the golden instead of comparing (as UPDATE_SNAPSHOTS=1).
    #[arg(long)]
    update: bool,
}

/// Compares the image with its golden, or writes the golden.
pub fn compare(args: &CompareArgs) -> Result<(), CliError> {
    let golden = Some(args.expect.clone());
    output::check_all(
        &[output::File::new(
            &golden,
            "--expect",
            "golden PNG",
            &["png"],
        )],
        &[args.image.as_path()],
    )?;
    if !(0.0..=1000.0).contains(&args.tolerance) {
        return Err(anyhow!("--tolerance {}: allowed 0 to 1000", args.tolerance).into());
    }
    let image = image::open(&args.image)
        .with_context(|| format!("cannot read the image {}", args.image.display()))?
        .to_rgba8();
    if args.update || std::env::var_os("UPDATE_SNAPSHOTS").is_some() {
        output::write_whole(&args.expect, |tmp| {
            image
                .save(tmp)
                .with_context(|| format!("cannot write the golden {}", args.expect.display()))
        })?;
        emit!("wrote the golden {}", args.expect.display());
        return Ok(());
    }
    if !args.expect.is_file() {
        return Err(anyhow!(
            "--expect {}: no such golden; write it with --update (or UPDATE_SNAPSHOTS=1)",
            args.expect.display()
        )
        .into());
    }
    let policy = Policy {
        threshold: args.tolerance,
        budget: args.budget,
    };
    let source = format!("the image {}", args.image.display());
    shot::expect(&image, &args.expect, policy, &source)
}
