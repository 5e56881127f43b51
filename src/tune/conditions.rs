//! The conditions of `skidpad tune` (docs/model.md L): each `--over KEY=v1,v2,…` is one axis,
//! and every candidate runs the cartesian product of the axes, with the same values and seeds
//! each time (common random numbers).

/// One axis of conditions.
#[derive(Debug, Clone, PartialEq)]
pub struct Over {
    /// Dotted key, `terrain.patches.0.mu` or `sensors.seed`.
    pub key: String,
    /// Its values, as `--set` reads them.
    pub values: Vec<String>,
}

impl Over {
    /// Parses `KEY=v1,v2,…` (commas inside brackets belong to a value: `k=[1,1,2],[2,2,2]`).
    pub fn parse(arg: &str) -> Result<Self, String> {
        let err = |why: &str| {
            format!(
                "--over {arg:?}: {why}; expected KEY=v1,v2,…, e.g. terrain.patches.0.mu=0.08,0.15,0.3"
            )
        };
        let (key, list) = arg.split_once('=').ok_or_else(|| err("no '='"))?;
        let key = key.trim();
        if key.is_empty() {
            return Err(err("the key is empty"));
        }
        let values = split_top_level(list);
        if values.iter().any(String::is_empty) {
            return Err(err("a value is empty"));
        }
        Ok(Self {
            key: key.to_string(),
            values,
        })
    }
}

/// Splits at the commas outside brackets and quotes.
fn split_top_level(list: &str) -> Vec<String> {
    let mut out = Vec::new();
    let (mut depth, mut quoted, mut current) = (0i32, false, String::new());
    for c in list.chars() {
        match c {
            '"' => quoted = !quoted,
            '[' | '{' if !quoted => depth += 1,
            ']' | '}' if !quoted => depth -= 1,
            ',' if depth == 0 && !quoted => {
                out.push(current.trim().to_string());
                current.clear();
                continue;
            }
            _ => {}
        }
        current.push(c);
    }
    out.push(current.trim().to_string());
    out
}

/// The cartesian product of the axes; without axes, one condition: the scenario as it is.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Conditions {
    /// The axes; the first varies slowest.
    pub axes: Vec<Over>,
}

impl Conditions {
    /// The product of `axes`; a key given twice is refused.
    pub fn new(axes: Vec<Over>) -> Result<Self, String> {
        match crate::sweep::first_repeated(axes.iter().map(|a| a.key.as_str())) {
            Some(key) => Err(format!(
                "--over {key} is given twice: give each key one list"
            )),
            None => Ok(Self { axes }),
        }
    }

    /// Number of conditions.
    pub fn len(&self) -> usize {
        self.axes.iter().map(|a| a.values.len()).product()
    }

    /// True if there is only the scenario's own condition.
    pub fn is_empty(&self) -> bool {
        self.axes.is_empty()
    }

    /// The `--set` overrides of each condition, the last axis varying fastest.
    pub fn overrides(&self) -> Vec<Vec<String>> {
        let sizes: Vec<usize> = self.axes.iter().map(|a| a.values.len()).collect();
        (0..self.len())
            .map(|index| {
                crate::sweep::positions(index, &sizes)
                    .iter()
                    .zip(&self.axes)
                    .map(|(&i, axis)| format!("{}={}", axis.key, axis.values[i]))
                    .collect()
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_product_of_two_axes_in_order() {
        let c = Conditions::new(vec![
            Over::parse("terrain.patches.0.mu=0.08,0.15").unwrap(),
            Over::parse("sensors.seed=0,1,2").unwrap(),
        ])
        .unwrap();
        assert_eq!(c.len(), 6);
        let all = c.overrides();
        assert_eq!(all[0], ["terrain.patches.0.mu=0.08", "sensors.seed=0"]);
        assert_eq!(all[5], ["terrain.patches.0.mu=0.15", "sensors.seed=2"]);
        assert_eq!(
            Conditions::default().overrides(),
            vec![Vec::<String>::new()]
        );
    }

    #[test]
    fn lists_keep_their_commas_and_bad_input_names_the_form() {
        let o = Over::parse("controller.k=[1, 1, 2],[2,2,2]").unwrap();
        assert_eq!(o.values, ["[1, 1, 2]", "[2,2,2]"]);
        for bad in ["sensors.seed", "=1,2", "sensors.seed=1,,2"] {
            assert!(Over::parse(bad).unwrap_err().contains("KEY=v1,v2"), "{bad}");
        }
        let twice = Conditions::new(vec![
            Over::parse("sensors.seed=0").unwrap(),
            Over::parse("sensors.seed=1").unwrap(),
        ]);
        assert!(twice.unwrap_err().contains("twice"));
    }
}
