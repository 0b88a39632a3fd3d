//! `[position]` in a recording and a campaign: the figure-eight lesson recorded and read back
//! (the trajectory in 3D, x, y, z against their references, each vehicle's own roll and pitch
//! references, the vehicles and their reference ghosts where they fly), and a campaign varying
//! the new fields by their paths, array items included.

use std::path::Path;

use quadviz::campaign::{self, Campaign};
use quadviz::channel::Channel;
use quadviz::scenario::Scenario;
use quadviz::sim::{Frame, Simulation};
use quadviz::trajectory::Trajectory;

use crate::common::{Recording, quadviz, run_ok, scenario, write_campaign};

/// The figure eight, cut to 2 s.
fn short_figure_eight(dir: &Path) -> std::path::PathBuf {
    let text = std::fs::read_to_string(scenario("figure-eight.toml"))
        .unwrap()
        .replace("duration = 12.0", "duration = 2.0");
    let path = dir.join("figure-eight.toml");
    std::fs::write(&path, text).unwrap();
    path
}

const STEPS: [u64; 4] = [0, 1, 777, 2000];

#[test]
fn a_recorded_trajectory_shows_the_path_the_vehicles_and_their_references_as_simulated() {
    let dir = tempfile::tempdir().unwrap();
    let path = short_figure_eight(dir.path());
    let rrd = dir.path().join("figure-eight.rrd");
    run_ok(quadviz().arg(&path).arg("--save").arg(&rrd).arg("-q"));
    let recording = Recording::open(&rrd);
    let entities = recording.entities();
    for entity in [
        "/world/trajectory",
        "/plots/position/x",
        "/plots/position/y",
        "/plots/position/z",
        "/plots/roll/output/reference",
        "/plots/pitch/output/reference",
    ] {
        assert!(entities.iter().any(|e| e == entity), "{entity} in {entities:?}");
    }
    let scenario = Scenario::load(&path).unwrap();
    let mut frames: Vec<Frame> = Vec::new();
    Simulation::new(&scenario).run_to_end(|frame| {
        if STEPS.contains(&frame.step) {
            frames.push(frame.clone());
        }
    });
    let axes = ["x", "y", "z"].map(|a| recording.scalars(&format!("/plots/position/{a}")));
    let tilt =
        [Channel::Roll, Channel::Pitch].map(|c| recording.scalars(&format!("/plots/{}/output/reference", c.name())));
    let roll_output = recording.scalars("/plots/roll/output");
    let names = ["SMC-BLF", "PID"];
    let bodies = names.map(|n| recording.translations(&format!("/world/{n}/body")));
    let ghosts = names.map(|n| recording.translations(&format!("/world/{n}/reference")));
    let mut moved = false;
    for frame in &frames {
        let k = frame.step as usize;
        let trajectory = frame.trajectory.expect("a [position] frame has the trajectory");
        for (axis, rows) in axes.iter().enumerate() {
            let mut expected = vec![trajectory[axis].value];
            expected.extend(frame.controllers.iter().map(|v| {
                let [x, y, _, _] = v.state.horizontal();
                [x, y, v.state.output(Channel::Altitude)][axis]
            }));
            assert_eq!(rows[k].1, expected, "position axis {axis} at step {k}");
        }
        for (rows, channel) in tilt.iter().zip([Channel::Roll, Channel::Pitch]) {
            let expected: Vec<f64> = (0..2).map(|i| frame.reference(i, channel).value).collect();
            assert_eq!(rows[k].1, expected, "{channel:?}'s references at step {k}");
        }
        // The shared y_d and its band have no meaning on roll: each vehicle has its own.
        assert!(
            roll_output[k].1[..3].iter().all(|v| v.is_nan()),
            "{:?}",
            roll_output[k].1
        );
        for (i, v) in frame.controllers.iter().enumerate() {
            let [x, y, _, _] = v.state.horizontal();
            let at = [x, y, v.state.output(Channel::Altitude)].map(|p| p as f32);
            assert_eq!(
                bodies[i][k].1,
                at.to_vec(),
                "{}'s body flies where it is, at step {k}",
                names[i]
            );
            let ghost = trajectory.map(|p| p.value as f32);
            assert_eq!(
                ghosts[i][k].1,
                ghost.to_vec(),
                "{}'s ghost is on the trajectory",
                names[i]
            );
            moved |= x.abs() > 0.5;
        }
    }
    assert!(moved, "the vehicles flew away from the origin");
}

#[test]
fn a_campaign_varies_the_trajectory_and_the_outer_loop_by_their_paths() {
    let dir = tempfile::tempdir().unwrap();
    short_figure_eight(dir.path());
    let path = write_campaign(
        dir.path(),
        "position.toml",
        r#"
base = "figure-eight.toml"
runs = 4
[[vary]]
field = "position.reference.period"
uniform = [8.0, 12.0]
[[vary]]
field = "position.reference.center.2"
uniform = [0.9, 1.1]
[[vary]]
field = "position.gains.kp"
choose = [3.0, 5.0]
[[vary]]
field = "position.box.upper.0"
uniform = [1.2, 1.5]
"#,
    );
    let campaign = Campaign::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let columns = campaign.columns();
    let column = |name: &str| columns.iter().position(|c| c == name).unwrap();
    for index in 0..4 {
        let spec = campaign.run_spec(index);
        let scenario = Scenario::parse(&campaign.scenario_text(&spec), Path::new("run.toml")).unwrap();
        let position = scenario.position.as_ref().unwrap();
        let v = |name: &str| spec.values[column(name)];
        let Trajectory::Lemniscate { center, period, .. } = position.trajectory else {
            panic!("a lemniscate: {:?}", position.trajectory)
        };
        assert_eq!(period, v("position.reference.period"), "run {index}");
        assert_eq!(center, [0.0, 0.0, v("position.reference.center.2")], "run {index}");
        assert_eq!(position.outer_loop.kp, v("position.gains.kp"), "run {index}");
        assert_eq!(
            position.bounds.unwrap().upper[0],
            v("position.box.upper.0"),
            "run {index}"
        );
    }
    let out = dir.path().join("position.parquet");
    run_ok(quadviz().args(["campaign", "-q"]).arg(&path).arg("--out").arg(&out));
    let (_, rows) = campaign::read_results(&out).unwrap();
    assert_eq!(rows.len(), 4 * 2 * 4);
    for row in &rows {
        let m = row.metrics.as_ref().expect("no run is rejected");
        let rms = m
            .position_rms_error
            .expect("a [position] run reports its position error");
        // The start's speed is the 8 s lap's: a slower lap starts with an error to take up.
        assert!(rms > 0.0 && rms < 0.3, "{rms}");
        assert!(m.position_max_error.unwrap() >= rms && m.box_margin.is_some());
    }
    // An index past an array's end, or into a number, is the campaign's located error.
    for (field, needle) in [
        ("position.reference.center.3", "past the end of an array of 3 items"),
        ("position.reference.center.1.0", "a number, not an array"),
        ("position.reference.center.x", "not a number field"),
    ] {
        let text =
            format!("base = \"figure-eight.toml\"\nruns = 1\n[[vary]]\nfield = \"{field}\"\nuniform = [0.0, 1.0]\n");
        let path = write_campaign(dir.path(), "bad.toml", &text);
        let error = Campaign::load(&path).expect_err(field).to_string();
        assert!(error.contains(needle), "{field}: {error}");
    }
}
