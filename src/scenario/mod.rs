//! Scenarios: the TOML schema, `--set` overrides, validation with clear errors, and the
//! built-in scenario list.
//!
//! Loading goes text → TOML tree → overrides → defaults from the parameter table → typed
//! [`Scenario`] → validation. Each stage names the dotted key of anything it rejects.

mod builtin;
pub mod catalog;
mod defaults;
mod error;
mod kinds;
mod overrides;
pub mod params;
mod schema;
mod state;
mod surface;
mod switch;
mod validate;

use std::path::Path;

pub use builtin::{BUILTIN, builtin_source};
pub use error::{Problem, ScenarioError};
pub use kinds::{
    ControllerInfo, Kinds, PlantUses, ReferenceKind, RobotKind, Signal, controllers_for, kind_names,
};
pub use overrides::Override;
pub use schema::*;
pub use state::{STATE_VERSION, read_versioned};
pub use surface::{Surface, SurfaceName};

/// Loads a scenario from a file path or a built-in name, applies `--set` overrides and validates it.
pub fn load(source: &str, overrides: &[String]) -> Result<Scenario, ScenarioError> {
    if let Some(name) = source.strip_prefix(BUILTIN_PREFIX) {
        return load_builtin(source, name, overrides);
    }
    let path = Path::new(source);
    if path.is_dir() {
        return Err(ScenarioError::single(
            source,
            "",
            "is a folder, not a scenario file: give a .toml file or a built-in name",
        ));
    }
    if !path.is_file() {
        return load_builtin(source, source, overrides);
    }
    // A file of a built-in's name (`ellipse_ice` in the working folder) is read, and says so.
    let origin = match builtin_source(source) {
        Some(_) => {
            let name = source.trim_end_matches(".toml");
            log::warn!(
                "read the file {source}, not the built-in scenario {name}; name the built-in \
                 {BUILTIN_PREFIX}{name}"
            );
            format!("the file {source} (not the built-in: that is {BUILTIN_PREFIX}{name})")
        }
        None => source.to_string(),
    };
    let text = std::fs::read_to_string(path)
        .map_err(|e| ScenarioError::single(&origin, "", format!("cannot read the file: {e}")))?;
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    parse_named(&origin, &text, stem, overrides)
}

/// Parses the text of a scenario file called `file_name` (a file the user opened in the window),
/// whose `name` defaults to the file's stem.
pub fn from_file_text(file_name: &str, text: &str) -> Result<Scenario, ScenarioError> {
    let stem = file_name.rsplit(['/', '\\']).next().unwrap_or(file_name);
    let stem = stem.strip_suffix(".toml").unwrap_or(stem).to_string();
    parse_named(file_name, text, stem, &[])
}

/// `builtin:NAME` names a built-in scenario even where a file of that name exists.
pub const BUILTIN_PREFIX: &str = "builtin:";

/// The built-in scenario `name`, as `source` named it.
fn load_builtin(source: &str, name: &str, overrides: &[String]) -> Result<Scenario, ScenarioError> {
    let Some(text) = builtin_source(name) else {
        let names: Vec<&str> = BUILTIN.iter().map(|(n, _)| *n).collect();
        return Err(ScenarioError::single(
            source,
            "",
            format!(
                "no such file, and no built-in scenario of that name (built-ins: {})",
                names.join(", ")
            ),
        ));
    };
    let name = name.trim_end_matches(".toml");
    parse_named(
        &format!("built-in {name}"),
        text,
        name.to_string(),
        overrides,
    )
}

/// Parses scenario text whose `name` defaults to `stem`.
fn parse_named(
    origin: &str,
    text: &str,
    stem: String,
    overrides: &[String],
) -> Result<Scenario, ScenarioError> {
    let mut table: toml::Table = text
        .parse()
        .map_err(|e: toml::de::Error| syntax_error(origin, &e))?;
    table
        .entry("name")
        .or_insert_with(|| toml::Value::String(stem));
    parse_table(origin, table, overrides)
}

