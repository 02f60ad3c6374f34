//! ACT-R 7's remote interface ("the dispatcher"): the JSON protocol over TCP
//! that ACT-R's Python, R, Java, MATLAB, Node and Tcl clients speak
//! (`docs/remote.md`, the specification `actr-remote.md`).
//!
//! API boundary:
//! * the pure protocol layer, tested without sockets: [`frame`] (messages
//!   ended by 0x04, a size limit), [`message`] (requests, replies, the
//!   reference's spacing), [`value`] (JSON ⇄ ACT-R values), [`table`] (the
//!   dispatcher methods over the global command table), [`stats`];
//! * [`Server`]: serves connections over TCP, evaluating ACT-R commands
//!   over the engine's public API (`actr_engine::Engine`, its task API).
//!   The engine does not know it is served.

pub mod error;
pub mod frame;
pub mod message;
pub mod stats;
pub mod table;
pub mod value;

mod commands;
mod server;

pub use error::ProtocolError;
pub use server::{DiscoveryFiles, ServeError, Server, ServerOptions};
pub use value::ActValue;
