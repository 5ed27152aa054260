//! Writing to the user: messages on stderr and results on stdout, neither of which may
//! panic when the reader has gone away.

use std::io::Write;

use super::Failure;

/// Tells the user something on stderr, prefixed `descent: `. A stderr that cannot be
/// written (a closed terminal) leaves nobody to tell, so the error is dropped.
pub fn say(text: &str) {
    let mut err = std::io::stderr().lock();
    if writeln!(err, "descent: {text}").is_err() {
        // Nowhere left to report it.
    }
}

/// Writes `text` to stdout. A reader that went away (`descent sim … | head`) is not an
/// error; any other write failure is a failure of the run's output (exit 3).
pub fn print(text: &str) -> Result<(), Failure> {
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        Err(e) => Err(Failure::running(anyhow::Error::new(e).context("writing to stdout"))),
    }
}

/// How much of a peer's or a file's text a message quotes.
pub const SHOWN_CHARS: usize = 80;

/// Text from outside (a peer's message, a name it gave) as a message may show it: control
/// characters escaped, at most [`SHOWN_CHARS`] characters, `…` when cut.
pub fn shown(text: &str) -> String {
    let escaped: String = text
        .chars()
        .flat_map(|c| if c.is_control() { c.escape_debug().collect::<Vec<_>>() } else { vec![c] })
        .collect();
    if escaped.chars().count() > SHOWN_CHARS {
        let mut cut: String = escaped.chars().take(SHOWN_CHARS).collect();
        cut.push('…');
        cut
    } else {
        escaped
    }
}
