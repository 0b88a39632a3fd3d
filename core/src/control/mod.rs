//! Controllers: one sliding law per channel, closing the loop through each channel's f and g.

mod law;

pub use law::{Barrier, DisturbanceTerm, Errors, Gains, Law, OutsideBarrier, SlidingLaw, sgn};

use serde::Deserialize;

use crate::channel::{Channel, PerChannel};
use crate::model::{Attitude, Coefficients, Inputs, State};
use crate::reference::ReferenceSample;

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

/// What a controller computed for one channel at one control sample.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ChannelSignals {
    pub errors: Errors,
    /// The law's Lyapunov value V.
    pub lyapunov: f64,
    /// The channel's input (U2, U3, U4 or U1), N·m or N.
    pub input: f64,
}

/// A controller's output at one control sample.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Command {
    pub inputs: Inputs,
    pub channels: PerChannel<ChannelSignals>,
}

/// A channel's error left its barrier: the SMC-BLF law is undefined there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BarrierFault {
    pub channel: Channel,
    pub outside: OutsideBarrier,
}

/// A full attitude-and-altitude controller: one law, applied to four channels that differ only
/// in their f, g and gains.
#[derive(Debug, Clone, PartialEq)]
pub struct Controller {
    pub law: Law,
    /// How SMC-BLF dominates the disturbance (ignored by SMC).
    pub disturbance_term: DisturbanceTerm,
    pub equations: Equations,
    pub gains: PerChannel<Gains>,
}

impl Controller {
    /// The sliding law this controller applies to `channel`.
    pub fn sliding_law(&self, channel: Channel) -> SlidingLaw {
        SlidingLaw {
            law: self.law,
            gains: self.gains[channel],
            disturbance_term: self.disturbance_term,
            signed_barrier_term: self.equations == Equations::Printed,
        }
    }

    /// The inputs for the state `x` the controller sees (whose trigonometry is `attitude`), with
    /// its model's `coefficients`, the references, the barriers and the previous sample's Ωr
    /// (rad/s; Ωr depends on U, so using the current one would be an algebraic loop).
    pub fn command(
        &self,
        coefficients: &Coefficients,
        x: &State,
        attitude: &Attitude,
        references: &PerChannel<ReferenceSample>,
        barriers: &PerChannel<Barrier>,
        omega_r: f64,
    ) -> Result<Command, BarrierFault> {
        let mut command = Command::default();
        for channel in Channel::ALL {
            let law = self.sliding_law(channel);
            let reference = &references[channel];
            let errors = Errors::new(x.output(channel), x.rate(channel), reference, law.gains.c1);
            let (f, g) = self.model_terms(channel, coefficients, x, attitude, omega_r);
            let barrier = &barriers[channel];
            let input = law
                .input(&errors, f, g, reference.acceleration, barrier)
                .map_err(|outside| BarrierFault { channel, outside })?;
            command.inputs.set_channel(channel, input);
            command.channels[channel] = ChannelSignals {
                errors,
                lyapunov: law.lyapunov(&errors, barrier),
                input,
            };
        }
        Ok(command)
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
        let corrected = (c.drift(channel, x, omega_r), c.input_gain(channel, attitude));
        if self.equations == Equations::Corrected {
            return corrected;
        }
        let (theta_dot, psi_dot) = (x.rate(Channel::Pitch), x.rate(Channel::Yaw));
        // Eqs. 47 and 52 print +a2 θ̇ Ωr; eq. 54 copies the roll terms into the pitch BLF law.
        let printed_roll_drift = c.a1 * theta_dot * psi_dot - c.a2 * theta_dot * omega_r;
        match channel {
            Channel::Roll => (printed_roll_drift, corrected.1),
            Channel::Pitch if self.law == Law::SmcBlf => (printed_roll_drift, corrected.1),
            // Eqs. 4, 50 and 58 print cos ψ cos φ for the thrust projection.
            Channel::Altitude => (corrected.0, -attitude.cos_psi * attitude.cos_phi / c.mass),
            _ => corrected,
        }
    }
}
