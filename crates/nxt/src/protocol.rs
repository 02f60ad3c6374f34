//! The NXT direct-command codec: pure functions from commands to telegram
//! bytes and from telegram bytes to replies (PC side), and the reverse
//! (brick side, used by the emulator).
//!
//! A telegram is `type, opcode, payload…` with little-endian integers
//! (see `shared/docs/nxt-protocol.md` §1.3–2). Framing (the Bluetooth length
//! prefix) is not part of a telegram; see [`frame_bt`] and [`Deframer`].
//!
//! Field types are lossless newtypes over the wire byte ([`OutputPort`],
//! [`SensorType`], …) with named constants, so that whatever is on the wire
//! decodes, and the brick side can answer out-of-range values the way the
//! firmware does.

use std::fmt;

use crate::error::{NxtError, Result};

/// Telegram type bytes (byte 0).
pub mod kind {
    /// Direct command, reply wanted.
    pub const DIRECT: u8 = 0x00;
    /// System command, reply wanted.
    pub const SYSTEM: u8 = 0x01;
    /// A reply.
    pub const REPLY: u8 = 0x02;
    /// Set on a command's type byte: no reply wanted.
    pub const NO_REPLY: u8 = 0x80;
}

/// Opcodes (byte 1).
pub mod op {
    pub const START_PROGRAM: u8 = 0x00;
    pub const STOP_PROGRAM: u8 = 0x01;
    pub const PLAY_SOUND_FILE: u8 = 0x02;
    pub const PLAY_TONE: u8 = 0x03;
    pub const SET_OUTPUT_STATE: u8 = 0x04;
    pub const SET_INPUT_MODE: u8 = 0x05;
    pub const GET_OUTPUT_STATE: u8 = 0x06;
    pub const GET_INPUT_VALUES: u8 = 0x07;
    pub const RESET_INPUT_SCALED_VALUE: u8 = 0x08;
    pub const MESSAGE_WRITE: u8 = 0x09;
    pub const RESET_MOTOR_POSITION: u8 = 0x0A;
    pub const GET_BATTERY_LEVEL: u8 = 0x0B;
    pub const STOP_SOUND_PLAYBACK: u8 = 0x0C;
    pub const KEEP_ALIVE: u8 = 0x0D;
    pub const LS_GET_STATUS: u8 = 0x0E;
    pub const LS_WRITE: u8 = 0x0F;
    pub const LS_READ: u8 = 0x10;
    pub const GET_CURRENT_PROGRAM_NAME: u8 = 0x11;
    pub const MESSAGE_READ: u8 = 0x13;
    /// System command.
    pub const GET_FIRMWARE_VERSION: u8 = 0x88;
    /// System command.
    pub const GET_DEVICE_INFO: u8 = 0x9B;
}

/// The name of an opcode, for messages.
pub fn opcode_name(opcode: u8) -> &'static str {
    match opcode {
        op::START_PROGRAM => "STARTPROGRAM",
        op::STOP_PROGRAM => "STOPPROGRAM",
        op::PLAY_SOUND_FILE => "PLAYSOUNDFILE",
        op::PLAY_TONE => "PLAYTONE",
        op::SET_OUTPUT_STATE => "SETOUTPUTSTATE",
        op::SET_INPUT_MODE => "SETINPUTMODE",
        op::GET_OUTPUT_STATE => "GETOUTPUTSTATE",
        op::GET_INPUT_VALUES => "GETINPUTVALUES",
        op::RESET_INPUT_SCALED_VALUE => "RESETINPUTSCALEDVALUE",
        op::MESSAGE_WRITE => "MESSAGEWRITE",
        op::RESET_MOTOR_POSITION => "RESETMOTORPOSITION",
        op::GET_BATTERY_LEVEL => "GETBATTERYLEVEL",
        op::STOP_SOUND_PLAYBACK => "STOPSOUNDPLAYBACK",
        op::KEEP_ALIVE => "KEEPALIVE",
        op::LS_GET_STATUS => "LSGETSTATUS",
        op::LS_WRITE => "LSWRITE",
        op::LS_READ => "LSREAD",
        op::GET_CURRENT_PROGRAM_NAME => "GETCURRENTPROGRAMNAME",
        op::MESSAGE_READ => "MESSAGEREAD",
        op::GET_FIRMWARE_VERSION => "GET FIRMWARE VERSION",
        op::GET_DEVICE_INFO => "GET DEVICE INFO",
        _ => "an unknown opcode",
    }
}

/// The largest telegram the brick accepts (not counting the Bluetooth prefix).
pub const MAX_TELEGRAM: usize = 64;

/// The status byte of a reply (§2.7).
#[derive(Clone, Copy, PartialEq, Eq, Hash)]
pub struct Status(pub u8);

