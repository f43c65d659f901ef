//! ARCHITECTURE.md's invariants, checked over the sources under src/ (rust-analyzer's `tidy`
//! test is the model). Each check is a function of (path, source text) or of the whole set of
//! files, so the tests at the end can feed it a synthetic violation and see it reported.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// A source file: its path relative to src/ with `/` separators, and its text.
struct Source {
    path: String,
    text: String,
}

fn sources() -> Vec<Source> {
    fn walk(dir: &Path, root: &Path, out: &mut Vec<Source>) {
        let mut entries: Vec<_> = std::fs::read_dir(dir)
            .expect("src/ is readable")
            .map(|e| e.expect("a directory entry").path())
            .collect();
        entries.sort();
        for p in entries {
            if p.is_dir() {
                walk(&p, root, out);
            } else if p.extension().is_some_and(|e| e == "rs") {
                let rel = p.strip_prefix(root).expect("under src/");
                out.push(Source {
                    path: rel.to_string_lossy().replace('\\', "/"),
                    text: std::fs::read_to_string(&p).expect("a UTF-8 source"),
                });
            }
        }
    }
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut out = Vec::new();
    walk(&root, &root, &mut out);
    assert!(out.len() > 20, "found only {} sources", out.len());
    out
}

/// The code lines of a file (comments, doc comments included, left out), 1-based numbers.
fn code_lines(text: &str) -> impl Iterator<Item = (usize, &str)> {
    text.lines().enumerate().filter_map(|(i, l)| {
        let code = l.split("//").next().unwrap_or("");
        (!code.trim().is_empty()).then_some((i + 1, code))
    })
}

/// The top-level module a file belongs to: `scene/validate.rs` → `scene`, `analytic.rs` →
/// `analytic`, `lib.rs` → `lib`.
fn top_module(path: &str) -> &str {
    let first = path.split('/').next().unwrap_or(path);
    first.strip_suffix(".rs").unwrap_or(first)
}

/// `a::b::c` paths after `prefix` (`crate::`, `super::`) on code lines, with `{…}` groups
/// expanded one level: `crate::{x, y::z}` gives `x` and `y::z`.
fn paths_after(text: &str, prefix: &str) -> Vec<(usize, String)> {
    let mut out = Vec::new();
    for (n, line) in code_lines(text) {
        let mut rest = line;
        while let Some(i) = rest.find(prefix) {
            // `crate::` inside a longer identifier (`xcrate::`) is not a path start.
            let before = rest[..i].chars().last();
            rest = &rest[i + prefix.len()..];
            if before.is_some_and(|c| c.is_alphanumeric() || c == '_') {
                continue;
            }
            if let Some(group) = rest.strip_prefix('{') {
                let end = group.find('}').unwrap_or(group.len());
                for item in group[..end].split(',') {
                    let item = item.trim();
                    if !item.is_empty() {
                        out.push((n, ident_path(item)));
                    }
                }
            } else {
                out.push((n, ident_path(rest)));
            }
        }
    }
    out
}

fn ident_path(s: &str) -> String {
    s.chars()
        .take_while(|c| c.is_alphanumeric() || *c == '_' || *c == ':')
        .collect::<String>()
        .trim_end_matches(':')
        .to_string()
}

/// Names that lib.rs re-exports at the crate root, mapped to their module: `pub use
/// summary::{Event, …}` makes `crate::Event` a use of `summary`.
fn root_reexports(lib: &str) -> BTreeMap<String, String> {
    let mut map = BTreeMap::new();
    for (_, line) in code_lines(lib) {
        let Some(rest) = line.trim().strip_prefix("pub use ") else {
            continue;
        };
        let Some((module, names)) = rest.split_once("::{") else {
            continue;
        };
        for name in names.trim_end_matches("};").split(',') {
            map.insert(name.trim().to_string(), module.trim().to_string());
        }
    }
    map
}

/// The top-level modules a file uses through `crate::` paths (root re-exports resolved).
fn crate_uses(src: &Source, reexports: &BTreeMap<String, String>) -> BTreeSet<String> {
    paths_after(&src.text, "crate::")
        .into_iter()
        .filter_map(|(_, p)| {
            let head = p.split("::").next()?.to_string();
            Some(reexports.get(&head).cloned().unwrap_or(head))
        })
        .filter(|m| !m.is_empty() && m != "self")
        .collect()
}

/// `(file, line, what)` of every violation.
type Violations = Vec<(String, usize, String)>;

/// A file under one of `dirs` (top-level modules) that names any of `forbidden` (a crate or
/// a `crate::` module).
fn check_no_imports(src: &Source, dirs: &[&str], forbidden: &[&str]) -> Violations {
    if !dirs.contains(&top_module(&src.path)) {
        return Vec::new();
    }
    let mut out = Vec::new();
    for (n, line) in code_lines(&src.text) {
        for f in forbidden {
            let hit = if f.contains('_') && !f.starts_with("crate") {
                line.contains(f)
            } else {
                paths_after(line, "crate::")
                    .iter()
                    .any(|(_, p)| p.split("::").next() == f.strip_prefix("crate::"))
            };
            if hit {
                out.push((src.path.clone(), n, format!("uses {f}")));
            }
        }
    }
    out
}

