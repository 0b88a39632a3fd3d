//! Controllers from outside the crate: the example's PID flown beside the paper's laws, and what
//! a library user's controller gets of the recording and the summary.

use std::path::{Path, PathBuf};
use std::process::Command;

use quadviz::channel::{Channel, PerChannel};
use quadviz::control::{self, ControlFault, Controller, Decision, Observation};
use quadviz::scenario::Scenario;
use quadviz::session::{self, Recordings, RunOptions};
use quadviz::sim::Pacing;
use quadviz::simulate;

use crate::common::{Recording, assert_rrd_verifies, run_ok, scenario};

fn paper() -> Scenario {
    Scenario::load(&scenario("paper.toml")).unwrap()
}

/// `scenario` recorded to `rrd` through the library, as a user of it would.
fn record(scenario: &Scenario, rrd: &Path) -> quadviz::summary::Summary {
    let recording = quadviz::record::stream_builder().save(rrd).unwrap();
    quadviz::record::send_layout(&recording, scenario, false).unwrap();
    let recordings = Recordings {
        complete: Some(recording),
        live: None,
    };
    let (report, recording) = session::run(scenario, recordings, &RunOptions::new(Pacing::AsFastAsPossible)).unwrap();
    drop(recording);
    report.summary
}

/// The paper's SMC-BLF, brought in as if it were a user's own controller.
fn blf_as_custom(scenario: &Scenario) -> impl Fn() -> Box<dyn Controller> + Send + Sync + 'static {
    let blf = scenario.controllers[1].design.sliding().unwrap().clone();
    move || Box::new(blf.clone())
}

#[test]
fn the_example_flies_a_pid_beside_smc_and_smc_blf_and_its_recording_verifies() {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR"));
    run_ok(Command::new(cargo).current_dir(manifest).args([
        "build",
        "--release",
        "--quiet",
        "--example",
        "custom_controller",
    ]));
    let example: PathBuf = Path::new(env!("CARGO_BIN_EXE_quadviz")).with_file_name("examples/custom_controller");
    let dir = tempfile::tempdir().unwrap();
    let rrd = dir.path().join("three.rrd");
    let output = run_ok(Command::new(&example).arg(&rrd));
    let table = String::from_utf8_lossy(&output.stdout);
    for name in ["SMC ", "SMC-BLF ", "PID "] {
        let rows = table.lines().filter(|l| l.starts_with(name)).count();
        assert_eq!(rows, 4, "{name}: a row per channel in\n{table}");
    }
    assert_rrd_verifies(&rrd);
    let recording = Recording::open(&rrd);
    for channel in ["roll", "pitch", "yaw", "altitude"] {
        let width = |entity: &str| recording.scalars(&format!("/plots/{channel}/{entity}"))[0].1.len();
        assert_eq!(width("output"), 5 + 3, "{channel}: the bands and three controllers");
        assert_eq!(width("input"), 3);
        assert_eq!(
            width("sigma"),
            2,
            "{channel}: σ of the two sliding laws, none of the PID"
        );
        assert_eq!(width("integral"), 1, "{channel}: the PID's own signal");
        assert_eq!(recording.scalars(&format!("/plots/{channel}/integral")).len(), 10_001);
    }
}

#[test]
fn a_controller_brought_from_outside_gets_the_numbers_of_the_same_law_from_the_file() {
    let mut scenario = paper();
    let make = blf_as_custom(&scenario);
    scenario.add_controller("mine", make).unwrap();
    let summary = simulate(&scenario);
    let (file, mine) = (&summary.controllers[1], &summary.controllers[2]);
    assert_eq!((mine.name.as_str(), mine.law.as_str()), ("mine", "smc-blf"));
    assert_eq!(mine.channels, file.channels, "every figure, bit for bit");
    assert!(mine.channels.values().all(|m| m.reaching_bound.is_some()));
}

#[test]
fn a_controller_without_sigma_gets_no_sigma_plot_and_no_reaching_figures() {
    struct Hover;
    impl Controller for Hover {
        fn law(&self) -> &str {
            "hover"
        }
        fn command(&mut self, o: &Observation) -> Result<Decision, ControlFault> {
            let mut inputs = quadviz::plant::Inputs::zeros();
            inputs.set_channel(Channel::Altitude, o.model.hover_thrust());
            Ok(Decision {
                command: control::Command::Inputs(inputs),
                signals: PerChannel::default(),
            })
        }
    }
    let mut scenario = paper();
    scenario.controllers.clear();
    scenario.add_controller("hover", || Box::new(Hover)).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let rrd = dir.path().join("hover.rrd");
    let summary = record(&scenario, &rrd);
    let recording = Recording::open(&rrd);
    let entities = recording.entities();
    assert!(entities.contains(&"/plots/roll/output".to_owned()), "{entities:?}");
    assert!(
        !entities
            .iter()
            .any(|e| e.ends_with("/sigma") || e.ends_with("/lyapunov")),
        "no σ or V plot for a controller that records neither: {entities:?}"
    );
    assert!(
        !entities.iter().any(|e| e.ends_with("/command")),
        "no level command at the wrench level: {entities:?}"
    );
    for m in summary.controllers[0].channels.values() {
        assert_eq!((m.reaching_time, m.reaching_bound), (None, None), "{}", m.channel);
    }
    assert!(summary.table().contains("hover "), "{}", summary.table());
}

