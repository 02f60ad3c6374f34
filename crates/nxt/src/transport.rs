//! Transports: how telegrams travel between the PC and a brick.
//!
//! One trait, [`Transport`], carries whole telegrams (no framing) with a
//! timeout on every reply:
//! * [`BtSerial`]: Bluetooth through the tty that `rfcomm bind` creates
//!   (`/dev/rfcommN`), or any serial device or pseudo-terminal; adds and
//!   strips the 2-byte length prefix.
//! * [`Usb`]: the brick on USB (vendor 0x0694, product 0x0002; bulk OUT
//!   0x01, bulk IN 0x82), no prefix.
//! * [`EmulatorLink`]: an [`EmulatedBrick`] in memory, on model time, with
//!   fault injection for tests.

use std::collections::VecDeque;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use crate::emulator::{EmulatedBody, EmulatedBrick};
use crate::error::{NxtError, Result};
use crate::protocol::{frame_bt, MAX_TELEGRAM};

/// A link to one brick.
pub trait Transport: Send {
    /// Send one telegram.
    fn send(&mut self, telegram: &[u8]) -> Result<()>;
    /// Receive one telegram, waiting at most `timeout`. `opcode` is the
    /// request's, for the error message.
    fn recv(&mut self, opcode: u8, timeout: Duration) -> Result<Vec<u8>>;
    /// Drop whatever has arrived and not been read (late replies, garbage).
    fn discard_input(&mut self) -> Result<()> {
        Ok(())
    }
    /// Close and re-open the link after it was lost.
    fn reconnect(&mut self) -> Result<()>;
    /// Wait, in the link's own time: the wall clock for a real link.
    fn sleep(&mut self, d: Duration) {
        std::thread::sleep(d)
    }
    /// Model time has reached `now_ms`. Real links ignore it; an emulated
    /// brick in memory moves its world on to it.
    fn model_time(&mut self, _now_ms: u64) {}
    /// A round trip's usual duration, to choose poll intervals.
    fn latency(&self) -> Duration {
        Duration::from_millis(30)
    }
    /// What the link is, for messages (`/dev/rfcomm0`, `USB 3-1`).
    fn describe(&self) -> String;
}

impl<T: Transport + ?Sized> Transport for Box<T> {
    fn send(&mut self, telegram: &[u8]) -> Result<()> {
        (**self).send(telegram)
    }
    fn recv(&mut self, opcode: u8, timeout: Duration) -> Result<Vec<u8>> {
        (**self).recv(opcode, timeout)
    }
    fn discard_input(&mut self) -> Result<()> {
        (**self).discard_input()
    }
    fn reconnect(&mut self) -> Result<()> {
        (**self).reconnect()
    }
    fn sleep(&mut self, d: Duration) {
        (**self).sleep(d)
    }
    fn model_time(&mut self, now_ms: u64) {
        (**self).model_time(now_ms)
    }
    fn latency(&self) -> Duration {
        (**self).latency()
    }
    fn describe(&self) -> String {
        (**self).describe()
    }
}

// ---------------------------------------------------------------------------
// Bluetooth (rfcomm tty) and other serial devices

/// Bluetooth SPP through a serial device: `/dev/rfcomm0` after
/// `rfcomm bind 0 <address> 1`, or the slave of a pseudo-terminal.
pub struct BtSerial {
    path: PathBuf,
    port: Option<serialport::TTYPort>,
}

impl BtSerial {
    /// Open the device raw (8N1, no flow control; the baud rate means
    /// nothing on RFCOMM).
    pub fn open(path: impl AsRef<Path>) -> Result<BtSerial> {
        let mut link = BtSerial {
            path: path.as_ref().to_path_buf(),
            port: None,
        };
        link.reconnect()?;
        Ok(link)
    }

    fn port(&mut self) -> Result<&mut serialport::TTYPort> {
        self.port
            .as_mut()
            .ok_or_else(|| NxtError::Disconnected(format!("{} is closed", self.path.display())))
    }

    fn read_exact_by(&mut self, buf: &mut [u8], deadline: Instant, opcode: u8) -> Result<()> {
        let mut got = 0;
        while got < buf.len() {
            let now = Instant::now();
            if now >= deadline {
                return Err(NxtError::Timeout {
                    opcode,
                    after: Duration::ZERO,
                });
            }
            let port = self.port()?;
            serialport::SerialPort::set_timeout(port, deadline - now)
                .map_err(|e| NxtError::Serial(e.to_string()))?;
            match port.read(&mut buf[got..]) {
                Ok(0) => {
                    self.port = None;
                    return Err(NxtError::Disconnected("end of file".into()));
                }
                Ok(n) => got += n,
                Err(e) if e.kind() == std::io::ErrorKind::TimedOut => {}
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                Err(e) => {
                    self.port = None;
                    return Err(NxtError::Io(e));
                }
            }
        }
        Ok(())
    }
}

