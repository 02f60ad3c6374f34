//! `cognav nxt …`: probe a real LEGO NXT brick, or serve an emulated one.
//!
//! * `cognav nxt probe --port DEVICE` connects (Bluetooth tty such as
//!   `/dev/rfcomm0`, a pseudo-terminal, or `usb` / `usb:N` for the N-th brick
//!   on USB) and prints the firmware version, battery level and each
//!   sensor's reading.
//! * `cognav nxt emulate --pty [--maze FILE]` creates a pseudo-terminal,
//!   prints its path alone on the first line of standard output, and serves
//!   an emulated brick there until interrupted. With `--maze` the brick
//!   carries the maze's simulated robot; otherwise its sensors read fixed
//!   values (`--floor`, `--distance`, `--pressed`).

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::{Arc, Mutex};
use std::time::Duration;

use anyhow::Context;
use nxt::protocol::{SensorMode, SensorType};
use nxt::pty::{serve_shared, Pty};
use nxt::safety::MotorStop;
use nxt::{
    Brick, BtSerial, DriveGeometry, EmulatedBody, EmulatedBrick, InputPort, LinkPolicy, OutputPort,
    Physical, PortMap, RobotBody, StaticBody, StopGuard, StopHandle, Transport, Usb,
};
use robot::Color;

use crate::exit::bad_input;

#[derive(clap::Subcommand)]
pub enum NxtCmd {
    /// Connect to a brick; print its firmware version, battery level and
    /// each sensor's reading.
    Probe(ProbeArgs),
    /// Serve an emulated brick on a new pseudo-terminal until interrupted
    /// (its path is printed alone on the first line).
    Emulate(EmulateArgs),
}

/// Where the robot's parts are plugged in.
#[derive(clap::Args, Clone)]
pub struct PortArgs {
    /// Output port of the left drive motor (A, B or C).
    #[arg(long, default_value = "B", value_name = "PORT")]
    left_motor: String,
    /// Output port of the right drive motor.
    #[arg(long, default_value = "C", value_name = "PORT")]
    right_motor: String,
    /// Input port (1–4) of the left touch sensor.
    #[arg(long, default_value_t = 1, value_name = "N")]
    left_touch: u8,
    /// Input port of the right touch sensor.
    #[arg(long, default_value_t = 2, value_name = "N")]
    right_touch: u8,
    /// Input port of the colour sensor.
    #[arg(long, default_value_t = 3, value_name = "N")]
    color_sensor: u8,
    /// Input port of the ultrasonic sensor.
    #[arg(long, default_value_t = 4, value_name = "N")]
    ultrasonic: u8,
}

impl PortArgs {
    fn port_map(&self) -> anyhow::Result<PortMap> {
        let out = |name: &str, s: &str| {
            OutputPort::from_letter(s).ok_or_else(|| {
                bad_input(format!("--{name}: {s:?} is not an output port A, B or C"))
            })
        };
        let inp = |name: &str, n: u8| {
            InputPort::from_number(n)
                .ok_or_else(|| bad_input(format!("--{name}: {n} is not an input port 1–4")))
        };
        let map = PortMap {
            left_motor: out("left-motor", &self.left_motor)?,
            right_motor: out("right-motor", &self.right_motor)?,
            left_touch: inp("left-touch", self.left_touch)?,
            right_touch: inp("right-touch", self.right_touch)?,
            color: inp("color-sensor", self.color_sensor)?,
            ultrasonic: inp("ultrasonic", self.ultrasonic)?,
        };
        if map.left_motor == map.right_motor {
            return Err(bad_input("the two drive motors need two different ports"));
        }
        let inputs = [map.left_touch, map.right_touch, map.color, map.ultrasonic];
        for (i, a) in inputs.iter().enumerate() {
            if inputs[i + 1..].contains(a) {
                return Err(bad_input(format!("input port {a} is given to two sensors")));
            }
        }
        Ok(map)
    }
}

#[derive(clap::Args)]
pub struct ProbeArgs {
    /// The brick: a serial device (`/dev/rfcomm0` after `rfcomm bind`, or a
    /// pseudo-terminal), or `usb` (`usb:N` for the N-th brick on USB).
    #[arg(long, value_name = "DEVICE")]
    port: String,
    /// How long to wait for each reply, in milliseconds, before the
    /// request is retried (`--link-timeout-ms` is the same, as `navigate
    /// --nxt` names it).
    #[arg(
        long,
        default_value_t = 1000,
        value_name = "MS",
        visible_alias = "link-timeout-ms"
    )]
    timeout_ms: u64,
    #[command(flatten)]
    ports: PortArgs,
}

