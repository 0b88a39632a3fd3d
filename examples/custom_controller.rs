//! Your own controller, flown beside the paper's: a PID on each channel, written here, with its
//! integrator as state. It flies `scenarios/paper.toml` beside the file's SMC and SMC-BLF, on its
//! own copy of the plant, and is recorded and summarised like them.
//!
//!     cargo run --release --example custom_controller -- OUT.rrd
//!
//! writes OUT.rrd with all three controllers (open it with `rerun OUT.rrd`) and prints the
//! summary table.

use std::path::PathBuf;

use quadviz::channel::{Channel, PerChannel};
use quadviz::control::{Command, ControlFault, Controller, Decision, Observation, Signal};
use quadviz::plant::Inputs;
use quadviz::scenario::Scenario;
use quadviz::session::{self, Recordings, RunOptions};
use quadviz::sim::Pacing;

/// A PID on each channel's error η1 = y − y_d, through the controller's model of the vehicle:
/// u = (ÿ_d − f − kp η1 − ki ∫η1 − kd η2) / g, so that each channel's error obeys
/// η̈1 = −kp η1 − ki ∫η1 − kd η̇1 (plus the disturbance, which the integral takes out).
struct Pid {
    /// Gains (1/s², 1/s³, 1/s): a triple pole at −ω, ω = 8 rad/s.
    kp: f64,
    ki: f64,
    kd: f64,
    /// ∫η1 dt per channel (rad·s or m·s), and the time of the last sample (s).
    integral: PerChannel<f64>,
    last_time: Option<f64>,
}

impl Pid {
    fn new() -> Self {
        let omega = 8.0;
        Self {
            kp: 3.0 * omega * omega,
            ki: omega * omega * omega,
            kd: 3.0 * omega,
            integral: PerChannel::default(),
            last_time: None,
        }
    }
}

/// What it records per channel: the integrator, so that windup shows.
const SIGNALS: [Signal; 1] = [Signal {
    name: "integral",
    symbol: "∫η1",
    units: PerChannel::new(["rad·s", "rad·s", "rad·s", "m·s"]),
}];

impl Controller for Pid {
    fn law(&self) -> &str {
        "pid"
    }

    fn signals(&self) -> &[Signal] {
        &SIGNALS
    }

    fn command(&mut self, o: &Observation) -> Result<Decision, ControlFault> {
        let dt = o.time - self.last_time.unwrap_or(o.time);
        self.last_time = Some(o.time);
        let mut inputs = Inputs::zeros();
        let mut signals = PerChannel::default();
        for channel in Channel::ALL {
            let reference = &o.references[channel];
            let eta1 = o.state.output(channel) - reference.value;
            let eta2 = o.state.rate(channel) - reference.rate;
            self.integral[channel] += eta1 * dt;
            let f = o.coefficients.drift(channel, o.state, o.omega_r);
            let g = o.coefficients.input_gain(channel, o.attitude);
            let wanted = reference.acceleration - self.kp * eta1 - self.ki * self.integral[channel] - self.kd * eta2;
            inputs.set_channel(channel, (wanted - f) / g);
            signals[channel] = [self.integral[channel], 0.0, 0.0, 0.0];
        }
        Ok(Decision {
            command: Command::Inputs(inputs),
            signals,
        })
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out: PathBuf = std::env::args_os()
        .nth(1)
        .ok_or("usage: custom_controller OUT.rrd")?
        .into();
    let paper = concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/paper.toml");
    let mut scenario = Scenario::load(paper.as_ref())?;
    scenario.add_controller("PID", || Box::new(Pid::new()))?;
    let recording = quadviz::record::stream_builder().save(&out)?;
    quadviz::record::send_layout(&recording, &scenario, false)?;
    let recordings = Recordings {
        complete: Some(recording),
        live: None,
    };
    let (report, recording) = session::run(&scenario, recordings, &RunOptions::new(Pacing::AsFastAsPossible))?;
    // Dropping the stream writes the file's footer.
    drop(recording);
    print!("{}", report.summary.table());
    Ok(())
}
