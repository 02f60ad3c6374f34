//! How the CLI ends: exit status 0 on success, 2 for bad input (a malformed
//! model, maze file or argument), 1 for any other failure.

use std::fmt;
use std::process::ExitCode;

/// Marks an error as the user's input being wrong (exit status 2).
#[derive(Debug)]
pub struct BadInput(pub String);

impl fmt::Display for BadInput {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for BadInput {}

/// Wrap an error whose message already names the location as bad input.
pub fn bad_input(err: impl fmt::Display) -> anyhow::Error {
    anyhow::Error::new(BadInput(err.to_string()))
}

pub fn report(result: anyhow::Result<ExitCode>) -> ExitCode {
    match result {
        Ok(code) => code,
        Err(err) => {
            if err.is::<BadInput>() {
                eprintln!("error: {err}");
                ExitCode::from(2)
            } else {
                eprintln!("error: {err:#}");
                ExitCode::from(1)
            }
        }
    }
}

/// A command-line error from clap as one line (with the possible values,
/// if clap lists them), exit status 2; help and version print as clap does.
pub fn clap_error(e: clap::Error) -> ExitCode {
    use clap::error::ErrorKind;
    match e.kind() {
        ErrorKind::DisplayHelp
        | ErrorKind::DisplayVersion
        | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => e.exit(),
        _ => {
            let text = e.render().to_string();
            let mut lines = text.lines().map(str::trim).filter(|l| !l.is_empty());
            let mut msg = lines.next().unwrap_or("error: bad arguments").to_string();
            if let Some(values) = lines.find(|l| l.starts_with("[possible values")) {
                msg.push(' ');
                msg.push_str(values);
            }
            eprintln!("{msg}");
            ExitCode::from(2)
        }
    }
}
