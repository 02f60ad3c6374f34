//! The TCP server: a thread per connection reads frames and answers the
//! dispatcher's methods from the command table; ACT-R commands go to the one
//! engine thread, which owns the engine (`commands`). While the engine waits
//! for a client's reply (a trace line, a key-press callback) it executes
//! the requests that arrive meanwhile in the context of the blocked run.

use std::collections::{HashMap, VecDeque};
use std::io::{Read, Write};
use std::net::{Ipv4Addr, SocketAddr, TcpListener, TcpStream};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc::{channel, Receiver, Sender};
use std::sync::{Arc, Mutex, MutexGuard};

use serde_json::Value as Json;

use crate::commands::{self, EngineHost};
use crate::frame::{self, FrameDecoder};
use crate::message::{self, Message};
use crate::table::{CommandTable, ConnId, Dispatch, Evaluation, Implementation, MonitorStyle};
use crate::value::ActValue;

/// The errors of starting a server.
#[derive(Debug, thiserror::Error)]
pub enum ServeError {
    #[error("cannot listen on {addr}: {source}")]
    Bind {
        addr: String,
        source: std::io::Error,
    },
    #[error("cannot write the discovery file {path}: {source}")]
    Discovery {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("accepting a connection failed: {0}")]
    Accept(std::io::Error),
}

/// How to serve.
#[derive(Clone, Debug)]
pub struct ServerOptions {
    pub host: Ipv4Addr,
    /// The first port tried; 0 lets the system choose.
    pub port: u16,
    /// Try the following ports when `port` is taken (as the reference does).
    pub next_free_port: bool,
    /// Where relative model file names are resolved (the reference resolves
    /// them against its working directory).
    pub model_dir: PathBuf,
    /// The size limit of one incoming message.
    pub frame_limit: usize,
    /// Log connections and faults on standard error.
    pub log: bool,
}

impl Default for ServerOptions {
    fn default() -> Self {
        ServerOptions {
            host: Ipv4Addr::LOCALHOST,
            port: 2650,
            next_free_port: true,
            model_dir: PathBuf::from("."),
            frame_limit: frame::DEFAULT_LIMIT,
            log: true,
        }
    }
}

/// A connection as the other threads see it.
pub(crate) struct Conn {
    pub(crate) id: ConnId,
    peer: String,
    writer: Mutex<TcpStream>,
    /// Ids of the requests the server sends it, from 1 upwards.
    next_call: AtomicU64,
    /// Calls sent to it and not answered: where the reply goes.
    pending: Mutex<HashMap<u64, Sender<EngineMsg>>>,
}

impl Conn {
    pub(crate) fn send(&self, text: &str) -> std::io::Result<()> {
        let mut w = lock(&self.writer);
        w.write_all(&frame::encode(text))?;
        w.flush()
    }
}

/// A request for the engine thread.
pub(crate) struct Job {
    pub(crate) conn: Arc<Conn>,
    pub(crate) id: Json,
    pub(crate) command: String,
    pub(crate) model: Json,
    pub(crate) args: Vec<Json>,
}

pub(crate) enum EngineMsg {
    Job(Job),
    /// A client's reply to a call.
    Reply {
        conn: ConnId,
        id: u64,
        outcome: Result<Vec<Json>, String>,
    },
}

/// What every thread shares.
pub(crate) struct Hub {
    pub(crate) table: Mutex<CommandTable>,
    conns: Mutex<HashMap<ConnId, Arc<Conn>>>,
    engine_tx: Mutex<Sender<EngineMsg>>,
    inbox: Mutex<Receiver<EngineMsg>>,
    /// Jobs that arrived while the engine waited where it could not run
    /// them (inside a trace line): run after the current one.
    pub(crate) deferred: Mutex<VecDeque<Job>>,
    /// The current model's name, for the calls the engine makes.
    pub(crate) model_name: Mutex<Option<String>>,
    pub(crate) log: bool,
    /// The experiment windows the clients opened.
    pub(crate) agi: Mutex<commands::Agi>,
    /// The origin of `get-time`'s wall clock.
    pub(crate) started: std::time::Instant,
    /// The command calls clients scheduled as model events.
    pub(crate) calls: Mutex<commands::ScheduledCalls>,
}

