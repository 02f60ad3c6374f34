//! The PC side of the protocol: typed requests over a [`Transport`], with a
//! timeout on every reply, retries where repeating is harmless, and
//! reconnecting after a lost link.

use std::time::Duration;

use crate::error::{NxtError, Result};
use crate::protocol::{
    decode_reply, Command, DeviceInfo, FirmwareVersion, InputPort, InputValues, OutputPort,
    OutputSetting, OutputState, Reply, RunState, SensorMode, SensorType, Status,
};
use crate::transport::Transport;

/// How hard to try.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LinkPolicy {
    /// Wait this long for each reply.
    pub timeout: Duration,
    /// Send a repeatable request again this many times after a lost,
    /// late or garbled reply.
    pub retries: u32,
    /// Re-open a lost link this many times per request.
    pub reconnects: u32,
}

impl Default for LinkPolicy {
    fn default() -> Self {
        LinkPolicy {
            timeout: Duration::from_millis(1000),
            retries: 2,
            reconnects: 1,
        }
    }
}

/// The I2C address of the LEGO ultrasonic sensor.
pub const SONAR_ADDRESS: u8 = 0x02;
/// Its first measurement register (distance in cm).
pub const SONAR_DISTANCE: u8 = 0x42;
/// Its command register.
pub const SONAR_COMMAND: u8 = 0x41;
/// The continuous-measurement command.
pub const SONAR_CONTINUOUS: u8 = 0x02;

/// A brick, reached over a transport.
pub struct Brick<T> {
    transport: T,
    policy: LinkPolicy,
}

impl<T: Transport> Brick<T> {
    pub fn new(transport: T) -> Self {
        Brick::with_policy(transport, LinkPolicy::default())
    }

    pub fn with_policy(transport: T, policy: LinkPolicy) -> Self {
        Brick { transport, policy }
    }

    pub fn policy(&self) -> LinkPolicy {
        self.policy
    }

    pub fn transport(&self) -> &T {
        &self.transport
    }

    pub fn transport_mut(&mut self) -> &mut T {
        &mut self.transport
    }

    pub fn into_transport(self) -> T {
        self.transport
    }

    fn round_trip(&mut self, telegram: &[u8], command: &Command) -> Result<Reply> {
        self.transport.send(telegram)?;
        let reply = self.transport.recv(command.opcode(), self.policy.timeout)?;
        decode_reply(command, &reply)
    }

    /// Send a command, wait for its reply and decode it. A lost, late or
    /// garbled reply is retried (repeatable commands only); a lost link is
    /// re-opened. An error status is returned as it is.
    pub fn request(&mut self, command: &Command) -> Result<Reply> {
        let telegram = command.encode(true)?;
        let attempts = if command.is_repeatable() {
            1 + self.policy.retries
        } else {
            1
        };
        let mut reconnects = self.policy.reconnects;
        let mut attempt = 0;
        loop {
            if attempt > 0 {
                let _ = self.transport.discard_input();
            }
            attempt += 1;
            let err = match self.round_trip(&telegram, command) {
                Ok(r) => return Ok(r),
                Err(e) => e,
            };
            if err.is_link_lost() {
                if reconnects == 0 {
                    return Err(err);
                }
                reconnects -= 1;
                self.transport.reconnect()?;
                // A fresh link: this attempt does not count.
                attempt -= 1;
                continue;
            }
            if !err.is_transient() || attempt >= attempts {
                return Err(err);
            }
        }
    }

    /// Send a command with no reply wanted (type 0x80), re-opening a lost
    /// link once.
    pub fn send(&mut self, command: &Command) -> Result<()> {
        let telegram = command.encode(false)?;
        let mut reconnects = self.policy.reconnects;
        loop {
            match self.transport.send(&telegram) {
                Ok(()) => return Ok(()),
                Err(e) if e.is_link_lost() && reconnects > 0 => {
                    reconnects -= 1;
                    self.transport.reconnect()?;
                }
                Err(e) => return Err(e),
            }
        }
    }

