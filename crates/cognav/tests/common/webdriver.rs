//! A WebDriver client for the browser tests, over ChromeDriver's HTTP and
//! JSON on loopback (a few lines of std, no async runtime), and the
//! screenshot checks they share (`report_browser.rs`, `view_browser.rs`).
#![allow(dead_code)] // each test uses its part

use std::io::{Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use serde_json::{json, Value};

pub const IGNORE: &str = "needs Debian's chromium and chromedriver (apt-get install chromium chromium-driver, then touch crates/cognav/build.rs); required in CI";

/// The flags this machine's Chromium needs: no sandbox (root), no GPU, and
/// no background connections (the closed network refuses them).
pub const CHROMIUM_FLAGS: [&str; 8] = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
];

/// Runs before every page's own scripts: collects uncaught errors,
/// rejected promises and resources that failed to load.
pub const ERROR_COLLECTOR: &str = r#"
window.__cognavErrors = [];
window.addEventListener('error', e => {
  const t = e.target;
  window.__cognavErrors.push(t && t !== window
    ? 'failed to load <' + t.tagName.toLowerCase() + '> ' + (t.src || t.href || '')
    : 'script error: ' + e.message + ' at ' + e.filename + ':' + e.lineno);
}, true);
window.addEventListener('unhandledrejection', e => {
  window.__cognavErrors.push('unhandled rejection: ' + e.reason);
});
"#;

/// A child process in a process group of its own, killed with the whole
/// group on drop (ChromeDriver's Chromium and its helpers with it).
pub struct Group(pub Child);

impl Drop for Group {
    fn drop(&mut self) {
        // SAFETY: kill(2) with the negated pid of a group this test made.
        unsafe {
            libc::kill(-(self.0.id() as i32), libc::SIGKILL);
        }
        let _ = self.0.wait();
    }
}

/// One ChromeDriver with one Chromium session; the session is closed and
/// both processes killed on drop.
pub struct Browser {
    addr: SocketAddr,
    session: String,
    _driver: Group,
}

impl Browser {
    pub fn start(work: &Path) -> Browser {
        // Port 0: ChromeDriver takes a free port itself and names it in its
        // log (a port found free here could be taken before it listened).
        let log_path = work.join("chromedriver.log");
        let log = std::fs::File::create(&log_path).expect("log file");
        let driver = Group(
            Command::new("chromedriver")
                .arg("--port=0")
                .stdin(Stdio::null())
                .stdout(log.try_clone().unwrap())
                .stderr(log)
                .process_group(0)
                .spawn()
                .expect("chromedriver starts"),
        );
        let start = Instant::now();
        let port = loop {
            let text = std::fs::read_to_string(&log_path).unwrap_or_default();
            if let Some(port) = started_on_port(&text) {
                break port;
            }
            assert!(
                start.elapsed() < Duration::from_secs(60),
                "chromedriver named no port after 60 s; its log: {}",
                log_path.display()
            );
            std::thread::sleep(Duration::from_millis(50));
        };
        let addr = SocketAddr::from(([127, 0, 0, 1], port));
        loop {
            let ready = http(addr, "GET", "/status", None, Duration::from_secs(5))
                .is_ok_and(|v| v["ready"] == json!(true));
            if ready {
                break;
            }
            assert!(
                start.elapsed() < Duration::from_secs(60),
                "chromedriver not ready after 60 s; its log: {}",
                log_path.display()
            );
            std::thread::sleep(Duration::from_millis(100));
        }
        let mut args: Vec<String> = CHROMIUM_FLAGS.iter().map(|s| s.to_string()).collect();
        args.push(format!(
            "--user-data-dir={}",
            work.join("profile").display()
        ));
        args.push("--window-size=1600,1200".into());
        let caps = json!({"capabilities": {"alwaysMatch": {
            "browserName": "chrome",
            "goog:chromeOptions": {"binary": chromium_path(), "args": args},
            "timeouts": {"pageLoad": 30_000, "script": 15_000, "implicit": 0},
        }}});
        let session = http(
            addr,
            "POST",
            "/session",
            Some(&caps),
            Duration::from_secs(60),
        )
        .unwrap_or_else(|e| panic!("no Chromium session: {e}"));
        let session = session["sessionId"]
            .as_str()
            .expect("a session id")
            .to_string();
        Browser {
            addr,
            session,
            _driver: driver,
        }
    }

    /// A WebDriver command of this session; its `value`.
    pub fn cmd(&self, method: &str, path: &str, body: Option<Value>) -> Value {
        let path = format!("/session/{}{path}", self.session);
        http(
            self.addr,
            method,
            &path,
            body.as_ref(),
            Duration::from_secs(60),
        )
        .unwrap_or_else(|e| panic!("WebDriver {method} {path}: {e}"))
    }

    /// A Chrome DevTools Protocol command, through ChromeDriver.
    pub fn cdp(&self, cmd: &str, params: Value) -> Value {
        self.cmd(
            "POST",
            "/goog/cdp/execute",
            Some(json!({"cmd": cmd, "params": params})),
        )
    }