/// How to treat a job that arrives while the engine waits for a reply.
pub(crate) enum Nested<'a, 'b> {
    /// Keep it for later (the engine is inside a trace write).
    Defer,
    /// Run it through the task context of the blocked run.
    Task(&'a mut actr_engine::TaskContext<'b>),
}

pub(crate) fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}

impl Hub {
    pub(crate) fn log(&self, what: std::fmt::Arguments<'_>) {
        if self.log {
            eprintln!("cognav serve: {what}");
        }
    }

    pub(crate) fn inbox(&self) -> &Mutex<Receiver<EngineMsg>> {
        &self.inbox
    }

    fn conn(&self, id: ConnId) -> Option<Arc<Conn>> {
        lock(&self.conns).get(&id).cloned()
    }

    pub(crate) fn current_model(&self) -> ActValue {
        lock(&self.model_name)
            .clone()
            .map_or(ActValue::Nil, ActValue::Name)
    }

    /// Send a call of a client's command; the reply goes to `reply_to`.
    fn send_call(
        &self,
        owner: ConnId,
        private: &str,
        model: ActValue,
        args: &[ActValue],
        reply_to: Sender<EngineMsg>,
    ) -> Result<(Arc<Conn>, u64), String> {
        let lost = || "Connection to command owner lost.".to_string();
        let conn = self.conn(owner).ok_or_else(lost)?;
        let id = conn.next_call.fetch_add(1, Ordering::SeqCst) + 1;
        let mut params = vec![ActValue::Str(private.to_string()), model];
        params.extend_from_slice(args);
        lock(&conn.pending).insert(id, reply_to);
        if conn.send(&message::encode_evaluate(&params, id)).is_err() {
            lock(&conn.pending).remove(&id);
            return Err(lost());
        }
        Ok((conn, id))
    }

    /// Call a client's command from the engine thread and wait for its
    /// reply, running (or deferring) the requests that arrive meanwhile.
    pub(crate) fn call_from_engine(
        self: &Arc<Self>,
        owner: ConnId,
        private: &str,
        model: ActValue,
        args: &[ActValue],
        nested: &mut Nested<'_, '_>,
    ) -> Result<Vec<Json>, String> {
        let tx = lock(&self.engine_tx).clone();
        let (conn, id) = self.send_call(owner, private, model, args, tx)?;
        loop {
            let msg = lock(&self.inbox).recv();
            match msg {
                Ok(EngineMsg::Reply {
                    conn: c,
                    id: i,
                    outcome,
                }) if c == conn.id && i == id => return outcome,
                Ok(EngineMsg::Reply { conn, id, .. }) => {
                    self.log(format_args!(
                        "dropped a reply from connection {conn} to call {id} nobody waits for"
                    ));
                }
                Ok(EngineMsg::Job(job)) => match nested {
                    Nested::Defer => lock(&self.deferred).push_back(job),
                    Nested::Task(tc) => commands::run_nested_job(self, tc, job),
                },
                Err(_) => return Err("Connection to command owner lost.".into()),
            }
        }
    }

    /// Call a client's command from another thread and wait.
    fn call_from_thread(
        &self,
        owner: ConnId,
        private: &str,
        model: ActValue,
        args: &[ActValue],
    ) -> Result<Vec<Json>, String> {
        let (tx, rx) = channel();
        self.send_call(owner, private, model, args, tx)?;
        match rx.recv() {
            Ok(EngineMsg::Reply { outcome, .. }) => outcome,
            _ => Err("Connection to command owner lost.".into()),
        }
    }

