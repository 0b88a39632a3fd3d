//! Every repository path that the docs, the README and the code's comments name exists: a
//! file moved or renamed leaves no reader looking for it.

use std::path::PathBuf;

/// The folders at the repository's top, which a named path starts with (`target/` is built, not
/// kept).
const TOP: [&str; 12] = [
    ".ci/",
    "assets/",
    "benches/",
    "campaigns/",
    "core/",
    "deploy/",
    "docs/",
    "examples/",
    "python/",
    "scenarios/",
    "src/",
    "tests/",
];

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The files whose text names paths: the README, docs/, and every Rust and Python source (whose
/// comments are read, not its code's strings, which name files a test makes).
fn readers() -> Vec<PathBuf> {
    let root = root();
    let mut found = vec![
        root.join("README.md"),
        root.join("ARCHITECTURE.md"),
        root.join("CHANGELOG.md"),
    ];
    let mut dirs: Vec<PathBuf> = ["docs", "src", "core", "python", "tests", "benches", "examples"]
        .iter()
        .map(|d| root.join(d))
        .collect();
    while let Some(dir) = dirs.pop() {
        for entry in std::fs::read_dir(&dir).unwrap().flatten() {
            let path = entry.path();
            let name = entry.file_name().to_string_lossy().into_owned();
            if path.is_dir() {
                if !["node_modules", "target", "__pycache__"].contains(&name.as_str()) && !name.starts_with('.') {
                    dirs.push(path);
                }
            } else if [".md", ".rs", ".py", ".pyi", ".toml", ".sh", ".mjs"]
                .iter()
                .any(|e| name.ends_with(e))
            {
                found.push(path);
            }
        }
    }
    found.sort();
    found
}

/// The repository paths `text` names: words that start with a top folder, up to the first
/// character no path here holds, less a sentence's closing punctuation. Patterns (`*`, `{…}`),
/// placeholders (`NAME`, `<…>`) and folders named with their trailing slash are left out.
fn named_paths(text: &str) -> Vec<String> {
    let is_path_char = |c: char| c.is_ascii_alphanumeric() || "/._-*{}<>".contains(c);
    let mut named = Vec::new();
    for (start, _) in text.char_indices() {
        let rest = &text[start..];
        let Some(top) = TOP.iter().find(|top| rest.starts_with(**top)) else {
            continue;
        };
        // A path starts a word: not the tail of another (`my_src/`, `../src/`).
        if text[..start].chars().next_back().is_some_and(is_path_char) {
            continue;
        }
        let end = rest.find(|c: char| !is_path_char(c)).unwrap_or(rest.len());
        let word = rest[..end].trim_end_matches(['.', ',', ':']);
        let placeholder = word.chars().any(|c| "*{}<>".contains(c))
            || word.split('/').any(|part| {
                let stem = part.split('.').next().unwrap_or(part);
                stem.len() > 1 && stem.chars().all(|c| c.is_ascii_uppercase() || c == '_' || c == '-')
            });
        if !placeholder && !word.ends_with('/') && word.len() > top.len() {
            named.push(word.to_owned());
        }
    }
    named
}

#[test]
fn every_path_the_docs_and_comments_name_exists() {
    let root = root();
    let (mut missing, mut checked) = (Vec::new(), 0);
    for reader in readers() {
        let text = std::fs::read_to_string(&reader).unwrap();
        let here = reader.strip_prefix(&root).unwrap_or(&reader).display().to_string();
        let prose = here.ends_with(".md");
        // A crate's own files may be named from its root (core/tests/… names tests/…).
        let crate_root = ["core", "python"]
            .into_iter()
            .find(|c| here.starts_with(&format!("{c}/")))
            .map_or_else(|| root.clone(), |c| root.join(c));
        for (number, line) in text.lines().enumerate() {
            let comment = match prose {
                true => Some(line),
                false => line.find("//").or_else(|| line.find('#')).map(|at| &line[at..]),
            };
            for path in comment.map(named_paths).unwrap_or_default() {
                // What a run writes (`campaigns/payload.parquet`, a `.worst/` folder) is not kept.
                let output = [".parquet", ".rrd"].iter().any(|e| path.ends_with(e)) || path.contains(".worst/");
                checked += usize::from(!output);
                if !output && !root.join(&path).exists() && !crate_root.join(&path).exists() {
                    missing.push(format!("{here}:{}: {path}", number + 1));
                }
            }
        }
    }
    assert!(
        missing.is_empty(),
        "paths named that do not exist:\n{}",
        missing.join("\n")
    );
    // The readers do name paths (a reader that found none would pass whatever they named).
    assert!(checked > 200, "only {checked} paths found");
}

#[test]
fn a_named_path_is_found_whole_and_patterns_are_not() {
    assert_eq!(
        named_paths("see `docs/model.md`, and src/cli/plan.rs."),
        ["docs/model.md", "src/cli/plan.rs"]
    );
    assert_eq!(
        named_paths("src/record/* and docs/ and worst-NAME-K in campaigns/NAME.toml"),
        Vec::<String>::new()
    );
    assert_eq!(named_paths("my_src/x.rs"), Vec::<String>::new());
}
