//! actr-reader: not yet written.
