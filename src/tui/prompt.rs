//! The console's one-line editor for `:` and mark notes: a cursor that moves by character,
//! the line editor's usual keys (Ctrl-A/E/U/W), a history of submitted lines (↑/↓), and Tab
//! completion of key paths and of the console's words (`rewind`, `goto`, `step`), cycling
//! through the matches. Pure.

/// The longest line the prompt takes (a scenario value is short; a note is a sentence).
pub const MAX_CHARS: usize = 200;

/// The words `:` takes beside `KEY=VALUE`, each followed by a number.
pub const CONSOLE_WORDS: [&str; 3] = ["rewind", "goto", "step"];

/// What the prompt is for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PromptKind {
    /// A mark's note.
    Mark,
    /// `key=value`, or a console command (`rewind 30`).
    Set,
    /// Text to find in the event log (`/`).
    Search,
}

/// A line being typed: its text and the cursor (a character index into it).
#[derive(Clone, Debug, PartialEq)]
pub struct Prompt {
    pub kind: PromptKind,
    pub text: String,
    pub cursor: usize,
    /// Which history line ↑/↓ shows (None: the line being typed).
    browsing: Option<usize>,
    /// The line being typed before ↑ was pressed, for ↓ to come back to.
    draft: String,
    /// Tab pressed again over several matches: them, and the one shown.
    cycling: Option<(Vec<String>, usize)>,
}

/// An edit of the line.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Edit {
    Insert(char),
    Backspace,
    Delete,
    Left,
    Right,
    Home,
    End,
    /// An older line from the history.
    Older,
    /// A newer line from the history (past the newest: the draft again).
    Newer,
    /// Ctrl-U: delete from the start of the line to the cursor.
    DeleteToStart,
    /// Ctrl-W: delete the word before the cursor (and the spaces after it).
    DeleteWord,
}

impl Prompt {
    pub fn new(kind: PromptKind) -> Self {
        Self { kind, text: String::new(), cursor: 0, browsing: None, draft: String::new(), cycling: None }
    }

    fn byte_at(&self, cursor: usize) -> usize {
        self.text.char_indices().nth(cursor).map_or(self.text.len(), |(i, _)| i)
    }

    fn chars(&self) -> usize {
        self.text.chars().count()
    }

    /// Whether the line holds as many characters as it takes.
    pub fn is_full(&self) -> bool {
        self.chars() >= MAX_CHARS
    }

    /// Applies `edit`; `history` is the list of submitted lines, oldest first.
    pub fn edit(&mut self, edit: Edit, history: &[String]) {
        self.cycling = None;
        match edit {
            Edit::Insert(c) if self.chars() < MAX_CHARS && !c.is_control() => {
                let at = self.byte_at(self.cursor);
                self.text.insert(at, c);
                self.cursor += 1;
            }
            Edit::Insert(_) => {}
            Edit::Backspace if self.cursor > 0 => {
                self.cursor -= 1;
                let at = self.byte_at(self.cursor);
                self.text.remove(at);
            }
            Edit::Backspace => {}
            Edit::Delete if self.cursor < self.chars() => {
                let at = self.byte_at(self.cursor);
                self.text.remove(at);
            }
            Edit::Delete => {}
            Edit::Left => self.cursor = self.cursor.saturating_sub(1),
            Edit::Right => self.cursor = (self.cursor + 1).min(self.chars()),
            Edit::Home => self.cursor = 0,
            Edit::End => self.cursor = self.chars(),
            Edit::Older => self.browse_older(history),
            Edit::Newer => self.browse_newer(history),
            Edit::DeleteToStart => {
                let at = self.byte_at(self.cursor);
                self.text.replace_range(..at, "");
                self.cursor = 0;
            }
            Edit::DeleteWord => {
                let chars: Vec<char> = self.text.chars().collect();
                let mut start = self.cursor;
                while start > 0 && chars[start - 1] == ' ' {
                    start -= 1;
                }
                while start > 0 && chars[start - 1] != ' ' {
                    start -= 1;
                }
                let (from, to) = (self.byte_at(start), self.byte_at(self.cursor));
                self.text.replace_range(from..to, "");
                self.cursor = start;
            }
        }
    }

    fn show(&mut self, text: String) {
        self.text = text;
        self.cursor = self.chars();
    }

