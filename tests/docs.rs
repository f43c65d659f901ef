//! The book (`docs/src`) against itself and the code: every internal link reaches a page and a
//! heading that exist, every page is in the table of contents, and the reference tables of
//! scene fields, command-line flags and summary keys list exactly what the code has, so a field,
//! flag or key added without its documentation fails here.

use crate::util::hopsim;
use hopsim::scene::SceneFile;
use serde_json::Value;
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

fn book_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/src")
}

/// Every Markdown page of the book, by its path relative to `docs/src`, with its text.
fn pages() -> BTreeMap<String, String> {
    fn walk(dir: &Path, root: &Path, out: &mut BTreeMap<String, String>) {
        let mut entries: Vec<_> = std::fs::read_dir(dir)
            .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
            .map(|e| e.expect("a directory entry").path())
            .collect();
        entries.sort();
        for path in entries {
            if path.is_dir() {
                walk(&path, root, out);
            } else if path.extension().is_some_and(|x| x == "md") {
                let rel = path.strip_prefix(root).expect("under the book");
                let text = std::fs::read_to_string(&path).expect("a page in UTF-8");
                out.insert(rel.to_string_lossy().replace('\\', "/"), text);
            }
        }
    }
    let mut out = BTreeMap::new();
    walk(&book_dir(), &book_dir(), &mut out);
    out
}

