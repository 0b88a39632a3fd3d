//! What a scenario's errors say: the file's words and the field at fault, never the Rust types
//! the file is read into.

use std::path::Path;

use quadviz_core::scenario::{Diagnostic, Scenario};

const PAPER: &str = include_str!("../../scenarios/paper.toml");

/// The located error for the paper with its first `old` replaced by `new`.
fn error(old: &str, new: &str) -> Diagnostic {
    assert!(PAPER.contains(old), "{old}");
    let text = PAPER.replacen(old, new, 1);
    let error = Scenario::parse(&text, Path::new("paper.toml")).expect_err(new);
    error
        .diagnostic()
        .unwrap_or_else(|| panic!("a located error: {error}"))
        .clone()
}

#[test]
fn a_value_of_the_wrong_type_says_what_toml_would_do() {
    let smc = "law = \"smc\"\n";
    let roll_gains = "gains = { c1 = 2.0, kappa = 5.0, l_delta = 1.0 }";
    let cases = [
        (smc, "law = \"smc\"\nmodel = 5\n", "controllers[0].model", "a table"),
        (
            smc,
            "law = \"smc\"\nsafety_filter = \"cbf\"\n",
            "controllers[0].safety_filter",
            "a table with a `kind`",
        ),
        (roll_gains, "gains = 5", "channels.roll.gains", "a table"),
        (
            "reference = { kind = \"cosine\", amplitude = 0.1, omega = 1.0 }",
            "reference = 3",
            "channels.roll.reference",
            "a table with a `kind`",
        ),
        (
            "initial = { value = 0.25, rate = 1.5 }",
            "initial = \"x\"",
            "channels.roll.initial",
            "a table",
        ),
        (
            "name = \"paper\"",
            "name = \"paper\"\nposition = 5",
            "position",
            "a table",
        ),
    ];
    for (old, new, field, expected) in cases {
        let d = error(old, new);
        assert_eq!(d.field, field, "{new}: {d}");
        assert!(d.message.contains(&format!("expected {expected}")), "{new}: {d}");
        for rust in ["struct ", "enum ", "Raw", "Override", "GainTable"] {
            assert!(!d.message.contains(rust), "{new} names a Rust type: {d}");
        }
    }
}