impl Status {
    pub const SUCCESS: Status = Status(0x00);
    pub const PENDING: Status = Status(0x20);
    pub const MAILBOX_EMPTY: Status = Status(0x40);
    pub const REQUEST_FAILED: Status = Status(0xBD);
    pub const UNKNOWN_OPCODE: Status = Status(0xBE);
    pub const INSANE_PACKET: Status = Status(0xBF);
    pub const OUT_OF_RANGE: Status = Status(0xC0);
    pub const BUS_ERROR: Status = Status(0xDD);
    pub const NO_FREE_MEMORY: Status = Status(0xDE);
    pub const INVALID_CHANNEL: Status = Status(0xDF);
    pub const CHANNEL_BUSY: Status = Status(0xE0);
    pub const NO_ACTIVE_PROGRAM: Status = Status(0xEC);
    pub const ILLEGAL_SIZE: Status = Status(0xED);
    pub const ILLEGAL_MAILBOX: Status = Status(0xEE);
    pub const INVALID_FIELD: Status = Status(0xEF);
    pub const BAD_IO: Status = Status(0xF0);
    pub const INSUFFICIENT_MEMORY: Status = Status(0xFB);
    pub const BAD_ARGUMENTS: Status = Status(0xFF);

    pub fn code(self) -> u8 {
        self.0
    }

    pub fn is_success(self) -> bool {
        self.0 == 0
    }

    /// The meaning of the code as the LEGO documentation gives it.
    pub fn meaning(self) -> &'static str {
        match self.0 {
            0x00 => "success",
            0x20 => "pending communication transaction in progress",
            0x40 => "specified mailbox queue is empty",
            0xBD => "request failed (e.g. file not found)",
            0xBE => "unknown command opcode",
            0xBF => "insane packet",
            0xC0 => "data contains out-of-range values",
            0xDD => "communication bus error",
            0xDE => "no free memory in communication buffer",
            0xDF => "specified channel/connection is not valid",
            0xE0 => "specified channel/connection not configured or busy",
            0xEC => "no active program",
            0xED => "illegal size specified",
            0xEE => "illegal mailbox queue ID specified",
            0xEF => "attempted to access invalid field of a structure",
            0xF0 => "bad input or output specified",
            0xFB => "insufficient memory available",
            0xFF => "bad arguments",
            0x81..=0x93 => "system command error (file or flash)",
            _ => "undocumented status",
        }
    }
}

impl fmt::Display for Status {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.meaning())
    }
}

impl fmt::Debug for Status {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Status(0x{:02X}: {})", self.0, self.meaning())
    }
}

/// An output port: A, B, C, or all of them (SETOUTPUTSTATE only).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct OutputPort(pub u8);

impl OutputPort {
    pub const A: OutputPort = OutputPort(0);
    pub const B: OutputPort = OutputPort(1);
    pub const C: OutputPort = OutputPort(2);
    pub const ALL: OutputPort = OutputPort(0xFF);

    /// The port for a letter A–C (any case).
    pub fn from_letter(s: &str) -> Option<OutputPort> {
        match s.trim().to_ascii_uppercase().as_str() {
            "A" => Some(OutputPort::A),
            "B" => Some(OutputPort::B),
            "C" => Some(OutputPort::C),
            _ => None,
        }
    }

    /// The index 0–2 of a single real port.
    pub fn index(self) -> Option<usize> {
        (self.0 < 3).then_some(usize::from(self.0))
    }
}

impl fmt::Display for OutputPort {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.0 {
            0..=2 => write!(f, "{}", char::from(b'A' + self.0)),
            0xFF => f.write_str("all"),
            n => write!(f, "output 0x{n:02X}"),
        }
    }
}

/// An input port: 1–4 on the brick, 0–3 on the wire.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct InputPort(pub u8);

impl InputPort {
    pub const S1: InputPort = InputPort(0);
    pub const S2: InputPort = InputPort(1);
    pub const S3: InputPort = InputPort(2);
    pub const S4: InputPort = InputPort(3);

    /// The port for its number on the brick (1–4).
    pub fn from_number(n: u8) -> Option<InputPort> {
        (1..=4).contains(&n).then(|| InputPort(n - 1))
    }

    /// The number printed on the brick (1–4).
    pub fn number(self) -> u8 {
        self.0.wrapping_add(1)
    }

    pub fn index(self) -> Option<usize> {
        (self.0 < 4).then_some(usize::from(self.0))
    }
}

impl fmt::Display for InputPort {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.number())
    }
}

/// Output mode bit flags (§2.1).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub struct OutputMode(pub u8);

impl OutputMode {
    /// Coast / idle.
    pub const IDLE: OutputMode = OutputMode(0x00);
    pub const MOTOR_ON: OutputMode = OutputMode(0x01);
    pub const BRAKE: OutputMode = OutputMode(0x02);
    pub const REGULATED: OutputMode = OutputMode(0x04);

    pub fn contains(self, other: OutputMode) -> bool {
        self.0 & other.0 == other.0
    }
}

impl std::ops::BitOr for OutputMode {
    type Output = OutputMode;
    fn bitor(self, rhs: OutputMode) -> OutputMode {
        OutputMode(self.0 | rhs.0)
    }
}

/// Regulation mode (§2.1).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub struct RegulationMode(pub u8);

impl RegulationMode {
    pub const IDLE: RegulationMode = RegulationMode(0);
    pub const MOTOR_SPEED: RegulationMode = RegulationMode(1);
    pub const MOTOR_SYNC: RegulationMode = RegulationMode(2);
}

/// Run state (§2.1).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub struct RunState(pub u8);

impl RunState {
    pub const IDLE: RunState = RunState(0x00);
    pub const RAMP_UP: RunState = RunState(0x10);
    pub const RUNNING: RunState = RunState(0x20);
    pub const RAMP_DOWN: RunState = RunState(0x40);
}

/// Sensor type (§2.3).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub struct SensorType(pub u8);

