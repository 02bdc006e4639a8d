//! Progress reporting for long library work (sweeps, run-ups, fits) without printing from the
//! library: the caller passes something that implements [`Progress`]. The CLI passes an
//! `indicatif::ProgressBar` (feature `cli`), which is hidden when stderr is not a terminal.

/// Receives progress increments; must be shareable across rayon threads.
pub trait Progress: Sync {
    /// `n` more units of work are done.
    fn inc(&self, n: u64);
}

/// Reports nothing.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoProgress;

impl Progress for NoProgress {
    fn inc(&self, _n: u64) {}
}

#[cfg(feature = "cli")]
impl Progress for indicatif::ProgressBar {
    fn inc(&self, n: u64) {
        indicatif::ProgressBar::inc(self, n);
    }
}