fn syntax_error(origin: &str, e: &toml::de::Error) -> ScenarioError {
    ScenarioError::single(origin, "", e.to_string().trim_end())
}

/// Parses scenario text, applies overrides and validates. `origin` names the source in errors.
pub fn parse(origin: &str, text: &str, overrides: &[String]) -> Result<Scenario, ScenarioError> {
    let table: toml::Table = text.parse().map_err(|e| syntax_error(origin, &e))?;
    parse_table(origin, table, overrides)
}

/// Applies overrides to a scenario's TOML tree, fills the defaults, types and validates it.
pub fn parse_table(
    origin: &str,
    source: toml::Table,
    overrides: &[String],
) -> Result<Scenario, ScenarioError> {
    parse_edited(origin, source, Edits::default(), overrides)
}

/// [`parse_table`] for a scenario whose earlier edits are `edits`.
fn parse_edited(
    origin: &str,
    mut source: toml::Table,
    mut edits: Edits,
    overrides: &[String],
) -> Result<Scenario, ScenarioError> {
    let fail = |problems: Vec<Problem>| ScenarioError {
        origin: origin.to_string(),
        problems,
    };
    let before = params::kinds_of(&source);
    let mut overridden = Vec::new();
    for arg in overrides {
        let o = Override::parse(arg).map_err(|p| fail(vec![p]))?;
        if o.is_element() {
            // An element of a vector the file left unset starts from the vector's default.
            let base = params::base_key(&o.key);
            if params::lookup(&source, base).is_none() {
                let mut values = source.clone();
                params::resolve(&mut values);
                if let Some(default) = params::lookup(&values, base).cloned() {
                    Override {
                        key: base.to_string(),
                        value: default,
                    }
                    .apply(&mut source)
                    .map_err(|p| fail(vec![p]))?;
                }
            }
        }
        o.apply(&mut source).map_err(|p| fail(vec![p]))?;
        edits.set_by_user(&o.key);
        overridden.push(o.key);
    }
    edits.switch(&mut source, before);
    let mut values = source.clone();
    params::resolve(&mut values);
    let mut scenario: Scenario =
        serde_path_to_error::deserialize(toml::Value::Table(values.clone())).map_err(|e| {
            let key = typed_key(&values, &e);
            let mut message = e.inner().message().to_string();
            if let Some(section) = key.strip_suffix(".kind")
                && message.contains("unit variant")
            {
                // A number or a table where a kind's name belongs: serde's words say nothing.
                message = format!(
                    "must be a name: one of {}",
                    kinds::kind_names(section).join(", ")
                );
            }
            let from_set = overridden.iter().any(|k| key.starts_with(k.as_str()));
            let hint = if from_set {
                " (from the command line)"
            } else {
                ""
            };
            fail(vec![Problem::new(key, format!("{message}{hint}"))])
        })?;
    let kinds = Kinds::of(&scenario);
    let (mut problems, _) = params::check_explicit(&source, kinds);
    params::check_ranges(&values, kinds, &mut problems);
    problems.extend(validate::validate(&scenario));
    scenario.source = source;
    scenario.edits = edits;
    if problems.is_empty() {
        Ok(scenario)
    } else {
        Err(fail(problems))
    }
}

/// The dotted key of a deserialisation error.
fn typed_key(table: &toml::Table, e: &serde_path_to_error::Error<toml::de::Error>) -> String {
    let path = e.path().to_string();
    let path = if path == "." { String::new() } else { path };
    let inner = match path.as_str() {
        "robot" | "reference" => tagged_section_key(table, &path),
        _ => None,
    };
    match inner {
        Some(inner) => format!("{path}.{inner}"),
        None => with_unknown_field(path, e.inner().message()),
    }
}

/// serde reports an unknown field at the level of its section: append the field's own name.
fn with_unknown_field(path: String, message: &str) -> String {
    let unknown = message
        .strip_prefix("unknown field `")
        .and_then(|rest| rest.split('`').next());
    match unknown {
        Some(field) if path.is_empty() => field.to_string(),
        Some(field) if path.rsplit('.').next() != Some(field) => format!("{path}.{field}"),
        _ => path,
    }
}