impl SensorType {
    pub const NO_SENSOR: SensorType = SensorType(0x00);
    pub const SWITCH: SensorType = SensorType(0x01);
    pub const TEMPERATURE: SensorType = SensorType(0x02);
    pub const REFLECTION: SensorType = SensorType(0x03);
    pub const ANGLE: SensorType = SensorType(0x04);
    pub const LIGHT_ACTIVE: SensorType = SensorType(0x05);
    pub const LIGHT_INACTIVE: SensorType = SensorType(0x06);
    pub const SOUND_DB: SensorType = SensorType(0x07);
    pub const SOUND_DBA: SensorType = SensorType(0x08);
    pub const CUSTOM: SensorType = SensorType(0x09);
    pub const LOWSPEED: SensorType = SensorType(0x0A);
    pub const LOWSPEED_9V: SensorType = SensorType(0x0B);
    pub const HIGHSPEED: SensorType = SensorType(0x0C);
    pub const COLOR_FULL: SensorType = SensorType(0x0D);
    pub const COLOR_RED: SensorType = SensorType(0x0E);
    pub const COLOR_GREEN: SensorType = SensorType(0x0F);
    pub const COLOR_BLUE: SensorType = SensorType(0x10);
    pub const COLOR_NONE: SensorType = SensorType(0x11);
    pub const COLOR_EXIT: SensorType = SensorType(0x12);

    /// One of the NXT 2.0 colour sensor's types (0x0D–0x11).
    pub fn is_color(self) -> bool {
        (0x0D..=0x11).contains(&self.0)
    }

    /// LOWSPEED or LOWSPEED_9V (I2C).
    pub fn is_lowspeed(self) -> bool {
        self == SensorType::LOWSPEED || self == SensorType::LOWSPEED_9V
    }
}

/// Sensor mode (§2.3): the mode is `byte & 0xE0`, the slope `byte & 0x1F`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub struct SensorMode(pub u8);

impl SensorMode {
    pub const RAW: SensorMode = SensorMode(0x00);
    pub const BOOLEAN: SensorMode = SensorMode(0x20);
    pub const TRANSITION_COUNT: SensorMode = SensorMode(0x40);
    pub const PERIOD_COUNTER: SensorMode = SensorMode(0x60);
    pub const PCT_FULL_SCALE: SensorMode = SensorMode(0x80);
    pub const CELSIUS: SensorMode = SensorMode(0xA0);
    pub const FAHRENHEIT: SensorMode = SensorMode(0xC0);
    pub const ANGLE_STEP: SensorMode = SensorMode(0xE0);

    /// The mode without the slope bits.
    pub fn mode(self) -> SensorMode {
        SensorMode(self.0 & 0xE0)
    }

    pub fn slope(self) -> u8 {
        self.0 & 0x1F
    }
}

/// The arguments of SETOUTPUTSTATE, and (with the counters) the reply of
/// GETOUTPUTSTATE.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct OutputSetting {
    pub port: OutputPort,
    /// −100…100.
    pub power: i8,
    pub mode: OutputMode,
    pub regulation: RegulationMode,
    /// −100…100.
    pub turn_ratio: i8,
    pub run_state: RunState,
    /// Degrees; 0 = run forever.
    pub tacho_limit: u32,
}

impl OutputSetting {
    /// Power 0, motor on, brake, speed-regulated (holds the position), as
    /// nxt-python's `Motor.brake()`.
    pub fn brake(port: OutputPort) -> OutputSetting {
        OutputSetting {
            port,
            power: 0,
            mode: OutputMode::MOTOR_ON | OutputMode::BRAKE | OutputMode::REGULATED,
            regulation: RegulationMode::MOTOR_SPEED,
            turn_ratio: 0,
            run_state: RunState::RUNNING,
            tacho_limit: 0,
        }
    }

    /// Motor off, coasting.
    pub fn coast(port: OutputPort) -> OutputSetting {
        OutputSetting {
            port,
            power: 0,
            mode: OutputMode::IDLE,
            regulation: RegulationMode::IDLE,
            turn_ratio: 0,
            run_state: RunState::IDLE,
            tacho_limit: 0,
        }
    }

    /// Run at `power`, speed-regulated, braking at the end, for `tacho_limit`
    /// degrees (0 = until told otherwise).
    pub fn run(port: OutputPort, power: i8, tacho_limit: u32) -> OutputSetting {
        OutputSetting {
            port,
            power,
            mode: OutputMode::MOTOR_ON | OutputMode::BRAKE | OutputMode::REGULATED,
            regulation: RegulationMode::MOTOR_SPEED,
            turn_ratio: 0,
            run_state: RunState::RUNNING,
            tacho_limit,
        }
    }
}

/// The reply of GETOUTPUTSTATE.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct OutputState {
    pub setting: OutputSetting,
    /// Counts since the last reset of the tacho limit.
    pub tacho_count: i32,
    /// Counts since the last relative RESETMOTORPOSITION.
    pub block_tacho_count: i32,
    /// Counts since the last absolute RESETMOTORPOSITION.
    pub rotation_count: i32,
}

/// The reply of GETINPUTVALUES.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct InputValues {
    pub port: InputPort,
    pub valid: bool,
    pub calibrated: bool,
    pub sensor_type: SensorType,
    pub mode: SensorMode,
    pub raw: u16,
    pub normalized: u16,
    pub scaled: i16,
    pub calibrated_value: i16,
}

