//! Subcommands of the `skidpad` binary and their exit codes: 0 ok, 1 diverged, 2 bad input.

/// Prints a line to stdout like `println!`, but a closed pipe (`skidpad lessons | head`) only
/// ends the output instead of panicking.
macro_rules! emit {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout(), $($arg)*);
    }};
}

mod chart;
mod compare;
mod interrupt;
mod jobs;
mod keys;
mod output;
mod progress;
mod replay;
mod run;
mod shot;
mod size;
mod snapshots;
mod sweep;
mod tune;

use clap::Args;

pub use compare::{CompareArgs, compare};
pub use keys::{KeysArgs, keys};
pub use replay::{ReplayArgs, replay};
pub use run::{RunArgs, run};
pub use shot::{ShotArgs, shot};
pub use snapshots::{SnapshotsArgs, snapshots};
pub use sweep::{PlotArgs, SweepArgs, plot, sweep};
pub use tune::{TuneArgs, tune};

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
    /// `--assert` checks that did not hold, each named with its value (exit code 1).
    AssertionsFailed(Vec<String>),
    /// SIGINT or SIGTERM stopped the work; its files are closed whole (exit code 130 or 143).
    Interrupted {
        /// The signal.
        signal: interrupt::Signal,
        /// Where the work stopped and what its files hold.
        message: String,
    },
}

impl CliError {
    /// The process's exit code for this failure.
    pub fn exit_code(&self) -> u8 {
        match self {
            Self::BadInput(_) => 2,
            Self::Diverged(_) | Self::DivergedAt(_) | Self::AssertionsFailed(_) => 1,
            Self::Interrupted { signal, .. } => signal.exit_code(),
        }
    }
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
    /// Simulated time [s], overriding the scenario's `duration`.
    #[arg(long, value_name = "SECONDS", allow_negative_numbers = true)]
    pub duration: Option<f64>,
}

impl ScenarioArgs {
    /// The scenario `name` with overrides `set` and no duration of its own.
    pub fn named(name: String, set: Vec<String>) -> Self {
        Self {
            scenario: name,
            set,
            duration: None,
        }
    }

    /// The files this scenario reads, which no output may overwrite: the scenario file, if it
    /// names one rather than a built-in.
    pub fn inputs(&self) -> Vec<&std::path::Path> {
        scenario_file(&self.scenario).into_iter().collect()
    }

    /// `--metric-from T` as the override `metric_from=T` (none without the flag).
    pub fn metric_window(from: Option<f64>) -> Vec<String> {
        from.map(|t| format!("metric_from={t}"))
            .into_iter()
            .collect()
    }

    /// Loads and validates the scenario, with `--duration` and then `extra` overrides applied
    /// after `--set`.
    pub fn load(&self, extra: &[String]) -> Result<Scenario, CliError> {
        let duration = self.duration.map(|d| format!("duration={d}"));
        let overrides: Vec<String> = self
            .set
            .iter()
            .cloned()
            .chain(duration)
            .chain(extra.iter().cloned())
            .collect();
        let scenario = scenario::load(&self.scenario, &overrides)?;
        if scenario.error_window_from() != scenario.metric_from {
            log::warn!(
                "metric_from = {} s is past the end of the run (duration = {} s): the error \
                 metrics count from the start",
                scenario.metric_from,
                scenario.duration
            );
        }
        for warning in scenario.warnings() {
            log::warn!("{warning}");
        }
        Ok(scenario)
    }
}

/// The file that `scenario` (as given on the command line) reads, if it is a file.
pub fn scenario_file(scenario: &str) -> Option<&std::path::Path> {
    let path = std::path::Path::new(scenario);
    path.is_file().then_some(path)
}

/// Arguments of `skidpad open`.
#[derive(Debug, Default, Args)]
pub struct OpenArgs {
    /// A scenario file, or the name of a built-in scenario (default: ellipse_ice).
    scenario: Option<String>,
    /// Override a scenario field by its dotted path, e.g. --set controller.k=[1,1,2]
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
}

/// The scenario the window opens on when none is named.
pub const DEFAULT_SCENARIO: &str = "ellipse_ice";

