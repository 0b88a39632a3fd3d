//! Inputs that used to be accepted although invalid, or to be reported with a misleading message
//! (issue 14): each is now a located error with exit code 2 that says what would be valid.

use crate::common::BoundedOutput as _;
use std::path::Path;

use crate::common::quadviz;
use crate::scenario_errors::{BASE, assert_invalid, edit, position, replace};

/// `quadviz check` on `text`: (exit code, stdout, stderr).
fn check(text: &str) -> (Option<i32>, String, String) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("scenario.toml");
    std::fs::write(&path, text).unwrap();
    let output = quadviz().arg("check").arg(&path).bounded_output();
    let text = |bytes: &[u8]| String::from_utf8_lossy(bytes).into_owned();
    (output.status.code(), text(&output.stdout), text(&output.stderr))
}

/// The base scenario with its first controller given `line` after its `law`.
fn first_controller_with(line: &str) -> String {
    edit(
        "name = \"SMC\"\nlaw = \"smc\"",
        &format!("name = \"SMC\"\nlaw = \"smc\"\n{line}"),
    )
}

// ---- Fixed-size arrays. ----

#[test]
fn a_colour_needs_exactly_three_integers() {
    for color in ["[1, 2, 3, 4]", "[1, 2]", "[]"] {
        let text = first_controller_with(&format!("color = {color}"));
        let items = color.matches(',').count() + usize::from(color != "[]");
        assert_invalid(
            &text,
            position(&text, &format!("color = {color}"), "["),
            "controllers[0].color",
            &[&format!("an array of {items} item"), "where exactly 3 are needed"],
        )
        .also_by_check();
    }
    let text = first_controller_with("color = [1, 2, 3, \"x\"]");
    assert_invalid(
        &text,
        position(&text, "\"x\"", "\"x\""),
        "controllers[0].color[3]",
        &["invalid type: string \"x\"", "expected u8"],
    );
    let (code, _, err) = check(&first_controller_with("color = [1, 2, 3]"));
    assert_eq!(code, Some(0), "{err}");
}

// ---- Duration, step and control rate. ----

#[test]
fn a_duration_that_is_not_a_whole_number_of_steps_suggests_the_nearest_ones() {
    // 10 s at 3 ms is 3333.33 steps: it used to end at 9.999 s.
    let text = edit("dt = 0.001", "dt = 0.003");
    assert_invalid(
        &text,
        position(&text, "duration = 10.0", "10.0"),
        "duration",
        &[
            "duration = 10 s is not a whole number of steps of dt = 0.003 s",
            "use duration = 9.999 or 10.002 s",
        ],
    )
    .also_by_check();
    // 1.5 steps: it used to end at 0.002 s.
    let text = edit("duration = 10.0", "duration = 0.0015");
    assert_invalid(
        &text,
        position(&text, "duration = 0.0015", "0.0015"),
        "duration",
        &["use duration = 0.001 or 0.002 s"],
    );
    // Floating point: 10 / 0.001 is 9999.999999999998, 0.3 / 0.1 is 2.9999999999999996.
    for (duration, dt) in [("10.0", "0.001"), ("0.3", "0.1"), ("7.0", "0.0001")] {
        let text = edit("duration = 10.0", &format!("duration = {duration}"));
        let text = replace(&text, "dt = 0.001", &format!("dt = {dt}"));
        let (code, _, err) = check(&text);
        assert_eq!(code, Some(0), "duration {duration}, dt {dt}: {err}");
    }
}

#[test]
fn a_control_period_longer_than_the_run_is_rejected() {
    // 10 Hz divides 1 kHz, but samples every 0.1 s in a 0.05 s run.
    let text = edit("duration = 10.0", "duration = 0.05\ncontrol_rate = 10.0");
    assert_invalid(
        &text,
        position(&text, "control_rate = 10.0", "10.0"),
        "control_rate",
        &[
            "control_rate = 10 Hz samples every 0.1 s, longer than the run (duration = 0.05 s)",
            "use at least 20 Hz",
        ],
    );
    let text = edit("duration = 10.0", "duration = 0.1\ncontrol_rate = 10.0");
    let (code, _, err) = check(&text);
    assert_eq!(code, Some(0), "a period as long as the run is valid: {err}");
}

// ---- Controller names. ----