impl Transport for BtSerial {
    fn send(&mut self, telegram: &[u8]) -> Result<()> {
        let frame = frame_bt(telegram);
        let port = self.port()?;
        let r = port.write_all(&frame).and_then(|_| port.flush());
        if let Err(e) = r {
            self.port = None;
            return Err(NxtError::Io(e));
        }
        Ok(())
    }

    fn recv(&mut self, opcode: u8, timeout: Duration) -> Result<Vec<u8>> {
        let deadline = Instant::now() + timeout;
        let with_timeout = |e: NxtError| match e {
            NxtError::Timeout { opcode, .. } => NxtError::Timeout {
                opcode,
                after: timeout,
            },
            e => e,
        };
        let mut prefix = [0u8; 2];
        self.read_exact_by(&mut prefix, deadline, opcode)
            .map_err(with_timeout)?;
        let len = usize::from(u16::from_le_bytes(prefix));
        if len == 0 || len > MAX_TELEGRAM {
            let _ = self.discard_input();
            return Err(NxtError::Framing(format!(
                "length prefix {len} (must be 1–{MAX_TELEGRAM})"
            )));
        }
        let mut t = vec![0u8; len];
        self.read_exact_by(&mut t, deadline, opcode)
            .map_err(with_timeout)?;
        Ok(t)
    }

    fn discard_input(&mut self) -> Result<()> {
        let port = self.port()?;
        serialport::SerialPort::clear(port, serialport::ClearBuffer::Input)
            .map_err(|e| NxtError::Serial(e.to_string()))
    }

    fn reconnect(&mut self) -> Result<()> {
        self.port = None;
        let port = serialport::new(self.path.to_string_lossy(), 115_200)
            .timeout(Duration::from_millis(500))
            .flow_control(serialport::FlowControl::None)
            .open_native()
            .map_err(|e| NxtError::Serial(format!("{}: {e}", self.path.display())))?;
        self.port = Some(port);
        Ok(())
    }

    fn describe(&self) -> String {
        self.path.display().to_string()
    }
}

// ---------------------------------------------------------------------------
// USB

/// LEGO's USB vendor id.
pub const USB_VENDOR: u16 = 0x0694;
/// The NXT's product id (LEGO firmware).
pub const USB_PRODUCT: u16 = 0x0002;
const EP_OUT: u8 = 0x01;
const EP_IN: u8 = 0x82;

/// The brick on USB, through the kernel's usbfs (no libusb). Never tried on
/// hardware in this project's CI; see docs/nxt.md.
pub struct Usb {
    index: usize,
    open: Option<UsbOpen>,
    name: String,
}

struct UsbOpen {
    out: nusb::Endpoint<nusb::transfer::Bulk, nusb::transfer::Out>,
    inp: nusb::Endpoint<nusb::transfer::Bulk, nusb::transfer::In>,
}

fn usb_err(e: impl std::fmt::Display) -> NxtError {
    NxtError::Usb(e.to_string())
}

impl Usb {
    /// Open the `index`-th NXT found on USB (0 = the first).
    pub fn open(index: usize) -> Result<Usb> {
        let mut usb = Usb {
            index,
            open: None,
            name: format!("USB NXT #{index}"),
        };
        usb.reconnect()?;
        Ok(usb)
    }

    fn endpoints(&mut self) -> Result<&mut UsbOpen> {
        self.open
            .as_mut()
            .ok_or_else(|| NxtError::Disconnected(format!("{} is closed", self.name)))
    }
}

impl Transport for Usb {
    fn send(&mut self, telegram: &[u8]) -> Result<()> {
        let ep = self.endpoints()?;
        let c = ep
            .out
            .transfer_blocking(telegram.to_vec().into(), Duration::from_secs(1));
        if let Err(e) = c.status {
            self.open = None;
            return Err(NxtError::Disconnected(format!("USB write: {e}")));
        }
        Ok(())
    }

    fn recv(&mut self, opcode: u8, timeout: Duration) -> Result<Vec<u8>> {
        let ep = self.endpoints()?;
        let len = ep.inp.max_packet_size().max(64);
        let c = ep
            .inp
            .transfer_blocking(nusb::transfer::Buffer::new(len), timeout);
        match c.status {
            Ok(()) => Ok(c.buffer[..c.actual_len.min(c.buffer.len())].to_vec()),
            Err(nusb::transfer::TransferError::Cancelled) => Err(NxtError::Timeout {
                opcode,
                after: timeout,
            }),
            Err(e) => {
                self.open = None;
                Err(NxtError::Disconnected(format!("USB read: {e}")))
            }
        }
    }

