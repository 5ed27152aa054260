//! Enforces the layer rule of `src/`: a file imports only from its own top-level module or from a
//! strictly lower layer, every top-level module is placed in a layer, and no files form a cycle.

use std::cmp::Ordering;
use std::collections::{BTreeMap, BTreeSet, VecDeque};
use std::fs;
use std::path::Path;

// The layers of `src/`, bottom to top. A file may import from its own top-level module or from a
// module of a strictly lower layer, never from another module of its layer or from above. A new
// top-level module fails the test until it is placed here.
const LAYERS: &[&[&str]] = &[
    &["integrate", "analysis"],
    &["model"],
    &["control"],
    &["scenario"],
    &["sim"],
    &["record"],
    &["session"],
    &["run", "tui", "cli"],
    &["app"],
];

/// Words that start an item, so a `#[cfg(test)]` on them covers a whole item, not a field.
const ITEM_KEYWORDS: &[&str] = &[
    "async",
    "const",
    "enum",
    "extern",
    "fn",
    "impl",
    "let",
    "macro_rules",
    "mod",
    "static",
    "struct",
    "trait",
    "type",
    "union",
    "unsafe",
    "use",
];

fn layer_of(module: &str) -> Option<usize> {
    LAYERS.iter().position(|layer| layer.contains(&module))
}

// ---------------------------------------------------------------------------------------------
// Lexing: identifiers, `::` and punctuation survive; comments vanish; literals and lifetimes
// become opaque tokens, so nothing inside them can look like a path.

#[derive(Clone, Debug, PartialEq)]
enum Tok {
    Ident(String),
    /// `::`.
    PathSep,
    Punct(char),
    /// A string, character or number literal, or a lifetime.
    Lit,
}

struct Lexer {
    chars: Vec<char>,
    pos: usize,
    toks: Vec<Tok>,
}

fn tokenize(text: &str) -> Vec<Tok> {
    let mut lexer = Lexer { chars: text.chars().collect(), pos: 0, toks: Vec::new() };
    lexer.run();
    lexer.toks
}

fn is_ident_start(c: char) -> bool {
    c == '_' || c.is_alphabetic()
}

fn is_ident_continue(c: char) -> bool {
    c == '_' || c.is_alphanumeric()
}

impl Lexer {
    fn peek(&self, ahead: usize) -> Option<char> {
        self.chars.get(self.pos + ahead).copied()
    }

    fn is(&self, ahead: usize, c: char) -> bool {
        self.peek(ahead) == Some(c)
    }

    fn run(&mut self) {
        while let Some(c) = self.peek(0) {
            match c {
                _ if c.is_whitespace() => self.pos += 1,
                '/' if self.is(1, '/') => self.line_comment(),
                '/' if self.is(1, '*') => self.block_comment(),
                '"' => {
                    self.pos += 1;
                    self.string();
                }
                '\'' => self.quote(),
                '0'..='9' => self.number(),
                ':' if self.is(1, ':') => {
                    self.pos += 2;
                    self.toks.push(Tok::PathSep);
                }
                _ if is_ident_start(c) => self.word(),
                _ => {
                    self.pos += 1;
                    self.toks.push(Tok::Punct(c));
                }
            }
        }
    }

    fn line_comment(&mut self) {
        while self.peek(0).is_some_and(|c| c != '\n') {
            self.pos += 1;
        }
    }

    /// A `/* … */` comment; they nest.
    fn block_comment(&mut self) {
        self.pos += 2;
        let mut depth = 1;
        while depth > 0 && self.peek(0).is_some() {
            if self.is(0, '/') && self.is(1, '*') {
                depth += 1;
                self.pos += 2;
            } else if self.is(0, '*') && self.is(1, '/') {
                depth -= 1;
                self.pos += 2;
            } else {
                self.pos += 1;
            }
        }
    }

    /// The rest of a string literal whose opening quote is already consumed.
    fn string(&mut self) {
        while let Some(c) = self.peek(0) {
            self.pos += if c == '\\' { 2 } else { 1 };
            if c == '"' {
                break;
            }
        }
        self.toks.push(Tok::Lit);
    }

    fn raw_string_follows(&self) -> bool {
        let hashes = self.chars[self.pos..].iter().take_while(|&&c| c == '#').count();
        self.is(hashes, '"')
    }

