//! Scenarios: the TOML schema, `--set` overrides, validation with clear errors, and the
//! built-in scenario list.
//!
//! Loading goes text → TOML tree → overrides → typed [`Scenario`] → validation. Each stage names
//! the dotted key of anything it rejects.

mod builtin;
mod error;
mod overrides;
mod schema;
mod validate;

use std::path::Path;

pub use builtin::{BUILTIN, builtin_source};
pub use error::{Problem, ScenarioError};
pub use overrides::Override;
pub use schema::*;
pub use validate::controllers_for;

/// Loads a scenario from a file path or a built-in name, applies `--set` overrides and validates it.
pub fn load(source: &str, overrides: &[String]) -> Result<Scenario, ScenarioError> {
    let path = Path::new(source);
    let (origin, text, stem) = if path.is_file() {
        let text = std::fs::read_to_string(path)
            .map_err(|e| ScenarioError::single(source, "", format!("cannot read the file: {e}")))?;
        let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned());
        (source.to_string(), text, stem.unwrap_or_default())
    } else if let Some(text) = builtin_source(source) {
        let name = source.trim_end_matches(".toml");
        (
            format!("built-in {name}"),
            text.to_string(),
            name.to_string(),
        )
    } else {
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
    let mut scenario = parse(&origin, &text, overrides)?;
    if scenario.name.is_empty() {
        scenario.name = stem;
    }
    Ok(scenario)
}

/// Parses scenario text, applies overrides and validates. `origin` names the source in errors.
pub fn parse(origin: &str, text: &str, overrides: &[String]) -> Result<Scenario, ScenarioError> {
    let fail = |problems: Vec<Problem>| ScenarioError {
        origin: origin.to_string(),
        problems,
    };
    let mut table: toml::Table = text
        .parse()
        .map_err(|e: toml::de::Error| fail(vec![Problem::new("", e.to_string().trim_end())]))?;
    let mut overridden = Vec::new();
    for arg in overrides {
        let o = Override::parse(arg).map_err(|p| fail(vec![p]))?;
        o.apply(&mut table).map_err(|p| fail(vec![p]))?;
        overridden.push(o.key);
    }
    let scenario: Scenario = serde_path_to_error::deserialize(toml::Value::Table(table.clone()))
        .map_err(|e| {
            let key = typed_key(&table, &e);
            let from_set = overridden.iter().any(|k| key.starts_with(k.as_str()));
            let hint = if from_set { " (from --set)" } else { "" };
            fail(vec![Problem::new(
                key,
                format!("{}{hint}", e.inner().message()),
            )])
        })?;
    let problems = validate::validate(&scenario);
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
    /// This scenario as TOML text, as a file would hold it (unset gains stay unset).
    pub fn to_toml(&self) -> Result<String, ScenarioError> {
        toml::to_string(self).map_err(|e| {
            ScenarioError::single(&self.name, "", format!("cannot write as TOML: {e}"))
        })
    }

    /// A copy with `--set` style overrides applied and validated.
    pub fn with_overrides(&self, overrides: &[String]) -> Result<Scenario, ScenarioError> {
        parse(&self.name, &self.to_toml()?, overrides)
    }
}

impl ControllerConfig {
    /// Names of the gains that are set but that `self.kind` does not read.
    pub fn unused_keys(&self) -> Vec<&'static str> {
        let kinematic = matches!(
            self.kind,
            ControllerKind::Geso | ControllerKind::ComputedTorque | ControllerKind::Kanayama
        );
        let dynamic = matches!(
            self.kind,
            ControllerKind::Geso | ControllerKind::ComputedTorque
        );
        let oscillator = self.kind == ControllerKind::Oscillator;
        let open_loop = self.kind == ControllerKind::OpenLoop;
        let fields: [(&'static str, bool, bool); 17] = [
            ("controller.k", self.k.is_some(), kinematic),
            ("controller.lambda", self.lambda.is_some(), dynamic),
            (
                "controller.omega_o",
                self.omega_o.is_some(),
                self.kind == ControllerKind::Geso,
            ),
            ("controller.k1", self.k1.is_some(), oscillator),
            ("controller.k2", self.k2.is_some(), oscillator),
            ("controller.rho", self.rho.is_some(), oscillator),
            ("controller.eps3", self.eps3.is_some(), oscillator),
            ("controller.phi0", self.phi0.is_some(), oscillator),
            ("controller.alpha", self.alpha.is_some(), oscillator),
            ("controller.eps", self.eps.is_some(), oscillator),
            ("controller.xi0", self.xi0.is_some(), oscillator),
            ("controller.gamma", self.gamma.is_some(), oscillator),
            (
                "controller.velocity_scaling",
                self.velocity_scaling.is_some(),
                oscillator,
            ),
            (
                "controller.time_scaling",
                self.time_scaling.is_some(),
                oscillator,
            ),
            ("controller.signal", self.signal.is_some(), open_loop),
            ("controller.value", self.value.is_some(), open_loop),
            ("controller.schedule", self.schedule.is_some(), open_loop),
        ];
        fields
            .into_iter()
            .filter(|&(_, set, used)| set && !used)
            .map(|(key, _, _)| key)
            .collect()
    }
}
