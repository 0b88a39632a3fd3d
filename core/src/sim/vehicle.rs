//! One controller's vehicle over a run: its rotors, its position loop, what its controller sees
//! and commands. The stepper (`step/`) holds the vehicle's state and integrates it in lanes; what
//! is here is per lane: the controllers that are not built-in laws in lanes (a user's, Python's),
//! the safety filter, the inner loops of the command levels, the rotors that lag, the sensors.

use super::rotors::Rotors;
use super::{DIVERGENCE_LIMIT, FLIP_TILT_COS, Fault, VehicleFrame};
use crate::channel::{Channel, PerChannel};
use crate::control::{
    BarrierFault, Command, ControlFault, Controller, Corridor, Decision, DisturbanceTerm, Equations, InnerLoops, Law,
    LoopState, Observation, OutsideBarrier, PidController, PositionLoop, SafetyFilter, SlidingController,
};
use crate::motors::Motors;
use crate::plant::{Attitude, Coefficients, Inputs, State, Vehicle};
use crate::reference::ReferenceSample;
use crate::scenario::{ControllerSpec, PositionSpec};
use crate::sensors::{DelayLine, Reading, Sensors};

/// What every vehicle of a run shares.
pub(crate) struct Plant {
    pub vehicle: Vehicle,
    pub coefficients: Coefficients,
    /// The scenario's rotors (a controller may fly ideal ones instead).
    pub motors: Motors,
}

/// What a control sample gives every controller: the time, the references and corridors now.
pub(crate) struct ControlSample<'a> {
    /// s.
    pub time: f64,
    pub references: &'a PerChannel<ReferenceSample>,
    pub corridors: &'a PerChannel<Corridor>,
}

pub(crate) struct FlyingVehicle {
    controller: Box<dyn Controller>,
    /// The CBF filter between the controller and its rotors, if it has one.
    filter: Option<SafetyFilter>,
    pub rotors: Rotors,
    /// Whether this controller sees through the scenario's sensors (else the true state).
    pub sensed: bool,
    /// The vehicle the controller believes in, and its coefficients.
    pub model: Vehicle,
    model_coefficients: Coefficients,
    /// Whether the plant's input is exactly the command whenever no rotor saturates: the
    /// controller's model is the plant and the rotors are ideal.
    pub exact: bool,
    /// The command held since the last sample, at the controller's level (after its filter).
    held: Command,
    /// What flies a rates or attitude command at every step.
    loops: InnerLoops,
    /// The position loop that sets this vehicle's roll and pitch references, under `[position]`
    /// (the stepper flies it in lanes).
    pub outer_loop: Option<PositionLoop>,
    /// Trigonometry of the true attitude at the current state, for the controller and the inner
    /// loops (the stepper computes it in lanes).
    attitude: Attitude,
    history: DelayLine,
    /// The state the controller saw at its last sample, if not the true one (its sensors are
    /// not perfect).
    pub seen: Option<State>,
    /// The built-in law the stepper flies in lanes for this vehicle, if it is one.
    pub lane_law: Option<BuiltIn>,
}

impl FlyingVehicle {
    /// `ideal`: this vehicle has ideal rotors and perfect sensors whatever the scenario's.
    pub fn new(
        spec: &ControllerSpec,
        plant: &Plant,
        x0: &State,
        longest_delay: usize,
        position: Option<&PositionSpec>,
        loops: InnerLoops,
    ) -> Self {
        let motors = if spec.ideal { Motors::default() } else { plant.motors };
        let model = spec.model;
        let controller = spec.design.build();
        Self {
            filter: spec
                .safety_filter
                .map(|cbf| SafetyFilter::new(cbf, &motors, controller.needs_barrier())),
            controller,
            rotors: Rotors::new(motors),
            sensed: !spec.ideal,
            model,
            model_coefficients: model.coefficients(),
            exact: model == plant.vehicle && motors.is_ideal(),
            held: Command::Inputs(Inputs::zeros()),
            loops,
            outer_loop: position.map(|p| p.outer_loop),
            attitude: Attitude::of(x0),
            history: DelayLine::new(longest_delay),
            seen: None,
            lane_law: BuiltIn::of(spec),
        }
    }

    /// What the vehicle does at true state `x` with its `attitude` now: at a control sample
    /// (`sensors` the scenario's and this sample's offsets), what the controller sees, into
    /// `frame.measured`.
    pub fn sense(
        &mut self,
        x: &State,
        attitude: Attitude,
        frame: &mut VehicleFrame,
        sample: bool,
        sensors: Option<(&Sensors, &PerChannel<Reading>)>,
    ) {
        self.attitude = attitude;
        if sample {
            self.seen = see(x, sensors.filter(|_| self.sensed), &mut self.history, frame);
        }
    }

