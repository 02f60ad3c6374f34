//! An emulated NXT brick: answers telegrams the way the LEGO firmware does
//! (nxt-protocol.md §2.4–2.6), over a pluggable physical world.
//!
//! The firmware part ([`EmulatedBrick`]) keeps the output and input port
//! state, the status codes, the invalid timer after SETINPUTMODE, the
//! low-speed (I2C) transaction of the ultrasonic sensor, the mailboxes and
//! the sleep timer that KEEPALIVE resets. What the motors move and what the
//! sensors see is an [`EmulatedBody`]: [`StaticBody`] (sensors set by hand,
//! motors counting tachos) for tests, or [`crate::body::RobotBody`], which
//! carries a simulated robot.
//!
//! Two clocks drive the brick, both in milliseconds: the firmware clock
//! ([`EmulatedBrick::advance_firmware`]: sensor timers, I2C, sleep) and the
//! body's clock ([`EmulatedBrick::advance_body`]). Served over a
//! pseudo-terminal both follow the wall clock ([`EmulatedBrick::advance`]);
//! in memory ([`crate::transport::EmulatorLink`]) the body follows model time
//! and the firmware clock also moves when the client waits.

use std::collections::VecDeque;

use robot::Color;

use crate::protocol::{
    encode_reply_payload, op, reply_len, reply_telegram, Command, DeviceInfo, FirmwareVersion,
    InputPort, InputValues, OutputMode, OutputPort, OutputSetting, OutputState, Reply, Request,
    RequestError, RunState, SensorMode, SensorType, Status,
};

/// What the firmware asks of one motor.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MotorDrive {
    /// −100…100; 0 when the motor is off.
    pub power: i8,
    /// Hold the position when stopped (BRAKE) rather than coast.
    pub brake: bool,
    /// Degrees to run from now on before stopping; 0 = until told otherwise.
    pub tacho_limit: u32,
}

impl MotorDrive {
    pub const OFF: MotorDrive = MotorDrive {
        power: 0,
        brake: false,
        tacho_limit: 0,
    };
}

/// What a motor reports back.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct MotorReport {
    /// Degrees turned since power-on (signed).
    pub tacho: i32,
    /// Still running: false once a tacho limit is reached or the motor was
    /// stopped by the body.
    pub running: bool,
}

/// What a sensor physically attached to an input port sees.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Physical {
    /// Nothing plugged in.
    Nothing,
    /// A touch sensor.
    Touch { pressed: bool },
    /// The NXT 2.0 colour sensor over a floor of this colour.
    Floor(Color),
    /// The ultrasonic sensor: distance to the nearest echo in cm (255 = none).
    Sonar { cm: u8 },
}

/// The physical world of the emulated brick: its three motors and four
/// sensors. Ports are indices: outputs 0–2 (A–C), inputs 0–3 (1–4).
pub trait EmulatedBody: Send {
    /// The firmware changed what motor `port` should do.
    fn set_motor(&mut self, port: usize, drive: MotorDrive);
    /// Motor `port`'s tacho count and whether it is still running.
    fn motor(&mut self, port: usize) -> MotorReport;
    /// What the sensor on input `port` sees now.
    fn sensor(&mut self, port: usize) -> Physical;
    /// Let the world run up to `now_ms` (never goes backwards).
    fn advance(&mut self, now_ms: u64);
}

impl<B: EmulatedBody + ?Sized> EmulatedBody for Box<B> {
    fn set_motor(&mut self, port: usize, drive: MotorDrive) {
        (**self).set_motor(port, drive)
    }
    fn motor(&mut self, port: usize) -> MotorReport {
        (**self).motor(port)
    }
    fn sensor(&mut self, port: usize) -> Physical {
        (**self).sensor(port)
    }
    fn advance(&mut self, now_ms: u64) {
        (**self).advance(now_ms)
    }
}

/// The firmware's tacho-limit bookkeeping for one motor, as the LEGO
/// firmware keeps it (nxt-protocol.md §2.2: "a new limit is added to the one
/// still pending"): the motor has a *target* on its tacho count. A command
/// with a tacho limit moves the target by the limit in the direction of its
/// power (so a limit sent while a limited run is under way adds to what it
/// has left) and the motor stops when its count reaches the target; a
/// command with limit 0 runs "forever", and while it turns the target
/// follows the count. A stop (power 0) leaves the target where it is: what a
/// braked limited run had left still counts for the next limited command.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TachoTarget {
    target: f64,
    forever: bool,
}