/// The reply of GET FIRMWARE VERSION.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct FirmwareVersion {
    pub protocol_major: u8,
    pub protocol_minor: u8,
    pub firmware_major: u8,
    pub firmware_minor: u8,
}

impl fmt::Display for FirmwareVersion {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "firmware {}.{:02}, protocol {}.{}",
            self.firmware_major, self.firmware_minor, self.protocol_major, self.protocol_minor
        )
    }
}

/// The reply of GET DEVICE INFO.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct DeviceInfo {
    pub name: String,
    pub bt_address: [u8; 6],
    pub link_quality: [u8; 4],
    pub free_flash: u32,
}

impl DeviceInfo {
    /// The Bluetooth address as `00:16:53:01:02:03`.
    pub fn address_string(&self) -> String {
        self.bt_address
            .iter()
            .map(|b| format!("{b:02X}"))
            .collect::<Vec<_>>()
            .join(":")
    }
}

/// A command the PC sends: every direct command of §2, and the two system
/// commands GET FIRMWARE VERSION and GET DEVICE INFO.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Command {
    StartProgram {
        file: String,
    },
    StopProgram,
    PlaySoundFile {
        looping: bool,
        file: String,
    },
    PlayTone {
        freq_hz: u16,
        duration_ms: u16,
    },
    SetOutputState(OutputSetting),
    SetInputMode {
        port: InputPort,
        sensor_type: SensorType,
        mode: SensorMode,
    },
    GetOutputState {
        port: OutputPort,
    },
    GetInputValues {
        port: InputPort,
    },
    ResetInputScaledValue {
        port: InputPort,
    },
    /// `data` is the message without its final NUL (the codec adds it).
    MessageWrite {
        inbox: u8,
        data: Vec<u8>,
    },
    ResetMotorPosition {
        port: OutputPort,
        relative: bool,
    },
    GetBatteryLevel,
    StopSoundPlayback,
    KeepAlive,
    LsGetStatus {
        port: InputPort,
    },
    LsWrite {
        port: InputPort,
        tx: Vec<u8>,
        rx_len: u8,
    },
    LsRead {
        port: InputPort,
    },
    GetCurrentProgramName,
    MessageRead {
        remote_inbox: u8,
        local_inbox: u8,
        remove: bool,
    },
    GetFirmwareVersion,
    GetDeviceInfo,
}

/// A decoded reply payload (status success).
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Reply {
    /// A 3-byte acknowledgement.
    Ack,
    OutputState(OutputState),
    InputValues(InputValues),
    BatteryLevel {
        millivolts: u16,
    },
    KeepAlive {
        sleep_timeout_ms: u32,
    },
    LsStatus {
        bytes_ready: u8,
    },
    /// The bytes read (the count given by the brick, at most 16).
    LsRead {
        data: Vec<u8>,
    },
    ProgramName(String),
    /// The message, without its trailing NULs.
    Message {
        local_inbox: u8,
        data: Vec<u8>,
    },
    FirmwareVersion(FirmwareVersion),
    DeviceInfo(DeviceInfo),
}

/// The length of a successful reply telegram, header (3 bytes) included.
pub fn reply_len(opcode: u8) -> Option<usize> {
    Some(match opcode {
        op::GET_OUTPUT_STATE => 25,
        op::GET_INPUT_VALUES => 16,
        op::GET_BATTERY_LEVEL => 5,
        op::KEEP_ALIVE => 7,
        op::LS_GET_STATUS => 4,
        op::LS_READ => 20,
        op::GET_CURRENT_PROGRAM_NAME => 23,
        op::MESSAGE_READ => 64,
        op::GET_FIRMWARE_VERSION => 7,
        op::GET_DEVICE_INFO => 33,
        op::START_PROGRAM
        | op::STOP_PROGRAM
        | op::PLAY_SOUND_FILE
        | op::PLAY_TONE
        | op::SET_OUTPUT_STATE
        | op::SET_INPUT_MODE
        | op::RESET_INPUT_SCALED_VALUE
        | op::MESSAGE_WRITE
        | op::RESET_MOTOR_POSITION
        | op::STOP_SOUND_PLAYBACK
        | op::LS_WRITE => 3,
        _ => return None,
    })
}

/// Encode a file name as the brick's 20-byte NUL-padded field (at most 19
/// characters, ASCII).
fn put_filename(out: &mut Vec<u8>, name: &str) -> Result<()> {
    put_fixed_str(out, name, 20)
}

fn put_fixed_str(out: &mut Vec<u8>, s: &str, size: usize) -> Result<()> {
    if !s.is_ascii() || s.len() >= size || s.bytes().any(|b| b == 0) {
        return Err(NxtError::InvalidArgument(format!(
            "{s:?} is not an ASCII name of at most {} characters",
            size - 1
        )));
    }
    out.extend_from_slice(s.as_bytes());
    out.resize(out.len() + size - s.len(), 0);
    Ok(())
}

fn get_fixed_str(bytes: &[u8]) -> String {
    let end = bytes.iter().position(|&b| b == 0).unwrap_or(bytes.len());
    bytes[..end].iter().map(|&b| char::from(b)).collect()
}