    /// Evaluate a signal (or run a command's simple monitors) from the
    /// engine thread: every simple monitor gets `args`.
    pub(crate) fn signal_from_engine(
        self: &Arc<Self>,
        signal: &str,
        args: &[ActValue],
        nested: &mut Nested<'_, '_>,
    ) -> usize {
        let monitors = self.client_monitors(signal);
        for (owner, private) in &monitors {
            if let Err(e) =
                self.call_from_engine(*owner, private, self.current_model(), args, nested)
            {
                self.log(format_args!("monitor {private} of {signal} failed: {e}"));
            }
        }
        monitors.len()
    }

    /// The client commands that simply monitor `signal`.
    fn client_monitors(&self, signal: &str) -> Vec<(ConnId, String)> {
        let table = lock(&self.table);
        table
            .monitors_of(signal, MonitorStyle::Simple)
            .iter()
            .filter_map(|m| match table.implementation(m) {
                Some(Implementation::Client { owner, private }) => Some((*owner, private.clone())),
                _ => None,
            })
            .collect()
    }

    /// Print on one of the four output signals; unmonitored output goes to
    /// the server's own standard output, as the reference echoes it.
    pub(crate) fn print(self: &Arc<Self>, signal: &str, text: &str, nested: &mut Nested<'_, '_>) {
        let args = [ActValue::Str(text.to_string())];
        if self.signal_from_engine(signal, &args, nested) == 0 && self.log {
            print!("{text}");
        }
    }

    /// A warning on warning-trace, as `print-warning` formats it.
    pub(crate) fn warn(self: &Arc<Self>, text: &str, nested: &mut Nested<'_, '_>) {
        self.print("warning-trace", &format!("#|Warning: {text} |#\n"), nested);
    }
}

/// A listening server.
pub struct Server {
    listener: TcpListener,
    hub: Arc<Hub>,
    next_conn: AtomicU64,
    frame_limit: usize,
}

impl Server {
    /// Listen (on `host:port`, or the next free port) and start the engine
    /// thread.
    pub fn bind(options: &ServerOptions) -> Result<Server, ServeError> {
        let listener = bind_listener(options)?;
        let (tx, rx) = channel();
        let hub = Arc::new(Hub {
            table: Mutex::new(commands::command_table()),
            conns: Mutex::new(HashMap::new()),
            engine_tx: Mutex::new(tx),
            inbox: Mutex::new(rx),
            deferred: Mutex::new(VecDeque::new()),
            model_name: Mutex::new(None),
            log: options.log,
            agi: Mutex::new(commands::Agi::default()),
            started: std::time::Instant::now(),
            calls: Mutex::new(commands::ScheduledCalls::default()),
        });
        let engine_hub = hub.clone();
        let model_dir = options.model_dir.clone();
        std::thread::Builder::new()
            .name("actr-engine".into())
            .spawn(move || EngineHost::new(engine_hub, model_dir).serve())
            .map_err(|source| ServeError::Bind {
                addr: "engine thread".into(),
                source,
            })?;
        Ok(Server {
            listener,
            hub,
            next_conn: AtomicU64::new(1),
            frame_limit: options.frame_limit,
        })
    }

    pub fn local_addr(&self) -> SocketAddr {
        self.listener
            .local_addr()
            .unwrap_or_else(|_| SocketAddr::from((Ipv4Addr::LOCALHOST, 0)))
    }

    /// Accept connections for ever, a thread each.
    pub fn serve(self) -> Result<(), ServeError> {
        for stream in self.listener.incoming() {
            let stream = match stream {
                Ok(s) => s,
                Err(e) => {
                    self.hub.log(format_args!("accept failed: {e}"));
                    continue;
                }
            };
            let id = self.next_conn.fetch_add(1, Ordering::SeqCst);
            let hub = self.hub.clone();
            let limit = self.frame_limit;
            let spawned = std::thread::Builder::new()
                .name(format!("actr-conn-{id}"))
                .spawn(move || serve_connection(hub, id, stream, limit));
            if let Err(e) = spawned {
                self.hub
                    .log(format_args!("cannot start a connection thread: {e}"));
            }
        }
        Ok(())
    }
}

