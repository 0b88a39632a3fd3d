//! The shape of the sources, as a test: in every module folder of both crates the modules import
//! one way (no cycle), the binary stays thin and no file grows past what one reader holds in
//! mind. Cargo itself keeps the core free of Rerun, Parquet and the command line.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

const MAX_LINES: usize = 400;
const MAX_MAIN_LINES: usize = 150;

fn source_files(dir: &Path, files: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            source_files(&path, files);
        } else if path.extension().is_some_and(|e| e == "rs") {
            files.push(path);
        }
    }
}

/// The source folders of the workspace's crates: the binary's and the core's.
fn crates() -> [PathBuf; 2] {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    [root.join("src"), root.join("core/src")]
}

/// Every module folder of a crate (its `src/` and each directory module), with its module path.
fn folders(src: &Path) -> Vec<(PathBuf, Vec<String>)> {
    let mut found = vec![(src.to_owned(), Vec::new())];
    let mut i = 0;
    while i < found.len() {
        let (dir, path) = found[i].clone();
        for entry in std::fs::read_dir(&dir).unwrap() {
            let entry = entry.unwrap().path();
            if entry.is_dir() {
                let mut child = path.clone();
                child.push(entry.file_name().unwrap().to_string_lossy().into_owned());
                found.push((entry, child));
            }
        }
        i += 1;
    }
    found
}

/// The child of `folder` that a file belongs to: `cli/execute.rs` is the child `execute` of
/// `cli`; `lib.rs`, `main.rs` and `mod.rs` are the folder itself.
fn child_of(folder: &Path, file: &Path) -> Option<String> {
    let relative = file.strip_prefix(folder).ok()?;
    let first = relative.components().next()?.as_os_str().to_string_lossy().into_owned();
    let name = first.strip_suffix(".rs").unwrap_or(&first).to_owned();
    (!["lib", "main", "mod"].contains(&name.as_str())).then_some(name)
}

/// The names `text` reaches through `prefix` (`crate::`, `super::`, `crate::cli::`), comments
/// left out: `use crate::{a, b::C}` names `a` and `b`.
fn imports(text: &str, prefix: &str) -> BTreeSet<String> {
    let word = |s: &str| -> String {
        s.trim()
            .chars()
            .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
            .collect()
    };
    let mut names = BTreeSet::new();
    for line in text.lines() {
        let code = line.split("//").next().unwrap_or_default();
        for (i, _) in code.match_indices(prefix) {
            let rest = &code[i + prefix.len()..];
            // `super::super::x` is not this folder's `super::x`.
            if code[..i].ends_with("::") || rest.starts_with(prefix) {
                continue;
            }
            match rest.strip_prefix('{') {
                Some(group) => names.extend(group.split([',', '}']).map(word)),
                None => _ = names.insert(word(rest)),
            }
        }
    }
    names.retain(|n| !n.is_empty());
    names
}

/// The import graph between the children of one module folder (`path` is its module path).
fn graph(folder: &Path, path: &[String]) -> BTreeMap<String, BTreeSet<String>> {
    let mut files = Vec::new();
    source_files(folder, &mut files);
    let children: BTreeSet<String> = files.iter().filter_map(|f| child_of(folder, f)).collect();
    let absolute: String = std::iter::once("crate::".to_owned())
        .chain(path.iter().map(|p| format!("{p}::")))
        .collect();
    let mut graph: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for file in files {
        let Some(child) = child_of(folder, &file) else { continue };
        let text = std::fs::read_to_string(&file).unwrap();
        let mut names = imports(&text, &absolute);
        // `super::` means this folder only in a file directly in it.
        if !path.is_empty() && file.parent() == Some(folder) {
            names.extend(imports(&text, "super::"));
        }
        names.retain(|n| *n != child && children.contains(n));
        graph.entry(child).or_default().extend(names);
    }
    graph
}

/// A cycle in `graph`, if there is one, as the path that closes it.
fn find_cycle(graph: &BTreeMap<String, BTreeSet<String>>) -> Option<Vec<String>> {
    fn visit(
        node: &str,
        graph: &BTreeMap<String, BTreeSet<String>>,
        path: &mut Vec<String>,
        done: &mut BTreeSet<String>,
    ) -> Option<Vec<String>> {
        if let Some(start) = path.iter().position(|n| n == node) {
            let mut cycle = path[start..].to_vec();
            cycle.push(node.to_owned());
            return Some(cycle);
        }
        if done.contains(node) {
            return None;
        }
        path.push(node.to_owned());
        for next in graph.get(node).into_iter().flatten() {
            if let Some(cycle) = visit(next, graph, path, done) {
                return Some(cycle);
            }
        }
        path.pop();
        done.insert(node.to_owned());
        None
    }
    let mut done = BTreeSet::new();
    graph
        .keys()
        .find_map(|node| visit(node, graph, &mut Vec::new(), &mut done))
}

