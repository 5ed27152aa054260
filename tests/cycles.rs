//! What Cargo cannot check: inside each crate of the workspace, no import cycles between its
//! top-level modules (a folder counts as one) nor between its files. (Between crates Cargo
//! refuses cycles itself, and a crate cannot import from one above it.)
//!
//! Each file is parsed with `syn`. A file depends on the file that holds what it names: every
//! `use`, and every path in its code that starts at `crate`, `super`, `self`, a child module or
//! a name it imported, resolved through the modules and their `pub use` re-exports. A parent's
//! `mod child;` and its `pub use child::…` are structure, not dependencies; naming a re-exported
//! item in the parent's own code is. Test-only code (`#[cfg(test)]`) is left out.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use syn::visit::Visit;

type ModulePath = Vec<String>;

/// One `use` leaf: the name it binds here, the path it names, and whether it is re-exported.
#[derive(Clone, Debug)]
struct Import {
    name: String,
    path: Vec<String>,
    public: bool,
}

#[derive(Default, Debug)]
struct Module {
    children: BTreeSet<String>,
    imports: Vec<Import>,
    /// Every path written in the module's code (not in its `use` lines).
    paths: Vec<Vec<String>>,
}

fn is_test_only(attrs: &[syn::Attribute]) -> bool {
    attrs.iter().any(|a| {
        a.path().is_ident("cfg") && a.parse_args::<syn::Meta>().is_ok_and(|m| m.path().is_ident("test"))
    })
}

fn flatten(tree: &syn::UseTree, prefix: &mut Vec<String>, public: bool, out: &mut Vec<Import>) {
    match tree {
        syn::UseTree::Path(p) => {
            prefix.push(p.ident.to_string());
            flatten(&p.tree, prefix, public, out);
            prefix.pop();
        }
        syn::UseTree::Name(n) => {
            let name = n.ident.to_string();
            let mut path = prefix.clone();
            if name != "self" {
                path.push(name.clone());
            }
            let name = if name == "self" { prefix.last().cloned().unwrap_or_default() } else { name };
            out.push(Import { name, path, public });
        }
        syn::UseTree::Rename(r) => {
            let mut path = prefix.clone();
            path.push(r.ident.to_string());
            out.push(Import { name: r.rename.to_string(), path, public });
        }
        syn::UseTree::Glob(_) => out.push(Import { name: "*".into(), path: prefix.clone(), public }),
        syn::UseTree::Group(g) => g.items.iter().for_each(|t| flatten(t, prefix, public, out)),
    }
}

/// Collects a file's declarations and the paths of its code, skipping test-only items.
struct Collector<'a> {
    module: &'a mut Module,
}

impl<'ast> Visit<'ast> for Collector<'_> {
    fn visit_item(&mut self, item: &'ast syn::Item) {
        let attrs = match item {
            syn::Item::Mod(m) => &m.attrs,
            syn::Item::Use(u) => &u.attrs,
            syn::Item::Fn(f) => &f.attrs,
            syn::Item::Impl(i) => &i.attrs,
            syn::Item::Const(c) => &c.attrs,
            syn::Item::Struct(s) => &s.attrs,
            syn::Item::Enum(e) => &e.attrs,
            _ => &Vec::new(),
        };
        if is_test_only(attrs) {
            return;
        }
        match item {
            syn::Item::Mod(m) if m.content.is_none() => {
                self.module.children.insert(m.ident.to_string());
            }
            syn::Item::Use(u) => {
                let public = !matches!(u.vis, syn::Visibility::Inherited);
                flatten(&u.tree, &mut Vec::new(), public, &mut self.module.imports);
            }
            _ => syn::visit::visit_item(self, item),
        }
    }

    /// `pub(super)` names a scope, not something the file uses.
    fn visit_visibility(&mut self, _: &'ast syn::Visibility) {}

    fn visit_path(&mut self, path: &'ast syn::Path) {
        self.module.paths.push(path.segments.iter().map(|s| s.ident.to_string()).collect());
        syn::visit::visit_path(self, path);
    }
}

/// The module path of a file under `src` (`lib.rs` is the root, `a/mod.rs` and `a.rs` are `a`).
fn module_path(src: &Path, file: &Path) -> ModulePath {
    let relative = file.strip_prefix(src).unwrap_or(file).with_extension("");
    let mut parts: Vec<String> = relative.iter().map(|p| p.to_string_lossy().into_owned()).collect();
    if parts.last().is_some_and(|p| p == "mod" || p == "lib") {
        parts.pop();
    }
    parts
}