/// Internally tagged sections (`robot`, `reference`) hide the failing field from serde's path.
/// Deserialising the section's variant on its own finds it again.
fn tagged_section_key(table: &toml::Table, section: &str) -> Option<String> {
    let mut body = table.get(section)?.as_table()?.clone();
    let kind = body.remove("kind")?;
    let probe = |value: toml::Value| -> Option<String> {
        let error = match (section, kind.as_str()?) {
            ("robot", "diff_drive") => probe_error::<DiffDriveConfig>(value),
            ("robot", "skid_steer") => probe_error::<SkidSteerConfig>(value),
            ("reference", "ellipse") => probe_error::<EllipseConfig>(value),
            ("reference", "circle") => probe_error::<CircleConfig>(value),
            ("reference", "line") => probe_error::<LineConfig>(value),
            ("reference", "figure8") => probe_error::<Figure8Config>(value),
            ("reference", "point") => probe_error::<PointConfig>(value),
            _ => return Some("kind".to_string()),
        }?;
        let path = error.path().to_string();
        let path = if path == "." { String::new() } else { path };
        Some(with_unknown_field(path, error.inner().message())).filter(|p| !p.is_empty())
    };
    probe(toml::Value::Table(body))
}

fn probe_error<T: serde::de::DeserializeOwned>(
    value: toml::Value,
) -> Option<serde_path_to_error::Error<toml::de::Error>> {
    serde_path_to_error::deserialize::<_, T>(value).err()
}

impl Scenario {
    /// The control period 1 / f_c [s]: `controller.rate`, or one sample per step (H11).
    pub fn control_period(&self) -> f64 {
        self.controller.rate.map_or(self.dt, |rate| 1.0 / rate)
    }

    /// This scenario as a file holds it: every value that runs (the defaults filled in), the
    /// keys it set explicitly, and none of the defaults that its kinds do not read.
    pub fn to_toml(&self) -> Result<String, ScenarioError> {
        let fail =
            |e: String| ScenarioError::single(&self.name, "", format!("cannot write as TOML: {e}"));
        toml::to_string(&self.saved_table().map_err(fail)?).map_err(|e| fail(e.to_string()))
    }

    /// [`Self::to_toml`] as a tree.
    pub fn saved_table(&self) -> Result<toml::Table, String> {
        let mut table = toml::Table::try_from(self).map_err(|e| e.to_string())?;
        let kinds = Kinds::of(self);
        for p in params::rows_for(kinds) {
            let read = p.applies(kinds) == params::Applies::Used;
            if !read
                && params::lookup(&self.source, p.key).is_none()
                && let Some(toml::Value::Table(section)) = table.get_mut(p.section())
            {
                section.remove(p.field());
            }
        }
        Ok(table)
    }

    /// A copy with `--set` style overrides applied to what this scenario set, then defaults
    /// filled and validated.
    pub fn with_overrides(&self, overrides: &[String]) -> Result<Scenario, ScenarioError> {
        parse_edited(
            &self.name,
            self.source.clone(),
            self.edits.clone(),
            overrides,
        )
    }

    /// Where the error metrics start [s]: `metric_from`, or 0 where the run ends before it (a
    /// lesson that scores from 5 s, run with `--duration 2`), so that a window is never empty.
    pub fn error_window_from(&self) -> f64 {
        if self.metric_from < self.duration {
            self.metric_from
        } else {
            0.0
        }
    }

