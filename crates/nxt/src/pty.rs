//! Serving an emulated brick over a pseudo-terminal, the way a Bluetooth
//! brick appears as `/dev/rfcomm0`: a client opens the slave path and speaks
//! the Bluetooth framing (2-byte length prefix) to it.

use std::ffi::CStr;
use std::io;
use std::os::fd::{AsRawFd, FromRawFd, OwnedFd};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use crate::emulator::{EmulatedBody, EmulatedBrick};
use crate::protocol::{frame_bt, Deframer};

/// A pseudo-terminal pair: the master side is ours, the slave path is for
/// the client. The slave is kept open here too, so a client can close and
/// reopen it without the master seeing end-of-file.
pub struct Pty {
    master: OwnedFd,
    _slave: OwnedFd,
    path: PathBuf,
}

fn check(r: libc::c_int) -> io::Result<libc::c_int> {
    if r < 0 {
        Err(io::Error::last_os_error())
    } else {
        Ok(r)
    }
}

/// Put a terminal in raw mode: no echo, no line editing, no translation.
fn make_raw(fd: libc::c_int) -> io::Result<()> {
    // SAFETY: `t` is a plain C struct filled by tcgetattr before use; fd is open.
    unsafe {
        let mut t: libc::termios = std::mem::zeroed();
        check(libc::tcgetattr(fd, &mut t))?;
        libc::cfmakeraw(&mut t);
        check(libc::tcsetattr(fd, libc::TCSANOW, &t))?;
    }
    Ok(())
}

impl Pty {
    /// Create a new pseudo-terminal, both sides in raw mode.
    pub fn open() -> io::Result<Pty> {
        // SAFETY: plain libc calls on a descriptor we own; ptsname_r writes
        // a NUL-terminated string into the buffer of the given length.
        unsafe {
            let m = check(libc::posix_openpt(
                libc::O_RDWR | libc::O_NOCTTY | libc::O_CLOEXEC,
            ))?;
            let master = OwnedFd::from_raw_fd(m);
            check(libc::grantpt(m))?;
            check(libc::unlockpt(m))?;
            let mut buf = [0 as libc::c_char; 128];
            let r = libc::ptsname_r(m, buf.as_mut_ptr(), buf.len());
            if r != 0 {
                return Err(io::Error::from_raw_os_error(r));
            }
            let name = CStr::from_ptr(buf.as_ptr()).to_owned();
            let s = check(libc::open(
                name.as_ptr(),
                libc::O_RDWR | libc::O_NOCTTY | libc::O_CLOEXEC,
            ))?;
            let slave = OwnedFd::from_raw_fd(s);
            make_raw(s)?;
            make_raw(m).ok();
            let path = PathBuf::from(name.to_string_lossy().into_owned());
            Ok(Pty {
                master,
                _slave: slave,
                path,
            })
        }
    }

    /// The slave device, for the client (`/dev/pts/N`).
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Wait up to `timeout` for bytes from the client; `Ok(0)` if none came.
    pub fn read_timeout(&self, buf: &mut [u8], timeout: Duration) -> io::Result<usize> {
        let fd = self.master.as_raw_fd();
        let mut pfd = libc::pollfd {
            fd,
            events: libc::POLLIN,
            revents: 0,
        };
        let ms = timeout.as_millis().min(i32::MAX as u128) as libc::c_int;
        // SAFETY: one valid pollfd.
        let n = unsafe { libc::poll(&mut pfd, 1, ms) };
        if n < 0 {
            let e = io::Error::last_os_error();
            return if e.kind() == io::ErrorKind::Interrupted {
                Ok(0)
            } else {
                Err(e)
            };
        }
        if n == 0 || pfd.revents & libc::POLLIN == 0 {
            return Ok(0);
        }
        // SAFETY: reading into a buffer of the given length.
        let r = unsafe { libc::read(fd, buf.as_mut_ptr().cast(), buf.len()) };
        if r < 0 {
            let e = io::Error::last_os_error();
            return match e.kind() {
                io::ErrorKind::Interrupted | io::ErrorKind::WouldBlock => Ok(0),
                _ => Err(e),
            };
        }
        Ok(r as usize)
    }

    /// Write all of `data` to the client in one go where possible.
    pub fn write_all(&self, data: &[u8]) -> io::Result<()> {
        let fd = self.master.as_raw_fd();
        let mut off = 0;
        while off < data.len() {
            // SAFETY: writing from a slice of the given length.
            let r = unsafe { libc::write(fd, data[off..].as_ptr().cast(), data.len() - off) };
            if r < 0 {
                let e = io::Error::last_os_error();
                if e.kind() == io::ErrorKind::Interrupted {
                    continue;
                }
                return Err(e);
            }
            off += r as usize;
        }
        Ok(())
    }
}

