//! Lockstep simulation: every controller closes its own loop on its own copy of the plant, from
//! the same initial state, under the same disturbance, one step at a time. The simulation only
//! produces [`Frame`]s; whoever drives it hands them to the consumers (recorder, summary).

mod fault;
mod pacing;
mod thread;

pub use fault::{DIVERGENCE_LIMIT, FLIP_TILT_COS, Fault};
pub use pacing::{Pacer, Pacing, PacingStats, Release};
pub use thread::{Block, FrameStream, ThreadOutcome, spawn};

use crate::channel::PerChannel;
use crate::control::{Command, Controller};
use crate::disturbance::DisturbanceSource;
use crate::integrate::{Stage, rk4_step};
use crate::model::{Attitude, Coefficients, Inputs, RotorSpeeds, State, Vehicle};
use crate::reference::{Reference, ReferenceSample};
use crate::scenario::Scenario;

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

/// Everything that happened at one instant of a run: what the recorder and the summary see.
#[derive(Debug, PartialEq)]
pub struct Frame {
    /// Step index k; time = k · dt.
    pub step: u64,
    /// s.
    pub time: f64,
    pub references: PerChannel<ReferenceSample>,
    /// δ per channel at this instant.
    pub disturbance: PerChannel<f64>,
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
    references: PerChannel<Reference>,
    disturbance: DisturbanceSource,
    runs: Vec<Run>,
    frame: Frame,
}

impl Simulation {
    /// Set up every controller's plant at the scenario's initial state and compute frame 0.
    pub fn new(scenario: &Scenario) -> Self {
        let mut x0 = State::zeros();
        for (channel, spec) in scenario.channels.iter() {
            let (y, rate) = spec.initial;
            x0.set_output(channel, y, rate);
        }
        let start = scenario.start;
        x0.set_horizontal([start.x, start.y, start.vx, start.vy]);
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
                references: PerChannel::default(),
                disturbance: PerChannel::default(),
                vehicles,
                faults: Vec::new(),
                release: None,
            },
        };
        simulation.compute_frame();
        simulation
    }

    /// The frame at the current step.
    pub fn frame(&self) -> &Frame {
        &self.frame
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
            vehicle.state = rk4_step(t, &vehicle.state, dt, |stage, _, x| {
                // The first stage evaluates the current state, whose trigonometry is known.
                let attitude = if stage == Stage::First {
                    attitude
                } else {
                    Attitude::of(x)
                };
                coefficients.derivative_with(x, &attitude, &u, omega_r, disturbance.at(stage.point()))
            });
        }
        self.frame.step += 1;
        self.frame.time = self.frame.step as f64 * dt;
        self.compute_frame();
    }

    /// Run to the end, handing every frame (the initial one included) to `observe`.
    pub fn run_to_end(&mut self, mut observe: impl FnMut(&Frame)) {
        observe(&self.frame);
        while !self.is_done() {
            self.advance();
            observe(&self.frame);
        }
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
    }
}

/// One controller's command at state `x`, and the rotor speeds that realise it. Updates the run's
/// held input and Ωr for the coming step.
fn command(
    vehicle: &Vehicle,
    coefficients: &Coefficients,
    run: &mut Run,
    x: &State,
    references: &PerChannel<ReferenceSample>,
) -> Result<(Command, RotorSpeeds), Fault> {
    // One pass on the happy path (NaN fails `<=`); tell the causes apart only on failure.
    if !x.components().all(|v| v.abs() <= DIVERGENCE_LIMIT) {
        return Err(if x.components().all(f64::is_finite) {
            Fault::Diverged
        } else {
            Fault::NonFinite
        });
    }
    run.attitude = Attitude::of(x);
    let tilt_cos = run.attitude.tilt_cos();
    if tilt_cos < FLIP_TILT_COS {
        return Err(Fault::Flipped { tilt_cos });
    }
    let command = run
        .controller
        .command(coefficients, x, &run.attitude, references, run.omega_r)
        .map_err(Fault::Barrier)?;
    if !command.inputs.is_finite() {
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
