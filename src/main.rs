//! The `skidpad` command line: with no arguments (or `open`) the window; `run` simulates
//! headless and writes CSV; `check` validates; `scenarios` lists the built-ins.

mod cli;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

use cli::{
    CheckArgs, CliError, CompareArgs, KeysArgs, OpenArgs, PlotArgs, ReplayArgs, RunArgs, ShotArgs,
    SnapshotsArgs, SweepArgs, TuneArgs,
};

/// skidpad: a simulator for wheeled robots that skid and slip.
#[derive(Debug, Parser)]
#[command(name = "skidpad", version, about, long_about = None)]
struct Cli {
    /// Without a command, the window opens on the built-in `ellipse_ice` scenario.
    #[command(subcommand)]
    command: Option<Command>,
    /// Print no warnings, only errors.
    #[arg(short, long, global = true)]
    quiet: bool,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Open the window on a scenario: live scene, plots and tuning.
    Open(OpenArgs),
    /// Simulate a scenario headless at full speed, print a summary and optionally write CSV.
    Run(RunArgs),
    /// Simulate headless to a time and write the frame the window would show as PNG.
    Shot(ShotArgs),
    /// Compare a manifest of screenshots with their goldens, with a table and a JUnit report.
    Snapshots(SnapshotsArgs),
    /// Compare a PNG made elsewhere (a browser's screenshot of the web build) with its golden,
    /// under the policy of `shot --expect`.
    Compare(CompareArgs),
    /// Run a grid of parameter values in parallel (one metrics row per run), or merge shards.
    Sweep(SweepArgs),
    /// Overlay sweep tables on one chart (PNG).
    Plot(PlotArgs),
    /// Find gains that hold across conditions (friction, noise seeds), and write them as a
    /// scenario.
    Tune(TuneArgs),
    /// Replay a saved session (scenario and edits) bit for bit, optionally writing CSV.
    Replay(ReplayArgs),
    /// Validate a scenario (and its --set overrides) without simulating.
    Check(CheckArgs),
    /// List the built-in scenarios with their robot, plant and controller.
    Scenarios,
    /// List the teaching scenarios with what each one shows.
    Lessons,
    /// Print the parameter table: every scenario key with its default, range, unit and meaning.
    Keys(KeysArgs),
    /// Print a shell completion script: skidpad completions bash > /etc/bash_completion.d/skidpad
    Completions {
        /// The shell.
        #[arg(value_enum)]
        shell: clap_complete::Shell,
    },
}

/// Warnings and errors as `warning: …` and `error: …`, the form of skidpad's own messages.
fn init_logging(quiet: bool) {
    use std::io::Write as _;
    let default = if quiet { "error" } else { "warn" };
    let mut builder =
        env_logger::Builder::from_env(env_logger::Env::default().default_filter_or(default));
    if quiet {
        builder.filter_level(log::LevelFilter::Error);
    }
    builder
        .format(|out, record| {
            let level = match record.level() {
                log::Level::Error => "error",
                log::Level::Warn => "warning",
                log::Level::Info => "info",
                log::Level::Debug => "debug",
                log::Level::Trace => "trace",
            };
            writeln!(out, "{level}: {}", record.args())
        })
        .init();
}

/// Vulkan loaders print "error: XDG_RUNTIME_DIR is invalid or not set" twice per process where
/// it is unset (cron, CI, Slurm, sudo). Point it at a private 0700 folder instead.
fn ensure_runtime_dir() {
    use std::os::unix::fs::PermissionsExt;
    let valid = std::env::var_os("XDG_RUNTIME_DIR")
        .map(std::path::PathBuf::from)
        .is_some_and(|p| p.is_dir());
    if valid {
        return;
    }
    let private = |name: String| {
        let dir = std::env::temp_dir().join(name);
        std::fs::create_dir_all(&dir).ok()?;
        std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(0o700)).ok()?;
        Some(dir)
    };
    let user = std::env::var("USER").unwrap_or_else(|_| "user".into());
    if let Some(dir) = private(format!("skidpad-runtime-{user}"))
        .or_else(|| private(format!("skidpad-runtime-{}", std::process::id())))
    {
        // SAFETY: called first thing in `main`, before any other thread exists.
        unsafe { std::env::set_var("XDG_RUNTIME_DIR", dir) };
    }
}

fn main() -> ExitCode {
    ensure_runtime_dir();
    let cli = Cli::parse();
    init_logging(cli.quiet);
    let result = match cli.command {
        None => cli::open(&OpenArgs::default()),
        Some(Command::Open(args)) => cli::open(&args),
        Some(Command::Run(args)) => cli::run(&args),
        Some(Command::Shot(args)) => cli::shot(&args),
        Some(Command::Snapshots(args)) => cli::snapshots(&args),
        Some(Command::Compare(args)) => cli::compare(&args),
        Some(Command::Replay(args)) => cli::replay(&args),
        Some(Command::Sweep(args)) => cli::sweep(&args),
        Some(Command::Plot(args)) => cli::plot(&args),
        Some(Command::Tune(args)) => cli::tune(&args),
        Some(Command::Check(args)) => cli::check(&args),
        Some(Command::Scenarios) => {
            cli::list_scenarios();
            Ok(())
        }
        Some(Command::Lessons) => {
            cli::list_lessons();
            Ok(())
        }
        Some(Command::Keys(args)) => cli::keys(&args),
        Some(Command::Completions { shell }) => {
            use clap::CommandFactory as _;
            clap_complete::generate(
                shell,
                &mut Cli::command(),
                "skidpad",
                &mut std::io::stdout(),
            );
            Ok(())
        }
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        // The reader of standard output has gone (`skidpad lessons | head`): it has what it
        // wanted, so this is no error, as for other Unix tools.
        Err(CliError::BadInput(e)) if reader_gone(&e) => ExitCode::SUCCESS,
        Err(failure) => {
            match &failure {
                CliError::BadInput(e) => eprintln!("error: {e:#}"),
                CliError::Diverged(d) => eprintln!("error: the simulation {d}"),
                CliError::DivergedAt(why) => eprintln!("error: the simulation {why}"),
                CliError::AssertionsFailed(failed) => {
                    failed.iter().for_each(|f| eprintln!("error: {f}"));
                }
                CliError::Interrupted { message, .. } => eprintln!("skidpad: {message}"),
            }
            ExitCode::from(failure.exit_code())
        }
    }
}

/// Whether `e` is a write to a pipe whose reader has closed it.
fn reader_gone(e: &anyhow::Error) -> bool {
    e.chain().any(|cause| {
        cause
            .downcast_ref::<std::io::Error>()
            .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
    })
}