impl Default for TachoTarget {
    /// At power-on: the target is the count (0), running forever.
    fn default() -> Self {
        TachoTarget {
            target: 0.0,
            forever: true,
        }
    }
}

impl TachoTarget {
    /// A motor command arrived.
    pub fn command(&mut self, drive: MotorDrive) {
        if drive.tacho_limit == 0 {
            self.forever = true;
        } else {
            self.forever = false;
            self.target += f64::from(drive.power.signum()) * f64::from(drive.tacho_limit);
        }
    }

    /// The motor, at `power`, is at `tacho`: whether its limited run has
    /// reached the target (and must stop there). Running forever, the
    /// target follows the count.
    pub fn reached(&mut self, power: i8, tacho: f64) -> bool {
        if self.forever {
            if power != 0 {
                self.target = tacho;
            }
            return false;
        }
        (power > 0 && tacho >= self.target) || (power < 0 && tacho <= self.target)
    }

    /// The target, for a limited run (`None` when running forever).
    pub fn target(&self) -> Option<f64> {
        (!self.forever).then_some(self.target)
    }
}

/// A body with sensors that read what they are set to and motors that turn
/// at `deg_per_s_at_full` × power/100 degrees per second, stopping exactly at
/// their tacho target ([`TachoTarget`]).
#[derive(Clone, Debug)]
pub struct StaticBody {
    pub sensors: [Physical; 4],
    /// Speed at power 100 (an NXT motor: about 900°/s unloaded at 9 V).
    pub deg_per_s_at_full: f64,
    motors: [SimpleMotor; 3],
    now_ms: u64,
}

#[derive(Clone, Copy, Debug, Default)]
struct SimpleMotor {
    power: i8,
    tacho: f64,
    target: TachoTarget,
    running: bool,
}

impl Default for StaticBody {
    /// The paper's robot on a white floor: touch sensors released on 1 and 2,
    /// colour sensor on 3, ultrasonic on 4 seeing a wall 100 cm ahead.
    fn default() -> Self {
        StaticBody {
            sensors: [
                Physical::Touch { pressed: false },
                Physical::Touch { pressed: false },
                Physical::Floor(Color::White),
                Physical::Sonar { cm: 100 },
            ],
            deg_per_s_at_full: 900.0,
            motors: [SimpleMotor::default(); 3],
            now_ms: 0,
        }
    }
}

impl StaticBody {
    pub fn new(sensors: [Physical; 4]) -> StaticBody {
        StaticBody {
            sensors,
            ..StaticBody::default()
        }
    }
}

impl EmulatedBody for StaticBody {
    fn set_motor(&mut self, port: usize, drive: MotorDrive) {
        if let Some(m) = self.motors.get_mut(port) {
            m.target.command(drive);
            m.power = drive.power;
            // A target already reached ends the run at once.
            m.running = drive.power != 0 && !m.target.reached(drive.power, m.tacho);
            if !m.running {
                m.power = 0;
            }
        }
    }

    fn motor(&mut self, port: usize) -> MotorReport {
        self.motors
            .get(port)
            .map(|m| MotorReport {
                tacho: m.tacho.round() as i32,
                running: m.running,
            })
            .unwrap_or_default()
    }

    fn sensor(&mut self, port: usize) -> Physical {
        self.sensors.get(port).copied().unwrap_or(Physical::Nothing)
    }

    fn advance(&mut self, now_ms: u64) {
        if now_ms <= self.now_ms {
            return;
        }
        let dt = (now_ms - self.now_ms) as f64 / 1000.0;
        self.now_ms = now_ms;
        for m in &mut self.motors {
            if !m.running {
                continue;
            }
            m.tacho += self.deg_per_s_at_full * f64::from(m.power) / 100.0 * dt;
            if m.target.reached(m.power, m.tacho) {
                // Stop exactly at the target.
                m.tacho = m.target.target().unwrap_or(m.tacho);
                m.running = false;
                m.power = 0;
            }
        }
    }
}

