//! The tree's layers, held by a test: each folder of `src/` is a layer, and a layer imports
//! only the layers below it; no two modules import each other, directly or round a circle.
//!
//! | layer | modules | may use |
//! |---|---|---|
//! | base | `error`, `options`, `parallel` | base |
//! | input | `input::*` (reading bytes) | base |
//! | solve | `solve::*` (solving and statistics) | base |
//! | model | `model::*` (the sensor's models and fits) | base, input, solve |
//! | data | `paper`, `simulate` | base, input, solve, model |
//! | earth | `earth::*` (the Earth's field, references) | base, input, solve, model |
//! | calibration | `calibration::*` (the pipeline, its outputs) | all of the above but data |
//! | shells | `wasm`, `bin` | everything |
//!
//! How it reads the code: every `crate::…` and `super::…` path in a file of `src/` (comments
//! and `#[cfg(test)]` items left out, and test files, `tests.rs` and `*_tests.rs`, skipped:
//! a test may build its data with any layer) is resolved to a *unit*, a module directly in a
//! layer folder (`model::orthogonality`, children included) or a top-level module (`error`).
//! Inside the core a path names the module that defines the item, not the crate root's
//! re-exports (`crate::model::sensor::OrthogonalityModel`, not `crate::OrthogonalityModel`),
//! so that the edge is the real one. Then:
//! 1. each edge runs from a layer to one it may use;
//! 2. the units' graph has no circle;
//! 3. inside a unit made of several files, the files other than its face (`mod.rs`) have no
//!    circle between them (a module's face may use its children and they may use it).
//!
//! A layer's own face (`model/mod.rs`) is read for rule 1. The check reads text, not Rust's
//! syntax: relative paths (`use child::…`) are not followed, and a brace inside a string in a
//! `#[cfg(test)]` item, or a `pub(in crate::…)` visibility, would mislead it (the tree has
//! neither).
#![cfg(not(target_arch = "wasm32"))]

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// The layer folders and top-level modules, each with its layer.
const LAYER_OF_TOP: &[(&str, &str)] = &[
    ("error", "base"),
    ("options", "base"),
    ("parallel", "base"),
    ("input", "input"),
    ("solve", "solve"),
    ("model", "model"),
    ("paper", "data"),
    ("simulate", "data"),
    ("earth", "earth"),
    ("calibration", "calibration"),
    ("wasm", "shell"),
    ("bin", "shell"),
];

/// Which layers each layer may use (its own included).
const MAY_USE: &[(&str, &[&str])] = &[
    ("base", &["base"]),
    ("input", &["base", "input"]),
    ("solve", &["base", "solve"]),
    ("model", &["base", "input", "solve", "model"]),
    ("data", &["base", "input", "solve", "model", "data"]),
    ("earth", &["base", "input", "solve", "model", "earth"]),
    (
        "calibration",
        &["base", "input", "solve", "model", "earth", "calibration"],
    ),
];

/// The folders that are layers (their modules are units of their own).
const LAYER_FOLDERS: &[&str] = &["input", "solve", "model", "earth", "calibration"];

/// One source file: its module path (`["model", "orthogonality", "start"]`) and its text.
struct Source {
    module: Vec<String>,
    is_face: bool,
    text: String,
}

fn read_sources(src: &Path) -> Vec<(String, String)> {
    let mut out = Vec::new();
    let mut stack = vec![src.to_path_buf()];
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
            } else if path.extension().is_some_and(|e| e == "rs") {
                let rel = path
                    .strip_prefix(src)
                    .unwrap()
                    .to_string_lossy()
                    .replace('\\', "/");
                out.push((rel, std::fs::read_to_string(&path).unwrap()));
            }
        }
    }
    out.sort();
    out
}

/// The module path of a file of `src/`; `None` for a test file.
fn module_of(rel: &str) -> Option<(Vec<String>, bool)> {
    let stem = rel.strip_suffix(".rs")?;
    let mut parts: Vec<String> = stem.split('/').map(str::to_string).collect();
    let last = parts.last()?.clone();
    if last == "tests" || last.ends_with("_tests") {
        return None;
    }
    if parts.first().is_some_and(|p| p == "bin") {
        return Some((vec!["bin".into()], false));
    }
    let is_face = last == "mod" || last == "main";
    if is_face {
        parts.pop();
    }
    if parts == ["lib"] {
        parts.clear();
    }
    Some((parts, is_face))
}

