//! `skidpad keys`: the parameter table, as a table or as JSON, for every kind or for one robot,
//! plant, controller and reference.

use anyhow::anyhow;
use clap::Args;

use skidpad::scenario::params::{self, Applies, Default as RowDefault, PARAMS, Param};
use skidpad::scenario::{Kinds, controllers_for, kind_names};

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
        let filters = [
            ("robot", &self.robot),
            ("plant", &self.plant),
            ("controller", &self.controller),
            ("reference", &self.reference),
        ];
        if filters.iter().all(|(_, value)| value.is_none()) {
            return Ok(None);
        }
        let mut table = toml::Table::new();
        for (section, value) in filters {
            let Some(value) = value else { continue };
            let allowed = kind_names(section);
            if !allowed.contains(&value.as_str()) {
                return Err(CliError::BadInput(anyhow!(
                    "--{section}: unknown kind {value:?}: allowed {}",
                    allowed.join(", ")
                )));
            }
            let mut body = toml::Table::new();
            body.insert("kind".into(), toml::Value::String(value.clone()));
            table.insert(section.into(), toml::Value::Table(body));
        }
        Ok(Some(params::kinds_of(&table)))
    }
}

/// The rows to list: every row, or those the kinds read.
fn rows(kinds: Option<Kinds>) -> Vec<&'static Param> {
    PARAMS
        .iter()
        .filter(|p| match kinds {
            None => true,
            Some(k) => {
                p.belongs(k)
                    && match p.applies(k) {
                        Applies::Used => true,
                        Applies::UnusedByController | Applies::Ignored(_) => false,
                    }
            }
        })
        .collect()
}

/// The default as text: the value for the kinds, or "per kind" where it depends on them and no
/// kinds were named.
fn default_text(p: &Param, kinds: Option<Kinds>) -> String {
    match (p.default, kinds) {
        (RowDefault::Per(_), None) => "(per kind)".to_string(),
        (_, Some(k)) => p.default_for(k).describe(),
        (RowDefault::Fixed(v), None) => v.describe(),
    }
}

/// The choice keys (`robot.kind` …) as (key, default, allowed names, meaning); the defaults
/// are those of the kinds named, or of a scenario that names none.
fn choices(kinds: Option<Kinds>) -> Vec<(&'static str, &'static str, String, &'static str)> {
    let for_kinds = kinds.unwrap_or_else(|| params::kinds_of(&toml::Table::new()));
    params::CHOICES
        .iter()
        .map(|&(key, meaning)| {
            let section = key.split_once('.').map_or(key, |(s, _)| s);
            let names: Vec<&str> = match kinds {
                Some(k) if section == "controller" => controllers_for(k.robot, k.plant)
                    .into_iter()
                    .map(|c| c.name())
                    .collect(),
                _ => kind_names(section).to_vec(),
            };
            let allowed = format!("one of {}", names.join(", "));
            (
                key,
                params::choice_default(key, for_kinds),
                allowed,
                meaning,
            )
        })
        .collect()
}

/// `skidpad keys`.
pub fn keys(args: &KeysArgs) -> Result<(), CliError> {
    let kinds = args.kinds()?;
    let rows = rows(kinds);
    let choices = choices(kinds);
    if args.json {
        let choice_items = choices.iter().map(|(key, default, allowed, meaning)| {
            serde_json::json!({
                "key": key,
                "for": "",
                "default": default,
                "allowed": allowed,
                "unit": "",
                "live": *key == "controller.kind",
                "meaning": meaning,
            })
        });
        let items: Vec<serde_json::Value> = choice_items
            .chain(rows.iter().map(|p| {
                serde_json::json!({
                    "key": p.key,
                    "for": p.scope(),
                    "default": default_text(p, kinds),
                    "min": p.range.lo,
                    "min_excluded": p.range.lo_open,
                    "max": p.range.hi,
                    "inf_allowed": p.range.infinite,
                    "unit": p.unit,
                    "live": p.live,
                    "meaning": p.meaning,
                })
            }))
            .collect();
        emit!("{}", serde_json::Value::Array(items));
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
    let ranges: Vec<String> = rows.iter().map(|p| p.range.describe(p.unit)).collect();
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
            p.meaning
        );
    }
    Ok(())
}
