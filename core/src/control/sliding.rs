//! The sliding controllers: the paper's SMC and SMC-BLF, and the boundary-layer and
//! super-twisting laws that extend them. One sliding law per channel, closing the loop through
//! each channel's f and g.

use serde::Deserialize;

use super::Law;
use super::law::{DisturbanceTerm, Errors, Gains, SlidingLaw, Surface};
use super::{Barrier, BarrierFault, Command, ControlFault, Controller, Decision, Observation, Signal};
use crate::channel::{Channel, PerChannel};
use crate::lanes::Real;
use crate::plant::{Attitude, Coefficients, Inputs, State};

/// Which equations a controller implements.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Equations {
    /// docs/model.md's corrected laws. The default.
    #[default]
    Corrected,
    /// The laws as printed, typos and all (docs/model.md items 1–4), to show what they cost. The plant
    /// stays the corrected one.
    Printed,
}

/// The paper's attitude-and-altitude controller: one sliding law, applied to four channels that
/// differ only in their f, g and gains.
#[derive(Debug, Clone, PartialEq)]
pub struct SlidingController {
    /// One of the sliding laws ([`Law::is_sliding`]).
    pub law: Law,
    /// How SMC-BLF dominates the disturbance (ignored by the others).
    pub disturbance_term: DisturbanceTerm,
    pub equations: Equations,
    pub gains: PerChannel<Gains>,
    /// Super-twisting's state: fresh (w = 0) in every new controller.
    twisting: Twisting,
}

/// Super-twisting's integral term w per channel, integrated at the control period: at each
/// sample w += −k2 sgn σ (t − t_prev) with the previous sample's σ (explicit Euler).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct Twisting {
    w: PerChannel<f64>,
    /// The previous sample's time (s) and ẇ per channel.
    previous: Option<(f64, PerChannel<f64>)>,
}

impl SlidingController {
    /// A fresh controller (super-twisting's w = 0) of sliding law `law`.
    pub fn new(law: Law, disturbance_term: DisturbanceTerm, equations: Equations, gains: PerChannel<Gains>) -> Self {
        Self {
            law,
            disturbance_term,
            equations,
            gains,
            twisting: Twisting::default(),
        }
    }

    /// The sliding law this controller applies to `channel`, with its current w.
    pub fn sliding_law(&self, channel: Channel) -> SlidingLaw {
        SlidingLaw {
            law: self.law,
            gains: self.gains[channel],
            disturbance_term: self.disturbance_term,
            signed_barrier_term: self.equations == Equations::Printed,
            twisting: self.twisting.w[channel],
        }
    }

    /// The f and g this controller believes in: the plant's own, or the printed typos.
    fn model_terms(
        &self,
        channel: Channel,
        c: &Coefficients,
        x: &State,
        attitude: &Attitude,
        omega_r: f64,
    ) -> (f64, f64) {
        let rates = [Channel::Roll, Channel::Pitch, Channel::Yaw].map(|c| x.rate(c));
        model_terms(self.law, self.equations, channel, c, rates, attitude, omega_r)
    }
}

/// The f and g of `channel` that a controller of `law` with `equations` believes in, for its
/// model's coefficients `c`, the angular rates `[φ̇, θ̇, ψ̇]` (rad/s), the attitude and Ωr (rad/s):
/// the plant's own, or the printed typos; in each lane.
#[inline(always)]
pub fn model_terms<V: Real>(
    law: Law,
    equations: Equations,
    channel: Channel,
    c: &Coefficients<V>,
    rates: [V; 3],
    attitude: &Attitude<V>,
    omega_r: V,
) -> (V, V) {
    let corrected = (
        c.lane_drift(channel, rates, omega_r),
        c.lane_input_gain(channel, attitude),
    );
    if equations == Equations::Corrected {
        return corrected;
    }
    let [_, theta_dot, psi_dot] = rates;
    // Eqs. 47 and 52 print +a2 θ̇ Ωr; eq. 54 copies the roll terms into the pitch BLF law.
    let printed_roll_drift = c.a1 * theta_dot * psi_dot - c.a2 * theta_dot * omega_r;
    match channel {
        Channel::Roll => (printed_roll_drift, corrected.1),
        // smc-blf-rate extends the BLF law, and inherits its printed typos.
        Channel::Pitch if law.has_barrier() => (printed_roll_drift, corrected.1),
        // Eqs. 4, 50 and 58 print cos ψ cos φ for the thrust projection.
        Channel::Altitude => (corrected.0, -attitude.cos_psi * attitude.cos_phi / c.mass),
        _ => corrected,
    }
}

/// The signal values a sliding law records on one channel, as its file declares them.
pub fn signal_values(
    law: &SlidingLaw,
    errors: &Errors,
    slope: &super::Slope,
    barrier: &Barrier,
) -> super::SignalValues {
    law.law.signal_values(law, errors, slope, barrier)
}

impl Controller for SlidingController {
    fn law(&self) -> &str {
        self.law.name()
    }

    fn signals(&self) -> &[Signal] {
        self.law.spec().signals
    }

    fn sliding_surface(&self) -> Option<PerChannel<Surface>> {
        Some(PerChannel::from_fn(|channel| self.sliding_law(channel).surface()))
    }

    fn reaching_bound(&self, channel: Channel, e0: &Errors, barrier: &Barrier) -> Option<f64> {
        self.sliding_law(channel).reaching_bound(e0, barrier)
    }

    fn needs_barrier(&self) -> bool {
        self.law.has_barrier()
    }

    /// The inputs for the state the controller sees, with its model's coefficients, the
    /// references, the barriers and the previous sample's Ωr (rad/s; Ωr depends on U, so using the
    /// current one would be an algebraic loop).
    fn command(&mut self, o: &Observation) -> Result<Decision, ControlFault> {
        if let Some((time, rates)) = self.twisting.previous {
            for channel in Channel::ALL {
                self.twisting.w[channel] += rates[channel] * (o.time - time);
            }
        }
        let mut rates = PerChannel::default();
        let mut inputs = Inputs::zeros();
        let mut signals = PerChannel::<[f64; super::MAX_SIGNALS]>::default();
        for channel in Channel::ALL {
            let law = self.sliding_law(channel);
            let reference = &o.references[channel];
            let x = o.state;
            let corridor = &o.corridors[channel];
            let slope = law.surface().slope(corridor);
            let errors = Errors::new(x.output(channel), x.rate(channel), reference, slope.value());
            let (f, g) = self.model_terms(channel, o.coefficients, x, o.attitude, o.omega_r);
            let barrier = &corridor.barrier;
            let input = law
                .input(&errors, &slope, f, g, reference.acceleration, barrier)
                .map_err(|outside| ControlFault::Barrier(BarrierFault { channel, outside }))?;
            inputs.set_channel(channel, input);
            signals[channel] = signal_values(&law, &errors, &slope, barrier);
            rates[channel] = law.twisting_rate(&errors);
        }
        if self.law.integrates() {
            self.twisting.previous = Some((o.time, rates));
        }
        Ok(Decision {
            command: Command::Inputs(inputs),
            signals,
        })
    }
}