/// The text without comments and without the items under `#[cfg(test)]`.
fn code_of(text: &str) -> String {
    let no_comments: String = text
        .lines()
        .map(|l| match l.find("//") {
            Some(i) if !l[..i].contains('"') => &l[..i],
            _ => l,
        })
        .collect::<Vec<_>>()
        .join("\n");
    let mut out = String::new();
    let mut rest = no_comments.as_str();
    while let Some(i) = rest.find("#[cfg(test)]") {
        out.push_str(&rest[..i]);
        let after = &rest[i + "#[cfg(test)]".len()..];
        let (semi, brace) = (after.find(';'), after.find('{'));
        match (semi, brace) {
            (Some(s), b) if b.is_none_or(|b| s < b) => rest = &after[s + 1..],
            (_, Some(b)) => {
                let mut depth = 0usize;
                let mut end = after.len();
                for (k, c) in after[b..].char_indices() {
                    match c {
                        '{' => depth += 1,
                        '}' => {
                            depth -= 1;
                            if depth == 0 {
                                end = b + k + 1;
                                break;
                            }
                        }
                        _ => {}
                    }
                }
                rest = &after[end..];
            }
            _ => rest = "",
        }
    }
    out.push_str(rest);
    out
}

fn ident_at(s: &str) -> &str {
    let end = s
        .find(|c: char| !(c.is_alphanumeric() || c == '_'))
        .unwrap_or(s.len());
    &s[..end]
}

/// The paths a text names from `start` (the text after `crate::`, `super::`, …): each path's
/// segments, one path per item of a `{…}` group.
fn paths_after(s: &str) -> Vec<Vec<String>> {
    let s = s.trim_start();
    if let Some(group) = s.strip_prefix('{') {
        let mut depth = 1usize;
        let mut items = Vec::new();
        let mut start = 0;
        for (k, c) in group.char_indices() {
            match c {
                '{' => depth += 1,
                '}' => {
                    depth -= 1;
                    if depth == 0 {
                        items.push(&group[start..k]);
                        break;
                    }
                }
                ',' if depth == 1 => {
                    items.push(&group[start..k]);
                    start = k + 1;
                }
                _ => {}
            }
        }
        return items
            .into_iter()
            .filter(|i| !i.trim().is_empty())
            .flat_map(|i| paths_after(i.trim()))
            .collect();
    }
    let mut segments = Vec::new();
    let mut rest = s;
    loop {
        let id = ident_at(rest);
        if id.is_empty() {
            if rest.starts_with('{') {
                return paths_after(rest)
                    .into_iter()
                    .map(|p| segments.iter().cloned().chain(p).collect())
                    .collect();
            }
            break;
        }
        segments.push(id.to_string());
        rest = &rest[id.len()..];
        match rest.strip_prefix("::") {
            Some(r) => rest = r,
            None => break,
        }
    }
    vec![segments]
}

/// Every path a file names, made absolute (from the crate root).
fn absolute_paths(module: &[String], code: &str) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    let bytes = code.as_bytes();
    for (i, _) in code.match_indices("crate::") {
        if i > 0 && (bytes[i - 1].is_ascii_alphanumeric() || bytes[i - 1] == b'_') {
            continue;
        }
        out.extend(paths_after(&code[i + "crate::".len()..]));
    }
    for (i, _) in code.match_indices("super::") {
        if i > 0
            && (bytes[i - 1].is_ascii_alphanumeric()
                || bytes[i - 1] == b'_'
                || bytes[i - 1] == b':')
        {
            continue;
        }
        let mut base = module.to_vec();
        let mut rest = &code[i..];
        while let Some(r) = rest.strip_prefix("super::") {
            base.pop();
            rest = r;
        }
        for p in paths_after(rest) {
            out.push(base.iter().cloned().chain(p).collect());
        }
    }
    out
}

