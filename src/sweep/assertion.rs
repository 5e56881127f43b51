//! `--assert 'metric OP number'`: a check of a run's metrics that a CI pipeline can gate on.

use super::{Metric, SweepRow};

/// A comparison of `--assert`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Comparison {
    /// `<`
    Less,
    /// `<=`
    LessOrEqual,
    /// `>`
    Greater,
    /// `>=`
    GreaterOrEqual,
    /// `==`
    Equal,
}

impl Comparison {
    /// The operators, longest first so that `<=` is not read as `<`.
    const ALL: [(&'static str, Comparison); 5] = [
        ("<=", Self::LessOrEqual),
        (">=", Self::GreaterOrEqual),
        ("==", Self::Equal),
        ("<", Self::Less),
        (">", Self::Greater),
    ];

    fn holds(self, value: f64, bound: f64) -> bool {
        match self {
            Self::Less => value < bound,
            Self::LessOrEqual => value <= bound,
            Self::Greater => value > bound,
            Self::GreaterOrEqual => value >= bound,
            Self::Equal => value == bound,
        }
    }
}

/// One `--assert`: a metric of the run summary, a comparison and a number.
#[derive(Debug, Clone, PartialEq)]
pub struct Assertion {
    /// The metric compared.
    pub metric: Metric,
    comparison: Comparison,
    bound: f64,
    /// The assertion as given, for messages.
    pub text: String,
}

/// Why an assertion did not hold.
#[derive(Debug, Clone, PartialEq)]
pub enum Failure {
    /// The metric's value breaks the comparison.
    Broken {
        /// The assertion as given.
        text: String,
        /// The metric's value.
        value: f64,
    },
    /// The metric has no value for this scenario (`icr_in_band` on a diff-drive robot).
    NoValue {
        /// The assertion as given.
        text: String,
    },
}

impl std::fmt::Display for Failure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Broken { text, value } => {
                write!(f, "--assert '{text}' failed: the value is {value}")
            }
            Self::NoValue { text } => {
                write!(
                    f,
                    "--assert '{text}': the metric has no value for this scenario"
                )
            }
        }
    }
}

impl Assertion {
    /// Parses `metric OP number`, OP one of `<`, `<=`, `>`, `>=`, `==`.
    pub fn parse(text: &str) -> Result<Self, String> {
        let names: Vec<&str> = Metric::ALL.iter().map(|m| m.name()).collect();
        let form = || {
            format!(
                "--assert {text:?}: expected METRIC OP NUMBER, OP one of <, <=, >, >=, == \
                 (for example 'rms_e_pos < 0.001'); metrics: {}",
                names.join(", ")
            )
        };
        let (at, symbol, comparison) = Comparison::ALL
            .iter()
            .filter_map(|&(symbol, c)| text.find(symbol).map(|at| (at, symbol, c)))
            .min_by_key(|(at, symbol, _)| (*at, std::cmp::Reverse(symbol.len())))
            .ok_or_else(form)?;
        let name = text[..at].trim();
        let number = text[at + symbol.len()..].trim();
        let metric = Metric::ALL
            .into_iter()
            .find(|m| m.name() == name)
            .ok_or_else(|| {
                format!(
                    "--assert {text:?}: no metric {name:?}; metrics: {}",
                    names.join(", ")
                )
            })?;
        let bound = number
            .parse::<f64>()
            .ok()
            .filter(|b| b.is_finite())
            .ok_or_else(form)?;
        Ok(Self {
            metric,
            comparison,
            bound,
            text: text.trim().to_string(),
        })
    }

    /// Checks the assertion against a run's metrics.
    pub fn check(&self, row: &SweepRow) -> Result<(), Failure> {
        let text = self.text.clone();
        match self.metric.of(row) {
            None => Err(Failure::NoValue { text }),
            Some(value) if self.comparison.holds(value, self.bound) => Ok(()),
            Some(value) => Err(Failure::Broken { text, value }),
        }
    }
}

/// Checks every assertion against one run's metrics: the messages of those that broke, or the
/// first whose metric has no value for the run (a bad input rather than a failure).
pub fn broken(assertions: &[Assertion], row: &SweepRow) -> Result<Vec<String>, Failure> {
    let mut broken = Vec::new();
    for a in assertions {
        match a.check(row) {
            Ok(()) => {}
            Err(no_value @ Failure::NoValue { .. }) => return Err(no_value),
            Err(failure) => broken.push(failure.to_string()),
        }
    }
    Ok(broken)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(rms: f64) -> SweepRow {
        SweepRow {
            index: 0,
            values: Vec::new(),
            rms_e_pos: rms,
            max_e_pos: 0.0,
            final_e_pos: 0.0,
            saturation: Some(0.0),
            max_v_omega: 0.0,
            icr_in_band: None,
            diverged_at: None,
        }
    }

    #[test]
    fn each_comparison_holds_where_it_should() {
        let holds = |text: &str, rms: f64| Assertion::parse(text).unwrap().check(&row(rms)).is_ok();
        assert!(holds("rms_e_pos < 0.001", 0.0005));
        assert!(!holds("rms_e_pos < 0.001", 0.001));
        assert!(holds("rms_e_pos<=0.001", 0.001));
        assert!(holds("rms_e_pos > 1e-6", 0.001));
        assert!(!holds("rms_e_pos >= 0.01", 0.001));
        assert!(holds("saturation_pct == 0", 1.0));
        let broken = Assertion::parse("rms_e_pos < 0.001")
            .unwrap()
            .check(&row(0.25));
        assert_eq!(
            broken.unwrap_err().to_string(),
            "--assert 'rms_e_pos < 0.001' failed: the value is 0.25"
        );
        let none = Assertion::parse("icr_in_band > 0.9")
            .unwrap()
            .check(&row(0.0));
        assert!(matches!(none, Err(Failure::NoValue { .. })));
    }

    #[test]
    fn a_bad_assertion_names_what_is_allowed() {
        let e = Assertion::parse("rms < 1").unwrap_err();
        assert!(
            e.contains("no metric \"rms\"") && e.contains("rms_e_pos"),
            "{e}"
        );
        let e = Assertion::parse("rms_e_pos ~ 1").unwrap_err();
        assert!(e.contains("OP one of"), "{e}");
        let e = Assertion::parse("rms_e_pos < one").unwrap_err();
        assert!(e.contains("METRIC OP NUMBER"), "{e}");
    }
}
