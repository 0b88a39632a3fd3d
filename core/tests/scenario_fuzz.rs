//! Thousands of broken scenarios against the parser: it must never panic, and every error must be
//! a located diagnostic (`fuzz.toml:LINE:COL: ...`) that points inside the text.

use std::path::Path;

use proptest::prelude::*;
use proptest::sample::Index;

use quadviz_core::scenario::{Scenario, ScenarioError};

#[path = "../../tests/support/fuzz.rs"]
mod fuzz;
use fuzz::{LineMutation, mutate_lines, number_spans, replace_span};

const BASE: &str = include_str!("../../scenarios/paper.toml");
const CASES: u32 = 5000;

/// Parse `text` and check the outcome: `Ok`, or a well-formed located diagnostic.
fn check(text: &str) -> Result<(), TestCaseError> {
    match Scenario::parse(text, Path::new("fuzz.toml")) {
        Ok(s) => {
            prop_assert!(s.dt > 0.0 && s.dt <= s.duration, "dt {} duration {}", s.dt, s.duration);
            prop_assert!(s.duration.is_finite() && s.steps >= 1);
            prop_assert!(!s.controllers.is_empty());
            for c in &s.channels {
                // The base scenario's form: |y| ≤ h_c with a fixed h_b inside it.
                let (Some(h_c), Some(h_b)) = (c.constraint.symmetric_bound(), c.constraint.fixed_barrier()) else {
                    prop_assert!(false, "{:?}", c.constraint);
                    continue;
                };
                prop_assert!(h_c > 0.0 && h_c.is_finite());
                prop_assert!(h_b > 0.0 && h_b <= h_c + 1e-9);
                prop_assert!(c.narrowest_barrier == h_b);
            }
        }
        Err(ScenarioError::Read { .. }) => prop_assert!(false, "parse gave a read error"),
        Err(ScenarioError::Invalid(d)) => {
            let lines = text.split('\n').count();
            let display = d.to_string();
            prop_assert!(
                d.line >= 1 && d.line <= lines + 1,
                "line {} of {lines}: {display}",
                d.line
            );
            let source = text
                .split('\n')
                .nth(d.line - 1)
                .unwrap_or_default()
                .trim_end_matches('\r');
            prop_assert!(
                d.column >= 1 && d.column <= source.chars().count() + 1,
                "column {} of a {}-char line: {display}",
                d.column,
                source.chars().count()
            );
            let said = d.message.strip_prefix("TOML syntax:").unwrap_or(&d.message);
            prop_assert!(!said.trim().is_empty(), "empty message: {display}");
            // A field the message names is the field the error is in.
            for marker in ["unknown field `", "missing field `", "duplicate key `"] {
                if let Some(rest) = d.message.split_once(marker).map(|(_, rest)| rest)
                    && let Some((key, table)) = rest.split_once('`')
                    && (table.starts_with(" in ")
                        || marker != "duplicate key `" && (table.is_empty() || table.starts_with(", ")))
                    && key.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
                {
                    prop_assert!(
                        d.field == key || d.field.ends_with(&format!(".{key}")),
                        "field `{}` for {display}",
                        d.field
                    );
                }
            }
            prop_assert!(!d.message.contains('\n'), "message on several lines: {display}");
            // The file's words, never the Rust types it is read into.
            for leak in ["struct ", "enum ", "a sequence", "a map"] {
                prop_assert!(!d.message.contains(leak), "a Rust type named: {display}");
            }
            prop_assert_eq!(d.file.as_path(), Path::new("fuzz.toml"));
            let header = format!("fuzz.toml:{}:{}: error in `", d.line, d.column);
            prop_assert!(display.starts_with(&header), "{display}");
            // The snippet shows the offending line.
            let snippet = format!("\n{} | {source}\n", d.line);
            prop_assert!(display.contains(&snippet), "no {snippet:?} in:\n{display}");
        }
    }
    Ok(())
}

// ---- Mutations of the valid base scenario. ----

/// Byte ranges of the keys of `text`: a bare word followed by ` =`.
fn keys(text: &str) -> Vec<(usize, usize)> {
    let bytes = text.as_bytes();
    let word = |b: u8| b.is_ascii_alphanumeric() || b == b'_' || b == b'-';
    let mut spans = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        if word(bytes[i]) && (i == 0 || !word(bytes[i - 1])) {
            let start = i;
            while i < bytes.len() && word(bytes[i]) {
                i += 1;
            }
            if text[i..].starts_with(" =") {
                spans.push((start, i));
            }
        } else {
            i += 1;
        }
    }
    spans
}

