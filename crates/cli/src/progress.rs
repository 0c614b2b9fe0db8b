//! The sweep's progress bar (indicatif) on stderr: drawn only when the `roverdyn` binary asked
//! for it ([`enable`]) and stderr is a terminal, so library callers (the Python bindings) and
//! redirected runs see nothing but the final summary.

use std::io::IsTerminal;
use std::sync::atomic::{AtomicBool, Ordering};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

static ENABLED: AtomicBool = AtomicBool::new(false);

/// Lets long commands draw a progress bar on a terminal's stderr (the binary calls this).
pub fn enable() {
    ENABLED.store(true, Ordering::Relaxed);
}

/// A bar over `total` rows with the rate and the time left, or `None` (not enabled, stderr
/// not a terminal, or nothing to do).
pub(crate) fn bar(total: u64) -> Option<ProgressBar> {
    if !ENABLED.load(Ordering::Relaxed) || !std::io::stderr().is_terminal() || total == 0 {
        return None;
    }
    let style = ProgressStyle::with_template(
        "{bar:40} {human_pos}/{human_len} variants  {per_sec:0}  {elapsed} elapsed, ETA {eta}",
    )
    .ok()?;
    Some(ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr()).with_style(style))
}
