//! What the simulation produces at each instant: a [`Frame`], with a [`VehicleFrame`] per
//! vehicle, and how frame 0 and each frame's channels are made.

use crate::channel::{Channel, PerChannel};
use crate::constraint::Corridor;
use crate::control::{Command, Filtering, SignalValues};
use crate::plant::{Inputs, State};
use crate::reference::ReferenceSample;
use crate::scenario::{ChannelReference, Scenario};
use crate::sensors::Reading;

use super::{Fault, Release};

/// One controller's vehicle at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VehicleFrame {
    /// Plant state at the frame's time.
    pub state: State,
    /// The wrench U1..U4 flown: the controller's command (after its safety filter) held until
    /// its next sample, the model's mixer of its rotor speeds, or what an inner loop makes of its
    /// rates or attitude at this step.
    pub command: Inputs,
    /// The command at the controller's own level at its last sample, before any safety filter.
    pub level_command: Command,
    /// The values of the controller's signals per channel at its last sample (see
    /// [`crate::control::Controller::signals`]).
    pub signals: PerChannel<SignalValues>,
    /// (y, ẏ) per channel as the controller saw them at its last sample: the true values unless
    /// the scenario gives the sensors noise, bias or delay.
    pub measured: PerChannel<Reading>,
    /// Rotor speeds Ω1..Ω4 commanded to realise the command, within the rotors' limits, rad/s.
    pub rotor_speeds: [f64; 4],
    /// Rotor speeds Ω1..Ω4 now, rad/s: the commanded ones unless the rotors lag or are noisy.
    pub actual_rotor_speeds: [f64; 4],
    /// The input U1..U4 the rotors realise now.
    pub realised: Inputs,
    /// Rotors clamped at Ω² = 0 for this command.
    pub clamped: u32,
    /// Rotors whose commanded speed was outside their limits (Ω² < 0 included).
    pub saturated: [bool; 4],
    /// What the controller's safety filter did at its last sample, if it has one.
    pub filter: Option<Filtering>,
    /// This vehicle's own roll and pitch references now, under `[position]` (its position loop's
    /// tilt): they stand for the frame's.
    pub tilt: Option<[ReferenceSample; 2]>,
    /// False from the step at which the controller stopped on a fault: its command, signals and
    /// rotors are stale from then on (its state at that step still happened: see
    /// [`Frame::shows_state`]).
    pub active: bool,
}

/// Everything that happened at one instant of a run: what the recorder and the summary see.
#[derive(Debug, PartialEq)]
pub struct Frame {
    /// Step index k; time = k · dt.
    pub step: u64,
    /// s.
    pub time: f64,
    /// Per channel; under `[position]`, roll's and pitch's are each vehicle's own (see
    /// [`Frame::reference`]).
    pub references: PerChannel<ReferenceSample>,
    /// The trajectory's (x, y, z) references, under `[position]`.
    pub trajectory: Option<[ReferenceSample; 3]>,
    /// Each channel's bounds and barrier at this instant.
    pub corridors: PerChannel<Corridor>,
    /// δ per channel at this instant.
    pub disturbance: PerChannel<f64>,
    /// One per controller, in scenario order.
    pub controllers: Vec<VehicleFrame>,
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
            trajectory: self.trajectory,
            corridors: self.corridors,
            disturbance: self.disturbance,
            controllers: Vec::new(),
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
        self.trajectory = source.trajectory;
        self.corridors = source.corridors;
        self.disturbance = source.disturbance;
        self.controllers.clone_from(&source.controllers);
        self.faults.clone_from(&source.faults);
        self.release = source.release;
    }
}

impl Frame {
    /// Frame 0 of `controllers` vehicles at `x0`, before anything is sensed or decided.
    pub(crate) fn initial(x0: State, controllers: usize) -> Self {
        let vehicle = VehicleFrame {
            state: x0,
            command: Inputs::zeros(),
            level_command: Command::Inputs(Inputs::zeros()),
            signals: PerChannel::default(),
            measured: PerChannel::default(),
            rotor_speeds: [0.0; 4],
            actual_rotor_speeds: [0.0; 4],
            realised: Inputs::zeros(),
            clamped: 0,
            saturated: [false; 4],
            filter: None,
            tilt: None,
            active: true,
        };
        Frame {
            step: 0,
            time: 0.0,
            references: PerChannel::default(),
            trajectory: None,
            corridors: PerChannel::default(),
            disturbance: PerChannel::default(),
            controllers: vec![vehicle; controllers],
            faults: Vec::new(),
            release: None,
        }
    }

    /// `channel`'s reference at the frame's time: its signal's, or under `[position]` its
    /// trajectory's (already sampled) altitude. Roll's and pitch's are then each vehicle's
    /// (`Frame::reference`): the frame's are zero, and their corridors do not depend on them (a
    /// fixed barrier).
    pub(crate) fn sample_reference(&self, reference: &ChannelReference, channel: Channel) -> ReferenceSample {
        match reference {
            ChannelReference::Signal(reference) => reference.sample(self.time),
            ChannelReference::Position if channel == Channel::Altitude => {
                self.trajectory.map_or_else(ReferenceSample::default, |p| p[2])
            }
            ChannelReference::Position => ReferenceSample::default(),
        }
    }

    /// Whether vehicle `i`'s state belongs in this frame's figures, plots and series: while its
    /// controller runs, and at the step it stopped if the state is finite (that state was reached;
    /// the command that failed there was not flown). The summary, the recorder and the series
    /// all go by this one rule; a vehicle's command, signals and rotors go by `active` alone.
    pub fn shows_state(&self, i: usize) -> bool {
        let vehicle = &self.controllers[i];
        vehicle.active || (self.faults.iter().any(|(j, _)| *j == i) && vehicle.state.components().all(f64::is_finite))
    }

    /// y_d, ẏ_d and ÿ_d of `channel` for vehicle `i`: the frame's, or under `[position]` the
    /// vehicle's own roll and pitch references.
    pub fn reference(&self, i: usize, channel: Channel) -> &ReferenceSample {
        match (&self.controllers[i].tilt, channel) {
            (Some([roll, _]), Channel::Roll) => roll,
            (Some([_, pitch]), Channel::Pitch) => pitch,
            _ => &self.references[channel],
        }
    }
}

/// Every vehicle's state at t = 0: the channels' initial outputs and rates, and the start.
pub(crate) fn initial_state(scenario: &Scenario) -> State {
    let mut x0 = State::zeros();
    for (channel, spec) in scenario.channels.iter() {
        let (y, rate) = spec.initial;
        x0.set_output(channel, y, rate);
    }
    let start = scenario.start;
    x0.set_horizontal([start.x, start.y, start.vx, start.vy]);
    x0
}
