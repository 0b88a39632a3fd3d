//! What the controllers of a group's runs decide at each step: each law over the lanes, and at
//! a control sample the command realised by each vehicle's rotors (over the lanes where they are
//! exact, else per run); a lane whose command leaves its barrier or is not finite stops alone.

use pulp::Simd;

use super::channels::Channels;
use super::group::{Controller, Group};
use super::rotors::ExactRotors;
use super::vectors::{States, states_of};
use crate::channel::{Channel, PerChannel};
use crate::control::{Barrier, Errors};
use crate::lanes::{Gather, Lanes, MAX, Real};
use crate::plant::{Attitude, Inputs, input_index, lanes};

impl Group {
    /// At a control sample, each running vehicle's command from its law, in lanes, realised by
    /// its rotors (their speeds are not reported into the frames: only a recording shows them).
    #[inline(always)]
    pub fn decide<S: Simd>(
        &mut self,
        simd: S,
        channels: &Channels<S>,
        controllers: &[Controller<S>],
        rotors: &mut [Option<ExactRotors<S>>],
        states: &[States<S>],
        attitudes: &[Attitude<Lanes<S>>],
    ) {
        let zero = Lanes::splat_in(simd, 0.0);
        for (c, ((controller, x), attitude)) in controllers.iter().zip(states).zip(attitudes).enumerate() {
            let truth = x;
            let (x, attitude) = self.seen(simd, c, x, attitude);
            let runs = &self.runs;
            let controller_omega_r = match &rotors[c] {
                Some(exact) => exact.controller_omega_r,
                None => f64::gather(simd, |lane| runs[lane].vehicles[c].rotors.controller_omega_r),
            };
            let rates = [Channel::Roll, Channel::Pitch, Channel::Yaw].map(|ch| lanes::output(&x, ch)[1]);
            let mut commands = [zero; 4];
            let mut eta1 = PerChannel::from_fn(|_| zero);
            let mut outside = PerChannel::from_fn(|_| zero.less_than(zero));
            let sampling: [bool; MAX] = std::array::from_fn(|lane| {
                (runs.get(lane)).is_some_and(|run| !run.done && run.flies(c) && run.is_control_sample())
            });
            // The lanes whose command is sound: inside every barrier, and finite.
            let mut sound = bool::gather(simd, |lane| sampling[lane]);
            let infinite = zero.splat(f64::INFINITY);
            for channel in Channel::ALL {
                let law = &controller.laws[channel];
                let now = &channels.now[channel];
                let [value, rate, acceleration] = now.reference;
                let barrier = Barrier {
                    below: now.below,
                    above: now.above,
                };
                let slope = controller.slope(channel);
                let e = Errors::lanes(lanes::output(&x, channel), [value, rate], slope.lane_value());
                let f = controller.model.lane_drift(channel, rates, controller_omega_r);
                let g = controller.model.lane_input_gain(channel, &attitude);
                let (u, out) = law.lane_input(&e, &slope, [f, g, acceleration], &barrier);
                commands[input_index(channel)] = u;
                (eta1[channel], outside[channel]) = (e.eta1, out);
                sound = sound & u.abs().less_than(infinite) & !out;
            }
            let exact = rotors[c].is_some();
            if let Some(exact) = &mut rotors[c] {
                exact.apply(sound, commands);
            }
            let sound = bool::scatter::<S>(&sound);
            // The lanes the exact rotors took need nothing per run; the others' commands are
            // realised (or found unsound) per run.
            let alone: [bool; MAX] = std::array::from_fn(|lane| sampling[lane] && !(exact && sound[lane]));
            if !alone.iter().any(|a| *a) {
                continue;
            }
            let each = <[f64; 4]>::scatter::<S>(&commands);
            // η1 and the channels outside their barrier, for the faults' causes.
            let errors = PerChannel::<f64>::scatter::<S>(&eta1);
            let outside = PerChannel::<bool>::scatter::<S>(&outside);
            for (lane, run) in self.runs.iter_mut().enumerate().filter(|(lane, _)| alone[*lane]) {
                let [u1, u2, u3, u4] = each[lane];
                let command = Inputs::new(u1, u2, u3, u4);
                if let Err(fault) = run.command(c, errors[lane], outside[lane], &command) {
                    run.frame.controllers[c].state = states_of::<S>(truth)[lane];
                    run.stop(c, fault);
                }
            }
        }
    }
}
