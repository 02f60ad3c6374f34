//! Safety: stopping every motor from anywhere, at any time, and saying
//! truthfully whether the brick confirmed it.
//!
//! [`crate::NxtRobot`] stops all motors when a call fails and when it is
//! dropped. [`stop_on_signals`] installs a handler thread for every signal
//! that would otherwise end or stop the process (see [`ENDING_SIGNALS`] and
//! [`PAUSING_SIGNALS`]): it stops the motors through a [`StopHandle`] before
//! the process ends or stops — the controller may be blocked waiting for
//! model time, so it cannot be relied on to notice a flag.
//!
//! A stop is *confirmed* only when the brick, asked afterwards, reports
//! every motor at power 0. Over a link that is gone the stop can be sent
//! but not confirmed; then the brick's own safety (every drive command
//! carries a tacho limit, see [`crate::robot`]) ends the motion.

use std::sync::{Arc, Mutex, MutexGuard};
use std::time::{Duration, Instant};

use crate::client::Brick;
use crate::error::{NxtError, Result};
use crate::transport::Transport;

/// Something that can stop every motor.
pub trait MotorStop: Send {
    /// Send the stop (power 0, brake, every port).
    fn stop_all(&mut self) -> Result<()>;
    /// Ask the brick whether every motor is at power 0.
    fn confirm_stopped(&mut self) -> Result<()>;
}

impl<T: Transport> MotorStop for Brick<T> {
    fn stop_all(&mut self) -> Result<()> {
        self.stop_all_motors()
    }
    fn confirm_stopped(&mut self) -> Result<()> {
        self.confirm_motors_stopped()
    }
}

/// Send the stop, then confirm it: `Ok` only when the brick reported every
/// motor at power 0 afterwards. The error says whether the stop was sent.
pub fn stop_and_confirm(target: &mut dyn MotorStop) -> Result<()> {
    if let Err(e) = target.stop_all() {
        return Err(NxtError::StopNotConfirmed {
            sent: false,
            cause: Box::new(e),
        });
    }
    target
        .confirm_stopped()
        .map_err(|e| NxtError::StopNotConfirmed {
            sent: true,
            cause: Box::new(e),
        })
}

/// A cloneable handle that stops every motor of a brick (power 0, brake, all
/// ports), from any thread.
#[derive(Clone)]
pub struct StopHandle {
    target: Arc<Mutex<dyn MotorStop>>,
}

impl StopHandle {
    pub fn new(target: Arc<Mutex<dyn MotorStop>>) -> StopHandle {
        StopHandle { target }
    }

    /// Stop every motor now and confirm it (see [`stop_and_confirm`]).
    /// Waits for a request under way to finish (at most the link's timeout
    /// and retries).
    pub fn stop_all(&self) -> Result<()> {
        stop_and_confirm(&mut *self.lock())
    }

    /// Stop and confirm, then keep the brick locked: nothing else can send
    /// a motor command while the returned guard lives. For a process that
    /// is about to end or stop.
    pub fn stop_and_hold(&self) -> (Result<()>, MutexGuard<'_, dyn MotorStop + 'static>) {
        let mut guard = self.lock();
        let r = stop_and_confirm(&mut *guard);
        (r, guard)
    }

    /// Like [`StopHandle::stop_and_hold`], but gives up waiting for the lock
    /// after `wait` (a panicking thread may hold it).
    pub fn try_stop_and_hold(
        &self,
        wait: Duration,
    ) -> Option<(Result<()>, MutexGuard<'_, dyn MotorStop + 'static>)> {
        let deadline = Instant::now() + wait;
        loop {
            match self.target.try_lock() {
                Ok(mut g) => return Some((stop_and_confirm(&mut *g), g)),
                Err(std::sync::TryLockError::Poisoned(p)) => {
                    let mut g = p.into_inner();
                    return Some((stop_and_confirm(&mut *g), g));
                }
                Err(std::sync::TryLockError::WouldBlock) if Instant::now() < deadline => {
                    std::thread::sleep(Duration::from_millis(5))
                }
                Err(std::sync::TryLockError::WouldBlock) => return None,
            }
        }
    }

    fn lock(&self) -> MutexGuard<'_, dyn MotorStop + 'static> {
        self.target.lock().unwrap_or_else(|p| p.into_inner())
    }
}

/// Stops the motors when dropped: hold one for as long as motors may run.
/// A stop that is not confirmed is reported on standard error.
pub struct StopGuard(pub StopHandle);

impl Drop for StopGuard {
    fn drop(&mut self) {
        if let Err(e) = self.0.stop_all() {
            eprintln!("warning: {e}");
        }
    }
}

