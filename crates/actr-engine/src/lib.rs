//! actr-engine: not yet written.
