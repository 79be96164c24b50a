//! The layering of `src/`: no import cycle between files, and clap only in the command line.
//!
//! A file *imports* another when it names an item through a path into it: `use crate::a::b`,
//! `crate::a::b::f()`, `super::x`, or `child::x` for a module it declares. `pub use`
//! re-exports and `#[cfg(test)]` code do not count (a module's tests may reach anywhere). A
//! path resolves to the file of its longest module prefix, so `crate::check::Verdict` means
//! `check/mod.rs` (the re-export) and `crate::outcome::Verdict` means `outcome.rs`.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Every `.rs` file under `dir`, by path relative to `src/`.
fn sources(dir: &Path, root: &Path, out: &mut BTreeMap<String, String>) {
    for e in std::fs::read_dir(dir).expect("src/ is readable") {
        let p = e.expect("a directory entry").path();
        if p.is_dir() {
            sources(&p, root, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            let rel = p
                .strip_prefix(root)
                .unwrap()
                .to_string_lossy()
                .replace('\\', "/");
            out.insert(rel, std::fs::read_to_string(&p).expect("a source file"));
        }
    }
}

/// The module path of a file: `check/mod.rs` → [check], `check/ks.rs` → [check, ks].
fn module_of(file: &str) -> Vec<String> {
    let mut parts: Vec<String> = file
        .trim_end_matches(".rs")
        .split('/')
        .map(String::from)
        .collect();
    if matches!(
        parts.last().map(String::as_str),
        Some("mod" | "lib" | "main")
    ) {
        parts.pop();
    }
    parts
}

/// The code that counts: comments, test modules and `pub use` lines removed.
fn code(text: &str) -> String {
    let text = text.split("#[cfg(test)]").next().unwrap_or("");
    let mut out = String::new();
    for line in text.lines() {
        let l = match line.find("//") {
            Some(i) => &line[..i],
            None => line,
        };
        out.push_str(l);
        out.push('\n');
    }
    // Drop `pub use …;` and `pub(crate) use …;` statements (re-exports).
    let mut kept = String::new();
    let mut rest = out.as_str();
    while let Some(i) = rest.find("pub") {
        let after = &rest[i..];
        let is_reexport = {
            let t = after.trim_start_matches("pub");
            let t = if t.starts_with('(') {
                t.split_once(')').map(|(_, r)| r).unwrap_or(t)
            } else {
                t
            };
            t.trim_start().starts_with("use ")
        };
        let boundary = i == 0 || !rest[..i].ends_with(|c: char| c.is_alphanumeric() || c == '_');
        if is_reexport && boundary {
            kept.push_str(&rest[..i]);
            rest = after.split_once(';').map(|(_, r)| r).unwrap_or("");
        } else {
            kept.push_str(&rest[..i + 3]);
            rest = &rest[i + 3..];
        }
    }
    kept.push_str(rest);
    kept
}

/// Expand a `use` tree (`a::{b, c::{d, e}}`) into paths.
fn expand(tree: &str) -> Vec<String> {
    let tree = tree.trim();
    let Some(open) = tree.find('{') else {
        let p = tree.split(" as ").next().unwrap_or(tree);
        return vec![p.split_whitespace().collect()];
    };
    let prefix = tree[..open].trim().trim_end_matches("::");
    let close = tree.rfind('}').filter(|&c| c > open).unwrap_or(tree.len());
    let inner = &tree[open + 1..close];
    let mut parts = Vec::new();
    let (mut depth, mut cur) = (0, String::new());
    for c in inner.chars() {
        match c {
            '{' => depth += 1,
            '}' => depth -= 1,
            _ => {}
        }
        if c == ',' && depth == 0 {
            parts.push(std::mem::take(&mut cur));
        } else {
            cur.push(c);
        }
    }
    parts.push(cur);
    parts
        .iter()
        .filter(|p| !p.trim().is_empty())
        .flat_map(|p| expand(p))
        .map(|p| {
            if prefix.is_empty() {
                p
            } else {
                format!("{prefix}::{p}")
            }
        })
        .collect()
}

/// Paths named in `code`: `use` trees, and `crate::…` / `super::…` / `ident::…` in code.
fn paths(code: &str) -> Vec<String> {
    let mut out = Vec::new();
    // A `use` statement starts a line and runs to its `;`.
    let mut stmt: Option<String> = None;
    for line in code.lines() {
        let t = line.trim_start();
        if stmt.is_none() && t.starts_with("use ") {
            stmt = Some(String::new());
        }
        if let Some(s) = &mut stmt {
            s.push_str(line);
            s.push(' ');
            if line.contains(';') {
                let full = std::mem::take(s);
                let body = full.trim_start().trim_start_matches("use ");
                out.extend(expand(body.split(';').next().unwrap_or("")));
                stmt = None;
            }
        }
    }
    let bytes: Vec<char> = code.chars().collect();
    let mut i = 0;
    while i < bytes.len() {
        let starts = (bytes[i].is_ascii_lowercase() || bytes[i] == '_')
            && (i == 0
                || !(bytes[i - 1].is_alphanumeric() || bytes[i - 1] == '_' || bytes[i - 1] == ':'));
        if starts {
            let mut j = i;
            while j < bytes.len()
                && (bytes[j].is_alphanumeric() || bytes[j] == '_' || bytes[j] == ':')
            {
                j += 1;
            }
            let word: String = bytes[i..j].iter().collect();
            if word.contains("::") {
                out.push(word);
            }
            i = j.max(i + 1);
        } else {
            i += 1;
        }
    }
    out
}

/// The import graph: file → files it imports.
fn graph(root: &Path) -> BTreeMap<String, BTreeSet<String>> {
    let mut files = BTreeMap::new();
    sources(root, root, &mut files);
    let modules: BTreeMap<Vec<String>, String> =
        files.keys().map(|f| (module_of(f), f.clone())).collect();
    let resolve = |path: &[String]| -> Option<&String> {
        (1..=path.len()).rev().find_map(|n| modules.get(&path[..n]))
    };
    let mut g = BTreeMap::new();
    for (file, text) in &files {
        let me = module_of(file);
        let mut deps = BTreeSet::new();
        for p in paths(&code(text)) {
            let segs: Vec<String> = p
                .split("::")
                .filter(|s| !s.is_empty())
                .map(String::from)
                .collect();
            let Some(first) = segs.first() else { continue };
            let target: Vec<String> = match first.as_str() {
                "crate" => segs[1..].to_vec(),
                "super" => {
                    let mut base = me.clone();
                    let mut s = &segs[..];
                    while s.first().map(String::as_str) == Some("super") {
                        base.pop();
                        s = &s[1..];
                    }
                    base.extend(s.iter().cloned());
                    base
                }
                "self" => me.iter().chain(&segs[1..]).cloned().collect(),
                _ => {
                    let mut child = me.clone();
                    child.push(first.clone());
                    if !modules.contains_key(&child) {
                        continue;
                    }
                    me.iter().chain(&segs).cloned().collect()
                }
            };
            if let Some(t) = resolve(&target)
                && t != file
            {
                deps.insert(t.clone());
            }
        }
        g.insert(file.clone(), deps);
    }
    g
}

/// Strongly connected components with more than one file (Tarjan).
fn cycles(g: &BTreeMap<String, BTreeSet<String>>) -> Vec<Vec<String>> {
    struct T<'a> {
        g: &'a BTreeMap<String, BTreeSet<String>>,
        index: BTreeMap<&'a str, usize>,
        low: BTreeMap<&'a str, usize>,
        stack: Vec<&'a str>,
        on: BTreeSet<&'a str>,
        out: Vec<Vec<String>>,
    }
    fn visit<'a>(t: &mut T<'a>, v: &'a str) {
        let n = t.index.len();
        t.index.insert(v, n);
        t.low.insert(v, n);
        t.stack.push(v);
        t.on.insert(v);
        let g = t.g;
        for w in g.get(v).into_iter().flatten() {
            if !t.index.contains_key(w.as_str()) {
                visit(t, w);
                let lw = t.low[w.as_str()];
                let lv = t.low.get_mut(v).unwrap();
                *lv = (*lv).min(lw);
            } else if t.on.contains(w.as_str()) {
                let iw = t.index[w.as_str()];
                let lv = t.low.get_mut(v).unwrap();
                *lv = (*lv).min(iw);
            }
        }
        if t.low[v] == t.index[v] {
            let mut c = Vec::new();
            while let Some(w) = t.stack.pop() {
                t.on.remove(w);
                c.push(w.to_string());
                if w == v {
                    break;
                }
            }
            if c.len() > 1 {
                c.sort();
                t.out.push(c);
            }
        }
    }
    let mut t = T {
        g,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        on: BTreeSet::new(),
        out: Vec::new(),
    };
    for v in g.keys() {
        if !t.index.contains_key(v.as_str()) {
            visit(&mut t, v);
        }
    }
    t.out
}