impl Command {
    pub fn opcode(&self) -> u8 {
        match self {
            Command::StartProgram { .. } => op::START_PROGRAM,
            Command::StopProgram => op::STOP_PROGRAM,
            Command::PlaySoundFile { .. } => op::PLAY_SOUND_FILE,
            Command::PlayTone { .. } => op::PLAY_TONE,
            Command::SetOutputState(_) => op::SET_OUTPUT_STATE,
            Command::SetInputMode { .. } => op::SET_INPUT_MODE,
            Command::GetOutputState { .. } => op::GET_OUTPUT_STATE,
            Command::GetInputValues { .. } => op::GET_INPUT_VALUES,
            Command::ResetInputScaledValue { .. } => op::RESET_INPUT_SCALED_VALUE,
            Command::MessageWrite { .. } => op::MESSAGE_WRITE,
            Command::ResetMotorPosition { .. } => op::RESET_MOTOR_POSITION,
            Command::GetBatteryLevel => op::GET_BATTERY_LEVEL,
            Command::StopSoundPlayback => op::STOP_SOUND_PLAYBACK,
            Command::KeepAlive => op::KEEP_ALIVE,
            Command::LsGetStatus { .. } => op::LS_GET_STATUS,
            Command::LsWrite { .. } => op::LS_WRITE,
            Command::LsRead { .. } => op::LS_READ,
            Command::GetCurrentProgramName => op::GET_CURRENT_PROGRAM_NAME,
            Command::MessageRead { .. } => op::MESSAGE_READ,
            Command::GetFirmwareVersion => op::GET_FIRMWARE_VERSION,
            Command::GetDeviceInfo => op::GET_DEVICE_INFO,
        }
    }

    /// A system command (type 0x01/0x81) rather than a direct one.
    pub fn is_system(&self) -> bool {
        matches!(self, Command::GetFirmwareVersion | Command::GetDeviceInfo)
    }

    /// Whether sending the command twice does no more than sending it once,
    /// so that it may be repeated after a lost reply.
    pub fn is_repeatable(&self) -> bool {
        !matches!(
            self,
            Command::StartProgram { .. }
                | Command::PlaySoundFile { .. }
                | Command::PlayTone { .. }
                | Command::MessageWrite { .. }
                | Command::MessageRead { remove: true, .. }
                | Command::LsRead { .. }
        )
    }

    /// The telegram (no framing). `reply` asks the brick for a reply
    /// (type 0x00/0x01) or not (0x80/0x81). Fails only on arguments the
    /// protocol cannot carry (names too long, message sizes, I2C lengths).
    pub fn encode(&self, reply: bool) -> Result<Vec<u8>> {
        let mut t = Vec::with_capacity(16);
        let base = if self.is_system() {
            kind::SYSTEM
        } else {
            kind::DIRECT
        };
        t.push(if reply { base } else { base | kind::NO_REPLY });
        t.push(self.opcode());
        match self {
            Command::StartProgram { file } => put_filename(&mut t, file)?,
            Command::PlaySoundFile { looping, file } => {
                t.push(u8::from(*looping));
                put_filename(&mut t, file)?;
            }
            Command::PlayTone {
                freq_hz,
                duration_ms,
            } => {
                t.extend_from_slice(&freq_hz.to_le_bytes());
                t.extend_from_slice(&duration_ms.to_le_bytes());
            }
            Command::SetOutputState(s) => {
                t.push(s.port.0);
                t.push(s.power as u8);
                t.push(s.mode.0);
                t.push(s.regulation.0);
                t.push(s.turn_ratio as u8);
                t.push(s.run_state.0);
                t.extend_from_slice(&s.tacho_limit.to_le_bytes());
            }
            Command::SetInputMode {
                port,
                sensor_type,
                mode,
            } => t.extend_from_slice(&[port.0, sensor_type.0, mode.0]),
            Command::GetOutputState { port } => t.push(port.0),
            Command::GetInputValues { port }
            | Command::ResetInputScaledValue { port }
            | Command::LsGetStatus { port }
            | Command::LsRead { port } => t.push(port.0),
            Command::MessageWrite { inbox, data } => {
                if data.len() > 58 || data.contains(&0) {
                    return Err(NxtError::InvalidArgument(format!(
                        "a message is at most 58 bytes without NUL, got {} bytes",
                        data.len()
                    )));
                }
                t.push(*inbox);
                t.push(data.len() as u8 + 1);
                t.extend_from_slice(data);
                t.push(0);
            }
            Command::ResetMotorPosition { port, relative } => {
                t.push(port.0);
                t.push(u8::from(*relative));
            }
            Command::LsWrite { port, tx, rx_len } => {
                if tx.len() > 16 || *rx_len > 16 {
                    return Err(NxtError::InvalidArgument(format!(
                        "I2C lengths are at most 16 bytes (tx {}, rx {rx_len})",
                        tx.len()
                    )));
                }
                t.push(port.0);
                t.push(tx.len() as u8);
                t.push(*rx_len);
                t.extend_from_slice(tx);
            }
            Command::MessageRead {
                remote_inbox,
                local_inbox,
                remove,
            } => t.extend_from_slice(&[*remote_inbox, *local_inbox, u8::from(*remove)]),
            Command::StopProgram
            | Command::GetBatteryLevel
            | Command::StopSoundPlayback
            | Command::KeepAlive
            | Command::GetCurrentProgramName
            | Command::GetFirmwareVersion
            | Command::GetDeviceInfo => {}
        }
        Ok(t)
    }

