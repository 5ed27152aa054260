//! Terminal input off the UI thread, and noticing a terminal that went away.
//!
//! crossterm's event reader spins forever once its terminal returns end-of-file (a closed
//! pty): read on a thread of its own, the frame loop never blocks on it, and a hung-up
//! terminal is noticed with a poll for POLLHUP on stdin, so the console still flushes its
//! recording and journal and exits.

use std::sync::mpsc::{Receiver, RecvTimeoutError, SyncSender, sync_channel};
use std::time::Duration;

use ratatui::crossterm::event::{self, Event};

/// Terminal events from a reader thread.
pub struct Input {
    events: Receiver<Event>,
    disconnected: bool,
}

impl Input {
    pub fn spawn() -> Self {
        let (sender, events) = sync_channel(256);
        // Detached: it ends with the process (it may be blocked in a read).
        let _ = std::thread::Builder::new().name("terminal input".into()).spawn(move || read_events(&sender));
        Self { events, disconnected: false }
    }

    /// The next event, waiting at most `timeout`.
    pub fn next(&mut self, timeout: Duration) -> Option<Event> {
        match self.events.recv_timeout(timeout) {
            Ok(event) => Some(event),
            Err(RecvTimeoutError::Timeout) => None,
            Err(RecvTimeoutError::Disconnected) => {
                self.disconnected = true;
                None
            }
        }
    }

    /// Whether the reader stopped (the terminal failed).
    pub fn disconnected(&self) -> bool {
        self.disconnected
    }
}

fn read_events(sender: &SyncSender<Event>) {
    while let Ok(event) = event::read() {
        if sender.send(event).is_err() {
            return;
        }
    }
}

/// Whether stdin's terminal has hung up (its pty closed).
#[cfg(unix)]
pub fn hung_up() -> bool {
    let mut fd = libc::pollfd { fd: libc::STDIN_FILENO, events: libc::POLLIN, revents: 0 };
    // SAFETY: one valid pollfd, zero timeout; poll only writes `revents`.
    let ready = unsafe { libc::poll(&mut fd, 1, 0) };
    ready > 0 && fd.revents & (libc::POLLHUP | libc::POLLERR | libc::POLLNVAL) != 0
}

#[cfg(not(unix))]
pub fn hung_up() -> bool {
    false
}
