//! The search box of `skidpad tune` (docs/model.md L): each `--param KEY=LO:HI[:log]` is one
//! coordinate in [0, 1], linear or logarithmic between its ends. A vector key moves all its
//! elements together; `key[i]` moves one.

use crate::math;
use crate::scenario::{Scenario, ScenarioError, params};

/// One searched key and its box.
#[derive(Debug, Clone, PartialEq)]
pub struct Knob {
    /// Dotted key, `controller.omega_o` or `controller.k[1]`.
    pub key: String,
    /// Lower end of the box.
    pub lo: f64,
    /// Upper end of the box.
    pub hi: f64,
    /// The coordinate is logarithmic (`:log`).
    pub log: bool,
    /// The argument as given.
    pub spec: String,
}

impl Knob {
    /// Parses `KEY=LO:HI` or `KEY=LO:HI:log`; the message names the argument and the form.
    pub fn parse(arg: &str) -> Result<Self, String> {
        let err = |why: &str| {
            format!(
                "--param {arg:?}: {why}; expected KEY=LO:HI or KEY=LO:HI:log, \
                 e.g. controller.omega_o=5:300:log"
            )
        };
        let (key, range) = arg.split_once('=').ok_or_else(|| err("no '='"))?;
        let key = key.trim();
        if key.is_empty() {
            return Err(err("the key is empty"));
        }
        let parts: Vec<&str> = range.split(':').map(str::trim).collect();
        let (lo, hi, log) = match parts[..] {
            [lo, hi] => (lo, hi, false),
            [lo, hi, "log"] => (lo, hi, true),
            [_, _, other] => return Err(err(&format!("{other:?} is not \"log\""))),
            _ => return Err(err("the box needs two ends")),
        };
        let number = |s: &str, what: &str| {
            s.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| err(&format!("{what} {s:?} is not a finite number")))
        };
        let (lo, hi) = (number(lo, "LO")?, number(hi, "HI")?);
        if lo >= hi {
            return Err(err("LO must be below HI"));
        }
        if log && lo <= 0.0 {
            return Err(err("a log box needs LO > 0"));
        }
        Ok(Self {
            key: key.to_string(),
            lo,
            hi,
            log,
            spec: format!("{key}={}", range.trim()),
        })
    }

    /// The value at coordinate `y` (clamped to [0, 1]); the ends are exact.
    pub fn value(&self, y: f64) -> f64 {
        let y = y.clamp(0.0, 1.0);
        if y == 0.0 {
            return self.lo;
        }
        if y == 1.0 {
            return self.hi;
        }
        if self.log {
            math::exp(math::ln(self.lo) + y * (math::ln(self.hi) - math::ln(self.lo)))
        } else {
            self.lo + y * (self.hi - self.lo)
        }
    }

    /// The coordinate of `value`, clamped into the box.
    pub fn coordinate(&self, value: f64) -> f64 {
        let y = if self.log {
            (math::ln(value.max(f64::MIN_POSITIVE)) - math::ln(self.lo))
                / (math::ln(self.hi) - math::ln(self.lo))
        } else {
            (value - self.lo) / (self.hi - self.lo)
        };
        y.clamp(0.0, 1.0)
    }
}

/// The box of a tuning run, checked against its scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct Space {
    /// The searched keys, one coordinate each.
    pub knobs: Vec<Knob>,
    /// For each knob, the length of the vector it moves whole (`None`: a number or an element).
    lengths: Vec<Option<usize>>,
    /// For each knob, the scenario's own value (the first element of a vector).
    start: Vec<f64>,
}

impl Space {
    /// The box of `knobs` on `scenario`: every key must hold a number or a vector of numbers
    /// there, each once, and both ends of its box must be values the scenario accepts.
    pub fn new(knobs: Vec<Knob>, scenario: &Scenario) -> Result<Self, ScenarioError> {
        let table = toml::Table::try_from(scenario).map_err(|e| {
            ScenarioError::single(&scenario.name, "", format!("cannot read its values: {e}"))
        })?;
        let mut lengths = Vec::new();
        let mut start = Vec::new();
        for (i, knob) in knobs.iter().enumerate() {
            let fail = |why: String| ScenarioError::single(&scenario.name, &knob.key, why);
            if knobs[..i].iter().any(|k| k.key == knob.key) {
                return Err(fail(
                    "is given twice with --param: search each key once".into(),
                ));
            }
            let (length, own) = match params::lookup(&table, &knob.key) {
                Some(toml::Value::Float(v)) => (None, *v),
                Some(toml::Value::Integer(v)) => (None, *v as f64),
                Some(toml::Value::Array(items)) => {
                    let first = items.first().and_then(toml::Value::as_float);
                    match first {
                        Some(v) => (Some(items.len()), v),
                        None => return Err(fail("is not a vector of numbers".into())),
                    }
                }
                Some(_) => return Err(fail("is not a number: --param searches numbers".into())),
                None => {
                    return Err(fail(
                        "is not a number of this scenario (see `skidpad keys`)".into(),
                    ));
                }
            };
            lengths.push(length);
            start.push(own);
        }
        let space = Self {
            knobs,
            lengths,
            start,
        };
        // Both corners of the box must load: a bad end is found before any run.
        for y in [0.0, 1.0] {
            let corner = vec![y; space.knobs.len()];
            scenario.with_overrides(&space.overrides(&corner))?;
        }
        Ok(space)
    }

