//! The errors of the protocol layer.

/// Why a frame or a message could not be used. None of these closes a
/// connection: the server logs them, answers what it can and reads on.
#[derive(Debug, thiserror::Error, PartialEq, Eq)]
pub enum ProtocolError {
    #[error(
        "message longer than the limit of {limit} bytes (discarded up to its 0x04 terminator)"
    )]
    TooLarge { limit: usize },
    #[error("message is not valid UTF-8")]
    InvalidUtf8,
    #[error("message is not valid JSON: {0}")]
    InvalidJson(String),
    #[error("message is not a JSON object with exactly the members method/params/id or result/error/id: {0}")]
    BadShape(String),
}
