//! What the runs in a group sense at each step: their channels, their vehicles' checks and
//! attitudes over the lanes, and what their controllers see.

use pulp::Simd;

use super::channels::Channels;
use super::group::Group;
use super::vectors::{MAX, gather, lanes_set, scatter, states_of};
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
        states: &[[S::f64s; 12]],
        attitudes: &mut [Attitude<S::f64s>],
    ) {
        self.sample_channels(simd, channels);
        for run in self.runs.iter_mut().filter(|run| !run.done) {
            run.frame.faults.clear();
            let sample = run.is_control_sample();
            run.offsets = run.sensors.as_mut().filter(|_| sample).map(Sensors::draw);
        }
        let (limit, flip) = (simd.splat_f64s(DIVERGENCE_LIMIT), simd.splat_f64s(FLIP_TILT_COS));
        for (c, (x, attitude)) in states.iter().zip(attitudes.iter_mut()).enumerate() {
            *attitude = Attitude::from_angles(simd, lanes::angles(x));
            let tilt_cos = simd.mul_f64s(attitude.cos_phi, attitude.cos_theta);
            // `check`'s happy path in each lane: every component within the limit (NaN is
            // not), and not flipped; a lane that fails it is checked alone for its cause.
            let mut sound = simd.not_m64s(simd.less_than_f64s(tilt_cos, flip));
            for v in x {
                sound = simd.and_m64s(sound, simd.less_than_or_equal_f64s(simd.abs_f64s(*v), limit));
            }
            let sound = lanes_set(simd, sound);
            let sensing = self
                .runs
                .iter()
                .any(|run| run.sensors.is_some() && run.vehicles[c].sensed);
            let unsound = self.runs.iter().zip(sound).any(|(run, sound)| !sound && !run.done);
            let each = (sensing || unsound).then(|| states_of::<S>(x));
            let tilt_cos = scatter::<S>(tilt_cos);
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
        c: usize,
        x: &[S::f64s; 12],
        attitude: &Attitude<S::f64s>,
    ) -> ([S::f64s; 12], Attitude<S::f64s>) {
        if self.runs.iter().all(|run| run.vehicles[c].seen.is_none()) {
            return (*x, *attitude);
        }
        let part = |v: S::f64s| scatter::<S>(v);
        let (sp, cp, st, ct, ss, cs) = (
            part(attitude.sin_phi),
            part(attitude.cos_phi),
            part(attitude.sin_theta),
            part(attitude.cos_theta),
            part(attitude.sin_psi),
            part(attitude.cos_psi),
        );
        let truths = states_of::<S>(x);
        let mut states = [State::zeros(); MAX];
        let mut attitudes = [(0.0, 0.0, 0.0, 0.0, 0.0, 0.0); MAX];
        for (lane, run) in self.runs.iter().enumerate() {
            let truth = Attitude {
                sin_phi: sp[lane],
                cos_phi: cp[lane],
                sin_theta: st[lane],
                cos_theta: ct[lane],
                sin_psi: ss[lane],
                cos_psi: cs[lane],
            };
            let (x, a) = run.vehicles[c].seen.unwrap_or((truths[lane], truth));
            states[lane] = x;
            attitudes[lane] = (a.sin_phi, a.cos_phi, a.sin_theta, a.cos_theta, a.sin_psi, a.cos_psi);
        }
        let seen = Attitude {
            sin_phi: gather::<S>(|l| attitudes[l].0),
            cos_phi: gather::<S>(|l| attitudes[l].1),
            sin_theta: gather::<S>(|l| attitudes[l].2),
            cos_theta: gather::<S>(|l| attitudes[l].3),
            sin_psi: gather::<S>(|l| attitudes[l].4),
            cos_psi: gather::<S>(|l| attitudes[l].5),
        };
        (Self::lanes_of::<S>(&states), seen)
    }
}