/// What a check found wrong, one line each.
fn check(files: &[(String, String)]) -> Vec<String> {
    let layer_of_top: BTreeMap<&str, &str> = LAYER_OF_TOP.iter().copied().collect();
    let may_use: BTreeMap<&str, &[&str]> = MAY_USE.iter().copied().collect();
    let sources: Vec<Source> = files
        .iter()
        .filter_map(|(rel, text)| {
            module_of(rel).map(|(module, is_face)| Source {
                module,
                is_face,
                text: code_of(text),
            })
        })
        .collect();
    // The modules that exist, to tell `crate::model::sensor::X` (a module) from
    // `crate::model::X` (an item re-exported by the layer's face).
    let modules: BTreeSet<Vec<String>> = sources.iter().map(|s| s.module.clone()).collect();
    let unit_of = |path: &[String]| -> Option<Vec<String>> {
        let top = path.first()?;
        if LAYER_FOLDERS.contains(&top.as_str()) {
            let unit = path.get(..2)?.to_vec();
            modules.contains(&unit).then_some(unit)
        } else {
            modules
                .contains(&vec![top.clone()])
                .then(|| vec![top.clone()])
        }
    };
    let mut problems = Vec::new();
    let mut unit_edges: BTreeMap<Vec<String>, BTreeSet<Vec<String>>> = BTreeMap::new();
    let mut file_edges: BTreeMap<Vec<String>, BTreeSet<Vec<String>>> = BTreeMap::new();
    for s in &sources {
        let Some(from_top) = s.module.first() else {
            continue; // lib.rs: the table of contents
        };
        let from_layer = layer_of_top
            .get(from_top.as_str())
            .copied()
            .unwrap_or_else(|| {
                panic!("src/{from_top}: a top-level module with no layer: add it to LAYER_OF_TOP")
            });
        if from_layer == "shell" {
            continue;
        }
        if s.module.len() == 1 && LAYER_FOLDERS.contains(&from_top.as_str()) {
            // A layer's face, its table of contents: it names its own modules (relative
            // paths); a `crate::` path in it must still run down the layers.
            for path in absolute_paths(&s.module, &s.text) {
                let to_layer = path.first().and_then(|top| layer_of_top.get(top.as_str()));
                if let Some(&to_layer) = to_layer {
                    if !may_use[from_layer].contains(&to_layer) {
                        problems.push(format!(
                            "{from_top} (the face of layer {from_layer}) names `crate::{}` (layer {to_layer}): a lower layer may not use a higher one",
                            path.join("::")
                        ));
                    }
                }
            }
            continue;
        }
        let from_unit = unit_of(&s.module).expect("a file's own unit");
        let name = s.module.join("::");
        for path in absolute_paths(&s.module, &s.text) {
            let Some(to_unit) = unit_of(&path) else {
                problems.push(format!(
                    "{name}: `crate::{}` goes through a re-export; name the module that defines it",
                    path.join("::")
                ));
                continue;
            };
            let to_layer = layer_of_top[to_unit[0].as_str()];
            if !may_use[from_layer].contains(&to_layer) {
                problems.push(format!(
                    "{name} (layer {from_layer}) imports `crate::{}` (layer {to_layer}): a lower layer may not use a higher one",
                    path.join("::")
                ));
            }
            if to_unit != from_unit {
                unit_edges
                    .entry(from_unit.clone())
                    .or_default()
                    .insert(to_unit.clone());
            } else if !s.is_face && path.len() > from_unit.len() {
                // Inside one unit: an edge between its child files (its face left out).
                let target: Vec<String> = (from_unit.len() + 1..=path.len())
                    .rev()
                    .map(|n| path[..n].to_vec())
                    .find(|m| modules.contains(m))
                    .unwrap_or_else(|| from_unit.clone());
                if target != from_unit
                    && target != s.module
                    && !s.module.starts_with(&target)
                    && !target.starts_with(&s.module)
                {
                    file_edges
                        .entry(s.module.clone())
                        .or_default()
                        .insert(target);
                }
            }
        }
    }
    for (graph, what) in [
        (&unit_edges, "modules"),
        (&file_edges, "files of one module"),
    ] {
        if let Some(circle) = find_circle(graph) {
            let names: Vec<String> = circle.iter().map(|m| m.join("::")).collect();
            problems.push(format!(
                "an import circle between {what}: {}",
                names.join(" -> ")
            ));
        }
    }
    problems
}

