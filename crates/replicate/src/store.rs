//! The files of a replication folder that hold results: `subjects.jsonl`
//! (one finished subject per line, only ever appended to), the settings
//! (`replication.json`), the sessions that computed them
//! (`sessions.jsonl`) and the lock (`.lock`) that keeps a second process
//! out.
//!
//! Nothing here ever truncates a file that holds a finished subject: a
//! resume cuts off only a torn last fragment (a write cut short by a kill),
//! so a kill at any moment leaves every record that was complete.

use std::collections::HashMap;
use std::fs::{File, OpenOptions};
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::record::SubjectRecord;
use crate::runner::{io, ReplicateError};

/// The file of finished subjects in an output folder.
pub fn subjects_file(out: &Path) -> PathBuf {
    out.join("subjects.jsonl")
}

/// The settings of the replication in an output folder.
pub fn config_file(out: &Path) -> PathBuf {
    out.join("replication.json")
}

/// What each run of `replicate` on the folder computed.
pub fn sessions_file(out: &Path) -> PathBuf {
    out.join("sessions.jsonl")
}

fn lock_file(out: &Path) -> PathBuf {
    out.join(".lock")
}

/// Files larger than this are not a replication's (1 200 000 subjects at
/// a few KB): refused rather than read into memory.
const MAX_FILE_BYTES: u64 = 4 << 30;

/// An exclusive lock on an output folder, held while it lives (an OS
/// lock: released when the process ends, however it ends).
#[derive(Debug)]
pub struct OutLock {
    _file: File,
}

impl OutLock {
    /// Take the folder's lock, or say which process holds it.
    pub fn acquire(out: &Path) -> Result<OutLock, ReplicateError> {
        std::fs::create_dir_all(out).map_err(io(out))?;
        let path = lock_file(out);
        let mut file = OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(&path)
            .map_err(io(&path))?;
        match file.try_lock() {
            Ok(()) => {}
            Err(std::fs::TryLockError::WouldBlock) => {
                let mut holder = String::new();
                let _ = file.read_to_string(&mut holder);
                let holder = holder.trim();
                return Err(ReplicateError::Locked {
                    path: out.display().to_string(),
                    holder: if holder.is_empty() {
                        "another process".into()
                    } else {
                        format!("process {holder}")
                    },
                });
            }
            Err(std::fs::TryLockError::Error(e)) => return Err(io(&path)(e)),
        }
        // Who holds it, for the message of the next one.
        file.set_len(0).map_err(io(&path))?;
        write!(file, "{}", std::process::id()).map_err(io(&path))?;
        Ok(OutLock { _file: file })
    }
}

/// Read a file that must be a regular file of bounded size (not a
/// device, not a pipe); `None` when it does not exist.
pub(crate) fn read_bounded(path: &Path) -> Result<Option<Vec<u8>>, ReplicateError> {
    let mut file = match File::open(path) {
        Ok(f) => f,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(io(path)(e)),
    };
    let meta = file.metadata().map_err(io(path))?;
    if !meta.is_file() || meta.len() > MAX_FILE_BYTES {
        return Err(ReplicateError::Data {
            path: path.display().to_string(),
            message: format!("not a regular file of at most {} GB", MAX_FILE_BYTES >> 30),
        });
    }
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    file.read_to_end(&mut bytes).map_err(io(path))?;
    Ok(Some(bytes))
}

/// The records of a `subjects.jsonl`, and where its intact part ends.
#[derive(Debug, Default)]
pub struct Recovered {
    /// Each subject once, in the order of the file.
    pub records: Vec<SubjectRecord>,
    /// The length of the part made of whole lines.
    pub intact_len: u64,
    /// A last fragment without its newline was dropped (a kill cut the
    /// write short); it is run again.
    pub torn: bool,
    /// Lines that repeated a subject with the same record, merged.
    pub duplicates: usize,
}

