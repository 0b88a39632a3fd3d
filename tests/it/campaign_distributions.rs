//! Every distribution form of a `[[vary]]` entry checks its arity, its types and its keys: each
//! malformed one is a located error naming the item at fault and the form that would be valid,
//! never a value read some other way or silently ignored. The first tests pin the distributions a
//! campaign used to accept (or crash on) one by one.

use std::path::{Path, PathBuf};

use quadviz::campaign::{Campaign, CampaignError, Distribution};
use quadviz::scenario::{Diagnostic, ScenarioError};

use crate::scenario_errors::position;

/// A campaign beside the repository's own, so that `../scenarios/paper.toml` is its base.
fn campaign_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("campaigns/bad.toml")
}

/// A campaign varying `field` with `entry` (the rest of its `[[vary]]` table).
fn campaign(field: &str, entry: &str) -> String {
    format!("base = \"../scenarios/paper.toml\"\nruns = 10\n\n[[vary]]\nfield = \"{field}\"\n{entry}\n")
}

fn parse(text: &str) -> Result<Campaign, CampaignError> {
    Campaign::parse(text, &campaign_path())
}

/// The located error `text` is refused with.
fn refusal(text: &str) -> Diagnostic {
    match parse(text) {
        Ok(c) => panic!("accepted, as {:?}:\n{text}", c.variations),
        Err(CampaignError::Invalid(ScenarioError::Invalid(d))) => *d,
        Err(e) => panic!("not a located error: {e}"),
    }
}

/// `entry` (varying vehicle.mass) is refused at the first `at` in the file, in `field`, with a
/// message that says each of `phrases`.
fn assert_refused(entry: &str, at: &str, field: &str, phrases: &[&str]) {
    let text = campaign("vehicle.mass", entry);
    let d = refusal(&text);
    let (line, column) = position(&text, at, at);
    assert_eq!((d.line, d.column), (line, column), "{at:?} in\n{text}\n{d}");
    assert_eq!(d.field, field, "{d}");
    assert_eq!(d.file, campaign_path());
    for phrase in phrases {
        assert!(d.message.contains(phrase), "{phrase:?} in: {d}");
    }
}

#[test]
fn a_linspace_grid_with_an_unknown_key_is_refused_not_ignored() {
    // `step` was dropped silently: the grid ran its 3 values as if it were not there.
    assert_refused(
        "grid = { from = 0.6, to = 0.7, count = 3, step = 0.01 }",
        "step",
        "vary[0].grid.step",
        &[
            "unknown field `step`, expected one of `from`, `to`, `count`",
            "grid takes [v1, v2, …]",
            "{ from = a, to = b, count = n }",
        ],
    );
    assert_refused(
        "grid = { from = 0.6, to = 0.7, cuont = 3 }",
        "cuont",
        "vary[0].grid.cuont",
        &["did you mean `count`?", "grid takes"],
    );
}

#[test]
fn a_normal_given_as_an_array_is_refused_not_read_as_mean_std_lo_hi() {
    // serde reads a struct from a sequence: [m, s, a, b] passed as the table, and a fifth item,
    // even a string, was ignored.
    for normal in [
        "[0.65, 0.1, 0.5, 0.8]",
        "[0.65, 0.1, 0.5, 0.8, \"junk\"]",
        "[1.0]",
        "[1, 2, 3]",
    ] {
        assert_refused(
            &format!("normal = {normal}"),
            normal,
            "vary[0].normal",
            &[
                "invalid type: an array, expected a table",
                "normal takes { mean = m, std = s, lo = a, hi = b }",
            ],
        );
    }
}

#[test]
fn a_uniform_wider_than_the_largest_number_is_refused_not_a_panic_in_every_run() {
    // hi − lo overflows to inf: the sampler panicked in the first run.
    let text = campaign("channels.roll.disturbance.phase", "uniform = [-1e308, 1e308]");
    let d = refusal(&text);
    assert_eq!(d.field, "vary[0].uniform", "{d}");
    assert_eq!((d.line, d.column), position(&text, "[-1e308", "[-1e308"));
    assert!(d.message.contains("wider than the largest number"), "{d}");
}

