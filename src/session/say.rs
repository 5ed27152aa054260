//! Writing to the user: messages on stderr and results on stdout, neither of which may
//! panic when the reader has gone away.

use std::io::Write;

use super::Failure;

/// Tells the user something on stderr, prefixed `descent: `. A stderr that cannot be
/// written (a closed terminal) leaves nobody to tell, so the error is dropped.
pub fn say(text: &str) {
    let mut err = std::io::stderr().lock();
    if writeln!(err, "descent: {}", for_terminal(text, Some(MESSAGE_LINE_CHARS))).is_err() {
        // Nowhere left to report it.
    }
}

/// The longest line a message prints: whatever a message quotes from a file (a 1 MB cell,
/// a name with a backtick every 79 characters) stops there.
pub const MESSAGE_LINE_CHARS: usize = 2000;

/// `text` as a terminal may receive it: control characters other than newlines and tabs
/// escaped (an escape sequence from a file must not retitle or clear the user's terminal),
/// and each line cut at `line_chars`, saying how much was left out.
pub fn for_terminal(text: &str, line_chars: Option<usize>) -> std::borrow::Cow<'_, str> {
    let clean = |c: char| !c.is_control() || c == '\n' || c == '\t';
    let short = |line: &str| line_chars.is_none_or(|n| line.len() <= n);
    if text.chars().all(clean) && text.lines().all(short) {
        return std::borrow::Cow::Borrowed(text);
    }
    let lines: Vec<String> = text
        .split('\n')
        .map(|line| {
            let escaped: String = line
                .chars()
                .flat_map(|c| if clean(c) { vec![c] } else { c.escape_debug().collect() })
                .collect();
            match line_chars {
                Some(n) if escaped.chars().count() > n => {
                    let left_out = escaped.chars().count() - n;
                    let kept: String = escaped.chars().take(n).collect();
                    format!("{kept}… ({left_out} more characters)")
                }
                _ => escaped,
            }
        })
        .collect();
    std::borrow::Cow::Owned(lines.join("\n"))
}

/// Writes `text` to stdout. A reader that went away (`descent sim … | head`) is not an
/// error; any other write failure is a failure of the run's output (exit 3).
pub fn print(text: &str) -> Result<(), Failure> {
    let mut out = std::io::stdout().lock();
    let text = for_terminal(text, None);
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn control_characters_are_escaped_and_long_lines_cut() {
        let hostile = "unknown jet \u{1b}]0;PWNED\u{7}\u{1b}[2J";
        let shown = for_terminal(hostile, Some(100));
        assert!(!shown.chars().any(|c| c.is_control()), "{shown}");
        assert!(shown.contains("\\u{1b}]0;PWNED"), "{shown}");
        assert_eq!(for_terminal("two\nlines\twith a tab", Some(100)), "two\nlines\twith a tab");
        let long = format!("a`{}`", "x".repeat(5000));
        let cut = for_terminal(&long, Some(MESSAGE_LINE_CHARS));
        assert!(
            cut.chars().count() < MESSAGE_LINE_CHARS + 40 && cut.ends_with("(3003 more characters)"),
            "{cut}"
        );
    }
}