/// The brick's identity and fixed readings.
#[derive(Clone, Debug)]
pub struct BrickConfig {
    pub firmware: FirmwareVersion,
    pub device: DeviceInfo,
    pub battery_mv: u16,
    /// The sleep timeout KEEPALIVE reports; the brick switches off after this
    /// long without a KEEPALIVE. `None`: never sleeps.
    pub sleep_timeout_ms: Option<u32>,
    /// LSGETSTATUS polls answered "pending" (0x20) after each I2C read
    /// before the data is ready, unless `i2c_ms` passed first.
    pub i2c_pending_polls: u32,
    /// Firmware time an I2C read takes.
    pub i2c_ms: u64,
    /// The running program, if any (mailboxes only work with one).
    pub program: Option<String>,
}

impl Default for BrickConfig {
    fn default() -> Self {
        BrickConfig {
            firmware: FirmwareVersion {
                protocol_major: 1,
                protocol_minor: 124,
                firmware_major: 1,
                firmware_minor: 29,
            },
            device: DeviceInfo {
                name: "NXT".to_string(),
                bt_address: [0x00, 0x16, 0x53, 0x01, 0x02, 0x03],
                link_quality: [0; 4],
                free_flash: 45000,
            },
            battery_mv: 8123,
            sleep_timeout_ms: Some(600_000),
            i2c_pending_polls: 1,
            i2c_ms: 5,
            program: None,
        }
    }
}

#[derive(Clone, Copy, Debug)]
struct Output {
    setting: OutputSetting,
    block_offset: i32,
    rotation_offset: i32,
}

#[derive(Clone, Debug, PartialEq, Eq)]
enum LowSpeed {
    Idle,
    Pending {
        data: Vec<u8>,
        polls_left: u32,
        since_ms: u64,
    },
    Ready(Vec<u8>),
    BusError,
}

#[derive(Clone, Debug)]
struct Input {
    sensor_type: SensorType,
    mode: SensorMode,
    valid_from_ms: u64,
    ls: LowSpeed,
    /// Ultrasonic registers written by the client (0x40 interval, 0x41 command).
    sonar_interval: u8,
    sonar_command: u8,
}

/// The firmware of an emulated brick over a body `B`.
pub struct EmulatedBrick<B> {
    body: B,
    config: BrickConfig,
    outputs: [Output; 3],
    inputs: [Input; 4],
    mailboxes: Vec<VecDeque<Vec<u8>>>,
    now_ms: u64,
    last_keepalive_ms: u64,
    asleep: bool,
    black_hole: bool,
    telegrams: u64,
    dropped: u64,
}

/// How long the firmware keeps a port invalid after SETINPUTMODE (§2.4).
pub fn invalid_time_ms(t: SensorType) -> u64 {
    if t.is_color() {
        400
    } else if t == SensorType::SOUND_DB || t == SensorType::SOUND_DBA {
        300
    } else {
        20
    }
}

/// The reflected level (0…1023) the colour sensor reads over a colour with
/// its lamp in one colour, or ambient light with the lamp off.
fn reflected(color: Color, lamp: SensorType) -> u16 {
    // (red, green, blue) reflectance of the floor colours, per mille.
    let (r, g, b) = match color {
        Color::Black => (60, 60, 60),
        Color::Blue => (120, 250, 700),
        Color::Green => (150, 600, 200),
        Color::Yellow => (750, 700, 150),
        Color::Red => (750, 150, 120),
        Color::White => (900, 900, 900),
    };
    let per_mille: u32 = match lamp {
        SensorType::COLOR_RED => r,
        SensorType::COLOR_GREEN => g,
        SensorType::COLOR_BLUE => b,
        _ => 20,
    };
    (per_mille * 1023 / 1000) as u16
}