#[test]
fn a_linspace_grid_wider_than_the_largest_number_is_refused_not_run_with_nan_values() {
    // (to − from) overflowed: the grid's values were NaN and inf, and every run was rejected.
    let text = campaign(
        "channels.roll.disturbance.phase",
        "grid = { from = -1e308, to = 1e308, count = 3 }",
    );
    let d = refusal(&text);
    assert_eq!(d.field, "vary[0].grid", "{d}");
    assert!(d.message.contains("wider than the largest number"), "{d}");
}

#[test]
fn a_grid_that_repeats_a_value_is_refused_not_run_twice() {
    assert_refused(
        "grid = [0.6, 0.7, 0.6]",
        "0.6]",
        "vary[0].grid[2]",
        &["the grid gives 0.6 twice (items 0 and 2)"],
    );
    assert_refused(
        "grid = { from = 0.6, to = 0.6, count = 4 }",
        "{ from",
        "vary[0].grid",
        &["would run the one value 0.6 4 times", "grid = [0.6]"],
    );
    assert_refused(
        "grid = { from = 0.6, to = 0.6000000000000001, count = 5 }",
        "{ from",
        "vary[0].grid",
        &["repeats values"],
    );
}

#[test]
fn a_linspace_grid_of_the_wrong_shape_names_its_form_not_an_untagged_enum() {
    // Each of these used to say only "data did not match any variant of untagged enum RawGrid".
    let cases = [
        (
            "grid = { from = 0.6, to = 0.7, count = 3.0 }",
            "3.0",
            "vary[0].grid.count",
            "invalid type: floating point 3.0, expected a whole number",
        ),
        (
            "grid = { from = 0.6, to = 0.7 }",
            "{ from",
            "vary[0].grid.count",
            "missing field `count`",
        ),
        (
            "grid = { from = 0.6, to = \"0.7\", count = 2 }",
            "\"0.7\"",
            "vary[0].grid.to",
            "invalid type: string \"0.7\", expected a number",
        ),
        (
            "grid = [0.6, [0.7]]",
            "[0.7]",
            "vary[0].grid[1]",
            "invalid type: an array, expected a number",
        ),
        (
            "grid = \"0.6\"",
            "\"0.6\"",
            "vary[0].grid",
            "expected an array or a table",
        ),
    ];
    for (entry, at, field, phrase) in cases {
        assert_refused(entry, at, field, &[phrase, "grid takes [v1, v2, …]"]);
    }
    assert_refused(
        "grid = { from = 0.6, to = 0.7, count = -2 }",
        "{ from",
        "vary[0].grid",
        &["a grid needs count ≥ 1, got -2"],
    );
}

