//! The shape of the code (../shared/DESIGN.md §7): data flows one way between the top-level
//! modules of src/, and the Newton–Euler cross-check never reads the constraint rows that the
//! virtual-work path uses (otherwise the check would check nothing).
//!
//! The test reads the sources: every `crate::module` path in a file (in `use` lines and inline)
//! is an edge from the file's top-level module to that module.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .expect("src/ is readable")
        .map(|e| e.expect("a directory entry").path())
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
}

/// The top-level module a file belongs to: `src/solve.rs` → solve, `src/check/batch.rs` → check.
fn top_module(src: &Path, file: &Path) -> String {
    let rel = file.strip_prefix(src).expect("under src/");
    let first = rel.components().next().expect("a component");
    let name = first.as_os_str().to_string_lossy();
    name.trim_end_matches(".rs").to_string()
}

/// The source without comments and string literals (so that doc text naming a module is not
/// an edge).
fn code_only(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut chars = text.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '/' if chars.peek() == Some(&'/') => {
                for d in chars.by_ref() {
                    if d == '\n' {
                        out.push('\n');
                        break;
                    }
                }
            }
            '/' if chars.peek() == Some(&'*') => {
                chars.next();
                let mut prev = ' ';
                for d in chars.by_ref() {
                    if prev == '*' && d == '/' {
                        break;
                    }
                    prev = d;
                }
            }
            '"' => {
                let mut escaped = false;
                for d in chars.by_ref() {
                    if escaped {
                        escaped = false;
                    } else if d == '\\' {
                        escaped = true;
                    } else if d == '"' {
                        break;
                    }
                }
                out.push_str("\"\"");
            }
            _ => out.push(c),
        }
    }
    out
}

/// Every module named right after `crate::`, including groups `crate::{a::X, b}`.
fn crate_refs(code: &str) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    let ident = |s: &str| -> String {
        s.chars()
            .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
            .collect()
    };
    let mut rest = code;
    while let Some(i) = rest.find("crate::") {
        let after = &rest[i + "crate::".len()..];
        if let Some(group) = after.strip_prefix('{') {
            // top-level names of the group, at brace depth 0
            let mut depth = 0;
            let mut start = true;
            for (j, c) in group.char_indices() {
                match c {
                    '{' => depth += 1,
                    '}' if depth == 0 => break,
                    '}' => depth -= 1,
                    ',' if depth == 0 => start = true,
                    c if start && !c.is_whitespace() => {
                        start = false;
                        let name = ident(&group[j..]);
                        if !name.is_empty() {
                            out.insert(name);
                        }
                    }
                    _ => {}
                }
            }
        } else {
            let name = ident(after);
            if !name.is_empty() {
                out.insert(name);
            }
        }
        rest = &rest[i + "crate::".len()..];
    }
    out
}

fn module_graph() -> BTreeMap<String, BTreeSet<String>> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    let mut modules: BTreeSet<String> = BTreeSet::new();
    for f in &files {
        modules.insert(top_module(&src, f));
    }
    let mut graph: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for f in &files {
        let from = top_module(&src, f);
        if from == "lib" || from == "main" {
            continue; // the crate root and the binary sit above every module
        }
        let text = std::fs::read_to_string(f).expect("a source file is readable");
        let code = code_only(&text);
        let entry = graph.entry(from.clone()).or_default();
        for to in crate_refs(&code) {
            // `crate::Error` and the like are re-exports from the root, not modules
            if to != from && modules.contains(&to) && to != "lib" {
                entry.insert(to);
            }
        }
    }
    graph
}

/// A cycle through `start`, if there is one (depth-first search).
fn cycle_from(graph: &BTreeMap<String, BTreeSet<String>>, start: &str) -> Option<Vec<String>> {
    fn walk(
        graph: &BTreeMap<String, BTreeSet<String>>,
        node: &str,
        start: &str,
        path: &mut Vec<String>,
        seen: &mut BTreeSet<String>,
    ) -> bool {
        for next in graph.get(node).into_iter().flatten() {
            if next == start {
                return true;
            }
            if seen.insert(next.clone()) {
                path.push(next.clone());
                if walk(graph, next, start, path, seen) {
                    return true;
                }
                path.pop();
            }
        }
        false
    }
    let mut path = vec![start.to_string()];
    let mut seen = BTreeSet::new();
    walk(graph, start, start, &mut path, &mut seen).then(|| {
        path.push(start.to_string());
        path
    })
}

#[test]
fn no_cycles_between_top_level_modules() {
    let graph = module_graph();
    assert!(graph.len() >= 10, "the module graph looks empty: {graph:?}");
    let mut cycles = Vec::new();
    for m in graph.keys() {
        if let Some(c) = cycle_from(&graph, m) {
            cycles.push(c.join(" -> "));
        }
    }
    assert!(
        cycles.is_empty(),
        "modules must use only the stages above them; cycles:\n{}",
        cycles.join("\n")
    );
}

#[test]
fn newton_euler_does_not_read_constraint_rows() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    let forbidden = [
        "Row",
        "constraints",
        "row_grad",
        "row_value",
        "square_jacobian",
        "dp_dq",
        "scaled_jacobian",
        "rows_of",
    ];
    let mut found = Vec::new();
    for f in files
        .iter()
        .filter(|f| top_module(&src, f) == "newton_euler")
    {
        let code = code_only(&std::fs::read_to_string(f).expect("readable"));
        // whole identifiers only
        let idents: BTreeSet<&str> = code
            .split(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
            .collect();
        for name in forbidden {
            if idents.contains(name) {
                found.push(format!("{}: {name}", f.display()));
            }
        }
    }
    assert!(
        found.is_empty(),
        "the cross-check must be assembled from the joints' geometry, not from the constraint rows:\n{}",
        found.join("\n")
    );
}

#[test]
fn the_reader_sees_edges_and_cycles() {
    // the parser itself: a group import, an inline path, a comment and a string that are not edges
    let code = code_only(
        "use crate::{model::Model, error::{Error, quoted_list}};\n// crate::report\nlet s = \"crate::check\"; crate::fmt::fmt_num(1.0);",
    );
    let refs = crate_refs(&code);
    let want: BTreeSet<String> = ["error", "fmt", "model"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    assert_eq!(refs, want);
    let mut g: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    g.entry("a".into()).or_default().insert("b".into());
    g.entry("b".into()).or_default().insert("c".into());
    assert!(cycle_from(&g, "a").is_none());
    g.entry("c".into()).or_default().insert("a".into());
    assert_eq!(
        cycle_from(&g, "a").map(|c| c.join(" -> ")).as_deref(),
        Some("a -> b -> c -> a")
    );
}
