//! Errors of scenario loading: every problem names its source and the dotted key it is about.

use std::fmt;

/// One thing wrong with a scenario, tied to a dotted key such as `robot.mc`.
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    /// The dotted key the problem is about (empty for a whole-file syntax error).
    pub key: String,
    /// What is wrong and what is allowed.
    pub message: String,
}

impl Problem {
    /// A problem with `key`.
    pub fn new(key: impl Into<String>, message: impl Into<String>) -> Self {
        Self {
            key: key.into(),
            message: message.into(),
        }
    }
}

impl fmt::Display for Problem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.key.is_empty() {
            write!(f, "{}", self.message)
        } else {
            write!(f, "{}: {}", self.key, self.message)
        }
    }
}

/// A scenario that could not be read, parsed or validated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub struct ScenarioError {
    /// Where the scenario came from: a file path or `built-in NAME`.
    pub origin: String,
    /// Everything that is wrong with it (at least one entry).
    pub problems: Vec<Problem>,
}

impl ScenarioError {
    /// An error with a single problem.
    pub fn single(origin: &str, key: impl Into<String>, message: impl Into<String>) -> Self {
        Self {
            origin: origin.to_string(),
            problems: vec![Problem::new(key, message)],
        }
    }
}

impl fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.problems.as_slice() {
            [one] => write!(f, "scenario {}: {one}", self.origin),
            many => {
                write!(f, "scenario {} has {} problems:", self.origin, many.len())?;
                for p in many {
                    write!(f, "\n  - {p}")?;
                }
                Ok(())
            }
        }
    }
}
