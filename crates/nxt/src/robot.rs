//! [`NxtRobot`]: the maze world's robot interface ([`robot::Robot`]) over
//! the direct-command protocol.
//!
//! * Drive motors on B (left) and C (right), touch sensors on 1 (left) and
//!   2 (right), colour sensor on 3, ultrasonic on 4; all configurable with
//!   [`PortMap`].
//! * Forward/backward run both motors speed-regulated until told otherwise;
//!   turns run them in opposite directions for a tacho limit computed from
//!   [`DriveGeometry`], and end when both motors report the limit reached
//!   (run state IDLE, or the rotation counter past the limit); a turn still
//!   under way after `turn_timeout_ms` is stopped and reported.
//! * The colour sensor is read at most every 50 ms of model time (the
//!   paper's vision module polls every 50 ms); in between the last reading
//!   is returned. Motor state during a turn is polled at most every
//!   `motor_poll_ms`.
//! * Safety: any failed call stops the motors (best effort, re-opening a
//!   lost link once); dropping the robot stops all motors; a KEEPALIVE is sent
//!   whenever `keepalive_ms` of model time have passed, so the brick does not
//!   switch itself off during long runs. [`NxtRobot::stop_handle`] gives a
//!   handle that another thread (a Ctrl-C handler) can use to stop the
//!   motors at any time.

use std::sync::{Arc, Mutex, MutexGuard};
use std::time::Duration;

use robot::{Color, Millis, MotionCommand, MotionState, Robot, RobotError, Touch};

use crate::client::{Brick, LinkPolicy};
use crate::error::{NxtError, Result};
use crate::protocol::{
    FirmwareVersion, InputPort, OutputPort, OutputSetting, RunState, SensorMode, SensorType,
};
use crate::safety::StopHandle;
use crate::transport::Transport;

/// Which port each part of the robot is plugged into.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PortMap {
    pub left_motor: OutputPort,
    pub right_motor: OutputPort,
    pub left_touch: InputPort,
    pub right_touch: InputPort,
    pub color: InputPort,
    pub ultrasonic: InputPort,
}

impl Default for PortMap {
    fn default() -> Self {
        PortMap {
            left_motor: OutputPort::B,
            right_motor: OutputPort::C,
            left_touch: InputPort::S1,
            right_touch: InputPort::S2,
            color: InputPort::S3,
            ultrasonic: InputPort::S4,
        }
    }
}

/// The drive's geometry, to turn by tacho count.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DriveGeometry {
    /// Wheel diameter (the NXT 2.0 set's wheel: 5.6 cm).
    pub wheel_diameter_cm: f64,
    /// Distance between the two wheels' contact points (12 cm, the maze
    /// simulator's body).
    pub track_cm: f64,
}

impl Default for DriveGeometry {
    fn default() -> Self {
        DriveGeometry {
            wheel_diameter_cm: 5.6,
            track_cm: 12.0,
        }
    }
}

impl DriveGeometry {
    /// Motor degrees each wheel turns (in opposite directions) for the robot
    /// to turn on the spot by `robot_deg`.
    pub fn wheel_degrees_for_turn(&self, robot_deg: f64) -> f64 {
        robot_deg * self.track_cm / self.wheel_diameter_cm
    }

    /// Motor degrees for driving `cm` straight.
    pub fn wheel_degrees_for_distance(&self, cm: f64) -> f64 {
        cm / (std::f64::consts::PI * self.wheel_diameter_cm) * 360.0
    }

    /// The tacho limit of a turn command.
    pub fn turn_limit(&self, robot_deg: f64) -> u32 {
        self.wheel_degrees_for_turn(robot_deg).round().max(1.0) as u32
    }
}

/// Everything [`NxtRobot`] can be told.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NxtConfig {
    pub ports: PortMap,
    pub geometry: DriveGeometry,
    /// Motor power driving straight (1–100).
    pub drive_power: i8,
    /// Motor power turning (1–100).
    pub turn_power: i8,
    /// Minimum model time between two colour readings (the paper: 50 ms).
    pub color_poll_ms: Millis,
    /// Minimum model time between two motor polls during a turn.
    pub motor_poll_ms: Millis,
    /// Send KEEPALIVE when this much model time has passed since the last.
    pub keepalive_ms: Millis,
    /// A turn not finished after this much model time (a blocked wheel)
    /// is stopped and reported as an error.
    pub turn_timeout_ms: Millis,
    /// Ask the brick to acknowledge motor commands (slower over Bluetooth,
    /// but a refused command is seen at once).
    pub confirm_motor_commands: bool,
    pub link: LinkPolicy,
}

