//! TEMPORARY: the serial line parser is being written in parallel.
