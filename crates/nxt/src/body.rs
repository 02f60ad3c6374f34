//! [`RobotBody`]: an [`EmulatedBody`] that carries a simulated robot (any
//! [`robot::Robot`] with its own continuous motion, such as the maze
//! crate's simulated robot), so that the emulated brick's motors move it and
//! its sensors read its world.
//!
//! Motor commands are mapped to the robot's motions by the sign of the two
//! drive motors' power: both forward → `Forward`, both backward →
//! `Backward`, opposite → a turn on the spot (left motor backward: left),
//! both stopped → `Stop`; the turn's tacho limit picks a quarter turn or
//! `TurnAround` (limits worth 135° or more). Power magnitudes are ignored:
//! the simulated robot has its own speeds. The two motor telegrams of one
//! command arrive one after the other at the same time, so the mapping is
//! applied lazily, the next time the body is read or time moves on.
//!
//! Each motor keeps the firmware's tacho target ([`TachoTarget`]). Driving
//! straight, the simulated robot stops when either drive motor reaches its
//! target; a turn's size (quarter or half) is read from how far the targets
//! are from the counts, and the turn ends when the simulated turn is
//! complete.
//!
//! Tacho counts are worked out from the simulated pose (wheel geometry of
//! [`DriveGeometry`]). When the simulated robot stops by itself (a turn is
//! complete), the motors report that they have stopped, as the firmware
//! does at a tacho limit.

use robot::{Millis, MotionCommand, MotionState, Pose, Robot};

use crate::emulator::{EmulatedBody, MotorDrive, MotorReport, Physical, TachoTarget};
use crate::robot::{DriveGeometry, PortMap};

/// The longest step the carried robot moves while a tacho limit is pending.
const LIMIT_STEP_MS: Millis = 5;

/// A simulated robot inside an emulated brick.
pub struct RobotBody<R> {
    robot: R,
    ports: PortMap,
    geometry: DriveGeometry,
    drives: [MotorDrive; 3],
    running: [bool; 3],
    tacho: [f64; 3],
    /// Each motor's tacho target, as the firmware keeps it.
    targets: [TachoTarget; 3],
    /// The motion last given to the carried robot.
    motion: MotionCommand,
    dirty: bool,
    last_pose: Option<Pose>,
    last_error: Option<String>,
    commands: Vec<(Millis, MotionCommand)>,
}

impl<R: Robot + Send> RobotBody<R> {
    pub fn new(robot: R, ports: PortMap, geometry: DriveGeometry) -> Self {
        let last_pose = robot.pose();
        RobotBody {
            robot,
            ports,
            geometry,
            drives: [MotorDrive::OFF; 3],
            running: [false; 3],
            tacho: [0.0; 3],
            targets: [TachoTarget::default(); 3],
            motion: MotionCommand::Stop,
            dirty: false,
            last_pose,
            last_error: None,
            commands: Vec::new(),
        }
    }

    /// The carried robot.
    pub fn robot(&self) -> &R {
        &self.robot
    }

    pub fn robot_mut(&mut self) -> &mut R {
        &mut self.robot
    }

    /// The motions given to the carried robot so far, with their times.
    pub fn commands(&self) -> &[(Millis, MotionCommand)] {
        &self.commands
    }

    /// The last error the carried robot reported, if any.
    pub fn last_error(&self) -> Option<&str> {
        self.last_error.as_deref()
    }

    fn note<T>(&mut self, r: robot::Result<T>) -> Option<T> {
        match r {
            Ok(v) => Some(v),
            Err(e) => {
                self.last_error = Some(e.to_string());
                None
            }
        }
    }

    fn drive_indices(&self) -> Option<(usize, usize)> {
        Some((
            self.ports.left_motor.index()?,
            self.ports.right_motor.index()?,
        ))
    }

    /// Give the carried robot the motion the two drive motors now describe.
    fn commit(&mut self) {
        if !self.dirty {
            return;
        }
        self.dirty = false;
        let Some((li, ri)) = self.drive_indices() else {
            return;
        };
        let (l, r) = (self.drives[li], self.drives[ri]);
        // How far each wheel is to turn: from its count to its target.
        let travel = |i: usize| {
            self.targets[i]
                .target()
                .map_or(0.0, |t| (t - self.tacho[i]).abs())
        };
        let limit = travel(li).max(travel(ri));
        let turn_deg = limit * self.geometry.wheel_diameter_cm / self.geometry.track_cm;
        let around = turn_deg >= 135.0;
        let motion = match (l.power.signum(), r.power.signum()) {
            (1, 1) => MotionCommand::Forward,
            (-1, -1) => MotionCommand::Backward,
            (1, -1) if around => MotionCommand::TurnAround,
            (1, -1) => MotionCommand::TurnRight,
            (-1, 1) if around => MotionCommand::TurnAround,
            (-1, 1) => MotionCommand::TurnLeft,
            _ => MotionCommand::Stop,
        };
        if motion == MotionCommand::Stop {
            self.running[li] = false;
            self.running[ri] = false;
            self.motion = MotionCommand::Stop;
            let m = self.robot.motion();
            if self.note(m) == Some(MotionState::Idle) {
                return;
            }
        } else {
            self.running[li] = true;
            self.running[ri] = true;
            // A renewed drive (same motion, new limit) goes on as it was.
            let m = self.robot.motion();
            if motion == self.motion && self.note(m) == Some(MotionState::Driving) {
                return;
            }
        }
        self.motion = motion;
        let now = self.robot.now();
        self.commands.push((now, motion));
        let r = self.robot.command(motion);
        self.note(r);
    }

