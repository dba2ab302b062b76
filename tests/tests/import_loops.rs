//! No crate of the workspace has a loop of `crate::` imports between its files: every
//! file's `crate::a::b` paths (in `use` groups and inline) are resolved to the module
//! file they name (names the crate root re-exports to the module that defines them),
//! and the graph of files must have no cycle. A loop means two files that cannot be
//! understood, tested or moved one without the other.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

type Module = Vec<String>;

/// The modules of one crate's library (binaries' own files under `src/bin` left out),
/// by path from the root: `a/b.rs` and `a/b/mod.rs` are `[a, b]`; `lib.rs` is `[]`.
fn modules(src: &Path) -> BTreeMap<Module, PathBuf> {
    let mut out = BTreeMap::new();
    let mut stack = vec![src.to_path_buf()];
    while let Some(dir) = stack.pop() {
        for e in std::fs::read_dir(&dir).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                if p != src.join("bin") {
                    stack.push(p);
                }
                continue;
            }
            if p.extension().is_none_or(|x| x != "rs") {
                continue;
            }
            let rel = p.strip_prefix(src).unwrap().with_extension("");
            let mut m: Module = rel.iter().map(|s| s.to_string_lossy().into_owned()).collect();
            if matches!(m.last().map(String::as_str), Some("mod" | "lib" | "main")) {
                m.pop();
            }
            // A binary's main.rs is a crate of its own; the library's root is lib.rs.
            if m.is_empty() && p.file_name().is_some_and(|n| n == "main.rs") && src.join("lib.rs").exists() {
                continue;
            }
            out.insert(m, p);
        }
    }
    out
}

/// The text without comments, and with string and char literals emptied.
fn code_of(text: &str) -> String {
    let b = text.as_bytes();
    let mut out = String::with_capacity(text.len());
    let mut i = 0;
    while i < b.len() {
        if b[i..].starts_with(b"//") {
            while i < b.len() && b[i] != b'\n' {
                i += 1;
            }
        } else if b[i..].starts_with(b"/*") {
            i += 2;
            while i < b.len() && !b[i..].starts_with(b"*/") {
                i += 1;
            }
            i += 2;
        } else if b[i] == b'"' {
            i += 1;
            while i < b.len() && b[i] != b'"' {
                i += if b[i] == b'\\' { 2 } else { 1 };
            }
            i += 1;
            out.push_str("\"\"");
        } else {
            out.push(b[i] as char);
            i += 1;
        }
    }
    out
}

fn ident_at(s: &[u8], mut i: usize) -> (usize, Option<String>) {
    while i < s.len() && s[i].is_ascii_whitespace() {
        i += 1;
    }
    let start = i;
    while i < s.len() && (s[i].is_ascii_alphanumeric() || s[i] == b'_') {
        i += 1;
    }
    (i, (i > start).then(|| String::from_utf8_lossy(&s[start..i]).into_owned()))
}

fn skip_ws(s: &[u8], mut i: usize) -> usize {
    while i < s.len() && s[i].is_ascii_whitespace() {
        i += 1;
    }
    i
}

/// Reads one path tree at `i` (`a::b`, `a::{b, c::d}`, `*`), pushing every full path.
fn path_tree(s: &[u8], i: usize, prefix: &mut Module, out: &mut Vec<Module>) -> usize {
    let i = skip_ws(s, i);
    if s.get(i) == Some(&b'{') {
        let mut j = i + 1;
        loop {
            let depth = prefix.len();
            j = path_tree(s, j, prefix, out);
            prefix.truncate(depth);
            j = skip_ws(s, j);
            match s.get(j) {
                Some(b',') => j += 1,
                Some(b'}') => return j + 1,
                _ => return j,
            }
            if skip_ws(s, j) < s.len() && s[skip_ws(s, j)] == b'}' {
                return skip_ws(s, j) + 1;
            }
        }
    }
    if s.get(i) == Some(&b'*') {
        out.push(prefix.clone());
        return i + 1;
    }
    let (j, name) = ident_at(s, i);
    let Some(name) = name else { return j };
    prefix.push(name);
    if s[j..].starts_with(b"::") {
        return path_tree(s, j + 2, prefix, out);
    }
    out.push(prefix.clone());
    j
}

/// Every `crate::...` path in `code`.
fn crate_paths(code: &str) -> Vec<Module> {
    let s = code.as_bytes();
    let mut out = Vec::new();
    let mut from = 0;
    while let Some(k) = code[from..].find("crate::") {
        let at = from + k;
        let word_start = at == 0 || !(s[at - 1].is_ascii_alphanumeric() || s[at - 1] == b'_' || s[at - 1] == b':');
        if word_start {
            path_tree(s, at + 7, &mut Vec::new(), &mut out);
        }
        from = at + 7;
    }
    out
}

/// Names the crate root re-exports (`pub use a::b::{X, Y as Z}`), to the module file
/// that holds them.
fn root_names(root: &str, mods: &BTreeMap<Module, PathBuf>) -> BTreeMap<String, Module> {
    let s = root.as_bytes();
    let mut names = BTreeMap::new();
    let mut from = 0;
    while let Some(k) = root[from..].find("pub use ") {
        let at = from + k + 8;
        let mut paths = Vec::new();
        let end = path_tree(s, at, &mut Vec::new(), &mut paths);
        // `X as Y`: the renamed item.
        let (j, word) = ident_at(s, end);
        let alias = (word.as_deref() == Some("as")).then(|| ident_at(s, j).1).flatten();
        for p in paths {
            if let Some(m) = resolve_module(&p, mods)
                && let Some(last) = p.last()
            {
                names.insert(alias.clone().unwrap_or_else(|| last.clone()), m);
            }
        }
        from = at;
    }
    names
}

