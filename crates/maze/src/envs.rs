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

/// The largest maze file read (a path to `/dev/zero` or a huge file is
/// refused instead of filling memory; the shipped mazes are under 2 KiB).
pub const MAX_FILE_BYTES: u64 = 64 << 20;

/// Why a maze file could not be loaded; prints as `FILE: …` or
/// `FILE:line:column: …`.
#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    #[error("{}: cannot read: {source}", path.display())]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{}: larger than the limit of {} MiB for a maze file", path.display(), MAX_FILE_BYTES >> 20)]
    TooLarge { path: PathBuf },
    #[error("{}: not UTF-8 text", path.display())]
    NotText { path: PathBuf },
    #[error("{}:{error}", path.display())]
    Parse { path: PathBuf, error: ParseError },
    /// A name that is neither a built-in environment nor a file.
    #[error("{name}: no built-in environment of that name ({}) and no such file", ENVIRONMENTS.join(", "))]
    Unknown { name: String },
}

/// Read at most `limit` bytes of a file; `Ok(None)` if it is longer.
pub fn read_limited(path: &Path, limit: u64) -> std::io::Result<Option<Vec<u8>>> {
    use std::io::Read as _;
    let file = std::fs::File::open(path)?;
    let mut bytes = Vec::new();
    file.take(limit + 1).read_to_end(&mut bytes)?;
    Ok((bytes.len() as u64 <= limit).then_some(bytes))
}

impl Maze {
    /// Read and parse a maze file (at most [`MAX_FILE_BYTES`]).
    pub fn load(path: impl AsRef<Path>) -> Result<Maze, LoadError> {
        let path = path.as_ref();
        let text = read_file(path)?;
        Maze::parse(&text).map_err(|error| LoadError::Parse {
            path: path.to_path_buf(),
            error,
        })
    }

    /// A built-in environment by name ([`ENVIRONMENTS`]), or else a maze
    /// file; with the text it was parsed from (for locating problems).
    pub fn resolve(spec: &str) -> Result<(Maze, String), LoadError> {
        if let Some(text) = environment_text(spec) {
            let maze = Maze::parse(text).map_err(|error| LoadError::Parse {
                path: PathBuf::from(spec),
                error,
            })?;
            return Ok((maze, text.to_string()));
        }
        let path = Path::new(spec);
        let text = match read_file(path) {
            Err(LoadError::Io { source, .. })
                if source.kind() == std::io::ErrorKind::NotFound && !spec.contains('/') =>
            {
                return Err(LoadError::Unknown { name: spec.into() })
            }
            r => r?,
        };
        let maze = Maze::parse(&text).map_err(|error| LoadError::Parse {
            path: path.to_path_buf(),
            error,
        })?;
        Ok((maze, text))
    }
}

fn read_file(path: &Path) -> Result<String, LoadError> {
    let bytes = read_limited(path, MAX_FILE_BYTES)
        .map_err(|source| LoadError::Io {
            path: path.to_path_buf(),
            source,
        })?
        .ok_or_else(|| LoadError::TooLarge {
            path: path.to_path_buf(),
        })?;
    String::from_utf8(bytes).map_err(|_| LoadError::NotText {
        path: path.to_path_buf(),
    })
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

    #[test]
    fn resolve_takes_names_and_files() {
        let (m, text) = Maze::resolve("maze2-center").unwrap();
        assert_eq!(m.name(), "maze2-center");
        assert_eq!(text, environment_text("maze2-center").unwrap());
        let file = format!("{}/../../mazes/maze1-edge.maze", env!("CARGO_MANIFEST_DIR"));
        assert_eq!(Maze::resolve(&file).unwrap().0.name(), "maze1-edge");
        let e = Maze::resolve("maze1-edg").unwrap_err().to_string();
        assert!(
            e.contains("maze1-edge, maze1-center, maze2-edge, maze2-center"),
            "{e}"
        );
        let e = Maze::resolve("/nonexistent/x.maze")
            .unwrap_err()
            .to_string();
        assert!(e.contains("cannot read"), "{e}");
    }

    #[test]
    fn huge_files_are_refused_not_read() {
        // /dev/zero never ends: only the limit stops the read.
        let e = Maze::load("/dev/zero").unwrap_err();
        assert!(matches!(e, LoadError::TooLarge { .. }), "{e}");
        assert!(e.to_string().contains("64 MiB"), "{e}");
        assert_eq!(
            read_limited(Path::new("/dev/zero"), 10).unwrap(),
            None,
            "longer than the limit"
        );
    }
}
