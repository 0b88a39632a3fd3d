//! Controllers: anything that turns an [`Observation`] into a [`Decision`] at the control rate,
//! behind one trait. The sliding laws (the paper's SMC and SMC-BLF, smc-sat, super-twisting) are
//! one implementation of it ([`SlidingController`]), the PID another ([`PidController`]); yours
//! is another still (see `examples/custom_controller.rs`).
//!
//! A controller declares what the recorder and the summary show of it: the [`Signal`]s it
//! records per channel (σ and V for the sliding laws) and, if it drives a sliding surface to zero,
//! its slope and the law's own bound on the reaching time. Nothing downstream names a law.

pub mod lanes;
mod law;
pub mod laws;
pub mod levels;
mod position;
mod safety;
mod sliding;

pub use law::{Barrier, DisturbanceTerm, Errors, Gains, OutsideBarrier, SlidingLaw, Slope, Surface, sat, sgn};
pub use laws::{Law, PidController, PidGains};
pub use levels::{AttitudeLoop, InnerLoop, InnerLoops, Level, LevelSpec, LoopState, RateLoop};
pub use position::{CommandFilter, PositionLoop};
pub use safety::{Cbf, FilterTotals, Filtering, SafetyFilter, band};
pub use sliding::{Equations, SlidingController, model_terms, signal_values};

use std::fmt;
use std::sync::Arc;

use crate::channel::{Channel, PerChannel};
use crate::plant::{Attitude, Coefficients, Inputs, State, Vehicle};
use crate::reference::ReferenceSample;

/// The most signals a controller records per channel.
pub const MAX_SIGNALS: usize = 4;

/// A controller's signals on one channel at one sample, in the order of
/// [`Controller::signals`]; the slots past its signals are unused.
pub type SignalValues = [f64; MAX_SIGNALS];

/// Where a channel's output must stay, at one instant: the bounds, and the barrier on the error,
/// with how fast they move (a safety filter and a rate-compensated barrier need that).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Corridor {
    /// y_lo, channel units.
    pub lower: f64,
    /// y_hi, channel units.
    pub upper: f64,
    /// k_a and k_b on the error η1 = y − y_d, channel units.
    pub barrier: Barrier,
    /// d/dt of the three above, channel units per s (zero where they are constant).
    pub rate: CorridorChange,
    /// d²/dt² of the three above, channel units per s².
    pub acceleration: CorridorChange,
}

/// A time derivative of a [`Corridor`]'s bounds and barrier.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CorridorChange {
    pub lower: f64,
    pub upper: f64,
    pub barrier: Barrier,
}

impl Corridor {
    /// Whether output `y` is outside [y_lo, y_hi].
    pub fn excludes(&self, y: f64) -> bool {
        y > self.upper || y < self.lower
    }
}

/// What a controller sees at one control sample.
#[derive(Debug, Clone, Copy)]
pub struct Observation<'a> {
    /// s.
    pub time: f64,
    /// The state as the sensors give it: the true one unless the scenario's sensors are noisy,
    /// biased or delayed.
    pub state: &'a State,
    /// The trigonometry of `state`'s attitude.
    pub attitude: &'a Attitude,
    /// Per channel: y_d, ẏ_d and ÿ_d.
    pub references: &'a PerChannel<ReferenceSample>,
    /// Per channel: the bounds and the barrier now.
    pub corridors: &'a PerChannel<Corridor>,
    /// The vehicle the controller believes it flies (the plant's unless the scenario says
    /// otherwise), and its coefficients.
    pub model: &'a Vehicle,
    pub coefficients: &'a Coefficients,
    /// Ωr of the rotor speeds commanded at the previous sample, rad/s (Ωr depends on the input,
    /// so the current one would be an algebraic loop).
    pub omega_r: f64,
}

/// What a controller commands, at the level it chooses; the run flies each level as the wrench
/// U1..U4 through the rotors, within the `[motors]` limits and lag whatever the level
/// (docs/controllers.md).
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Command {
    /// The paper's inputs: total thrust U1 (N) and the torques U2, U3, U4 (N·m).
    Inputs(Inputs),
    /// Ω1..Ω4, rad/s, straight to the rotors.
    RotorSpeeds([f64; 4]),
    /// U1 (N) and the rates φ̇_d, θ̇_d, ψ̇_d (rad/s; the Euler angles' rates, the model's states),
    /// tracked by [`RateLoop`] at every simulation step.
    ThrustRates { thrust: f64, rates: [f64; 3] },
    /// U1 (N) and the angles φ_d, θ_d, ψ_d (rad), tracked by [`AttitudeLoop`] at every
    /// simulation step.
    ThrustAttitude { thrust: f64, attitude: [f64; 3] },
}

impl Command {
    /// Whether every number in it is finite (a run stops on one that is not).
    pub fn is_finite(&self) -> bool {
        match self {
            Command::Inputs(inputs) => inputs.is_finite(),
            Command::RotorSpeeds(speeds) => speeds.iter().all(|w| w.is_finite()),
            Command::ThrustRates { thrust, rates: wanted }
            | Command::ThrustAttitude {
                thrust,
                attitude: wanted,
            } => thrust.is_finite() && wanted.iter().all(|w| w.is_finite()),
        }
    }
}

