//! The layers of `src/`, read from the source: each module may use only
//! the modules below it (ARCHITECTURE.md draws them), the scenario file's
//! raw sections (`scenario::schema`) are read by `scenario` alone, and the
//! library has no command-line parser.

use std::collections::BTreeMap;
use std::path::Path;

use crate::common::root;

/// What each top-level module of the library may use (besides itself).
/// `human` uses the capsule primitive of `geometry`, and nothing above it:
/// the distance query, which reads the co-worker's body, sits above both.
const ALLOWED: &[(&str, &[&str])] = &[
    ("math", &[]),
    ("error", &[]),
    ("robot", &["math", "error"]),
    ("safety", &["math", "error"]),
    ("human", &["math", "geometry::capsule"]),
    ("geometry", &["math", "error", "robot", "human"]),
    ("control", &["math", "error", "robot", "geometry", "human", "safety"]),
    ("perception", &["math", "error", "robot", "geometry", "human"]),
    ("scenario", &["math", "error", "robot", "human", "geometry", "safety", "control", "perception"]),
    ("sim", &["math", "error", "robot", "human", "geometry", "safety", "control", "perception", "scenario"]),
    ("output", &["math", "error", "robot", "human", "geometry", "control", "sim"]),
    ("render", &["math", "error", "robot", "human", "geometry", "control", "perception", "sim"]),
    ("plots", &["math", "error", "control", "output", "sim"]),
    ("recording", &["math", "error", "control", "output", "render", "scenario", "sim"]),
    ("runner", &["math", "error", "output", "perception", "plots", "recording", "render", "scenario", "sim"]),
    ("session", &["math", "error", "control", "geometry", "scenario", "sim"]),
    ("remote", &["math", "error", "control", "geometry", "human", "output", "robot", "runner", "scenario", "sim"]),
    (
        "sweep",
        &["math", "error", "control", "geometry", "human", "output", "plots", "robot", "runner", "scenario", "sim"],
    ),
    ("falsify", &["math", "error", "human", "output", "plots", "runner", "scenario", "sim", "sweep"]),
    ("report", &["math", "error", "control", "output", "plots", "recording", "runner", "scenario", "sim"]),
    (
        "viewer",
        &["math", "error", "control", "geometry", "output", "recording", "render", "scenario", "session", "sim"],
    ),
];

/// A source file of the library, with the module it belongs to (`None`
/// for the binary: `main.rs` and `cli/`).
struct Source {
    path: String,
    module: Option<String>,
    text: String,
}

fn sources() -> Vec<Source> {
    fn walk(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                walk(&path, out);
            } else if path.extension().is_some_and(|e| e == "rs") {
                out.push(path);
            }
        }
    }
    let src = root().join("src");
    let mut files = Vec::new();
    walk(&src, &mut files);
    files.sort();
    files
        .into_iter()
        .map(|p| {
            let rel = p.strip_prefix(&src).unwrap().to_string_lossy().replace('\\', "/");
            let first = rel.split('/').next().unwrap().trim_end_matches(".rs").to_string();
            let module = match first.as_str() {
                "main" | "cli" => None,
                "lib" => Some("lib".to_string()),
                _ => Some(first),
            };
            Source { path: rel, module, text: std::fs::read_to_string(&p).unwrap() }
        })
        .collect()
}

/// Every `crate::NAME` (and `crate::NAME::SUB`) in `text`, with its line.
fn uses(text: &str) -> Vec<(usize, String, Option<String>)> {
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let code = line.split("//").next().unwrap_or("");
        let mut rest = code;
        while let Some(at) = rest.find("crate::") {
            let after = &rest[at + "crate::".len()..];
            let word = |s: &str| s.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect::<String>();
            let module = word(after);
            let sub = after[module.len()..].strip_prefix("::").map(word).filter(|s| !s.is_empty());
            // `crate::` preceded by a letter is another path (`safecell::` is the binary's).
            let before = rest[..at].chars().last();
            if !module.is_empty() && !before.is_some_and(|c| c.is_alphanumeric() || c == '_') {
                out.push((i + 1, module, sub));
            }
            rest = after;
        }
    }
    out
}

#[test]
fn every_module_uses_only_the_layers_below_it() {
    let allowed: BTreeMap<&str, &[&str]> = ALLOWED.iter().copied().collect();
    let mut wrong = Vec::new();
    let mut seen_modules = std::collections::BTreeSet::new();
    for s in sources() {
        let Some(module) = s.module.as_deref().filter(|m| *m != "lib") else { continue };
        seen_modules.insert(module.to_string());
        let Some(ok) = allowed.get(module) else {
            wrong.push(format!("src/{}: module \"{module}\" is not in the table of layers", s.path));
            continue;
        };
        for (line, used, sub) in uses(&s.text) {
            let with_sub = sub.as_ref().map(|x| format!("{used}::{x}"));
            let permitted =
                used == module || ok.contains(&used.as_str()) || with_sub.is_some_and(|w| ok.contains(&w.as_str()));
            if !permitted {
                wrong.push(format!("src/{}:{line}: {module} uses crate::{used}", s.path));
            }
        }
    }
    assert!(wrong.is_empty(), "uses against the layers (ARCHITECTURE.md):\n{}", wrong.join("\n"));
    // The table covers every module there is (and names none that is not).
    let listed: std::collections::BTreeSet<String> = allowed.keys().map(|k| k.to_string()).collect();
    assert_eq!(listed, seen_modules, "the table of layers and src/ disagree");
}

#[test]
fn only_the_scenario_reads_the_files_raw_sections() {
    let mut wrong = Vec::new();
    for s in sources() {
        if s.module.as_deref() == Some("scenario") {
            continue;
        }
        for (i, line) in s.text.lines().enumerate() {
            if line.split("//").next().unwrap_or("").contains("scenario::schema") {
                wrong.push(format!("src/{}:{}", s.path, i + 1));
            }
        }
    }
    assert!(wrong.is_empty(), "scenario::schema read outside the scenario layer:\n{}", wrong.join("\n"));
}

#[test]
fn the_library_has_no_command_line_parser() {
    let wrong: Vec<String> = sources()
        .into_iter()
        .filter(|s| s.module.is_some())
        .flat_map(|s| {
            let path = s.path.clone();
            s.text
                .lines()
                .enumerate()
                .filter(|(_, l)| l.split("//").next().unwrap_or("").contains("clap"))
                .map(move |(i, _)| format!("src/{path}:{}", i + 1))
                .collect::<Vec<_>>()
        })
        .collect();
    assert!(wrong.is_empty(), "clap in the library:\n{}", wrong.join("\n"));
}

#[test]
fn the_layer_reader_finds_what_it_should() {
    let text = "use crate::sim::Frame;\nlet x = crate::geometry::capsule::Capsule::sphere(); // crate::render\n";
    assert_eq!(
        uses(text),
        [(1, "sim".to_string(), Some("Frame".to_string())), (2, "geometry".into(), Some("capsule".into()))]
    );
}