#[test]
fn a_controller_that_refuses_stops_with_its_own_words_and_the_others_fly_on() {
    struct Quits(Box<dyn Controller>);
    impl Controller for Quits {
        fn law(&self) -> &str {
            "quits"
        }
        fn command(&mut self, o: &Observation) -> Result<Decision, ControlFault> {
            if o.time >= 1.0 {
                return Err(ControlFault::Other("no estimate of the wind".into()));
            }
            self.0.command(o)
        }
    }
    let mut scenario = paper();
    let make = blf_as_custom(&scenario);
    scenario
        .add_controller("quits", move || Box::new(Quits(make())))
        .unwrap();
    let summary = simulate(&scenario);
    let fault = summary.controllers[2].fault.as_ref().expect("it stopped");
    assert_eq!(fault.time, 1.0);
    assert_eq!(fault.cause, "the controller stopped: no estimate of the wind");
    assert!(
        summary.controllers[..2]
            .iter()
            .all(|c| c.fault.is_none() && c.end_time == 10.0)
    );
}

#[test]
fn a_controller_s_name_follows_the_file_s_rules() {
    let mut scenario = paper();
    let make = blf_as_custom(&scenario);
    let taken = scenario.add_controller("smc", make).unwrap_err();
    assert!(taken.contains("differ only in case"), "{taken}");
    let make = blf_as_custom(&scenario);
    let dotted = scenario.add_controller("my.pid", make).unwrap_err();
    assert!(dotted.contains("contains '.'"), "{dotted}");
    assert_eq!(scenario.controllers.len(), 2, "nothing was added");
}

#[test]
fn a_campaign_refuses_a_controller_added_in_code_which_its_runs_could_not_fly() {
    let dir = tempfile::tempdir().unwrap();
    let file = crate::common::write_campaign(
        dir.path(),
        "c.toml",
        &format!(
            "base = {:?}\nruns = 2\nseed = 1\n[[vary]]\nfield = \"vehicle.mass\"\nuniform = [1.0, 1.2]\n",
            scenario("paper.toml")
        ),
    );
    let mut campaign = quadviz::campaign::Campaign::load(&file).unwrap();
    let make = blf_as_custom(&campaign.base);
    campaign.base.add_controller("mine", make).unwrap();
    let out = dir.path().join("c.parquet");
    let options = quadviz::campaign::CampaignOptions {
        out: Some(quadviz::output::Output::resolve(&out, "the results").unwrap()),
        collect: false,
        shard: quadviz::campaign::Shard::WHOLE,
        threads: Some(1),
        keep_worst: 0,
        stop: Default::default(),
        progress: false,
        save: None,
    };
    let refused = quadviz::campaign::execute(&campaign, &options).unwrap_err().to_string();
    assert!(refused.contains("\"mine\" was added in code"), "{refused}");
    assert!(!out.exists(), "no results file");
}

#[test]
fn an_attitude_command_is_recorded_at_its_level_and_the_input_plot_shows_the_wrench_flown() {
    /// The references' angles, with the hover thrust.
    struct Angles;
    impl Controller for Angles {
        fn law(&self) -> &str {
            "angles"
        }
        fn command(&mut self, o: &Observation) -> Result<Decision, ControlFault> {
            Ok(Decision {
                command: control::Command::ThrustAttitude {
                    thrust: o.model.hover_thrust(),
                    attitude: Channel::ATTITUDE.map(|c| o.references[c].value),
                },
                signals: PerChannel::default(),
            })
        }
    }
    let mut scenario = paper();
    scenario.add_controller("angles", || Box::new(Angles)).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let rrd = dir.path().join("angles.rrd");
    let summary = record(&scenario, &rrd);
    assert!(
        summary.controllers[2].fault.is_none(),
        "{:?}",
        summary.controllers[2].fault
    );
    let mut frames = Vec::new();
    quadviz::sim::Simulation::new(&scenario).run_to_end(|f| {
        if f.step == 1234 {
            frames.push(f.clone());
        }
    });
    let frame = &frames[0];
    let recording = Recording::open(&rrd);
    let at = |entity: &str| {
        let rows = recording.scalars(entity);
        let time = (frame.time * 1e9).round() as i64;
        rows.into_iter()
            .find(|(t, _)| *t == time)
            .map(|(_, row)| row)
            .unwrap_or_else(|| panic!("{entity} at {time}"))
    };
    for (k, channel) in ["roll", "pitch", "yaw"].into_iter().enumerate() {
        let row = at(&format!("/plots/{channel}/command"));
        assert_eq!(row.len(), 3, "{channel}: a series per controller");
        assert!(
            row[0].is_nan() && row[1].is_nan(),
            "{channel}: the file's laws fly the wrench"
        );
        let control::Command::ThrustAttitude { attitude, .. } = frame.controllers[2].level_command else {
            panic!("{:?}", frame.controllers[2].level_command)
        };
        assert_eq!(row[2], attitude[k], "{channel}: φ_d, θ_d, ψ_d as commanded");
        let input = at(&format!("/plots/{channel}/input"));
        let ch = Channel::ALL[k];
        assert_eq!(
            input[2],
            frame.controllers[2].command.channel(ch),
            "{channel}: the wrench flown"
        );
    }
    assert!(!recording.entities().contains(&"/plots/altitude/command".to_owned()));
    assert_rrd_verifies(&rrd);
}