/// A circle in a directed graph, as the nodes round it (the first repeated at the end).
fn find_circle(graph: &BTreeMap<Vec<String>, BTreeSet<Vec<String>>>) -> Option<Vec<Vec<String>>> {
    fn visit(
        node: &Vec<String>,
        graph: &BTreeMap<Vec<String>, BTreeSet<Vec<String>>>,
        state: &mut BTreeMap<Vec<String>, u8>,
        stack: &mut Vec<Vec<String>>,
    ) -> Option<Vec<Vec<String>>> {
        state.insert(node.clone(), 1);
        stack.push(node.clone());
        for next in graph.get(node).into_iter().flatten() {
            match state.get(next).copied().unwrap_or(0) {
                1 => {
                    let at = stack.iter().position(|n| n == next).unwrap();
                    let mut circle = stack[at..].to_vec();
                    circle.push(next.clone());
                    return Some(circle);
                }
                0 => {
                    if let Some(c) = visit(next, graph, state, stack) {
                        return Some(c);
                    }
                }
                _ => {}
            }
        }
        stack.pop();
        state.insert(node.clone(), 2);
        None
    }
    let mut state = BTreeMap::new();
    for node in graph.keys() {
        if state.get(node).copied().unwrap_or(0) == 0 {
            if let Some(c) = visit(node, graph, &mut state, &mut Vec::new()) {
                return Some(c);
            }
        }
    }
    None
}

fn tree() -> Vec<(String, String)> {
    read_sources(&Path::new(env!("CARGO_MANIFEST_DIR")).join("src"))
}

/// `tree()` with `line` added to the file `rel`.
fn planted(rel: &str, line: &str) -> Vec<(String, String)> {
    let mut files = tree();
    let file = files
        .iter_mut()
        .find(|(r, _)| r == rel)
        .expect("the file to plant in");
    file.1.push_str(line);
    files
}

#[test]
fn every_import_runs_down_the_layers_and_none_goes_round_a_circle() {
    let problems = check(&tree());
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

#[test]
fn a_lower_layer_importing_a_higher_one_is_found() {
    let problems = check(&planted(
        "input/units.rs",
        "\nuse crate::calibration::pipeline::calibrate;\n",
    ));
    assert_eq!(
        problems[0],
        "input::units (layer input) imports `crate::calibration::pipeline::calibrate` (layer calibration): a lower layer may not use a higher one"
    );
    // The pipeline reads tables, which name units: the wrong-way edge also closes a circle.
    assert_eq!(problems.len(), 2, "{problems:?}");
    assert!(
        problems[1].starts_with("an import circle between modules: ")
            && problems[1].contains("input::units -> calibration::pipeline"),
        "{problems:?}"
    );
    // The same through `super::super::`, from a file two folders down.
    let problems = check(&planted(
        "input/table/reader.rs",
        "\nuse super::super::super::model::tilt::TiltOptions;\n",
    ));
    assert_eq!(problems.len(), 1, "{problems:?}");
    assert!(problems[0].contains("(layer model)"), "{problems:?}");
    // An item named through the crate root's re-exports is refused, whatever its layer.
    let problems = check(&planted("solve/stats.rs", "\nuse crate::FitError;\n"));
    assert_eq!(
        problems,
        ["solve::stats: `crate::FitError` goes through a re-export; name the module that defines it"]
    );
    // A layer's face is read too.
    let problems = check(&planted(
        "model/mod.rs",
        "\npub use crate::calibration::pipeline::calibrate;\n",
    ));
    assert_eq!(
        problems,
        ["model (the face of layer model) names `crate::calibration::pipeline::calibrate` (layer calibration): a lower layer may not use a higher one"]
    );
    // A test module may use any layer.
    assert!(check(&planted(
        "input/units.rs",
        "\n#[cfg(test)]\nmod more_tests {\n    use crate::calibration::pipeline::calibrate;\n}\n",
    ))
    .is_empty());
}

#[test]
fn a_circle_between_modules_is_found() {
    // `input::columns` uses `input::units` (`Units`): the other way round makes a circle.
    let problems = check(&planted(
        "input/units.rs",
        "\nuse crate::input::columns::parse_number;\n",
    ));
    assert_eq!(problems.len(), 1, "{problems:?}");
    assert!(
        problems[0].starts_with("an import circle between modules: ")
            && problems[0].contains("input::units")
            && problems[0].contains("input::columns"),
        "{problems:?}"
    );
}
