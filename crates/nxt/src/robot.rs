//! [`NxtRobot`]: the maze world's robot interface ([`robot::Robot`]) over
//! the direct-command protocol.
//!
//! * Drive motors on B (left) and C (right), touch sensors on 1 (left) and
//!   2 (right), colour sensor on 3, ultrasonic on 4; all configurable with
//!   [`PortMap`].
//! * Forward/backward run both motors speed-regulated until told otherwise,
//!   but never on an open-ended command: the brick's own safety is a tacho
//!   limit on every drive command, so that with the link gone the motors
//!   stop by themselves within `drive_limit_deg` of wheel rotation.
//! * The firmware keeps a *target* on each motor's tacho count: a limit moves
//!   the target by that many degrees in the direction of the power (adding
//!   to what a limited run still has left — also after a brake, which leaves
//!   the target where it is), and the motor stops at the target
//!   ([`crate::emulator::TachoTarget`] is the emulator's copy). The robot
//!   keeps its own copy of both drive motors' targets and sends each limit
//!   as "from the target to where this motion should end": a drive's target
//!   is `drive_limit_deg` ahead of the count, a turn's is the turn's travel
//!   from the count, whatever a braked drive left. While driving, every
//!   `drive_check_ms` the motors are read and the target is brought back to
//!   `drive_limit_deg` ahead (a motor the firmware already stopped at its
//!   target is restarted the same way). The copy starts, at `connect`, from
//!   the assumption that the target is the count (true after power-on and
//!   after any run without a limit).
//! * Odometry: the distance driven straight, from the two drive motors'
//!   rotation counters, read at every command and drive check
//!   ([`NxtRobot::odometer_cm`]).
//! * Turns run them in opposite directions for a travel computed from
//!   [`DriveGeometry`], and end when both motors report their target reached
//!   (run state IDLE, or the tacho count past the travel); a turn still
//!   under way after `turn_timeout_ms` is stopped and reported.
//! * The colour sensor is read at most every 50 ms of model time (the
//!   paper's vision module polls every 50 ms); in between the last reading
//!   is returned. Motor state during a turn is polled at most every
//!   `motor_poll_ms`.
//! * Safety: any failed call sends the stop at once (re-opening a lost link
//!   once); [`Robot::emergency_stop`] stops and confirms; dropping the robot
//!   stops all motors; a KEEPALIVE is sent whenever `keepalive_ms` of model
//!   time have passed, so the brick does not switch itself off during long
//!   runs. [`NxtRobot::stop_handle`] gives a handle that another thread (a
//!   signal handler) can use to stop the motors at any time.

use std::sync::{Arc, Mutex, MutexGuard};
use std::time::Duration;

use robot::{Color, Millis, MotionCommand, MotionState, Robot, RobotError, Touch};