    /// Loads `page` (a file) with the error collector in place.
    pub fn open(&self, page: &Path) {
        let url = format!("file://{}", page.canonicalize().expect("page").display());
        self.open_url(&url);
    }

    /// Loads `url` with the error collector in place.
    pub fn open_url(&self, url: &str) {
        self.cdp(
            "Page.addScriptToEvaluateOnNewDocument",
            json!({"source": ERROR_COLLECTOR}),
        );
        self.cmd("POST", "/url", Some(json!({"url": url})));
    }

    pub fn script(&self, body: &str) -> Value {
        self.cmd(
            "POST",
            "/execute/sync",
            Some(json!({"script": body, "args": []})),
        )
    }
}

impl Drop for Browser {
    fn drop(&mut self) {
        let path = format!("/session/{}", self.session);
        let _ = http(self.addr, "DELETE", &path, None, Duration::from_secs(10));
    }
}

/// The port of ChromeDriver's "ChromeDriver was started successfully on
/// port N." line, once the whole line is in its log.
fn started_on_port(log: &str) -> Option<u16> {
    let rest = log.split("started successfully on port ").nth(1)?;
    let (number, _) = rest.split_once('.')?;
    number.trim().parse().ok()
}

pub fn chromium_path() -> String {
    std::env::var_os("PATH")
        .into_iter()
        .flat_map(|p| std::env::split_paths(&p).collect::<Vec<_>>())
        .map(|d| d.join("chromium"))
        .find(|p| p.is_file())
        .unwrap_or_else(|| PathBuf::from("/usr/bin/chromium"))
        .display()
        .to_string()
}

/// One HTTP/1.1 exchange with a WebDriver server: the response's
/// `value`, or the error with the status.
pub fn http(
    addr: SocketAddr,
    method: &str,
    path: &str,
    body: Option<&Value>,
    timeout: Duration,
) -> Result<Value, String> {
    let body = body.map(Value::to_string).unwrap_or_default();
    let mut stream = TcpStream::connect_timeout(&addr, Duration::from_secs(5))
        .map_err(|e| format!("connect: {e}"))?;
    stream.set_read_timeout(Some(timeout)).unwrap();
    stream.set_write_timeout(Some(timeout)).unwrap();
    write!(
        stream,
        "{method} {path} HTTP/1.1\r\nHost: {addr}\r\nContent-Type: application/json; charset=utf-8\r\nContent-Length: {}\r\nConnection: close\r\n\r\n{body}",
        body.len()
    )
    .map_err(|e| format!("send: {e}"))?;
    // The server may keep the connection open: read the header, then as
    // many bytes as it announces (or, chunked, up to the last chunk).
    let mut raw = Vec::new();
    let mut buf = [0u8; 65536];
    let mut header_end = None;
    loop {
        if header_end.is_none() {
            header_end = raw.windows(4).position(|w| w == b"\r\n\r\n");
        }
        if let Some(end) = header_end {
            let head = String::from_utf8_lossy(&raw[..end]).to_ascii_lowercase();
            let length = head
                .lines()
                .find_map(|l| l.strip_prefix("content-length:"))
                .and_then(|n| n.trim().parse::<usize>().ok());
            let body = &raw[end + 4..];
            let whole = match length {
                Some(n) => body.len() >= n,
                None => body.ends_with(b"0\r\n\r\n"),
            };
            if whole {
                break;
            }
        }
        let n = stream.read(&mut buf).map_err(|e| format!("receive: {e}"))?;
        if n == 0 {
            break;
        }
        raw.extend_from_slice(&buf[..n]);
    }
    let split = header_end.ok_or("no HTTP header")?;
    let head = String::from_utf8_lossy(&raw[..split]).to_ascii_lowercase();
    let mut content = raw[split + 4..].to_vec();
    if head.contains("transfer-encoding: chunked") || head.contains("transfer-encoding:chunked") {
        content = dechunk(&content)?;
    }
    let status = head.split(' ').nth(1).unwrap_or("?").to_string();
    let value: Value =
        serde_json::from_slice(&content).map_err(|e| format!("HTTP {status}, not JSON: {e}"))?;
    if status != "200" {
        return Err(format!("HTTP {status}: {}", value["value"]));
    }
    Ok(value["value"].clone())
}

pub fn dechunk(mut data: &[u8]) -> Result<Vec<u8>, String> {
    let mut out = Vec::new();
    loop {
        let eol = data
            .windows(2)
            .position(|w| w == b"\r\n")
            .ok_or("bad chunk")?;
        let size = std::str::from_utf8(&data[..eol])
            .ok()
            .and_then(|s| usize::from_str_radix(s.split(';').next()?.trim(), 16).ok())
            .ok_or("bad chunk size")?;
        if size == 0 {
            return Ok(out);
        }
        let chunk = data.get(eol + 2..eol + 2 + size).ok_or("short chunk")?;
        out.extend_from_slice(chunk);
        data = data.get(eol + 4 + size..).ok_or("short chunk")?;
    }
}

