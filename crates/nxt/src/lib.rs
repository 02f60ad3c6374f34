//! nxt: not yet written.
