//! A progress bar on stderr, only when a person is watching it.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::sync::atomic::{AtomicU64, Ordering};

/// Render progress: a bar when stderr is a terminal, nothing otherwise (so logs and
/// pipes stay clean).
pub struct Progress {
    bar: Option<ProgressBar>,
    /// Workers report out of order; the bar only ever moves forward.
    furthest: AtomicU64,
}

impl Progress {
    /// A bar counting pixels, or a silent one when stderr is not a terminal.
    pub fn for_stderr() -> Progress {
        let bar = std::io::stderr().is_terminal().then(|| {
            let style = ProgressStyle::with_template(
                "{spinner} [{elapsed_precise}] {wide_bar} {percent:>3}%  ETA {eta}",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar());
            ProgressBar::with_draw_target(None, ProgressDrawTarget::stderr()).with_style(style)
        });
        Progress { bar, furthest: AtomicU64::new(0) }
    }

    /// Records `done` of `total` pixels; called from worker threads.
    pub fn update(&self, done: u64, total: u64) {
        let Some(bar) = &self.bar else { return };
        if self.furthest.fetch_max(done, Ordering::Relaxed) <= done {
            bar.set_length(total);
            bar.set_position(done);
        }
    }

    /// Removes the bar so the summary line stands alone.
    pub fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}