    fn browse_older(&mut self, history: &[String]) {
        let index = match self.browsing {
            None if history.is_empty() => return,
            None => {
                self.draft = self.text.clone();
                history.len() - 1
            }
            Some(i) => i.saturating_sub(1),
        };
        self.browsing = Some(index);
        self.show(history[index].clone());
    }

    fn browse_newer(&mut self, history: &[String]) {
        match self.browsing {
            Some(i) if i + 1 < history.len() => {
                self.browsing = Some(i + 1);
                self.show(history[i + 1].clone());
            }
            Some(_) => {
                self.browsing = None;
                let draft = std::mem::take(&mut self.draft);
                self.show(draft);
            }
            None => {}
        }
    }

    /// Completes the key path or console word before the cursor from `keys` and
    /// `CONSOLE_WORDS` (the part before any `=` or space): the one match in full (a key with
    /// `=`, a word with a space), or the longest prefix the matches share; Tab again over
    /// several shows each in turn. Returns the matches when there are several, for the
    /// operator to see.
    pub fn complete(&mut self, keys: &[String]) -> Vec<String> {
        if let Some((matches, shown)) = self.cycling.take() {
            let next = (shown + 1) % matches.len();
            self.show(matches[next].clone());
            self.cycling = Some((matches.clone(), next));
            return matches;
        }
        if self.text.contains('=') || self.text.contains(' ') || self.cursor != self.chars() {
            return Vec::new();
        }
        let typed = self.text.trim_start().to_string();
        let words = CONSOLE_WORDS.iter().map(|w| w.to_string());
        let matches: Vec<String> =
            keys.iter().cloned().chain(words).filter(|k| k.starts_with(&typed)).collect();
        match matches.as_slice() {
            [] => Vec::new(),
            [only] if CONSOLE_WORDS.contains(&only.as_str()) => {
                self.show(format!("{only} "));
                Vec::new()
            }
            [only] => {
                self.show(format!("{only}="));
                Vec::new()
            }
            several => {
                let shared = common_prefix(several);
                if shared.len() > typed.len() {
                    self.show(shared);
                } else {
                    // Nothing more is shared: the next Tab shows the first match, and so on.
                    self.cycling = Some((matches.clone(), matches.len() - 1));
                }
                matches
            }
        }
    }

    /// The part of the line a field `width` characters wide shows: a window that keeps the
    /// cursor in sight (the line scrolls sideways), and whether text is cut off at its left.
    pub fn visible(&self, width: usize) -> (usize, usize) {
        let width = width.max(2);
        let start = (self.cursor + 1).saturating_sub(width);
        (start, (start + width).min(self.chars()))
    }

    /// The text split at the cursor, for drawing it.
    pub fn split_at_cursor(&self) -> (&str, &str) {
        self.text.split_at(self.byte_at(self.cursor))
    }
}