    /// A raw string from its `#`s or opening quote: `r"…"`, `r#"…"#`, …
    fn raw_string(&mut self) {
        let hashes = self.chars[self.pos..].iter().take_while(|&&c| c == '#').count();
        self.pos += hashes + 1;
        while let Some(c) = self.peek(0) {
            self.pos += 1;
            if c == '"' && (0..hashes).all(|k| self.is(k, '#')) {
                self.pos += hashes;
                break;
            }
        }
        self.toks.push(Tok::Lit);
    }

    /// A character literal (`'x'`, `'\''`, `'\u{1F600}'`) or a lifetime or label (`'a`).
    fn quote(&mut self) {
        self.pos += 1;
        if self.is(0, '\\') {
            self.pos += 2;
            while let Some(c) = self.peek(0) {
                self.pos += 1;
                if c == '\'' {
                    break;
                }
            }
        } else if self.is(1, '\'') {
            self.pos += 2;
        } else {
            while self.peek(0).is_some_and(is_ident_continue) {
                self.pos += 1;
            }
        }
        self.toks.push(Tok::Lit);
    }

    /// `42`, `1.5e-3` (the exponent sign becomes punctuation), `0x1F_u8`; not the `..` of a range.
    fn number(&mut self) {
        while let Some(c) = self.peek(0) {
            let fraction = c == '.' && self.peek(1).is_some_and(|d| d.is_ascii_digit());
            if !(is_ident_continue(c) || fraction) {
                break;
            }
            self.pos += 1;
        }
        self.toks.push(Tok::Lit);
    }

    fn ident(&mut self) -> String {
        let start = self.pos;
        while self.peek(0).is_some_and(is_ident_continue) {
            self.pos += 1;
        }
        self.chars[start..self.pos].iter().collect()
    }

    /// An identifier, a raw identifier (`r#type`), or a prefixed literal (`b'x'`, `b"…"`, `br#"…"#`).
    fn word(&mut self) {
        let word = self.ident();
        match word.as_str() {
            "r" | "br" | "cr" if self.raw_string_follows() => self.raw_string(),
            "b" | "c" if self.is(0, '"') => {
                self.pos += 1;
                self.string();
            }
            "b" if self.is(0, '\'') => self.quote(),
            "r" if self.is(0, '#') && self.peek(1).is_some_and(is_ident_start) => {
                self.pos += 1;
                let raw = self.ident();
                self.toks.push(Tok::Ident(raw));
            }
            _ => self.toks.push(Tok::Ident(word)),
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Scanning one file's tokens for the module paths it names.

#[derive(Clone, Copy, Debug, PartialEq)]
enum RefKind {
    Use,
    /// A `use` with any `pub` visibility: a re-export.
    PubUse,
    /// A path in code: `crate::x::f()`.
    Inline,
}

/// One path a file names, as written (a `use` tree is expanded into one path per leaf).
#[derive(Debug)]
struct Ref {
    /// The inline modules (`mod x { … }`) around the path, outermost first.
    scope: Vec<String>,
    path: Vec<String>,
    kind: RefKind,
}

#[derive(Debug, Default)]
struct FileScan {
    /// `mod x;` declarations outside test code.
    children: Vec<String>,
    /// `#[cfg(test)] mod x;` declarations, each with its inline scope: those files are test code.
    test_children: Vec<Vec<String>>,
    refs: Vec<Ref>,
}

fn scan(text: &str) -> FileScan {
    let toks = tokenize(text);
    let mut scanner = Scanner { toks: &toks, pos: 0, depth: 0, scope: Vec::new(), scan: FileScan::default() };
    scanner.run();
    scanner.scan
}

fn is_path_root(word: &str) -> bool {
    matches!(word, "crate" | "super" | "self")
}

struct Scanner<'t> {
    toks: &'t [Tok],
    pos: usize,
    /// Brace depth at `pos`.
    depth: usize,
    /// The inline modules around `pos`, each with the brace depth outside it.
    scope: Vec<(String, usize)>,
    scan: FileScan,
}

impl<'t> Scanner<'t> {
    fn tok(&self, ahead: usize) -> Option<&'t Tok> {
        self.toks.get(self.pos + ahead)
    }

    fn punct(&self, ahead: usize, c: char) -> bool {
        self.tok(ahead) == Some(&Tok::Punct(c))
    }

    fn word(&self, ahead: usize) -> Option<&'t str> {
        match self.tok(ahead) {
            Some(Tok::Ident(word)) => Some(word),
            _ => None,
        }
    }