/// What the ultrasonic sensor answers to an I2C read of `len` bytes from
/// `reg`. The identification fields overlap by address (the type string at
/// 0x10 is 8 bytes, yet the scale factor is at 0x12), so, as on the sensor,
/// a read answers the field that starts at its address; the measurement and
/// settings registers (0x40 on) read as consecutive bytes.
fn sonar_registers(reg: u8, len: usize, cm: u8, interval: u8, command: u8) -> Vec<u8> {
    let field: Option<&[u8]> = match reg {
        0x00 => Some(b"V1.0"),
        0x08 => Some(b"LEGO"),
        0x10 => Some(b"Sonar"),
        0x14 => Some(b"10E-2m"),
        _ => None,
    };
    if let Some(f) = field {
        let mut v = f.to_vec();
        v.resize(len, 0);
        return v;
    }
    let byte = |r: usize| -> u8 {
        match r {
            0x12 | 0x51 => 0x01, // scale factor
            0x13 | 0x52 => 0x0E, // scale divisor
            0x40 => interval,
            0x41 => command,
            0x42 => cm,
            0x43..=0x49 => 255, // no further echoes
            _ => 0,
        }
    };
    (0..len).map(|i| byte(usize::from(reg) + i)).collect()
}

impl<B: EmulatedBody> EmulatedBrick<B> {
    pub fn new(body: B) -> Self {
        EmulatedBrick::with_config(body, BrickConfig::default())
    }

    pub fn with_config(body: B, config: BrickConfig) -> Self {
        let input = Input {
            sensor_type: SensorType::NO_SENSOR,
            mode: SensorMode::RAW,
            valid_from_ms: 0,
            ls: LowSpeed::Idle,
            sonar_interval: 0,
            sonar_command: 0x02,
        };
        EmulatedBrick {
            body,
            config,
            outputs: [0u8, 1, 2].map(|p| Output {
                setting: OutputSetting::coast(OutputPort(p)),
                block_offset: 0,
                rotation_offset: 0,
            }),
            inputs: [input.clone(), input.clone(), input.clone(), input],
            mailboxes: vec![VecDeque::new(); 20],
            now_ms: 0,
            last_keepalive_ms: 0,
            asleep: false,
            black_hole: false,
            telegrams: 0,
            dropped: 0,
        }
    }

    pub fn body(&self) -> &B {
        &self.body
    }

    pub fn body_mut(&mut self) -> &mut B {
        &mut self.body
    }

    pub fn config(&self) -> &BrickConfig {
        &self.config
    }

    pub fn config_mut(&mut self) -> &mut BrickConfig {
        &mut self.config
    }

    /// The firmware clock.
    pub fn now_ms(&self) -> u64 {
        self.now_ms
    }

    /// Telegrams received so far (answered or not).
    pub fn telegrams_received(&self) -> u64 {
        self.telegrams
    }

    /// Lose the link (`true`) or get it back: while the link is lost no
    /// telegram reaches the firmware and none is answered, but the firmware
    /// runs on — motors keep their setting until a tacho limit or the sleep
    /// timer ends them. For testing what the brick does on its own.
    pub fn set_black_hole(&mut self, lost: bool) {
        self.black_hole = lost;
    }

    pub fn is_black_hole(&self) -> bool {
        self.black_hole
    }

    /// Telegrams lost while the link was black-holed.
    pub fn telegrams_dropped(&self) -> u64 {
        self.dropped
    }

    /// The brick switched itself off (no KEEPALIVE within the sleep timeout).
    pub fn is_asleep(&self) -> bool {
        self.asleep
    }

    /// Press the orange button: switch a sleeping brick back on.
    pub fn wake(&mut self) {
        self.asleep = false;
        self.last_keepalive_ms = self.now_ms;
    }

    /// The last setting of output `port` (0–2), as GETOUTPUTSTATE reports it.
    pub fn output_setting(&mut self, port: usize) -> Option<OutputSetting> {
        self.output_state(port).map(|s| s.setting)
    }

    /// Advance both the firmware and the body to `now_ms` (wall-clock use).
    pub fn advance(&mut self, now_ms: u64) {
        self.advance_firmware(now_ms);
        self.advance_body(now_ms);
    }

    /// Advance the firmware clock (timers, I2C, sleep).
    pub fn advance_firmware(&mut self, now_ms: u64) {
        if now_ms > self.now_ms {
            self.now_ms = now_ms;
        }
        if let Some(timeout) = self.config.sleep_timeout_ms {
            if !self.asleep && self.now_ms - self.last_keepalive_ms > u64::from(timeout) {
                self.asleep = true;
                for (p, o) in self.outputs.iter_mut().enumerate() {
                    o.setting = OutputSetting::coast(OutputPort(p as u8));
                    self.body.set_motor(p, MotorDrive::OFF);
                }
            }
        }
    }