fn src() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

#[test]
fn no_import_cycle_between_files() {
    let found = cycles(&graph(&src()));
    assert!(
        found.is_empty(),
        "import cycles between files (each line one strongly connected set):\n{}",
        found
            .iter()
            .map(|c| c.join(" ↔ "))
            .collect::<Vec<_>>()
            .join("\n")
    );
}

#[test]
fn the_detector_sees_a_cycle() {
    // The test above can fail: two files that import each other are found.
    let mut g = BTreeMap::new();
    g.insert("a.rs".to_string(), BTreeSet::from(["b.rs".to_string()]));
    g.insert("b.rs".to_string(), BTreeSet::from(["a.rs".to_string()]));
    g.insert("c.rs".to_string(), BTreeSet::from(["a.rs".to_string()]));
    assert_eq!(
        cycles(&g),
        vec![vec!["a.rs".to_string(), "b.rs".to_string()]]
    );
    // And the parser reads use trees, super paths and re-exports as documented.
    let text = "use super::{x::Y, z};\npub use crate::q::R;\nfn f() { crate::w::f(); }\n";
    let p = paths(&code(text));
    assert!(p.contains(&"super::x::Y".to_string()) && p.contains(&"super::z".to_string()));
    assert!(p.contains(&"crate::w::f".to_string()));
    assert!(!p.iter().any(|s| s.starts_with("crate::q")));
}

