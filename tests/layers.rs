//! The crates' layers point one way, and no crate's folders import each other in a circle.
//!
//! ```text
//! tau-cli ─► tau-report ─► tau-pipeline ─► tau-plan ─► tau-error ─► tau-data ─► tau-kin
//!    │                          └─► tau-compensate                └─► tau-opt
//!    └─► tau-compensate
//! ```
//!
//! `tau-opt` knows nothing about robots and `tau-kin` nothing about optimisers; checked on the
//! manifests (every dependency section). Inside a crate, the top-level modules of `src/` (a
//! folder or a file) form a graph by their `crate::` and `super::` paths: it must have no
//! circle, so that the modules stand on floors with every arrow pointing down. Circles between
//! files of one folder are delegation within one concern; each is named in
//! `docs/architecture.md` (section "Circles between files"), and a new one fails here.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The names of the `tau-*` packages a manifest depends on, in any dependency section.
fn tau_dependencies(crate_dir: &str) -> Vec<String> {
    let path = root().join(crate_dir).join("Cargo.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let mut deps = Vec::new();
    let mut in_deps = false;
    for line in text.lines() {
        let line = line.trim();
        if line.starts_with('[') {
            in_deps = line.contains("dependencies");
            continue;
        }
        if in_deps && line.starts_with("tau-") {
            let name = line.split(['.', '=', ' ']).next().unwrap().to_string();
            deps.push(name);
        }
    }
    deps.sort();
    deps.dedup();
    deps
}

#[test]
fn dependencies_point_down_the_layers() {
    let expect: [(&str, &[&str]); 10] = [
        ("crates/tau-kin", &[]),
        ("crates/tau-opt", &[]),
        ("crates/tau-compensate", &[]),
        ("crates/tau-data", &["tau-kin"]),
        ("crates/tau-error", &["tau-data", "tau-kin", "tau-opt"]),
        (
            "crates/tau-plan",
            &["tau-data", "tau-error", "tau-kin", "tau-opt"],
        ),
        (
            "crates/tau-pipeline",
            &[
                "tau-compensate",
                "tau-data",
                "tau-error",
                "tau-kin",
                "tau-opt",
                "tau-plan",
            ],
        ),
        (
            "crates/tau-report",
            &[
                "tau-data",
                "tau-error",
                "tau-kin",
                "tau-pipeline",
                "tau-plan",
            ],
        ),
        ("xtask", &["tau-data", "tau-kin", "tau-opt"]),
        ("tests", &[]),
    ];
    for (dir, deps) in expect {
        assert_eq!(tau_dependencies(dir), deps, "{dir}");
    }
    // The binary is the top: it may use any library crate, and nothing uses it.
    let cli = tau_dependencies("crates/tau-cli");
    for d in ["tau-compensate", "tau-pipeline", "tau-report"] {
        assert!(cli.contains(&d.to_string()), "{cli:?}");
    }
    for (dir, _) in expect {
        assert!(
            !tau_dependencies(dir).contains(&"tau-cli".to_string()),
            "{dir}"
        );
    }
}

/// The Rust files under `dir`, recursively, sorted.
fn rust_files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "rs") {
                out.push(p);
            }
        }
    }
    out.sort();
    out
}

/// The module path of a file under `src`: `a/b.rs` and `a/b/mod.rs` are `[a, b]`, `lib.rs`
/// and `main.rs` are `[]`.
fn module_of(src: &Path, file: &Path) -> Vec<String> {
    let rel = file.strip_prefix(src).unwrap();
    let mut parts: Vec<String> = rel
        .iter()
        .map(|c| c.to_string_lossy().into_owned())
        .collect();
    let last = parts.pop().unwrap();
    let stem = last.trim_end_matches(".rs");
    if !(stem == "mod" || (parts.is_empty() && (stem == "lib" || stem == "main"))) {
        parts.push(stem.to_string());
    }
    parts
}

fn is_ident(c: char) -> bool {
    c.is_ascii_alphanumeric() || c == '_'
}

