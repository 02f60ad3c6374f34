//! The robot interface: what an ACT-R model can do with the paper's LEGO NXT body.
//!
//! The body is a differential-drive robot with two driven wheels, an NXT 2.0
//! colour sensor at the front looking down at the floor, an ultrasonic sensor
//! at the front measuring the distance to the next wall straight ahead, and a
//! touch sensor on each side of the front bumper.
//!
//! Two backends implement [`Robot`]: the maze simulator (crate `maze`) and the
//! real brick over its direct-command protocol (crate `nxt`). The ACT-R robot
//! modules drive either through this trait only.
//!
//! *Architecture invariant:* time is given by the caller. A backend never reads
//! the wall clock to decide what the world looks like; the simulator advances
//! exactly to the millisecond it is told, the NXT backend uses it only to know
//! when a timed motion should be complete.

use std::fmt;

/// Milliseconds of model time (ACT-R's clock is in integer milliseconds).
pub type Millis = u64;

/// The six colours the NXT 2.0 colour sensor reports in colour mode,
/// numbered as the firmware numbers them (1 = black … 6 = white).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Color {
    Black = 1,
    Blue = 2,
    Green = 3,
    Yellow = 4,
    Red = 5,
    White = 6,
}

impl Color {
    pub const ALL: [Color; 6] = [
        Color::Black,
        Color::Blue,
        Color::Green,
        Color::Yellow,
        Color::Red,
        Color::White,
    ];

    /// The firmware's colour number (1–6).
    pub fn number(self) -> u8 {
        self as u8
    }

    /// The colour for a firmware colour number, `None` outside 1–6.
    pub fn from_number(n: u8) -> Option<Color> {
        Color::ALL.get(usize::from(n).checked_sub(1)?).copied()
    }

    /// The name as an ACT-R model writes it (`black`, `blue`, …), which are
    /// also chunks ACT-R predefines.
    pub fn name(self) -> &'static str {
        match self {
            Color::Black => "black",
            Color::Blue => "blue",
            Color::Green => "green",
            Color::Yellow => "yellow",
            Color::Red => "red",
            Color::White => "white",
        }
    }

    pub fn from_name(name: &str) -> Option<Color> {
        Color::ALL
            .into_iter()
            .find(|c| c.name().eq_ignore_ascii_case(name))
    }
}

impl fmt::Display for Color {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A motion the model can ask for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum MotionCommand {
    /// Drive straight ahead until told otherwise.
    Forward,
    /// Drive straight back until told otherwise.
    Backward,
    /// Turn on the spot by 90° to the left (counter-clockwise), then stop.
    TurnLeft,
    /// Turn on the spot by 90° to the right (clockwise), then stop.
    TurnRight,
    /// Turn on the spot by 180°, then stop.
    TurnAround,
    /// Stop both motors (brake).
    Stop,
}

impl MotionCommand {
    /// Turns have an end of their own; driving goes on until stopped.
    pub fn has_end(self) -> bool {
        matches!(
            self,
            MotionCommand::TurnLeft | MotionCommand::TurnRight | MotionCommand::TurnAround
        )
    }
}

/// What the drive is doing now.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MotionState {
    /// Both motors stopped.
    Idle,
    /// Driving forward or backward, with no end of its own.
    Driving,
    /// A turn is under way. `until` is when it will be complete, if the
    /// backend can know it in advance (the simulator can; a real brick,
    /// turning by tacho count, reports only when it is done).
    Turning { until: Option<Millis> },
}

/// The two bumper touch sensors.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Touch {
    pub left: bool,
    pub right: bool,
}

impl Touch {
    pub fn any(self) -> bool {
        self.left || self.right
    }
}

/// Where the robot is, for pictures and evaluation (the model never sees it).
/// Centimetres in the maze's frame: x grows to the east, y grows to the south;
/// heading in degrees clockwise from north (0 = north, 90 = east).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    pub x_cm: f64,
    pub y_cm: f64,
    pub heading_deg: f64,
}

/// The ultrasonic sensor's reading when nothing echoes.
pub const NO_ECHO_CM: u8 = 255;

