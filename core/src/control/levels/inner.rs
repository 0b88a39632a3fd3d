//! The inner loops behind the command levels above the wrench: the run turns a rates or attitude
//! command into the wrench U1..U4 at every simulation step, as a flight controller's inner loop
//! does on its IMU at a rate above the outer loop's. Each loop asks for an angular acceleration a
//! per attitude channel and gets it through the controller's model: u = (a − f)/g, which makes it
//! exact on the model (the disturbance δ and any model mismatch are left to the outer loop).

use super::{AttitudeLoop, InnerLoop, RateLoop};
use crate::channel::Channel;
use crate::control::Command;
use crate::plant::{Attitude, Coefficients, Inputs, State};

/// Both inner loops' gains: what a run flies a rates or attitude command with.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct InnerLoops {
    pub rate: RateLoop,
    pub attitude: AttitudeLoop,
}

/// What an inner loop reads at one step: the state (the true one: the loop stands for a flight
/// controller's own, on its IMU), its trigonometry, the model and Ωr (rad/s).
#[derive(Debug, Clone, Copy)]
pub struct LoopState<'a> {
    pub state: &'a State,
    pub attitude: &'a Attitude,
    pub coefficients: &'a Coefficients,
    pub omega_r: f64,
}

impl InnerLoops {
    /// The wrench that flies `command` now, for the levels an inner loop tracks (None for the
    /// wrench and the rotor speeds, which need none).
    pub fn wrench(&self, command: &Command, now: &LoopState) -> Option<Inputs> {
        match command {
            Command::ThrustRates { thrust, rates } => Some(wrench(*thrust, rates, &self.rate, now)),
            Command::ThrustAttitude { thrust, attitude } => Some(wrench(*thrust, attitude, &self.attitude, now)),
            Command::Inputs(_) | Command::RotorSpeeds(_) => None,
        }
    }
}

/// The wrench that gives each attitude channel the acceleration `law` asks for towards its
/// `wanted` value, through the model (u = (a − f)/g), with U1 = `thrust`.
fn wrench(thrust: f64, wanted: &[f64; 3], law: &impl InnerLoop, now: &LoopState) -> Inputs {
    let mut inputs = Inputs::zeros();
    inputs.set_channel(Channel::Altitude, thrust);
    for (channel, wanted) in Channel::ATTITUDE.into_iter().zip(wanted) {
        let (x, c) = (now.state, now.coefficients);
        let a = law.acceleration(*wanted, x.output(channel), x.rate(channel));
        let f = c.drift(channel, x, now.omega_r);
        inputs.set_channel(channel, (a - f) / c.input_gain(channel, now.attitude));
    }
    inputs
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plant::Vehicle;

    /// A state spinning on every axis, where f ≠ 0 on roll, pitch and yaw.
    fn spinning() -> State {
        let mut x = State::zeros();
        x.set_output(Channel::Roll, 0.1, 0.4);
        x.set_output(Channel::Pitch, -0.2, -0.3);
        x.set_output(Channel::Yaw, 0.3, 0.5);
        x
    }

    /// The wrench `loops` fly `command` with at [`spinning`], and f and g there per channel.
    fn flown(command: Command) -> (Inputs, [f64; 3], [f64; 3]) {
        // Ix ≠ Iy, so that yaw has a drift too.
        let vehicle = Vehicle {
            iy: 8.5e-3,
            ..Vehicle::default()
        };
        let (x, c) = (spinning(), vehicle.coefficients());
        let attitude = Attitude::of(&x);
        let now = LoopState {
            state: &x,
            attitude: &attitude,
            coefficients: &c,
            omega_r: 12.0,
        };
        let u = InnerLoops::default().wrench(&command, &now).unwrap();
        let f = Channel::ATTITUDE.map(|ch| c.drift(ch, &x, 12.0));
        let g = Channel::ATTITUDE.map(|ch| c.input_gain(ch, &attitude));
        (u, f, g)
    }

    #[test]
    fn at_the_wanted_rate_the_rate_loop_only_cancels_the_drift() {
        let x = spinning();
        let rates = Channel::ATTITUDE.map(|ch| x.rate(ch));
        let (u, f, g) = flown(Command::ThrustRates { thrust: 6.0, rates });
        assert_eq!(u.thrust(), 6.0);
        for (k, channel) in Channel::ATTITUDE.into_iter().enumerate() {
            assert!(f[k] != 0.0, "{channel:?}: the test needs a drift");
            assert_eq!(u.channel(channel), -f[k] / g[k], "{channel:?}: u = −f/g");
        }
    }

    #[test]
    fn the_rate_loop_asks_k_rate_times_the_rate_error() {
        let x = spinning();
        let rates = Channel::ATTITUDE.map(|ch| x.rate(ch) + 0.1);
        let (u, f, g) = flown(Command::ThrustRates { thrust: 6.0, rates });
        for (k, channel) in Channel::ATTITUDE.into_iter().enumerate() {
            let acceleration = f[k] + g[k] * u.channel(channel);
            assert!(
                (acceleration - 50.0 * 0.1).abs() < 1e-9,
                "{channel:?}: ω̇ = {acceleration}"
            );
        }
    }

    #[test]
    fn the_wrench_and_rotor_speeds_need_no_inner_loop() {
        let (x, c) = (spinning(), Vehicle::default().coefficients());
        let attitude = Attitude::of(&x);
        let now = LoopState {
            state: &x,
            attitude: &attitude,
            coefficients: &c,
            omega_r: 0.0,
        };
        let loops = InnerLoops::default();
        assert_eq!(loops.wrench(&Command::Inputs(Inputs::zeros()), &now), None);
        assert_eq!(loops.wrench(&Command::RotorSpeeds([200.0; 4]), &now), None);
    }

    #[test]
    fn the_attitude_loop_is_a_pd_through_the_model() {
        let pd = AttitudeLoop::default();
        assert_eq!(pd.kd * pd.kd, 4.0 * pd.kp, "critically damped");
        let x = spinning();
        let wanted = [0.05, 0.0, -0.1];
        let (u, f, g) = flown(Command::ThrustAttitude {
            thrust: 6.0,
            attitude: wanted,
        });
        assert_eq!(u.thrust(), 6.0);
        for (k, channel) in Channel::ATTITUDE.into_iter().enumerate() {
            let acceleration = f[k] + g[k] * u.channel(channel);
            let expected = 400.0 * (wanted[k] - x.output(channel)) - 40.0 * x.rate(channel);
            assert!(
                (acceleration - expected).abs() < 1e-9,
                "{channel:?}: {acceleration} ≠ {expected}"
            );
        }
    }
}
