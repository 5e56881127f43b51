//! `--set key=value` overrides, applied to the parsed TOML tree before it is typed.
//!
//! The value is read as a TOML value (`36`, `[1, 1, 2]`, `true`, `"text"`); anything that is not
//! valid TOML is taken as a bare string, so `--set controller.kind=computed_torque` works.
//! Unknown keys and wrong types are caught afterwards, when the tree is deserialised.

use toml::{Table, Value};

use super::error::Problem;

/// One parsed `--set` argument.
#[derive(Debug, Clone, PartialEq)]
pub struct Override {
    /// The dotted key, e.g. `controller.k`.
    pub key: String,
    /// The new value.
    pub value: Value,
}

impl Override {
    /// Parses `key=value`.
    pub fn parse(arg: &str) -> Result<Self, Problem> {
        let Some((key, raw)) = arg.split_once('=') else {
            return Err(Problem::new(
                arg,
                "--set needs the form key=value, for example --set robot.mc=36",
            ));
        };
        let key = key.trim();
        if key.is_empty() || key.split('.').any(|part| part.trim().is_empty()) {
            return Err(Problem::new(
                key,
                "--set key must be a dotted path such as controller.k",
            ));
        }
        let raw = raw.trim();
        let value = format!("v = {raw}")
            .parse::<Table>()
            .ok()
            .and_then(|mut t| t.remove("v"))
            .unwrap_or_else(|| Value::String(raw.to_string()));
        Ok(Self {
            key: key.to_string(),
            value,
        })
    }

    /// Writes the value into `table`, creating the intermediate tables it needs.
    pub fn apply(&self, table: &mut Table) -> Result<(), Problem> {
        let parts: Vec<&str> = self.key.split('.').map(str::trim).collect();
        let (last, parents) = parts.split_last().expect("a key has at least one part");
        let mut node = table;
        for (depth, part) in parents.iter().enumerate() {
            let entry = node
                .entry(part.to_string())
                .or_insert_with(|| Value::Table(Table::new()));
            node = match entry {
                Value::Table(t) => t,
                _ => {
                    return Err(Problem::new(
                        parts[..=depth].join("."),
                        format!("is a value, not a section, so {} cannot be set", self.key),
                    ));
                }
            };
        }
        node.insert(last.to_string(), self.value.clone());
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_are_read_as_toml_or_bare_strings() {
        let o = Override::parse("controller.k=[1,1,2]").unwrap();
        assert_eq!(o.key, "controller.k");
        assert_eq!(
            o.value,
            Value::Array(vec![1.into(), 1.into(), 2.into()]),
            "an array literal stays an array"
        );
        let o = Override::parse("controller.kind=computed_torque").unwrap();
        assert_eq!(o.value, Value::String("computed_torque".into()));
        assert_eq!(
            Override::parse("robot.mc=36").unwrap().value,
            Value::Integer(36)
        );
    }

    #[test]
    fn malformed_arguments_name_the_fix() {
        assert!(
            Override::parse("robot.mc")
                .unwrap_err()
                .message
                .contains("key=value")
        );
        assert!(Override::parse("robot..mc=1").is_err());
        assert!(Override::parse("=1").is_err());
    }

    #[test]
    fn apply_creates_sections_and_refuses_to_descend_into_values() {
        let mut t = Table::new();
        Override::parse("robot.mc=36")
            .unwrap()
            .apply(&mut t)
            .unwrap();
        assert_eq!(t["robot"]["mc"], Value::Integer(36));
        let err = Override::parse("robot.mc.x=1")
            .unwrap()
            .apply(&mut t)
            .unwrap_err();
        assert_eq!(err.key, "robot.mc");
    }
}