fn page(name: &str) -> String {
    std::fs::read_to_string(book_dir().join(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// The page's lines outside fenced code blocks.
fn prose_lines(text: &str) -> Vec<&str> {
    let mut fenced = false;
    let mut out = Vec::new();
    for line in text.lines() {
        if line.trim_start().starts_with("```") {
            fenced = !fenced;
        } else if !fenced {
            out.push(line);
        }
    }
    out
}

/// A line with its inline code spans removed (a `[x](y)` inside backticks is not a link).
fn without_code_spans(line: &str) -> String {
    let mut out = String::new();
    let mut in_code = false;
    for c in line.chars() {
        if c == '`' {
            in_code = !in_code;
        } else if !in_code {
            out.push(c);
        }
    }
    out
}

/// mdBook's id of a heading: its text lowercased, whitespace to `-`, only alphanumerics, `-`
/// and `_` kept (`mdbook-html`'s `id_from_content`); the markup of code and emphasis is not
/// part of the text.
fn heading_id(heading: &str) -> String {
    let mut text = String::new();
    let mut rest = heading;
    // A link in a heading keeps its text only.
    while let Some(open) = rest.find('[') {
        text.push_str(&rest[..open]);
        let after = &rest[open + 1..];
        match (after.find("]("), after.find(')')) {
            (Some(close), Some(end)) if close < end => {
                text.push_str(&after[..close]);
                rest = &after[end + 1..];
            }
            _ => {
                text.push('[');
                rest = after;
            }
        }
    }
    text.push_str(rest);
    text.trim()
        .to_lowercase()
        .chars()
        .filter(|&c| c != '`' && c != '*')
        .filter_map(|c| {
            if c.is_alphanumeric() || c == '_' || c == '-' {
                Some(c)
            } else if c.is_whitespace() {
                Some('-')
            } else {
                None
            }
        })
        .collect()
}

/// The ids of a page's headings, a repeated one with mdBook's `-1`, `-2`, … suffixes.
fn anchors(text: &str) -> BTreeSet<String> {
    let mut seen: BTreeMap<String, usize> = BTreeMap::new();
    let mut out = BTreeSet::new();
    for line in prose_lines(text) {
        let trimmed = line.trim_start_matches('#');
        if line.starts_with('#') && trimmed.starts_with(' ') {
            let id = heading_id(trimmed);
            let n = seen.entry(id.clone()).or_insert(0);
            out.insert(if *n == 0 { id } else { format!("{id}-{n}") });
            *n += 1;
        }
    }
    out
}

/// The targets of a page's Markdown links and images, with their line numbers.
fn link_targets(text: &str) -> Vec<(usize, String)> {
    let mut out = Vec::new();
    let mut fenced = false;
    for (n, line) in text.lines().enumerate() {
        if line.trim_start().starts_with("```") {
            fenced = !fenced;
            continue;
        }
        if fenced {
            continue;
        }
        let line = without_code_spans(line);
        let mut rest = line.as_str();
        while let Some(i) = rest.find("](") {
            let after = &rest[i + 2..];
            let end = after.find(')').unwrap_or(after.len());
            let target = after[..end].split_whitespace().next().unwrap_or("");
            out.push((n + 1, target.to_string()));
            rest = &after[end..];
        }
    }
    out
}

#[test]
fn every_internal_link_reaches_a_page_and_heading_that_exist() {
    let pages = pages();
    let ids: BTreeMap<&String, BTreeSet<String>> = pages
        .iter()
        .map(|(name, text)| (name, anchors(text)))
        .collect();
    let mut broken = Vec::new();
    let mut checked = 0;
    for (name, text) in &pages {
        let dir = Path::new(name).parent().unwrap_or(Path::new(""));
        for (line, target) in link_targets(text) {
            if target.is_empty() || target.contains("://") || target.starts_with("mailto:") {
                continue;
            }
            checked += 1;
            let (file, anchor) = match target.split_once('#') {
                Some((file, anchor)) => (file, Some(anchor)),
                None => (target.as_str(), None),
            };
            let resolved = if file.is_empty() {
                name.clone()
            } else {
                normalize(&dir.join(file))
            };
            if !book_dir().join(&resolved).exists() {
                broken.push(format!("{name}:{line}: `{target}`: no file {resolved}"));
                continue;
            }
            if let Some(anchor) = anchor {
                match ids.get(&resolved) {
                    Some(set) if set.contains(anchor) => {}
                    Some(_) => broken.push(format!(
                        "{name}:{line}: `{target}`: {resolved} has no heading #{anchor}"
                    )),
                    None => broken.push(format!(
                        "{name}:{line}: `{target}`: {resolved} is not a page"
                    )),
                }
            }
        }
    }
    assert!(checked > 50, "only {checked} internal links found");
    assert!(broken.is_empty(), "broken links:\n{}", broken.join("\n"));
}

/// `a/../b.md` as `b.md`, with `/` separators.
fn normalize(path: &Path) -> String {
    let mut parts: Vec<String> = Vec::new();
    for c in path.components() {
        match c {
            std::path::Component::ParentDir => {
                parts.pop();
            }
            std::path::Component::Normal(p) => parts.push(p.to_string_lossy().into_owned()),
            _ => {}
        }
    }
    parts.join("/")
}

#[test]
fn every_page_is_in_the_table_of_contents() {
    let summary = page("SUMMARY.md");
    let listed: BTreeSet<String> = link_targets(&summary).into_iter().map(|(_, t)| t).collect();
    let orphans: Vec<_> = pages()
        .into_keys()
        .filter(|name| name != "SUMMARY.md" && !listed.contains(name))
        .collect();
    assert!(orphans.is_empty(), "pages not in SUMMARY.md: {orphans:?}");
}

#[test]
fn the_link_check_sees_headings_as_mdbook_names_them() {
    // The ids mdBook 0.5 gives these headings (read from its HTML output).
    assert_eq!(
        heading_id(" The `hopsim run` command"),
        "the-hopsim-run-command"
    );
    assert_eq!(
        heading_id(" (i) Impulsive brake: stride ≈ 0 and hop angle α + β — holds"),
        "i-impulsive-brake-stride--0-and-hop-angle-α--β--holds"
    );
    assert_eq!(
        heading_id(" Engine model (`src/engine/`)"),
        "engine-model-srcengine"
    );
    let twice = anchors("# A\n## B\n### B\n```\n# not a heading\n```\n");
    let want: BTreeSet<String> = ["a", "b", "b-1"].iter().map(|s| s.to_string()).collect();
    assert_eq!(twice, want);
    let links = link_targets("[x](a.md#b) `[y](no.md)` ![z](f.svg)\n```\n[w](code.md)\n```\n");
    let targets: Vec<_> = links.into_iter().map(|(_, t)| t).collect();
    assert_eq!(targets, ["a.md#b", "f.svg"]);
}

/// The first cells of a page's table rows that are one code span, e.g. `` `hopper.mass` ``,
/// within the part of the page from the heading `from` to the next heading of its level or
/// above (the whole page without `from`).
fn table_keys(text: &str, from: Option<&str>) -> Vec<String> {
    let mut inside = from.is_none();
    let mut level = 0;
    let mut out = Vec::new();
    for line in prose_lines(text) {
        if line.starts_with('#') {
            let depth = line.chars().take_while(|&c| c == '#').count();
            if let Some(from) = from {
                if line.trim_start_matches('#').trim() == from {
                    inside = true;
                    level = depth;
                    continue;
                }
                if inside && depth <= level {
                    inside = false;
                }
            }
        }
        if !inside {
            continue;
        }
        let Some(row) = line.strip_prefix("| `") else {
            continue;
        };
        if let Some((key, rest)) = row.split_once('`')
            && rest.trim_start().starts_with('|')
        {
            out.push(key.to_string());
        }
    }
    out
}

/// A scene with every optional part present, so that its fields all appear in its JSON tree.
const EVERY_PART: &str = r#"Scene(
    name: "every part",
    hopper: (
        mass: 2.3, inertia: 0.013, flywheel_inertia: 9.5e-4, spike_length: 0.168,
        spike_angle_deg: 45.0, spikes: Custom([45.0, -45.0, 135.0, -135.0]), body_radius: Some(0.09),
        spike_suspension: Some((stiffness: 200.0, damping: 10.0, stroke: 0.04, preload: 0.1)),
    ),
    environment: (
        gravity: 5.8e-3, slope_deg: 0.0,
        terrain: Generated(length: 10.0, spacing: 0.01, seed: 3,
            roughness: Some((rms: 0.01, correlation: 0.5, hurst: 0.8)),
            boulders: Some((density: 0.2, d_min: 0.05, d_max: 1.0, exponent: 3.0))),
        contact: (stiffness: 1.0e4, damping: 1.0e3, friction: 1.0, law: KelvinVoigt,
            restitution: Some(0.3)),
        start_x: 0.0, start_height: Some(1.0), start_velocity: (0.0, 0.0), start_angle_deg: 0.0,
        start_rate_radps: 0.0,
    ),
    maneuver: (
        flywheel_rpm: 1500.0, brake: Constant(torque: 6.0), spin_up: Some(1e-3), hold_s: 1.0,
        motor: (max_torque: Some(0.1), max_rpm: Some(6000.0), max_power: Some(10.0)),
        program: Some([WaitRest]),
    ),
    simulation: (
        formulation: Coupled, initial_penetration: Some(1e-4), dt: 1e-4, flight_dt: 1.0,
        stop: Time(30.0), integrator: Rosenbrock, rtol: 1e-8, atol: 1e-10,
        output_interval: Some(0.01), max_time: 3600.0,
    ),
)"#;

/// The dotted paths of a scene's JSON tree as `--set` writes them: the leaves (a number, a
/// string, a list, `None`), and the inner nodes; a variant's tag (`{"Constant": {...}}`) is
/// not part of a path.
fn scene_paths(v: &Value, path: &str, leaves: &mut BTreeSet<String>, inner: &mut BTreeSet<String>) {
    match v {
        Value::Object(map) => {
            if map.len() == 1 {
                let (tag, value) = map.iter().next().expect("one entry");
                if tag.starts_with(|c: char| c.is_ascii_uppercase()) {
                    return scene_paths(value, path, leaves, inner);
                }
            }
            if !path.is_empty() {
                inner.insert(path.to_string());
            }
            for (k, value) in map {
                let child = if path.is_empty() {
                    k.clone()
                } else {
                    format!("{path}.{k}")
                };
                scene_paths(value, &child, leaves, inner);
            }
        }
        _ => {
            leaves.insert(path.to_string());
        }
    }
}

#[test]
fn the_scene_field_table_lists_every_field_of_the_schema() {
    let mut texts = vec![("every part".to_string(), EVERY_PART.to_string())];
    for dir in ["scenes", "scenes/control"] {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join(dir);
        let mut files: Vec<_> = std::fs::read_dir(&dir)
            .expect("the shipped scenes")
            .map(|e| e.expect("an entry").path())
            .filter(|p| p.extension().is_some_and(|x| x == "ron"))
            .collect();
        files.sort();
        for f in files {
            texts.push((
                f.display().to_string(),
                std::fs::read_to_string(&f).expect("RON"),
            ));
        }
    }
    let (mut leaves, mut inner) = (BTreeSet::new(), BTreeSet::new());
    for (origin, text) in &texts {
        let file = SceneFile::from_ron(text, origin).unwrap_or_else(|e| panic!("{e}"));
        let tree = serde_json::to_value(&file).expect("a scene as JSON");
        scene_paths(&tree, "", &mut leaves, &mut inner);
    }
    // Sanity: the walk reaches into options, variants and nested structs.
    for path in [
        "hopper.spike_suspension.preload",
        "environment.terrain.roughness.hurst",
        "environment.terrain.file",
        "maneuver.brake.torque",
        "maneuver.motor.max_power",
    ] {
        assert!(leaves.contains(path), "{path} not reached: {leaves:?}");
    }
    let documented: BTreeSet<String> = table_keys(&page("scenes.md"), Some("Every field"))
        .into_iter()
        .collect();
    let missing: Vec<_> = leaves.difference(&documented).collect();
    assert!(
        missing.is_empty(),
        "scene fields without a row in docs/src/scenes.md: {missing:?}"
    );
    let unknown: Vec<_> = documented
        .iter()
        .filter(|p| !leaves.contains(*p) && !inner.contains(*p))
        .collect();
    assert!(
        unknown.is_empty(),
        "rows in docs/src/scenes.md for fields the schema does not have: {unknown:?}"
    );
}

/// A command's arguments and long flags as its `--help` lists them (`--help` itself left out).
fn help_arguments(command: &str) -> BTreeSet<String> {
    let out = hopsim(&[command, "--help"]);
    assert!(out.status.success(), "hopsim {command} --help failed");
    let text = String::from_utf8(out.stdout).expect("UTF-8 help");
    let mut args = BTreeSet::new();
    for line in text.lines() {
        let line = line.trim_start();
        let token = line.split_whitespace().next().unwrap_or("");
        if let Some(name) = token.strip_prefix('<') {
            args.insert(
                name.trim_end_matches("...")
                    .trim_end_matches('>')
                    .to_string(),
            );
        } else if token.starts_with("--") || token == "-h," {
            let flag = line
                .split_whitespace()
                .find(|t| t.starts_with("--"))
                .expect("a long flag");
            if flag != "--help" {
                args.insert(flag.to_string());
            }
        }
    }
    args
}

#[test]
fn the_cli_reference_lists_every_command_and_flag() {
    let out = hopsim(&["--help"]);
    let text = String::from_utf8(out.stdout).expect("UTF-8 help");
    let commands: Vec<String> = text
        .lines()
        .skip_while(|l| !l.starts_with("Commands:"))
        .skip(1)
        .take_while(|l| !l.trim().is_empty())
        .filter_map(|l| l.split_whitespace().next().map(str::to_string))
        .filter(|c| c != "help")
        .collect();
    assert!(commands.len() >= 8, "commands: {commands:?}");
    let cli = page("cli.md");
    let mut wrong = Vec::new();
    for command in &commands {
        let heading = format!("`hopsim {command}`");
        let documented: BTreeSet<String> = table_keys(&cli, Some(&heading)).into_iter().collect();
        if documented.is_empty() {
            wrong.push(format!("no section ### {heading} with a table"));
            continue;
        }
        let actual = help_arguments(command);
        for a in actual.difference(&documented) {
            wrong.push(format!("hopsim {command}: `{a}` is not documented"));
        }
        for a in documented.difference(&actual) {
            wrong.push(format!(
                "hopsim {command}: `{a}` is documented but not a flag"
            ));
        }
    }
    assert!(wrong.is_empty(), "docs/src/cli.md:\n{}", wrong.join("\n"));
}

#[test]
fn the_summary_key_tables_list_every_key_in_order() {
    let keys = page("summary_keys.md");
    let documented = table_keys(&keys, Some("The scalar keys"));
    let code: Vec<String> = hopsim::SUMMARY_KEYS
        .iter()
        .map(|k| k.name.to_string())
        .collect();
    assert_eq!(
        documented, code,
        "docs/src/summary_keys.md against SUMMARY_KEYS"
    );
    let documented = table_keys(&keys, Some("Traverse keys"));
    let code: Vec<String> = hopsim::montecarlo::TRAVERSE_KEYS
        .iter()
        .map(|k| k.to_string())
        .collect();
    assert_eq!(
        documented, code,
        "docs/src/summary_keys.md against TRAVERSE_KEYS"
    );
}