#[test]
fn every_distribution_form_checks_its_arity_types_and_keys() {
    let cases = [
        // uniform and log_uniform: exactly two numbers.
        (
            "uniform = [0.5, 0.8, 0.9]",
            "[0.5",
            "vary[0].uniform",
            "an array of 3 items where exactly 2 are needed",
            "uniform takes [lo, hi]",
        ),
        (
            "uniform = [0.5]",
            "[0.5]",
            "vary[0].uniform",
            "an array of 1 item where exactly 2 are needed",
            "uniform takes [lo, hi]",
        ),
        (
            "uniform = []",
            "[]",
            "vary[0].uniform",
            "an array of 0 items where exactly 2 are needed",
            "uniform takes [lo, hi]",
        ),
        (
            "uniform = 0.5",
            "0.5",
            "vary[0].uniform",
            "invalid type: floating point 0.5, expected an array",
            "uniform takes [lo, hi]",
        ),
        (
            "uniform = { lo = 0.5, hi = 0.8 }",
            "{ lo",
            "vary[0].uniform",
            "invalid type: a table, expected an array",
            "uniform takes [lo, hi]",
        ),
        (
            "uniform = [\"0.5\", 0.8]",
            "\"0.5\"",
            "vary[0].uniform[0]",
            "invalid type: string \"0.5\", expected a number",
            "uniform takes [lo, hi]",
        ),
        (
            "uniform = [0.5, true]",
            "true",
            "vary[0].uniform[1]",
            "invalid type: boolean true, expected a number",
            "uniform takes [lo, hi]",
        ),
        (
            "log_uniform = [0.5, 0.6, 0.7]",
            "[0.5",
            "vary[0].log_uniform",
            "an array of 3 items where exactly 2 are needed",
            "log_uniform takes [lo, hi], two numbers with 0 < lo < hi",
        ),
        (
            "log_uniform = [[0.5], 0.6]",
            "[0.5]",
            "vary[0].log_uniform[0]",
            "invalid type: an array, expected a number",
            "log_uniform takes [lo, hi]",
        ),
        // normal: a table of exactly mean, std, lo and hi.
        (
            "normal = { mean = 0.65, std = 0.1, lo = 0.5 }",
            "{ mean",
            "vary[0].normal.hi",
            "missing field `hi`",
            "normal takes { mean = m, std = s, lo = a, hi = b }",
        ),
        (
            "normal = { mean = 0.65, sd = 0.1, lo = 0.5, hi = 0.8 }",
            "sd",
            "vary[0].normal.sd",
            "unknown field `sd`, expected one of `mean`, `std`, `lo`, `hi`; did you mean `std`?",
            "normal takes {",
        ),
        (
            "normal = { mean = 0.65, std = 0.1, lo = 0.5, hi = 0.8, x = 1 }",
            "x =",
            "vary[0].normal.x",
            "unknown field `x`",
            "normal takes {",
        ),
        (
            "normal = { mean = \"0.65\", std = 0.1, lo = 0.5, hi = 0.8 }",
            "\"0.65\"",
            "vary[0].normal.mean",
            "invalid type: string \"0.65\", expected a number",
            "normal takes {",
        ),
        (
            "normal = { mean = 0.65, std = [0.1], lo = 0.5, hi = 0.8 }",
            "[0.1]",
            "vary[0].normal.std",
            "invalid type: an array, expected a number",
            "normal takes {",
        ),
        (
            "normal = 0.65",
            "0.65",
            "vary[0].normal",
            "invalid type: floating point 0.65, expected a table",
            "normal takes {",
        ),
        // choose: an array of numbers.
        (
            "choose = { a = 1 }",
            "{ a",
            "vary[0].choose",
            "invalid type: a table, expected an array",
            "choose takes [v1, v2, …]",
        ),
        (
            "choose = [0.6, \"x\"]",
            "\"x\"",
            "vary[0].choose[1]",
            "invalid type: string \"x\", expected a number",
            "choose takes [v1, v2, …]",
        ),
        (
            "choose = 0.6",
            "0.6",
            "vary[0].choose",
            "expected an array",
            "choose takes [v1, v2, …]",
        ),
        // Tables given as headers are checked the same.
        (
            "[[vary.uniform]]",
            "[[vary.uniform]]",
            "vary[0].uniform",
            "invalid type: an array of tables, expected an array",
            "uniform takes [lo, hi]",
        ),
        (
            "[vary.normal]\nmean = 0.65\nstd = 0.1\nlo = 0.5\nhi = 0.8\nsigma = 1",
            "sigma",
            "vary[0].normal.sigma",
            "unknown field `sigma`",
            "normal takes {",
        ),
    ];
    for (entry, at, field, phrase, form) in cases {
        assert_refused(entry, at, field, &[phrase, form]);
    }
    let values = [
        ("choose = []", "[]", "vary[0].choose", "choose needs at least one value"),
        ("grid = []", "[]", "vary[0].grid", "a grid needs at least one value"),
        (
            "uniform = [0.8, 0.5]",
            "[0.8",
            "vary[0].uniform",
            "uniform = [lo, hi] needs lo < hi, got [0.8, 0.5]",
        ),
        (
            "log_uniform = [0.0, 1.0]",
            "[0.0",
            "vary[0].log_uniform",
            "log_uniform needs 0 < lo, got lo = 0",
        ),
        (
            "normal = { mean = 0.65, std = 0.0, lo = 0.5, hi = 0.8 }",
            "{ mean",
            "vary[0].normal",
            "normal needs std > 0, got 0",
        ),
        (
            "normal = { mean = 0.9, std = 0.1, lo = 0.5, hi = 0.8 }",
            "{ mean",
            "vary[0].normal",
            "normal's mean 0.9 must lie in [lo, hi] = [0.5, 0.8]",
        ),
        (
            "normal = { mean = 0.65, std = 0.1, lo = 0.8, hi = 0.5 }",
            "{ mean",
            "vary[0].normal",
            "normal needs lo < hi, got lo = 0.8, hi = 0.5",
        ),
    ];
    for (entry, at, field, phrase) in values {
        assert_refused(entry, at, field, &[phrase]);
    }
}