/// When a robot's readings can next change without a new command.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ChangeHint {
    /// Not known: the caller must poll (a real brick, a noisy simulator).
    Unknown,
    /// Nothing will change until the next command.
    Never,
    /// The first millisecond at which a colour, touch or turn state changes.
    At(Millis),
}

/// What can go wrong talking to a robot.
#[derive(Debug, thiserror::Error)]
pub enum RobotError {
    /// The link to the robot failed (a real brick: timeout, lost connection,
    /// garbled reply). The message says which.
    #[error("robot link: {0}")]
    Link(String),
    /// The robot refused or could not carry out a command.
    #[error("robot: {0}")]
    Device(String),
}

pub type Result<T, E = RobotError> = std::result::Result<T, E>;

/// The robot's body as the ACT-R modules see it.
///
/// Every call takes effect at the time last given to [`Robot::advance_to`].
pub trait Robot {
    /// Start (or stop) a motion. A new command replaces the current one.
    fn command(&mut self, motion: MotionCommand) -> Result<()>;
    /// What the drive is doing now.
    fn motion(&mut self) -> Result<MotionState>;
    /// The bumper's touch sensors.
    fn touch(&mut self) -> Result<Touch>;
    /// The floor colour under the colour sensor.
    fn color(&mut self) -> Result<Color>;
    /// The ultrasonic distance straight ahead in cm, [`NO_ECHO_CM`] if none.
    fn distance_cm(&mut self) -> Result<u8>;
    /// Let time pass up to `now` (model time). Never goes backwards.
    fn advance_to(&mut self, now: Millis) -> Result<()>;
    /// The current time as this robot knows it.
    fn now(&self) -> Millis;
    /// The true pose, where the backend knows it (the simulator), for
    /// recording paths; `None` on a real robot.
    fn pose(&self) -> Option<Pose> {
        None
    }
    /// Stop every motor at once (power 0, brake). Must be safe to call at
    /// any time, including after a failure. `Ok` means the stop is known to
    /// have taken effect (a brick confirmed it); the error says why not.
    fn emergency_stop(&mut self) -> Result<()> {
        self.command(MotionCommand::Stop)
    }
    /// When the readings next change with no new command, if the backend
    /// knows (the exact simulator does). Lets a poller skip readings that
    /// cannot differ; polling at the same instants stays exact.
    fn next_change(&self) -> ChangeHint {
        ChangeHint::Unknown
    }
}

impl<R: Robot + ?Sized> Robot for Box<R> {
    fn command(&mut self, motion: MotionCommand) -> Result<()> {
        (**self).command(motion)
    }
    fn motion(&mut self) -> Result<MotionState> {
        (**self).motion()
    }
    fn touch(&mut self) -> Result<Touch> {
        (**self).touch()
    }
    fn color(&mut self) -> Result<Color> {
        (**self).color()
    }
    fn distance_cm(&mut self) -> Result<u8> {
        (**self).distance_cm()
    }
    fn advance_to(&mut self, now: Millis) -> Result<()> {
        (**self).advance_to(now)
    }
    fn now(&self) -> Millis {
        (**self).now()
    }
    fn pose(&self) -> Option<Pose> {
        (**self).pose()
    }
    fn emergency_stop(&mut self) -> Result<()> {
        (**self).emergency_stop()
    }
    fn next_change(&self) -> ChangeHint {
        (**self).next_change()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn colour_numbers_round_trip() {
        for c in Color::ALL {
            assert_eq!(Color::from_number(c.number()), Some(c));
            assert_eq!(Color::from_name(c.name()), Some(c));
        }
        assert_eq!(Color::from_number(0), None);
        assert_eq!(Color::from_number(7), None);
        assert_eq!(Color::Blue.number(), 2);
    }

    #[test]
    fn only_turns_end_by_themselves() {
        assert!(MotionCommand::TurnLeft.has_end());
        assert!(!MotionCommand::Forward.has_end());
        assert!(!MotionCommand::Stop.has_end());
    }
}
