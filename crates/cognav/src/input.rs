//! Reading the user's files, for every command: with a size limit (a path
//! to `/dev/zero` or a huge file is refused, not read until memory runs
//! out), as UTF-8 text with the place of a bad byte, and maze names or
//! files alike. A file that cannot be read is bad input (exit status 2).

use std::path::Path;

use crate::exit::bad_input;

/// The largest model, path or other text file read.
pub const MAX_FILE_BYTES: u64 = 64 << 20;

/// A text file, whole; errors name the file (and the line:column of a byte
/// that is not UTF-8).
pub fn read_text(path: &Path) -> anyhow::Result<String> {
    let bytes = maze::read_limited(path, MAX_FILE_BYTES)
        .map_err(|e| bad_input(format!("{}: cannot read: {e}", path.display())))?
        .ok_or_else(|| {
            bad_input(format!(
                "{}: larger than the limit of {} MiB for an input file",
                path.display(),
                MAX_FILE_BYTES >> 20
            ))
        })?;
    String::from_utf8(bytes).map_err(|e| {
        let good = &e.as_bytes()[..e.utf8_error().valid_up_to()];
        let text = String::from_utf8_lossy(good);
        let line = text.matches('\n').count() + 1;
        let col = text.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
        bad_input(format!(
            "{}:{line}:{col}: the file is not UTF-8 text (invalid byte here)",
            path.display()
        ))
    })
}

/// A maze: a built-in environment's name (`maze1-edge`, …) or a maze file;
/// with the text it was read from.
pub fn load_maze(spec: &str) -> anyhow::Result<(maze::Maze, String)> {
    maze::Maze::resolve(spec).map_err(bad_input)
}