#[test]
fn controller_names_are_short_plain_and_unique_ignoring_case() {
    let long = "x".repeat(100_000);
    for (name, problem) in [
        (".", "contains '.'"),
        ("..", "contains '.'"),
        ("v1.5", "contains '.'"),
        ("a b", "contains a space"),
        ("a/b", "contains '/'"),
        ("é", "contains 'é'"),
        ("", "is empty"),
        (&long, "is 100000 characters long"),
    ] {
        let text = edit("name = \"SMC\"", &format!("name = \"{name}\""));
        assert_invalid(
            &text,
            position(&text, &format!("name = \"{name}\""), "\""),
            "controllers[0].name",
            &[
                problem,
                "a controller name is 1 to 64 characters of ASCII letters, digits, '-', '_' and '+'",
            ],
        );
        // The message quotes a long name only in part.
        let (code, _, err) = check(&text);
        assert_eq!(code, Some(2), "{err}");
        assert!(err.len() < 2_000 + 2 * 100_000, "{}", err.len());
    }
    // SMC and smc would share the files of a campaign's --keep-worst on macOS and Windows.
    let text = edit("name = \"SMC-BLF\"", "name = \"smc\"");
    assert_invalid(
        &text,
        position(&text, "name = \"smc\"", "\"smc\""),
        "controllers[1].name",
        &[
            "controllers \"SMC\" and \"smc\" differ only in case",
            "unique ignoring case",
        ],
    );
    // The shipped names, and every allowed character.
    let text = edit("name = \"SMC\"", &format!("name = \"a-Z_0+9{}\"", "x".repeat(57)));
    let (code, _, err) = check(&text);
    assert_eq!(code, Some(0), "{err}");
}

// ---- A campaign where a scenario is expected, and the reverse. ----

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn a_campaign_given_as_a_scenario_says_how_to_run_it() {
    let campaign = root().join("campaigns/reference.toml");
    let text = std::fs::read_to_string(&campaign).unwrap();
    let (line, column) = position(&text, "\nbase = \"", "\"");
    for args in [vec![], vec!["check"]] {
        let output = quadviz().args(&args).arg(&campaign).bounded_output();
        let err = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(2), "{args:?}: {err}");
        let header = format!(
            "{0}:{line}:{column}: error in `base`: {0} is a campaign file (it has `base` and `runs`), not a scenario: run it with `quadviz campaign {0}`",
            campaign.display()
        );
        assert!(err.starts_with(&header), "{args:?}: expected {header:?}, got:\n{err}");
        assert!(!err.contains("did you mean"), "{err}");
    }
}

#[test]
fn a_scenario_given_as_a_campaign_says_how_to_run_it() {
    let scenario = root().join("scenarios/paper.toml");
    let dir = tempfile::tempdir().unwrap();
    let output = quadviz()
        .arg("campaign")
        .arg(&scenario)
        .arg("--out")
        .arg(dir.path().join("out.parquet"))
        .bounded_output();
    let err = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "{err}");
    let (line, column) = position(BASE, "\nduration = 10.0", "10.0");
    let header = format!(
        "{0}:{line}:{column}: error in `duration`: {0} is a scenario file (it has `duration`, `channels`, `controllers`), not a campaign: run it with `quadviz {0}`, or give `quadviz campaign` a campaign file",
        scenario.display()
    );
    assert!(err.starts_with(&header), "expected {header:?}, got:\n{err}");
    assert!(!err.contains("did you mean"), "{err}");
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0, "nothing written");
}

// ---- Messages without Debug dumps. ----

#[test]
fn a_reference_that_overflows_is_described_in_plain_numbers() {
    // ẏ_d(0) = 0.1 · 1e300, ÿ_d(0) = −0.1 · ∞ · sin 0 = NaN.
    let text = edit(
        "reference = { kind = \"cosine\", amplitude = 0.1, omega = 1.0 }",
        "reference = { kind = \"sine\", amplitude = 0.1, omega = 1e300 }",
    );
    let rejected = assert_invalid(
        &text,
        position(&text, "reference = { kind = \"sine\"", "{"),
        "channels.roll.reference",
        &["the reference overflows: at t = 0, y_d = 0, ẏ_d = 1e299, ÿ_d = NaN"],
    );
    let (code, _, err) = check(&text);
    assert_eq!(code, Some(2), "{err}");
    let message = err.lines().next().unwrap();
    assert!(
        !message.contains('{') && !message.contains("ReferenceSample"),
        "a Debug dump in: {message}"
    );
    rejected.also_by_check();
}
