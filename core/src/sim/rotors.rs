//! A vehicle's rotors over a run: the speeds commanded within their limits, the speeds now, and,
//! where the plant's input is exactly the command (the controller's model is the plant and the
//! rotors are ideal), the input held over each step. Shared by a run alone and by runs in lanes,
//! so that both realise a command the same way.

use super::VehicleFrame;
use crate::motors::Motors;
use crate::plant::{Inputs, RotorSpeeds, Vehicle};

#[derive(Debug, Clone, Copy)]
pub(crate) struct Rotors {
    /// This vehicle's rotors: the scenario's, or ideal ones for a controller that flies the
    /// paper's ideal vehicle.
    pub motors: Motors,
    /// The input held over the current step, and its Ωr (exact runs).
    pub applied: Inputs,
    pub omega_r: f64,
    /// The rotor speeds last commanded, within the limits (rad/s), and the Ωr the controller
    /// computes from them for its next sample.
    pub commanded: [f64; 4],
    pub controller_omega_r: f64,
    /// The rotor speeds now, rad/s.
    pub actual: [f64; 4],
    /// The lag's decay e^(−t/τ_m) over a step's start, middle and end, and the step (s) it is
    /// for: the same every step, and an exponential costs more than the rest of the rotors.
    decay: ([f64; 3], f64),
}

impl Rotors {
    pub fn new(motors: Motors) -> Self {
        Self {
            motors,
            applied: Inputs::zeros(),
            omega_r: 0.0,
            commanded: [0.0; 4],
            controller_omega_r: 0.0,
            actual: [f64::NAN; 4],
            decay: ([1.0; 3], f64::NAN),
        }
    }

    /// The rotor speeds that realise `inputs` through the controller's `model`, within the
    /// limits, held until the next sample; with `exact`, the input the plant feels (`plant`'s
    /// mixer of the speeds where a rotor was clamped).
    #[inline(always)]
    pub fn apply(&mut self, model: &Vehicle, plant: &Vehicle, exact: bool, inputs: &Inputs, frame: &mut VehicleFrame) {
        let rotors = model.rotor_speeds(inputs);
        frame.clamped = rotors.clamped;
        self.limit(&rotors, frame);
        if exact {
            let applied = if rotors.clamped == 0 {
                *inputs
            } else {
                plant.inputs_from_rotor_speeds(&rotors.speeds)
            };
            self.hold(applied, &rotors);
        }
    }

    /// Rotor speeds commanded straight, within the limits, held until the next sample; the
    /// wrench they stand for through the controller's `model` (and, with `exact`, the input the
    /// plant feels from them).
    pub fn spin(
        &mut self,
        model: &Vehicle,
        plant: &Vehicle,
        exact: bool,
        speeds: &[f64; 4],
        frame: &mut VehicleFrame,
    ) -> Inputs {
        frame.clamped = 0;
        let limited = self.limit(
            &RotorSpeeds {
                speeds: *speeds,
                clamped: 0,
            },
            frame,
        );
        if exact {
            self.hold(plant.inputs_from_rotor_speeds(&limited.speeds), &limited);
        }
        model.inputs_from_rotor_speeds(&limited.speeds)
    }

    /// The exact path: the plant feels `applied` over the coming steps, from rotors at `speeds`.
    fn hold(&mut self, applied: Inputs, speeds: &RotorSpeeds) {
        self.applied = applied;
        self.omega_r = speeds.residual();
        self.actual = speeds.speeds;
    }

    /// Command `rotors` within the limits (marking the rotors that saturate) and return what
    /// was commanded.
    pub fn limit(&mut self, rotors: &RotorSpeeds, frame: &mut VehicleFrame) -> RotorSpeeds {
        let mut limited = *rotors;
        for k in 0..4 {
            let (speed, clipped) = self.motors.clip(rotors.speeds[k]);
            limited.speeds[k] = speed;
            frame.saturated[k] = clipped || (rotors.speeds[k] == 0.0 && rotors.clamped > 0);
        }
        self.commanded = limited.speeds;
        self.controller_omega_r = limited.residual();
        if self.actual[0].is_nan() {
            // The rotors start spun up to the first command.
            self.actual = limited.speeds;
        }
        limited
    }

    /// The input and its Ωr at the step's start, middle and end for the plant `plant`: the held
    /// input where it is `exact`, else what the rotors give over the step (`noise` their speeds'
    /// noise held over it).
    #[inline(always)]
    pub fn held(&mut self, exact: bool, plant: &Vehicle, dt: f64, noise: &[f64; 4]) -> [(Inputs, f64); 3] {
        if exact {
            [(self.applied, self.omega_r); 3]
        } else {
            self.felt(plant, dt, noise)
        }
    }

    /// What the plant feels of rotors that are not ideal over the step, at its start, middle and
    /// end, and the speeds they reach at its end. Under a held command the lag
    /// Ω̇ = (Ω_cmd − Ω)/τ_m has an exact solution, so the rotors need no integration (and no
    /// step limit).
    fn felt(&mut self, plant: &Vehicle, dt: f64, noise: &[f64; 4]) -> [(Inputs, f64); 3] {
        let (commanded, start, tau) = (self.commanded, self.actual, self.motors.time_constant);
        if self.decay.1.to_bits() != dt.to_bits() {
            let decay = |elapsed: f64| if tau > 0.0 { (-elapsed / tau).exp() } else { 0.0 };
            self.decay = ([decay(0.0), decay(0.5 * dt), decay(dt)], dt);
        }
        let at = |decay: f64| -> [f64; 4] { std::array::from_fn(|k| commanded[k] + (start[k] - commanded[k]) * decay) };
        let speeds = self.decay.0.map(at);
        self.actual = speeds[2];
        let noisy = self.motors.noise > 0.0;
        // The speed, with its noise, within the rotors' limits.
        speeds.map(|w| {
            let speeds = std::array::from_fn(|k| {
                if noisy {
                    self.motors.clip(w[k] + noise[k]).0
                } else {
                    w[k]
                }
            });
            let rotors = RotorSpeeds { speeds, clamped: 0 };
            (plant.inputs_from_rotor_speeds(&rotors.speeds), rotors.residual())
        })
    }

    /// The speeds, the input the rotors realise now, into the vehicle's frame.
    pub fn report(&self, plant: &Vehicle, exact: bool, frame: &mut VehicleFrame) {
        frame.rotor_speeds = self.commanded;
        frame.actual_rotor_speeds = self.actual;
        frame.realised = if exact {
            self.applied
        } else {
            plant.inputs_from_rotor_speeds(&self.actual)
        };
    }
}