/// Parse `subjects.jsonl`. A last fragment without a newline is a write
/// cut short; every other line must be a record. A subject that appears
/// twice with the same record counts once; with different records, the
/// file is refused (it mixes two replications).
pub fn parse_subjects(bytes: &[u8], path: &Path) -> Result<Recovered, ReplicateError> {
    let mut out = Recovered::default();
    let mut seen: HashMap<(String, String, usize), usize> = HashMap::new();
    let mut pos = 0usize;
    let mut line_no = 0usize;
    while pos < bytes.len() {
        line_no += 1;
        let (line, next, whole) = match bytes[pos..].iter().position(|&b| b == b'\n') {
            Some(k) => (&bytes[pos..pos + k], pos + k + 1, true),
            None => (&bytes[pos..], bytes.len(), false),
        };
        let text = String::from_utf8_lossy(line);
        if text.trim().is_empty() {
            if whole {
                out.intact_len = next as u64;
            }
            pos = next;
            continue;
        }
        let record = match serde_json::from_str::<SubjectRecord>(&text) {
            Ok(r) => r,
            Err(_) if !whole => {
                out.torn = true;
                break;
            }
            Err(e) => {
                return Err(ReplicateError::Data {
                    path: format!("{}:{line_no}", path.display()),
                    message: format!("not a subject record: {e}"),
                })
            }
        };
        if !whole {
            // Complete but for its newline: keep it, the newline is
            // written before the next record.
            out.torn = true;
        }
        match seen.get(&record.key()) {
            Some(&i) if out.records[i] == record => out.duplicates += 1,
            Some(_) => {
                return Err(ReplicateError::Data {
                    path: format!("{}:{line_no}", path.display()),
                    message: format!(
                        "subject {}/{}/{} appears twice with different results (two replications mixed)",
                        record.env, record.strategy, record.subject
                    ),
                })
            }
            None => {
                seen.insert(record.key(), out.records.len());
                out.records.push(record);
            }
        }
        if whole {
            out.intact_len = next as u64;
        }
        pos = next;
    }
    Ok(out)
}

/// Read the subjects finished so far (a line cut off by a kill is
/// ignored; it will be run again; a subject repeated with the same record
/// counts once).
pub fn read_subjects(path: &Path) -> Result<Vec<SubjectRecord>, ReplicateError> {
    Ok(match read_bounded(path)? {
        Some(bytes) => parse_subjects(&bytes, path)?.records,
        None => Vec::new(),
    })
}

/// `subjects.jsonl` opened for appending after its intact part, with the
/// records it holds.
pub struct SubjectsFile {
    pub path: PathBuf,
    pub file: File,
    pub recovered: Recovered,
}

impl SubjectsFile {
    /// Open (or create) the file, read what it holds, and cut off a torn
    /// last fragment so that the next record starts on a line of its own.
    pub fn open(out: &Path) -> Result<SubjectsFile, ReplicateError> {
        let path = subjects_file(out);
        let recovered = match read_bounded(&path)? {
            Some(bytes) => parse_subjects(&bytes, &path)?,
            None => Recovered::default(),
        };
        let mut file = OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(&path)
            .map_err(io(&path))?;
        if recovered.torn {
            // A complete record missing only its newline is kept (the
            // newline is added); a broken fragment is cut off. Only the
            // fragment after the last newline is ever removed.
            let tail_is_record = {
                let mut f = File::open(&path).map_err(io(&path))?;
                f.seek(SeekFrom::Start(recovered.intact_len))
                    .map_err(io(&path))?;
                let mut tail = Vec::new();
                f.read_to_end(&mut tail).map_err(io(&path))?;
                serde_json::from_slice::<SubjectRecord>(&tail).is_ok()
            };
            if tail_is_record {
                file.seek(SeekFrom::End(0)).map_err(io(&path))?;
                file.write_all(b"\n").map_err(io(&path))?;
            } else {
                file.set_len(recovered.intact_len).map_err(io(&path))?;
            }
        }
        file.seek(SeekFrom::End(0)).map_err(io(&path))?;
        Ok(SubjectsFile {
            path,
            file,
            recovered,
        })
    }
}

/// Append one record as one line, in one write: a kill leaves either the
/// whole line or a fragment without a newline, which the next open drops.
pub fn append_record(sink: &mut dyn Write, record: &SubjectRecord) -> std::io::Result<()> {
    let mut line = serde_json::to_vec(record).map_err(std::io::Error::other)?;
    line.push(b'\n');
    sink.write_all(&line)?;
    sink.flush()
}

/// One run of `replicate` on a folder: what it computed and how long it
/// took.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Session {
    /// Subjects computed by this session.
    pub subjects_run: usize,
    /// Subjects it found already finished in the folder.
    pub subjects_found: usize,
    pub wall_s: f64,
    pub threads: usize,
}