    /// Brick side: parse a request telegram into the command and whether a
    /// reply is wanted. Never panics; see [`RequestError`] for what it refuses.
    pub fn decode(telegram: &[u8]) -> std::result::Result<Request, RequestError> {
        let (&ty, rest) = telegram.split_first().ok_or(RequestError::Empty)?;
        let (&opcode, p) = rest.split_first().ok_or(RequestError::Empty)?;
        let reply = ty & kind::NO_REPLY == 0;
        let system = match ty & !kind::NO_REPLY {
            kind::DIRECT => false,
            kind::SYSTEM => true,
            _ => return Err(RequestError::NotARequest(ty)),
        };
        let bad = |what: &str| RequestError::Malformed {
            opcode,
            reply,
            what: what.to_string(),
        };
        let need = |n: usize| {
            if p.len() == n {
                Ok(())
            } else {
                Err(RequestError::Malformed {
                    opcode,
                    reply,
                    what: format!("payload of {} bytes, expected {n}", p.len()),
                })
            }
        };
        let file = |b: &[u8]| get_fixed_str(b);
        let command = if system {
            match opcode {
                op::GET_FIRMWARE_VERSION => {
                    need(0)?;
                    Command::GetFirmwareVersion
                }
                op::GET_DEVICE_INFO => {
                    need(0)?;
                    Command::GetDeviceInfo
                }
                _ => return Err(RequestError::UnknownOpcode { opcode, reply }),
            }
        } else {
            match opcode {
                op::START_PROGRAM => {
                    need(20)?;
                    Command::StartProgram { file: file(p) }
                }
                op::STOP_PROGRAM => {
                    need(0)?;
                    Command::StopProgram
                }
                op::PLAY_SOUND_FILE => {
                    need(21)?;
                    Command::PlaySoundFile {
                        looping: p[0] != 0,
                        file: file(&p[1..]),
                    }
                }
                op::PLAY_TONE => {
                    need(4)?;
                    Command::PlayTone {
                        freq_hz: u16::from_le_bytes([p[0], p[1]]),
                        duration_ms: u16::from_le_bytes([p[2], p[3]]),
                    }
                }
                op::SET_OUTPUT_STATE => {
                    need(10)?;
                    Command::SetOutputState(OutputSetting {
                        port: OutputPort(p[0]),
                        power: p[1] as i8,
                        mode: OutputMode(p[2]),
                        regulation: RegulationMode(p[3]),
                        turn_ratio: p[4] as i8,
                        run_state: RunState(p[5]),
                        tacho_limit: u32::from_le_bytes([p[6], p[7], p[8], p[9]]),
                    })
                }
                op::SET_INPUT_MODE => {
                    need(3)?;
                    Command::SetInputMode {
                        port: InputPort(p[0]),
                        sensor_type: SensorType(p[1]),
                        mode: SensorMode(p[2]),
                    }
                }
                op::GET_OUTPUT_STATE => {
                    need(1)?;
                    Command::GetOutputState {
                        port: OutputPort(p[0]),
                    }
                }
                op::GET_INPUT_VALUES => {
                    need(1)?;
                    Command::GetInputValues {
                        port: InputPort(p[0]),
                    }
                }
                op::RESET_INPUT_SCALED_VALUE => {
                    need(1)?;
                    Command::ResetInputScaledValue {
                        port: InputPort(p[0]),
                    }
                }
                op::MESSAGE_WRITE => {
                    if p.len() < 2 {
                        return Err(bad("MESSAGEWRITE without inbox and size"));
                    }
                    let size = usize::from(p[1]);
                    if p.len() != 2 + size {
                        return Err(bad("MESSAGEWRITE size does not match the data"));
                    }
                    // The firmware refuses an empty or oversized message,
                    // and one whose last byte is not NUL (§2.6).
                    if size == 0 || size > 59 || p[1 + size] != 0 {
                        return Err(RequestError::Rejected {
                            opcode,
                            reply,
                            status: Status::OUT_OF_RANGE,
                        });
                    }
                    Command::MessageWrite {
                        inbox: p[0],
                        data: p[2..1 + size].to_vec(),
                    }
                }
                op::RESET_MOTOR_POSITION => {
                    need(2)?;
                    Command::ResetMotorPosition {
                        port: OutputPort(p[0]),
                        relative: p[1] != 0,
                    }
                }
                op::GET_BATTERY_LEVEL => {
                    need(0)?;
                    Command::GetBatteryLevel
                }
                op::STOP_SOUND_PLAYBACK => {
                    need(0)?;
                    Command::StopSoundPlayback
                }
                op::KEEP_ALIVE => {
                    need(0)?;
                    Command::KeepAlive
                }
                op::LS_GET_STATUS => {
                    need(1)?;
                    Command::LsGetStatus {
                        port: InputPort(p[0]),
                    }
                }
                op::LS_WRITE => {
                    if p.len() < 3 {
                        return Err(bad("LSWRITE without port and lengths"));
                    }
                    let tx_len = usize::from(p[1]);
                    if p.len() != 3 + tx_len {
                        return Err(bad("LSWRITE tx length does not match the data"));
                    }
                    Command::LsWrite {
                        port: InputPort(p[0]),
                        tx: p[3..].to_vec(),
                        rx_len: p[2],
                    }
                }
                op::LS_READ => {
                    need(1)?;
                    Command::LsRead {
                        port: InputPort(p[0]),
                    }
                }
                op::GET_CURRENT_PROGRAM_NAME => {
                    need(0)?;
                    Command::GetCurrentProgramName
                }
                op::MESSAGE_READ => {
                    need(3)?;
                    Command::MessageRead {
                        remote_inbox: p[0],
                        local_inbox: p[1],
                        remove: p[2] != 0,
                    }
                }
                _ => return Err(RequestError::UnknownOpcode { opcode, reply }),
            }
        };
        Ok(Request { command, reply })
    }
}

