//! Safety: stopping every motor from anywhere, at any time.
//!
//! [`crate::NxtRobot`] stops all motors when a call fails and when it is
//! dropped. For Ctrl-C (and SIGTERM, SIGHUP) [`stop_on_interrupt`] installs
//! a handler thread that stops the motors through a [`StopHandle`] and then
//! ends the process with status 130: the controller may be blocked waiting
//! for model time, so it cannot be relied on to notice a flag.

use std::sync::{Arc, Mutex};

use crate::client::Brick;
use crate::error::Result;
use crate::transport::Transport;

/// Something that can stop every motor.
pub trait MotorStop: Send {
    fn stop_all(&mut self) -> Result<()>;
}

impl<T: Transport> MotorStop for Brick<T> {
    fn stop_all(&mut self) -> Result<()> {
        self.stop_all_motors()
    }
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

    /// Stop every motor now. Waits for a request under way to finish (at
    /// most the link's timeout and retries).
    pub fn stop_all(&self) -> Result<()> {
        let mut t = self.target.lock().unwrap_or_else(|p| p.into_inner());
        t.stop_all()
    }
}

/// Stops the motors when dropped: hold one for as long as motors may run.
pub struct StopGuard(pub StopHandle);

impl Drop for StopGuard {
    fn drop(&mut self) {
        let _ = self.0.stop_all();
    }
}

/// On SIGINT, SIGTERM or SIGHUP: stop every motor through `handle`, print a
/// line on standard error, and exit with status 130.
pub fn stop_on_interrupt(handle: StopHandle) -> std::io::Result<()> {
    use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
    let mut signals = signal_hook::iterator::Signals::new([SIGINT, SIGTERM, SIGHUP])?;
    std::thread::Builder::new()
        .name("nxt-stop-on-interrupt".into())
        .spawn(move || {
            if let Some(sig) = signals.forever().next() {
                let r = handle.stop_all();
                match r {
                    Ok(()) => eprintln!("interrupted (signal {sig}): motors stopped"),
                    Err(e) => {
                        eprintln!("interrupted (signal {sig}): could not stop the motors: {e}")
                    }
                }
                std::process::exit(130);
            }
        })?;
    Ok(())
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
