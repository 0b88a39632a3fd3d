//! Campaign figures pinned: `campaigns/reference.toml` (every distribution: grid, uniform,
//! normal, choose) run through the binary, its rows and its summary compared exactly with
//! `tests/golden/campaign-reference.*.json`; each varied field shown to reach its run's scenario;
//! another seed giving other rows. Re-bless like the scenario goldens:
//! `QUADVIZ_BLESS=1 cargo test --release --test it -- campaign_golden`, and review the diff.

use std::path::{Path, PathBuf};

use quadviz::campaign::{self, Campaign, Row};
use quadviz::channel::Channel;
use quadviz::scenario::Scenario;
use quadviz::simulate;
use serde_json::{Value, json};

use crate::common::{quadviz, read_json, run_ok, timing_sensitive};

fn reference_campaign() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("campaigns/reference.toml")
}

/// A row as JSON: every column by name (serde_json prints each f64 so that it reads back the
/// same, so an exact text compare is an exact compare of the numbers).
fn row_json(columns: &[String], row: &Row) -> Value {
    let values: serde_json::Map<String, Value> = columns
        .iter()
        .zip(&row.values)
        .map(|(c, v)| (c.clone(), json!(v)))
        .collect();
    let metrics = row.metrics.as_ref().map(|m| {
        json!({
            "max_abs_output": m.max_abs_output,
            "constraint_held": m.constraint_held,
            "margin": m.margin,
            "time_outside_constraint": m.time_outside_constraint,
            "max_abs_error": m.max_abs_error,
            "reaching_time": m.reaching_time,
            "reaching_bound": m.reaching_bound,
            "settling_time": m.settling_time,
            "rms_error": m.rms_error,
            "chattering": m.chattering,
            "steady_chattering": m.steady_chattering,
            "fault": m.fault,
            "fault_time": m.fault_time,
            "filter_changed": m.filter_changed,
            "filter_infeasible": m.filter_infeasible,
            "filter_mean_change": m.filter_mean_change,
            "position_rms_error": m.position_rms_error,
            "position_max_error": m.position_max_error,
            "box_margin": m.box_margin,
        })
    });
    json!({
        "run": row.run,
        "seed": row.seed,
        "values": values,
        "controller": row.controller,
        "law": row.law.name(),
        "channel": row.channel.name(),
        "rejected": row.rejected,
        "metrics": metrics,
    })
}

fn rows_text(path: &Path) -> String {
    let (columns, rows) = campaign::read_results(path).unwrap();
    let rows: Vec<Value> = rows.iter().map(|r| row_json(&columns, r)).collect();
    serde_json::to_string_pretty(&json!({ "columns": columns, "rows": rows })).unwrap() + "\n"
}