    fn update_tachos(&mut self) {
        let Some(cur) = self.robot.pose() else {
            return;
        };
        let Some(prev) = self.last_pose.replace(cur) else {
            return;
        };
        let Some((li, ri)) = self.drive_indices() else {
            return;
        };
        let h = ((prev.heading_deg + cur.heading_deg) / 2.0).to_radians();
        let (dx, dy) = (cur.x_cm - prev.x_cm, cur.y_cm - prev.y_cm);
        // Forward is (sin h, −cos h): x east, y south, heading clockwise from north.
        let forward = dx * h.sin() - dy * h.cos();
        let mut dh = (cur.heading_deg - prev.heading_deg) % 360.0;
        if dh > 180.0 {
            dh -= 360.0;
        } else if dh < -180.0 {
            dh += 360.0;
        }
        let f = self.geometry.wheel_degrees_for_distance(forward);
        let t = self.geometry.wheel_degrees_for_turn(dh);
        self.tacho[li] += f + t;
        self.tacho[ri] += f - t;
    }

    /// Keep the targets (running forever, they follow the counts); driving
    /// straight, stop the carried robot once a drive motor has reached its
    /// target.
    fn enforce_limits(&mut self) {
        let Some((li, ri)) = self.drive_indices() else {
            return;
        };
        let mut reached = false;
        for i in [li, ri] {
            let power = if self.running[i] {
                self.drives[i].power
            } else {
                0
            };
            reached |= self.targets[i].reached(power, self.tacho[i]);
        }
        let straight = matches!(
            self.motion,
            MotionCommand::Forward | MotionCommand::Backward
        );
        if !straight || !reached {
            return;
        }
        for i in [li, ri] {
            self.running[i] = false;
        }
        self.motion = MotionCommand::Stop;
        let now = self.robot.now();
        self.commands.push((now, MotionCommand::Stop));
        let r = self.robot.command(MotionCommand::Stop);
        self.note(r);
    }
}

impl<R: Robot + Send> EmulatedBody for RobotBody<R> {
    fn set_motor(&mut self, port: usize, drive: MotorDrive) {
        if port >= 3 {
            return;
        }
        self.targets[port].command(drive);
        self.drives[port] = drive;
        if Some(port) == self.ports.left_motor.index()
            || Some(port) == self.ports.right_motor.index()
        {
            self.dirty = true;
        } else {
            // A motor that moves nothing: it runs for as long as it is on.
            self.running[port] = drive.power != 0;
        }
    }

    fn motor(&mut self, port: usize) -> MotorReport {
        self.commit();
        MotorReport {
            tacho: self.tacho.get(port).map(|t| t.round() as i32).unwrap_or(0),
            running: self.running.get(port).copied().unwrap_or(false),
        }
    }

    fn sensor(&mut self, port: usize) -> Physical {
        self.commit();
        let p = self.ports;
        let is = |ip: crate::protocol::InputPort| ip.index() == Some(port);
        if is(p.left_touch) || is(p.right_touch) {
            let t = self.robot.touch();
            match self.note(t) {
                Some(t) => Physical::Touch {
                    pressed: if is(p.left_touch) { t.left } else { t.right },
                },
                None => Physical::Nothing,
            }
        } else if is(p.color) {
            let c = self.robot.color();
            self.note(c)
                .map(Physical::Floor)
                .unwrap_or(Physical::Nothing)
        } else if is(p.ultrasonic) {
            let d = self.robot.distance_cm();
            self.note(d)
                .map(|cm| Physical::Sonar { cm })
                .unwrap_or(Physical::Nothing)
        } else {
            Physical::Nothing
        }
    }

    fn advance(&mut self, now_ms: u64) {
        self.commit();
        // Under a tacho limit, move in short steps so that the robot stops
        // within LIMIT_STEP_MS of its limit however late the call comes.
        loop {
            let now = self.robot.now();
            if now_ms <= now {
                break;
            }
            let limited = self.drive_indices().is_some_and(|(li, ri)| {
                [li, ri]
                    .iter()
                    .any(|&i| self.running[i] && self.targets[i].target().is_some())
            });
            let to = if limited {
                now_ms.min(now + LIMIT_STEP_MS)
            } else {
                now_ms
            };
            let r = self.robot.advance_to(to);
            if self.note(r).is_none() {
                break;
            }
            self.update_tachos();
            self.enforce_limits();
        }
        self.update_tachos();
        self.enforce_limits();
        let m = self.robot.motion();
        if self.note(m) == Some(MotionState::Idle) {
            if let Some((li, ri)) = self.drive_indices() {
                for i in [li, ri] {
                    self.running[i] = false;
                }
            }
        }
    }
}