/// `skidpad open`: the window, until it is closed.
pub fn open(args: &OpenArgs) -> Result<(), CliError> {
    let name = args
        .scenario
        .clone()
        .unwrap_or_else(|| DEFAULT_SCENARIO.to_string());
    let scenario = ScenarioArgs::named(name, args.set.clone()).load(&[])?;
    // A signal closes the window with its session saved, rather than losing it.
    interrupt::install()?;
    let closed = skidpad::app::open(scenario, &|| interrupt::pending().is_some())?;
    match (closed, interrupt::pending()) {
        (skidpad::app::Closed::Interrupted(message), Some(signal)) => Err(CliError::Interrupted {
            signal,
            message: format!(
                "stopped by {}: the window closed, and {message}",
                signal.name()
            ),
        }),
        _ => Ok(()),
    }
}

/// Arguments of `skidpad check`.
#[derive(Debug, Args)]
pub struct CheckArgs {
    #[command(flatten)]
    scenario: ScenarioArgs,
    /// Print the value of these keys as the run uses them (a default where the scenario sets
    /// none), one `KEY = VALUE` line each, instead of the summary.
    #[arg(long, value_name = "KEY")]
    show: Vec<String>,
}

/// `skidpad check`: validates and prints what the scenario sets up.
pub fn check(args: &CheckArgs) -> Result<(), CliError> {
    let s = args.scenario.load(&[])?;
    if !args.show.is_empty() {
        for key in &args.show {
            let value = s
                .value(key)
                .map_err(|e| anyhow::anyhow!("--show {key}: {e}"))?;
            match value {
                Some(value) => emit!("{key} = {value}"),
                None => emit!("{key} = none: {}", describe_none(key, &s)),
            }
        }
        return Ok(());
    }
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
    let t = &s.terrain;
    if s.plant.kind == scenario::PlantKind::Rapier && t.law == scenario::FrictionLawKind::Peak {
        emit!("  surfaces under the peak law (docs/model.md N):");
        let name = |mu: Option<f64>, surface: Option<&str>| match (surface, mu) {
            (Some(name), _) => name.to_string(),
            (None, mu) => format!("bare μ = {}", mu.unwrap_or(t.mu)),
        };
        let ground = name(
            Some(t.mu),
            Some(t.surface.as_str()).filter(|n| *n != "none"),
        );
        emit!("    ground, {ground}: {}", t.ground_surface().describe());
        for (i, step) in t.mu_schedule.iter().enumerate() {
            let place = t.place_surface(step.mu, step.surface.as_deref());
            emit!(
                "    terrain.mu_schedule[{i}] from {} s, {}: {}",
                step.t,
                name(step.mu, step.surface.as_deref()),
                place.describe()
            );
        }
        for (i, patch) in t.patches.iter().enumerate() {
            let (mu, surface) = patch.ground();
            emit!(
                "    terrain.patches[{i}], {}: {}",
                name(mu, surface),
                t.patch_surface(patch).describe()
            );
        }
        for (user, surface) in &t.surfaces {
            emit!("    terrain.surfaces.{user}: {}", surface.describe());
        }
    }
    Ok(())
}

/// What a key without a value means: its row's description of the derived default.
fn describe_none(key: &str, s: &Scenario) -> String {
    let kinds = scenario::Kinds::of(s);
    match scenario::params::find(key, kinds).map(|p| p.default_for(kinds)) {
        Some(scenario::params::Value::Derived(how)) => how.to_string(),
        _ => "unset".to_string(),
    }
}

/// `skidpad lessons`: the built-in scenarios that teach something, with their lesson.
pub fn list_lessons() {
    for (name, _) in BUILTIN {
        if let Ok(s) = scenario::load(name, &[])
            && !s.lesson.is_empty()
        {
            emit!(
                "{name}\n  {}\n  open it with: skidpad open {name}, or in the web build \
                 (docs/web.md): index.html?scenario={name}\n",
                s.lesson
            );
        }
    }
}

/// `skidpad scenarios`: the built-in scenarios with their robot, plant and controller, and
/// what each shows.
pub fn list_scenarios() {
    emit!(
        "{:<22} {:<11} {:<7} {:<16} description",
        "name",
        "robot",
        "plant",
        "controller"
    );
    for (name, _) in BUILTIN {
        match scenario::load(name, &[]) {
            Ok(s) => emit!(
                "{name:<22} {:<11} {:<7} {:<16} {}",
                s.robot.kind_name(),
                s.plant.kind.name(),
                s.controller.kind.name(),
                s.description
                    .split_whitespace()
                    .collect::<Vec<_>>()
                    .join(" ")
            ),
            Err(e) => emit!("{name:<22} (invalid: {e})"),
        }
    }
}
