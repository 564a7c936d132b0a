//! The planner's modules import one another without a circle: read from the sources, each
//! module of `src/plan/` (a file, or a folder's `mod.rs`) and the modules its code names
//! (`crate::plan::…` and `super::…` paths, tests and comments left out), no module reaches
//! itself again. A module naming its own descendants or ancestors is not counted (a folder's
//! parts implement its types).

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

type Module = Vec<String>;

fn files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        panic!("cannot read {}", dir.display());
    };
    for e in entries.flatten() {
        let p = e.path();
        if p.is_dir() {
            files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// `src/plan/net/pairs/mod.rs` → `[plan, net, pairs]`.
fn module_of(root: &Path, file: &Path) -> Module {
    let rel = file.strip_prefix(root).unwrap_or(file).with_extension("");
    let mut m: Module = vec!["plan".into()];
    m.extend(rel.iter().map(|c| c.to_string_lossy().into_owned()));
    if m.last().is_some_and(|l| l == "mod") {
        m.pop();
    }
    m
}

/// The code of a file: comments and the `mod tests { … }` block left out.
fn code(text: &str) -> String {
    let body = text.split("#[cfg(test)]\nmod tests {").next().unwrap_or("");
    body.lines()
        .filter(|l| !l.trim_start().starts_with("//"))
        .collect::<Vec<_>>()
        .join("\n")
}

/// The longest prefix of `path` that is a module.
fn known(path: Module, modules: &BTreeSet<Module>) -> Option<Module> {
    (1..=path.len())
        .rev()
        .map(|n| path[..n].to_vec())
        .find(|p| modules.contains(p))
}

/// The path segments after `start` in `s` (`a::b::{c, d}` gives `[a, b]`, then each of the
/// braces' first names).
fn paths_after(s: &str, start: &str) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    for (at, _) in s.match_indices(start) {
        if at > 0 && s[..at].ends_with(|c: char| c.is_alphanumeric() || c == '_' || c == ':') {
            continue;
        }
        let rest = &s[at + start.len()..];
        let mut segs = Vec::new();
        let mut r = rest;
        while let Some(tail) = r.strip_prefix("::") {
            let name: String = tail
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .collect();
            if name.is_empty() {
                if let Some(inner) = tail.strip_prefix('{') {
                    let inner = inner.split('}').next().unwrap_or("");
                    for item in inner.split(',') {
                        let mut p = segs.clone();
                        p.extend(item.trim().split("::").map(|x| x.trim().to_string()));
                        out.push(p);
                    }
                }
                break;
            }
            r = &tail[name.len()..];
            segs.push(name);
        }
        out.push(segs);
    }
    out
}

#[test]
fn no_module_of_the_planner_imports_one_that_imports_it_back() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src/plan");
    let mut all = Vec::new();
    files(&root, &mut all);
    let sources: Vec<(Module, String)> = all
        .iter()
        .filter(|f| !f.ends_with("tests.rs") && !f.ends_with("fixtures.rs"))
        .map(|f| {
            (
                module_of(&root, f),
                code(&std::fs::read_to_string(f).unwrap_or_default()),
            )
        })
        .collect();
    let modules: BTreeSet<Module> = sources.iter().map(|(m, _)| m.clone()).collect();
    assert!(
        modules.len() > 20,
        "the planner's modules are found: {modules:?}"
    );
    let related = |a: &Module, b: &Module| a.starts_with(b) || b.starts_with(a);
    let mut edges: BTreeMap<Module, BTreeSet<Module>> = BTreeMap::new();
    for (m, text) in &sources {
        let mut to = BTreeSet::new();
        for p in paths_after(text, "crate::plan") {
            let mut full: Module = vec!["plan".into()];
            full.extend(p);
            to.extend(known(full, &modules));
        }
        for p in paths_after(text, "super") {
            let mut full = m[..m.len() - 1].to_vec();
            full.extend(p);
            to.extend(known(full, &modules));
        }
        to.retain(|t| !related(m, t));
        edges.insert(m.clone(), to);
    }
    assert!(
        edges.values().map(BTreeSet::len).sum::<usize>() > 20,
        "imports are read"
    );
    // Each module alone, then each folder of `plan/` as one (its parts' imports its own).
    let folded: BTreeMap<Module, BTreeSet<Module>> =
        edges.iter().fold(BTreeMap::new(), |mut acc, (m, to)| {
            let fold = |x: &Module| x[..x.len().min(3)].to_vec();
            let from = fold(m);
            let to: BTreeSet<Module> = to.iter().map(fold).filter(|t| !related(&from, t)).collect();
            acc.entry(from).or_default().extend(to);
            acc
        });
    for graph in [&edges, &folded] {
        assert_no_circle(graph);
    }
}

/// A circle reached from `m`, if any (a depth-first search).
fn visit(
    m: &Module,
    edges: &BTreeMap<Module, BTreeSet<Module>>,
    state: &mut BTreeMap<Module, bool>,
    stack: &mut Vec<Module>,
) -> Option<Vec<Module>> {
    match state.get(m) {
        Some(true) => return None,
        Some(false) => {
            let from = stack.iter().position(|x| x == m).unwrap_or(0);
            return Some(stack[from..].to_vec());
        }
        None => {}
    }
    state.insert(m.clone(), false);
    stack.push(m.clone());
    for t in edges.get(m).into_iter().flatten() {
        if let Some(circle) = visit(t, edges, state, stack) {
            return Some(circle);
        }
    }
    stack.pop();
    state.insert(m.clone(), true);
    None
}

fn assert_no_circle(edges: &BTreeMap<Module, BTreeSet<Module>>) {
    let mut state = BTreeMap::new();
    for m in edges.keys() {
        let circle = visit(m, edges, &mut state, &mut Vec::new());
        assert!(
            circle.is_none(),
            "an import circle: {}",
            circle
                .unwrap_or_default()
                .iter()
                .map(|m| m.join("::"))
                .collect::<Vec<_>>()
                .join(" → ")
        );
    }
}