/// The library prints nothing: only main.rs may use print!/println!/eprint!/eprintln!/dbg!.
fn check_no_printing(src: &Source) -> Violations {
    if src.path == "main.rs" {
        return Vec::new();
    }
    let macros = ["print!(", "println!(", "eprint!(", "eprintln!(", "dbg!("];
    code_lines(&src.text)
        .filter(|(_, l)| {
            macros.iter().any(|m| {
                l.match_indices(m).any(|(i, _)| {
                    // `eprintln!(` contains `println!(`: count a macro only at a name start.
                    !l[..i]
                        .chars()
                        .last()
                        .is_some_and(|c| c.is_alphanumeric() || c == '_')
                })
            })
        })
        .map(|(n, l)| (src.path.clone(), n, format!("prints: {}", l.trim())))
        .collect()
}

/// Files over the line limit, but the integrator (its Butcher and Rosenbrock tableaux are
/// long tables) and the files named in `pending`.
fn check_length(src: &Source, limit: usize, pending: &[&str]) -> Violations {
    let n = src.text.lines().count();
    if n > limit && src.path != "reduced/integrator.rs" && !pending.contains(&src.path.as_str()) {
        vec![(src.path.clone(), n, format!("{n} lines > {limit}"))]
    } else {
        Vec::new()
    }
}

/// Degrees and rpm become SI only in `Scene::params` (src/scene/params.rs). The trajectory
/// SVG reads back the `angle_deg` column the models wrote, which is output, not input.
fn check_unit_conversions(src: &Source) -> Violations {
    let allowed = ["scene/params.rs", "common/params.rs"];
    if allowed.contains(&src.path.as_str()) {
        return Vec::new();
    }
    code_lines(&src.text)
        .filter(|(_, l)| {
            let reads_back = src.path == "output/trajectory_svg.rs" && l.contains("get(ia)?");
            (l.contains("to_radians") || l.contains("rpm_to_radps(")) && !reads_back
        })
        .map(|(n, l)| (src.path.clone(), n, format!("converts units: {}", l.trim())))
        .collect()
}

/// A cycle in a directed graph, as the list of its nodes, if there is one.
fn find_cycle(edges: &BTreeMap<String, BTreeSet<String>>) -> Option<Vec<String>> {
    fn visit(
        n: &str,
        edges: &BTreeMap<String, BTreeSet<String>>,
        stack: &mut Vec<String>,
        done: &mut BTreeSet<String>,
    ) -> Option<Vec<String>> {
        if let Some(i) = stack.iter().position(|s| s == n) {
            let mut cycle = stack[i..].to_vec();
            cycle.push(n.to_string());
            return Some(cycle);
        }
        if done.contains(n) {
            return None;
        }
        stack.push(n.to_string());
        for m in edges.get(n).into_iter().flatten() {
            if let Some(c) = visit(m, edges, stack, done) {
                return Some(c);
            }
        }
        stack.pop();
        done.insert(n.to_string());
        None
    }
    let mut done = BTreeSet::new();
    for n in edges.keys() {
        if let Some(c) = visit(n, edges, &mut Vec::new(), &mut done) {
            return Some(c);
        }
    }
    None
}

/// Top-level modules that use each other, through `crate::` paths.
fn module_graph(srcs: &[Source]) -> BTreeMap<String, BTreeSet<String>> {
    let lib = srcs
        .iter()
        .find(|s| s.path == "lib.rs")
        .map(|s| s.text.as_str());
    let reexports = root_reexports(lib.unwrap_or(""));
    let mut edges: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for s in srcs {
        let from = top_module(&s.path);
        if from == "lib" || from == "main" {
            continue;
        }
        for to in crate_uses(s, &reexports) {
            if to != from {
                edges.entry(from.to_string()).or_default().insert(to);
            }
        }
    }
    edges
}

/// Sibling files of one folder that use each other through `super::` paths (a use of the
/// folder's mod.rs itself is a use of the parent, not of a sibling).
fn submodule_graph(srcs: &[Source], folder: &str) -> BTreeMap<String, BTreeSet<String>> {
    let mut edges: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    let prefix = format!("{folder}/");
    for s in srcs {
        let Some(file) = s.path.strip_prefix(&prefix) else {
            continue;
        };
        let Some(from) = file.strip_suffix(".rs").filter(|f| !f.contains('/')) else {
            continue;
        };
        if from == "mod" {
            continue;
        }
        let siblings: BTreeSet<String> = srcs
            .iter()
            .filter_map(|o| o.path.strip_prefix(&prefix)?.strip_suffix(".rs"))
            .map(str::to_string)
            .collect();
        for (_, p) in paths_after(&s.text, "super::") {
            let head = p.split("::").next().unwrap_or("").to_string();
            if head != from && siblings.contains(&head) {
                edges.entry(from.to_string()).or_default().insert(head);
            }
        }
    }
    edges
}