#[derive(Debug, Clone)]
enum Mutation {
    Lines(LineMutation),
    ReplaceNumber(Index, String),
    ReplaceKey(Index, String),
}

fn apply(text: &str, mutation: &Mutation) -> String {
    match mutation {
        Mutation::Lines(lines) => mutate_lines(text, lines),
        Mutation::ReplaceNumber(i, value) => replace_span(text, &number_spans(text), i, value),
        Mutation::ReplaceKey(i, key) => replace_span(text, &keys(text), i, key),
    }
}

/// Numbers a validator must cope with.
fn number() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("0".to_owned()),
        Just("0.0".to_owned()),
        Just("-0.0".to_owned()),
        Just("-1".to_owned()),
        Just("1e308".to_owned()),
        Just("-1e308".to_owned()),
        Just("1e400".to_owned()),
        Just("5e-324".to_owned()),
        Just("1e-300".to_owned()),
        Just("nan".to_owned()),
        Just("-nan".to_owned()),
        Just("inf".to_owned()),
        Just("+inf".to_owned()),
        Just("-inf".to_owned()),
        Just("9223372036854775807".to_owned()),
        Just("99999999999999999999".to_owned()),
        Just("0x1f".to_owned()),
        Just("1_000".to_owned()),
        Just("1__0".to_owned()),
        Just("01".to_owned()),
        Just("1.".to_owned()),
        Just("\"1.0\"".to_owned()),
        Just("true".to_owned()),
        Just("[]".to_owned()),
        Just("{}".to_owned()),
        Just("[1, 2, 3]".to_owned()),
        Just("1979-05-27T07:32:00Z".to_owned()),
        any::<f64>().prop_map(|f| format!("{f:?}")),
        any::<i64>().prop_map(|i| i.to_string()),
        (-1e3..1e3f64).prop_map(|f| f.to_string()),
        (-1e-3..1e-3f64).prop_map(|f| format!("{f:e}")),
    ]
}

/// Keys: the schema's own (so a key can move to the wrong place), near misses, and noise.
fn key() -> impl Strategy<Value = String> {
    prop_oneof![
        prop::sample::select(vec![
            "name",
            "description",
            "duration",
            "dt",
            "seed",
            "vehicle",
            "start",
            "record",
            "metrics",
            "channels",
            "controllers",
            "reference",
            "initial",
            "constraint",
            "barrier",
            "gains",
            "disturbance",
            "kind",
            "amplitude",
            "omega",
            "offset",
            "value",
            "rate",
            "c1",
            "kappa",
            "kapa",
            "l_delta",
            "law",
            "color",
            "gust",
            "noise",
            "mass",
            "equations",
            "disturbance_term",
        ])
        .prop_map(str::to_owned),
        "[a-z_][a-z0-9_-]{0,12}",
        "\"[^\"\\\\\n]{0,8}\"",
        "[a-z]{1,4}\\.[a-z]{1,4}",
    ]
}

/// Whole lines: table headers, key-values of the schema, and random text.
fn line() -> impl Strategy<Value = String> {
    prop_oneof![
        prop::sample::select(vec![
            "[vehicle]",
            "[start]",
            "[record]",
            "[metrics]",
            "[channels.roll]",
            "[channels.yaw]",
            "[channels]",
            "[[controllers]]",
            "[[channels]]",
            "[controllers]",
            "law = \"smc\"",
            "law = \"smc-blf\"",
            "name = \"SMC\"",
            "controllers = []",
            "barrier = 0.1",
            "barrier = 0.3",
            "initial = { value = 9.0 }",
            "reference = { kind = \"minimum-jerk\", to = 0.1, duration = 0.0 }",
            "reference = { kind = \"step\", to = 0.2 }",
            "reference = { kind = \"sine\" }",
            "disturbance = { gust = { start = 1.0, duration = -1.0, magnitude = 2.0 } }",
            "disturbance = { noise = -1.0 }",
            "gains = { roll = { kappa = 0.5 } }",
            "disturbance_term = \"sign\"",
            "equations = \"printed\"",
            "color = [255, 0, 300]",
            "seed = -1",
            "settling_band = 1.5",
            "scalar_rate = 0.0",
            "trail = -1.0",
            "dt.x = 1",
            "a = { b = 1, b = 2 }",
            "\"quoted key\" = 1",
            "x = \"\"\"",
            "'''",
        ])
        .prop_map(str::to_owned),
        (key(), number()).prop_map(|(k, v)| format!("{k} = {v}")),
        "[ -~]{0,40}",
        "\\PC{0,20}",
    ]
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        1 => any::<Index>().prop_map(|i| Mutation::Lines(LineMutation::Delete(i))),
        1 => any::<Index>().prop_map(|i| Mutation::Lines(LineMutation::Duplicate(i))),
        1 => (any::<Index>(), any::<Index>()).prop_map(|(i, j)| Mutation::Lines(LineMutation::Swap(i, j))),
        1 => (any::<Index>(), line()).prop_map(|(i, l)| Mutation::Lines(LineMutation::Replace(i, l))),
        1 => (any::<Index>(), line()).prop_map(|(i, l)| Mutation::Lines(LineMutation::Insert(i, l))),
        3 => (any::<Index>(), number()).prop_map(|(i, v)| Mutation::ReplaceNumber(i, v)),
        2 => (any::<Index>(), key()).prop_map(|(i, k)| Mutation::ReplaceKey(i, k)),
        1 => any::<Index>().prop_map(|i| Mutation::Lines(LineMutation::Truncate(i))),
    ]
}