    /// Send with or without asking for the acknowledgement.
    pub fn command(&mut self, command: &Command, confirm: bool) -> Result<()> {
        if confirm {
            self.request(command).map(|_| ())
        } else {
            self.send(command)
        }
    }

    fn unexpected(command: &Command, reply: Reply) -> NxtError {
        NxtError::Unexpected(format!(
            "reply {reply:?} to opcode 0x{:02X}",
            command.opcode()
        ))
    }

    pub fn firmware_version(&mut self) -> Result<FirmwareVersion> {
        let c = Command::GetFirmwareVersion;
        match self.request(&c)? {
            Reply::FirmwareVersion(v) => Ok(v),
            r => Err(Self::unexpected(&c, r)),
        }
    }

    pub fn device_info(&mut self) -> Result<DeviceInfo> {
        let c = Command::GetDeviceInfo;
        match self.request(&c)? {
            Reply::DeviceInfo(d) => Ok(d),
            r => Err(Self::unexpected(&c, r)),
        }
    }

    /// The battery voltage in millivolts.
    pub fn battery_mv(&mut self) -> Result<u16> {
        let c = Command::GetBatteryLevel;
        match self.request(&c)? {
            Reply::BatteryLevel { millivolts } => Ok(millivolts),
            r => Err(Self::unexpected(&c, r)),
        }
    }

    /// Reset the brick's sleep timer; returns the sleep timeout in ms.
    pub fn keep_alive(&mut self) -> Result<u32> {
        let c = Command::KeepAlive;
        match self.request(&c)? {
            Reply::KeepAlive { sleep_timeout_ms } => Ok(sleep_timeout_ms),
            r => Err(Self::unexpected(&c, r)),
        }
    }

    pub fn play_tone(&mut self, freq_hz: u16, duration_ms: u16) -> Result<()> {
        self.send(&Command::PlayTone {
            freq_hz,
            duration_ms,
        })
    }

    pub fn set_output_state(&mut self, setting: OutputSetting, confirm: bool) -> Result<()> {
        self.command(&Command::SetOutputState(setting), confirm)
    }

    pub fn get_output_state(&mut self, port: OutputPort) -> Result<OutputState> {
        let c = Command::GetOutputState { port };
        match self.request(&c)? {
            Reply::OutputState(s) => Ok(s),
            r => Err(Self::unexpected(&c, r)),
        }
    }

    pub fn reset_motor_position(&mut self, port: OutputPort, relative: bool) -> Result<()> {
        self.request(&Command::ResetMotorPosition { port, relative })
            .map(|_| ())
    }

    /// Every motor: power 0, brake. Sent without asking for a reply, so that
    /// it works even when replies are lost; re-opens a lost link once.
    pub fn stop_all_motors(&mut self) -> Result<()> {
        self.send(&Command::SetOutputState(OutputSetting::brake(
            OutputPort::ALL,
        )))
    }

    /// Ask the brick whether every motor is at power 0 (GETOUTPUTSTATE of A,
    /// B and C). One try each, no retry: over a lost link this fails after
    /// one timeout instead of several.
    pub fn confirm_motors_stopped(&mut self) -> Result<()> {
        let saved = self.policy;
        self.policy.retries = 0;
        self.policy.reconnects = 0;
        let r = (|| {
            for p in 0..3u8 {
                let port = OutputPort(p);
                let s = self.get_output_state(port)?;
                if s.setting.power != 0 && s.setting.run_state != RunState::IDLE {
                    return Err(NxtError::StillRunning {
                        port: char::from(b'A' + p),
                        power: s.setting.power,
                    });
                }
            }
            Ok(())
        })();
        self.policy = saved;
        r
    }

    pub fn set_input_mode(
        &mut self,
        port: InputPort,
        sensor_type: SensorType,
        mode: SensorMode,
    ) -> Result<()> {
        self.request(&Command::SetInputMode {
            port,
            sensor_type,
            mode,
        })
        .map(|_| ())
    }

    pub fn get_input_values(&mut self, port: InputPort) -> Result<InputValues> {
        let c = Command::GetInputValues { port };
        match self.request(&c)? {
            Reply::InputValues(v) => Ok(v),
            r => Err(Self::unexpected(&c, r)),
        }
    }