/// Every invariant over a set of sources; `pending` are files allowed over the line limit.
fn check_all(srcs: &[Source], pending: &[&str]) -> Violations {
    let mut out = Vec::new();
    for s in srcs {
        out.extend(check_no_imports(
            s,
            &["analytic", "reduced"],
            &["rapier2d_f64"],
        ));
        out.extend(check_no_imports(
            s,
            &["scene", "summary", "common"],
            &[
                "crate::analytic",
                "crate::reduced",
                "crate::engine",
                "rapier2d_f64",
            ],
        ));
        out.extend(check_no_imports(
            s,
            &["output"],
            &["crate::reduced", "crate::engine", "rapier2d_f64"],
        ));
        out.extend(check_no_printing(s));
        out.extend(check_length(s, 600, pending));
        if s.path == "engine/run.rs" {
            // The file of `Engine::step`: the stages' order at a glance.
            out.extend(check_length(s, 300, pending));
        }
        out.extend(check_unit_conversions(s));
    }
    let graphs = [
        ("top-level modules", module_graph(srcs)),
        ("scene/", submodule_graph(srcs, "scene")),
        ("study/", submodule_graph(srcs, "study")),
        ("output/", submodule_graph(srcs, "output")),
        ("reduced/", submodule_graph(srcs, "reduced")),
        ("engine/", submodule_graph(srcs, "engine")),
    ];
    for (what, g) in graphs {
        if let Some(c) = find_cycle(&g) {
            out.push((
                what.to_string(),
                0,
                format!("module cycle {}", c.join(" → ")),
            ));
        }
    }
    out
}

#[test]
fn the_sources_keep_every_invariant_of_architecture_md() {
    let v = check_all(&sources(), &[]);
    let report: Vec<String> = v
        .iter()
        .map(|(f, n, what)| format!("src/{f}:{n}: {what}"))
        .collect();
    assert!(report.is_empty(), "\n{}", report.join("\n"));
}

fn src(path: &str, text: &str) -> Source {
    Source {
        path: path.into(),
        text: text.into(),
    }
}

#[test]
fn each_check_reports_a_deliberate_violation() {
    let bad = [
        src("reduced/model.rs", "use rapier2d_f64::math::Vector;\n"),
        src("scene/validate.rs", "use crate::analytic;\n"),
        src("summary.rs", "fn f() { crate::engine::simulate(s) }\n"),
        src("output/plot.rs", "use crate::{Error, engine::Ground};\n"),
        src("study/sweep.rs", "fn f() { eprintln!(\"{n} failed\"); }\n"),
        src(
            "engine/hopper.rs",
            "let a = scene.hopper.spike_angle_deg.to_radians();\n",
        ),
        src("analytic.rs", &"let x = 1;\n".repeat(601)),
    ];
    for s in &bad {
        let v = check_all(std::slice::from_ref(s), &[]);
        assert!(!v.is_empty(), "{}: no violation reported", s.path);
        assert!(v.iter().all(|(f, _, _)| *f == s.path), "{v:?}");
    }
    // The same lines in a comment, or printing in main.rs, are no violation.
    let fine = [
        src(
            "reduced/model.rs",
            "// unlike rapier2d_f64, no contact solver\n",
        ),
        src("engine/run.rs", "/// println!(\"{:?}\", engine.state());\n"),
        src("main.rs", "fn main() { println!(\"ok\"); }\n"),
        src("reduced/integrator.rs", &"let x = 1;\n".repeat(900)),
    ];
    for s in &fine {
        assert_eq!(
            check_all(std::slice::from_ref(s), &[]),
            Vec::new(),
            "{}",
            s.path
        );
    }
}

#[test]
fn a_module_cycle_is_reported_with_its_path() {
    let lib = src("lib.rs", "pub use summary::{Model, Summary};\n");
    let cycle = [
        lib,
        src("scene/validate.rs", "use crate::analytic;\n"),
        src("analytic.rs", "use crate::scene::{Params, Scene};\n"),
        src("study/plan.rs", "use super::sweep::check_distance;\n"),
        src("study/sweep.rs", "use super::plan::{Plan, plan};\n"),
        src("study/mod.rs", "mod plan;\nmod sweep;\n"),
        src("summary.rs", "use crate::output::text;\n"),
        src("output/text.rs", "use crate::Summary;\n"),
    ];
    let v = check_all(&cycle, &[]);
    let cycles: Vec<&str> = v
        .iter()
        .filter(|(_, _, w)| w.starts_with("module cycle"))
        .map(|(f, _, w)| {
            assert!(f == "top-level modules" || f == "study/", "{f}");
            w.as_str()
        })
        .collect();
    assert!(
        cycles
            .iter()
            .any(|c| c.contains("plan") && c.contains("sweep")),
        "{cycles:?}"
    );
    assert!(
        cycles
            .iter()
            .any(|c| c.contains("analytic") || c.contains("summary")),
        "{cycles:?}"
    );
    // `crate::Summary` resolves through lib.rs's re-export to `summary`.
    let g = module_graph(&cycle);
    assert!(g["output"].contains("summary"), "{g:?}");
}
