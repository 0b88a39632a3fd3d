//! Controllers: one sliding law per channel, closing the loop through each channel's f and g.

mod law;

pub use law::{DisturbanceTerm, Errors, Gains, Law, OutsideBarrier, SlidingLaw, sgn};

use serde::Deserialize;

use crate::channel::{Attitude, Channel};
use crate::model::{Coefficients, Inputs, State};
use crate::reference::ReferenceSample;

/// Which equations a controller implements.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Equations {
    /// MODEL.md's corrected laws. The default.
    #[default]
    Corrected,
    /// The laws as printed, typos and all (MODEL.md items 1–4), to show what they cost. The plant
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
    /// `[U1, U2, U3, U4]`.
    pub inputs: Inputs,
    /// Per channel, in [`Channel::ALL`] order.
    pub channels: [ChannelSignals; 4],
}

/// A channel's error left its barrier: the SMC-BLF law is undefined there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BarrierFault {
    pub channel: Channel,
    pub outside: OutsideBarrier,
}

/// A full attitude-and-altitude controller: four sliding laws.
#[derive(Debug, Clone, PartialEq)]
pub struct Controller {
    /// Per channel, in [`Channel::ALL`] order.
    pub laws: [SlidingLaw; 4],
    pub equations: Equations,
}

impl Controller {
    /// The inputs for plant state `x` (whose trigonometry is `attitude`), references per channel and the previous sample's Ωr
    /// (rad/s; Ωr depends on U, so using the current one would be an algebraic loop).
    pub fn command(
        &self,
        coefficients: &Coefficients,
        x: &State,
        attitude: &Attitude,
        references: &[ReferenceSample; 4],
        omega_r: f64,
    ) -> Result<Command, BarrierFault> {
        let mut command = Command::default();
        for channel in Channel::ALL {
            let k = channel as usize;
            let law = &self.laws[k];
            let (y, y_rate) = channel.output(x);
            let errors = Errors::new(y, y_rate, &references[k], law.gains.c1);
            let (f, g) = self.model_terms(channel, coefficients, x, attitude, omega_r);
            let input = law
                .input(&errors, f, g, references[k].acceleration)
                .map_err(|outside| BarrierFault { channel, outside })?;
            command.inputs[channel.input_index()] = input;
            command.channels[k] = ChannelSignals {
                errors,
                lyapunov: law.lyapunov(&errors),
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
        let corrected = (channel.drift(c, x, omega_r), channel.input_gain(c, attitude));
        if self.equations == Equations::Corrected {
            return corrected;
        }
        let (theta_dot, psi_dot) = (x[3], x[5]);
        // Eqs. 47 and 52 print +a2 θ̇ Ωr; eq. 54 copies the roll terms into the pitch BLF law.
        let printed_roll_drift = c.a1 * theta_dot * psi_dot - c.a2 * theta_dot * omega_r;
        match channel {
            Channel::Roll => (printed_roll_drift, corrected.1),
            Channel::Pitch if self.laws[channel as usize].law == Law::SmcBlf => (printed_roll_drift, corrected.1),
            // Eqs. 4, 50 and 58 print cos ψ cos φ for the thrust projection.
            Channel::Altitude => (corrected.0, -attitude.cos_psi * attitude.cos_phi / c.mass),
            _ => corrected,
        }
    }
}