    fn path_sep(&self, ahead: usize) -> bool {
        self.tok(ahead) == Some(&Tok::PathSep)
    }

    fn scope_names(&self) -> Vec<String> {
        self.scope.iter().map(|(name, _)| name.clone()).collect()
    }

    fn run(&mut self) {
        while let Some(tok) = self.tok(0) {
            match tok {
                Tok::Punct('#') if self.punct(1, '[') => self.attribute(),
                Tok::Punct('{') => {
                    self.depth += 1;
                    self.pos += 1;
                }
                Tok::Punct('}') => self.close_brace(),
                Tok::Ident(word) if word == "pub" => self.visibility(),
                Tok::Ident(word) if word == "use" => self.use_item(RefKind::Use),
                Tok::Ident(word) if word == "mod" => self.module(),
                Tok::Ident(word) if is_path_root(word) && self.path_sep(1) => self.inline_path(),
                _ => self.pos += 1,
            }
        }
    }

    /// The index just past the group that opens at `open`.
    fn group_end(&self, open: usize) -> usize {
        let mut depth = 0;
        for (i, tok) in self.toks.iter().enumerate().skip(open) {
            match tok {
                Tok::Punct('(' | '[' | '{') => depth += 1,
                Tok::Punct(')' | ']' | '}') => {
                    depth -= 1;
                    if depth == 0 {
                        return i + 1;
                    }
                }
                _ => {}
            }
        }
        self.toks.len()
    }

    fn close_brace(&mut self) {
        self.depth = self.depth.saturating_sub(1);
        if self.scope.last().is_some_and(|&(_, outside)| outside == self.depth) {
            self.scope.pop();
        }
        self.pos += 1;
    }

    /// `#[…]`: skipped, and with it the item it annotates when it is `#[cfg(test)]`.
    fn attribute(&mut self) {
        let end = self.group_end(self.pos + 1);
        let cfg_test = matches!(
            &self.toks[self.pos + 2..end - 1],
            [Tok::Ident(cfg), Tok::Punct('('), Tok::Ident(test), Tok::Punct(')')] if cfg == "cfg" && test == "test"
        );
        self.pos = end;
        if cfg_test {
            self.test_item();
        }
    }

    fn test_item(&mut self) {
        while self.punct(0, '#') && self.punct(1, '[') {
            self.pos = self.group_end(self.pos + 1);
        }
        self.skip_visibility();
        if let (Some("mod"), Some(name), true) = (self.word(0), self.word(1), self.punct(2, ';')) {
            let mut module = self.scope_names();
            module.push(name.to_string());
            self.scan.test_children.push(module);
            self.pos += 3;
            return;
        }
        let item = self.word(0).is_some_and(|word| ITEM_KEYWORDS.contains(&word));
        self.skip_annotated(item);
    }

    /// Skips an item up to its `;` or through its `{ … }` block; a field, variant or match arm
    /// (`item` false) also ends at a `,`. Never leaves the enclosing block.
    fn skip_annotated(&mut self, item: bool) {
        let mut depth = 0usize;
        while let Some(tok) = self.tok(0) {
            match tok {
                Tok::Punct('(' | '[') => depth += 1,
                Tok::Punct(')' | ']') => depth = depth.saturating_sub(1),
                Tok::Punct('{') if depth == 0 => {
                    self.pos = self.group_end(self.pos);
                    return;
                }
                Tok::Punct('}') if depth == 0 => return,
                Tok::Punct(';') if depth == 0 => {
                    self.pos += 1;
                    return;
                }
                Tok::Punct(',') if depth == 0 && !item => {
                    self.pos += 1;
                    return;
                }
                _ => {}
            }
            self.pos += 1;
        }
    }

    fn skip_visibility(&mut self) {
        if self.word(0) == Some("pub") {
            self.pos += 1;
            if self.punct(0, '(') {
                self.pos = self.group_end(self.pos);
            }
        }
    }

    /// `pub`, `pub(crate)`, `pub(in …)`: a following `use` is a re-export.
    fn visibility(&mut self) {
        self.skip_visibility();
        if self.word(0) == Some("use") {
            self.use_item(RefKind::PubUse);
        }
    }

