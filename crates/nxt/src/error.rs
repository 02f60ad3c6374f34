//! The crate's error type.

use std::time::Duration;

use crate::protocol::{opcode_name, Status};

/// Everything that can go wrong between the PC and the brick.
///
/// The codec errors ([`NxtError::Status`], [`NxtError::Truncated`],
/// [`NxtError::WrongOpcode`], …) describe a reply that arrived but cannot be
/// accepted; the link errors ([`NxtError::Timeout`], [`NxtError::Io`],
/// [`NxtError::Disconnected`], …) describe a reply that did not arrive.
#[derive(Debug, thiserror::Error)]
pub enum NxtError {
    /// The brick answered with a status other than success.
    #[error("brick answered {} with status 0x{:02X}: {}", opcode_name(*.opcode), .status.code(), .status)]
    Status { opcode: u8, status: Status },
    /// The reply is shorter than the opcode's reply.
    #[error("reply to {} truncated: {got} bytes, expected {expected}", opcode_name(*.opcode))]
    Truncated {
        opcode: u8,
        expected: usize,
        got: usize,
    },
    /// The reply is longer than the opcode's reply.
    #[error("reply to {} too long: {got} bytes, expected {expected}", opcode_name(*.opcode))]
    TooLong {
        opcode: u8,
        expected: usize,
        got: usize,
    },
    /// The reply echoes another opcode than the request's.
    #[error("reply echoes opcode 0x{got:02X}, expected 0x{expected:02X} ({})", opcode_name(*.expected))]
    WrongOpcode { expected: u8, got: u8 },
    /// The first byte of the reply is not 0x02 ("reply").
    #[error("not a reply telegram: type byte 0x{type_byte:02X} (expected 0x02)")]
    NotAReply { type_byte: u8 },
    /// The Bluetooth length prefix is impossible (0 or over 64).
    #[error("bad frame: {0}")]
    Framing(String),
    /// A request telegram the brick cannot parse (emulator side).
    #[error("bad request: {0}")]
    BadRequest(String),
    /// A command's arguments cannot be encoded (name too long, …).
    #[error("invalid argument: {0}")]
    InvalidArgument(String),
    /// No reply within the timeout.
    #[error("no reply to {} within {} ms", opcode_name(*.opcode), .after.as_millis())]
    Timeout { opcode: u8, after: Duration },
    /// The link is gone (device closed, cable or radio lost).
    #[error("link lost: {0}")]
    Disconnected(String),
    /// An operating-system error on the link.
    #[error("link I/O: {0}")]
    Io(#[from] std::io::Error),
    /// The serial device could not be opened or configured.
    #[error("serial port: {0}")]
    Serial(String),
    /// A USB error (no brick found, permissions, transfer error).
    #[error("USB: {0}")]
    Usb(String),
    /// A sensor did not become valid after SETINPUTMODE.
    #[error("sensor on input port {port} did not become valid")]
    SensorNotReady { port: u8 },
    /// A low-speed (I2C) transaction did not complete.
    #[error("I2C on input port {port}: {what}")]
    I2c { port: u8, what: String },
    /// An emergency stop that the brick did not confirm: it was sent (but
    /// the brick did not answer, or still reported a motor running) or it
    /// could not even be sent.
    #[error("{}: {cause}", if *.sent { "the stop was sent but the brick did not confirm it" } else { "the stop could not be sent" })]
    StopNotConfirmed { sent: bool, cause: Box<NxtError> },
    /// A motor still has power after a stop.
    #[error("motor {port} still at power {power} after the stop")]
    StillRunning { port: char, power: i8 },
    /// The brick sent a value outside its documented range.
    #[error("unexpected value from brick: {0}")]
    Unexpected(String),
}

impl NxtError {
    /// The status code, for [`NxtError::Status`].
    pub fn status(&self) -> Option<Status> {
        match self {
            NxtError::Status { status, .. } => Some(*status),
            _ => None,
        }
    }

    /// Errors of the link itself: the connection may have to be re-opened.
    pub fn is_link_lost(&self) -> bool {
        matches!(
            self,
            NxtError::Disconnected(_) | NxtError::Io(_) | NxtError::Usb(_) | NxtError::Serial(_)
        )
    }

    /// Errors after which asking again may well succeed: a lost, late or
    /// garbled reply, or a lost link.
    pub fn is_transient(&self) -> bool {
        self.is_link_lost()
            || matches!(
                self,
                NxtError::Timeout { .. }
                    | NxtError::Truncated { .. }
                    | NxtError::TooLong { .. }
                    | NxtError::WrongOpcode { .. }
                    | NxtError::NotAReply { .. }
                    | NxtError::Framing(_)
            )
    }
}

pub type Result<T, E = NxtError> = std::result::Result<T, E>;