    fn reconnect(&mut self) -> Result<()> {
        use nusb::MaybeFuture;
        self.open = None;
        let info = nusb::list_devices()
            .wait()
            .map_err(usb_err)?
            .filter(|d| d.vendor_id() == USB_VENDOR && d.product_id() == USB_PRODUCT)
            .nth(self.index)
            .ok_or_else(|| {
                NxtError::Usb(format!(
                    "no NXT (USB {USB_VENDOR:04x}:{USB_PRODUCT:04x}) number {} found",
                    self.index
                ))
            })?;
        self.name = format!(
            "USB NXT at bus {} address {}",
            info.busnum(),
            info.device_address()
        );
        let device = info.open().wait().map_err(usb_err)?;
        if device
            .active_configuration()
            .map(|c| c.configuration_value())
            .ok()
            != Some(1)
        {
            device.set_configuration(1).wait().map_err(usb_err)?;
        }
        let interface = device
            .detach_and_claim_interface(0)
            .wait()
            .map_err(usb_err)?;
        let out = interface
            .endpoint::<nusb::transfer::Bulk, nusb::transfer::Out>(EP_OUT)
            .map_err(usb_err)?;
        let inp = interface
            .endpoint::<nusb::transfer::Bulk, nusb::transfer::In>(EP_IN)
            .map_err(usb_err)?;
        self.open = Some(UsbOpen { out, inp });
        Ok(())
    }

    fn latency(&self) -> Duration {
        Duration::from_millis(3)
    }

    fn describe(&self) -> String {
        self.name.clone()
    }
}

// ---------------------------------------------------------------------------
// In memory

/// A fault the [`EmulatorLink`] applies to the next reply (or send).
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Fault {
    /// Keep only the first `n` bytes of the reply.
    Truncate(usize),
    /// Replace the echoed opcode.
    WrongOpcode(u8),
    /// Replace the status byte.
    Status(u8),
    /// Deliver these bytes instead of the reply.
    Garbage(Vec<u8>),
    /// Deliver no reply at all (the next receive times out).
    Drop,
    /// The link goes down before the next telegram is sent; it comes back
    /// with [`Transport::reconnect`].
    Disconnect,
    /// Like `Disconnect`, and reconnecting fails too.
    DisconnectForever,
}

/// An emulated brick in memory. Telegrams are handled synchronously; model
/// time (from [`Transport::model_time`]) moves the body and the firmware,
/// and [`Transport::sleep`] moves the firmware clock only, so a run is
/// deterministic and independent of the wall clock.
pub struct EmulatorLink<B> {
    brick: EmulatedBrick<B>,
    replies: VecDeque<Vec<u8>>,
    faults: VecDeque<Fault>,
    /// Faults applied to every reply, after the one-shot ones.
    pub persistent_fault: Option<Fault>,
    up: bool,
    reconnect_fails: bool,
    model_ms: u64,
    slept_ms: u64,
    sent: Vec<Vec<u8>>,
    /// Record sent telegrams (for tests).
    pub record: bool,
}

impl<B: EmulatedBody> EmulatorLink<B> {
    pub fn new(brick: EmulatedBrick<B>) -> Self {
        EmulatorLink {
            brick,
            replies: VecDeque::new(),
            faults: VecDeque::new(),
            persistent_fault: None,
            up: true,
            reconnect_fails: false,
            model_ms: 0,
            slept_ms: 0,
            sent: Vec::new(),
            record: false,
        }
    }

    pub fn brick(&self) -> &EmulatedBrick<B> {
        &self.brick
    }

    pub fn brick_mut(&mut self) -> &mut EmulatedBrick<B> {
        &mut self.brick
    }

    /// Queue a one-shot fault.
    pub fn inject(&mut self, fault: Fault) {
        self.faults.push_back(fault);
    }

    /// Telegrams sent so far, if `record` is on.
    pub fn sent(&self) -> &[Vec<u8>] {
        &self.sent
    }

    pub fn is_up(&self) -> bool {
        self.up
    }

    fn firmware_ms(&self) -> u64 {
        self.model_ms + self.slept_ms
    }

    fn apply(&mut self, fault: Fault, reply: Vec<u8>) -> Option<Vec<u8>> {
        let mut reply = reply;
        match fault {
            Fault::Truncate(n) => reply.truncate(n),
            Fault::WrongOpcode(o) => {
                if reply.len() > 1 {
                    reply[1] = o
                }
            }
            Fault::Status(s) => {
                if reply.len() > 2 {
                    reply[2] = s
                }
            }
            Fault::Garbage(g) => reply = g,
            Fault::Drop => return None,
            Fault::Disconnect | Fault::DisconnectForever => {}
        }
        Some(reply)
    }
}