/// The module paths a file's code names through `crate::` and `super::` (comments and
/// `#[cfg(test)]` modules left out: a test module may use anything of its file's crate),
/// each as far as its lower-case segments go (`crate::a::b::Item` -> `[a, b]`; grouped
/// imports `crate::{a, b::c}` -> `[a]`, `[b, c]`).
fn paths_named(module: &[String], text: &str) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    let mut code = String::new();
    for line in text.lines() {
        let t = line.trim_start();
        if t.starts_with("#[cfg(test)]") {
            break;
        }
        if t.starts_with("//") {
            continue;
        }
        code.push_str(line.split("//").next().unwrap_or(""));
        code.push('\n');
    }
    // `super` of a file `a/b.rs` (module [a, b]) is [a]; of `a/mod.rs` (module [a]) it is [].
    let parent: Vec<String> = module[..module.len().saturating_sub(1)].to_vec();
    let bytes: Vec<char> = code.chars().collect();
    let mut i = 0;
    while i < bytes.len() {
        let rest: String = bytes[i..bytes.len().min(i + 7)].iter().collect();
        let starts = |w: &str| rest.starts_with(w) && (i == 0 || !is_ident(bytes[i - 1]));
        let (base, skip) = if starts("crate::") {
            (Vec::new(), 7)
        } else if starts("super::") {
            (parent.clone(), 7)
        } else {
            i += 1;
            continue;
        };
        i += skip;
        collect_paths(&bytes, &mut i, base, &mut out);
    }
    out
}

/// Reads `a::b::{c, d::e}` at `i` onto `base`, pushing each module path (lower-case
/// segments) to `out`.
fn collect_paths(s: &[char], i: &mut usize, base: Vec<String>, out: &mut Vec<Vec<String>>) {
    let mut path = base;
    loop {
        while *i < s.len() && s[*i].is_whitespace() {
            *i += 1;
        }
        if *i < s.len() && s[*i] == '{' {
            *i += 1;
            loop {
                collect_paths(s, i, path.clone(), out);
                while *i < s.len() && s[*i].is_whitespace() {
                    *i += 1;
                }
                if *i < s.len() && s[*i] == ',' {
                    *i += 1;
                    continue;
                }
                if *i < s.len() && s[*i] == '}' {
                    *i += 1;
                }
                return;
            }
        }
        let start = *i;
        while *i < s.len() && is_ident(s[*i]) {
            *i += 1;
        }
        let word: String = s[start..*i].iter().collect();
        let is_module = !word.is_empty()
            && word.chars().next().is_some_and(|c| c.is_ascii_lowercase())
            && word != "self";
        let more = *i + 1 < s.len() && s[*i] == ':' && s[*i + 1] == ':';
        if is_module && more {
            path.push(word);
            *i += 2;
            continue;
        }
        if is_module {
            // A lower-case last segment is a module or a function; keep it, the caller
            // resolves it to a file where one exists.
            path.push(word);
        }
        if !path.is_empty() {
            out.push(path);
        }
        return;
    }
}

/// The file a module path lands in (the longest prefix that is a file of the crate).
fn file_of(modules: &BTreeMap<Vec<String>, PathBuf>, path: &[String]) -> Option<PathBuf> {
    (1..=path.len())
        .rev()
        .find_map(|k| modules.get(&path[..k]).cloned())
}

/// The circles of a directed graph, each as its sorted nodes (strongly connected components
/// of more than one node).
fn circles<N: Ord + Clone>(edges: &BTreeMap<N, BTreeSet<N>>) -> Vec<Vec<N>> {
    let nodes: BTreeSet<N> = edges
        .iter()
        .flat_map(|(a, bs)| std::iter::once(a.clone()).chain(bs.iter().cloned()))
        .collect();
    let reach = |from: &N| -> BTreeSet<N> {
        let mut seen = BTreeSet::new();
        let mut stack = vec![from.clone()];
        while let Some(n) = stack.pop() {
            for m in edges.get(&n).into_iter().flatten() {
                if seen.insert(m.clone()) {
                    stack.push(m.clone());
                }
            }
        }
        seen
    };
    let reached: BTreeMap<N, BTreeSet<N>> = nodes.iter().map(|n| (n.clone(), reach(n))).collect();
    let mut out: Vec<Vec<N>> = Vec::new();
    for n in &nodes {
        let mut comp: Vec<N> = nodes
            .iter()
            .filter(|m| *m == n || (reached[n].contains(*m) && reached[*m].contains(n)))
            .cloned()
            .collect();
        comp.sort();
        if comp.len() > 1 && !out.contains(&comp) {
            out.push(comp);
        }
    }
    out
}