    fn use_item(&mut self, kind: RefKind) {
        self.pos += 1;
        let mut leaves = Vec::new();
        self.use_tree(Vec::new(), &mut leaves);
        if self.punct(0, ';') {
            self.pos += 1;
        }
        let scope = self.scope_names();
        let refs = leaves.into_iter().map(|path| Ref { scope: scope.clone(), path, kind });
        self.scan.refs.extend(refs);
    }

    /// One use tree (`a::b`, `a::b as c`, `a::*`, `a::{…}`), each leaf appended to `leaves`.
    fn use_tree(&mut self, mut prefix: Vec<String>, leaves: &mut Vec<Vec<String>>) {
        loop {
            match self.tok(0) {
                Some(Tok::Ident(name)) => {
                    // `a::{self, …}` names `a` itself.
                    if name != "self" || prefix.is_empty() {
                        prefix.push(name.clone());
                    }
                    self.pos += 1;
                    if !self.path_sep(0) {
                        if self.word(0) == Some("as") {
                            self.pos += 2;
                        }
                        break;
                    }
                    self.pos += 1;
                }
                // A leading `::` names an external crate: an empty segment resolves to nothing.
                Some(Tok::PathSep) => {
                    prefix.push(String::new());
                    self.pos += 1;
                }
                Some(Tok::Punct('*')) => {
                    prefix.push("*".to_string());
                    self.pos += 1;
                    break;
                }
                Some(Tok::Punct('{')) => return self.use_group(&prefix, leaves),
                _ => break,
            }
        }
        leaves.push(prefix);
    }

    fn use_group(&mut self, prefix: &[String], leaves: &mut Vec<Vec<String>>) {
        self.pos += 1;
        while let Some(tok) = self.tok(0) {
            match tok {
                Tok::Punct('}') => {
                    self.pos += 1;
                    return;
                }
                Tok::Punct(',') => self.pos += 1,
                _ => {
                    let start = self.pos;
                    self.use_tree(prefix.to_vec(), leaves);
                    if self.pos == start {
                        self.pos += 1;
                    }
                }
            }
        }
    }

    /// `mod x;` declares a child file; `mod x { … }` opens an inline module.
    fn module(&mut self) {
        match (self.word(1), self.tok(2)) {
            (Some(name), Some(Tok::Punct(';'))) => {
                if self.scope.is_empty() {
                    self.scan.children.push(name.to_string());
                }
                self.pos += 3;
            }
            (Some(name), Some(Tok::Punct('{'))) => {
                self.scope.push((name.to_string(), self.depth));
                self.depth += 1;
                self.pos += 3;
            }
            _ => self.pos += 1,
        }
    }

    /// `crate::a::b`, `super::super::x`, `self::y` in code; stops before `::<` and the like.
    fn inline_path(&mut self) {
        let mut path = Vec::new();
        while let Some(name) = self.word(0) {
            path.push(name.to_string());
            self.pos += 1;
            if !(self.path_sep(0) && self.word(1).is_some()) {
                break;
            }
            self.pos += 1;
        }
        self.scan.refs.push(Ref { scope: self.scope_names(), path, kind: RefKind::Inline });
    }
}

// ---------------------------------------------------------------------------------------------
// Resolving paths to files, and checking the resulting graph.

/// (importing file, imported file) -> the paths, as written, that make the import.
type Edges = BTreeMap<(String, String), Vec<String>>;

#[derive(Debug)]
struct Analysis {
    /// The files analysed: neither crate roots nor test code.
    files: usize,
    edges: Edges,
    violations: Vec<String>,
}

struct Source<'a> {
    path: &'a str,
    module: Vec<String>,
    scan: FileScan,
}

/// `src/a/b.rs` -> `[a, b]`, `src/a/mod.rs` -> `[a]`, the crate roots -> `[]`; `None` outside `src/`.
fn module_path(path: &str) -> Option<Vec<String>> {
    let rest = path.strip_prefix("src/")?.strip_suffix(".rs")?;
    let mut module: Vec<String> = rest.split('/').map(String::from).collect();
    if module.last().is_some_and(|last| last == "mod") {
        module.pop();
    }
    if module == ["lib"] || module == ["main"] {
        module.clear();
    }
    Some(module)
}