/// How long an incomplete frame may wait for the rest of its bytes.
pub const RESYNC_AFTER: Duration = Duration::from_millis(250);

/// What a serving session saw.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ServeStats {
    pub telegrams: u64,
    pub replies: u64,
    pub framing_errors: u64,
}

/// What one serving loop keeps between reads.
struct Session {
    start: Instant,
    base: u64,
    deframer: Deframer,
    stats: ServeStats,
    last_rx: Instant,
}

impl Session {
    fn new(base: u64) -> Session {
        Session {
            start: Instant::now(),
            base,
            deframer: Deframer::new(),
            stats: ServeStats::default(),
            last_rx: Instant::now(),
        }
    }

    /// Move the brick on to the wall clock and answer what `input` completes.
    fn step<B: EmulatedBody>(
        &mut self,
        brick: &mut EmulatedBrick<B>,
        pty: &Pty,
        input: &[u8],
        on_framing_error: &mut impl FnMut(&str),
    ) -> io::Result<()> {
        brick.advance(self.base + self.start.elapsed().as_millis() as u64);
        if input.is_empty() {
            // A partial frame that never completes is garbage: resynchronise.
            if self.deframer.pending() > 0 && self.last_rx.elapsed() > RESYNC_AFTER {
                self.stats.framing_errors += 1;
                on_framing_error(&format!(
                    "dropped {} bytes of an incomplete frame",
                    self.deframer.pending()
                ));
                self.deframer.clear();
            }
            return Ok(());
        }
        self.last_rx = Instant::now();
        self.deframer.push(input);
        while let Some(t) = self.deframer.next_telegram() {
            match t {
                Ok(telegram) => {
                    self.stats.telegrams += 1;
                    if let Some(reply) = brick.handle(&telegram) {
                        self.stats.replies += 1;
                        pty.write_all(&frame_bt(&reply))?;
                    }
                }
                Err(e) => {
                    self.stats.framing_errors += 1;
                    on_framing_error(&e.to_string());
                }
            }
        }
        Ok(())
    }
}

/// How long the line must stay silent, once `stop` is set, before serving
/// ends. What a client wrote before `stop` was set (with `Release`, or
/// before a join or a process exit the setter waited for) is seen by the
/// first read after it: a poll on the master moves the bytes the slave
/// side queued into the line discipline before it answers (Linux
/// `n_tty_poll`). The quiet time only takes in a client still writing.
const DRAIN_QUIET: Duration = Duration::from_millis(50);

/// Serve `brick` on `pty` until `stop` is set (then until the line is
/// quiet), on the wall clock (the firmware and the body both advance with
/// real time from the call).
/// `on_framing_error` is told about garbage on the line (the buffered
/// bytes are dropped and the stream resynchronises).
pub fn serve<B: EmulatedBody>(
    brick: &mut EmulatedBrick<B>,
    pty: &Pty,
    stop: &AtomicBool,
    mut on_framing_error: impl FnMut(&str),
) -> io::Result<ServeStats> {
    let mut session = Session::new(brick.now_ms());
    let mut buf = [0u8; 512];
    while !stop.load(Ordering::Acquire) {
        let n = pty.read_timeout(&mut buf, Duration::from_millis(20))?;
        session.step(brick, pty, &buf[..n], &mut on_framing_error)?;
    }
    // What the client wrote before `stop` was set is still handled: a
    // last stop-the-motors telegram must not be lost to the race.
    loop {
        let n = pty.read_timeout(&mut buf, DRAIN_QUIET)?;
        if n == 0 {
            break;
        }
        session.step(brick, pty, &buf[..n], &mut on_framing_error)?;
    }
    Ok(session.stats)
}

/// Like [`serve`], for a brick that others look at (or black-hole) while it
/// is served: the lock is taken only to move the brick on and to answer.
pub fn serve_shared<B: EmulatedBody>(
    brick: &Mutex<EmulatedBrick<B>>,
    pty: &Pty,
    stop: &AtomicBool,
    mut on_framing_error: impl FnMut(&str),
) -> io::Result<ServeStats> {
    let lock = || brick.lock().unwrap_or_else(|p| p.into_inner());
    let mut session = Session::new(lock().now_ms());
    let mut buf = [0u8; 512];
    while !stop.load(Ordering::Acquire) {
        let n = pty.read_timeout(&mut buf, Duration::from_millis(20))?;
        session.step(&mut lock(), pty, &buf[..n], &mut on_framing_error)?;
    }
    loop {
        let n = pty.read_timeout(&mut buf, DRAIN_QUIET)?;
        if n == 0 {
            break;
        }
        session.step(&mut lock(), pty, &buf[..n], &mut on_framing_error)?;
    }
    Ok(session.stats)
}
