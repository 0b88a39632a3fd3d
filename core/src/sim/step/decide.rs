//! What the stepper's controllers decide at each step: a built-in law over the lanes, and at a
//! control sample its command realised by each vehicle's rotors (over the lanes where they are
//! exact, else per lane); any other controller per lane, by its own code. A lane whose command
//! leaves its barrier or is not finite stops alone.

use pulp::Simd;

use super::Stepper;
use crate::channel::{Channel, PerChannel};
use crate::control::{Command, Errors, Slope};
use crate::lanes::{Each, Gather, Lanes, MAX, Real};
use crate::plant::{Attitude, Inputs, State, input_index, lanes};

impl<S: Simd> Stepper<S> {
    /// Every running vehicle's command at the current step; one whose command fails stops here.
    #[inline(always)]
    pub fn decide(&mut self) {
        for c in 0..self.slots.len() {
            if self.slots[c].law.is_some() {
                self.decide_in_lanes(c);
            } else {
                for run in self.runs.iter_mut().filter(|run| !run.done && run.flies(c)) {
                    run.decide_alone(c);
                }
            }
        }
    }

    /// At a control sample, controller `c`'s command from its law in lanes, realised by its
    /// rotors (after its safety filter, per lane); in a recording, its signals, level command and
    /// rotors into the frames.
    #[inline(always)]
    fn decide_in_lanes(&mut self, c: usize) {
        let simd = self.simd;
        let runs = &self.runs;
        let sampling: [bool; MAX] = std::array::from_fn(|lane| {
            (runs.get(lane)).is_some_and(|run| !run.done && run.flies(c) && run.is_control_sample())
        });
        if !sampling.iter().any(|s| *s) {
            self.report(c);
            return;
        }
        let (x, attitude) = self.seen(c);
        let runs = &self.runs;
        let time = f64::gather(simd, |lane| runs[lane].frame.time);
        let sampled = bool::gather(simd, |lane| sampling[lane]);
        let slot = &mut self.slots[c];
        let Some(law) = &mut slot.law else { return };
        law.begin(time, sampled);
        let controller_omega_r = match &slot.exact {
            Some(exact) => exact.controller_omega_r,
            None => f64::gather(simd, |lane| runs[lane].vehicles[c].rotors.controller_omega_r),
        };
        let guided = slot.guidance.is_some();
        let zero = time.splat(0.0);
        let rates = [Channel::Roll, Channel::Pitch, Channel::Yaw].map(|ch| lanes::output(&x, ch)[1]);
        let mut commands = [zero; 4];
        let none = Errors {
            eta1: zero,
            eta2: zero,
            sigma: zero,
        };
        let mut errors = PerChannel::from_fn(|_| none);
        let mut slopes = PerChannel::from_fn(|_| Slope {
            c1: zero,
            compensation: zero,
            rate: zero,
        });
        let mut outside = PerChannel::from_fn(|_| zero.less_than(zero));
        // The lanes whose command is sound: inside every barrier, and finite.
        let mut sound = sampled;
        let infinite = zero.splat(f64::INFINITY);
        for channel in Channel::ALL {
            let now = &self.channels.now[channel];
            let mut reference = now.reference;
            if guided && matches!(channel, Channel::Roll | Channel::Pitch) {
                // Under `[position]`, roll and pitch follow each vehicle's own tilt references.
                reference = <[f64; 3]>::gather(simd, |lane| {
                    let r = runs[lane].frame.reference(c, channel);
                    [r.value, r.rate, r.acceleration]
                });
            }
            let output = lanes::output(&x, channel);
            let input = law.input(
                channel,
                output,
                [rates, reference],
                &attitude,
                controller_omega_r,
                now,
                sampled,
            );
            commands[input_index(channel)] = input.u;
            (errors[channel], slopes[channel], outside[channel]) = (input.errors, input.slope, input.outside);
            sound = sound & input.u.abs().less_than(infinite) & !input.outside;
        }
        law.end(time, sampled, &errors);
        let exact = slot.exact.is_some();
        if let Some(exact) = &mut slot.exact {
            exact.apply(sound, commands);
        }
        let sound = bool::scatter::<S>(&sound);
        // The lanes the exact rotors took need nothing per lane; the others' commands are
        // realised (or found unsound) per lane.
        let alone: [bool; MAX] = std::array::from_fn(|lane| sampling[lane] && !(exact && sound[lane]));
        if alone.iter().any(|a| *a) {
            let each = Each::<[f64; 4], S>::new(&commands);
            let eta1 = errors.map(|e| e.eta1);
            let eta1 = Each::<PerChannel<f64>, S>::new(&eta1);
            let outside = Each::<PerChannel<bool>, S>::new(&outside);
            let seen = Each::<Attitude, S>::new(&attitude);
            for (lane, run) in self.runs.iter_mut().enumerate().filter(|(lane, _)| alone[*lane]) {
                let [u1, u2, u3, u4] = each.get(lane);
                let command = Inputs::new(u1, u2, u3, u4);
                let seen = seen.get(lane);
                let (eta1, outside) = (eta1.get(lane), outside.get(lane));
                let flown = run.fly(c, |vehicle, plant, frame, sample| {
                    vehicle.fly_inputs(plant, frame, sample, &seen, eta1, outside, &command)
                });
                let frame = &mut run.frame.controllers[c];
                if let Err(fault) = flown {
                    frame.state = State::from_array(<[f64; 12]>::lane::<S>(&slot.states, lane));
                    run.stop(c, fault);
                } else if self.frames {
                    frame.level_command = Command::Inputs(command);
                }
            }
        }
        if self.frames {
            self.record_signals(c, &errors, &slopes, &sampling);
            self.report(c);
        }
    }

    /// Controller `c`'s signals at this sample into the frames of the lanes `sampling`, from its
    /// law's errors and slopes there (a recording's).
    fn record_signals(
        &mut self,
        c: usize,
        errors: &PerChannel<Errors<Lanes<S>>>,
        slopes: &PerChannel<Slope<Lanes<S>>>,
        sampling: &[bool; MAX],
    ) {
        let Some(law) = &self.slots[c].law else { return };
        for (lane, run) in self.runs.iter_mut().enumerate().filter(|(lane, _)| sampling[*lane]) {
            let frame = &mut run.frame;
            if !frame.controllers[c].active {
                continue;
            }
            for channel in Channel::ALL {
                let e = Errors::lane::<S>(&errors[channel], lane);
                let slope = Slope::lane::<S>(&slopes[channel], lane);
                let barrier = &frame.corridors[channel].barrier;
                frame.controllers[c].signals[channel] = law.law.signals(lane, channel, &e, &slope, barrier);
            }
        }
    }

    /// Controller `c`'s rotors now into the running vehicles' frames (a recording's).
    fn report(&mut self, c: usize) {
        if !self.frames {
            return;
        }
        for run in self.runs.iter_mut().filter(|run| !run.done && run.flies(c)) {
            run.vehicles[c].report(&run.plant, &mut run.frame.controllers[c]);
        }
    }
}