fn bind_listener(options: &ServerOptions) -> Result<TcpListener, ServeError> {
    let tries = if options.next_free_port && options.port != 0 {
        100
    } else {
        1
    };
    let mut last = None;
    for i in 0..tries {
        let port = options.port.saturating_add(i);
        match TcpListener::bind((options.host, port)) {
            Ok(l) => return Ok(l),
            Err(e) => last = Some(e),
        }
    }
    Err(ServeError::Bind {
        addr: format!("{}:{}", options.host, options.port),
        source: last.unwrap_or_else(|| std::io::Error::other("no port tried")),
    })
}

/// The two files clients read to find the server (`~/act-r-address.txt`,
/// `~/act-r-port-num.txt`, no trailing newline); removed when dropped.
pub struct DiscoveryFiles {
    paths: Vec<PathBuf>,
}

impl DiscoveryFiles {
    pub fn write(dir: &Path, addr: SocketAddr) -> Result<DiscoveryFiles, ServeError> {
        let files = [
            (dir.join("act-r-address.txt"), addr.ip().to_string()),
            (dir.join("act-r-port-num.txt"), addr.port().to_string()),
        ];
        let mut written = DiscoveryFiles { paths: Vec::new() };
        for (path, text) in files {
            write_whole(&path, &text).map_err(|source| ServeError::Discovery {
                path: path.clone(),
                source,
            })?;
            written.paths.push(path);
        }
        Ok(written)
    }

    pub fn paths(&self) -> &[PathBuf] {
        &self.paths
    }
}

/// Write `text` beside `path` and rename it into place: a client that
/// polls for the file (as actr.py and the tests do) sees it whole or not at
/// all, never empty or cut short.
fn write_whole(path: &Path, text: &str) -> std::io::Result<()> {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = path.with_file_name(format!(".{name}.{}.tmp", std::process::id()));
    std::fs::write(&tmp, text)?;
    std::fs::rename(&tmp, path).inspect_err(|_| {
        let _ = std::fs::remove_file(&tmp);
    })
}

impl Drop for DiscoveryFiles {
    fn drop(&mut self) {
        for p in &self.paths {
            let _ = std::fs::remove_file(p);
        }
    }
}

fn serve_connection(hub: Arc<Hub>, id: ConnId, stream: TcpStream, limit: usize) {
    // Requests and replies are small and strictly alternate: no Nagle delay.
    let _ = stream.set_nodelay(true);
    let peer = stream
        .peer_addr()
        .map_or_else(|_| "?".into(), |a| a.to_string());
    let Ok(writer) = stream.try_clone() else {
        hub.log(format_args!(
            "connection {id} from {peer}: cannot clone the socket"
        ));
        return;
    };
    let conn = Arc::new(Conn {
        id,
        peer: peer.clone(),
        writer: Mutex::new(writer),
        next_call: AtomicU64::new(0),
        pending: Mutex::new(HashMap::new()),
    });
    lock(&hub.conns).insert(id, conn.clone());
    hub.log(format_args!("connection {id} from {peer}"));
    let mut decoder = FrameDecoder::new(limit);
    let mut reader = stream;
    let mut buf = vec![0u8; 64 * 1024];
    let why = loop {
        match reader.read(&mut buf) {
            Ok(0) => break "closed".to_string(),
            Ok(n) => decoder.push(&buf[..n]),
            Err(e) => break format!("read error: {e}"),
        }
        while let Some(frame) = decoder.next_frame() {
            match frame {
                Ok(text) => handle_frame(&hub, &conn, &text),
                Err(e) => hub.log(format_args!("connection {id}: {e}")),
            }
        }
    };
    hub.log(format_args!("connection {id} from {} {why}", conn.peer));
    lock(&hub.table).remove_connection(id);
    lock(&hub.conns).remove(&id);
    let pending: Vec<_> = lock(&conn.pending).drain().collect();
    for (call, tx) in pending {
        let _ = tx.send(EngineMsg::Reply {
            conn: id,
            id: call,
            outcome: Err("Connection to command owner lost.".into()),
        });
    }
}

