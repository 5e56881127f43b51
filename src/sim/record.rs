//! The session file: the scenario a session started from, every edit with its step, and how far
//! it ran. `skidpad replay` runs one bit for bit.

use crate::scenario::{self, Scenario, ScenarioError};

/// One edit of a recorded session: applied before step `step`.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RecordedEdit {
    /// The step index the edit took effect before.
    pub step: u64,
    /// The `key=value` edit.
    pub edit: String,
}

/// A saved session: the scenario it started from, every edit with its step, and its end time.
#[derive(Debug, Clone, PartialEq)]
pub struct SessionRecord {
    /// Simulated time the session had reached [s].
    pub until: f64,
    /// The scenario at t = 0.
    pub scenario: Scenario,
    /// The edits, in order.
    pub edits: Vec<RecordedEdit>,
}

impl SessionRecord {
    /// As TOML text.
    pub fn to_toml(&self) -> Result<String, String> {
        let file = RecordFile {
            until: self.until,
            scenario: self.scenario.saved_table()?,
            edits: self.edits.clone(),
        };
        toml::to_string(&file).map_err(|e| format!("cannot write the session as TOML: {e}"))
    }

    /// Reads a session file; errors name the file and the key.
    pub fn from_toml(origin: &str, text: &str) -> Result<Self, ScenarioError> {
        let table: toml::Table = toml::from_str(text)
            .map_err(|e| ScenarioError::single(origin, "", e.to_string().trim_end()))?;
        if !table.contains_key("until") && !table.contains_key("edits") {
            return Err(ScenarioError::single(
                origin,
                "",
                "this is a scenario, not a session (a session has `until`, `[scenario]` and \
                 `[[edits]]`): run it with `skidpad run`",
            ));
        }
        let file: RecordFile =
            toml::Value::Table(table)
                .try_into()
                .map_err(|e: toml::de::Error| {
                    ScenarioError::single(origin, "", e.to_string().trim_end())
                })?;
        // Validate the scenario as a scenario file would be.
        let scenario = scenario::parse_table(origin, file.scenario, &[])?;
        let fail = |key: &str, why: String| Err(ScenarioError::single(origin, key, why));
        if !(file.until.is_finite() && (0.0..=scenario.duration).contains(&file.until)) {
            return fail(
                "until",
                format!(
                    "{} s is outside the run: allowed 0 to duration = {} s",
                    file.until, scenario.duration
                ),
            );
        }
        let last_step = (file.until / scenario.dt).round() as u64;
        for (i, e) in file.edits.iter().enumerate() {
            let key = format!("edits[{i}].step");
            if e.step == 0 {
                return fail(&key, "0 is before the first sample: edits apply from step 1 on (change the scenario for t = 0)".into());
            }
            if e.step > last_step {
                return fail(
                    &key,
                    format!(
                        "{} is beyond until = {} s (step {last_step})",
                        e.step, file.until
                    ),
                );
            }
            if i > 0 && e.step < file.edits[i - 1].step {
                return fail(&key, "steps must not decrease".into());
            }
        }
        Ok(Self {
            until: file.until,
            scenario,
            edits: file.edits,
        })
    }
}

/// The file form of a [`SessionRecord`]: the scenario as a scenario file holds it.
#[derive(serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct RecordFile {
    until: f64,
    scenario: toml::Table,
    #[serde(default)]
    edits: Vec<RecordedEdit>,
}
