//! `--set key=value` overrides, applied to the parsed TOML tree before it is typed.
//!
//! The value is read as a TOML value (`36`, `[1, 1, 2]`, `true`, `"text"`); a plain word that is
//! not valid TOML is taken as a bare string, so `--set controller.kind=computed_torque` works.
//! A key may name a vector element or a list item, `controller.k[1]` or `controller.k.1`,
//! `terrain.patches.0.mu`. Unknown keys and wrong types are caught afterwards, when the tree is
//! deserialised.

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
                "needs the form key=value, for example robot.mc=36",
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
        let value = match format!("v = {raw}").parse::<Table>() {
            Ok(mut t) => t
                .remove("v")
                .unwrap_or_else(|| Value::String(raw.to_string())),
            Err(e) => {
                if raw.parse::<f64>().is_ok_and(|v| !v.is_finite()) {
                    return Err(Problem::new(key, format!("{raw} is not a finite number")));
                }
                if raw.starts_with(['[', '{', '"', '\'']) {
                    let why = e.message().trim().to_string();
                    return Err(Problem::new(key, format!("{raw} is not valid TOML: {why}")));
                }
                Value::String(raw.to_string())
            }
        };
        Ok(Self {
            key: key.replace('[', ".").replace(']', ""),
            value,
        })
    }

    /// True if the key names a vector element or list item (`controller.k.1`).
    pub fn is_element(&self) -> bool {
        self.key
            .split('.')
            .any(|p| !p.is_empty() && p.bytes().all(|b| b.is_ascii_digit()))
    }

    /// Writes the value into `table`, creating the intermediate tables it needs.
    pub fn apply(&self, table: &mut Table) -> Result<(), Problem> {
        let parts: Vec<&str> = self.key.split('.').map(str::trim).collect();
        let mut node = TreeMut::Table(table);
        for (depth, part) in parts.iter().enumerate() {
            let last = depth + 1 == parts.len();
            let here = || parts[..=depth].join(".");
            node = match node {
                TreeMut::Table(t) => {
                    if last {
                        if t.get(*part).is_some_and(Value::is_table) && !self.value.is_table() {
                            return Err(Problem::new(
                                here(),
                                format!(
                                    "is a section: set one of its keys, such as {}.<key>",
                                    here()
                                ),
                            ));
                        }
                        t.insert(part.to_string(), self.value.clone());
                        return Ok(());
                    }
                    let entry = t
                        .entry(part.to_string())
                        .or_insert_with(|| Value::Table(Table::new()));
                    TreeMut::of(entry)
                }
                TreeMut::Array(items) => {
                    let len = items.len();
                    let index =
                        part.parse::<usize>()
                            .ok()
                            .filter(|&i| i < len)
                            .ok_or_else(|| {
                                Problem::new(
                                    here(),
                                    format!(
                                        "{} has {len} elements: use an index from 0 to {}",
                                        parts[..depth].join("."),
                                        len.saturating_sub(1)
                                    ),
                                )
                            })?;
                    if last {
                        items[index] = self.value.clone();
                        return Ok(());
                    }
                    TreeMut::of(&mut items[index])
                }
                TreeMut::Leaf => {
                    return Err(Problem::new(
                        parts[..depth].join("."),
                        format!("is a value, not a section, so {} cannot be set", self.key),
                    ));
                }
            };
        }
        Ok(())
    }
}

/// Where a walk down a key has got to.
enum TreeMut<'a> {
    Table(&'a mut Table),
    Array(&'a mut Vec<Value>),
    Leaf,
}

impl<'a> TreeMut<'a> {
    fn of(value: &'a mut Value) -> Self {
        match value {
            Value::Table(t) => Self::Table(t),
            Value::Array(a) => Self::Array(a),
            _ => Self::Leaf,
        }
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
    fn elements_are_set_by_index_in_either_spelling() {
        let mut t: Table =
            "[controller]\nk = [1.0, 1.0, 2.0]\n[terrain]\npatches = [{ mu = 0.1 }]\n"
                .parse()
                .unwrap();
        for arg in [
            "controller.k[1]=5",
            "controller.k.2=7",
            "terrain.patches.0.mu=0.3",
        ] {
            let o = Override::parse(arg).unwrap();
            assert!(o.is_element());
            o.apply(&mut t).unwrap();
        }
        assert_eq!(
            t["controller"]["k"],
            Value::Array(vec![1.0.into(), 5.into(), 7.into()])
        );
        assert_eq!(t["terrain"]["patches"][0]["mu"], Value::Float(0.3));
        let err = Override::parse("controller.k.3=1")
            .unwrap()
            .apply(&mut t)
            .unwrap_err();
        assert!(err.message.contains("3 elements"), "{}", err.message);
    }

    #[test]
    fn values_that_are_not_numbers_or_toml_say_so() {
        let e = Override::parse("robot.mc=1e400").unwrap_err();
        assert!(e.message.contains("not a finite number"), "{}", e.message);
        let e = Override::parse("controller.k=[1, 2").unwrap_err();
        assert!(e.message.contains("not valid TOML"), "{}", e.message);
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