/// The longest prefix of `path` that is a module of the crate.
fn resolve_module(path: &[String], mods: &BTreeMap<Module, PathBuf>) -> Option<Module> {
    (1..=path.len()).rev().map(|k| path[..k].to_vec()).find(|m| mods.contains_key(m))
}

/// The cycles (strongly connected sets of more than one file) of `graph`.
fn cycles(graph: &BTreeMap<Module, BTreeSet<Module>>) -> Vec<Vec<Module>> {
    // Kosaraju: finish order on the graph, then components on its transpose.
    let mut order = Vec::new();
    let mut seen = BTreeSet::new();
    for start in graph.keys() {
        let mut stack = vec![(start.clone(), false)];
        while let Some((v, done)) = stack.pop() {
            if done {
                order.push(v);
                continue;
            }
            if !seen.insert(v.clone()) {
                continue;
            }
            stack.push((v.clone(), true));
            for w in &graph[&v] {
                if !seen.contains(w) {
                    stack.push((w.clone(), false));
                }
            }
        }
    }
    let mut back: BTreeMap<Module, Vec<Module>> = graph.keys().map(|k| (k.clone(), Vec::new())).collect();
    for (v, ws) in graph {
        for w in ws {
            back.get_mut(w).unwrap().push(v.clone());
        }
    }
    let mut assigned = BTreeSet::new();
    let mut out = Vec::new();
    for v in order.iter().rev() {
        if assigned.contains(v) {
            continue;
        }
        let mut comp = Vec::new();
        let mut stack = vec![v.clone()];
        assigned.insert(v.clone());
        while let Some(x) = stack.pop() {
            comp.push(x.clone());
            for w in &back[&x] {
                if assigned.insert(w.clone()) {
                    stack.push(w.clone());
                }
            }
        }
        if comp.len() > 1 {
            comp.sort();
            out.push(comp);
        }
    }
    out
}

/// The file-level graph of one crate: an edge from a file to every other module file
/// it names (a module's own submodules and its ancestors left out).
fn import_graph(src: &Path) -> BTreeMap<Module, BTreeSet<Module>> {
    let mods = modules(src);
    let roots = mods.get(&Vec::new()).map(|p| root_names(&code_of(&std::fs::read_to_string(p).unwrap()), &mods));
    let roots = roots.unwrap_or_default();
    let mut graph: BTreeMap<Module, BTreeSet<Module>> = mods.keys().map(|k| (k.clone(), BTreeSet::new())).collect();
    for (m, p) in &mods {
        let code = code_of(&std::fs::read_to_string(p).unwrap());
        for path in crate_paths(&code) {
            let target = match path.first() {
                Some(first) if !mods.contains_key(&vec![first.clone()]) => roots.get(first).cloned(),
                _ => resolve_module(&path, &mods),
            };
            let Some(t) = target else { continue };
            let related = t.is_empty() || t == *m || m.starts_with(&t) || t.starts_with(m);
            if !related {
                graph.get_mut(m).unwrap().insert(t);
            }
        }
    }
    graph
}

#[test]
fn no_crate_has_a_loop_of_imports_between_its_files() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap();
    let crates = tests::crate_sources(root);
    assert!(crates.len() >= 10, "found only {} crates under {}", crates.len(), root.display());
    let mut loops = Vec::new();
    for src in &crates {
        for c in cycles(&import_graph(src)) {
            let names: Vec<String> = c.iter().map(|m| m.join("::")).collect();
            loops.push(format!("{}: {}", src.strip_prefix(root).unwrap().display(), names.join(", ")));
        }
    }
    assert!(loops.is_empty(), "import loops between files:\n{}", loops.join("\n"));
}

#[test]
fn the_checker_sees_a_loop_through_a_group_and_a_root_re_export() {
    let dir = tests::TempDir::new("import-loops");
    let src = dir.join("src");
    std::fs::create_dir_all(src.join("a")).unwrap();
    std::fs::write(src.join("lib.rs"), "mod a; mod b; mod c;\npub use c::{Gamma, Delta as D};\n").unwrap();
    std::fs::write(src.join("a/mod.rs"), "use crate::{b::{Beta, x}, D};\n// use crate::c; (a comment)\n").unwrap();
    std::fs::write(src.join("b.rs"), "fn f() { let _ = \"crate::a\"; }\n").unwrap();
    std::fs::write(src.join("c.rs"), "pub struct Gamma; pub struct Delta;\n").unwrap();
    let g = import_graph(&src);
    let m = |s: &str| vec![s.to_string()];
    assert_eq!(g[&m("a")], BTreeSet::from([m("b"), m("c")]), "a group and an alias through the root");
    assert!(g[&m("b")].is_empty(), "a string is not an import");
    assert!(cycles(&g).is_empty());
    std::fs::write(src.join("c.rs"), "use crate::a::Alpha;\npub struct Gamma; pub struct Delta;\n").unwrap();
    let c = cycles(&import_graph(&src));
    assert_eq!(c, vec![vec![m("a"), m("c")]], "a -> c (as D) -> a");
}
