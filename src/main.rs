//! The `skidpad` command line: `run` simulates headless and writes CSV, `check` validates,
//! `scenarios` lists the built-ins.

mod cli;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

use cli::{CheckArgs, CliError, RunArgs};

/// skidpad: a simulator for wheeled robots that skid and slip.
#[derive(Debug, Parser)]
#[command(name = "skidpad", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Simulate a scenario headless at full speed, print a summary and optionally write CSV.
    Run(RunArgs),
    /// Validate a scenario (and its --set overrides) without simulating.
    Check(CheckArgs),
    /// List the built-in scenarios.
    Scenarios,
}

fn main() -> ExitCode {
    env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("warn")).init();
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Run(args) => cli::run(&args),
        Command::Check(args) => cli::check(&args),
        Command::Scenarios => {
            cli::list_scenarios();
            Ok(())
        }
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(CliError::BadInput(e)) => {
            eprintln!("error: {e:#}");
            ExitCode::from(2)
        }
        Err(CliError::Diverged(d)) => {
            eprintln!("error: the simulation {d}");
            ExitCode::from(1)
        }
    }
}