fn top_module(path: &str) -> Option<String> {
    module_path(path)?.into_iter().next()
}

/// Checks the files of a tree, given as (path from the crate root, text) pairs.
fn analyse(sources: &[(&str, &str)]) -> Analysis {
    let sources: Vec<Source> = sources
        .iter()
        .filter_map(|&(path, text)| Some(Source { path, module: module_path(path)?, scan: scan(text) }))
        .collect();
    let test_modules: Vec<Vec<String>> = sources
        .iter()
        .flat_map(|source| source.scan.test_children.iter().map(|child| [&source.module[..], child].concat()))
        .collect();
    let files: Vec<&Source> = sources
        .iter()
        .filter(|source| !source.module.is_empty())
        .filter(|source| !test_modules.iter().any(|test| source.module.starts_with(test)))
        .collect();
    let modules: BTreeMap<Vec<String>, &str> =
        files.iter().map(|source| (source.module.clone(), source.path)).collect();
    let edges = edges(&files, &modules);
    let mut violations = unplaced_modules(&modules);
    violations.extend(edges.iter().filter_map(|((from, to), vias)| layer_violation(from, to, vias)));
    violations.extend(cycles(&edges));
    Analysis { files: files.len(), edges, violations }
}

fn edges(files: &[&Source], modules: &BTreeMap<Vec<String>, &str>) -> Edges {
    let mut edges = Edges::new();
    for source in files {
        for reference in &source.scan.refs {
            let Some(to) = resolve(reference, source, modules) else { continue };
            if to == source.path {
                continue;
            }
            let vias = edges.entry((source.path.to_string(), to.to_string())).or_default();
            let via = reference.path.join("::");
            if !vias.contains(&via) {
                vias.push(via);
            }
        }
    }
    edges
}

/// The file a path names: the one of the longest prefix of its absolute path that has a file.
/// `None` for external crates, crate-root items and re-exports of the file's own children.
fn resolve<'m>(
    reference: &Ref,
    source: &Source,
    modules: &BTreeMap<Vec<String>, &'m str>,
) -> Option<&'m str> {
    let here = [&source.module[..], &reference.scope[..]].concat();
    let path = absolute(reference, &here, &source.scan.children)?;
    let (target, file) = (1..=path.len()).rev().find_map(|n| modules.get_key_value(&path[..n]))?;
    let reexports_child =
        reference.kind == RefKind::PubUse && target.len() > here.len() && target.starts_with(&here);
    (!reexports_child).then_some(*file)
}

/// The module path a reference names, from the crate root.
fn absolute(reference: &Ref, here: &[String], children: &[String]) -> Option<Vec<String>> {
    let (first, rest) = reference.path.split_first()?;
    let names_child =
        reference.kind != RefKind::Inline && reference.scope.is_empty() && children.contains(first);
    let mut module = here.to_vec();
    match first.as_str() {
        "crate" => module.clear(),
        "self" => {}
        "super" => {
            module.pop()?;
        }
        _ if names_child => module.push(first.clone()),
        _ => return None,
    }
    let mut rest = rest.iter().peekable();
    while rest.next_if(|segment| *segment == "super").is_some() {
        module.pop()?;
    }
    module.extend(rest.cloned());
    Some(module)
}

fn unplaced_modules(modules: &BTreeMap<Vec<String>, &str>) -> Vec<String> {
    let tops: BTreeSet<&str> =
        modules.keys().filter_map(|module| module.first()).map(String::as_str).collect();
    tops.into_iter()
        .filter(|top| layer_of(top).is_none())
        .map(|top| format!("unplaced module: src/{top} (not in the layer table)"))
        .collect()
}

fn quoted(vias: &[String]) -> String {
    vias.iter().map(|via| format!("`{via}`")).collect::<Vec<_>>().join(", ")
}

fn layer_violation(from: &str, to: &str, vias: &[String]) -> Option<String> {
    let (from_top, to_top) = (top_module(from)?, top_module(to)?);
    if from_top == to_top {
        return None;
    }
    let (from_layer, to_layer) = (layer_of(&from_top)?, layer_of(&to_top)?);
    let kind = match to_layer.cmp(&from_layer) {
        Ordering::Less => return None,
        Ordering::Equal => "same-layer import",
        Ordering::Greater => "upward import",
    };
    Some(format!(
        "{kind}: {from} ({from_top}, layer {from_layer}) -> {to} ({to_top}, layer {to_layer}) via {}",
        quoted(vias)
    ))
}

