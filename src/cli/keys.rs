//! `skidpad keys`: the parameter table, as a table or as JSON, for every kind or for one robot,
//! plant, controller and reference.

use anyhow::anyhow;
use clap::Args;

use skidpad::scenario::catalog::{self, choices, default_text, rows};
use skidpad::scenario::{Kinds, SurfaceName};

use super::CliError;

/// Arguments of `skidpad keys`.
#[derive(Debug, Args)]
pub struct KeysArgs {
    /// Only the keys a robot of this kind reads (diff_drive, skid_steer).
    #[arg(long, value_name = "KIND")]
    robot: Option<String>,
    /// Only the keys this plant reads (ideal, rapier).
    #[arg(long, value_name = "KIND")]
    plant: Option<String>,
    /// Only the keys this controller reads, besides those of every controller.
    #[arg(long, value_name = "KIND")]
    controller: Option<String>,
    /// Only the reference keys of this reference (ellipse, circle, line, figure8, point).
    #[arg(long, value_name = "KIND")]
    reference: Option<String>,
    /// One JSON array of objects instead of the table.
    #[arg(long)]
    json: bool,
}

impl KeysArgs {
    /// The kinds the filters name, or `None` without any filter.
    fn kinds(&self) -> Result<Option<Kinds>, CliError> {
        catalog::kinds_named(&[
            ("robot", self.robot.as_deref()),
            ("plant", self.plant.as_deref()),
            ("controller", self.controller.as_deref()),
            ("reference", self.reference.as_deref()),
        ])
        .map_err(|e| CliError::BadInput(anyhow!("--{e}")))
    }
}

/// `skidpad keys`.
pub fn keys(args: &KeysArgs) -> Result<(), CliError> {
    let kinds = args.kinds()?;
    let rows = rows(kinds);
    let choices = choices(kinds);
    if args.json {
        emit!("{}", catalog::json(kinds));
        return Ok(());
    }
    let width = rows.iter().map(|p| p.key.len()).max().unwrap_or(3).max(15);
    let scopes: Vec<String> = rows.iter().map(|p| p.scope()).collect();
    let scope_width = scopes.iter().map(|s| s.len()).max().unwrap_or(3).max(3);
    let defaults: Vec<String> = rows.iter().map(|p| default_text(p, kinds)).collect();
    let default_width = defaults
        .iter()
        .map(|d| d.chars().count())
        .max()
        .unwrap_or(7);
    let ranges: Vec<String> = rows.iter().map(|p| p.allowed()).collect();
    let pad = |text: &str, to: usize| {
        let n = text.chars().count();
        format!("{text}{}", " ".repeat(to.saturating_sub(n)))
    };
    let range_width = ranges.iter().map(|r| r.chars().count()).max().unwrap_or(5);
    emit!(
        "{:<width$}  {:<scope_width$}  {:<default_width$}  {:<range_width$}  {:<5}  meaning",
        "key",
        "for",
        "default",
        "range",
        "edit"
    );
    for (key, default, allowed, meaning) in &choices {
        let edit = if *key == "controller.kind" {
            "live"
        } else {
            "reset"
        };
        emit!(
            "{key:<width$}  {:<scope_width$}  {}  {}  {edit:<5}  {meaning}",
            "",
            pad(default, default_width),
            pad(allowed, range_width),
        );
    }
    for (((p, default), range), scope) in rows.iter().zip(&defaults).zip(&ranges).zip(&scopes) {
        emit!(
            "{:<width$}  {:<scope_width$}  {}  {}  {:<5}  {}",
            p.key,
            scope,
            pad(default, default_width),
            pad(range, range_width),
            if p.live { "live" } else { "reset" },
            p.description()
        );
    }
    if rows.iter().any(|p| p.key == "terrain.surface") {
        emit!(
            "\nsurface names for terrain.surface, a patch's surface and a schedule step's \
             surface (docs/model.md N.2):"
        );
        for (name, surface) in SurfaceName::presets() {
            emit!("  {:<12}  {}", name.name(), surface.describe());
        }
        emit!(
            "  or a scenario's own: terrain.surfaces.NAME = {{mu_peak, mu_slide, peak_slip, \
             slip_stiffness [1/rad]}}, mu_slide in (0, mu_peak]"
        );
    }
    Ok(())
}