/// Append a session to the folder's `sessions.jsonl`.
pub fn append_session(out: &Path, session: &Session) -> Result<(), ReplicateError> {
    let path = sessions_file(out);
    let mut f = OpenOptions::new()
        .create(true)
        .append(true)
        .open(&path)
        .map_err(io(&path))?;
    let mut line = serde_json::to_vec(session).map_err(|e| ReplicateError::Data {
        path: path.display().to_string(),
        message: e.to_string(),
    })?;
    line.push(b'\n');
    f.write_all(&line).map_err(io(&path))
}

/// The sessions recorded in a folder (a torn or unreadable line is
/// skipped: these are facts for the report, not results).
pub fn read_sessions(out: &Path) -> Vec<Session> {
    let path = sessions_file(out);
    match read_bounded(&path) {
        Ok(Some(bytes)) => String::from_utf8_lossy(&bytes)
            .lines()
            .filter_map(|l| serde_json::from_str(l).ok())
            .collect(),
        _ => Vec::new(),
    }
}

/// A folder whose records a report holds, with the sessions that
/// computed them (a merged report has one per shard).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Source {
    pub dir: String,
    pub shard: Option<(usize, usize)>,
    /// The subjects it contributed.
    pub subjects: usize,
    pub sessions: Vec<Session>,
}

impl Source {
    /// The wall-clock time its sessions spent computing.
    pub fn wall_s(&self) -> f64 {
        self.sessions.iter().map(|s| s.wall_s).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rec(subject: usize, seed: u64) -> SubjectRecord {
        SubjectRecord {
            env: "maze1-edge".into(),
            strategy: "gaussian".into(),
            subject,
            seed,
            runs: vec![],
            decisions: 0,
            perimeter_decisions: 0,
            explore_decisions: 0,
            exploit_decisions: 0,
            explore_choice_decisions: 0,
            explore_perimeter_decisions: 0,
            first_run_perimeter: None,
            visits: vec![],
            width: 0,
            height: 0,
            firings: 0,
        }
    }

    fn line(r: &SubjectRecord) -> String {
        serde_json::to_string(r).unwrap() + "\n"
    }

    #[test]
    fn a_torn_last_line_is_dropped_and_identical_duplicates_merged() {
        let p = Path::new("s.jsonl");
        let (a, b) = (rec(0, 1), rec(1, 2));
        let full = line(&a) + &line(&b) + &line(&a);
        let torn = full.clone() + &line(&b)[..10];
        let r = parse_subjects(torn.as_bytes(), p).unwrap();
        assert_eq!(r.records, vec![a.clone(), b.clone()]);
        assert_eq!(r.duplicates, 1);
        assert!(r.torn);
        assert_eq!(r.intact_len, full.len() as u64);
        // The same subject with another result: refused, naming the line.
        let mixed = line(&a) + &line(&rec(0, 7));
        let e = parse_subjects(mixed.as_bytes(), p).unwrap_err().to_string();
        assert!(e.contains("s.jsonl:2") && e.contains("twice"), "{e}");
        // Garbage in the middle is an error, not silently skipped.
        let bad = line(&a) + "garbage\n" + &line(&b);
        assert!(parse_subjects(bad.as_bytes(), p).is_err());
    }

    #[test]
    fn open_cuts_only_the_torn_fragment() {
        let d = std::env::temp_dir().join(format!("cognav-store-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        let (a, b) = (rec(0, 1), rec(1, 2));
        let p = subjects_file(&d);
        std::fs::write(&p, line(&a) + &line(&b)[..7]).unwrap();
        let mut f = SubjectsFile::open(&d).unwrap();
        assert_eq!(f.recovered.records, vec![a.clone()]);
        append_record(&mut f.file, &b).unwrap();
        drop(f);
        assert_eq!(std::fs::read_to_string(&p).unwrap(), line(&a) + &line(&b));
        // A whole record missing only its newline is kept.
        std::fs::write(&p, line(&a) + line(&b).trim_end()).unwrap();
        let f = SubjectsFile::open(&d).unwrap();
        assert_eq!(f.recovered.records, vec![a.clone(), b.clone()]);
        drop(f);
        assert_eq!(std::fs::read_to_string(&p).unwrap(), line(&a) + &line(&b));
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn a_second_lock_names_the_holder() {
        let d = std::env::temp_dir().join(format!("cognav-lock-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        let held = OutLock::acquire(&d).unwrap();
        let e = OutLock::acquire(&d).unwrap_err().to_string();
        assert!(
            e.contains(&format!("process {}", std::process::id())),
            "{e}"
        );
        drop(held);
        assert!(OutLock::acquire(&d).is_ok(), "released when dropped");
        std::fs::remove_dir_all(&d).unwrap();
    }
}