type Graph<'e> = BTreeMap<&'e str, BTreeSet<&'e str>>;

/// Every file reachable from `start` in one or more steps.
fn reachable<'e>(graph: &Graph<'e>, start: &'e str) -> BTreeSet<&'e str> {
    let mut seen = BTreeSet::new();
    let mut queue: VecDeque<&str> = graph.get(start).into_iter().flatten().copied().collect();
    while let Some(node) = queue.pop_front() {
        if seen.insert(node) {
            queue.extend(graph.get(node).into_iter().flatten());
        }
    }
    seen
}

/// One line per strongly connected component of more than one file: a shortest cycle through its
/// first file, and the whole component when it is larger than that cycle.
fn cycles(edges: &Edges) -> Vec<String> {
    let mut graph = Graph::new();
    for (from, to) in edges.keys() {
        graph.entry(from.as_str()).or_default().insert(to.as_str());
    }
    let reach: BTreeMap<&str, BTreeSet<&str>> =
        graph.keys().map(|&node| (node, reachable(&graph, node))).collect();
    let mut reported = BTreeSet::new();
    let mut lines = Vec::new();
    for (&node, reached) in &reach {
        if reported.contains(node) || !reached.contains(node) {
            continue;
        }
        let component: BTreeSet<&str> = reached
            .iter()
            .copied()
            .filter(|other| reach.get(other).is_some_and(|back| back.contains(node)))
            .collect();
        let cycle = shortest_cycle(&graph, node, &component);
        lines.push(cycle_line(&cycle, &component, edges));
        reported.extend(component);
    }
    lines
}

/// The files of a shortest cycle from `start` back to it within `component`, `start` first and last.
fn shortest_cycle<'e>(graph: &Graph<'e>, start: &'e str, component: &BTreeSet<&'e str>) -> Vec<&'e str> {
    let mut parent: BTreeMap<&str, &str> = BTreeMap::new();
    let mut queue = VecDeque::from([start]);
    while let Some(node) = queue.pop_front() {
        for &next in graph.get(node).into_iter().flatten().filter(|next| component.contains(*next)) {
            if next == start {
                let mut cycle = vec![start, node];
                while let Some(&back) = cycle.last().and_then(|last| parent.get(last)) {
                    cycle.push(back);
                }
                cycle.reverse();
                return cycle;
            }
            if !parent.contains_key(next) {
                parent.insert(next, node);
                queue.push_back(next);
            }
        }
    }
    vec![start]
}

fn cycle_line(cycle: &[&str], component: &BTreeSet<&str>, edges: &Edges) -> String {
    let vias: Vec<String> = cycle
        .windows(2)
        .filter_map(|hop| edges.get(&(hop[0].to_string(), hop[1].to_string())))
        .filter_map(|vias| vias.first().cloned())
        .collect();
    let line = format!("cycle: {} (via {})", cycle.join(" -> "), quoted(&vias));
    // The cycle names its first file twice.
    if component.len() < cycle.len() {
        return line;
    }
    let files: Vec<&str> = component.iter().copied().collect();
    format!("{line}; part of {} files that all reach each other: {}", files.len(), files.join(", "))
}

// ---------------------------------------------------------------------------------------------
// The real tree.

/// Every `.rs` file under `dir`, as (path from `root` with `/` separators, text).
fn read_sources(root: &Path, dir: &Path, sources: &mut Vec<(String, String)>) {
    for entry in fs::read_dir(dir).expect("src/ and its folders are readable") {
        let path = entry.expect("a readable directory entry").path();
        if path.is_dir() {
            read_sources(root, &path, sources);
        } else if path.extension().is_some_and(|extension| extension == "rs") {
            let relative = path.strip_prefix(root).expect("a file under the crate root");
            let name: Vec<String> =
                relative.components().map(|part| part.as_os_str().to_string_lossy().into_owned()).collect();
            let text = fs::read_to_string(&path).expect("a readable UTF-8 source file");
            sources.push((name.join("/"), text));
        }
    }
}