impl Default for NxtConfig {
    fn default() -> Self {
        NxtConfig {
            ports: PortMap::default(),
            geometry: DriveGeometry::default(),
            drive_power: 50,
            turn_power: 30,
            color_poll_ms: 50,
            motor_poll_ms: 50,
            keepalive_ms: 60_000,
            turn_timeout_ms: 10_000,
            confirm_motor_commands: false,
            link: LinkPolicy::default(),
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Drive {
    Idle,
    Driving,
    Turning {
        start_left: i32,
        start_right: i32,
        limit: u32,
        since: Millis,
    },
}

/// The paper's robot on a real (or emulated) NXT brick.
pub struct NxtRobot<T: Transport + 'static> {
    brick: Arc<Mutex<Brick<T>>>,
    config: NxtConfig,
    firmware: FirmwareVersion,
    now: Millis,
    drive: Drive,
    last_motor_poll: Option<Millis>,
    color_cache: Option<(Millis, Color)>,
    last_keepalive: Millis,
    keepalive_every: Millis,
}

fn link_err(e: NxtError) -> RobotError {
    match e {
        NxtError::Status { .. } | NxtError::SensorNotReady { .. } | NxtError::I2c { .. } => {
            RobotError::Device(e.to_string())
        }
        e => RobotError::Link(e.to_string()),
    }
}

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|p| p.into_inner())
}

impl<T: Transport + 'static> NxtRobot<T> {
    /// Take over a brick: check the link (firmware version), stop every
    /// motor, configure the four sensors and wait until they are valid,
    /// start the ultrasonic sensor's continuous measurement, and reset the
    /// sleep timer.
    pub fn connect(transport: T, config: NxtConfig) -> Result<NxtRobot<T>> {
        let mut brick = Brick::with_policy(transport, config.link);
        let firmware = brick.firmware_version()?;
        brick.stop_all_motors()?;
        let p = config.ports;
        for port in [p.left_touch, p.right_touch] {
            brick.set_input_mode(port, SensorType::SWITCH, SensorMode::BOOLEAN)?;
        }
        brick.set_input_mode(p.color, SensorType::COLOR_FULL, SensorMode::RAW)?;
        brick.set_input_mode(p.ultrasonic, SensorType::LOWSPEED_9V, SensorMode::RAW)?;
        let interval = Duration::from_millis(50);
        for port in [p.left_touch, p.right_touch, p.color, p.ultrasonic] {
            brick.get_valid_input(port, 20, interval)?;
        }
        brick.sonar_continuous(p.ultrasonic)?;
        let timeout = brick.keep_alive()?;
        let keepalive_every = if timeout == 0 {
            config.keepalive_ms
        } else {
            config.keepalive_ms.min(u64::from(timeout) / 2).max(1)
        };
        Ok(NxtRobot {
            brick: Arc::new(Mutex::new(brick)),
            config,
            firmware,
            now: 0,
            drive: Drive::Idle,
            last_motor_poll: None,
            color_cache: None,
            last_keepalive: 0,
            keepalive_every,
        })
    }

    pub fn config(&self) -> &NxtConfig {
        &self.config
    }

    /// The firmware version read when connecting.
    pub fn firmware(&self) -> FirmwareVersion {
        self.firmware
    }

    /// A handle that stops every motor from any thread.
    pub fn stop_handle(&self) -> StopHandle {
        StopHandle::new(self.brick.clone())
    }

    /// Direct access to the brick (locks it).
    pub fn with_brick<R>(&self, f: impl FnOnce(&mut Brick<T>) -> R) -> R {
        f(&mut lock(&self.brick))
    }

    /// Run `f` on the brick; on any failure stop the motors (best effort)
    /// and report the failure.
    fn guarded<R>(&mut self, f: impl FnOnce(&mut Brick<T>) -> Result<R>) -> Result<R, RobotError> {
        let mut brick = lock(&self.brick);
        match f(&mut brick) {
            Ok(r) => Ok(r),
            Err(e) => {
                // Whatever failed, the robot must not drive on blind.
                let _ = brick.stop_all_motors();
                self.drive = Drive::Idle;
                Err(link_err(e))
            }
        }
    }

    fn set_motors(&mut self, left: OutputSetting, right: OutputSetting) -> Result<(), RobotError> {
        let confirm = self.config.confirm_motor_commands;
        self.guarded(|b| {
            b.set_output_state(left, confirm)?;
            b.set_output_state(right, confirm)
        })
    }

    fn turn(&mut self, robot_deg: f64, left_forward: bool) -> Result<(), RobotError> {
        let p = self.config.ports;
        // Progress is measured on the rotation counter, which only an
        // absolute RESETMOTORPOSITION clears.
        let (l, r) = self.guarded(|b| {
            Ok((
                b.get_output_state(p.left_motor)?.rotation_count,
                b.get_output_state(p.right_motor)?.rotation_count,
            ))
        })?;
        let limit = self.config.geometry.turn_limit(robot_deg);
        let power = self.config.turn_power.clamp(1, 100);
        let (lp, rp) = if left_forward {
            (power, -power)
        } else {
            (-power, power)
        };
        self.set_motors(
            OutputSetting::run(p.left_motor, lp, limit),
            OutputSetting::run(p.right_motor, rp, limit),
        )?;
        self.drive = Drive::Turning {
            start_left: l,
            start_right: r,
            limit,
            since: self.now,
        };
        self.last_motor_poll = Some(self.now);
        Ok(())
    }

    fn brake_both(&mut self) -> Result<(), RobotError> {
        let p = self.config.ports;
        self.set_motors(
            OutputSetting::brake(p.left_motor),
            OutputSetting::brake(p.right_motor),
        )
    }
}

