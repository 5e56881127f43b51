//! How the conditions of a candidate become one number (docs/model.md L): the mean, the worst
//! case, or the CVaR, the mean of the worst fraction. A diverged run counts as +∞.

use std::fmt;

/// The aggregate over conditions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Aggregate {
    /// The mean over the conditions.
    Mean,
    /// The worst condition.
    Max,
    /// The mean of the worst `fraction` of the conditions (at least one), in (0, 1].
    Cvar(f64),
}

impl Aggregate {
    /// Parses `mean`, `max` or `cvar:F` with F in (0, 1]; the message gives the allowed forms.
    pub fn parse(text: &str) -> Result<Self, String> {
        let allowed = "allowed: mean, max or cvar:F with F in (0, 1], e.g. cvar:0.25";
        match text.trim() {
            "mean" => Ok(Self::Mean),
            "max" => Ok(Self::Max),
            other => {
                let fraction = other
                    .strip_prefix("cvar:")
                    .ok_or_else(|| format!("--aggregate {other:?}: {allowed}"))?;
                match fraction.trim().parse::<f64>() {
                    Ok(f) if f > 0.0 && f <= 1.0 => Ok(Self::Cvar(f)),
                    _ => Err(format!(
                        "--aggregate {other:?}: the fraction {fraction:?} is not in (0, 1]; {allowed}"
                    )),
                }
            }
        }
    }

    /// The aggregate of `values` (one per condition; +∞ for a diverged run). Empty: +∞.
    pub fn of(self, values: &[f64]) -> f64 {
        if values.is_empty() {
            return f64::INFINITY;
        }
        let mut worst_first = values.to_vec();
        worst_first.sort_by(|a, b| b.total_cmp(a));
        let count = match self {
            Self::Mean => values.len(),
            Self::Max => 1,
            // The worst ⌈F n⌉ conditions; the guard keeps 0.25 × 4 from becoming 1.0000000001.
            Self::Cvar(f) => ((f * values.len() as f64 - 1e-9).ceil() as usize).max(1),
        };
        let worst = &worst_first[..count.min(values.len())];
        if worst.iter().any(|v| v.is_infinite()) {
            return f64::INFINITY;
        }
        worst.iter().sum::<f64>() / worst.len() as f64
    }
}

impl fmt::Display for Aggregate {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Mean => write!(f, "mean"),
            Self::Max => write!(f, "max"),
            Self::Cvar(fraction) => write!(f, "cvar:{fraction}"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SET: [f64; 8] = [3.0, 1.0, 4.0, 1.0, 5.0, 9.0, 2.0, 6.0];

    #[test]
    fn the_aggregates_of_a_fixed_set() {
        assert_eq!(Aggregate::Mean.of(&SET), 31.0 / 8.0);
        assert_eq!(Aggregate::Max.of(&SET), 9.0);
        // The worst quarter of eight: 9 and 6.
        assert_eq!(Aggregate::Cvar(0.25).of(&SET), 7.5);
        // The worst half: 9, 6, 5, 4.
        assert_eq!(Aggregate::Cvar(0.5).of(&SET), 6.0);
        // A fraction that is not a whole count rounds up: 0.3 × 8 = 2.4 → the worst three.
        assert_eq!(Aggregate::Cvar(0.3).of(&SET), 20.0 / 3.0);
        // CVaR at 1 is the mean, and at a tiny fraction the worst case.
        assert_eq!(Aggregate::Cvar(1.0).of(&SET), Aggregate::Mean.of(&SET));
        assert_eq!(Aggregate::Cvar(1e-6).of(&SET), 9.0);
    }

    #[test]
    fn a_diverged_run_is_infinite_where_it_is_counted() {
        let with = [0.1, f64::INFINITY, 0.2, 0.3];
        assert_eq!(Aggregate::Mean.of(&with), f64::INFINITY);
        assert_eq!(Aggregate::Max.of(&with), f64::INFINITY);
        assert_eq!(Aggregate::Cvar(0.25).of(&with), f64::INFINITY);
        assert_eq!(Aggregate::Mean.of(&[]), f64::INFINITY);
    }

    #[test]
    fn parsing_names_the_allowed_forms() {
        assert_eq!(Aggregate::parse("mean"), Ok(Aggregate::Mean));
        assert_eq!(Aggregate::parse("cvar:0.25"), Ok(Aggregate::Cvar(0.25)));
        for bad in ["median", "cvar:0", "cvar:1.5", "cvar:x", "cvar:"] {
            let e = Aggregate::parse(bad).unwrap_err();
            assert!(e.contains("mean, max or cvar:F"), "{bad}: {e}");
        }
        assert_eq!(Aggregate::Cvar(0.25).to_string(), "cvar:0.25");
    }
}
