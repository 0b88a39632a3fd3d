//! The recording's values, against the simulation's own frames: a recorded `paper.toml` run is
//! read back with Rerun's query engine and every plotted series (outputs and bands, σ, V, the
//! inputs, δ, the rotor speeds, the horizontal drift and the 3D poses) is compared, at several
//! instants, with what `quadviz::sim::Simulation` computed there. A series zeroed, swapped with
//! another (σ and V), shifted by a step or reordered between controllers fails here.

use std::collections::BTreeMap;

use quadviz::channel::Channel;
use quadviz::scenario::Scenario;
use quadviz::sim::{Frame, Simulation};

use crate::common::{Recording, quadviz, run_ok, scenario};

/// Steps compared: the first, the second (the first command after the initial one), inside the
/// reaching phase, at 1 s, mid-run, late, and the last.
const STEPS: [u64; 7] = [0, 1, 137, 1000, 4321, 8888, 10_000];

/// |recorded − simulated| allowed, relative to max(1, |simulated|): the file holds the same f64.
const TOLERANCE: f64 = 1e-12;

fn close(recorded: f64, simulated: f64) -> bool {
    recorded == simulated || (recorded - simulated).abs() <= TOLERANCE * simulated.abs().max(1.0)
}

/// The frames of `scenario` at [`STEPS`], from the library.
fn simulated_frames(scenario: &Scenario) -> BTreeMap<u64, Frame> {
    let mut frames = BTreeMap::new();
    Simulation::new(scenario).run_to_end(|frame| {
        if STEPS.contains(&frame.step) {
            frames.insert(frame.step, frame.clone());
        }
    });
    assert_eq!(frames.len(), STEPS.len(), "every compared step was simulated");
    frames
}

/// What each plot entity should hold at a frame, as docs/watching.md's recording table says, built
/// from the frame's own fields (not through the recorder).
fn expected_rows(frame: &Frame) -> Vec<(String, Vec<f64>)> {
    let per_vehicle = |value: &dyn Fn(&quadviz::sim::VehicleFrame) -> f64| -> Vec<f64> {
        frame.controllers.iter().map(value).collect()
    };
    let mut rows = Vec::new();
    for channel in Channel::ALL {
        let name = format!("{channel:?}").to_lowercase();
        let y_d = frame.references[channel].value;
        let c = &frame.corridors[channel];
        let mut output = vec![y_d, y_d + c.barrier.above, y_d - c.barrier.below, c.upper, c.lower];
        output.extend(per_vehicle(&|v| v.state.output(channel)));
        rows.push((format!("/plots/{name}/output"), output));
        // The sliding laws declare σ and V, in that order.
        rows.push((format!("/plots/{name}/sigma"), per_vehicle(&|v| v.signals[channel][0])));
        rows.push((
            format!("/plots/{name}/lyapunov"),
            per_vehicle(&|v| v.signals[channel][1]),
        ));
        rows.push((
            format!("/plots/{name}/input"),
            per_vehicle(&|v| v.command.channel(channel)),
        ));
        rows.push((format!("/plots/{name}/disturbance"), vec![frame.disturbance[channel]]));
    }
    rows.push((
        "/plots/rotors".into(),
        frame.controllers.iter().flat_map(|v| v.rotor_speeds).collect(),
    ));
    rows.push((
        "/plots/horizontal".into(),
        frame
            .controllers
            .iter()
            .flat_map(|v| {
                let [x, y, _, _] = v.state.horizontal();
                [x, y]
            })
            .collect(),
    ));
    rows
}