#[derive(clap::Args)]
pub struct EmulateArgs {
    /// Serve on a new pseudo-terminal. That is the only way there is, so
    /// it is also what happens without the flag (kept for scripts).
    #[arg(long)]
    pty: bool,
    /// Carry the maze's simulated robot: motors move it, sensors read its
    /// maze (a maze file, or a built-in environment such as maze1-edge).
    #[arg(long, value_name = "FILE", conflicts_with_all = ["floor", "distance", "pressed"])]
    maze: Option<PathBuf>,
    /// Without --maze: the floor colour the colour sensor sees.
    #[arg(long, default_value = "white", value_name = "COLOUR")]
    floor: String,
    /// Without --maze: the ultrasonic distance in cm (255: no echo).
    #[arg(long, default_value_t = 100, value_name = "CM")]
    distance: u8,
    /// Without --maze: which touch sensors are pressed (none, left, right, both).
    #[arg(long, default_value = "none", value_name = "WHICH")]
    pressed: String,
    /// The brick's sleep timeout in minutes (0: never sleeps).
    #[arg(long, default_value_t = 10, value_name = "MIN")]
    sleep_minutes: u32,
    /// Lose the link this many ms after a motor first gets power: from then
    /// on no telegram reaches the brick and none is answered, while the
    /// firmware runs on (to see what the brick does on its own; when the
    /// link went and when the motors stopped go to standard error).
    #[arg(long, value_name = "MS")]
    lose_link_after_ms: Option<u64>,
    #[command(flatten)]
    ports: PortArgs,
}

pub fn run(cmd: NxtCmd) -> anyhow::Result<ExitCode> {
    match cmd {
        NxtCmd::Probe(args) => probe(args),
        NxtCmd::Emulate(args) => emulate(args),
    }
}

/// Open the brick named on the command line by `flag` (`--port`, `--nxt`):
/// a serial device (Bluetooth through `rfcomm bind`, or a pseudo-terminal),
/// or `usb` / `usb:N` for the N-th brick on USB. The one way to name a brick
/// in every command.
pub(crate) fn open_link(flag: &str, port: &str) -> anyhow::Result<Box<dyn Transport>> {
    if port.is_empty() {
        return Err(bad_input(format!("{flag}: empty device name")));
    }
    if let Some(rest) = port.strip_prefix("usb") {
        let index = match rest.strip_prefix(':') {
            None if rest.is_empty() => 0,
            Some(n) => n
                .parse()
                .map_err(|_| bad_input(format!("{flag}: {port:?}: expected usb or usb:N")))?,
            None => {
                return Err(bad_input(format!(
                    "{flag}: {port:?}: expected usb or usb:N"
                )))
            }
        };
        return Ok(Box::new(
            Usb::open(index).context("opening the brick on USB")?,
        ));
    }
    if !Path::new(port).exists() {
        return Err(bad_input(format!(
            "{flag}: no such device {port} (for Bluetooth, run `rfcomm bind` first; see docs/nxt.md)"
        )));
    }
    Ok(Box::new(
        BtSerial::open(port).with_context(|| format!("opening {port}"))?,
    ))
}