#[test]
fn layers_point_down() {
    let g = graph(&src());
    let layer = |f: &str| -> u8 {
        match f.split('/').next().unwrap_or(f).trim_end_matches(".rs") {
            "main" | "cmd" => 5,
            "run" => 4,
            "lib" => 6,
            "bench" | "scene" | "profile" | "lattice" | "warp_test" => 3,
            "check" | "report" | "spec" => 2,
            "generator" | "sampler" => 1,
            _ => 0, // outcome, error, stats, theory
        }
    };
    let mut wrong = Vec::new();
    for (f, deps) in &g {
        for d in deps {
            if layer(d) > layer(f) {
                wrong.push(format!("{f} → {d}"));
            }
        }
    }
    assert!(
        wrong.is_empty(),
        "imports pointing up a layer:\n{}",
        wrong.join("\n")
    );
}

#[test]
fn only_the_command_line_uses_clap() {
    let mut files = BTreeMap::new();
    sources(&src(), &src(), &mut files);
    let users: Vec<&String> = files
        .iter()
        .filter(|(f, t)| !f.starts_with("cmd/") && *f != "main.rs" && code(t).contains("clap::"))
        .map(|(f, _)| f)
        .collect();
    assert!(users.is_empty(), "clap outside src/cmd/: {users:?}");
}
