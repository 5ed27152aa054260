//! Ctrl-C and SIGTERM: a flag the drivers poll between chunks of simulation, so a run
//! stops at the next step and still flushes what it has written.

use std::sync::OnceLock;
use std::sync::atomic::{AtomicBool, Ordering};

static INTERRUPTED: AtomicBool = AtomicBool::new(false);
static INSTALLED: OnceLock<bool> = OnceLock::new();

/// Installs the handler once (later calls do nothing). Returns false if the platform
/// refused it, in which case the default behaviour (immediate exit) stays.
pub fn install() -> bool {
    *INSTALLED.get_or_init(|| ctrlc::set_handler(|| INTERRUPTED.store(true, Ordering::SeqCst)).is_ok())
}

/// Whether an interrupt has arrived.
pub fn requested() -> bool {
    INTERRUPTED.load(Ordering::Relaxed)
}
