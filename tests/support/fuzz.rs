//! What the fuzzers of scenario and campaign files share: how they are seeded and keep their
//! failures, and where the numbers they mutate are in a TOML text.

use proptest::test_runner::{Config, FileFailurePersistence, RngSeed};

/// `cases` cases, the same on every run: from `seed`, unless `QUADVIZ_FUZZ_SEED=N` asks for
/// others. Any failure found is kept in the committed file `regressions` (relative to the
/// package) and tried first from then on.
pub fn config(cases: u32, seed: u64, regressions: &'static str) -> Config {
    let seed = std::env::var("QUADVIZ_FUZZ_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(seed);
    Config {
        cases,
        rng_seed: RngSeed::Fixed(seed),
        failure_persistence: Some(Box::new(FileFailurePersistence::Direct(regressions))),
        ..Config::default()
    }
}

/// Byte ranges of the number-like tokens of `text` (digits, signs, dots, exponents; nan and inf).
pub fn number_spans(text: &str) -> Vec<(usize, usize)> {
    let bytes = text.as_bytes();
    let mut spans = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        let starts = bytes[i].is_ascii_digit()
            || (matches!(bytes[i], b'-' | b'+') && bytes.get(i + 1).is_some_and(u8::is_ascii_digit));
        let after_word = i > 0 && (bytes[i - 1].is_ascii_alphanumeric() || bytes[i - 1] == b'_');
        if starts && !after_word {
            let start = i;
            i += 1;
            while i < bytes.len() && (bytes[i].is_ascii_alphanumeric() || matches!(bytes[i], b'.' | b'_' | b'-' | b'+'))
            {
                i += 1;
            }
            spans.push((start, i));
        } else {
            i += 1;
        }
    }
    spans
}