/// The crates whose sources are checked.
fn crate_dirs() -> Vec<PathBuf> {
    let mut dirs: Vec<PathBuf> = std::fs::read_dir(root().join("crates"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.join("src").is_dir())
        .collect();
    dirs.push(root().join("xtask"));
    dirs.sort();
    dirs
}

/// Per crate, the module graph: top-level modules, and files.
fn graphs(
    dir: &Path,
) -> (
    BTreeMap<String, BTreeSet<String>>,
    BTreeMap<PathBuf, BTreeSet<PathBuf>>,
) {
    let src = dir.join("src");
    let files = rust_files(&src);
    let modules: BTreeMap<Vec<String>, PathBuf> = files
        .iter()
        .map(|f| {
            (
                module_of(&src, f),
                f.strip_prefix(&src).unwrap().to_path_buf(),
            )
        })
        .collect();
    let mut top: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    let mut by_file: BTreeMap<PathBuf, BTreeSet<PathBuf>> = BTreeMap::new();
    for f in &files {
        let module = module_of(&src, f);
        let rel = f.strip_prefix(&src).unwrap().to_path_buf();
        let text = std::fs::read_to_string(f).unwrap();
        for path in paths_named(&module, &text) {
            let (Some(from), Some(to)) = (module.first(), path.first()) else {
                continue;
            };
            if from != to && modules.contains_key(&vec![to.clone()]) {
                top.entry(from.clone()).or_default().insert(to.clone());
            }
            if let Some(target) = file_of(&modules, &path)
                && target != rel
                && module.len() > 1
                && target.parent() == rel.parent()
            {
                by_file.entry(rel.clone()).or_default().insert(target);
            }
        }
    }
    (top, by_file)
}

#[test]
fn no_crate_has_a_circle_between_its_folders() {
    for dir in crate_dirs() {
        let (top, _) = graphs(&dir);
        let found = circles(&top);
        assert!(
            found.is_empty(),
            "{}: modules that import each other in a circle: {found:?}",
            dir.display()
        );
    }
}

#[test]
fn every_circle_between_files_is_named_in_the_architecture() {
    let doc = std::fs::read_to_string(root().join("docs/architecture.md")).unwrap();
    let section = doc
        .split("## Circles between files")
        .nth(1)
        .expect("docs/architecture.md has a section \"Circles between files\"");
    let section = section.split("\n## ").next().unwrap();
    for dir in crate_dirs() {
        let (_, files) = graphs(&dir);
        let name = dir.file_name().unwrap().to_string_lossy().into_owned();
        for circle in circles(&files) {
            let names: Vec<String> = circle
                .iter()
                .map(|p| p.to_string_lossy().into_owned())
                .collect();
            let line = section
                .lines()
                .find(|l| l.contains(&format!("`{name}`")) && names.iter().all(|n| l.contains(n)));
            assert!(
                line.is_some(),
                "{name}: files {names:?} import each other; name them in docs/architecture.md \
                 (\"Circles between files\") or break the circle"
            );
        }
    }
}

/// The checker itself: a circle of three modules is found, a chain is not; paths are read
/// through `crate::`, `super::` and grouped imports, and not in comments.
#[test]
fn the_checker_finds_circles_and_reads_paths() {
    let mut g: BTreeMap<&str, BTreeSet<&str>> = BTreeMap::new();
    g.entry("a").or_default().insert("b");
    g.entry("b").or_default().insert("c");
    assert!(circles(&g).is_empty());
    g.entry("c").or_default().insert("a");
    g.entry("c").or_default().insert("d");
    assert_eq!(circles(&g), [vec!["a", "b", "c"]]);
    let m = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    let text = "use crate::{model::ErrorModel, identify::{rank::base_set, Calibration}};\n\
                // use crate::plan::x;\n\
                use super::noise::Noise;\n\
                fn f() { crate::frame::Frame::identity(); }\n\
                #[cfg(test)]\nmod tests { use crate::thesis::X; }\n";
    let got = paths_named(&m(&["identify", "run"]), text);
    assert_eq!(
        got,
        [
            m(&["model"]),
            m(&["identify", "rank", "base_set"]),
            m(&["identify"]),
            m(&["identify", "noise"]),
            m(&["frame"]),
        ]
    );
}
