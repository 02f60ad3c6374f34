//! The paper's evaluation, replicated: the four environments × the three
//! strategies × many simulated subjects, each for 4000 s of ACT-R time;
//! the paper's measures; a report with plots and the raw data.
//!
//! * [`settings`] — what a replication is ([`ReplicateConfig`]), compared
//!   as a whole on resume and merge.
//! * [`record`] — what one subject produced (one JSON line each).
//! * [`store`] — the folder's files: append-only `subjects.jsonl` with
//!   recovery of a torn last line, the lock, the sessions.
//! * [`runner`] — running subjects on all cores, deterministically for a
//!   base seed, resumable, shardable.
//! * [`measures`] — the paper's measures.
//! * [`report`] — the report folder: `index.html` with SVG plots,
//!   `runs.csv`, `summary.json`.
//! * [`human`] — optional human data to compare with.

pub mod claims;
pub mod human;
pub mod measures;
pub mod record;
pub mod report;
pub mod runner;
pub mod settings;
pub mod store;

pub use measures::{summarize, Summary};
pub use record::{RunRow, SubjectRecord};
pub use runner::{Job, ReplicateError, Replication};
pub use settings::ReplicateConfig;