#[test]
fn an_entry_with_two_distributions_none_or_a_misspelt_one_is_a_located_error() {
    let forms = "exactly one of uniform, log_uniform, normal, choose, grid";
    assert_refused(
        "uniform = [0.5, 0.8]\nchoose = [0.6]",
        "\"vehicle.mass\"",
        "vary[0].field",
        &[forms, "got uniform, choose"],
    );
    assert_refused(
        "normal = { mean = 0.65, std = 0.1, lo = 0.5, hi = 0.8 }\n[vary.grid]\nfrom = 0.6\nto = 0.7\ncount = 2",
        "\"vehicle.mass\"",
        "vary[0].field",
        &[forms, "got normal, grid"],
    );
    assert_refused("", "\"vehicle.mass\"", "vary[0].field", &[forms, "got none"]);
    assert_refused(
        "unifrom = [0.5, 0.8]",
        "unifrom",
        "vary[0].unifrom",
        &["unknown field `unifrom`", "did you mean `uniform`?"],
    );
}

#[test]
fn every_well_formed_distribution_is_read_as_written() {
    let read = |entry: &str| {
        let c = parse(&campaign("vehicle.mass", entry)).unwrap_or_else(|e| panic!("{entry}: {e}"));
        c.variations[0].distribution.clone()
    };
    assert_eq!(read("uniform = [0.5, 1]"), Distribution::Uniform { lo: 0.5, hi: 1.0 });
    assert_eq!(
        read("log_uniform = [0.5, 0.8]"),
        Distribution::LogUniform { lo: 0.5, hi: 0.8 }
    );
    let normal = Distribution::Normal {
        mean: 0.65,
        std: 0.1,
        lo: 0.5,
        hi: 0.8,
    };
    assert_eq!(read("normal = { hi = 0.8, lo = 0.5, std = 0.1, mean = 0.65 }"), normal);
    assert_eq!(
        read("[vary.normal]\nmean = 0.65\nstd = 0.1\nlo = 0.5\nhi = 0.8"),
        normal
    );
    assert_eq!(
        read("choose = [0.6, 0.6, 0.7]"),
        Distribution::Choose(vec![0.6, 0.6, 0.7])
    );
    assert_eq!(read("grid = [0.6]"), Distribution::Grid(vec![0.6]));
    assert_eq!(
        read("grid = { from = 0.6, to = 0.6, count = 1 }"),
        Distribution::Grid(vec![0.6])
    );
    assert_eq!(
        read("grid = { from = 0.5, to = 1, count = 3 }"),
        Distribution::Grid(vec![0.5, 0.75, 1.0])
    );
}