#[test]
fn every_recorded_series_equals_the_simulation_at_several_instants() {
    let dir = tempfile::tempdir().unwrap();
    let rrd = dir.path().join("paper.rrd");
    run_ok(quadviz().arg(scenario("paper.toml")).arg("--save").arg(&rrd).arg("-q"));
    let recording = Recording::open(&rrd);
    let paper = Scenario::load(&scenario("paper.toml")).unwrap();
    let frames = simulated_frames(&paper);

    let mut compared = 0;
    // Per entity, whether some compared value is nonzero: a zeroed series must not pass by
    // comparing zeros with zeros.
    let mut nonzero: BTreeMap<String, bool> = BTreeMap::new();
    let mut tables: BTreeMap<String, Vec<(i64, Vec<f64>)>> = BTreeMap::new();
    for (step, frame) in &frames {
        for (entity, expected) in expected_rows(frame) {
            let rows = tables
                .entry(entity.clone())
                .or_insert_with(|| recording.scalars(&entity));
            assert_eq!(rows.len(), 10_001, "{entity}: one row per step");
            let (time, recorded) = &rows[*step as usize];
            assert_eq!(
                *time,
                *step as i64 * 1_000_000,
                "{entity}: row {step} is at step {step}"
            );
            assert_eq!(recorded.len(), expected.len(), "{entity} at step {step}: width");
            for (i, (r, e)) in recorded.iter().zip(&expected).enumerate() {
                assert!(
                    close(*r, *e),
                    "{entity}[{i}] at step {step}: recorded {r}, simulated {e}\n  recorded {recorded:?}\n  simulated {expected:?}"
                );
                compared += 1;
            }
            *nonzero.entry(entity).or_default() |= expected.iter().any(|v| *v != 0.0);
        }
        // The 3D poses: the body at (lane 0, 0, z) with z the altitude, as f32.
        for (v, name) in frame.controllers.iter().zip(["SMC", "SMC-BLF"]) {
            let poses = recording.translations(&format!("/world/{name}/body"));
            let (time, translation) = &poses[*step as usize];
            assert_eq!(*time, *step as i64 * 1_000_000);
            let z = v.state.output(Channel::Altitude) as f32;
            assert_eq!(translation, &vec![0.0, 0.0, z], "{name}'s body at step {step}");
        }
    }
    assert_eq!(compared, STEPS.len() * (4 * (7 + 2 + 2 + 2 + 1) + 8 + 4));
    let zero: Vec<_> = nonzero.iter().filter(|(_, any)| !**any).map(|(e, _)| e).collect();
    assert!(zero.is_empty(), "these entities compared only zeros: {zero:?}");
    // σ and V differ at the compared instants, so that swapping them cannot pass.
    let f = &frames[&137];
    for channel in Channel::ALL {
        for v in &f.controllers {
            let [sigma, lyapunov, ..] = v.signals[channel];
            assert_ne!(sigma, lyapunov, "{channel:?} at step 137");
        }
    }
}

#[test]
fn thinned_files_log_every_nth_step_at_the_scenarios_own_rates() {
    // `[record] scalar_rate = 100` and `pose_rate = 25` at dt = 1 ms: every 10th and 40th step.
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(scenario("paper.toml"))
        .unwrap()
        .replace("duration = 10.0", "duration = 2.0")
        + "\n[record]\nscalar_rate = 100.0\npose_rate = 25.0\n";
    let path = dir.path().join("thin.toml");
    std::fs::write(&path, &text).unwrap();
    let rrd = dir.path().join("thin.rrd");
    run_ok(quadviz().arg(&path).arg("--save").arg(&rrd).arg("-q"));
    let recording = Recording::open(&rrd);
    let times = |rows: Vec<(i64, Vec<f64>)>| rows.into_iter().map(|(t, _)| t).collect::<Vec<_>>();
    let every = |n: i64, last: i64| (0..=last / n).map(|k| k * n * 1_000_000).collect::<Vec<_>>();
    for entity in ["/plots/roll/sigma", "/plots/altitude/output", "/plots/rotors"] {
        assert_eq!(times(recording.scalars(entity)), every(10, 2000), "{entity}");
    }
    let poses: Vec<i64> = recording
        .translations("/world/SMC/body")
        .into_iter()
        .map(|(t, _)| t)
        .collect();
    assert_eq!(poses, every(40, 2000), "the poses at 25 Hz");
    // The thinned rows are the simulation's rows at those steps, not averages.
    let scenario = Scenario::parse(&text, &path).unwrap();
    let mut sigma_at_1s = None;
    Simulation::new(&scenario).run_to_end(|frame| {
        if frame.step == 1000 {
            sigma_at_1s = Some(frame.controllers[1].signals[Channel::Roll][0]);
        }
    });
    assert_eq!(recording.scalars("/plots/roll/sigma")[100].1[1], sigma_at_1s.unwrap());
}