    /// Advance the body's world.
    pub fn advance_body(&mut self, now_ms: u64) {
        self.body.advance(now_ms);
    }

    fn output_state(&mut self, port: usize) -> Option<OutputState> {
        let o = *self.outputs.get(port)?;
        let report = self.body.motor(port);
        let mut setting = o.setting;
        if !report.running && setting.run_state != RunState::IDLE && setting.power != 0 {
            // The firmware ends a run at its tacho limit (or the body stopped it).
            setting.run_state = RunState::IDLE;
            setting.power = 0;
            self.outputs[port].setting = setting;
        }
        Some(OutputState {
            setting,
            tacho_count: report.tacho,
            block_tacho_count: report.tacho.wrapping_sub(o.block_offset),
            rotation_count: report.tacho.wrapping_sub(o.rotation_offset),
        })
    }

    fn set_output(&mut self, port: usize, s: OutputSetting) {
        let mut s = s;
        s.port = OutputPort(port as u8);
        s.power = s.power.clamp(-100, 100);
        self.outputs[port].setting = s;
        let on = s.mode.contains(OutputMode::MOTOR_ON) && s.run_state != RunState::IDLE;
        let drive = MotorDrive {
            power: if on { s.power } else { 0 },
            brake: s.mode.contains(OutputMode::BRAKE),
            tacho_limit: s.tacho_limit,
        };
        self.body.set_motor(port, drive);
    }

    fn input_values(&mut self, port: usize) -> InputValues {
        let input = &self.inputs[port];
        let (t, mode) = (input.sensor_type, input.mode);
        let valid = self.now_ms >= input.valid_from_ms;
        let physical = self.body.sensor(port);
        let (raw, normalized, scaled): (u16, u16, i16) = if t == SensorType::NO_SENSOR {
            (0, 0, 0)
        } else if t.is_color() {
            match physical {
                Physical::Floor(c) if t == SensorType::COLOR_FULL => (0, 0, i16::from(c.number())),
                Physical::Floor(c) => {
                    let v = reflected(c, t);
                    (v, v, v as i16)
                }
                _ => (0, 0, 0),
            }
        } else if t.is_lowspeed() {
            (0, 0, 0)
        } else {
            // An analogue sensor: the touch sensor reads low when pressed;
            // an open input reads near full scale.
            let raw = match physical {
                Physical::Touch { pressed: true } => 183,
                _ => 1023,
            };
            let scaled = match mode.mode() {
                SensorMode::BOOLEAN => i16::from(raw <= 460),
                SensorMode::PCT_FULL_SCALE => ((1023 - raw) as u32 * 100 / 1023) as i16,
                _ => raw as i16,
            };
            (raw, raw, scaled)
        };
        InputValues {
            port: InputPort(port as u8),
            valid,
            calibrated: false,
            sensor_type: t,
            mode,
            raw: if valid { raw } else { 0 },
            normalized: if valid { normalized } else { 0 },
            scaled: if valid { scaled } else { 0 },
            calibrated_value: if valid { normalized as i16 } else { 0 },
        }
    }

    /// Take one telegram (no framing) and give the reply telegram, if the
    /// firmware would send one. Never panics.
    pub fn handle(&mut self, telegram: &[u8]) -> Option<Vec<u8>> {
        self.telegrams += 1;
        if self.black_hole {
            self.dropped += 1;
            return None;
        }
        if self.asleep {
            return None;
        }
        let Request { command, reply } = match Command::decode(telegram) {
            Ok(r) => r,
            Err(RequestError::Empty) | Err(RequestError::NotARequest(_)) => return None,
            Err(RequestError::UnknownOpcode { opcode, reply }) => {
                return reply.then(|| reply_telegram(opcode, Status::UNKNOWN_OPCODE, &[]));
            }
            Err(RequestError::Rejected {
                opcode,
                reply,
                status,
            }) => return reply.then(|| self.error_reply(opcode, status)),
            Err(RequestError::Malformed { opcode, reply, .. }) => {
                return reply.then(|| self.error_reply(opcode, Status::INSANE_PACKET));
            }
        };
        let opcode = command.opcode();
        let answer = self.execute(command);
        if !reply {
            return None;
        }
        Some(match answer {
            Ok(r) => reply_telegram(opcode, Status::SUCCESS, &encode_reply_payload(&r)),
            Err(status) => self.error_reply(opcode, status),
        })
    }

