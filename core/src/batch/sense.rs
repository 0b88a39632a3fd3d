//! What the runs in a group sense at each step: their channels, their vehicles' checks and
//! attitudes over the lanes, and what their controllers see.

use pulp::Simd;

use super::channels::Channels;
use super::group::Group;
use super::vectors::{States, lanes_of, states_of};
use crate::lanes::{Gather, Lanes, MAX, Real};
use crate::plant::{Attitude, State, lanes};
use crate::sensors::Sensors;
use crate::sim::{DIVERGENCE_LIMIT, FLIP_TILT_COS, check, see};

impl Group {
    /// The channels now ([`Group::sample_channels`]), and at a control sample the sensors' draw;
    /// each running vehicle's checks and attitude in lanes, and at a sample what its controller
    /// sees.
    #[inline(always)]
    pub fn sense<S: Simd>(
        &mut self,
        simd: S,
        channels: &mut Channels<S>,
        states: &[States<S>],
        attitudes: &mut [Attitude<Lanes<S>>],
    ) {
        self.sample_channels(simd, channels);
        for run in self.runs.iter_mut().filter(|run| !run.done) {
            run.frame.faults.clear();
            let sample = run.is_control_sample();
            run.offsets = run.sensors.as_mut().filter(|_| sample).map(Sensors::draw);
        }
        let (limit, flip) = (
            Lanes::splat_in(simd, DIVERGENCE_LIMIT),
            Lanes::splat_in(simd, FLIP_TILT_COS),
        );
        for (c, (x, attitude)) in states.iter().zip(attitudes.iter_mut()).enumerate() {
            *attitude = Attitude::from_angles(lanes::angles(x));
            let tilt_cos = attitude.cos_phi * attitude.cos_theta;
            // `check`'s happy path in each lane: every component within the limit (NaN is
            // not), and not flipped; a lane that fails it is checked alone for its cause.
            let mut sound = !tilt_cos.less_than(flip);
            for v in x {
                sound = sound & v.abs().less_or_equal(limit);
            }
            let sound = bool::scatter::<S>(&sound);
            let sensing = self
                .runs
                .iter()
                .any(|run| run.sensors.is_some() && run.vehicles[c].sensed);
            let unsound = self.runs.iter().zip(sound).any(|(run, sound)| !sound && !run.done);
            let each = (sensing || unsound).then(|| states_of::<S>(x));
            let tilt_cos = f64::scatter::<S>(&tilt_cos);
            for (lane, run) in self.runs.iter_mut().enumerate().filter(|(_, run)| !run.done) {
                if !run.flies(c) {
                    continue;
                }
                if let Some(each) = &each {
                    let x = each[lane];
                    if !sound[lane] {
                        run.frame.controllers[c].state = x;
                        if let Err(fault) = check(&x, tilt_cos[lane]) {
                            run.stop(c, fault);
                            continue;
                        }
                    }
                    let sample = run.is_control_sample();
                    let vehicle = &mut run.vehicles[c];
                    if let Some(sensors) = run.sensors.as_ref().filter(|_| vehicle.sensed && sample) {
                        let offsets = run.offsets.as_ref().map(|o| (sensors, o));
                        vehicle.seen = see(&x, offsets, &mut vehicle.history, &mut run.frame.controllers[c]);
                    }
                }
            }
        }
    }

    /// What controller `c` sees, in lanes: each lane's true state `x` and `attitude`, or what
    /// its sensors read at the last sample.
    #[inline(always)]
    pub fn seen<S: Simd>(
        &self,
        simd: S,
        c: usize,
        x: &States<S>,
        attitude: &Attitude<Lanes<S>>,
    ) -> (States<S>, Attitude<Lanes<S>>) {
        if self.runs.iter().all(|run| run.vehicles[c].seen.is_none()) {
            return (*x, *attitude);
        }
        let truths = states_of::<S>(x);
        let true_attitudes = Attitude::scatter::<S>(attitude);
        let mut states = [State::zeros(); MAX];
        let mut attitudes = true_attitudes;
        for (lane, run) in self.runs.iter().enumerate() {
            (states[lane], attitudes[lane]) = run.vehicles[c].seen.unwrap_or((truths[lane], true_attitudes[lane]));
        }
        (lanes_of(simd, &states), Attitude::gather(simd, |lane| attitudes[lane]))
    }
}
