//! A scenario as versioned text, for what must carry one across a process boundary (pickling,
//! process pools, cluster workers): what its file and edits wrote and which keys the user set, so
//! that the scenario rebuilt from it is equal to the one written, edits and warnings included.

use serde::{Deserialize, Serialize};

use super::error::ScenarioError;
use super::schema::{Edits, Scenario};

/// The version of [`Scenario::to_state`]'s text; a text of another version is refused.
pub const STATE_VERSION: u32 = 1;

/// The text's tree.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct State {
    skidpad_scenario_state: u32,
    name: String,
    source: toml::Table,
    edits: Edits,
}

/// Reads versioned TOML text whose `key` gives its version: a text of another `version` is
/// refused, saying what to do `instead`.
pub fn read_versioned<T: serde::de::DeserializeOwned>(
    text: &str,
    key: &str,
    version: u32,
    instead: &str,
) -> Result<T, String> {
    let table: toml::Table = toml::from_str(text).map_err(|e| e.to_string())?;
    let found = table.get(key).and_then(toml::Value::as_integer);
    if found != Some(i64::from(version)) {
        return Err(format!(
            "written by another version of skidpad (state version {}, this one reads \
             {version}): {instead}",
            found.map_or_else(|| "none".to_string(), |v| v.to_string())
        ));
    }
    toml::Value::Table(table)
        .try_into()
        .map_err(|e: toml::de::Error| e.to_string())
}

impl Scenario {
    /// This scenario as versioned TOML text: its file's keys with every edit applied, the keys
    /// the user set and what kind switches put aside. [`Scenario::from_state`] reads it back.
    pub fn to_state(&self) -> Result<String, ScenarioError> {
        let state = State {
            skidpad_scenario_state: STATE_VERSION,
            name: self.name.clone(),
            source: self.source.clone(),
            edits: self.edits.clone(),
        };
        toml::to_string(&state).map_err(|e| {
            ScenarioError::single(&self.name, "", format!("cannot write its state: {e}"))
        })
    }

    /// The scenario that [`Scenario::to_state`] wrote, validated again.
    pub fn from_state(text: &str) -> Result<Scenario, ScenarioError> {
        let state: State = read_versioned(
            text,
            "skidpad_scenario_state",
            STATE_VERSION,
            "pass the scenario's TOML (Scenario.to_toml) instead",
        )
        .map_err(|message| ScenarioError::single("scenario state", "", message))?;
        super::parse_edited(&state.name, state.source, state.edits, &[])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_scenario_comes_back_equal_with_its_edits() {
        let s = super::super::load("ellipse_ice", &["controller.kind=computed_torque".into()])
            .unwrap()
            .with_overrides(&["controller.lambda=[30.0, 25.0]".into()])
            .unwrap();
        let back = Scenario::from_state(&s.to_state().unwrap()).unwrap();
        assert_eq!(back, s);
        assert_eq!(back.warnings(), s.warnings());
        assert_eq!(back.to_toml().unwrap(), s.to_toml().unwrap());
    }

    #[test]
    fn another_version_is_refused_with_what_to_do() {
        let s = super::super::load("ellipse_ice", &[]).unwrap();
        let text = s.to_state().unwrap().replace(
            &format!("skidpad_scenario_state = {STATE_VERSION}"),
            "skidpad_scenario_state = 99",
        );
        let err = Scenario::from_state(&text).unwrap_err().to_string();
        assert!(
            err.contains("version 99") && err.contains("to_toml"),
            "{err}"
        );
    }
}
