//! `cognav`: the command line of the cognitive robot.
//!
//! A thin binary over the library crates: each subcommand lives in its own
//! module and only parses arguments, calls a library and reports.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

// A faster allocator than the system one: the simulation creates and drops
// many small chunks and events (about a tenth of its time went to malloc).
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

mod cmd_bench;
mod cmd_maze;
mod cmd_navigate;
mod cmd_nxt;
mod cmd_replicate;
mod cmd_run;
mod exit;

pub use exit::BadInput;

#[derive(Parser)]
#[command(
    name = "cognav",
    version,
    about = "ACT-R 7 controlling a maze-exploring LEGO NXT robot"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Replicate the paper's evaluation and write a report with plots.
    Replicate(cmd_replicate::ReplicateArgs),
    /// Merge the folders of sharded replications into one report.
    Merge(cmd_replicate::MergeArgs),
    /// Load an ACT-R model file and execute its forms, printing ACT-R's trace.
    Run(cmd_run::RunArgs),
    /// Print the engine's speed on the standard workloads.
    Bench(cmd_bench::BenchArgs),
    /// Maze files: draw, render and check them.
    #[command(subcommand)]
    Maze(cmd_maze::MazeCmd),
    /// One simulated subject of the paper's experiment (or the model on a brick).
    Navigate(cmd_navigate::NavigateArgs),
    /// The LEGO NXT brick: probe a real one, or emulate one.
    #[command(subcommand)]
    Nxt(cmd_nxt::NxtCmd),
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => return exit::clap_error(e),
    };
    let result = match cli.command {
        Command::Replicate(args) => cmd_replicate::run(args),
        Command::Merge(args) => cmd_replicate::merge(args),
        Command::Run(args) => cmd_run::run(args),
        Command::Bench(args) => cmd_bench::run(args),
        Command::Maze(cmd) => cmd_maze::run(cmd),
        Command::Navigate(args) => cmd_navigate::run(args),
        Command::Nxt(cmd) => cmd_nxt::run(cmd),
    };
    exit::report(result)
}
