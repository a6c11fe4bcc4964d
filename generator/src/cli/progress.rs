//! A spinner on stderr for long set recursions, shown only when stderr is a terminal
//! (so pipes, files and CI logs stay clean).

use std::io::IsTerminal;
use std::sync::OnceLock;
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressStyle};

use crate::sets::{Observer, Silent};

/// Shows `what`, the iteration and the row count once a recursion has run for longer
/// than [`QUIET_PERIOD`].
pub struct Spinner {
    bar: OnceLock<ProgressBar>,
    started: Instant,
}

/// Recursions that finish within this time show nothing.
const QUIET_PERIOD: Duration = Duration::from_millis(500);

impl Spinner {
    pub fn new() -> Self {
        Spinner {
            bar: OnceLock::new(),
            started: Instant::now(),
        }
    }
}

impl Observer for Spinner {
    fn iteration(&self, what: &str, iteration: usize, rows: usize) {
        if self.bar.get().is_none() && self.started.elapsed() >= QUIET_PERIOD {
            self.bar.get_or_init(|| {
                let bar = ProgressBar::new_spinner();
                if let Ok(style) = ProgressStyle::with_template("{spinner} {elapsed} {msg}") {
                    bar.set_style(style);
                }
                bar
            });
        }
        if let Some(bar) = self.bar.get() {
            bar.set_message(format!("{what}: iteration {iteration}, {rows} rows"));
            bar.tick();
        }
    }
}

impl Drop for Spinner {
    fn drop(&mut self) {
        if let Some(bar) = self.bar.get() {
            bar.finish_and_clear();
        }
    }
}

/// The observer the CLI uses: a spinner on a terminal, nothing otherwise.
pub fn observer() -> Box<dyn Observer> {
    if std::io::stderr().is_terminal() {
        Box::new(Spinner::new())
    } else {
        Box::new(Silent)
    }
}
