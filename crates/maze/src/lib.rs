//! The maze world of cognav: the paper's environments and its simulated
//! robot.
//!
//! * [`Maze`]: a grid of square cells with walls on the grid lines, a start
//!   (cell and heading) and a goal; read and written as a text file
//!   ([`Maze::parse`], [`Maze::to_text`]; errors carry line:column).
//! * Floor markings derived from the walls ([`Maze::marking`],
//!   [`Maze::floor_color`]): [`JUNCTION`] green, [`WALL_AHEAD`] red,
//!   [`GOAL`] blue, [`FLOOR`] white, [`SOLID`] black.
//! * [`SimRobot`]: the paper's LEGO NXT body in a maze, implementing
//!   [`robot::Robot`] on the caller's clock; exact by default, with an
//!   optional seeded [`Noise`] model.
//! * Shortest paths ([`Maze::shortest_path`], [`Maze::shortest_cm`]) and
//!   [`pao`], the paper's percentage above optimum; a [`PathRecorder`] for
//!   walked paths.
//! * Pictures: [`draw::terminal`] and [`draw::svg`].
//!
//! * The paper's four environments, built in: [`ENVIRONMENTS`],
//!   [`environment`]; any file: [`Maze::load`]; either: [`Maze::resolve`].
//!
//! This crate knows nothing of ACT-R.
//!
//! ```
//! use std::sync::Arc;
//! use maze::{environment, pao, Color, MotionCommand, Robot, SimRobot};
//!
//! let m = Arc::new(environment("maze1-edge").unwrap());
//! let mut robot = SimRobot::new(m.clone());
//! // The caller's clock: nothing moves until told.
//! robot.command(MotionCommand::Forward)?;
//! let t = robot.next_change_at().unwrap(); // the colour under the sensor changes
//! robot.advance_to(t)?;
//! assert_eq!(robot.color()?, Color::White); // left the start cell's red patch
//! robot.advance_to(t + 1000)?;
//! robot.command(MotionCommand::Stop)?;
//! let walked = robot.path().unwrap().grid_length_cm(&m);
//! let shortest = m.shortest_cm().unwrap();
//! assert!(pao(walked, shortest) < 0.0); // not at the goal yet
//! # Ok::<(), maze::RobotError>(())
//! ```

mod check;
pub mod draw;
mod envs;
mod format;
mod geom;
mod maze;
mod path;
mod sim;

pub use check::{Clearances, Problem};
pub use envs::{
    environment, environment_text, read_limited, LoadError, ENVIRONMENTS, MAX_FILE_BYTES,
};
pub use format::{ErrorKind, ParseError};
pub use geom::{heading_difference, heading_vector, normalize_heading, Cell, Dir};
pub use maze::{pao, CellKind, Maze, MazeStats, FLOOR, GOAL, JUNCTION, SOLID, WALL_AHEAD};
pub use path::{PathError, PathPoint, PathRecorder};
pub use robot::{
    Color, Millis, MotionCommand, MotionState, Pose, Robot, RobotError, Touch, NO_ECHO_CM,
};
pub use sim::{Body, Noise, Rng, SimConfig, SimRobot};

#[cfg(test)]
mod tests_misc;
#[cfg(test)]
mod tests_model;
#[cfg(test)]
mod tests_sim;
