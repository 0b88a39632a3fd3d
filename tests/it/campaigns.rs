//! Campaigns: the paper's claim over its feasibility region, rows identical whatever the threads
//! and shards, rejected runs counted, located errors, a clean stop that keeps what finished.

use std::path::{Path, PathBuf};
use std::process::Stdio;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::Duration;

use quadviz::campaign::{self, Campaign, CampaignOptions, Row, Shard};
use quadviz::output::Output;

use crate::common::{quadviz, run_ok, timing_sensitive, write_campaign, write_paper_lasting};
use crate::scenario_errors::position;

fn campaigns_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("campaigns")
}

/// A whole campaign's options, writing to `out`, quietly, on every core.
pub fn options(out: &Path) -> CampaignOptions {
    CampaignOptions {
        out: Some(Output::resolve(out, "the results").unwrap()),
        collect: false,
        shard: Shard::WHOLE,
        threads: None,
        keep_worst: 0,
        stop: Arc::new(AtomicBool::new(false)),
        progress: false,
        save: None,
    }
}

/// A small campaign in `dir`: the paper shortened to 2 s, a grid of two masses, random phases
/// and initial errors, 15 runs per cell.
fn small_campaign(dir: &Path) -> PathBuf {
    write_paper_lasting(dir, "short.toml", 2.0);
    write_campaign(
        dir,
        "small.toml",
        r#"base = "short.toml"
runs = 15
seed = 11

[[vary]]
field = "vehicle.mass"
grid = [0.6, 0.7]

[[vary]]
field = "channels.*.disturbance.phase"
uniform = [0.0, 6.28]

[[vary]]
field = "channels.roll.initial.value"
uniform = [-0.2, 0.4]    # beyond the barrier (0.1 ± 0.25) in part: those runs are rejected

[[vary]]
field = "controllers.SMC-BLF.gains.roll.kappa"
log_uniform = [2.0, 8.0]
"#,
    )
}

fn read(path: &Path) -> Vec<Row> {
    campaign::read_results(path).unwrap().1
}

#[test]
fn smc_blf_never_leaves_the_constraint_over_the_papers_feasibility_region_and_smc_does() {
    let _cpu = timing_sensitive();
    let campaign = Campaign::load(&campaigns_dir().join("paper-robustness.toml")).unwrap();
    assert!(campaign.total_runs() >= 1000);
    let dir = tempfile::tempdir().unwrap();
    let report = campaign::execute(&campaign, &options(&dir.path().join("r.parquet"))).unwrap();
    let s = &report.summary;
    assert_eq!((s.runs, s.rejected), (campaign.total_runs(), 0));
    let [smc, blf] = [&s.controllers[0], &s.controllers[1]];
    assert_eq!(
        (blf.name.as_str(), blf.violations, blf.faults),
        ("SMC-BLF", 0, 0),
        "{blf:?}"
    );
    assert!(blf.worst_margin.is_some_and(|m| m > 0.0));
    assert!(smc.violations > 0 && smc.violation_interval[0] > 0.0, "{smc:?}");
    // docs/campaigns.md's table, to its printed digits: SMC 5 of 1000 (0.21 %–1.17 %), worst margin
    // −0.02462 in run 170; SMC-BLF 0 (0.00 %–0.38 %), worst 0.00220 in run 825.
    let printed = |x: f64, digits: i32| (x * 10f64.powi(digits)).round() / 10f64.powi(digits);
    assert_eq!(smc.violations, 5, "{smc:?}");
    assert_eq!(
        (printed(smc.worst_margin.unwrap(), 5), smc.worst_run),
        (-0.02462, Some(170)),
        "{smc:?}"
    );
    assert_eq!(
        smc.violation_interval.map(|p| printed(100.0 * p, 2)),
        [0.21, 1.17],
        "{smc:?}"
    );
    assert_eq!(
        (printed(blf.worst_margin.unwrap(), 5), blf.worst_run),
        (0.0022, Some(825)),
        "{blf:?}"
    );
    assert_eq!(blf.violation_interval.map(|p| printed(100.0 * p, 2)), [0.0, 0.38]);
    assert_eq!(read(&dir.path().join("r.parquet")).len() as u64, 1000 * 2 * 4);
}