    /// The value of the dotted key `key` as the run uses it: what the scenario set, or the
    /// parameter table's default for its kinds; `None` where that default is "none" (a derived
    /// value, such as `controller.rate` at one sample a step). Only a key that no kind has is
    /// an error, which says where the keys are listed.
    pub fn value(&self, key: &str) -> Result<Option<toml::Value>, ScenarioError> {
        let table = toml::Table::try_from(self).map_err(|e| {
            ScenarioError::single(&self.name, key, format!("cannot write as TOML: {e}"))
        })?;
        if let Some(value) = params::lookup(&table, key) {
            return Ok(Some(value.clone()));
        }
        let kinds = Kinds::of(self);
        match params::find(key, kinds) {
            Some(row) if params::base_key(key) == key => Ok(row.default_for(kinds).to_toml()),
            Some(row) => {
                // An element of a vector: its default's element.
                let index = key[row.key.len()..]
                    .trim_matches(['.', '[', ']'])
                    .parse::<usize>()
                    .ok();
                let value = row.default_for(kinds).to_toml();
                Ok(match (value, index) {
                    (Some(toml::Value::Array(items)), Some(i)) => items.get(i).cloned(),
                    _ => None,
                })
            }
            None => Err(ScenarioError::single(
                &self.name,
                key,
                "no scenario has such a key (skidpad keys lists them)",
            )),
        }
    }

    /// The controller that the scenario's file or built-in names, before any edit switched it:
    /// the one a lesson's text is about.
    pub fn written_controller(&self) -> ControllerKind {
        self.edits
            .written_controller
            .unwrap_or(self.controller.kind)
    }

    /// What to warn about: the keys this scenario sets that its controller does not read
    /// (kept for a switch back), and the keys the user set that the last switch of kind dropped.
    pub fn warnings(&self) -> Vec<String> {
        let controller = self.controller.kind.name();
        let unused = params::check_explicit(&self.source, Kinds::of(self)).1;
        unused
            .into_iter()
            .map(|key| format!("{key} is set but controller.kind = {controller} does not use it"))
            .chain(self.edits.dropped.iter().cloned())
            .collect()
    }
}

impl Default for Scenario {
    /// Every default of the parameter table: the seed-000 robot on the ideal plant under the GESO.
    fn default() -> Self {
        parse("defaults", "", &[])
            .unwrap_or_else(|e| panic!("the parameter table's defaults do not validate: {e}"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_saved_scenario_writes_every_value_that_runs_and_reloads_to_the_same() {
        let s = parse(
            "test",
            "[plant]\nkind = \"rapier\"\n[controller]\ngamma = 3.0\n",
            &[],
        )
        .unwrap();
        let text = s.to_toml().unwrap();
        let saved: toml::Table = text.parse().unwrap();
        let value = |key: &str| params::lookup(&saved, key).cloned();
        assert_eq!(
            value("terrain.k_f"),
            Some(toml::Value::Float(100.0)),
            "rapier's k_f"
        );
        assert_eq!(value("controller.omega_o"), Some(toml::Value::Float(100.0)));
        assert_eq!(value("robot.mc"), Some(toml::Value::Float(30.0)));
        assert_eq!(
            value("controller.gamma"),
            Some(toml::Value::Float(3.0)),
            "set, so kept"
        );
        assert_eq!(
            value("controller.k1"),
            None,
            "an unread default is not written"
        );
        let again = parse("again", &text, &[]).unwrap();
        assert_eq!(
            toml::Table::try_from(&again).unwrap(),
            toml::Table::try_from(&s).unwrap()
        );
    }

    #[test]
    fn an_edit_re_resolves_the_defaults_of_the_new_kinds() {
        // k_f is 10 on the ideal skid-steer plant and 100 on rapier: a plant switch must not
        // keep the old plant's default.
        let s = load("seed001_gamma8", &["terrain.k_f=10".into()]).unwrap();
        assert_eq!(s.terrain.k_f, 10.0);
        let s = parse("t", "[robot]\nkind = \"skid_steer\"\n[reference]\nkind = \"point\"\n[controller]\nkind = \"oscillator\"\n", &[]).unwrap();
        assert_eq!(s.terrain.k_f, 10.0);
        let rapier = s.with_overrides(&["plant.kind=rapier".into()]).unwrap();
        assert_eq!(rapier.terrain.k_f, 100.0);
    }
}
