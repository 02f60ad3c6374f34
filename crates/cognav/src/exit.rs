//! How the CLI ends, for every command (README, "Exit status"):
//! * 0: success;
//! * 1: a runtime failure (a device, the brick's link, a failed write);
//! * 2: bad input (a malformed model or maze, a bad argument — clap's usage
//!   errors too —, a file that cannot be read);
//! * 141: standard output was closed by its reader (`cognav … | head -1`):
//!   the command stops quietly, with the status a shell reports for a Unix
//!   tool ended by SIGPIPE.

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

/// The exit status for a closed standard output.
pub const CLOSED_PIPE: u8 = 141;

pub fn report(result: anyhow::Result<ExitCode>) -> ExitCode {
    // Text still buffered for standard output can fail too.
    let result = result.and_then(|code| {
        crate::out::flush()?;
        Ok(code)
    });
    match result {
        Ok(code) => code,
        Err(err) => {
            if let Some(e) = crate::out::find(&err) {
                if e.is_closed_pipe() {
                    return ExitCode::from(CLOSED_PIPE);
                }
            }
            crate::out::errln!("error: {}", displayed(&err));
            let bad = err.chain().any(|c| c.is::<BadInput>());
            ExitCode::from(if bad { 2 } else { 1 })
        }
    }
}

/// A command-line usage error from clap as one line, with the possible
/// values if clap lists them; exit status 2.
pub fn usage_error(e: &clap::Error) -> ExitCode {
    let text = e.render().to_string();
    let mut lines = text.lines().map(str::trim).filter(|l| !l.is_empty());
    let mut msg = lines.next().unwrap_or("error: bad arguments").to_string();
    if let Some(values) = lines.find(|l| l.starts_with("[possible values")) {
        msg.push(' ');
        msg.push_str(values);
    }
    crate::out::errln!("{}", sanitize(&msg));
    ExitCode::from(2)
}

/// The error and its causes, each once (a wrapper that prints its source
/// in its own message does not get it repeated), made safe for a terminal.
pub fn displayed(err: &anyhow::Error) -> String {
    let mut text = String::new();
    for cause in err.chain() {
        let message = cause.to_string();
        if text.contains(&message) {
            continue;
        }
        if !text.is_empty() {
            text.push_str(": ");
        }
        text.push_str(&message);
    }
    sanitize(&text)
}

/// The longest run of characters without a space an error line shows (a
/// 1 MB symbol in a model is cut; a long file path in a location is not),
/// and the longest message.
const MAX_WORD: usize = 512;
const MAX_MESSAGE: usize = 4000;

/// Control characters (NUL, escape sequences) escaped as `\u{…}`, words
/// longer than [`MAX_WORD`] cut with a count of what was left out, the
/// whole cut at [`MAX_MESSAGE`] characters.
pub fn sanitize(text: &str) -> String {
    let mut out = String::new();
    let mut word = 0usize;
    let mut cut = 0usize;
    let mut total = 0usize;
    let flush_cut = |out: &mut String, cut: &mut usize| {
        if *cut > 0 {
            out.push_str(&format!("…[{cut} more characters]"));
            *cut = 0;
        }
    };
    for c in text.chars() {
        if total >= MAX_MESSAGE {
            flush_cut(&mut out, &mut cut);
            out.push_str("…[message cut]");
            break;
        }
        if c == ' ' || c == '\n' {
            flush_cut(&mut out, &mut cut);
            word = 0;
            out.push(c);
            total += 1;
            continue;
        }
        word += 1;
        if word > MAX_WORD {
            cut += 1;
            continue;
        }
        if c.is_control() {
            out.extend(c.escape_default());
        } else {
            out.push(c);
        }
        total += 1;
    }
    flush_cut(&mut out, &mut cut);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug)]
    struct Outer(std::io::Error);
    impl fmt::Display for Outer {
        fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
            write!(f, "{}", self.0)
        }
    }
    impl std::error::Error for Outer {
        fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
            Some(&self.0)
        }
    }

    #[test]
    fn each_cause_prints_once() {
        let io = std::io::Error::from_raw_os_error(17);
        let err = anyhow::Error::new(Outer(io)).context("cannot create report/x");
        let text = displayed(&err);
        assert_eq!(text.matches("os error 17").count(), 1, "{text}");
        assert!(text.starts_with("cannot create report/x: "), "{text}");
    }

    #[test]
    fn long_symbols_and_control_bytes_are_not_echoed() {
        let symbol = "A".repeat(1 << 20);
        let text = sanitize(&format!("1:2: unknown command {symbol} in\0 x\x1b[31m"));
        assert!(text.len() < MAX_WORD + 200, "{}", text.len());
        assert!(text.contains(&format!(
            "{}…[{} more characters]",
            "A".repeat(MAX_WORD),
            (1 << 20) - MAX_WORD
        )));
        assert!(!text.contains('\0') && !text.contains('\x1b'), "{text}");
        assert!(text.contains("in\\u{0}"), "{text}");
        assert_eq!(sanitize("a b\nc"), "a b\nc");
    }
}
