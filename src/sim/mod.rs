//! Lockstep simulation: every controller closes its own loop on its own copy of the plant, from
//! the same initial state, under the same disturbance, one step at a time.

mod pacing;
mod thread;

pub use pacing::{Pacer, Pacing, PacingStats, Release};
pub use thread::{Block, FrameStream, RunOutcome, spawn};

use std::fmt;

use crate::channel::{Attitude, Channel};
use crate::control::{BarrierFault, Command, Controller};
use crate::disturbance::DisturbanceSource;
use crate::integrate::rk4_step;
use crate::metrics::Metrics;
use crate::model::{self, Coefficients, Inputs, State, Vehicle};
use crate::reference::{Reference, ReferenceSample};
use crate::scenario::Scenario;

/// States beyond this magnitude (rad, m, per s) count as divergence.
pub const DIVERGENCE_LIMIT: f64 = 1e6;

/// Tilt beyond which a vehicle counts as flipped: cos φ cos θ below cos 89°. There the thrust
/// no longer acts on altitude and the altitude law, which divides by cos φ cos θ, is singular.
pub const FLIP_TILT_COS: f64 = 0.017_452_406_437_283_5;

/// Why a controller's run stopped before the end.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Fault {
    /// The error reached the barrier, where the SMC-BLF law is undefined.
    Barrier(BarrierFault),
    /// A NaN or infinity appeared in the input or the state.
    NonFinite,
    /// The state grew beyond [`DIVERGENCE_LIMIT`].
    Diverged,
    /// The vehicle tilted past 89° (see [`FLIP_TILT_COS`]).
    Flipped { tilt_cos: f64 },
}

impl fmt::Display for Fault {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Fault::Barrier(b) => write!(
                f,
                "{}: |η1| = {:.6} {} reached the barrier h_b = {} {}",
                b.channel.name(),
                b.outside.eta1.abs(),
                b.channel.unit(),
                // Six decimals, so that 0.5 − 0.4 reads as 0.1.
                (b.outside.barrier * 1e6).round() / 1e6,
                b.channel.unit()
            ),
            Fault::NonFinite => write!(f, "non-finite value (NaN or ∞) in the input or state"),
            Fault::Diverged => write!(f, "the state diverged beyond {DIVERGENCE_LIMIT:e}"),
            Fault::Flipped { tilt_cos } => write!(
                f,
                "flipped: cos φ cos θ = {tilt_cos:.4}, past 89° of tilt the thrust cannot hold altitude (a gain too large?)"
            ),
        }
    }
}

/// One controller's vehicle at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VehicleFrame {
    /// Plant state at the frame's time.
    pub state: State,
    /// What the controller commands from this state (held over the next step).
    pub command: Command,
    /// Rotor speeds Ω1..Ω4 realising the command, rad/s.
    pub rotor_speeds: [f64; 4],
    /// Rotors clamped at Ω² = 0 for this command.
    pub clamped: u32,
    /// False once the controller has stopped on a fault: the frame is stale and not recorded.
    pub active: bool,
}

/// Everything that happened at one instant of a run: what the recorder and metrics see.
#[derive(Debug, PartialEq)]
pub struct Frame {
    /// Step index k; time = k · dt.
    pub step: u64,
    /// s.
    pub time: f64,
    /// Per channel.
    pub references: [ReferenceSample; 4],
    /// δ per channel at this instant.
    pub disturbance: [f64; 4],
    /// One per controller, in scenario order.
    pub vehicles: Vec<VehicleFrame>,
    /// A controller that stopped at this instant, with the cause.
    pub faults: Vec<(usize, Fault)>,
    /// How the wall clock kept up with this step, in a real-time run.
    pub release: Option<Release>,
}

impl Clone for Frame {
    fn clone(&self) -> Self {
        let mut frame = Frame {
            step: 0,
            time: 0.0,
            references: self.references,
            disturbance: self.disturbance,
            vehicles: Vec::new(),
            faults: Vec::new(),
            release: None,
        };
        frame.clone_from(self);
        frame
    }

    /// Reuses `self`'s allocations: the simulation thread refills recycled frames this way, so
    /// that a paced run allocates nothing per step (an allocation that has to fault in fresh pages
    /// can stall a thread for milliseconds).
    fn clone_from(&mut self, source: &Self) {
        self.step = source.step;
        self.time = source.time;
        self.references = source.references;
        self.disturbance = source.disturbance;
        self.vehicles.clone_from(&source.vehicles);
        self.faults.clone_from(&source.faults);
        self.release = source.release;
    }
}

struct Run {
    controller: Controller,
    /// The input held over the current step (the command, or what clamped rotors realise).
    applied: Inputs,
    /// Ωr of the rotor speeds held over the current step.
    omega_r: f64,
    /// Trigonometry of the attitude at the current state, shared by the controller and the
    /// plant's first RK4 stage.
    attitude: Attitude,
    stopped: bool,
}

/// A whole scenario's runs, advanced together.
pub struct Simulation {
    vehicle: Vehicle,
    coefficients: Coefficients,
    dt: f64,
    steps: u64,
    references: [Reference; 4],
    disturbance: DisturbanceSource,
    runs: Vec<Run>,
    frame: Frame,
    metrics: Metrics,
}