/// The signals that end the process by default and can be caught. SIGPIPE
/// is among them: Rust ignores it at start-up, but with this handler a
/// write to a closed pipe raises it again, and the run ends (motors
/// stopped) as a Unix tool ends on a closed pipe. SIGKILL and SIGSTOP
/// cannot be caught; the fault signals (SIGSEGV, SIGBUS, SIGILL, SIGFPE)
/// must not be — a panic hook covers Rust's own failures.
pub const ENDING_SIGNALS: &[libc::c_int] = &[
    libc::SIGINT,
    libc::SIGTERM,
    libc::SIGHUP,
    libc::SIGQUIT,
    libc::SIGUSR1,
    libc::SIGUSR2,
    libc::SIGALRM,
    libc::SIGPIPE,
    libc::SIGVTALRM,
    libc::SIGPROF,
    libc::SIGXCPU,
    libc::SIGXFSZ,
    libc::SIGPWR,
    libc::SIGSYS,
];

/// The signals that stop (pause) the process by default: Ctrl-Z (SIGTSTP)
/// and a background job touching the terminal (SIGTTIN, SIGTTOU).
pub const PAUSING_SIGNALS: &[libc::c_int] = &[libc::SIGTSTP, libc::SIGTTIN, libc::SIGTTOU];

/// The exit status after signal `sig`: 128 + its number, as a shell reports
/// a process the signal ended (130 for SIGINT).
pub fn exit_status_for(sig: libc::c_int) -> i32 {
    128 + sig
}

fn name_of(sig: libc::c_int) -> String {
    signal_hook::low_level::signal_name(sig)
        .map(str::to_string)
        .unwrap_or_else(|| format!("signal {sig}"))
}

fn describe_stop(r: &Result<()>) -> String {
    match r {
        Ok(()) => "the motors were stopped (the brick confirmed it)".to_string(),
        Err(e) => e.to_string(),
    }
}

/// On any of [`ENDING_SIGNALS`]: stop every motor through `handle` and
/// confirm it, say so on standard error, and exit with status 128 + the
/// signal's number. On any of [`PAUSING_SIGNALS`]: stop the motors the same
/// way, then stop the process (SIGSTOP); when it is continued (SIGCONT) the
/// run does not resume — the model's clock ran on while it was stopped and
/// its picture of the robot is stale — and the process exits with status
/// 128 + the signal's number. From the stop until the exit no other motor
/// command can be sent.
pub fn stop_on_signals(handle: StopHandle) -> std::io::Result<()> {
    let all: Vec<libc::c_int> = ENDING_SIGNALS
        .iter()
        .chain(PAUSING_SIGNALS)
        .copied()
        .collect();
    let mut signals = signal_hook::iterator::Signals::new(&all)?;
    std::thread::Builder::new()
        .name("nxt-stop-on-signal".into())
        .spawn(move || {
            if let Some(sig) = signals.forever().next() {
                let name = name_of(sig);
                let (r, _held) = handle.stop_and_hold();
                if PAUSING_SIGNALS.contains(&sig) {
                    eprintln!("{name}: {}; stopping the process", describe_stop(&r));
                    // SAFETY: raising a signal on our own process.
                    unsafe {
                        libc::raise(libc::SIGSTOP);
                    }
                    eprintln!(
                        "continued after {name}: the run cannot resume (the model's clock ran on \
                         while the robot stood still); ending"
                    );
                } else {
                    eprintln!("interrupted ({name}): {}", describe_stop(&r));
                }
                std::process::exit(exit_status_for(sig));
            }
        })?;
    Ok(())
}

/// On a panic anywhere: stop the motors (waiting at most 2 s for the brick)
/// before the usual panic report, and say whether the stop was confirmed.
pub fn stop_on_panic(handle: StopHandle) {
    let previous = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        match handle.try_stop_and_hold(Duration::from_secs(2)) {
            Some((r, held)) => {
                drop(held);
                eprintln!("panic: {}", describe_stop(&r));
            }
            None => eprintln!("panic: the brick is busy; the stop could not be sent"),
        }
        previous(info);
    }));
}

/// A flag set on SIGINT, SIGTERM or SIGHUP, for loops that end cleanly
/// (the emulator's server). Once set, a second signal ends the process.
pub fn interrupt_flag() -> std::io::Result<Arc<std::sync::atomic::AtomicBool>> {
    use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
    let flag = Arc::new(std::sync::atomic::AtomicBool::new(false));
    for sig in [SIGINT, SIGTERM, SIGHUP] {
        // A second signal while the flag is already set ends the process.
        signal_hook::flag::register_conditional_shutdown(sig, 130, flag.clone())?;
        signal_hook::flag::register(sig, flag.clone())?;
    }
    Ok(flag)
}