    /// Number of coordinates.
    pub fn dim(&self) -> usize {
        self.knobs.len()
    }

    /// The values at coordinates `y`, one per knob; at the start's own coordinate, the
    /// scenario's own value exactly (the round trip through a logarithm is not exact).
    pub fn values(&self, y: &[f64]) -> Vec<f64> {
        self.knobs
            .iter()
            .zip(&self.start)
            .zip(y)
            .map(|((k, &own), &y)| {
                if y == k.coordinate(own) && (k.lo..=k.hi).contains(&own) {
                    own
                } else {
                    k.value(y)
                }
            })
            .collect()
    }

    /// The `--set` overrides of coordinates `y`.
    pub fn overrides(&self, y: &[f64]) -> Vec<String> {
        self.knobs
            .iter()
            .zip(&self.lengths)
            .zip(self.values(y))
            .map(|((knob, length), v)| match length {
                Some(n) => {
                    let items = vec![format!("{v}"); *n];
                    format!("{}=[{}]", knob.key, items.join(", "))
                }
                None => format!("{}={v}", knob.key),
            })
            .collect()
    }

    /// The coordinates of the scenario's own values, clamped into the box.
    pub fn start(&self) -> Vec<f64> {
        self.knobs
            .iter()
            .zip(&self.start)
            .map(|(k, &v)| k.coordinate(v))
            .collect()
    }

    /// How aggressive coordinates `y` are: the sum of the coordinates, so that smaller
    /// bandwidths and gains score lower.
    pub fn aggressiveness(y: &[f64]) -> f64 {
        y.iter().sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_log_box_maps_its_ends_and_middle() {
        let k = Knob::parse("controller.omega_o=5:320:log").unwrap();
        assert_eq!((k.value(0.0), k.value(1.0)), (5.0, 320.0));
        assert!((k.value(0.5) - 40.0).abs() < 1e-9, "the geometric middle");
        assert!((k.coordinate(40.0) - 0.5).abs() < 1e-12);
        assert_eq!(k.coordinate(1000.0), 1.0, "clamped");
        let lin = Knob::parse("terrain.mu=0.1:0.5").unwrap();
        assert!((lin.value(0.25) - 0.2).abs() < 1e-12);
    }

    #[test]
    fn bad_boxes_say_what_is_wrong_and_the_form() {
        for (arg, why) in [
            ("controller.omega_o", "no '='"),
            ("controller.omega_o=5", "two ends"),
            ("controller.omega_o=300:5", "below HI"),
            ("controller.omega_o=0:5:log", "LO > 0"),
            ("controller.omega_o=1:5:lin", "not \"log\""),
            ("controller.omega_o=1:inf", "not a finite number"),
        ] {
            let e = Knob::parse(arg).unwrap_err();
            assert!(e.contains(why) && e.contains("KEY=LO:HI"), "{arg}: {e}");
        }
    }

    #[test]
    fn a_vector_key_moves_every_element_and_an_element_key_one() {
        let s = crate::scenario::load("ellipse_ice", &[]).unwrap();
        let knobs = vec![
            Knob::parse("controller.lambda=2:100:log").unwrap(),
            Knob::parse("controller.k[1]=0.5:4").unwrap(),
        ];
        let space = Space::new(knobs, &s).unwrap();
        let y = space.start();
        assert_eq!(space.values(&y)[0], 20.0, "λ = 20 to start, exactly");
        let overrides = space.overrides(&[0.0, 1.0]);
        assert_eq!(overrides, ["controller.lambda=[2, 2]", "controller.k[1]=4"]);
        let moved = s.with_overrides(&overrides).unwrap();
        assert_eq!(moved.controller.lambda, [2.0, 2.0]);
        assert_eq!(moved.controller.k, [1.0, 4.0, 2.0]);
    }

    #[test]
    fn a_box_outside_the_table_names_the_key() {
        let s = crate::scenario::load("ellipse_ice", &[]).unwrap();
        let e = Space::new(
            vec![Knob::parse("controller.omega_o=5:50000:log").unwrap()],
            &s,
        )
        .unwrap_err();
        assert_eq!(e.problems[0].key, "controller.omega_o", "{e}");
        let e = Space::new(vec![Knob::parse("controller.nope=1:2").unwrap()], &s).unwrap_err();
        assert_eq!(e.problems[0].key, "controller.nope", "{e}");
    }
}
