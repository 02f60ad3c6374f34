//! `cognav nxt …`: not yet implemented.

use std::process::ExitCode;

#[derive(clap::Subcommand)]
pub enum NxtCmd {}

pub fn run(cmd: NxtCmd) -> anyhow::Result<ExitCode> {
    match cmd {}
}