fn read_crate(src: &Path) -> BTreeMap<ModulePath, Module> {
    let mut modules = BTreeMap::new();
    let mut stack = vec![src.to_path_buf()];
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(&dir).expect("a source folder") {
            let path = entry.expect("a folder entry").path();
            if path.is_dir() {
                stack.push(path);
            } else if path.extension().is_some_and(|e| e == "rs")
                && path.file_name() != Some("main.rs".as_ref())
            {
                let text = std::fs::read_to_string(&path).expect("a source file");
                let file = syn::parse_file(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
                let mut module = Module::default();
                Collector { module: &mut module }.visit_file(&file);
                modules.insert(module_path(src, &path), module);
            }
        }
    }
    // Files a test-only `mod` declares are test code: drop them.
    let declared: BTreeSet<ModulePath> = modules
        .iter()
        .flat_map(|(at, m)| m.children.iter().map(move |c| [at.clone(), vec![c.clone()]].concat()))
        .collect();
    modules.retain(|at, _| at.is_empty() || declared.contains(at));
    modules
}

/// The module that holds what `path` names, seen from `from` (None: another crate, std, or
/// an item of `from` itself).
fn resolve(
    modules: &BTreeMap<ModulePath, Module>,
    from: &ModulePath,
    path: &[String],
    depth: usize,
) -> Option<ModulePath> {
    let (first, rest) = path.split_first()?;
    if depth > 16 {
        return None;
    }
    let module = modules.get(from)?;
    let (mut at, mut rest): (ModulePath, &[String]) = match first.as_str() {
        "crate" => (Vec::new(), rest),
        "self" => (from.clone(), rest),
        "super" => {
            let mut at = from.clone();
            at.pop();
            let mut rest = rest;
            while rest.first().is_some_and(|s| s == "super") {
                at.pop();
                rest = &rest[1..];
            }
            (at, rest)
        }
        name if module.children.contains(name) => (from.clone(), path),
        name => {
            let import = module.imports.iter().find(|i| i.name == name)?;
            let expanded: Vec<String> = import.path.iter().chain(rest).cloned().collect();
            return resolve(modules, from, &expanded, depth + 1);
        }
    };
    loop {
        let Some((segment, tail)) = rest.split_first() else { return Some(at) };
        let here = modules.get(&at)?;
        if here.children.contains(segment) {
            at.push(segment.clone());
            rest = tail;
            continue;
        }
        // A name the module re-exports lives where the re-export points.
        if let Some(import) = here.imports.iter().find(|i| i.public && &i.name == segment) {
            let expanded: Vec<String> = import.path.iter().chain(tail).cloned().collect();
            return resolve(modules, &at, &expanded, depth + 1).or(Some(at));
        }
        return Some(at);
    }
}

/// Whether `path` names something of this crate. A child module's name alone is a local
/// variable of the same name (a module is never a value), so it must be followed by more.
fn starts_inside(module: &Module, path: &[String]) -> bool {
    path.first().is_some_and(|first| {
        ["crate", "self", "super"].contains(&first.as_str())
            || (module.children.contains(first) && path.len() > 1)
            || module.imports.iter().any(|i| &i.name == first)
    })
}

/// The file dependencies of one crate: file → files it depends on.
fn dependencies(modules: &BTreeMap<ModulePath, Module>) -> BTreeMap<ModulePath, BTreeSet<ModulePath>> {
    let mut edges: BTreeMap<ModulePath, BTreeSet<ModulePath>> = BTreeMap::new();
    for (at, module) in modules {
        let mut named: Vec<Vec<String>> = Vec::new();
        for import in &module.imports {
            // A parent re-exporting its own descendant is structure, not a dependency.
            let relative = import.path.strip_prefix(["self".to_string()].as_slice()).unwrap_or(&import.path);
            let own_child = relative.first().is_some_and(|f| module.children.contains(f));
            if !(import.public && own_child) && import.name != "*" {
                named.push(import.path.clone());
            }
        }
        named.extend(module.paths.iter().filter(|p| starts_inside(module, p)).cloned());
        let targets = edges.entry(at.clone()).or_default();
        for path in named {
            if let Some(target) =
                resolve(modules, at, &path, 0).filter(|t| t != at && modules.contains_key(t))
            {
                targets.insert(target);
            }
        }
    }
    edges
}

