//! The console's one-line editor for `:` and mark notes: a cursor that moves by character,
//! a history of submitted lines (↑/↓), and Tab completion of key paths. Pure.

/// The longest line the prompt takes (a scenario value is short; a note is a sentence).
const MAX_CHARS: usize = 200;

/// What the prompt is for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PromptKind {
    /// A mark's note.
    Mark,
    /// `key=value`, or a console command (`rewind 30`).
    Set,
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
}

impl Prompt {
    pub fn new(kind: PromptKind) -> Self {
        Self { kind, text: String::new(), cursor: 0, browsing: None, draft: String::new() }
    }

    fn byte_at(&self, cursor: usize) -> usize {
        self.text.char_indices().nth(cursor).map_or(self.text.len(), |(i, _)| i)
    }

    fn chars(&self) -> usize {
        self.text.chars().count()
    }

    /// Applies `edit`; `history` is the list of submitted lines, oldest first.
    pub fn edit(&mut self, edit: Edit, history: &[String]) {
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

    /// Completes the key path before the cursor from `keys` (the part before any `=`):
    /// the one match in full (with `=`), or the longest prefix the matches share. Returns
    /// the matches when there are several, for the operator to see.
    pub fn complete(&mut self, keys: &[String]) -> Vec<String> {
        if self.text.contains('=') || self.cursor != self.chars() {
            return Vec::new();
        }
        let typed = self.text.trim_start().to_string();
        let matches: Vec<String> = keys.iter().filter(|k| k.starts_with(&typed)).cloned().collect();
        match matches.as_slice() {
            [] => Vec::new(),
            [only] => {
                self.show(format!("{only}="));
                Vec::new()
            }
            several => {
                let shared = common_prefix(several);
                if shared.len() > typed.len() {
                    self.show(shared);
                }
                matches
            }
        }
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
