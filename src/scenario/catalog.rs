//! The parameter table as a listing: the rows and choice keys that a robot, plant, controller
//! and reference read, with their defaults; what `skidpad keys` prints and Python's
//! `skidpad.keys()` returns.

use super::params::{self, Applies, Default as RowDefault, PARAMS, Param};
use super::{Kinds, controllers_for, kind_names};

/// The kinds that filters name (section, kind name), or `None` without any filter; an unknown
/// kind is refused with the section and the allowed names.
pub fn kinds_named(filters: &[(&str, Option<&str>)]) -> Result<Option<Kinds>, String> {
    if filters.iter().all(|(_, value)| value.is_none()) {
        return Ok(None);
    }
    let mut table = toml::Table::new();
    for &(section, value) in filters {
        let Some(value) = value else { continue };
        let allowed = kind_names(section);
        if !allowed.contains(&value) {
            return Err(format!(
                "{section}: unknown kind {value:?}: allowed {}",
                allowed.join(", ")
            ));
        }
        let mut body = toml::Table::new();
        body.insert("kind".into(), toml::Value::String(value.to_string()));
        table.insert(section.into(), toml::Value::Table(body));
    }
    Ok(Some(params::kinds_of(&table)))
}

/// The rows to list: every row, or those the kinds read.
pub fn rows(kinds: Option<Kinds>) -> Vec<&'static Param> {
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
pub fn default_text(p: &Param, kinds: Option<Kinds>) -> String {
    match (p.default, kinds) {
        (RowDefault::Per(_), None) => "(per kind)".to_string(),
        (_, Some(k)) => p.default_for(k).describe(),
        (RowDefault::Fixed(v), None) => v.describe(),
    }
}

/// The choice keys (`robot.kind` …) as (key, default, allowed names, meaning); the defaults
/// are those of the kinds named, or of a scenario that names none.
pub fn choices(kinds: Option<Kinds>) -> Vec<(&'static str, &'static str, String, &'static str)> {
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

/// The listing as one JSON array of objects: the choice keys, then the rows.
pub fn json(kinds: Option<Kinds>) -> serde_json::Value {
    let rows = rows(kinds);
    let choices = choices(kinds);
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
            if let Some(names) = p.names() {
                return serde_json::json!({
                    "key": p.key,
                    "for": p.scope(),
                    "default": default_text(p, kinds),
                    "allowed": format!("one of {}", names.join(", ")),
                    "unit": p.unit,
                    "live": p.live,
                    "meaning": p.description(),
                });
            }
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
                "meaning": p.description(),
            })
        }))
        .collect();
    serde_json::Value::Array(items)
}
