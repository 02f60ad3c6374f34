//! `cognav run FILE`: load an ACT-R model file and execute its forms.

use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct RunArgs {
    /// The model file (Lisp, as ACT-R loads it).
    pub file: PathBuf,
}

pub fn run(_args: RunArgs) -> anyhow::Result<ExitCode> {
    anyhow::bail!("not yet implemented")
}
