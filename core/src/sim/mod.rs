//! Lockstep simulation: every controller closes its own loop on its own copy of the plant, from
//! the same initial state, under the same disturbance, one step at a time. The simulation only
//! produces [`Frame`]s; whoever drives it hands them to the consumers (recorder, summary).

mod fault;
mod frame;
mod pacing;
mod rotors;
pub(crate) mod step;
mod thread;
mod vehicle;

pub use fault::{DIVERGENCE_LIMIT, FLIP_TILT_COS, Fault};
pub(crate) use frame::initial_state;
pub use frame::{Frame, VehicleFrame};
pub use pacing::{Pacer, Pacing, PacingStats, Release};
pub use thread::{FrameStream, Panicked, StreamOutcome, inline, spawn};
pub(crate) use vehicle::check;

use pulp::Scalar;

use crate::scenario::Scenario;
use step::{Run, Stepper};

/// One run of a scenario, frame by frame: the stepper's one-lane case, every frame filled in.
pub struct Simulation {
    stepper: Stepper<Scalar>,
    /// Whether the current frame's commands are computed (see [`Simulation::awaiting`]).
    decided: bool,
}

impl Simulation {
    /// Set up every controller's plant at the scenario's initial state and compute frame 0.
    pub fn new(scenario: &Scenario) -> Self {
        let mut simulation = Self::awaiting(scenario);
        simulation.decide_now();
        simulation
    }

    /// Set up like [`Self::new`], but stop before frame 0's commands, for a caller that decides
    /// a controller's command from the frame it sees (a Gymnasium environment's action, which
    /// must fly from the sample it answers, not one sample late): [`Self::decide_now`] computes
    /// them, [`Self::advance_to_sample`] goes on to the next sample.
    pub fn awaiting(scenario: &Scenario) -> Self {
        let mut stepper = Stepper::new(Scalar::new(), vec![Run::new(scenario)], true);
        stepper.sense();
        Simulation {
            stepper,
            decided: false,
        }
    }

    fn run(&self) -> &Run {
        &self.stepper.runs[0]
    }

    /// The frame at the current step.
    pub fn frame(&self) -> &Frame {
        &self.run().frame
    }

    /// True once the frame at the final time has been computed, or every controller stopped.
    pub fn is_done(&self) -> bool {
        self.run().is_done()
    }

    /// Whether the current step is a control sample (the controllers compute a command).
    pub fn is_control_sample(&self) -> bool {
        self.run().is_control_sample()
    }

    /// Integrate every active plant over one step with its held input, then compute the next
    /// frame. Does nothing once [`Self::is_done`].
    pub fn advance(&mut self) {
        if self.is_done() {
            return;
        }
        self.decide_now();
        self.stepper.integrate();
        self.stepper.sense();
        self.decide();
    }

    /// Advance, handing every frame passed to `observe` (its commands computed), up to the next
    /// control sample or the end, and stop before that frame's commands: see [`Self::awaiting`].
    /// Does nothing once [`Self::is_done`].
    pub fn advance_to_sample(&mut self, mut observe: impl FnMut(&Frame)) {
        while !self.is_done() {
            self.decide_now();
            self.stepper.integrate();
            self.stepper.sense();
            self.decided = false;
            if self.is_control_sample() || self.is_done() {
                return;
            }
            self.decide();
            observe(self.frame());
        }
    }

    /// Compute the current frame's commands, if they are not yet (see [`Self::awaiting`]).
    pub fn decide_now(&mut self) {
        if !self.decided {
            self.decide();
        }
    }

    fn decide(&mut self) {
        self.stepper.decide();
        self.decided = true;
    }

    /// Run to the end, handing every frame (the initial one included) to `observe`.
    pub fn run_to_end(&mut self, mut observe: impl FnMut(&Frame)) {
        observe(self.frame());
        while !self.is_done() {
            self.advance();
            observe(self.frame());
        }
    }
}