use crate::client::{Brick, LinkPolicy};
use crate::error::{NxtError, Result};
use crate::protocol::{
    FirmwareVersion, InputPort, OutputPort, OutputSetting, OutputState, RunState, SensorMode,
    SensorType,
};
use crate::safety::{stop_and_confirm, StopHandle};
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
    /// How far ahead of the count a drive's tacho target is kept, in motor
    /// degrees: how far the robot can go on if the link is lost (180° is half
    /// a turn of the wheel: 8.8 cm with the 5.6 cm wheel). Kept below a
    /// quarter turn's wheel travel, so that what a braked drive leaves can
    /// always be taken off the next turn's limit.
    pub drive_limit_deg: u32,
    /// While driving, read the motors (odometry, topping up the limit) when
    /// this much model time has passed since the last reading.
    pub drive_check_ms: Millis,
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
            drive_limit_deg: 180,
            drive_check_ms: 200,
            turn_timeout_ms: 10_000,
            confirm_motor_commands: false,
            link: LinkPolicy::default(),
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Drive {
    Idle,
    Driving {
        power: i8,
        last_check: Millis,
    },
    Turning {
        /// Tacho counts at the start.
        start_left: i32,
        start_right: i32,
        /// Degrees each wheel is to turn.
        travel: u32,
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
    /// The last rotation counts read, for odometry.
    last_counts: Option<(i32, i32)>,
    odometer_deg: f64,
    /// Our copy of the firmware's tacho targets of the left and right drive
    /// motors (tacho-count degrees).
    targets: (i64, i64),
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
        // Our copy of the targets starts at the counts (see the module docs).
        let targets = (
            i64::from(brick.get_output_state(p.left_motor)?.tacho_count),
            i64::from(brick.get_output_state(p.right_motor)?.tacho_count),
        );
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
            last_counts: None,
            odometer_deg: 0.0,
            targets,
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

    /// Run `f` on the brick; on any failure send the stop at once (the
    /// robot must not drive on blind) and report the failure, saying if
    /// even the stop could not be sent. Confirming the stop is
    /// [`Robot::emergency_stop`]'s job.
    fn guarded<R>(&mut self, f: impl FnOnce(&mut Brick<T>) -> Result<R>) -> Result<R, RobotError> {
        let mut brick = lock(&self.brick);
        match f(&mut brick) {
            Ok(r) => Ok(r),
            Err(e) => {
                self.drive = Drive::Idle;
                let mut err = link_err(e);
                if let Err(s) = brick.stop_all_motors() {
                    let msg = format!("{err}; the stop could not be sent: {s}");
                    err = match err {
                        RobotError::Device(_) => RobotError::Device(msg),
                        RobotError::Link(_) => RobotError::Link(msg),
                    };
                }
                Err(err)
            }
        }
    }

    /// Distance driven straight so far (forward and back), from the
    /// drive motors' rotation counters as last read.
    pub fn odometer_cm(&self) -> f64 {
        self.odometer_deg * std::f64::consts::PI * self.config.geometry.wheel_diameter_cm / 360.0
    }

    /// Read the drive motors now and return the distance driven straight.
    pub fn read_odometer_cm(&mut self) -> Result<f64, RobotError> {
        self.read_drive_motors()?;
        Ok(self.odometer_cm())
    }

    /// Both drive motors' states; the counts go into the odometry (only
    /// motion with both wheels the same way counts: turns on the spot
    /// drive no distance).
    fn read_drive_motors(&mut self) -> Result<(OutputState, OutputState), RobotError> {
        let p = self.config.ports;
        let (l, r) = self.guarded(|b| {
            Ok((
                b.get_output_state(p.left_motor)?,
                b.get_output_state(p.right_motor)?,
            ))
        })?;
        let now = (l.rotation_count, r.rotation_count);
        if let Some((pl, pr)) = self.last_counts.replace(now) {
            let (dl, dr) = (now.0.wrapping_sub(pl), now.1.wrapping_sub(pr));
            if dl.signum() == dr.signum() {
                self.odometer_deg += ((f64::from(dl) + f64::from(dr)) / 2.0).abs();
            }
        }
        Ok((l, r))
    }

    /// Before a new motion: brake a motion under way (the firmware keeps its
    /// target; the next limits are worked out from our copy), then read the
    /// motors (odometry, the new motion's starting counts).
    fn begin_motion(&mut self) -> Result<(OutputState, OutputState), RobotError> {
        if self.drive != Drive::Idle {
            self.brake_both()?;
            self.drive = Drive::Idle;
        }
        self.read_drive_motors()
    }

    /// The drive's largest allowed target distance (see
    /// [`NxtConfig::drive_limit_deg`]).
    fn drive_limit(&self) -> u32 {
        let quarter = self.config.geometry.turn_limit(90.0);
        self.config
            .drive_limit_deg
            .clamp(1, quarter.saturating_sub(1).max(1))
    }

    /// The setting that moves a drive motor's target to `travel` degrees
    /// from `count` in the direction of `power`, and our copy with it. A
    /// limit cannot shorten a run: if the target is that far already, the
    /// setting (the motor needs its power) carries the least limit, 1°, or,
    /// unless `start`, there is none.
    fn aim(
        &mut self,
        left: bool,
        count: i32,
        power: i8,
        travel: u32,
        start: bool,
    ) -> Option<OutputSetting> {
        let p = self.config.ports;
        let (port, target) = if left {
            (p.left_motor, &mut self.targets.0)
        } else {
            (p.right_motor, &mut self.targets.1)
        };
        let dir = i64::from(power.signum());
        let want = i64::from(count) + dir * i64::from(travel);
        let limit = match u32::try_from(dir * (want - *target)) {
            Ok(l) if l > 0 => l,
            _ if start => 1,
            _ => return None,
        };
        *target += dir * i64::from(limit);
        Some(OutputSetting::run(port, power, limit))
    }

    fn send_settings(&mut self, settings: Vec<OutputSetting>) -> Result<(), RobotError> {
        let confirm = self.config.confirm_motor_commands;
        self.guarded(|b| {
            for s in settings {
                b.set_output_state(s, confirm)?;
            }
            Ok(())
        })
    }

    fn drive(&mut self, power: i8) -> Result<(), RobotError> {
        let (l, r) = self.begin_motion()?;
        let limit = self.drive_limit();
        let settings = [
            self.aim(true, l.tacho_count, power, limit, true),
            self.aim(false, r.tacho_count, power, limit, true),
        ];
        self.send_settings(settings.into_iter().flatten().collect())?;
        self.drive = Drive::Driving {
            power,
            last_check: self.now,
        };
        Ok(())
    }

    /// While driving: read the motors and bring each target back to the
    /// drive limit ahead of the count (restarting a motor the firmware
    /// stopped at its target).
    fn check_drive(&mut self) -> Result<(), RobotError> {
        let Drive::Driving { power, last_check } = self.drive else {
            return Ok(());
        };
        if self.now < last_check + self.config.drive_check_ms {
            return Ok(());
        }
        let (l, r) = self.read_drive_motors()?;
        let limit = self.drive_limit();
        let settings: Vec<_> = [
            self.aim(true, l.tacho_count, power, limit, false),
            self.aim(false, r.tacho_count, power, limit, false),
        ]
        .into_iter()
        .flatten()
        .collect();
        self.send_settings(settings)?;
        self.drive = Drive::Driving {
            power,
            last_check: self.now,
        };
        Ok(())
    }

    fn set_motors(&mut self, left: OutputSetting, right: OutputSetting) -> Result<(), RobotError> {
        let confirm = self.config.confirm_motor_commands;
        self.guarded(|b| {
            b.set_output_state(left, confirm)?;
            b.set_output_state(right, confirm)
        })
    }

    fn turn(&mut self, robot_deg: f64, left_forward: bool) -> Result<(), RobotError> {
        let (l, r) = self.begin_motion()?;
        let travel = self.config.geometry.turn_limit(robot_deg);
        let power = self.config.turn_power.clamp(1, 100);
        let (lp, rp) = if left_forward {
            (power, -power)
        } else {
            (-power, power)
        };
        let settings = [
            self.aim(true, l.tacho_count, lp, travel, true),
            self.aim(false, r.tacho_count, rp, travel, true),
        ];
        self.send_settings(settings.into_iter().flatten().collect())?;
        self.drive = Drive::Turning {
            start_left: l.tacho_count,
            start_right: r.tacho_count,
            travel,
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
        let power = self.config.drive_power.clamp(1, 100);
        match motion {
            MotionCommand::Forward => self.drive(power)?,
            MotionCommand::Backward => self.drive(-power)?,
            MotionCommand::Stop => {
                self.brake_both()?;
                self.drive = Drive::Idle;
                // After the brake, not before: stopping comes first.
                self.read_drive_motors()?;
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
            Drive::Driving { .. } => Ok(MotionState::Driving),
            Drive::Turning {
                start_left,
                start_right,
                travel,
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
                let (l, r) = self.read_drive_motors()?;
                // The firmware ends a tacho-limited run with run state IDLE;
                // the counter is a second witness.
                let done = |s: &OutputState, start: i32| {
                    s.setting.run_state == RunState::IDLE
                        || s.tacho_count.wrapping_sub(start).unsigned_abs() >= travel
                };
                if done(&l, start_left) && done(&r, start_right) {
                    self.brake_both()?;
                    self.drive = Drive::Idle;
                    Ok(MotionState::Idle)
                } else if self.now >= since + self.config.turn_timeout_ms {
                    let stop = match self.with_brick(|b| stop_and_confirm(b)) {
                        Ok(()) => "the motors were stopped (the brick confirmed it)".to_string(),
                        Err(e) => e.to_string(),
                    };
                    self.drive = Drive::Idle;
                    Err(RobotError::Device(format!(
                        "turn not finished after {} ms (motors at {} and {} of {travel}°); {stop}",
                        self.config.turn_timeout_ms,
                        l.tacho_count.wrapping_sub(start_left),
                        r.tacho_count.wrapping_sub(start_right),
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
        self.check_drive()
    }

    fn now(&self) -> Millis {
        self.now
    }

    /// Send the stop and ask the brick to confirm it: `Ok` only when the
    /// brick reported every motor at power 0.
    fn emergency_stop(&mut self) -> Result<(), RobotError> {
        self.drive = Drive::Idle;
        stop_and_confirm(&mut *lock(&self.brick)).map_err(link_err)
    }
}

impl<T: Transport + 'static> Drop for NxtRobot<T> {
    /// The last chance to stop the motors; whoever needs the outcome calls
    /// [`Robot::emergency_stop`] first.
    fn drop(&mut self) {
        if let Err(e) = lock(&self.brick).stop_all_motors() {
            eprintln!("warning: stopping the motors: {e}");
        }
    }
}
