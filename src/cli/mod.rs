//! Subcommands of the `skidpad` binary and their exit codes: 0 ok, 1 diverged, 2 bad input.

/// Prints a line to stdout like `println!`, but a closed pipe (`skidpad lessons | head`) only
/// ends the output instead of panicking.
macro_rules! emit {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout(), $($arg)*);
    }};
}

mod output;
mod progress;
mod replay;
mod run;
mod shot;
mod size;
mod sweep;

use clap::Args;

pub use replay::{ReplayArgs, replay};
pub use run::{RunArgs, run};
pub use shot::{ShotArgs, shot};
pub use sweep::{SweepArgs, sweep};

use skidpad::scenario::{self, BUILTIN, Scenario};
use skidpad::sim::Divergence;

/// How a subcommand failed.
#[derive(Debug)]
pub enum CliError {
    /// A bad scenario, override or path (exit code 2).
    BadInput(anyhow::Error),
    /// The simulation diverged (exit code 1).
    Diverged(Divergence),
    /// The simulation diverged, as the session reported it (exit code 1).
    DivergedAt(String),
}

impl<E: Into<anyhow::Error>> From<E> for CliError {
    fn from(e: E) -> Self {
        Self::BadInput(e.into())
    }
}

/// The scenario to load and its overrides.
#[derive(Debug, Args)]
pub struct ScenarioArgs {
    /// A scenario file, or the name of a built-in scenario (see `skidpad scenarios`).
    pub scenario: String,
    /// Override a scenario field by its dotted path, e.g. --set controller.k=[1,1,2]
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
}

impl ScenarioArgs {
    /// Loads and validates the scenario, with `extra` overrides applied after `--set`.
    pub fn load(&self, extra: &[String]) -> Result<Scenario, CliError> {
        let overrides: Vec<String> = self.set.iter().chain(extra).cloned().collect();
        let scenario = scenario::load(&self.scenario, &overrides)?;
        for key in scenario.unused_keys() {
            eprintln!(
                "warning: {key} is set but controller.kind = {} does not use it",
                scenario.controller.kind.name()
            );
        }
        Ok(scenario)
    }
}

/// Arguments of `skidpad open`.
#[derive(Debug, Args)]
pub struct OpenArgs {
    #[command(flatten)]
    scenario: ScenarioArgs,
}

/// The scenario the window opens on when no command is given.
pub const DEFAULT_SCENARIO: &str = "ellipse_ice";

impl OpenArgs {
    /// `skidpad open ellipse_ice`.
    pub fn default_scenario() -> Self {
        Self {
            scenario: ScenarioArgs {
                scenario: DEFAULT_SCENARIO.to_string(),
                set: Vec::new(),
            },
        }
    }
}

/// `skidpad open`: the window, until it is closed.
pub fn open(args: &OpenArgs) -> Result<(), CliError> {
    let scenario = args.scenario.load(&[])?;
    skidpad::app::open(scenario)?;
    Ok(())
}

/// Arguments of `skidpad check`.
#[derive(Debug, Args)]
pub struct CheckArgs {
    #[command(flatten)]
    scenario: ScenarioArgs,
}

/// `skidpad check`: validates and prints what the scenario sets up.
pub fn check(args: &CheckArgs) -> Result<(), CliError> {
    let s = args.scenario.load(&[])?;
    emit!(
        "{}: ok — {} robot on the {} plant, {} controller, {} reference, {} s at dt = {} s",
        s.name,
        s.robot.kind_name(),
        s.plant.kind.name(),
        s.controller.kind.name(),
        s.reference.kind_name(),
        s.duration,
        s.dt
    );
    emit!("  {}", size::RunSize::of(&s, 1).describe());
    Ok(())
}

/// `skidpad lessons`: the built-in scenarios that teach something, with their lesson.
pub fn list_lessons() {
    for (name, _) in BUILTIN {
        if let Ok(s) = scenario::load(name, &[])
            && !s.lesson.is_empty()
        {
            emit!(
                "{name}\n  {}\n  open it with: skidpad open {name}\n",
                s.lesson
            );
        }
    }
}

/// `skidpad scenarios`: the built-in scenarios with their descriptions.
pub fn list_scenarios() {
    for (name, _) in BUILTIN {
        let description = scenario::load(name, &[])
            .map(|s| s.description)
            .unwrap_or_else(|e| format!("(invalid: {e})"));
        emit!("{name:<22} {description}");
    }
}