#[test]
fn src_has_no_upward_imports_and_no_cycles() {
    let root = Path::new(option_env!("CARGO_MANIFEST_DIR").unwrap_or("."));
    let mut sources = Vec::new();
    read_sources(root, &root.join("src"), &mut sources);
    sources.sort();
    let borrowed: Vec<(&str, &str)> =
        sources.iter().map(|(path, text)| (path.as_str(), text.as_str())).collect();
    let analysis = analyse(&borrowed);
    assert!(analysis.files > 40, "only {} files analysed under src/: the reader is broken", analysis.files);
    assert!(
        analysis.edges.len() > 50,
        "only {} imports found in src/: the reader is broken",
        analysis.edges.len()
    );
    for violation in &analysis.violations {
        println!("{violation}");
    }
    assert!(
        analysis.violations.is_empty(),
        "{} layer violations in src/ (listed above)",
        analysis.violations.len()
    );
}

// ---------------------------------------------------------------------------------------------
// The analysis on small synthetic trees.

fn has_edge(analysis: &Analysis, from: &str, to: &str) -> bool {
    analysis.edges.contains_key(&(from.to_string(), to.to_string()))
}

fn reports(analysis: &Analysis, text: &str) -> bool {
    analysis.violations.iter().any(|violation| violation.contains(text))
}

#[test]
fn layer_table_places_each_module_once() {
    let names: Vec<&str> = LAYERS.iter().flat_map(|layer| layer.iter().copied()).collect();
    let distinct: BTreeSet<&str> = names.iter().copied().collect();
    assert_eq!(names.len(), distinct.len(), "a module appears twice in LAYERS");
}

#[test]
fn finds_an_upward_use() {
    let analysis =
        analyse(&[("src/model/mod.rs", "use descent::session::Sim;\n"), ("src/sim/mod.rs", "pub struct Sim;\n")]);
    assert!(has_edge(&analysis, "src/model/mod.rs", "src/sim/mod.rs"));
    assert_eq!(
        analysis.violations,
        [
            "upward import: src/model/mod.rs (model, layer 1) -> src/sim/mod.rs (sim, layer 4) via `descent_core::sim::Sim`"
        ]
    );
}

#[test]
fn finds_an_upward_inline_path_and_a_same_layer_one() {
    let analysis = analyse(&[
        ("src/record/rerun.rs", "fn f() -> String {\n    crate::run::report::summary_text(&x)\n}\n"),
        ("src/run/report.rs", "pub fn summary_text() {}\n"),
        ("src/tui/mod.rs", "fn g() { crate::run::say(\"hi\"); }\n"),
        ("src/run/mod.rs", "pub mod report;\npub fn say() {}\n"),
    ]);
    assert!(reports(
        &analysis,
        "upward import: src/record/rerun.rs (record, layer 5) -> src/run/report.rs (run, layer 7) \
         via `crate::run::report::summary_text`"
    ));
    assert!(reports(
        &analysis,
        "same-layer import: src/tui/mod.rs (tui, layer 7) -> src/run/mod.rs (run, layer 7) via `crate::run::say`"
    ));
}

#[test]
fn resolves_super_and_nested_modules() {
    let analysis = analyse(&[
        ("src/sim/physics/mod.rs", "use super::command::Command;\nfn f() { super::super::model::g(); }\n"),
        ("src/sim/command.rs", ""),
        ("src/model/mod.rs", ""),
    ]);
    assert!(has_edge(&analysis, "src/sim/physics/mod.rs", "src/sim/command.rs"));
    assert!(has_edge(&analysis, "src/sim/physics/mod.rs", "src/model/mod.rs"));
    assert!(analysis.violations.is_empty(), "{:?}", analysis.violations);
}

#[test]
fn finds_grouped_and_multi_line_use_edges() {
    let analysis = analyse(&[
        (
            "src/sim/mod.rs",
            "pub(crate) use crate::{\n    model::{self, State},\n    control::{law, jets::JetId},\n};\n",
        ),
        ("src/model/mod.rs", ""),
        ("src/control/mod.rs", ""),
        ("src/control/law.rs", ""),
        ("src/control/jets.rs", ""),
    ]);
    for to in ["src/model/mod.rs", "src/control/law.rs", "src/control/jets.rs"] {
        assert!(has_edge(&analysis, "src/sim/mod.rs", to), "no edge to {to}: {:?}", analysis.edges);
    }
    assert!(!has_edge(&analysis, "src/sim/mod.rs", "src/control/mod.rs"));
    let vias = &analysis.edges[&("src/sim/mod.rs".to_string(), "src/model/mod.rs".to_string())];
    assert_eq!(vias, &["descent_core::model", "descent_core::model::State"]);
}

