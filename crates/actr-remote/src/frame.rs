//! Framing: each message is UTF-8 JSON text followed by the byte 0x04.
//! A pure decoder (bytes in, frames out), so it is tested without sockets.

use crate::error::ProtocolError;

/// The terminator of every message.
pub const EOT: u8 = 0x04;

/// The default size limit of one message (a task's biggest messages, a
/// permuted list or a long trace line, are a few KB).
pub const DEFAULT_LIMIT: usize = 8 * 1024 * 1024;

/// Collects bytes and yields the messages between terminators.
#[derive(Debug)]
pub struct FrameDecoder {
    buf: Vec<u8>,
    limit: usize,
    /// Inside an oversized message: its bytes are dropped until its
    /// terminator.
    skipping: bool,
    /// Bytes of `buf` already known to hold no terminator.
    scanned: usize,
}

impl Default for FrameDecoder {
    fn default() -> Self {
        FrameDecoder::new(DEFAULT_LIMIT)
    }
}

impl FrameDecoder {
    pub fn new(limit: usize) -> FrameDecoder {
        FrameDecoder {
            buf: Vec::new(),
            limit,
            skipping: false,
            scanned: 0,
        }
    }

    /// Add bytes as they arrived from the stream.
    pub fn push(&mut self, bytes: &[u8]) {
        self.buf.extend_from_slice(bytes);
    }

    /// The next complete message, trimmed of surrounding whitespace (the
    /// Tcl client sends a newline after each terminator); `None` until one
    /// is complete. An oversized message is reported once, as soon as it
    /// passes the limit, and its bytes are discarded up to its terminator.
    pub fn next_frame(&mut self) -> Option<Result<String, ProtocolError>> {
        loop {
            let found = self.buf[self.scanned..].iter().position(|&b| b == EOT);
            let Some(end) = found.map(|i| i + self.scanned) else {
                self.scanned = self.buf.len();
                if self.skipping {
                    self.buf.clear();
                    self.scanned = 0;
                } else if self.buf.len() > self.limit {
                    self.buf.clear();
                    self.scanned = 0;
                    self.skipping = true;
                    return Some(Err(ProtocolError::TooLarge { limit: self.limit }));
                }
                return None;
            };
            let frame: Vec<u8> = self.buf.drain(..=end).take(end).collect();
            self.scanned = 0;
            if std::mem::take(&mut self.skipping) {
                continue;
            }
            if frame.len() > self.limit {
                return Some(Err(ProtocolError::TooLarge { limit: self.limit }));
            }
            let Ok(text) = String::from_utf8(frame) else {
                return Some(Err(ProtocolError::InvalidUtf8));
            };
            let text = text.trim();
            if text.is_empty() {
                continue;
            }
            return Some(Ok(text.to_string()));
        }
    }
}

/// A message ready to write: the text and its terminator.
pub fn encode(text: &str) -> Vec<u8> {
    let mut out = Vec::with_capacity(text.len() + 1);
    out.extend_from_slice(text.as_bytes());
    out.push(EOT);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn split_and_joined_messages() {
        let mut d = FrameDecoder::default();
        d.push(b"{\"a\":");
        assert_eq!(d.next_frame(), None);
        d.push(b"1}\x04\n{\"b\":2}\x04{\"c\"");
        assert_eq!(d.next_frame(), Some(Ok("{\"a\":1}".into())));
        assert_eq!(d.next_frame(), Some(Ok("{\"b\":2}".into())));
        assert_eq!(d.next_frame(), None);
        d.push(b":3}\x04");
        assert_eq!(d.next_frame(), Some(Ok("{\"c\":3}".into())));
    }

    #[test]
    fn whitespace_only_frames_are_skipped() {
        let mut d = FrameDecoder::default();
        d.push(b"\n\x04  \x04 {} \x04");
        assert_eq!(d.next_frame(), Some(Ok("{}".into())));
        assert_eq!(d.next_frame(), None);
    }

    #[test]
    fn oversized_message_is_reported_once_and_skipped() {
        let mut d = FrameDecoder::new(10);
        d.push(&[b'x'; 8]);
        assert_eq!(d.next_frame(), None);
        d.push(&[b'x'; 8]);
        assert_eq!(
            d.next_frame(),
            Some(Err(ProtocolError::TooLarge { limit: 10 }))
        );
        d.push(&[b'x'; 100]);
        assert_eq!(d.next_frame(), None);
        d.push(b"xx\x04{}\x04");
        assert_eq!(d.next_frame(), Some(Ok("{}".into())));
    }

    #[test]
    fn hundred_megabytes_stay_bounded() {
        let mut d = FrameDecoder::default();
        let chunk = vec![b'a'; 1 << 20];
        let mut errors = 0;
        for _ in 0..100 {
            d.push(&chunk);
            while let Some(f) = d.next_frame() {
                assert!(f.is_err());
                errors += 1;
            }
            assert!(d.buf.len() <= DEFAULT_LIMIT + chunk.len());
        }
        assert_eq!(errors, 1);
    }

    #[test]
    fn invalid_utf8() {
        let mut d = FrameDecoder::default();
        d.push(b"\xff\xfe\x04");
        assert_eq!(d.next_frame(), Some(Err(ProtocolError::InvalidUtf8)));
    }

    #[test]
    fn encode_appends_terminator() {
        assert_eq!(encode("{}"), b"{}\x04");
    }
}