#[test]
fn rows_are_identical_whatever_the_threads_and_the_shards() {
    let dir = tempfile::tempdir().unwrap();
    let campaign = Campaign::load(&small_campaign(dir.path())).unwrap();
    assert_eq!(campaign.total_runs(), 30);
    let run = |name: &str, threads: Option<usize>, shard: Shard| {
        let out = dir.path().join(name);
        let mut o = options(&out);
        (o.threads, o.shard) = (threads, shard);
        (campaign::execute(&campaign, &o).unwrap().summary, out)
    };
    let (one_summary, one) = run("one.parquet", Some(1), Shard::WHOLE);
    let (two_summary, two) = run("two.parquet", Some(2), Shard::WHOLE);
    let rows = read(&one);
    assert_eq!(rows, read(&two));
    assert_eq!(one_summary, two_summary);
    assert!(one_summary.rejected > 0 && one_summary.rejected < 30, "{one_summary:?}");
    assert!(
        rows.iter()
            .any(|r| r.rejected.as_deref().is_some_and(|w| w.contains("initial error")))
    );
    let shards: Vec<PathBuf> = (0..3)
        .map(|index| run(&format!("s{index}.parquet"), Some(2), Shard { index, count: 3 }).1)
        .collect();
    let merged = dir.path().join("merged.parquet");
    let merged_summary = campaign::merge(
        &shards,
        &Output::resolve(&merged, "the merge").unwrap(),
        false,
        &AtomicBool::new(false),
    )
    .unwrap();
    assert_eq!(read(&merged), rows);
    assert_eq!(merged_summary.controllers, one_summary.controllers);
    // The grid: 15 runs at each mass; the masses are the run's own column.
    let masses: Vec<f64> = rows.iter().step_by(8).map(|r| r.values[0]).collect();
    assert_eq!(masses, [[0.6; 15], [0.7; 15]].concat());
}

#[test]
fn kubernetes_shards_from_job_completion_index_merge_into_the_same_rows() {
    let dir = tempfile::tempdir().unwrap();
    let file = small_campaign(dir.path());
    let whole = dir.path().join("whole.parquet");
    run_ok(quadviz().args(["campaign", "-q"]).arg(&file).arg("--out").arg(&whole));
    for index in 0..3 {
        run_ok(
            quadviz()
                .args(["campaign", "-q", "--shards", "3"])
                .arg(&file)
                .env("JOB_COMPLETION_INDEX", index.to_string()),
        );
        assert!(dir.path().join(format!("small.shard-{index}-of-3.parquet")).is_file());
    }
    let merged = dir.path().join("merged.parquet");
    let output = run_ok(
        quadviz()
            .args(["campaign", "merge"])
            .args((0..3).map(|i| dir.path().join(format!("small.shard-{i}-of-3.parquet"))))
            .arg("--out")
            .arg(&merged),
    );
    assert!(String::from_utf8_lossy(&output.stdout).contains("95% Wilson"));
    assert_eq!(read(&merged), read(&whole));
}

/// `text` as a campaign is refused with exit 2 and a first line `bad.toml:LINE:COL: error in
/// `FIELD`: …` pointing at `at` and saying `phrase`.
fn assert_located_campaign_error(text: &str, at: &str, field: &str, phrase: &str) {
    let (code, stderr) = campaign_error(text);
    assert_eq!(code, Some(2), "{text}\n{stderr}");
    let (line, column) = position(text, at, at);
    let header = format!("bad.toml:{line}:{column}: error in `{field}`: ");
    assert!(
        stderr.starts_with(&header),
        "expected {header:?} for\n{text}\ngot:\n{stderr}"
    );
    assert!(
        stderr.lines().next().unwrap_or_default().contains(phrase),
        "{phrase:?} in {stderr}"
    );
}

