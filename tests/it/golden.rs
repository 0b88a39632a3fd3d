//! The regression net: every shipped scenario's summary, compared exactly with the one committed
//! under `tests/golden/`. The numbers are bit-identical run to run, so any change to the physics,
//! the laws or the metrics shows here, however small.
//!
//! After an intended change, regenerate with `QUADVIZ_BLESS=1 cargo test --release golden` and
//! review the diff of `tests/golden/` like code.

use std::path::{Path, PathBuf};

use quadviz::scenario::Scenario;
use quadviz::session::run_headless;

pub fn golden_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden")
}

/// Every `scenarios/*.toml`, by file stem.
fn shipped_scenarios() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let mut paths: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("scenarios/ exists")
        .map(|entry| entry.expect("readable scenarios/").path())
        .filter(|path| path.extension().is_some_and(|e| e == "toml"))
        .collect();
    paths.sort();
    paths
}

/// The summary JSON and table of one scenario, run through the library.
fn summary_of(path: &Path) -> (String, String) {
    let scenario = Scenario::load(path).unwrap_or_else(|e| panic!("{e}"));
    let summary = run_headless(&scenario);
    (serde_json::to_string_pretty(&summary).unwrap() + "\n", summary.table())
}

/// Compare `actual` with the golden file `name`, or write it when blessing.
pub fn compare(name: &str, actual: &str) -> Result<(), String> {
    let path = golden_dir().join(name);
    if std::env::var_os("QUADVIZ_BLESS").is_some() {
        std::fs::write(&path, actual).unwrap();
        return Ok(());
    }
    let expected =
        std::fs::read_to_string(&path).map_err(|e| format!("{}: {e} (QUADVIZ_BLESS=1 writes it)", path.display()))?;
    if expected == actual {
        return Ok(());
    }
    let first = expected
        .lines()
        .zip(actual.lines())
        .position(|(e, a)| e != a)
        .unwrap_or(expected.lines().count().min(actual.lines().count()));
    Err(format!(
        "{} differs from the run, first at line {}:\n  golden: {}\n  now:    {}",
        path.display(),
        first + 1,
        expected.lines().nth(first).unwrap_or("(end)"),
        actual.lines().nth(first).unwrap_or("(end)")
    ))
}

#[test]
fn every_shipped_scenario_matches_its_golden_summary_exactly() {
    let scenarios = shipped_scenarios();
    assert!(scenarios.len() >= 4, "shipped scenarios: {scenarios:?}");
    let mut failures = Vec::new();
    for path in &scenarios {
        let stem = path.file_stem().unwrap().to_string_lossy();
        let (json, table) = summary_of(path);
        for (name, actual) in [(format!("{stem}.json"), json), (format!("{stem}.txt"), table)] {
            if let Err(e) = compare(&name, &actual) {
                failures.push(e);
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
