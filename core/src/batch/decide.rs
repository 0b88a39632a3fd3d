//! What the controllers of a group's runs decide at each step: each law over the lanes, and at
//! a control sample the command realised by each vehicle's rotors (over the lanes where they are
//! exact, else per run); a lane whose command leaves its barrier or is not finite stops alone.

use pulp::Simd;

use super::channels::Channels;
use super::group::{Controller, Group};
use super::rotors::ExactRotors;
use super::vectors::{MAX, gather, lanes_set, mask, scatter, states_of};
use crate::channel::{Channel, PerChannel};
use crate::control::{Barrier, Errors};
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
        rotors: &mut [Option<ExactRotors<S::f64s>>],
        states: &[[S::f64s; 12]],
        attitudes: &[Attitude<S::f64s>],
    ) {
        let zero = simd.splat_f64s(0.0);
        for (c, ((controller, x), attitude)) in controllers.iter().zip(states).zip(attitudes).enumerate() {
            let truth = x;
            let (x, attitude) = self.seen::<S>(c, x, attitude);
            let runs = &self.runs;
            let controller_omega_r = match &rotors[c] {
                Some(exact) => exact.controller_omega_r,
                None => gather::<S>(|lane| runs[lane].vehicles[c].rotors.controller_omega_r),
            };
            let rates = [Channel::Roll, Channel::Pitch, Channel::Yaw].map(|ch| lanes::output(&x, ch)[1]);
            let mut commands = [zero; 4];
            let mut eta1 = [zero; 4];
            let mut outs = [simd.less_than_f64s(zero, zero); 4];
            let sampling: [bool; MAX] = std::array::from_fn(|lane| {
                (runs.get(lane)).is_some_and(|run| !run.done && run.flies(c) && run.is_control_sample())
            });
            // The lanes whose command is sound: inside every barrier, and finite.
            let mut sound = mask::<S>(simd, &sampling);
            let infinite = simd.splat_f64s(f64::INFINITY);
            for (i, channel) in Channel::ALL.into_iter().enumerate() {
                let law = &controller.laws[channel];
                let now = &channels.now[channel];
                let [value, rate, acceleration] = now.reference;
                let barrier = Barrier {
                    below: now.below,
                    above: now.above,
                };
                let slope = controller.slope(simd, channel);
                let e = Errors::lanes(simd, lanes::output(&x, channel), [value, rate], slope.lane_value(simd));
                let f = controller.model.lane_drift(simd, channel, rates, controller_omega_r);
                let g = controller.model.lane_input_gain(simd, channel, &attitude);
                let (u, out) = law.lane_input(simd, &e, &slope, [f, g, acceleration], &barrier);
                commands[input_index(channel)] = u;
                (eta1[i], outs[i]) = (e.eta1, out);
                let finite = simd.less_than_f64s(simd.abs_f64s(u), infinite);
                sound = simd.and_m64s(sound, simd.and_m64s(finite, simd.not_m64s(out)));
            }
            let exact = rotors[c].is_some();
            if let Some(exact) = &mut rotors[c] {
                exact.apply(simd, sound, commands);
            }
            let sound = lanes_set(simd, sound);
            // The lanes the exact rotors took need nothing per run; the others' commands are
            // realised (or found unsound) per run.
            let alone: [bool; MAX] = std::array::from_fn(|lane| sampling[lane] && !(exact && sound[lane]));
            if !alone.iter().any(|a| *a) {
                continue;
            }
            let mut each = [[0.0; MAX]; 4];
            for (each, command) in each.iter_mut().zip(commands) {
                *each = scatter::<S>(command);
            }
            // η1 and the channels outside their barrier, for the faults' causes.
            let mut errors = PerChannel::<[f64; MAX]>::default();
            let mut outside = PerChannel::<[bool; MAX]>::default();
            for (i, channel) in Channel::ALL.into_iter().enumerate() {
                errors[channel] = scatter::<S>(eta1[i]);
                outside[channel] = lanes_set(simd, outs[i]);
            }
            for (lane, run) in self.runs.iter_mut().enumerate().filter(|(lane, _)| alone[*lane]) {
                let command = Inputs::new(each[0][lane], each[1][lane], each[2][lane], each[3][lane]);
                if let Err(fault) = run.command(c, errors.map(|e| e[lane]), outside.map(|o| o[lane]), &command) {
                    run.frame.controllers[c].state = states_of::<S>(truth)[lane];
                    run.stop(c, fault);
                }
            }
        }
    }
}
