//! The `agent` command line: one module per subcommand (`commands/`), the options several of
//! them share (`args`).

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// `println!` that ends the program quietly when stdout is a closed pipe.
macro_rules! out {
    ($($arg:tt)*) => {
        $crate::emit(&format!($($arg)*))
    };
}

mod args;
mod commands;
mod run_record;

use args::PluginArgs;
use commands::{bench, compare, compete, db, hands, plan, planners, replay, trial};

/// Prints to stdout; a closed pipe (`agent ... | head`) ends the program quietly instead of
/// panicking.
fn emit(text: &str) {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    if writeln!(out, "{text}").and_then(|()| out.flush()).is_err() {
        std::process::exit(0);
    }
}

#[derive(Parser)]
#[command(
    name = "agent",
    version,
    about = "Grasp simulator and competition agent for compliant underactuated hands"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// List the hand plugins found on the search path.
    Hands {
        #[command(flatten)]
        plugins: PluginArgs,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
    /// Run one scored grasp trial: close, lift 0.2 m over 1 s, hold, score the object's rise.
    Trial(trial::TrialArgs),
    /// Plan grasps of an object with a planner plugin.
    Plan(plan::PlanArgs),
    /// List the planner plugins found on the search path.
    Planners {
        #[command(flatten)]
        plugins: PluginArgs,
        #[arg(long)]
        json: bool,
    },
    /// Play a competition scene: scored, seeded runs.
    Compete(compete::CompeteArgs),
    /// The offline grasp database: build it by simulating every candidate, merge shards,
    /// query it for a scene, show its statistics.
    #[command(subcommand)]
    Db(db::DbCommand),
    /// Measure real-time factors (simulated seconds per wall second, one thread), a grasp
    /// database build's throughput (--db), or grasping itself: the grasp benchmark (--grasps).
    Bench(bench::BenchArgs),
    /// Compare hands × grasp sources × scenes over seeded runs: success rates with 95 % Wilson
    /// intervals, scores and times as Markdown, CSV and JSON tables and an SVG plot.
    Compare(compare::CompareArgs),
    /// Re-run a trial or competition run from its log (`agent trial --log`, `agent compete
    /// --log-dir`) and say whether it comes out the same bit for bit: exit 0 if so, 4 if not.
    Replay(replay::ReplayArgs),
}

/// A command line clap rejects. A value it cannot read (`--seed -1`) is a bad input like any
/// other: one line naming the flag, the value and the valid range, exit code 1. Anything else
/// (an unknown flag, a missing argument, `--help`) is clap's own report with the usage.
fn usage_error(e: clap::Error) -> ExitCode {
    use clap::error::ErrorKind;
    match e.kind() {
        ErrorKind::ValueValidation | ErrorKind::InvalidValue => {
            let text = e.render().to_string();
            eprintln!("{}", text.lines().next().unwrap_or("error: invalid value"));
            ExitCode::FAILURE
        }
        _ => e.exit(),
    }
}

fn main() -> ExitCode {
    use std::io::IsTerminal;
    tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_env("AGENT_LOG")
                .unwrap_or_else(|_| "warn".into()),
        )
        .with_writer(std::io::stderr)
        // Colour codes only where a terminal shows them, not in files and pipes.
        .with_ansi(std::io::stderr().is_terminal())
        .without_time()
        .init();
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => return usage_error(e),
    };
    let result = match &cli.command {
        Command::Hands { plugins, json } => hands::hands(plugins, *json),
        Command::Trial(args) => trial::trial(args),
        Command::Plan(args) => plan::plan(args),
        Command::Planners { plugins, json } => planners::planners(plugins, *json),
        Command::Compete(args) => compete::compete(args),
        Command::Db(command) => db::db(command),
        Command::Bench(args) => bench::run(args),
        Command::Compare(args) => compare::compare(args),
        Command::Replay(args) => replay::replay(args),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