#[test]
fn modules_import_one_way_in_every_folder() {
    let mut cycles = Vec::new();
    let mut seen = 0;
    for src in crates() {
        for (folder, path) in folders(&src) {
            let graph = graph(&folder, &path);
            seen += graph.values().map(BTreeSet::len).sum::<usize>();
            if let Some(cycle) = find_cycle(&graph) {
                cycles.push(format!("{}: {}", folder.display(), cycle.join(" → ")));
            }
        }
    }
    assert!(seen > 50, "the scan sees imports: {seen}");
    assert!(cycles.is_empty(), "import cycles:\n{}", cycles.join("\n"));
}

#[test]
fn the_cycle_finder_finds_cycles() {
    let graph: BTreeMap<String, BTreeSet<String>> = [("a", "b"), ("b", "c"), ("c", "a")]
        .into_iter()
        .map(|(from, to)| (from.to_owned(), BTreeSet::from([to.to_owned()])))
        .collect();
    assert_eq!(find_cycle(&graph).map(|c| c.len()), Some(4));
    assert_eq!(
        imports(
            "use crate::{a, b::C};\nuse crate::d; // crate::e\nuse crate::cli::f;",
            "crate::"
        ),
        ["a", "b", "cli", "d"].map(String::from).into()
    );
    assert_eq!(
        imports("use super::{g, h};\nuse super::super::i;", "super::"),
        ["g", "h"].map(String::from).into()
    );
}

#[test]
fn no_source_file_is_too_long_and_the_binary_is_thin() {
    let mut files = Vec::new();
    let python = Path::new(env!("CARGO_MANIFEST_DIR")).join("python/src");
    for src in crates().into_iter().chain([python]) {
        source_files(&src, &mut files);
    }
    let mut long = Vec::new();
    for file in &files {
        let lines = std::fs::read_to_string(file).unwrap().lines().count();
        let limit = if file.ends_with("main.rs") {
            MAX_MAIN_LINES
        } else {
            MAX_LINES
        };
        if lines > limit {
            long.push(format!("{}: {lines} lines (limit {limit})", file.display()));
        }
    }
    assert!(long.is_empty(), "{}", long.join("\n"));
}

#[test]
fn the_core_depends_on_no_recorder_table_format_or_command_line() {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let output = std::process::Command::new(cargo)
        .args([
            "tree",
            "--offline",
            "-p",
            "quadviz-core",
            "-e",
            "normal",
            "--prefix",
            "none",
        ])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    let tree = String::from_utf8_lossy(&output.stdout);
    let crates: BTreeSet<&str> = tree.lines().filter_map(|l| l.split(' ').next()).collect();
    assert!(crates.contains("nalgebra"), "the tree is read: {crates:?}");
    let forbidden: Vec<&&str> = crates
        .iter()
        .filter(|c| {
            ["rerun", "re_", "arrow", "parquet", "clap"]
                .iter()
                .any(|f| c.starts_with(f))
        })
        .collect();
    assert!(forbidden.is_empty(), "the core pulls in {forbidden:?}");
}

/// The core's layers as `core/src/lib.rs` states them ("The layers, each importing only those
/// before it …: `a` → `b`, `c` → …"), in order, each a group of modules; `//!` and the
/// parentheses between them are left out.
fn stated_layers() -> Vec<Vec<String>> {
    let lib = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("core/src/lib.rs")).unwrap();
    let marker = "The layers, each importing only those before it";
    let after = lib.find(marker).expect("core/src/lib.rs states its layers") + marker.len();
    let start = after + lib[after..].find(':').expect("a colon before the layers") + 1;
    let end = start + lib[start..].find(".\n").expect("the statement ends with a full stop");
    lib[start..end]
        .replace("//!", "")
        .split('→')
        .map(|group| group.split('`').skip(1).step_by(2).map(str::to_owned).collect())
        .collect()
}

#[test]
fn the_cores_modules_import_only_the_layers_before_them() {
    let layers = stated_layers();
    assert!(layers.len() > 5 && layers.iter().all(|g| !g.is_empty()), "{layers:?}");
    let layer_of = |module: &str| layers.iter().position(|g| g.iter().any(|m| m == module));
    let graph = graph(&Path::new(env!("CARGO_MANIFEST_DIR")).join("core/src"), &[]);
    let mut broken = Vec::new();
    for (module, imports) in &graph {
        let Some(own) = layer_of(module) else {
            broken.push(format!("core/src/lib.rs states no layer for `{module}`"));
            continue;
        };
        for import in imports {
            match layer_of(import) {
                Some(layer) if layer < own => {}
                _ => broken.push(format!(
                    "`{module}` (layer {own}) imports `{import}`, not a layer before it"
                )),
            }
        }
    }
    assert!(broken.is_empty(), "{layers:?}\n{}", broken.join("\n"));
}
