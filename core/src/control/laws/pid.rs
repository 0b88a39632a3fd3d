//! `law = "pid"`: a PID on each channel's error, through the controller's model of f and g. Not a
//! sliding law: it has no surface, and its own state (the integrators).

use super::{nowhere, Assumes, ChannelGains, Condition, GainSpec, LawKind, LawSpec, Options};
use crate::channel::{Channel, PerChannel};
use crate::control::{Barrier, Command, ControlFault, Controller, Decision, Design, Errors, Observation, Signal};
use crate::control::SlidingLaw;
use crate::lanes::Real;
use crate::numbers::{number, round6};
use crate::plant::Inputs;

pub struct Pid;

impl LawKind for Pid {
    const SPEC: LawSpec = LawSpec {
        name: "pid",
        summary: "u = (ÿ_d − f − kp η1 − ki ∫η1 − kd (ẏ − ẏ_d))/g, ∫η1 clamped to ±i_limit: not a sliding law",
        gains: &[KP, KI, KD, I_LIMIT],
        conditions: &[KP_POSITIVE, KD_POSITIVE, KI_BOUND, I_LIMIT_BOUND, HURWITZ],
        signals: &SIGNALS,
        assumes: Assumes::Nothing,
        sliding: None,
        build,
    };

    /// None: the PID is not a sliding law, and its input is [`PidGains::wanted`]'s.
    #[inline(always)]
    fn robust_term<V: Real>(_law: &SlidingLaw<V>, e: &Errors<V>, _barrier: &Barrier<V>) -> (V, V::Mask) {
        (e.sigma.splat(0.0), nowhere(e.sigma))
    }
}

fn build(o: &Options) -> Design {
    Design::Pid(PidController::new(o.gains.map(|g| g.pid)))
}

const KP: GainSpec = GainSpec {
    name: "kp",
    unit: "1/s²",
    default: Some(PidGains::DEFAULT_KP),
    meaning: "the gain on η1",
    slot: |g| &mut g.pid.kp,
};

const KI: GainSpec = GainSpec {
    name: "ki",
    unit: "1/s³",
    default: Some(PidGains::DEFAULT_KI),
    meaning: "the gain on ∫η1 dt",
    slot: |g| &mut g.pid.ki,
};

const KD: GainSpec = GainSpec {
    name: "kd",
    unit: "1/s",
    default: Some(PidGains::DEFAULT_KD),
    meaning: "the gain on η2 = ẏ − ẏ_d",
    slot: |g| &mut g.pid.kd,
};

const I_LIMIT: GainSpec = GainSpec {
    name: "i_limit",
    unit: "rad·s or m·s",
    default: Some(PidGains::DEFAULT_I_LIMIT),
    meaning: "the anti-windup clamp on |∫η1 dt|",
    slot: |g| &mut g.pid.i_limit,
};

/// kp, kd > 0, ki ≥ 0, i_limit ≥ 0, and kd kp > ki, so that the error's s³ + kd s² + kp s + ki
/// is Hurwitz (Routh).
const KP_POSITIVE: Condition = Condition {
    fields: &["kp"],
    holds: |g| g.pid.kp > 0.0,
    why: |g| format!("kp (1/s²) must be > 0, got {}", g.pid.kp),
};

const KD_POSITIVE: Condition = Condition {
    fields: &["kd"],
    holds: |g| g.pid.kd > 0.0,
    why: |g| format!("kd (1/s) must be > 0, got {}", g.pid.kd),
};

const KI_BOUND: Condition = Condition {
    fields: &["ki"],
    holds: |g| g.pid.ki >= 0.0,
    why: |g| format!("ki must be ≥ 0 1/s³, got {}", number(g.pid.ki)),
};

const I_LIMIT_BOUND: Condition = Condition {
    fields: &["i_limit"],
    holds: |g| g.pid.i_limit >= 0.0,
    why: |g| {
        format!(
            "i_limit bounds |∫η1 dt| and must be ≥ 0 (rad·s or m·s), got {}",
            number(g.pid.i_limit)
        )
    },
};

const HURWITZ: Condition = Condition {
    fields: &["ki", "kp", "kd"],
    holds: |g: &ChannelGains| g.pid.kd * g.pid.kp > g.pid.ki,
    why: |g| {
        let PidGains { kp, ki, kd, .. } = g.pid;
        format!(
            "ki = {} must be below kd × kp = {} × {} = {} for the error's s³ + kd s² + kp s + ki to be stable (Routh–Hurwitz): lower ki, or raise kp or kd",
            number(ki),
            number(kd),
            number(kp),
            number(round6(kd * kp))
        )
    },
};

/// One channel's PID gains. `V`: one run's `f64`, or W runs' lanes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PidGains<V = f64> {
    /// On η1, 1/s².
    pub kp: V,
    /// On ∫η1 dt, 1/s³.
    pub ki: V,
    /// On η2 = ẏ − ẏ_d, 1/s.
    pub kd: V,
    /// The anti-windup clamp: ∫η1 dt stays within ±i_limit, channel units·s (rad·s or m·s).
    pub i_limit: V,
}