/// A request as the brick receives it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Request {
    pub command: Command,
    /// The sender wants a reply.
    pub reply: bool,
}

/// Why the brick cannot take a request.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum RequestError {
    /// Fewer than two bytes.
    Empty,
    /// A reply telegram or an unknown type byte: never answered.
    NotARequest(u8),
    UnknownOpcode {
        opcode: u8,
        reply: bool,
    },
    Malformed {
        opcode: u8,
        reply: bool,
        what: String,
    },
    /// Well-formed but refused with this status.
    Rejected {
        opcode: u8,
        reply: bool,
        status: Status,
    },
}

/// PC side: check and decode the reply telegram to `command`.
///
/// Checks, in order: the type byte is 0x02; the echoed opcode is the
/// command's; there is a status byte; the status is success (otherwise
/// [`NxtError::Status`]); the length is exactly the opcode's reply length.
/// Never panics, whatever the bytes.
pub fn decode_reply(command: &Command, telegram: &[u8]) -> Result<Reply> {
    let opcode = command.opcode();
    let expected = reply_len(opcode).unwrap_or(3);
    let truncated = |got| NxtError::Truncated {
        opcode,
        expected,
        got,
    };
    let (&ty, rest) = telegram.split_first().ok_or(truncated(0))?;
    if ty != kind::REPLY {
        return Err(NxtError::NotAReply { type_byte: ty });
    }
    let (&echoed, rest) = rest.split_first().ok_or(truncated(1))?;
    if echoed != opcode {
        return Err(NxtError::WrongOpcode {
            expected: opcode,
            got: echoed,
        });
    }
    let (&status, p) = rest.split_first().ok_or(truncated(2))?;
    if status != 0 {
        return Err(NxtError::Status {
            opcode,
            status: Status(status),
        });
    }
    if telegram.len() < expected {
        return Err(truncated(telegram.len()));
    }
    if telegram.len() > expected {
        return Err(NxtError::TooLong {
            opcode,
            expected,
            got: telegram.len(),
        });
    }
    let u16_at = |i: usize| u16::from_le_bytes([p[i], p[i + 1]]);
    let u32_at = |i: usize| u32::from_le_bytes([p[i], p[i + 1], p[i + 2], p[i + 3]]);
    Ok(match opcode {
        op::GET_OUTPUT_STATE => Reply::OutputState(OutputState {
            setting: OutputSetting {
                port: OutputPort(p[0]),
                power: p[1] as i8,
                mode: OutputMode(p[2]),
                regulation: RegulationMode(p[3]),
                turn_ratio: p[4] as i8,
                run_state: RunState(p[5]),
                tacho_limit: u32_at(6),
            },
            tacho_count: u32_at(10) as i32,
            block_tacho_count: u32_at(14) as i32,
            rotation_count: u32_at(18) as i32,
        }),
        op::GET_INPUT_VALUES => Reply::InputValues(InputValues {
            port: InputPort(p[0]),
            valid: p[1] != 0,
            calibrated: p[2] != 0,
            sensor_type: SensorType(p[3]),
            mode: SensorMode(p[4]),
            raw: u16_at(5),
            normalized: u16_at(7),
            scaled: u16_at(9) as i16,
            calibrated_value: u16_at(11) as i16,
        }),
        op::GET_BATTERY_LEVEL => Reply::BatteryLevel {
            millivolts: u16_at(0),
        },
        op::KEEP_ALIVE => Reply::KeepAlive {
            sleep_timeout_ms: u32_at(0),
        },
        op::LS_GET_STATUS => Reply::LsStatus { bytes_ready: p[0] },
        op::LS_READ => {
            let n = usize::from(p[0]);
            if n > 16 {
                return Err(NxtError::Unexpected(format!(
                    "LSREAD says {n} bytes were read, at most 16 fit"
                )));
            }
            Reply::LsRead {
                data: p[1..1 + n].to_vec(),
            }
        }
        op::GET_CURRENT_PROGRAM_NAME => Reply::ProgramName(get_fixed_str(&p[..20])),
        op::MESSAGE_READ => {
            let n = usize::from(p[1]).min(59);
            let mut data = p[2..2 + n].to_vec();
            while data.last() == Some(&0) {
                data.pop();
            }
            Reply::Message {
                local_inbox: p[0],
                data,
            }
        }
        op::GET_FIRMWARE_VERSION => Reply::FirmwareVersion(FirmwareVersion {
            protocol_minor: p[0],
            protocol_major: p[1],
            firmware_minor: p[2],
            firmware_major: p[3],
        }),
        op::GET_DEVICE_INFO => {
            let mut bt_address = [0; 6];
            bt_address.copy_from_slice(&p[15..21]);
            let mut link_quality = [0; 4];
            link_quality.copy_from_slice(&p[22..26]);
            Reply::DeviceInfo(DeviceInfo {
                name: get_fixed_str(&p[..15]),
                bt_address,
                link_quality,
                free_flash: u32_at(26),
            })
        }
        _ => Reply::Ack,
    })
}

