//! The four shipped environments, built in, and loading maze files.

use std::path::{Path, PathBuf};

use crate::format::ParseError;
use crate::maze::Maze;

/// The names of the paper's four environments (files `mazes/NAME.maze`):
/// two mazes, each with the goal at the edge or in the centre.
pub const ENVIRONMENTS: [&str; 4] = ["maze1-edge", "maze1-center", "maze2-edge", "maze2-center"];

const TEXTS: [&str; 4] = [
    include_str!("../../../mazes/maze1-edge.maze"),
    include_str!("../../../mazes/maze1-center.maze"),
    include_str!("../../../mazes/maze2-edge.maze"),
    include_str!("../../../mazes/maze2-center.maze"),
];

/// One of the [`ENVIRONMENTS`] by name, as shipped in `mazes/` (built into
/// the binary when it was compiled).
pub fn environment(name: &str) -> Option<Maze> {
    let i = ENVIRONMENTS.iter().position(|&n| n == name)?;
    Maze::parse(TEXTS[i]).ok()
}

/// The text of a built-in environment's file.
pub fn environment_text(name: &str) -> Option<&'static str> {
    let i = ENVIRONMENTS.iter().position(|&n| n == name)?;
    Some(TEXTS[i])
}

/// Why a maze file could not be loaded; prints as `FILE: …` or
/// `FILE:line:column: …`.
#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    #[error("{}: cannot read: {source}", path.display())]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{}:{error}", path.display())]
    Parse { path: PathBuf, error: ParseError },
}

impl Maze {
    /// Read and parse a maze file.
    pub fn load(path: impl AsRef<Path>) -> Result<Maze, LoadError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| LoadError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Maze::parse(&text).map_err(|error| LoadError::Parse {
            path: path.to_path_buf(),
            error,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn built_in_environments_are_the_files() {
        for name in ENVIRONMENTS {
            let built_in = environment(name).unwrap();
            let file = Maze::load(format!(
                "{}/../../mazes/{name}.maze",
                env!("CARGO_MANIFEST_DIR")
            ))
            .unwrap();
            assert_eq!(built_in, file);
            assert_eq!(built_in.name(), name);
        }
        assert!(environment("maze3-edge").is_none());
        let e = Maze::load("/nonexistent/x.maze").unwrap_err();
        assert!(e
            .to_string()
            .starts_with("/nonexistent/x.maze: cannot read"));
    }
}
