//! The framing every protocol of descent shares (docs/protocols.md): newline-delimited JSON,
//! one object per line of at most 1 MiB, a `type` field. Lines are read with a deadline and
//! an interrupt, waiting with `poll` on the stream itself (no reader thread, so a round trip
//! costs two system calls a side), and a line over the bound is refused before it is kept.

use std::io::{self, Read, Write};
use std::os::fd::AsRawFd;
use std::time::{Duration, Instant};

use super::interrupt::Interrupt;

/// The longest line a peer may send (bytes, the newline excluded).
pub const MAX_LINE_BYTES: usize = 1 << 20;

/// How often a wait looks at the interrupt.
const POLL_SLICE: Duration = Duration::from_millis(50);

/// Why no line came.
#[derive(Debug, thiserror::Error)]
pub enum WireError {
    #[error("no answer within {0:.3} s")]
    Timeout(f64),
    #[error("the peer closed its output")]
    Closed,
    #[error("a line longer than 1 MiB")]
    TooLong,
    #[error("interrupted")]
    Interrupted,
    #[error("not JSON: {0}")]
    Malformed(String),
    #[error("{0}")]
    Io(#[from] io::Error),
}

/// Lines from a stream, at most [`MAX_LINE_BYTES`] each.
pub struct LineReader<R> {
    stream: R,
    buffer: Vec<u8>,
    /// Bytes of `buffer` already handed out as lines.
    taken: usize,
}

impl<R: Read + AsRawFd> LineReader<R> {
    pub fn new(stream: R) -> Self {
        Self { stream, buffer: Vec::with_capacity(4096), taken: 0 }
    }

    /// The next line (without its newline), waiting until `deadline` at the latest; an
    /// interrupt ends the wait within 50 ms.
    pub fn next_line(&mut self, deadline: Instant, interrupt: &Interrupt) -> Result<String, WireError> {
        loop {
            if let Some(line) = self.take_line()? {
                return Ok(line);
            }
            if self.buffer.len() - self.taken > MAX_LINE_BYTES {
                return Err(WireError::TooLong);
            }
            if interrupt.requested() {
                return Err(WireError::Interrupted);
            }
            let now = Instant::now();
            if now >= deadline {
                return Err(WireError::Timeout(0.0));
            }
            if self.wait_readable((deadline - now).min(POLL_SLICE))? {
                self.fill()?;
            }
        }
    }

    /// A whole line in the buffer, if there is one.
    fn take_line(&mut self) -> Result<Option<String>, WireError> {
        let pending = &self.buffer[self.taken..];
        let Some(end) = pending.iter().position(|&b| b == b'\n') else { return Ok(None) };
        if end > MAX_LINE_BYTES {
            return Err(WireError::TooLong);
        }
        let line = String::from_utf8_lossy(&pending[..end]).trim_end_matches('\r').to_string();
        self.taken += end + 1;
        if self.taken == self.buffer.len() {
            self.buffer.clear();
            self.taken = 0;
        }
        Ok(Some(line))
    }

    /// Reads what the stream has; end of stream is the peer closing.
    fn fill(&mut self) -> Result<(), WireError> {
        if self.taken > 0 {
            self.buffer.drain(..self.taken);
            self.taken = 0;
        }
        let mut chunk = [0u8; 8192];
        match self.stream.read(&mut chunk) {
            Ok(0) => Err(WireError::Closed),
            Ok(n) => {
                self.buffer.extend_from_slice(&chunk[..n]);
                Ok(())
            }
            Err(e) if e.kind() == io::ErrorKind::Interrupted => Ok(()),
            Err(e) => Err(WireError::Io(e)),
        }
    }

    /// Whether the stream has something to read (or is closed) within `wait`.
    fn wait_readable(&self, wait: Duration) -> Result<bool, WireError> {
        let mut pollfd = libc::pollfd { fd: self.stream.as_raw_fd(), events: libc::POLLIN, revents: 0 };
        let millis = i32::try_from(wait.as_millis()).unwrap_or(i32::MAX).max(1);
        // SAFETY: one valid pollfd for the duration of the call.
        let ready = unsafe { libc::poll(&mut pollfd, 1, millis) };
        match ready {
            -1 => {
                let error = io::Error::last_os_error();
                if error.kind() == io::ErrorKind::Interrupted { Ok(false) } else { Err(WireError::Io(error)) }
            }
            0 => Ok(false),
            _ => Ok(true),
        }
    }
}

/// Writes one JSON object as a line and flushes it.
pub fn write_line(stream: &mut impl Write, message: &serde_json::Value) -> io::Result<()> {
    let mut text = serde_json::to_string(message).map_err(io::Error::other)?;
    text.push('\n');
    stream.write_all(text.as_bytes())?;
    stream.flush()
}

/// A line read as a JSON object with a string `type`.
pub fn parse_message(line: &str) -> Result<(String, serde_json::Map<String, serde_json::Value>), WireError> {
    let value: serde_json::Value =
        serde_json::from_str(line).map_err(|e| WireError::Malformed(super::say::shown(&e.to_string())))?;
    let serde_json::Value::Object(object) = value else {
        return Err(WireError::Malformed("a JSON value that is not an object".to_string()));
    };
    let kind = object.get("type").and_then(|t| t.as_str()).map(str::to_string);
    let Some(kind) = kind else {
        return Err(WireError::Malformed("an object without a string `type`".to_string()));
    };
    Ok((kind, object))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::os::unix::net::UnixStream;

    #[test]
    fn lines_come_whole_and_a_long_one_is_refused() {
        let (mut a, b) = UnixStream::pair().unwrap();
        let mut reader = LineReader::new(b);
        let soon = || Instant::now() + Duration::from_secs(2);
        a.write_all(b"{\"type\":\"x\"}\n{\"ty").unwrap();
        assert_eq!(reader.next_line(soon(), &Interrupt::never()).unwrap(), "{\"type\":\"x\"}");
        a.write_all(b"pe\":\"y\"}\n").unwrap();
        let (kind, _) = parse_message(&reader.next_line(soon(), &Interrupt::never()).unwrap()).unwrap();
        assert_eq!(kind, "y");
        let long = vec![b'a'; MAX_LINE_BYTES + 10];
        let writer = std::thread::spawn(move || {
            let _ = a.write_all(&long);
            a
        });
        assert!(matches!(reader.next_line(soon(), &Interrupt::never()), Err(WireError::TooLong)));
        drop(writer.join());
    }

    #[test]
    fn a_silent_peer_times_out_and_a_closed_one_is_seen() {
        let (a, b) = UnixStream::pair().unwrap();
        let mut reader = LineReader::new(b);
        let start = Instant::now();
        let deadline = start + Duration::from_millis(120);
        assert!(matches!(reader.next_line(deadline, &Interrupt::never()), Err(WireError::Timeout(_))));
        assert!(start.elapsed() < Duration::from_millis(400));
        drop(a);
        let later = Instant::now() + Duration::from_secs(1);
        assert!(matches!(reader.next_line(later, &Interrupt::never()), Err(WireError::Closed)));
    }

    #[test]
    fn messages_need_an_object_with_a_type() {
        assert!(parse_message("[1]").is_err());
        assert!(parse_message("{\"a\":1}").is_err());
        assert!(parse_message("nope").is_err());
        assert_eq!(parse_message("{\"type\":\"hello\"}").unwrap().0, "hello");
    }
}
