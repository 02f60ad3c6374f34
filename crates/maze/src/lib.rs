//! maze: not yet written.