// ---- Random text. ----

/// Text made of TOML's own punctuation and words, so it gets past the first character.
fn tomlish() -> impl Strategy<Value = String> {
    let token = prop_oneof![
        prop::sample::select(vec![
            "[",
            "]",
            "[[",
            "]]",
            "{",
            "}",
            "=",
            " = ",
            ",",
            ".",
            "\"",
            "'",
            "\"\"\"",
            "#",
            "\n",
            "\r\n",
            " ",
            "\t",
            "-",
            "+",
            "nan",
            "inf",
            "true",
            "1",
            "0.5",
            "1e3",
            "duration",
            "dt",
            "channels",
            "roll",
            "controllers",
            "law",
            "smc",
            "é",
            "δ",
            "\u{0}",
            "\u{7f}",
            "\u{feff}",
        ])
        .prop_map(str::to_owned),
        key(),
        number(),
    ];
    prop::collection::vec(token, 0..60).prop_map(|tokens| tokens.concat())
}

proptest! {
    // The same cases on every run (`QUADVIZ_FUZZ_SEED=N` explores others); failures are kept.
    #![proptest_config(fuzz::config(CASES, 9_273_006, "tests/scenario_fuzz.proptest-regressions"))]

    #[test]
    fn mutated_base_scenarios_are_ok_or_located_errors(mutations in prop::collection::vec(mutation(), 1..5)) {
        let text = mutations.iter().fold(BASE.to_owned(), |text, m| apply(&text, m));
        check(&text)?;
    }

    #[test]
    fn one_replaced_number_is_ok_or_a_located_error(which in any::<Index>(), value in number()) {
        check(&apply(BASE, &Mutation::ReplaceNumber(which, value)))?;
    }

    #[test]
    fn truncated_base_scenarios_are_ok_or_located_errors(at in any::<Index>()) {
        check(&mutate_lines(BASE, &LineMutation::Truncate(at)))?;
    }

    #[test]
    fn random_strings_are_located_errors(text in any::<String>()) {
        check(&text)?;
    }

    #[test]
    fn random_toml_like_text_is_ok_or_a_located_error(text in tomlish()) {
        check(&text)?;
    }
}

#[test]
fn the_mutation_helpers_find_what_they_mutate() {
    let numbers = number_spans(BASE);
    let values: Vec<&str> = numbers.iter().map(|&(s, e)| &BASE[s..e]).collect();
    for expected in ["10.0", "0.001", "0.1", "-0.1", "-0.25", "-1.5", "1.40"] {
        assert!(values.contains(&expected), "{expected} not in {values:?}");
    }
    assert!(!values.iter().any(|v| v.contains(' ')), "{values:?}");
    let keys: Vec<&str> = keys(BASE).iter().map(|&(s, e)| &BASE[s..e]).collect();
    for expected in ["name", "duration", "dt", "reference", "kind", "kappa", "l_delta", "law"] {
        assert!(keys.contains(&expected), "{expected} not in {keys:?}");
    }
    // The base is valid, so every failure the properties find is the mutation's.
    Scenario::parse(BASE, Path::new("fuzz.toml")).expect("the base scenario is valid");
}
