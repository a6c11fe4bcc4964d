//! Progress of the set recursions, for a progress display on long computations.

/// Receives one call per iteration of a set recursion.
pub trait Observer {
    /// `what` (e.g. "Ω_s"), the iteration index and the row count of the current set.
    fn iteration(&mut self, what: &str, iteration: usize, rows: usize);
}

/// An observer that ignores everything.
pub struct Silent;

impl Observer for Silent {
    fn iteration(&mut self, _what: &str, _iteration: usize, _rows: usize) {}
}