impl Simulation {
    /// Set up every controller's plant at the scenario's initial state and compute frame 0.
    pub fn new(scenario: &Scenario) -> Self {
        let mut x0 = State::zeros();
        for channel in Channel::ALL {
            let (y, rate) = scenario.channels[channel as usize].initial;
            x0[channel.state_index()] = y;
            x0[channel.state_index() + 1] = rate;
        }
        x0[model::X] = scenario.start.x;
        x0[model::X_DOT] = scenario.start.vx;
        x0[model::Y] = scenario.start.y;
        x0[model::Y_DOT] = scenario.start.vy;
        let runs: Vec<Run> = scenario
            .controllers
            .iter()
            .map(|spec| Run {
                controller: spec.controller.clone(),
                applied: Inputs::zeros(),
                omega_r: 0.0,
                attitude: Attitude::of(&x0),
                stopped: false,
            })
            .collect();
        let vehicles = vec![
            VehicleFrame {
                state: x0,
                command: Command::default(),
                rotor_speeds: [0.0; 4],
                clamped: 0,
                active: true
            };
            runs.len()
        ];
        let mut simulation = Simulation {
            vehicle: scenario.vehicle,
            coefficients: scenario.vehicle.coefficients(),
            dt: scenario.dt,
            steps: scenario.steps,
            references: scenario.channels.map(|c| c.reference),
            disturbance: DisturbanceSource::new(scenario.channels.map(|c| c.disturbance), scenario.seed),
            runs,
            frame: Frame {
                step: 0,
                time: 0.0,
                references: [ReferenceSample::default(); 4],
                disturbance: [0.0; 4],
                vehicles,
                faults: Vec::new(),
                release: None,
            },
            metrics: Metrics::new(scenario),
        };
        simulation.compute_frame();
        simulation
    }

    /// The frame at the current step.
    pub fn frame(&self) -> &Frame {
        &self.frame
    }

    /// The metrics over every frame so far.
    pub fn metrics(&self) -> &Metrics {
        &self.metrics
    }

    /// True once the frame at the final time has been computed, or every controller stopped.
    pub fn is_done(&self) -> bool {
        self.frame.step >= self.steps || self.runs.iter().all(|r| r.stopped)
    }

    /// Integrate every active plant over one step with its held input, then compute the next
    /// frame. Does nothing once [`Self::is_done`].
    pub fn advance(&mut self) {
        if self.is_done() {
            return;
        }
        let (t, dt) = (self.frame.time, self.dt);
        let coefficients = &self.coefficients;
        let disturbance = self.disturbance.step(t, dt);
        for (run, vehicle) in self.runs.iter().zip(self.frame.vehicles.iter_mut()) {
            if run.stopped {
                continue;
            }
            let (u, omega_r, attitude) = (run.applied, run.omega_r, run.attitude);
            vehicle.state = rk4_step(t, &vehicle.state, dt, |time, x| {
                // Only the first stage is evaluated at the step's start, on the current state.
                let attitude = if time == t { attitude } else { Attitude::of(x) };
                coefficients.derivative_with(x, &attitude, &u, omega_r, disturbance.at(time))
            });
        }
        self.frame.step += 1;
        self.frame.time = self.frame.step as f64 * dt;
        self.compute_frame();
    }

    /// References, disturbance and every controller's command at the current step.
    fn compute_frame(&mut self) {
        let t = self.frame.time;
        self.frame.references = self.references.map(|r| r.sample(t));
        self.frame.disturbance = self.disturbance.now();
        self.frame.faults.clear();
        for (i, (run, vehicle)) in self.runs.iter_mut().zip(self.frame.vehicles.iter_mut()).enumerate() {
            if run.stopped {
                vehicle.active = false;
                continue;
            }
            match command(
                &self.vehicle,
                &self.coefficients,
                run,
                &vehicle.state,
                &self.frame.references,
            ) {
                Ok((command, rotors)) => {
                    vehicle.command = command;
                    vehicle.rotor_speeds = rotors.speeds;
                    vehicle.clamped = rotors.clamped;
                }
                Err(fault) => {
                    run.stopped = true;
                    vehicle.active = false;
                    self.frame.faults.push((i, fault));
                }
            }
        }
        self.metrics.observe(&self.frame);
    }
}

/// One controller's command at state `x`, and the rotor speeds that realise it. Updates the run's
/// held input and Ωr for the coming step.
fn command(
    vehicle: &Vehicle,
    coefficients: &Coefficients,
    run: &mut Run,
    x: &State,
    references: &[ReferenceSample; 4],
) -> Result<(Command, model::RotorSpeeds), Fault> {
    // One pass on the happy path (NaN fails `<=`); tell the causes apart only on failure.
    if !x.iter().all(|v| v.abs() <= DIVERGENCE_LIMIT) {
        return Err(if x.iter().all(|v| v.is_finite()) {
            Fault::Diverged
        } else {
            Fault::NonFinite
        });
    }
    run.attitude = Attitude::of(x);
    let tilt_cos = run.attitude.cos_phi * run.attitude.cos_theta;
    if tilt_cos < FLIP_TILT_COS {
        return Err(Fault::Flipped { tilt_cos });
    }
    let command = run
        .controller
        .command(coefficients, x, &run.attitude, references, run.omega_r)
        .map_err(Fault::Barrier)?;
    if !command.inputs.iter().all(|v| v.is_finite()) {
        return Err(Fault::NonFinite);
    }
    let rotors = vehicle.rotor_speeds(&command.inputs);
    run.applied = if rotors.clamped == 0 {
        command.inputs
    } else {
        vehicle.inputs_from_rotor_speeds(&rotors.speeds)
    };
    run.omega_r = rotors.residual();
    Ok((command, rotors))
}