/// A controller's answer at one control sample: the command, and the values of its signals.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Decision {
    pub command: Command,
    /// Per channel, the values of [`Controller::signals`], in order.
    pub signals: PerChannel<SignalValues>,
}

/// A signal a controller records on every channel: σ, V, an integrator's state.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Signal {
    /// Its name in the recording (`plots/<channel>/<name>`): lower case, e.g. `sigma`. Controllers
    /// that record a signal of the same name share its plot.
    pub name: &'static str,
    /// How plots title it, e.g. `σ`.
    pub symbol: &'static str,
    /// Its unit on roll, pitch, yaw and altitude, e.g. `rad/s` and `m/s`.
    pub units: PerChannel<&'static str>,
}

/// A channel's error left its barrier: the SMC-BLF law is undefined there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BarrierFault {
    pub channel: Channel,
    pub outside: OutsideBarrier,
}

/// Why a controller cannot command: its run stops there, with this as the cause.
#[derive(Debug, Clone, PartialEq)]
pub enum ControlFault {
    /// The error reached a barrier law's barrier.
    Barrier(BarrierFault),
    /// Any other reason, in the controller's words.
    Other(String),
}

/// A controller: called at the control rate with what it sees, it keeps whatever state it needs
/// (`&mut self`; each run gets a fresh instance, see [`Design`]).
pub trait Controller: Send {
    /// The law's short name, as the summary and the campaign rows give it: `smc`, `pid`.
    fn law(&self) -> &str;

    /// The signals it records on every channel, in the order of [`Decision::signals`]' values
    /// (at most [`MAX_SIGNALS`]). None by default: the recording then has no plot of them.
    fn signals(&self) -> &[Signal] {
        &[]
    }

    /// The sliding surface σ = (c1 + k̄) η1 + η2 it drives to zero, per channel: the summary then
    /// reports when σ of the true state first reached 0. A [`Surface`] rather than a number, as
    /// smc-blf-rate's slope moves with the barrier (the summary takes it at each sample).
    fn sliding_surface(&self) -> Option<PerChannel<Surface>> {
        None
    }

    /// Its own bound on that reaching time from the initial errors `e0` within `barrier`, s.
    fn reaching_bound(&self, _channel: Channel, _e0: &Errors, _barrier: &Barrier) -> Option<f64> {
        None
    }

    /// Whether it needs the error inside the corridor's barrier, y_d − k_a < y < y_d + k_b (a
    /// barrier law is undefined outside it): a safety filter then keeps y inside the barrier, which
    /// lies inside the bounds, and not only inside the bounds. False by default.
    fn needs_barrier(&self) -> bool {
        false
    }

    /// The command for one control sample.
    fn command(&mut self, observation: &Observation) -> Result<Decision, ControlFault>;
}

/// Makes a fresh controller for each run.
pub type Factory = Arc<dyn Fn() -> Box<dyn Controller> + Send + Sync>;

/// What a scenario's controller is: one of the laws a scenario file names (a sliding law, or the
/// PID), given as data, or one brought by a library user. The designs hold fresh controllers
/// (no state yet): each run flies a clone.
#[derive(Clone)]
pub enum Design {
    Sliding(SlidingController),
    Pid(PidController),
    Custom(Factory),
}

impl Design {
    /// A fresh controller, for one run (or to read its declarations).
    pub fn build(&self) -> Box<dyn Controller> {
        match self {
            Design::Sliding(sliding) => Box::new(sliding.clone()),
            Design::Pid(pid) => Box::new(pid.clone()),
            Design::Custom(make) => make(),
        }
    }

    /// The PID controller, if this is one.
    pub fn pid(&self) -> Option<&PidController> {
        match self {
            Design::Pid(pid) => Some(pid),
            Design::Sliding(_) | Design::Custom(_) => None,
        }
    }

    /// The sliding controller, if this is one.
    pub fn sliding(&self) -> Option<&SlidingController> {
        match self {
            Design::Sliding(sliding) => Some(sliding),
            Design::Pid(_) | Design::Custom(_) => None,
        }
    }

    /// The scenario file's law, if this design is a file's (none for a library user's own).
    pub fn law(&self) -> Option<Law> {
        match self {
            Design::Sliding(sliding) => Some(sliding.law),
            Design::Pid(_) => Some(Law::Pid),
            Design::Custom(_) => None,
        }
    }
}

impl fmt::Debug for Design {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Design::Sliding(sliding) => f.debug_tuple("Sliding").field(sliding).finish(),
            Design::Pid(pid) => f.debug_tuple("Pid").field(pid).finish(),
            Design::Custom(make) => write!(f, "Custom({})", make().law()),
        }
    }
}

/// Two custom designs are equal when they are the same factory.
impl PartialEq for Design {
    fn eq(&self, other: &Self) -> bool {
        match (self, other) {
            (Design::Sliding(a), Design::Sliding(b)) => a == b,
            (Design::Pid(a), Design::Pid(b)) => a == b,
            (Design::Custom(a), Design::Custom(b)) => Arc::ptr_eq(a, b),
            _ => false,
        }
    }
}
