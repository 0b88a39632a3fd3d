//! The regression net: every shipped scenario's summary, and a hash of every one of its frames,
//! compared exactly with the ones committed under `tests/golden/`. The numbers are bit-identical
//! run to run, so any change to the physics, the laws or the metrics shows here, however small.
//!
//! After an intended change, regenerate with `QUADVIZ_BLESS=1 cargo test --release golden` and
//! review the diff of `tests/golden/` like code.

use std::path::{Path, PathBuf};

use quadviz_core::scenario::Scenario;
use quadviz_core::simulate;

#[path = "../../tests/support/golden.rs"]
mod golden;

fn compare(name: &str, actual: &str) -> Result<(), String> {
    golden::compare(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/golden"),
        name,
        actual,
    )
}

/// Every `scenarios/*.toml`, by file stem.
fn shipped_scenarios() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios");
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
    let summary = simulate(&scenario);
    (serde_json::to_string_pretty(&summary).unwrap() + "\n", summary.table())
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

/// Every frame's Debug text (each number to its last digit), folded into a 64-bit FNV-1a hash:
/// what a recording and the Python series read, beyond the summary.
struct FrameHash(u64);

impl std::fmt::Write for FrameHash {
    fn write_str(&mut self, text: &str) -> std::fmt::Result {
        for byte in text.bytes() {
            self.0 = (self.0 ^ u64::from(byte)).wrapping_mul(0x0100_0000_01b3);
        }
        Ok(())
    }
}

#[test]
fn every_shipped_scenarios_frames_match_their_golden_hash_exactly() {
    use std::fmt::Write as _;
    let mut lines = String::new();
    for path in &shipped_scenarios() {
        let scenario = Scenario::load(path).unwrap_or_else(|e| panic!("{e}"));
        let (mut hash, mut frames) = (FrameHash(0xcbf2_9ce4_8422_2325), 0);
        quadviz_core::sim::Simulation::new(&scenario).run_to_end(|frame| {
            write!(hash, "{frame:?}").unwrap();
            frames += 1;
        });
        let stem = path.file_stem().unwrap().to_string_lossy();
        writeln!(lines, "{stem} {frames} {:016x}", hash.0).unwrap();
    }
    if let Err(e) = compare("frames.txt", &lines) {
        panic!("{e}");
    }
}