fn handle_frame(hub: &Arc<Hub>, conn: &Arc<Conn>, text: &str) {
    let msg = match Message::parse(text) {
        Ok(m) => m,
        Err(e) => {
            hub.log(format_args!("connection {}: {e}", conn.id));
            // Answer what can be answered: a request whose id survived (a
            // malformed reply is only logged: nobody waits for an answer).
            if let Some(id) = Message::salvage_id(text).filter(|_| !is_reply_like(text)) {
                let _ = conn.send(&message::encode_error(&id, Some(&e.to_string())));
            }
            return;
        }
    };
    match msg {
        Message::Request { method, params, id } => {
            let dispatch = lock(&hub.table).dispatch(conn.id, &method, &params, text);
            match dispatch {
                Dispatch::Reply(r) => reply(conn, &id, r),
                Dispatch::Evaluate(e) => evaluate(hub, conn, id, e),
            }
        }
        Message::Reply { id, result, error } => {
            let waiter = id
                .as_u64()
                .and_then(|i| lock(&conn.pending).remove(&i).map(|t| (i, t)));
            match waiter {
                Some((call, tx)) => {
                    let _ = tx.send(EngineMsg::Reply {
                        conn: conn.id,
                        id: call,
                        outcome: message::reply_outcome(&result, &error),
                    });
                }
                None => hub.log(format_args!(
                    "connection {}: a reply to {id}, which no call waits for",
                    conn.id
                )),
            }
        }
    }
}

fn is_reply_like(text: &str) -> bool {
    matches!(serde_json::from_str::<Json>(text), Ok(Json::Object(o)) if o.contains_key("result"))
}

pub(crate) fn reply(conn: &Conn, id: &Json, r: Result<Vec<ActValue>, Option<String>>) {
    if id.is_null() {
        return;
    }
    let text = match &r {
        Ok(values) => message::encode_result(id, values),
        Err(m) => message::encode_error(id, m.as_deref()),
    };
    let _ = conn.send(&text);
}

fn evaluate(hub: &Arc<Hub>, conn: &Arc<Conn>, id: Json, e: Evaluation) {
    match e.implementation {
        Implementation::Builtin => {
            let job = Job {
                conn: conn.clone(),
                id,
                command: e.command,
                model: e.model,
                args: e.args,
            };
            let _ = lock(&hub.engine_tx).send(EngineMsg::Job(job));
        }
        // A client's command or a signal: the call waits for clients, so
        // it gets its own thread and this connection reads on.
        implementation => {
            let hub = hub.clone();
            let conn = conn.clone();
            std::thread::spawn(move || {
                let args: Vec<ActValue> = e.args.iter().map(ActValue::from_json).collect();
                let model = ActValue::from_json(&e.model);
                let result = match &implementation {
                    Implementation::Client { owner, private } => hub
                        .call_from_thread(*owner, private, model.clone(), &args)
                        .map(|v| v.iter().map(ActValue::from_json).collect())
                        .map_err(Some),
                    _ => Ok(vec![ActValue::True]),
                };
                for (owner, private) in hub.client_monitors(&e.command) {
                    if let Err(err) = hub.call_from_thread(owner, &private, model.clone(), &args) {
                        hub.log(format_args!(
                            "monitor {private} of {} failed: {err}",
                            e.command
                        ));
                    }
                }
                reply(&conn, &id, result);
            });
        }
    }
}