fn probe(args: ProbeArgs) -> anyhow::Result<ExitCode> {
    let map = args.ports.port_map()?;
    let link = open_link("--port", &args.port)?;
    let policy = LinkPolicy {
        timeout: Duration::from_millis(args.timeout_ms.max(1)),
        ..LinkPolicy::default()
    };
    let brick = Arc::new(Mutex::new(Brick::with_policy(link, policy)));
    let stop: Arc<Mutex<dyn MotorStop>> = brick.clone();
    let handle = StopHandle::new(stop);
    nxt::safety::stop_on_signals(handle.clone()).context("installing the Ctrl-C handler")?;
    // Whatever happens below, the motors are stopped on the way out.
    let _guard = StopGuard(handle);
    let mut b = brick.lock().unwrap_or_else(|p| p.into_inner());
    let describe = b.transport().describe();

    let fw = b
        .firmware_version()
        .with_context(|| format!("no brick answering on {describe}"))?;
    let mut out = crate::out::stdout();
    match b.device_info() {
        Ok(d) => writeln!(
            out,
            "brick: {} ({}) on {describe}",
            d.name,
            d.address_string()
        )?,
        Err(e) => writeln!(out, "brick: on {describe} (device info: {e})")?,
    }
    writeln!(
        out,
        "firmware: {}.{:02} (protocol {}.{})",
        fw.firmware_major, fw.firmware_minor, fw.protocol_major, fw.protocol_minor
    )?;
    let mut failures = 0;
    match b.battery_mv() {
        Ok(mv) => writeln!(out, "battery: {mv} mV")?,
        Err(e) => {
            failures += 1;
            writeln!(out, "battery: error: {e}")?
        }
    }
    match b.keep_alive() {
        Ok(ms) => writeln!(out, "sleep timeout: {} min", ms / 60_000)?,
        Err(e) => {
            failures += 1;
            writeln!(out, "sleep timeout: error: {e}")?
        }
    }

    // Configure all four sensors first, so their invalid times overlap.
    let setups = [
        (map.left_touch, SensorType::SWITCH, SensorMode::BOOLEAN),
        (map.right_touch, SensorType::SWITCH, SensorMode::BOOLEAN),
        (map.color, SensorType::COLOR_FULL, SensorMode::RAW),
        (map.ultrasonic, SensorType::LOWSPEED_9V, SensorMode::RAW),
    ];
    let mut setup_errors = Vec::new();
    for (port, t, m) in setups {
        setup_errors.push(b.set_input_mode(port, t, m).err());
    }
    let wait = Duration::from_millis(50);
    let mut line = |name: &str, port: InputPort, r: nxt::Result<String>| -> std::io::Result<()> {
        match r {
            Ok(v) => writeln!(out, "{name} (port {port}): {v}"),
            Err(e) => {
                failures += 1;
                writeln!(out, "{name} (port {port}): error: {e}")
            }
        }
    };
    let touch = |b: &mut Brick<Box<dyn Transport>>, port, err: Option<nxt::NxtError>| {
        if let Some(e) = err {
            return Err(e);
        }
        let v = b.get_valid_input(port, 20, wait)?;
        Ok(if v.scaled != 0 { "pressed" } else { "released" }.to_string())
    };
    let [e1, e2, e3, e4] = <[Option<nxt::NxtError>; 4]>::try_from(setup_errors).expect("four");
    let r = touch(&mut b, map.left_touch, e1);
    line("touch left", map.left_touch, r)?;
    let r = touch(&mut b, map.right_touch, e2);
    line("touch right", map.right_touch, r)?;
    let r = match e3 {
        Some(e) => Err(e),
        None => b.get_valid_input(map.color, 20, wait).map(|v| {
            match u8::try_from(v.scaled).ok().and_then(Color::from_number) {
                Some(c) => c.name().to_string(),
                None => format!("no colour (scaled value {})", v.scaled),
            }
        }),
    };
    line("colour", map.color, r)?;
    let r = match e4 {
        Some(e) => Err(e),
        None => b
            .get_valid_input(map.ultrasonic, 20, wait)
            .and_then(|_| b.sonar_cm(map.ultrasonic))
            .map(|cm| {
                if cm == robot::NO_ECHO_CM {
                    "no echo (255)".to_string()
                } else {
                    format!("{cm} cm")
                }
            }),
    };
    line("ultrasonic", map.ultrasonic, r)?;
    drop(b);
    Ok(if failures == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

fn static_body(args: &EmulateArgs, map: &PortMap) -> anyhow::Result<StaticBody> {
    let color = Color::from_name(&args.floor).ok_or_else(|| {
        bad_input(format!(
            "--floor: {:?} is not a colour (black, blue, green, yellow, red, white)",
            args.floor
        ))
    })?;
    let (left, right) = match args.pressed.as_str() {
        "none" => (false, false),
        "left" => (true, false),
        "right" => (false, true),
        "both" => (true, true),
        other => {
            return Err(bad_input(format!(
                "--pressed: {other:?} (expected none, left, right or both)"
            )))
        }
    };
    let mut sensors = [Physical::Nothing; 4];
    let at = |p: InputPort| usize::from(p.0);
    sensors[at(map.left_touch)] = Physical::Touch { pressed: left };
    sensors[at(map.right_touch)] = Physical::Touch { pressed: right };
    sensors[at(map.color)] = Physical::Floor(color);
    sensors[at(map.ultrasonic)] = Physical::Sonar { cm: args.distance };
    Ok(StaticBody::new(sensors))
}

fn emulate(args: EmulateArgs) -> anyhow::Result<ExitCode> {
    let map = args.ports.port_map()?;
    let body: Box<dyn EmulatedBody> = match &args.maze {
        Some(file) => {
            // A maze file, or the name of a built-in environment.
            let builtin = (!file.exists())
                .then(|| file.to_str().and_then(maze::environment))
                .flatten();
            let maze = match builtin {
                Some(m) => m,
                None => maze::Maze::load(file).map_err(bad_input)?,
            };
            let sim = maze::SimRobot::new(Arc::new(maze));
            let geometry = DriveGeometry {
                wheel_diameter_cm: sim.body().wheel_diameter_cm,
                track_cm: sim.body().track_cm,
            };
            Box::new(RobotBody::new(sim, map, geometry))
        }
        None => Box::new(static_body(&args, &map)?),
    };
    let config = nxt::BrickConfig {
        sleep_timeout_ms: (args.sleep_minutes > 0)
            .then(|| args.sleep_minutes.saturating_mul(60_000)),
        ..nxt::BrickConfig::default()
    };
    let brick = Arc::new(Mutex::new(EmulatedBrick::with_config(body, config)));
    let stop = nxt::safety::interrupt_flag().context("installing the signal handler")?;
    let pty = Pty::open().context("creating a pseudo-terminal")?;
    {
        let mut out = crate::out::stdout();
        writeln!(out, "{}", pty.path().display())?;
        out.flush()?;
    }
    crate::out::errln!(
        "emulated NXT brick on {} (Bluetooth framing); Ctrl-C to stop",
        pty.path().display()
    );
    let watcher = args
        .lose_link_after_ms
        .map(|ms| lose_link_later(brick.clone(), stop.clone(), Duration::from_millis(ms)));
    let stats = serve_shared(&brick, &pty, &stop, |e| crate::out::errln!("emulator: {e}"))
        .context("serving the emulated brick")?;
    if let Some(w) = watcher {
        let _ = w.join();
    }
    let mut b = brick.lock().unwrap_or_else(|p| p.into_inner());
    crate::out::errln!(
        "emulator stopped: {} telegrams, {} replies, {} framing errors; motor power A {}, B {}, C {}",
        stats.telegrams,
        stats.replies,
        stats.framing_errors,
        motor_power(&mut b, 0),
        motor_power(&mut b, 1),
        motor_power(&mut b, 2),
    );
    Ok(ExitCode::SUCCESS)
}

fn motor_power<B: EmulatedBody>(b: &mut EmulatedBrick<B>, port: usize) -> i8 {
    b.output_setting(port).map(|s| s.power).unwrap_or(0)
}

/// `after` a motor first got power, black-hole the brick's link; report
/// when the motors have stopped by themselves.
fn lose_link_later<B: EmulatedBody + 'static>(
    brick: Arc<Mutex<EmulatedBrick<B>>>,
    stop: Arc<std::sync::atomic::AtomicBool>,
    after: Duration,
) -> std::thread::JoinHandle<()> {
    use std::sync::atomic::Ordering;
    let start = std::time::Instant::now();
    std::thread::spawn(move || {
        let lock = || brick.lock().unwrap_or_else(|p| p.into_inner());
        let powers = |b: &mut EmulatedBrick<B>| [0, 1, 2].map(|p| motor_power(b, p));
        while powers(&mut lock()) == [0, 0, 0] {
            if stop.load(Ordering::Relaxed) {
                return;
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        let driving = std::time::Instant::now();
        while driving.elapsed() < after {
            if stop.load(Ordering::Relaxed) {
                return;
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        let at = {
            let mut b = lock();
            b.set_black_hole(true);
            powers(&mut b)
        };
        let lost = start.elapsed();
        crate::out::errln!(
            "emulator: link lost at {:.3} s; motor power A {}, B {}, C {}",
            lost.as_secs_f64(),
            at[0],
            at[1],
            at[2]
        );
        while !stop.load(Ordering::Relaxed) {
            if powers(&mut lock()) == [0, 0, 0] {
                crate::out::errln!(
                    "emulator: every motor at power 0 {:.3} s after the link was lost",
                    (start.elapsed() - lost).as_secs_f64()
                );
                return;
            }
            std::thread::sleep(Duration::from_millis(5));
        }
    })
}