    /// At a control sample, compute the command from what [`Self::sense`] took; then fly the
    /// held command. Fills in the rest of the vehicle's frame.
    pub fn decide(
        &mut self,
        plant: &Plant,
        frame: &mut VehicleFrame,
        control: Option<&ControlSample>,
    ) -> Result<(), Fault> {
        if let Some(sample) = control {
            let (state, attitude) = match self.seen {
                Some(seen) => (seen, Attitude::of(&seen)),
                None => (frame.state, self.attitude),
            };
            let (command, decision) = self.command(&state, &attitude, sample, frame)?;
            self.held = command;
            frame.level_command = decision.command;
            frame.signals = decision.signals;
        }
        match self.held {
            // The wrench: today's path, at samples only.
            Command::Inputs(inputs) if control.is_some() => {
                self.apply(plant, &inputs, frame);
                frame.command = inputs;
            }
            Command::Inputs(_) => {}
            _ => {
                if let Some(flown) = self.fly(plant, frame, control.is_some()) {
                    frame.command = flown;
                }
            }
        }
        self.rotors.report(&plant.vehicle, self.exact, frame);
        Ok(())
    }

    /// Fly `command`, computed in lanes at a sample from a built-in law with errors `eta1` (η1
    /// per channel; the channels `outside` their barrier), as [`Self::decide`] flies a
    /// controller's: the first channel outside stops it, then a command not finite; then its
    /// safety filter, if it has one, on what the controller saw (`seen`: its state's attitude).
    #[expect(clippy::too_many_arguments, reason = "what a law computed in lanes gives a lane")]
    pub fn fly_inputs(
        &mut self,
        plant: &Plant,
        frame: &mut VehicleFrame,
        sample: &ControlSample,
        seen: &Attitude,
        eta1: PerChannel<f64>,
        outside: PerChannel<bool>,
        command: &Inputs,
    ) -> Result<(), Fault> {
        if let Some(channel) = Channel::ALL.into_iter().find(|ch| outside[*ch]) {
            let outside = OutsideBarrier::at(eta1[channel], &sample.corridors[channel].barrier);
            return Err(Fault::Barrier(BarrierFault { channel, outside }));
        }
        if !command.is_finite() {
            return Err(Fault::NonFinite);
        }
        let flown = match &mut self.filter {
            None => *command,
            Some(filter) => {
                let references = own_references(frame, sample);
                let state = self.seen.unwrap_or(frame.state);
                let observation = Observation {
                    time: sample.time,
                    state: &state,
                    attitude: seen,
                    references: &references,
                    corridors: sample.corridors,
                    model: &self.model,
                    coefficients: &self.model_coefficients,
                    omega_r: self.rotors.controller_omega_r,
                };
                let (filtered, filtering) = filter.filter(&observation, *command);
                frame.filter = Some(filtering);
                filtered
            }
        };
        self.held = Command::Inputs(flown);
        self.apply(plant, &flown, frame);
        frame.command = flown;
        Ok(())
    }

    /// Whether a safety filter stands between the controller and its rotors.
    pub fn is_filtered(&self) -> bool {
        self.filter.is_some()
    }

    /// What the safety filter did over the run, if it has filtered a command.
    pub fn filter_totals(&self) -> Option<crate::control::FilterTotals> {
        self.filter
            .as_ref()
            .map(SafetyFilter::totals)
            .filter(|totals| totals.samples > 0)
    }

    /// The rotors' speeds and the input they realise now, into the frame (a recording's).
    pub fn report(&self, plant: &Plant, frame: &mut VehicleFrame) {
        self.rotors.report(&plant.vehicle, self.exact, frame);
    }

    /// The wrench that flies a held command above the wrench now, with its rotor speeds set, if
    /// it changes now: at a sample, and at every step under an inner loop (which reads the true
    /// state, as a flight controller's does on its IMU, and the Ωr of the speeds last
    /// commanded). Kept out of line, off the wrench's path.
    #[inline(never)]
    fn fly(&mut self, plant: &Plant, frame: &mut VehicleFrame, sample: bool) -> Option<Inputs> {
        let inputs = match self.held {
            Command::RotorSpeeds(speeds) if sample => {
                return Some(
                    self.rotors
                        .spin(&self.model, &plant.vehicle, self.exact, &speeds, frame),
                );
            }
            held => {
                let now = LoopState {
                    state: &frame.state,
                    attitude: &self.attitude,
                    coefficients: &self.model_coefficients,
                    omega_r: self.rotors.controller_omega_r,
                };
                self.loops.wrench(&held, &now)?
            }
        };
        self.apply(plant, &inputs, frame);
        Some(inputs)
    }