pub fn base64(text: &str) -> Vec<u8> {
    let digit = |c: u8| match c {
        b'A'..=b'Z' => c - b'A',
        b'a'..=b'z' => c - b'a' + 26,
        b'0'..=b'9' => c - b'0' + 52,
        b'+' => 62,
        b'/' => 63,
        _ => panic!("not base64: {c}"),
    };
    let bytes: Vec<u8> = text.bytes().filter(|&c| c != b'=').map(digit).collect();
    bytes
        .chunks(4)
        .flat_map(|q| {
            let n = q
                .iter()
                .enumerate()
                .fold(0u32, |n, (i, &d)| n | u32::from(d) << (18 - 6 * i));
            let take = q.len().saturating_sub(1);
            n.to_be_bytes()[1..=take].to_vec()
        })
        .collect()
}

/// A screenshot, decoded: one RGBA value per pixel, row by row.
pub struct Image {
    width: usize,
    height: usize,
    rgba: Vec<u32>,
}

pub fn decode_png(png_bytes: &[u8]) -> Image {
    let mut decoder = png::Decoder::new(std::io::Cursor::new(png_bytes));
    decoder.set_transformations(png::Transformations::EXPAND | png::Transformations::STRIP_16);
    let mut reader = decoder.read_info().expect("a PNG");
    let mut buf = vec![0; reader.output_buffer_size().expect("a PNG of sane size")];
    let info = reader.next_frame(&mut buf).expect("PNG data");
    let channels = info.color_type.samples();
    let rgba = buf[..info.buffer_size()]
        .chunks_exact(channels)
        .map(|px| match *px {
            [g] => u32::from_be_bytes([g, g, g, 255]),
            [g, a] => u32::from_be_bytes([g, g, g, a]),
            [r, g, b] => u32::from_be_bytes([r, g, b, 255]),
            [r, g, b, a] => u32::from_be_bytes([r, g, b, a]),
            _ => unreachable!("PNG pixels have 1 to 4 samples"),
        })
        .collect();
    Image {
        width: info.width as usize,
        height: info.height as usize,
        rgba,
    }
}

/// What a part of a screenshot shows: its size in pixels, how many colours
/// (counted up to 3) and the share of pixels unlike its top left corner
/// (the background of a page or a plot).
#[derive(Debug)]
pub struct Pixels {
    width: usize,
    height: usize,
    colours: usize,
    drawn: f64,
}

impl Image {
    /// The rectangle `x, y, w, h` (CSS pixels of the page, which are the
    /// screenshot's at scale 1), cut to the image.
    pub fn pixels(&self, x: f64, y: f64, w: f64, h: f64) -> Pixels {
        let clamp = |v: f64, max: usize| (v.max(0.0) as usize).min(max);
        let (x0, y0) = (clamp(x, self.width), clamp(y, self.height));
        let (x1, y1) = (clamp(x + w, self.width), clamp(y + h, self.height));
        let mut colours = Vec::with_capacity(3);
        let mut unlike = 0usize;
        let corner = self.rgba.get(y0 * self.width + x0).copied();
        for row in y0..y1 {
            for &px in &self.rgba[row * self.width + x0..row * self.width + x1] {
                if Some(px) != corner {
                    unlike += 1;
                }
                if colours.len() < 3 && !colours.contains(&px) {
                    colours.push(px);
                }
            }
        }
        let total = ((x1 - x0) * (y1 - y0)).max(1);
        Pixels {
            width: x1 - x0,
            height: y1 - y0,
            colours: colours.len(),
            drawn: unlike as f64 / total as f64,
        }
    }
}

/// A part of a screenshot shows a drawing: three colours or more, and at
/// least 1 % of it not background.
pub fn is_drawn(p: &Pixels) -> bool {
    p.width > 0 && p.height > 0 && p.colours >= 3 && p.drawn >= 0.01
}

/// The whole page (beyond the window) as PNG, at `scale`.
pub fn page_screenshot(browser: &Browser, width: f64, height: f64, scale: f64) -> Vec<u8> {
    let shot = browser.cdp(
        "Page.captureScreenshot",
        json!({"format": "png", "captureBeyondViewport": true,
               "clip": {"x": 0, "y": 0, "width": width, "height": height, "scale": scale}}),
    );
    base64(shot["data"].as_str().expect("base64 PNG"))
}

pub fn work_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("cognav-browser-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Fails at once in CI when a tool is missing (build.rs ignores the tests
/// elsewhere, so this is reached without the tools only in CI).
pub fn require_tools() {
    for tool in ["chromium", "chromedriver"] {
        let ok = Command::new(tool)
            .arg("--version")
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .status()
            .is_ok_and(|s| s.success());
        assert!(ok, "{tool} is missing: {IGNORE}");
    }
}