    /// Read a port until the firmware says its value is valid: `tries`
    /// reads, `interval` apart (link time).
    pub fn get_valid_input(
        &mut self,
        port: InputPort,
        tries: u32,
        interval: Duration,
    ) -> Result<InputValues> {
        for i in 0..tries.max(1) {
            if i > 0 {
                self.transport.sleep(interval);
            }
            let v = self.get_input_values(port)?;
            if v.valid {
                return Ok(v);
            }
        }
        Err(NxtError::SensorNotReady {
            port: port.number(),
        })
    }

    /// Write `tx` on the port's I2C bus, then read `rx_len` bytes: LSWRITE,
    /// LSGETSTATUS until the bytes are ready, LSREAD.
    pub fn i2c_query(&mut self, port: InputPort, tx: &[u8], rx_len: u8) -> Result<Vec<u8>> {
        let write = Command::LsWrite {
            port,
            tx: tx.to_vec(),
            rx_len,
        };
        let mut busy_tries = 3;
        loop {
            match self.request(&write) {
                Ok(_) => break,
                // Channel busy right after setup or with a transaction under
                // way: wait a little and try again.
                Err(e) if e.status() == Some(Status::CHANNEL_BUSY) && busy_tries > 0 => {
                    busy_tries -= 1;
                    self.transport.sleep(Duration::from_millis(20));
                }
                Err(e) => return Err(e),
            }
        }
        if rx_len == 0 {
            return Ok(Vec::new());
        }
        let status = Command::LsGetStatus { port };
        let mut ready = false;
        for _ in 0..30 {
            match self.request(&status) {
                Ok(Reply::LsStatus { bytes_ready }) if bytes_ready >= rx_len => {
                    ready = true;
                    break;
                }
                Ok(_) => {}
                Err(e) if e.status() == Some(Status::PENDING) => {}
                Err(e) => {
                    // Clear the brick's buffer before giving up.
                    let _ = self.request(&Command::LsRead { port });
                    return Err(match e.status() {
                        Some(s) => NxtError::I2c {
                            port: port.number(),
                            what: format!("status 0x{:02X}: {s}", s.code()),
                        },
                        None => e,
                    });
                }
            }
            self.transport.sleep(Duration::from_millis(2));
        }
        let read = Command::LsRead { port };
        let data = match self.request(&read) {
            Ok(Reply::LsRead { data }) => data,
            Ok(r) => return Err(Self::unexpected(&read, r)),
            Err(e) if !ready && e.status() == Some(Status::PENDING) => {
                return Err(NxtError::I2c {
                    port: port.number(),
                    what: "no data after 30 status polls".into(),
                })
            }
            Err(e) => return Err(e),
        };
        if data.len() < usize::from(rx_len) {
            return Err(NxtError::I2c {
                port: port.number(),
                what: format!("read {} bytes, expected {rx_len}", data.len()),
            });
        }
        Ok(data[data.len() - usize::from(rx_len)..].to_vec())
    }

    /// Put the ultrasonic sensor in continuous measurement.
    pub fn sonar_continuous(&mut self, port: InputPort) -> Result<()> {
        self.i2c_query(port, &[SONAR_ADDRESS, SONAR_COMMAND, SONAR_CONTINUOUS], 0)
            .map(|_| ())
    }

    /// The ultrasonic sensor's distance in cm (255: no echo). The port must
    /// be set to LOWSPEED_9V.
    pub fn sonar_cm(&mut self, port: InputPort) -> Result<u8> {
        let d = self.i2c_query(port, &[SONAR_ADDRESS, SONAR_DISTANCE], 1)?;
        Ok(d[0])
    }

    /// The name of the program running on the brick.
    pub fn current_program(&mut self) -> Result<String> {
        let c = Command::GetCurrentProgramName;
        match self.request(&c)? {
            Reply::ProgramName(n) => Ok(n),
            r => Err(Self::unexpected(&c, r)),
        }
    }
}