#[test]
fn the_reference_campaigns_rows_and_summary_match_their_golden_files_exactly() {
    let _cpu = timing_sensitive();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("reference.parquet");
    let summary = dir.path().join("reference.json");
    run_ok(
        quadviz()
            .args(["campaign", "-q"])
            .arg(reference_campaign())
            .arg("--out")
            .arg(&out)
            .arg("--summary")
            .arg(&summary),
    );
    let summary = serde_json::to_string_pretty(&read_json(&summary)).unwrap() + "\n";
    let failures: Vec<String> = [
        ("campaign-reference.rows.json", rows_text(&out)),
        ("campaign-reference.summary.json", summary),
    ]
    .into_iter()
    .filter_map(|(name, actual)| {
        crate::golden::compare(
            &Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden"),
            name,
            &actual,
        )
        .err()
    })
    .collect();
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn every_distribution_of_the_reference_campaign_is_sampled() {
    let campaign = Campaign::load(&reference_campaign()).unwrap();
    let kinds: Vec<&str> = campaign
        .variations
        .iter()
        .map(|v| match v.distribution {
            campaign::Distribution::Uniform { .. } => "uniform",
            campaign::Distribution::LogUniform { .. } => "log_uniform",
            campaign::Distribution::Normal { .. } => "normal",
            campaign::Distribution::Choose(_) => "choose",
            campaign::Distribution::Grid(_) => "grid",
        })
        .collect();
    for kind in ["grid", "uniform", "normal", "choose"] {
        assert!(kinds.contains(&kind), "reference.toml samples {kind}: {kinds:?}");
    }
    let columns = campaign.columns();
    let column = |name: &str| columns.iter().position(|c| c == name).unwrap();
    let values: Vec<Vec<f64>> = (0..campaign.total_runs())
        .map(|k| campaign.run_spec(k).values)
        .collect();
    // normal = { mean = 4.0, std = 0.5, lo = 3.0, hi = 5.0 }: inside, and not one value.
    let kappa: Vec<f64> = values
        .iter()
        .map(|v| v[column("controllers.SMC-BLF.gains.altitude.kappa")])
        .collect();
    assert!(kappa.iter().all(|k| (3.0..=5.0).contains(k)), "{kappa:?}");
    assert!(kappa.iter().any(|k| *k != kappa[0]), "{kappa:?}");
    // choose = [0.5, 1.0, 2.0]: only those, each of them.
    let omega: Vec<f64> = values
        .iter()
        .map(|v| v[column("channels.altitude.disturbance.omega")])
        .collect();
    for option in [0.5, 1.0, 2.0] {
        assert!(omega.contains(&option), "{option} is chosen: {omega:?}");
    }
    assert!(omega.iter().all(|w| [0.5, 1.0, 2.0].contains(w)), "{omega:?}");
}

#[test]
fn each_varied_field_takes_its_value_in_its_runs_scenario_and_the_run_is_that_scenario() {
    let campaign = Campaign::load(&reference_campaign()).unwrap();
    let columns = campaign.columns();
    let column = |name: &str| columns.iter().position(|c| c == name).unwrap();
    for index in [0, 7, 33] {
        let spec = campaign.run_spec(index);
        let text = campaign.scenario_text(&spec);
        let scenario = Scenario::parse(&text, Path::new("run.toml")).unwrap_or_else(|e| panic!("{e}"));
        let v = |name: &str| spec.values[column(name)];
        assert_eq!(scenario.seed, spec.seed, "run {index}: its noise seed");
        assert_eq!(scenario.vehicle.mass, v("vehicle.mass"), "run {index}");
        for channel in Channel::ALL {
            let name = format!("channels.{}.disturbance.phase", channel.name());
            assert_eq!(
                scenario.channels[channel].disturbance.phase,
                v(&name),
                "run {index}: {name}"
            );
        }
        let blf = scenario.controllers.iter().find(|c| c.name == "SMC-BLF").unwrap();
        assert_eq!(
            sliding(blf).gains[Channel::Altitude].kappa,
            v("controllers.SMC-BLF.gains.altitude.kappa"),
            "run {index}"
        );
        let smc = scenario.controllers.iter().find(|c| c.name == "SMC").unwrap();
        assert_eq!(
            sliding(smc).gains[Channel::Altitude].kappa,
            sliding(&campaign.base.controllers[0]).gains[Channel::Altitude].kappa,
            "run {index}: SMC's gain is not varied"
        );
        assert_eq!(
            scenario.channels[Channel::Altitude].disturbance.omega,
            v("channels.altitude.disturbance.omega"),
            "run {index}"
        );
        // The run's figures are that scenario's, run alone.
        let result = campaign.simulate(index);
        let summary = simulate(&scenario);
        assert_eq!(result.outcome.as_ref().ok(), Some(&summary), "run {index}");
    }
}

#[test]
fn another_seed_gives_other_rows_and_the_same_seed_the_same() {
    let text = std::fs::read_to_string(reference_campaign()).unwrap();
    let with_seed = |seed: u64| {
        let text = text.replacen("seed = 0 ", &format!("seed = {seed} "), 1);
        assert!(text.contains(&format!("seed = {seed} ")), "the seed line is rewritten");
        Campaign::parse(&text, &reference_campaign()).unwrap()
    };
    let [zero, one] = [with_seed(0), with_seed(1)];
    let reference = Campaign::load(&reference_campaign()).unwrap();
    for index in 0..zero.total_runs() {
        assert_eq!(zero.run_spec(index), reference.run_spec(index), "seed 0 is the file's");
        let (a, b) = (zero.run_spec(index), one.run_spec(index));
        assert_ne!(a.seed, b.seed, "run {index}: the noise seed");
        // The grid (vehicle.mass, column 0) is the same cell; every random value differs.
        assert_eq!(a.values[0], b.values[0], "run {index}: its grid cell");
        let differ = a.values.iter().zip(&b.values).skip(1).filter(|(x, y)| x != y).count();
        assert!(differ >= 5, "run {index}: {a:?} against {b:?}");
    }
    let margin = |c: &Campaign| match c.simulate(3).outcome {
        Ok(s) => s.controllers[0].channels[Channel::Roll].margin,
        Err(e) => panic!("{e}"),
    };
    assert_ne!(margin(&zero), margin(&one), "other values, other figures");
}

/// The paper's controller a campaign's scenario file gives.
fn sliding(spec: &quadviz::scenario::ControllerSpec) -> &quadviz::control::SlidingController {
    spec.design
        .sliding()
        .expect("a scenario file's controllers are sliding laws")
}
