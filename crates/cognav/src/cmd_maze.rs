//! `cognav maze …`: not yet implemented.

use std::process::ExitCode;

#[derive(clap::Subcommand)]
pub enum MazeCmd {}

pub fn run(cmd: MazeCmd) -> anyhow::Result<ExitCode> {
    match cmd {}
}