/// `quadviz campaign FILE` on `text` in a fresh folder beside a copy of the paper: (exit, stderr).
fn campaign_error(text: &str) -> (Option<i32>, String) {
    let dir = tempfile::tempdir().unwrap();
    std::fs::copy(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/paper.toml"),
        dir.path().join("paper.toml"),
    )
    .unwrap();
    let path = dir.path().join("bad.toml");
    std::fs::write(&path, text).unwrap();
    let output = crate::common::run(quadviz().arg("campaign").arg(&path));
    assert!(
        !dir.path().join("bad.parquet").exists(),
        "no results for a bad campaign"
    );
    let stderr = String::from_utf8_lossy(&output.stderr).replace(&*path.to_string_lossy(), "bad.toml");
    (output.status.code(), stderr)
}

#[test]
fn bad_campaigns_are_located_errors() {
    let head = "base = \"paper.toml\"\nruns = 10\n";
    let cases = [
        (
            format!("{head}[[vary]]\nfield = \"vehicle.mas\"\nuniform = [0.5, 0.8]\n"),
            "\"vehicle.mas\"",
            "vary[0].field",
            "did you mean `mass`?",
        ),
        (
            format!("{head}[[vary]]\nfield = \"controllers.SMCBLF.gains.roll.kappa\"\nuniform = [2.0, 8.0]\n"),
            "\"controllers.SMCBLF",
            "vary[0].field",
            "did you mean `SMC-BLF`?",
        ),
        (
            format!("{head}[[vary]]\nfield = \"vehicle.mass\"\nuniform = [-0.1, 0.8]\n"),
            "[-0.1, 0.8]",
            "vary[0].uniform",
            "vehicle.mass = -0.1 is outside its valid range: vehicle.mass must be > 0",
        ),
        (
            format!("{head}[[vary]]\nfield = \"motors.noise\"\nuniform = [0.0, 1.0]\ngrid = [1.0]\n"),
            "\"motors.noise\"",
            "vary[0].field",
            "exactly one of uniform, log_uniform, normal, choose, grid; got uniform, grid",
        ),
        (
            "base = \"paper.toml\"\nruns = 0\n".to_owned(),
            "0",
            "runs",
            "runs must be in [1, ",
        ),
        (
            format!("{head}[[vary]]\nfield = \"channels.*.gains.c1\"\nlog_uniform = [0.0, 3.0]\n"),
            "[0.0, 3.0]",
            "vary[0].log_uniform",
            "log_uniform needs 0 < lo",
        ),
    ];
    for (text, at, field, phrase) in cases {
        assert_located_campaign_error(&text, at, field, phrase);
    }
}

#[test]
fn campaign_intervals_and_grids_that_would_be_cut_short_are_located_errors() {
    let head = "base = \"paper.toml\"\nruns = 10\n[[vary]]\nfield = \"vehicle.mass\"\n";
    let cases = [
        // serde's [f64; 2] used to read the first two items and ignore the rest.
        (
            "uniform = [0.5, 0.8, 0.9]",
            "[0.5",
            "vary[0].uniform",
            "an array of 3 items where exactly 2 are needed",
        ),
        (
            "log_uniform = [0.5]",
            "[0.5]",
            "vary[0].log_uniform",
            "an array of 1 item where exactly 2 are needed",
        ),
        (
            "uniform = [0.5, 0.8, \"x\"]",
            "\"x\"",
            "vary[0].uniform[2]",
            "invalid type: string \"x\", expected a number",
        ),
        // It used to run `from` only.
        (
            "grid = { from = 0.5, to = 0.8, count = 1 }",
            "{ from",
            "vary[0].grid",
            "would run only from = 0.5: give count ≥ 2 to span from to to, or a list of values",
        ),
    ];
    for (line, at, field, phrase) in cases {
        let text = format!("{head}{line}\n");
        assert_located_campaign_error(&text, at, field, phrase);
    }
}