/// Brick side: the reply telegram `02 op status payload`.
pub fn reply_telegram(opcode: u8, status: Status, payload: &[u8]) -> Vec<u8> {
    let mut t = Vec::with_capacity(3 + payload.len());
    t.extend_from_slice(&[kind::REPLY, opcode, status.0]);
    t.extend_from_slice(payload);
    t
}

/// Brick side: the payload (after the status byte) of a reply.
pub fn encode_reply_payload(reply: &Reply) -> Vec<u8> {
    let mut p = Vec::with_capacity(32);
    match reply {
        Reply::Ack => {}
        Reply::OutputState(o) => {
            let s = &o.setting;
            p.extend_from_slice(&[
                s.port.0,
                s.power as u8,
                s.mode.0,
                s.regulation.0,
                s.turn_ratio as u8,
                s.run_state.0,
            ]);
            p.extend_from_slice(&s.tacho_limit.to_le_bytes());
            p.extend_from_slice(&o.tacho_count.to_le_bytes());
            p.extend_from_slice(&o.block_tacho_count.to_le_bytes());
            p.extend_from_slice(&o.rotation_count.to_le_bytes());
        }
        Reply::InputValues(v) => {
            p.extend_from_slice(&[
                v.port.0,
                u8::from(v.valid),
                u8::from(v.calibrated),
                v.sensor_type.0,
                v.mode.0,
            ]);
            p.extend_from_slice(&v.raw.to_le_bytes());
            p.extend_from_slice(&v.normalized.to_le_bytes());
            p.extend_from_slice(&v.scaled.to_le_bytes());
            p.extend_from_slice(&v.calibrated_value.to_le_bytes());
        }
        Reply::BatteryLevel { millivolts } => p.extend_from_slice(&millivolts.to_le_bytes()),
        Reply::KeepAlive { sleep_timeout_ms } => {
            p.extend_from_slice(&sleep_timeout_ms.to_le_bytes())
        }
        Reply::LsStatus { bytes_ready } => p.push(*bytes_ready),
        Reply::LsRead { data } => {
            let n = data.len().min(16);
            p.push(n as u8);
            p.extend_from_slice(&data[..n]);
            p.resize(17, 0);
        }
        Reply::ProgramName(name) => {
            let b = name.as_bytes();
            let n = b.len().min(19);
            p.extend_from_slice(&b[..n]);
            p.resize(20, 0);
        }
        Reply::Message { local_inbox, data } => {
            let n = data.len().min(58);
            p.push(*local_inbox);
            p.push(n as u8 + 1);
            p.extend_from_slice(&data[..n]);
            p.resize(61, 0);
        }
        Reply::FirmwareVersion(v) => p.extend_from_slice(&[
            v.protocol_minor,
            v.protocol_major,
            v.firmware_minor,
            v.firmware_major,
        ]),
        Reply::DeviceInfo(d) => {
            let b = d.name.as_bytes();
            let n = b.len().min(14);
            p.extend_from_slice(&b[..n]);
            p.resize(15, 0);
            p.extend_from_slice(&d.bt_address);
            p.push(0);
            p.extend_from_slice(&d.link_quality);
            p.extend_from_slice(&d.free_flash.to_le_bytes());
        }
    }
    p
}

/// Bluetooth framing: the 2-byte little-endian length, then the telegram.
pub fn frame_bt(telegram: &[u8]) -> Vec<u8> {
    let mut f = Vec::with_capacity(telegram.len() + 2);
    f.extend_from_slice(&(telegram.len() as u16).to_le_bytes());
    f.extend_from_slice(telegram);
    f
}

/// Splits a Bluetooth byte stream into telegrams. An impossible length
/// (0 or over [`MAX_TELEGRAM`]) is reported once and the buffered bytes are
/// dropped, so that the stream can resynchronise on the next burst.
#[derive(Debug, Default)]
pub struct Deframer {
    buf: Vec<u8>,
}

impl Deframer {
    pub fn new() -> Deframer {
        Deframer::default()
    }

    pub fn push(&mut self, bytes: &[u8]) {
        self.buf.extend_from_slice(bytes);
    }

    /// Bytes received but not yet part of a complete telegram.
    pub fn pending(&self) -> usize {
        self.buf.len()
    }

    /// Drop everything buffered.
    pub fn clear(&mut self) {
        self.buf.clear();
    }

    /// The next complete telegram, if any.
    pub fn next_telegram(&mut self) -> Option<Result<Vec<u8>>> {
        if self.buf.len() < 2 {
            return None;
        }
        let len = usize::from(u16::from_le_bytes([self.buf[0], self.buf[1]]));
        if len == 0 || len > MAX_TELEGRAM {
            self.buf.clear();
            return Some(Err(NxtError::Framing(format!(
                "length prefix {len} (must be 1–{MAX_TELEGRAM})"
            ))));
        }
        if self.buf.len() < 2 + len {
            return None;
        }
        let t = self.buf[2..2 + len].to_vec();
        self.buf.drain(..2 + len);
        Some(Ok(t))
    }
}
