//! Lockstep simulation: every controller closes its own loop on its own copy of the plant, from
//! the same initial state, under the same disturbance, one step at a time. The simulation only
//! produces [`Frame`]s; whoever drives it hands them to the consumers (recorder, summary).

mod controller_run;
mod fault;
mod frame;
mod guidance;
mod pacing;
mod rotors;
mod thread;

pub(crate) use controller_run::{check, see};
pub use fault::{DIVERGENCE_LIMIT, FLIP_TILT_COS, Fault};
pub(crate) use frame::initial_state;
pub use frame::{ControllerFrame, Frame};
pub use pacing::{Pacer, Pacing, PacingStats, Release};
pub(crate) use rotors::Rotors;
pub use thread::{FrameStream, Panicked, StreamOutcome, inline, spawn};

use crate::channel::PerChannel;
use crate::constraint::Constraint;
use crate::disturbance::DisturbanceSource;
use crate::motors::MotorNoise;
use crate::scenario::{ChannelReference, Scenario};
use crate::sensors::{Reading, Sensors};
use crate::trajectory::Trajectory;
use controller_run::{ControlSample, ControllerRun, Plant};

/// A whole scenario's runs, advanced together.
pub struct Simulation {
    plant: Plant,
    dt: f64,
    steps: u64,
    control_every: u64,
    references: PerChannel<ChannelReference>,
    trajectory: Option<Trajectory>,
    constraints: PerChannel<Constraint>,
    disturbance: DisturbanceSource,
    /// None for ideal rotors and perfect sensors.
    motor_noise: Option<MotorNoise>,
    sensors: Option<Sensors>,
    /// The sensors' noise and bias drawn at the current control sample.
    offsets: Option<PerChannel<Reading>>,
    controllers: Vec<ControllerRun>,
    frame: Frame,
    /// Whether the current frame's commands are computed (see [`Simulation::awaiting`]).
    decided: bool,
}

impl Simulation {
    /// Set up every controller's plant at the scenario's initial state and compute frame 0.
    pub fn new(scenario: &Scenario) -> Self {
        let mut simulation = Self::set_up(scenario);
        simulation.sense();
        simulation.decide();
        simulation
    }

    /// Set up like [`Self::new`], but stop before frame 0's commands, for a caller that decides
    /// a controller's command from the frame it sees (a Gymnasium environment's action, which
    /// must fly from the sample it answers, not one sample late): [`Self::decide_now`] computes
    /// them, [`Self::advance_to_sample`] goes on to the next sample.
    pub fn awaiting(scenario: &Scenario) -> Self {
        let mut simulation = Self::set_up(scenario);
        simulation.sense();
        simulation
    }

    /// Every vehicle at the initial state, frame 0 not yet computed.
    fn set_up(scenario: &Scenario) -> Self {
        let x0 = frame::initial_state(scenario);
        let plant = Plant {
            vehicle: scenario.vehicle,
            coefficients: scenario.vehicle.coefficients(),
            motors: scenario.motors,
        };
        let sensors = sensors(scenario);
        let longest_delay = sensors.as_ref().map_or(0, Sensors::longest_delay);
        let controllers: Vec<ControllerRun> = scenario
            .controllers
            .iter()
            .map(|spec| {
                let position = scenario.position.as_ref();
                ControllerRun::new(spec, &plant, &x0, longest_delay, position, scenario.inner_loops)
            })
            .collect();
        let motor_noise = motor_noise(scenario);
        Simulation {
            plant,
            dt: scenario.dt,
            steps: scenario.steps,
            control_every: scenario.control_every,
            references: scenario.channels.map(|c| c.reference),
            trajectory: scenario.position.as_ref().map(|p| p.trajectory.clone()),
            constraints: scenario.channels.map(|c| c.constraint),
            disturbance: DisturbanceSource::new(scenario.channels.map(|c| c.disturbance), scenario.seed),
            motor_noise,
            sensors,
            offsets: None,
            frame: Frame::initial(x0, controllers.len()),
            controllers,
            decided: false,
        }
    }

    /// The frame at the current step.
    pub fn frame(&self) -> &Frame {
        &self.frame
    }

    /// True once the frame at the final time has been computed, or every controller stopped.
    pub fn is_done(&self) -> bool {
        self.frame.step >= self.steps || self.controllers.iter().all(|r| r.stopped)
    }

    /// Whether the current step is a control sample (the controllers compute a command).
    pub fn is_control_sample(&self) -> bool {
        self.frame.step.is_multiple_of(self.control_every)
    }