/// A cycle of `edges`, if there is one, as the nodes around it.
fn find_cycle<N: Ord + Clone>(edges: &BTreeMap<N, BTreeSet<N>>) -> Option<Vec<N>> {
    fn visit<N: Ord + Clone>(
        node: &N,
        edges: &BTreeMap<N, BTreeSet<N>>,
        state: &mut BTreeMap<N, bool>,
        trail: &mut Vec<N>,
    ) -> Option<Vec<N>> {
        match state.get(node) {
            Some(true) => {
                let start = trail.iter().position(|n| n == node).unwrap_or(0);
                return Some([&trail[start..], std::slice::from_ref(node)].concat());
            }
            Some(false) => return None,
            None => {}
        }
        state.insert(node.clone(), true);
        trail.push(node.clone());
        for next in edges.get(node).into_iter().flatten() {
            if let Some(cycle) = visit(next, edges, state, trail) {
                return Some(cycle);
            }
        }
        trail.pop();
        state.insert(node.clone(), false);
        None
    }
    let mut state = BTreeMap::new();
    edges.keys().find_map(|node| visit(node, edges, &mut state, &mut Vec::new()))
}

fn crate_sources() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut sources = vec![root.join("src")];
    for entry in std::fs::read_dir(root.join("crates")).expect("the crates folder") {
        sources.push(entry.expect("a crate").path().join("src"));
    }
    sources
}

fn shown(cycle: &[ModulePath]) -> String {
    cycle
        .iter()
        .map(|m| if m.is_empty() { "(root)".to_string() } else { m.join("::") })
        .collect::<Vec<_>>()
        .join(" -> ")
}

#[test]
fn no_file_of_a_crate_depends_on_itself_through_others() {
    let cycles: Vec<String> = crate_sources()
        .iter()
        .filter_map(|src| {
            let cycle = find_cycle(&dependencies(&read_crate(src)))?;
            Some(format!("{}: files in a cycle: {}", src.display(), shown(&cycle)))
        })
        .collect();
    assert!(cycles.is_empty(), "{}", cycles.join("\n"));
}

#[test]
fn no_top_level_module_of_a_crate_depends_on_itself_through_others() {
    for src in crate_sources() {
        let modules = read_crate(&src);
        let mut folders: BTreeMap<ModulePath, BTreeSet<ModulePath>> = BTreeMap::new();
        for (from, targets) in dependencies(&modules) {
            let top = |m: &ModulePath| m.iter().take(1).cloned().collect::<ModulePath>();
            let entry = folders.entry(top(&from)).or_default();
            entry.extend(targets.iter().map(top).filter(|t| *t != top(&from) && !t.is_empty()));
        }
        folders.remove(&Vec::new());
        if let Some(cycle) = find_cycle(&folders) {
            panic!("{}: modules in a cycle: {}", src.display(), shown(&cycle));
        }
    }
}

/// The checker itself finds the cycles it is for: through a parent's re-export and through a
/// relative path.
#[test]
fn the_checker_sees_cycles_through_re_exports_and_relative_paths() {
    let dir = tempfile::tempdir().expect("a scratch folder");
    let src = dir.path();
    let write = |name: &str, text: &str| {
        let path = src.join(name);
        std::fs::create_dir_all(path.parent().expect("a folder")).expect("a folder");
        std::fs::write(path, text).expect("a file");
    };
    write("lib.rs", "mod a;\nmod b;\n");
    write("a/mod.rs", "mod inner;\npub use inner::Thing;\n");
    write("a/inner.rs", "pub struct Thing(crate::b::Other);\n");
    write("b.rs", "pub struct Other;\npub fn make() -> crate::a::Thing { todo!() }\n");
    let modules = read_crate(src);
    let cycle = find_cycle(&dependencies(&modules)).expect("a -> b -> a through a re-export");
    assert!(shown(&cycle).contains("a::inner") && shown(&cycle).contains('b'), "{}", shown(&cycle));

    write("b.rs", "pub struct Other;\n");
    write("a/mod.rs", "mod inner;\nmod other;\npub use inner::Thing;\n");
    write("a/inner.rs", "pub struct Thing;\nfn f() -> super::other::Two { todo!() }\n");
    write("a/other.rs", "pub struct Two;\nuse super::Thing;\n");
    let modules = read_crate(src);
    let cycle = find_cycle(&dependencies(&modules)).expect("inner -> other -> inner");
    assert!(shown(&cycle).contains("a::other"), "{}", shown(&cycle));
}