#[test]
fn finds_a_cycle_between_siblings() {
    let analysis = analyse(&[
        ("src/run/mod.rs", "mod a;\nmod b;\n"),
        ("src/run/a.rs", "use super::b::B;\npub struct A;\n"),
        ("src/run/b.rs", "use super::a::A;\npub struct B;\n"),
    ]);
    assert_eq!(
        analysis.violations,
        ["cycle: src/run/a.rs -> src/run/b.rs -> src/run/a.rs (via `super::b::B`, `super::a::A`)"]
    );
}

#[test]
fn finds_a_cycle_made_by_an_inline_path() {
    let analysis = analyse(&[
        ("src/cli.rs", "use crate::run::campaign::Campaign;\n"),
        ("src/run/campaign.rs", "fn f(args: &crate::cli::CampaignArgs) {}\n"),
    ]);
    assert!(reports(&analysis, "cycle: src/cli.rs -> src/run/campaign.rs -> src/cli.rs"));
}

#[test]
fn a_relative_use_of_a_child_is_an_edge() {
    let analysis = analyse(&[
        ("src/sim/mod.rs", "mod stats;\nuse stats::Stats;\npub struct Threshold;\n"),
        ("src/sim/stats.rs", "use super::Threshold;\npub struct Stats;\n"),
    ]);
    assert!(has_edge(&analysis, "src/sim/mod.rs", "src/sim/stats.rs"));
    assert!(reports(&analysis, "cycle: src/sim/mod.rs -> src/sim/stats.rs -> src/sim/mod.rs"));
}

#[test]
fn reports_an_unplaced_module_once() {
    let analysis = analyse(&[
        ("src/lib.rs", "pub mod foo;\n"),
        ("src/foo/mod.rs", "mod bar;\n"),
        ("src/foo/bar.rs", "use descent_core::model::State;\n"),
        ("src/model/mod.rs", ""),
    ]);
    assert_eq!(analysis.violations, ["unplaced module: src/foo (not in the layer table)"]);
}

#[test]
fn ignores_paths_in_comments_and_literals() {
    let text = r##"
//! See crate::run::say.
/// Calls `crate::run::say`.
// crate::run::say
/* crate::run::say /* nested */ crate::run::say */
fn f<'a>(x: &'a str) -> &'a str {
    let _ = "crate::run::say \" crate::run::say";
    let _ = r"crate::run::say";
    let _ = r#"crate::run::say " crate::run::say"#;
    let _ = b"crate::run::say";
    let _ = ('"', '\'', b'"');
    let _ = "use crate::run::say;";
    x
}
"##;
    let analysis = analyse(&[("src/model/mod.rs", text), ("src/run/mod.rs", "pub fn say() {}\n")]);
    assert!(analysis.edges.is_empty(), "{:?}", analysis.edges);
}

#[test]
fn ignores_test_code() {
    let analysis = analyse(&[
        (
            "src/model/mod.rs",
            "#[cfg(test)]\nmod tests;\n\n#[cfg(test)]\n#[allow(dead_code)]\nfn helper() { descent_core::sim::x(); }\n\n\
             #[cfg(test)]\nmod inline {\n    use descent::session::Sim;\n    fn t() { crate::run::y() }\n}\n",
        ),
        ("src/model/tests.rs", "use descent::session::Sim;\n"),
        ("src/sim/mod.rs", "pub struct Sim;\n"),
        ("src/run/mod.rs", "pub fn y() {}\n"),
    ]);
    assert!(analysis.edges.is_empty(), "{:?}", analysis.edges);
    assert_eq!(analysis.files, 3);
}

#[test]
fn ignores_reexports_of_children_and_mod_lines() {
    let analysis = analyse(&[
        (
            "src/sim/mod.rs",
            "mod command;\npub mod journal;\npub use command::{Command, CommandError};\n\
             pub(crate) use self::journal::Journal;\n",
        ),
        ("src/sim/command.rs", "pub struct Command;\n"),
        ("src/sim/journal.rs", "pub struct Journal;\n"),
    ]);
    assert!(analysis.edges.is_empty(), "{:?}", analysis.edges);
}