    /// The controller's decision for what it sees, and the command to hold: its own, or what
    /// its safety filter makes of its wrench (recorded in `frame.filter`).
    fn command(
        &mut self,
        seen: &State,
        attitude: &Attitude,
        sample: &ControlSample,
        frame: &mut VehicleFrame,
    ) -> Result<(Command, Decision), Fault> {
        let references = own_references(frame, sample);
        let observation = Observation {
            time: sample.time,
            state: seen,
            attitude,
            references: &references,
            corridors: sample.corridors,
            model: &self.model,
            coefficients: &self.model_coefficients,
            omega_r: self.rotors.controller_omega_r,
        };
        let decision = self.controller.command(&observation).map_err(|fault| match fault {
            ControlFault::Barrier(barrier) => Fault::Barrier(barrier),
            ControlFault::Other(cause) => Fault::Controller(cause),
        })?;
        if !decision.command.is_finite() {
            return Err(Fault::NonFinite);
        }
        let Some(filter) = &mut self.filter else {
            return Ok((decision.command, decision));
        };
        let Command::Inputs(inputs) = decision.command else {
            return Err(Fault::Controller(
                "a safety filter filters only a wrench (Command::Inputs), and this command is not one".into(),
            ));
        };
        let (filtered, filtering) = filter.filter(&observation, inputs);
        frame.filter = Some(filtering);
        Ok((Command::Inputs(filtered), decision))
    }

    /// The rotor speeds that realise `inputs`, within the limits, held until the next sample.
    #[inline(always)]
    fn apply(&mut self, plant: &Plant, inputs: &Inputs, frame: &mut VehicleFrame) {
        self.rotors
            .apply(&self.model, &plant.vehicle, self.exact, inputs, frame);
    }
}

/// A controller the lanes fly: one of the built-in laws.
#[derive(Debug, Clone)]
pub(crate) enum BuiltIn {
    Sliding(SlidingController),
    Pid(PidController),
}

impl BuiltIn {
    /// `spec`'s controller, if it is a built-in law.
    pub fn of(spec: &ControllerSpec) -> Option<Self> {
        match (spec.design.sliding(), spec.design.pid()) {
            (Some(sliding), _) => Some(Self::Sliding(sliding.clone())),
            (None, Some(pid)) => Some(Self::Pid(pid.clone())),
            (None, None) => None,
        }
    }

    /// What runs that share lanes must have alike: the law, its disturbance term and equations.
    pub fn kind(&self) -> (Law, DisturbanceTerm, Equations) {
        match self {
            Self::Sliding(s) => (s.law, s.disturbance_term, s.equations),
            Self::Pid(_) => (Law::Pid, DisturbanceTerm::default(), Equations::default()),
        }
    }
}

/// The references a vehicle's controller follows at `sample`: under `[position]`, roll and pitch
/// follow its own tilt references.
fn own_references(frame: &VehicleFrame, sample: &ControlSample) -> PerChannel<ReferenceSample> {
    let mut own = *sample.references;
    if let Some([roll, pitch]) = frame.tilt {
        own[Channel::Roll] = roll;
        own[Channel::Pitch] = pitch;
    }
    own
}

/// Why a vehicle at `x` must stop, if it must: its state diverged or is not a number, or it
/// flipped (`tilt_cos`, its cos φ cos θ, below [`FLIP_TILT_COS`]).
pub(crate) fn check(x: &State, tilt_cos: f64) -> Result<(), Fault> {
    // One pass on the happy path (NaN fails `<=`); tell the causes apart only on failure.
    if !x.components().all(|v| v.abs() <= DIVERGENCE_LIMIT) {
        return Err(if x.components().all(f64::is_finite) {
            Fault::Diverged
        } else {
            Fault::NonFinite
        });
    }
    if tilt_cos < FLIP_TILT_COS {
        return Err(Fault::Flipped { tilt_cos });
    }
    Ok(())
}

/// What a controller sees of `x` at a control sample, into `frame.measured`: the true state
/// (none returned) without `sensors`; through them (with this sample's offsets, `history` its
/// delay line), what they read and its attitude.
fn see(
    x: &State,
    sensors: Option<(&Sensors, &PerChannel<Reading>)>,
    history: &mut DelayLine,
    frame: &mut VehicleFrame,
) -> Option<State> {
    let Some((model, offsets)) = sensors else {
        frame.measured = PerChannel::from_fn(|c| [x.output(c), x.rate(c)]);
        return None;
    };
    frame.measured = model.measure(x, offsets, history);
    let mut seen = *x;
    for (channel, [value, rate]) in frame.measured.iter() {
        seen.set_output(channel, *value, *rate);
    }
    Some(seen)
}
