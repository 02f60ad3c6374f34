//! The LEGO Mindstorms NXT backend of cognav.
//!
//! The paper's robot is an NXT brick with two drive motors, an NXT 2.0
//! colour sensor looking at the floor, an ultrasonic sensor at the front and
//! a touch sensor on each side. This crate speaks the brick's direct-command
//! protocol (see `shared/docs/nxt-protocol.md`) and drives such a robot
//! through the [`Robot`](::robot::Robot) interface.
//!
//! * [`protocol`]: the codec, pure functions from commands to bytes and from
//!   bytes to validated replies (and the brick side of both).
//! * [`transport`]: Bluetooth through the `rfcomm` tty ([`BtSerial`]), USB
//!   ([`Usb`]), and an emulated brick in memory ([`EmulatorLink`]), behind
//!   one [`Transport`] trait.
//! * [`client`]: typed requests with timeouts, retries and reconnecting
//!   ([`Brick`]).
//! * [`emulator`]: an emulated brick ([`EmulatedBrick`]) over a pluggable
//!   physical world ([`EmulatedBody`]); [`body::RobotBody`] carries a
//!   simulated robot; [`pty`] serves it over a pseudo-terminal.
//! * [`robot`](mod@robot): [`NxtRobot`], the robot interface over the protocol.
//! * [`safety`]: stopping every motor from anywhere ([`StopHandle`]), on
//!   every catchable signal and on a panic, confirmed by the brick.
//!
//! Typical use, on a Bluetooth brick:
//!
//! ```no_run
//! use nxt::{BtSerial, NxtConfig, NxtRobot};
//! use robot::{MotionCommand, Robot};
//!
//! let link = BtSerial::open("/dev/rfcomm0")?;
//! let mut robot = NxtRobot::connect(link, NxtConfig::default())?;
//! nxt::safety::stop_on_signals(robot.stop_handle())?;
//! robot.command(MotionCommand::Forward)?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod body;
pub mod client;
pub mod emulator;
pub mod error;
pub mod protocol;
pub mod pty;
pub mod robot;
pub mod safety;
pub mod transport;

pub use body::RobotBody;
pub use client::{Brick, LinkPolicy};
pub use emulator::{
    BrickConfig, EmulatedBody, EmulatedBrick, MotorDrive, MotorReport, Physical, StaticBody,
    TachoTarget,
};
pub use error::{NxtError, Result};
pub use protocol::{Command, InputPort, OutputPort, Reply, Status};
pub use robot::{DriveGeometry, NxtConfig, NxtRobot, PortMap};
pub use safety::{StopGuard, StopHandle};
pub use transport::{BtSerial, EmulatorLink, Fault, Shared, Transport, Usb};