impl<T: Transport + 'static> Robot for NxtRobot<T> {
    fn command(&mut self, motion: MotionCommand) -> Result<(), RobotError> {
        let p = self.config.ports;
        let power = self.config.drive_power.clamp(1, 100);
        match motion {
            MotionCommand::Forward | MotionCommand::Backward => {
                let power = if motion == MotionCommand::Forward {
                    power
                } else {
                    -power
                };
                self.set_motors(
                    OutputSetting::run(p.left_motor, power, 0),
                    OutputSetting::run(p.right_motor, power, 0),
                )?;
                self.drive = Drive::Driving;
            }
            MotionCommand::Stop => {
                self.brake_both()?;
                self.drive = Drive::Idle;
            }
            MotionCommand::TurnLeft => self.turn(90.0, false)?,
            MotionCommand::TurnRight => self.turn(90.0, true)?,
            MotionCommand::TurnAround => self.turn(180.0, true)?,
        }
        Ok(())
    }

    fn motion(&mut self) -> Result<MotionState, RobotError> {
        match self.drive {
            Drive::Idle => Ok(MotionState::Idle),
            Drive::Driving => Ok(MotionState::Driving),
            Drive::Turning {
                start_left,
                start_right,
                limit,
                since,
            } => {
                let due = match self.last_motor_poll {
                    Some(t) => self.now >= t + self.config.motor_poll_ms,
                    None => true,
                };
                if !due {
                    return Ok(MotionState::Turning { until: None });
                }
                self.last_motor_poll = Some(self.now);
                let p = self.config.ports;
                let (l, r) = self.guarded(|b| {
                    Ok((
                        b.get_output_state(p.left_motor)?,
                        b.get_output_state(p.right_motor)?,
                    ))
                })?;
                // The firmware ends a tacho-limited run with run state IDLE;
                // the counter is a second witness.
                let done = |s: &crate::protocol::OutputState, start: i32| {
                    s.setting.run_state == RunState::IDLE
                        || s.rotation_count.wrapping_sub(start).unsigned_abs() >= limit
                };
                if done(&l, start_left) && done(&r, start_right) {
                    self.brake_both()?;
                    self.drive = Drive::Idle;
                    Ok(MotionState::Idle)
                } else if self.now >= since + self.config.turn_timeout_ms {
                    let _ = self.with_brick(|b| b.stop_all_motors());
                    self.drive = Drive::Idle;
                    Err(RobotError::Device(format!(
                        "turn not finished after {} ms (motors at {} and {} of {limit}°): stopped",
                        self.config.turn_timeout_ms,
                        l.rotation_count.wrapping_sub(start_left),
                        r.rotation_count.wrapping_sub(start_right),
                    )))
                } else {
                    Ok(MotionState::Turning { until: None })
                }
            }
        }
    }

    fn touch(&mut self) -> Result<Touch, RobotError> {
        let p = self.config.ports;
        let tries = 10;
        let interval = Duration::from_millis(20);
        self.guarded(|b| {
            let left = b.get_valid_input(p.left_touch, tries, interval)?;
            let right = b.get_valid_input(p.right_touch, tries, interval)?;
            Ok(Touch {
                left: left.scaled != 0,
                right: right.scaled != 0,
            })
        })
    }

    fn color(&mut self) -> Result<Color, RobotError> {
        if let Some((t, c)) = self.color_cache {
            if self.now < t + self.config.color_poll_ms {
                return Ok(c);
            }
        }
        let port = self.config.ports.color;
        let v = self.guarded(|b| b.get_valid_input(port, 10, Duration::from_millis(50)))?;
        let c = u8::try_from(v.scaled)
            .ok()
            .and_then(Color::from_number)
            .ok_or_else(|| {
                RobotError::Device(format!(
                    "colour sensor on port {port} reads {} (not a colour number 1–6)",
                    v.scaled
                ))
            })?;
        self.color_cache = Some((self.now, c));
        Ok(c)
    }

    fn distance_cm(&mut self) -> Result<u8, RobotError> {
        let port = self.config.ports.ultrasonic;
        self.guarded(|b| b.sonar_cm(port))
    }

    fn advance_to(&mut self, now: Millis) -> Result<(), RobotError> {
        if now > self.now {
            self.now = now;
        }
        let t = self.now;
        let due = t >= self.last_keepalive + self.keepalive_every;
        self.guarded(|b| {
            b.transport_mut().model_time(t);
            if due {
                b.keep_alive()?;
            }
            Ok(())
        })?;
        if due {
            self.last_keepalive = t;
        }
        Ok(())
    }

    fn now(&self) -> Millis {
        self.now
    }

    fn emergency_stop(&mut self) -> Result<(), RobotError> {
        self.drive = Drive::Idle;
        lock(&self.brick).stop_all_motors().map_err(link_err)
    }
}

impl<T: Transport + 'static> Drop for NxtRobot<T> {
    fn drop(&mut self) {
        let _ = lock(&self.brick).stop_all_motors();
    }
}