crate::lanewise!(PidGains { kp, ki, kd, i_limit });

impl<V: Real> PidGains<V> {
    /// One channel's wanted acceleration ÿ (feed-forward ÿ_d minus the PID terms) and its
    /// integrator's next value, from the integrator `integral`, the error η1, the measured rate
    /// ẏ, the reference's `[ẏ_d, ÿ_d]` and the time since the last sample `dt` (s), in each lane.
    #[inline(always)]
    pub fn wanted(&self, integral: V, eta1: V, rate: V, [rate_d, acceleration_d]: [V; 2], dt: V) -> (V, V) {
        let PidGains { kp, ki, kd, i_limit } = *self;
        let i = (integral + eta1 * dt).clamp_to(-i_limit, i_limit);
        (acceleration_d - kp * eta1 - ki * i - kd * rate + kd * rate_d, i)
    }
}

impl PidGains {
    /// The closed-loop error's triple pole at −ω, rad/s: fast against the paper's 1 rad/s
    /// references, slow against the 1 kHz control rate (ω T = 0.008).
    pub const OMEGA: f64 = 8.0;
    /// 3ω² = 192 1/s².
    pub const DEFAULT_KP: f64 = 3.0 * Self::OMEGA * Self::OMEGA;
    /// ω³ = 512 1/s³.
    pub const DEFAULT_KI: f64 = Self::OMEGA * Self::OMEGA * Self::OMEGA;
    /// 3ω = 24 1/s.
    pub const DEFAULT_KD: f64 = 3.0 * Self::OMEGA;
    /// 0.01 channel units·s: ki i_limit = 5.12, five times the paper's |δ| ≤ 1, so the integrator
    /// can take out the disturbance but not wind up further.
    pub const DEFAULT_I_LIMIT: f64 = 0.01;
}

impl Default for PidGains {
    fn default() -> Self {
        Self {
            kp: Self::DEFAULT_KP,
            ki: Self::DEFAULT_KI,
            kd: Self::DEFAULT_KD,
            i_limit: Self::DEFAULT_I_LIMIT,
        }
    }
}

/// The PID controller: on every channel,
/// u = (ÿ_d − f − kp η1 − ki I − kd (ẏ − ẏ_d)) / g, I = ∫η1 dt clamped to ±i_limit.
///
/// - Feed-forward of ÿ_d through the model's f and g, so that without disturbance and away from
///   the clamp the error obeys η̈1 = −kp η1 − ki I − kd η̇1.
/// - Derivative on the measurement: the D term is −kd ẏ with the measured rate ẏ, plus the
///   reference's own ẏ_d fed forward (kd ẏ_d); no numerical derivative of the error, so a step in
///   y_d gives no derivative kick.
/// - Anti-windup by clamping: I is integrated (explicit Euler at the control period, I +=
///   η1 (t − t_prev)) and clamped to [−i_limit, i_limit], so the integral action never exceeds
///   ki i_limit.
#[derive(Debug, Clone, PartialEq)]
pub struct PidController {
    pub gains: PerChannel<PidGains>,
    /// I per channel, and the previous sample's time (s).
    integral: PerChannel<f64>,
    last_time: Option<f64>,
}

impl PidController {
    /// A fresh controller (I = 0).
    pub fn new(gains: PerChannel<PidGains>) -> Self {
        Self {
            gains,
            integral: PerChannel::default(),
            last_time: None,
        }
    }

    /// The wanted acceleration ÿ of one channel, updating its integrator: feed-forward ÿ_d minus
    /// the PID terms.
    fn wanted(&mut self, channel: Channel, o: &Observation, dt: f64) -> f64 {
        let reference = &o.references[channel];
        let eta1 = o.state.output(channel) - reference.value;
        let rates = [reference.rate, reference.acceleration];
        let (wanted, i) = self.gains[channel].wanted(self.integral[channel], eta1, o.state.rate(channel), rates, dt);
        self.integral[channel] = i;
        wanted
    }
}

/// The integrator I = ∫η1 dt, so that windup and the clamp show.
const SIGNALS: [Signal; 1] = [Signal {
    name: "integral",
    symbol: "∫η1",
    units: PerChannel::new(["rad·s", "rad·s", "rad·s", "m·s"]),
}];

impl Controller for PidController {
    fn law(&self) -> &str {
        Pid::SPEC.name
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
            let wanted = self.wanted(channel, o, dt);
            let f = o.coefficients.drift(channel, o.state, o.omega_r);
            let g = o.coefficients.input_gain(channel, o.attitude);
            inputs.set_channel(channel, (wanted - f) / g);
            signals[channel] = [self.integral[channel], 0.0, 0.0, 0.0];
        }
        Ok(Decision {
            command: Command::Inputs(inputs),
            signals,
        })
    }
}
