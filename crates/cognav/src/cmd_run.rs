//! `cognav run FILE`: load an ACT-R model file and execute its forms,
//! printing what ACT-R prints (trace and output on stdout, warnings on
//! stderr).

use std::path::PathBuf;
use std::process::ExitCode;

use actr_engine::{Engine, Level, Output};
use anyhow::Context;

use crate::exit::bad_input;

#[derive(clap::Args)]
pub struct RunArgs {
    /// The model file (Lisp, as ACT-R loads it).
    pub file: PathBuf,
    /// Override the model's :trace-detail (low, medium or high).
    #[arg(long, value_name = "LEVEL")]
    pub trace_detail: Option<String>,
    /// Silence the trace (model output and warnings still print).
    #[arg(short, long)]
    pub quiet: bool,
}

pub fn run(args: RunArgs) -> anyhow::Result<ExitCode> {
    let bytes = std::fs::read(&args.file)
        .with_context(|| format!("cannot read {}", args.file.display()))?;
    let source = match String::from_utf8(bytes) {
        Ok(s) => s,
        Err(e) => {
            let good = &e.as_bytes()[..e.utf8_error().valid_up_to()];
            let text = String::from_utf8_lossy(good);
            let line = text.matches('\n').count() + 1;
            let col = text.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
            return Err(bad_input(format!(
                "{}:{line}:{col}: the file is not UTF-8 text (invalid byte here)",
                args.file.display()
            )));
        }
    };
    let mut engine = Engine::new(Output::stdio());
    if let Some(d) = &args.trace_detail {
        let level = Level::from_name(&d.to_ascii_uppercase()).ok_or_else(|| {
            bad_input(format!(
                "--trace-detail must be low, medium or high, not {d}"
            ))
        })?;
        engine.options.trace_detail = Some(level);
    }
    engine.options.quiet = args.quiet;
    engine
        .load_str(&source)
        .map_err(|e| bad_input(format!("{}:{e}", args.file.display())))?;
    Ok(ExitCode::SUCCESS)
}