fn common_prefix(words: &[String]) -> String {
    let Some(first) = words.first() else { return String::new() };
    let mut end = first.len();
    for word in &words[1..] {
        end = first.bytes().zip(word.bytes()).take(end).take_while(|(a, b)| a == b).count();
    }
    // Key paths are ASCII; stay on a character boundary all the same.
    while !first.is_char_boundary(end) {
        end -= 1;
    }
    first[..end].to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn typed(text: &str) -> Prompt {
        let mut prompt = Prompt::new(PromptKind::Set);
        for c in text.chars() {
            prompt.edit(Edit::Insert(c), &[]);
        }
        prompt
    }

    #[test]
    fn the_cursor_moves_and_edits_where_it_stands() {
        let mut prompt = typed("control.a=8");
        for _ in 0..2 {
            prompt.edit(Edit::Left, &[]);
        }
        prompt.edit(Edit::Insert('_'), &[]);
        prompt.edit(Edit::Insert('x'), &[]);
        assert_eq!(prompt.text, "control.a_x=8");
        prompt.edit(Edit::Backspace, &[]);
        prompt.edit(Edit::Delete, &[]);
        assert_eq!(prompt.text, "control.a_8");
        prompt.edit(Edit::Home, &[]);
        prompt.edit(Edit::Delete, &[]);
        assert_eq!(prompt.split_at_cursor(), ("", "ontrol.a_8"));
        prompt.edit(Edit::End, &[]);
        prompt.edit(Edit::Right, &[]);
        assert_eq!(prompt.cursor, 10);
    }

    #[test]
    fn history_goes_back_and_returns_to_the_draft() {
        let history = vec!["a=1".to_string(), "b=2".to_string()];
        let mut prompt = typed("dra");
        prompt.edit(Edit::Older, &history);
        assert_eq!(prompt.text, "b=2");
        prompt.edit(Edit::Older, &history);
        prompt.edit(Edit::Older, &history);
        assert_eq!(prompt.text, "a=1");
        prompt.edit(Edit::Newer, &history);
        assert_eq!(prompt.text, "b=2");
        prompt.edit(Edit::Newer, &history);
        assert_eq!((prompt.text.as_str(), prompt.cursor), ("dra", 3));
    }

    #[test]
    fn tab_completes_one_match_and_extends_a_shared_prefix() {
        let keys: Vec<String> =
            ["control.a_alpha", "control.a_omega", "control.law"].iter().map(|k| k.to_string()).collect();
        let mut prompt = typed("control.l");
        assert!(prompt.complete(&keys).is_empty());
        assert_eq!(prompt.text, "control.law=");
        let mut prompt = typed("control.a");
        assert_eq!(prompt.complete(&keys).len(), 2);
        assert_eq!(prompt.text, "control.a_");
        let mut prompt = typed("nothing");
        assert!(prompt.complete(&keys).is_empty());
        assert_eq!(prompt.text, "nothing");
    }

    #[test]
    fn ctrl_keys_delete_to_the_start_and_a_word_back() {
        let mut prompt = typed("mark one  two");
        prompt.edit(Edit::DeleteWord, &[]);
        assert_eq!((prompt.text.as_str(), prompt.cursor), ("mark one  ", 10));
        prompt.edit(Edit::DeleteWord, &[]);
        assert_eq!(prompt.text, "mark ", "the word and the spaces after it");
        let mut prompt = typed("control.a=8");
        prompt.edit(Edit::Left, &[]);
        prompt.edit(Edit::DeleteToStart, &[]);
        assert_eq!((prompt.text.as_str(), prompt.cursor), ("8", 0));
        prompt.edit(Edit::DeleteWord, &[]);
        assert_eq!(prompt.text, "8", "nothing before the cursor");
    }

    #[test]
    fn tab_cycles_through_matches_and_completes_the_console_words() {
        let keys: Vec<String> =
            ["end.max_time_s", "end.parachute_altitude_m"].iter().map(|k| k.to_string()).collect();
        let mut prompt = typed("re");
        assert!(prompt.complete(&keys).is_empty());
        assert_eq!(prompt.text, "rewind ");
        let mut prompt = typed("g");
        prompt.complete(&keys);
        assert_eq!(prompt.text, "goto ");
        let mut prompt = typed("end.");
        assert_eq!(prompt.complete(&keys).len(), 2);
        assert_eq!(prompt.text, "end.", "no shared prefix beyond what is typed");
        prompt.complete(&keys);
        assert_eq!(prompt.text, "end.max_time_s");
        prompt.complete(&keys);
        assert_eq!(prompt.text, "end.parachute_altitude_m");
        prompt.complete(&keys);
        assert_eq!(prompt.text, "end.max_time_s", "round again");
        prompt.edit(Edit::Insert('='), &[]);
        assert!(prompt.complete(&keys).is_empty(), "an edit ends the cycle");
    }

    #[test]
    fn a_long_line_scrolls_to_keep_the_cursor_in_sight() {
        let mut prompt = typed(&"x".repeat(150));
        assert_eq!(prompt.visible(40), (111, 150));
        prompt.edit(Edit::Home, &[]);
        assert_eq!(prompt.visible(40), (0, 40));
        assert!(!prompt.is_full());
        assert!(typed(&"y".repeat(MAX_CHARS)).is_full());
    }

    #[test]
    fn the_line_is_bounded_and_takes_no_control_characters() {
        let mut prompt = typed(&"x".repeat(500));
        assert_eq!(prompt.text.chars().count(), MAX_CHARS);
        let mut other = typed("a");
        other.edit(Edit::Insert('\u{7}'), &[]);
        assert_eq!(other.text, "a");
        prompt.edit(Edit::Insert('é'), &[]);
        assert_eq!(prompt.text.chars().count(), MAX_CHARS);
    }
}