#[test]
fn a_stopped_campaign_keeps_a_valid_results_file_of_what_finished() {
    let _cpu = timing_sensitive();
    let dir = tempfile::tempdir().unwrap();
    let file = small_campaign(dir.path());
    std::fs::write(
        &file,
        std::fs::read_to_string(&file)
            .unwrap()
            .replace("runs = 15", "runs = 50000"),
    )
    .unwrap();
    let out = dir.path().join("r.parquet");
    let summary = dir.path().join("s.json");
    let mut child = quadviz()
        .args(["campaign", "-q"])
        .arg(&file)
        .arg("--out")
        .arg(&out)
        .arg("--summary")
        .arg(&summary)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    // The sign: the first row group is on disk.
    crate::common::wait_until("the first results", Duration::from_secs(60), || {
        crate::common::partial_bytes(dir.path(), "r.parquet") > 5_000
    });
    crate::common::send("INT", child.id());
    assert_eq!(
        crate::common::exit_within(&mut child, Duration::from_secs(30)),
        Some(130)
    );
    let rows = read(&out);
    assert!(!rows.is_empty() && rows.len().is_multiple_of(8) && (rows.len() as u64) < 100_000 * 8);
    let json = crate::common::read_json(&summary);
    assert_eq!(json["interrupted"], true);
    assert_eq!(json["runs"].as_u64().unwrap() * 8, rows.len() as u64);
}

#[test]
fn a_campaign_recorded_to_rerun_shows_each_controllers_margin_histogram_and_scatters() {
    let dir = tempfile::tempdir().unwrap();
    let file = small_campaign(dir.path());
    let rrd = dir.path().join("campaign.rrd");
    run_ok(quadviz().args(["campaign", "-q"]).arg(&file).arg("--save").arg(&rrd));
    crate::common::assert_rrd_verifies(&rrd);
    let entities = crate::common::Recording::open(&rrd).entities();
    for controller in ["SMC", "SMC-BLF"] {
        assert!(
            entities.contains(&format!("/campaign/{controller}/margin")),
            "{entities:?}"
        );
        for column in [
            "vehicle.mass",
            "channels.yaw.disturbance.phase",
            "controllers.SMC-BLF.gains.roll.kappa",
        ] {
            assert!(
                entities.contains(&format!("/campaign/{controller}/against/{column}")),
                "{column}: {entities:?}"
            );
        }
    }
}

/// A campaign writes `vehicle.mass` into its base's document: over a preset-based base it varies
/// the preset's airframe (the rotors' limits stay the preset's, so the heavier Crazyflie's PID
/// saturates differently).
#[test]
fn a_campaign_varies_the_mass_of_a_preset_based_base() {
    let dir = tempfile::tempdir().unwrap();
    let scenarios = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    std::fs::copy(scenarios.join("crazyflie.toml"), dir.path().join("crazyflie.toml")).unwrap();
    let path = write_campaign(
        dir.path(),
        "heavier.toml",
        "base = \"crazyflie.toml\"\nruns = 1\n[[vary]]\nfield = \"vehicle.mass\"\ngrid = [0.030, 0.045]\n",
    );
    let campaign = Campaign::load(&path).unwrap();
    let report = campaign::execute(&campaign, &options(&dir.path().join("r.parquet"))).unwrap();
    assert_eq!((report.summary.runs, report.summary.rejected), (2, 0));
    let rows = read(&dir.path().join("r.parquet"));
    let pid_altitude = |mass: f64| {
        let row = rows
            .iter()
            .find(|r| r.values == [mass] && r.controller == "PID" && r.channel.name() == "altitude");
        row.and_then(|r| r.metrics.clone())
            .expect("a PID altitude row per mass")
    };
    assert_ne!(pid_altitude(0.030), pid_altitude(0.045), "the mass reached the plant");
}