    /// An error reply: GET* commands still send their full length, zeroed.
    fn error_reply(&self, opcode: u8, status: Status) -> Vec<u8> {
        let len = match opcode {
            op::GET_OUTPUT_STATE | op::GET_INPUT_VALUES | op::LS_GET_STATUS | op::LS_READ => {
                reply_len(opcode).unwrap_or(3)
            }
            _ => 3,
        };
        reply_telegram(opcode, status, &vec![0; len - 3])
    }

    fn execute(&mut self, command: Command) -> Result<Reply, Status> {
        let input_index = |p: InputPort| p.index().ok_or(Status::OUT_OF_RANGE);
        match command {
            Command::StartProgram { .. } => Err(Status::REQUEST_FAILED),
            Command::StopProgram => match self.config.program.take() {
                Some(_) => Ok(Reply::Ack),
                None => Err(Status::NO_ACTIVE_PROGRAM),
            },
            Command::PlaySoundFile { .. } => Err(Status::REQUEST_FAILED),
            Command::PlayTone { .. } | Command::StopSoundPlayback => Ok(Reply::Ack),
            Command::SetOutputState(s) => {
                if s.port == OutputPort::ALL {
                    for p in 0..3 {
                        self.set_output(p, s);
                    }
                } else {
                    let p = s.port.index().ok_or(Status::OUT_OF_RANGE)?;
                    self.set_output(p, s);
                }
                Ok(Reply::Ack)
            }
            Command::SetInputMode {
                port,
                sensor_type,
                mode,
            } => {
                let p = input_index(port)?;
                let now = self.now_ms;
                let input = &mut self.inputs[p];
                input.sensor_type = sensor_type;
                input.mode = mode;
                input.valid_from_ms = now + invalid_time_ms(sensor_type);
                input.ls = LowSpeed::Idle;
                Ok(Reply::Ack)
            }
            Command::GetOutputState { port } => {
                let p = port.index().ok_or(Status::OUT_OF_RANGE)?;
                Ok(Reply::OutputState(
                    self.output_state(p).ok_or(Status::OUT_OF_RANGE)?,
                ))
            }
            Command::GetInputValues { port } => {
                let p = input_index(port)?;
                Ok(Reply::InputValues(self.input_values(p)))
            }
            Command::ResetInputScaledValue { port } => {
                input_index(port)?;
                Ok(Reply::Ack)
            }
            Command::MessageWrite { inbox, data } => {
                if inbox >= 20 {
                    return Err(Status::ILLEGAL_MAILBOX);
                }
                if self.config.program.is_none() {
                    return Err(Status::NO_ACTIVE_PROGRAM);
                }
                let q = &mut self.mailboxes[usize::from(inbox)];
                if q.len() == 5 {
                    q.pop_front();
                }
                q.push_back(data);
                Ok(Reply::Ack)
            }
            Command::ResetMotorPosition { port, relative } => {
                let p = port.index().ok_or(Status::OUT_OF_RANGE)?;
                let tacho = self.body.motor(p).tacho;
                if relative {
                    self.outputs[p].block_offset = tacho;
                } else {
                    self.outputs[p].rotation_offset = tacho;
                }
                Ok(Reply::Ack)
            }
            Command::GetBatteryLevel => Ok(Reply::BatteryLevel {
                millivolts: self.config.battery_mv,
            }),
            Command::KeepAlive => {
                self.last_keepalive_ms = self.now_ms;
                Ok(Reply::KeepAlive {
                    sleep_timeout_ms: self.config.sleep_timeout_ms.unwrap_or(0),
                })
            }
            Command::LsGetStatus { port } => {
                let p = input_index(port)?;
                self.ls_tick(p, true);
                match &self.inputs[p].ls {
                    LowSpeed::Idle => Ok(Reply::LsStatus { bytes_ready: 0 }),
                    LowSpeed::Pending { .. } => Err(Status::PENDING),
                    LowSpeed::Ready(d) => Ok(Reply::LsStatus {
                        bytes_ready: d.len() as u8,
                    }),
                    LowSpeed::BusError => Err(Status::BUS_ERROR),
                }
            }
            Command::LsWrite { port, tx, rx_len } => {
                let p = input_index(port)?;
                let now = self.now_ms;
                self.ls_tick(p, false);
                let physical = self.body.sensor(p);
                let input = &mut self.inputs[p];
                if !input.sensor_type.is_lowspeed()
                    || now < input.valid_from_ms
                    || matches!(input.ls, LowSpeed::Pending { .. })
                {
                    return Err(Status::CHANNEL_BUSY);
                }
                if tx.len() > 16 || rx_len > 16 {
                    return Err(Status::ILLEGAL_SIZE);
                }
                let Physical::Sonar { cm } = physical else {
                    input.ls = LowSpeed::BusError;
                    return Ok(Reply::Ack);
                };
                // The sonar answers at I2C address 0x02 only.
                if tx.first() != Some(&0x02) {
                    input.ls = LowSpeed::BusError;
                    return Ok(Reply::Ack);
                }
                let Some(&reg) = tx.get(1) else {
                    input.ls = LowSpeed::Idle;
                    return Ok(Reply::Ack);
                };
                for (i, &v) in tx[2..].iter().enumerate() {
                    match reg.wrapping_add(i as u8) {
                        0x40 => input.sonar_interval = v,
                        0x41 => input.sonar_command = v,
                        _ => {}
                    }
                }
                input.ls = if rx_len == 0 {
                    LowSpeed::Idle
                } else {
                    LowSpeed::Pending {
                        data: sonar_registers(
                            reg,
                            usize::from(rx_len),
                            cm,
                            input.sonar_interval,
                            input.sonar_command,
                        ),
                        polls_left: self.config.i2c_pending_polls,
                        since_ms: now,
                    }
                };
                Ok(Reply::Ack)
            }
            Command::LsRead { port } => {
                let p = input_index(port)?;
                self.ls_tick(p, false);
                let input = &mut self.inputs[p];
                match std::mem::replace(&mut input.ls, LowSpeed::Idle) {
                    LowSpeed::Ready(data) => Ok(Reply::LsRead { data }),
                    LowSpeed::Idle => Ok(Reply::LsRead { data: Vec::new() }),
                    pending @ LowSpeed::Pending { .. } => {
                        input.ls = pending;
                        Err(Status::PENDING)
                    }
                    LowSpeed::BusError => Err(Status::BUS_ERROR),
                }
            }
            Command::GetCurrentProgramName => match &self.config.program {
                Some(name) => Ok(Reply::ProgramName(name.clone())),
                None => Err(Status::NO_ACTIVE_PROGRAM),
            },
            Command::MessageRead {
                remote_inbox,
                local_inbox,
                remove,
            } => {
                if remote_inbox >= 20 {
                    return Err(Status::ILLEGAL_MAILBOX);
                }
                if self.config.program.is_none() {
                    return Err(Status::NO_ACTIVE_PROGRAM);
                }
                let q = &mut self.mailboxes[usize::from(remote_inbox)];
                let data = if remove {
                    q.pop_front()
                } else {
                    q.front().cloned()
                };
                match data {
                    Some(data) => Ok(Reply::Message { local_inbox, data }),
                    None => Err(Status::MAILBOX_EMPTY),
                }
            }
            Command::GetFirmwareVersion => Ok(Reply::FirmwareVersion(self.config.firmware)),
            Command::GetDeviceInfo => Ok(Reply::DeviceInfo(self.config.device.clone())),
        }
    }

    /// Move a pending I2C read on: one poll used, or enough firmware time.
    fn ls_tick(&mut self, p: usize, poll: bool) {
        let now = self.now_ms;
        let i2c_ms = self.config.i2c_ms;
        let ls = &mut self.inputs[p].ls;
        if let LowSpeed::Pending {
            data,
            polls_left,
            since_ms,
        } = ls
        {
            if *polls_left == 0 || now >= *since_ms + i2c_ms {
                *ls = LowSpeed::Ready(std::mem::take(data));
            } else if poll {
                *polls_left -= 1;
            }
        }
    }
}
