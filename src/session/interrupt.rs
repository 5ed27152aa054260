//! Ctrl-C, SIGTERM, SIGHUP and SIGQUIT: a flag the flight driver polls between chunks of
//! simulation, so a run stops at the next step and still flushes what it has written.

use std::sync::OnceLock;
use std::sync::atomic::{AtomicBool, Ordering};

static INTERRUPTED: AtomicBool = AtomicBool::new(false);
static INSTALLED: OnceLock<bool> = OnceLock::new();

/// Installs the handlers once (later calls do nothing). Returns false if the platform
/// refused them, in which case the default behaviour (immediate exit) stays.
pub fn install() -> bool {
    *INSTALLED.get_or_init(|| {
        let ctrlc = ctrlc::set_handler(|| INTERRUPTED.store(true, Ordering::SeqCst)).is_ok();
        ctrlc && install_quit_handler()
    })
}

/// SIGQUIT (Ctrl-\) would dump core and lose the outputs; it stops the run like SIGTERM.
fn install_quit_handler() -> bool {
    extern "C" fn on_quit(_signal: libc::c_int) {
        // An atomic store is async-signal-safe.
        INTERRUPTED.store(true, Ordering::SeqCst);
    }
    let handler = on_quit as extern "C" fn(libc::c_int) as libc::sighandler_t;
    // SAFETY: the handler only stores to an atomic, which is allowed in a signal handler.
    unsafe { libc::signal(libc::SIGQUIT, handler) != libc::SIG_ERR }
}

/// Whether an interrupt has arrived.
pub fn requested() -> bool {
    INTERRUPTED.load(Ordering::Relaxed)
}

/// What a flight polls to know it must stop: the process's signals, or nothing (tests,
/// re-flown runs that must finish).
#[derive(Clone, Copy, Debug)]
pub struct Interrupt {
    signals: bool,
}

impl Interrupt {
    /// Ctrl-C / SIGTERM (installs the handler).
    pub fn signals() -> Self {
        install();
        Self { signals: true }
    }

    /// Never interrupted.
    pub fn never() -> Self {
        Self { signals: false }
    }

    pub fn requested(&self) -> bool {
        self.signals && requested()
    }
}