impl<B: EmulatedBody> Transport for EmulatorLink<B> {
    fn send(&mut self, telegram: &[u8]) -> Result<()> {
        if let Some(f @ (Fault::Disconnect | Fault::DisconnectForever)) = self.faults.front() {
            self.reconnect_fails = *f == Fault::DisconnectForever;
            self.faults.pop_front();
            self.up = false;
            self.replies.clear();
        }
        if !self.up {
            return Err(NxtError::Disconnected("emulated link is down".into()));
        }
        if telegram.len() > MAX_TELEGRAM {
            return Err(NxtError::InvalidArgument(format!(
                "telegram of {} bytes (at most {MAX_TELEGRAM})",
                telegram.len()
            )));
        }
        if self.record {
            self.sent.push(telegram.to_vec());
        }
        let now = self.firmware_ms();
        self.brick.advance_firmware(now);
        if let Some(reply) = self.brick.handle(telegram) {
            let fault = self
                .faults
                .pop_front()
                .or_else(|| self.persistent_fault.clone());
            let reply = match fault {
                Some(f) => self.apply(f, reply),
                None => Some(reply),
            };
            self.replies.extend(reply);
        }
        Ok(())
    }

    fn recv(&mut self, opcode: u8, timeout: Duration) -> Result<Vec<u8>> {
        if !self.up {
            return Err(NxtError::Disconnected("emulated link is down".into()));
        }
        match self.replies.pop_front() {
            Some(r) => Ok(r),
            None => {
                // Waiting for a reply that never comes takes the timeout.
                self.slept_ms += timeout.as_millis() as u64;
                Err(NxtError::Timeout {
                    opcode,
                    after: timeout,
                })
            }
        }
    }

    fn discard_input(&mut self) -> Result<()> {
        self.replies.clear();
        Ok(())
    }

    fn reconnect(&mut self) -> Result<()> {
        if self.reconnect_fails {
            return Err(NxtError::Disconnected(
                "emulated link cannot be re-opened".into(),
            ));
        }
        self.up = true;
        self.replies.clear();
        Ok(())
    }

    fn sleep(&mut self, d: Duration) {
        self.slept_ms += d.as_millis() as u64;
        let now = self.firmware_ms();
        self.brick.advance_firmware(now);
    }

    fn model_time(&mut self, now_ms: u64) {
        if now_ms > self.model_ms {
            self.model_ms = now_ms;
        }
        let fw = self.firmware_ms();
        self.brick.advance_firmware(fw);
        self.brick.advance_body(self.model_ms);
    }

    fn latency(&self) -> Duration {
        Duration::ZERO
    }

    fn describe(&self) -> String {
        "emulated brick (in memory)".to_string()
    }
}

// ---------------------------------------------------------------------------
// Shared

/// A transport shared between owners (a test that inspects an
/// [`EmulatorLink`] while an [`crate::NxtRobot`] uses it, say). Each call
/// locks it.
pub struct Shared<T>(pub std::sync::Arc<std::sync::Mutex<T>>);

impl<T> Shared<T> {
    pub fn new(t: T) -> Shared<T> {
        Shared(std::sync::Arc::new(std::sync::Mutex::new(t)))
    }

    /// Lock it (a poisoned lock is taken over: the link's state is plain data).
    pub fn lock(&self) -> std::sync::MutexGuard<'_, T> {
        self.0.lock().unwrap_or_else(|p| p.into_inner())
    }
}

impl<T> Clone for Shared<T> {
    fn clone(&self) -> Self {
        Shared(self.0.clone())
    }
}

impl<T: Transport> Transport for Shared<T> {
    fn send(&mut self, telegram: &[u8]) -> Result<()> {
        self.lock().send(telegram)
    }
    fn recv(&mut self, opcode: u8, timeout: Duration) -> Result<Vec<u8>> {
        self.lock().recv(opcode, timeout)
    }
    fn discard_input(&mut self) -> Result<()> {
        self.lock().discard_input()
    }
    fn reconnect(&mut self) -> Result<()> {
        self.lock().reconnect()
    }
    fn sleep(&mut self, d: Duration) {
        self.lock().sleep(d)
    }
    fn model_time(&mut self, now_ms: u64) {
        self.lock().model_time(now_ms)
    }
    fn latency(&self) -> Duration {
        self.lock().latency()
    }
    fn describe(&self) -> String {
        self.lock().describe()
    }
}