    /// Integrate every active plant over one step with its held input, then compute the next
    /// frame. Does nothing once [`Self::is_done`].
    pub fn advance(&mut self) {
        if self.is_done() {
            return;
        }
        self.decide_now();
        self.integrate();
        self.sense();
        self.decide();
    }

    /// Advance, handing every frame passed to `observe` (its commands computed), up to the next
    /// control sample or the end, and stop before that frame's commands: see [`Self::awaiting`].
    /// Does nothing once [`Self::is_done`].
    pub fn advance_to_sample(&mut self, mut observe: impl FnMut(&Frame)) {
        while !self.is_done() {
            self.decide_now();
            self.integrate();
            self.sense();
            if self.is_control_sample() || self.is_done() {
                return;
            }
            self.decide();
            observe(&self.frame);
        }
    }

    /// Compute the current frame's commands, if they are not yet (see [`Self::awaiting`]).
    pub fn decide_now(&mut self) {
        if !self.decided {
            self.decide();
        }
    }

    /// Integrate every active plant over one step with its held input, to the next step.
    fn integrate(&mut self) {
        let (t, dt) = (self.frame.time, self.dt);
        let disturbance = self.disturbance.step(t, dt);
        let noise = self.motor_noise.as_mut().map_or([0.0; 4], MotorNoise::draw);
        for (run, vehicle) in self.controllers.iter_mut().zip(self.frame.controllers.iter_mut()) {
            if !run.stopped {
                run.integrate(&mut vehicle.state, &self.plant, t, dt, &disturbance, &noise);
            }
        }
        self.frame.step += 1;
        self.frame.time = self.frame.step as f64 * dt;
    }

    /// Run to the end, handing every frame (the initial one included) to `observe`.
    pub fn run_to_end(&mut self, mut observe: impl FnMut(&Frame)) {
        observe(&self.frame);
        while !self.is_done() {
            self.advance();
            observe(&self.frame);
        }
    }

    /// References, corridors and disturbance at the current step, and, at a control sample,
    /// what every controller sees; a controller whose state is out of bounds stops here.
    fn sense(&mut self) {
        let t = self.frame.time;
        self.frame.trajectory = self.trajectory.as_ref().map(|p| p.sample(t));
        self.frame.sample_channels(&self.references, &self.constraints);
        self.frame.disturbance = self.disturbance.now();
        self.frame.faults.clear();
        let sample = self.is_control_sample();
        self.offsets = self.sensors.as_mut().filter(|_| sample).map(Sensors::draw);
        self.for_each_running(|run, _, vehicle, control| run.sense(vehicle, control));
        self.decided = false;
    }

    /// Every controller's command at the current step, from what [`Self::sense`] took: a
    /// controller whose command fails stops here.
    fn decide(&mut self) {
        self.for_each_running(|run, plant, vehicle, control| run.decide(plant, vehicle, control));
        self.decided = true;
    }

    /// `step` every running controller with its vehicle's frame and, at a control step, the
    /// sample; one whose step fails stops, its fault in the frame.
    fn for_each_running(
        &mut self,
        step: impl Fn(&mut ControllerRun, &Plant, &mut ControllerFrame, Option<&ControlSample>) -> Result<(), Fault>,
    ) {
        let sample = ControlSample {
            time: self.frame.time,
            references: &self.frame.references,
            corridors: &self.frame.corridors,
            sensors: self.sensors.as_ref().zip(self.offsets.as_ref()),
            trajectory: self.frame.trajectory.as_ref(),
        };
        let control = self.is_control_sample().then_some(&sample);
        for (i, (run, vehicle)) in self
            .controllers
            .iter_mut()
            .zip(self.frame.controllers.iter_mut())
            .enumerate()
        {
            if run.stopped {
                vehicle.active = false;
                continue;
            }
            if let Err(fault) = step(run, &self.plant, vehicle, control) {
                run.stopped = true;
                vehicle.active = false;
                self.frame.faults.push((i, fault));
            }
        }
    }
}

/// The scenario's sensors, if they are not perfect.
pub(crate) fn sensors(scenario: &Scenario) -> Option<Sensors> {
    let sensors = Sensors::new(
        scenario.channels.map(|c| c.sensor),
        scenario.channels.map(|c| c.sensor_delay),
        scenario.seed,
    );
    (!sensors.is_ideal()).then_some(sensors)
}

/// The rotors' speed noise, if the scenario's rotors have any.
pub(crate) fn motor_noise(scenario: &Scenario) -> Option<MotorNoise> {
    (scenario.motors.noise > 0.0).then(|| MotorNoise::new(&scenario.motors, scenario.seed))
}
