//! What the stepper's runs sense at each step: their trajectories and channels, their vehicles'
//! checks, attitudes and position loops over the lanes, and, per lane, what each controller sees.

use pulp::Simd;

use super::Stepper;
use super::vectors::States;
use crate::lanes::{Each, Gather, Lanes, MAX, Real};
use crate::plant::{Attitude, State, lanes};
use crate::sensors::Sensors;
use crate::sim::{DIVERGENCE_LIMIT, FLIP_TILT_COS, check};

impl<S: Simd> Stepper<S> {
    /// The trajectories, channels and (in a recording) disturbances now, and at a control sample
    /// the sensors' draw; each running vehicle's checks and attitude in lanes; per lane where a
    /// controller, a position loop or a recording needs it, each vehicle's state, its position
    /// loop, and at a sample what its controller sees. A vehicle whose state is out of bounds
    /// stops here.
    #[inline(always)]
    pub fn sense(&mut self) {
        for run in self.runs.iter_mut().filter(|run| !run.done) {
            let t = run.frame.time;
            run.frame.trajectory = run.trajectory.as_ref().map(|p| p.sample(t));
            run.frame.faults.clear();
            let sample = run.is_control_sample();
            run.offsets = run.sensors.as_mut().filter(|_| sample).map(Sensors::draw);
        }
        self.sample_channels();
        if self.frames {
            self.report_disturbance();
        }
        let refresh = self.refresh;
        let simd = self.simd;
        let (limit, flip) = (
            Lanes::splat_in(simd, DIVERGENCE_LIMIT),
            Lanes::splat_in(simd, FLIP_TILT_COS),
        );
        for (c, slot) in self.slots.iter_mut().enumerate() {
            let x = &slot.states;
            slot.attitude = Attitude::from_angles(lanes::angles(x));
            if let Some(guidance) = &mut slot.guidance {
                let runs = &self.runs;
                let sampling: [bool; MAX] = std::array::from_fn(|lane| {
                    (runs.get(lane))
                        .is_some_and(|run| !run.done && run.is_control_sample() && run.frame.trajectory.is_some())
                });
                if sampling.iter().any(|s| *s) {
                    let path = <[[f64; 3]; 3]>::gather(simd, |lane| {
                        (runs[lane].frame.trajectory)
                            .map_or([[0.0; 3]; 3], |p| p.map(|r| [r.value, r.rate, r.acceleration]))
                    });
                    let sampled = bool::gather(simd, |lane| sampling[lane]);
                    guidance.steer(sampled, x, &slot.attitude, &path);
                }
            }
            let tilt_cos = slot.attitude.cos_phi * slot.attitude.cos_theta;
            // `check`'s happy path in each lane: every component within the limit (NaN is
            // not), and not flipped; a lane that fails it is checked alone for its cause.
            let mut sound = !tilt_cos.less_than(flip);
            for v in x {
                sound = sound & v.abs().less_or_equal(limit);
            }
            let sound = bool::scatter::<S>(&sound);
            let sensing = (self.runs.iter()).any(|run| run.sensors.is_some() && run.vehicles[c].sensed);
            let unsound = self.runs.iter().zip(sound).any(|(run, sound)| !sound && !run.done);
            if !(refresh || sensing || unsound || slot.guidance.is_some()) {
                continue;
            }
            let each = Each::<[f64; 12], S>::new(x);
            let attitudes = Each::<Attitude, S>::new(&slot.attitude);
            let tilt_cos = Each::<f64, S>::new(&tilt_cos);
            for (lane, run) in self.runs.iter_mut().enumerate().filter(|(_, run)| !run.done) {
                if !run.flies(c) {
                    continue;
                }
                let x = State::from_array(each.get(lane));
                run.frame.controllers[c].state = x;
                if !sound[lane]
                    && let Err(fault) = check(&x, tilt_cos.get(lane))
                {
                    run.stop(c, fault);
                    continue;
                }
                let sample = run.is_control_sample();
                let sensors = run.sensors.as_ref().zip(run.offsets.as_ref());
                let frame = &mut run.frame.controllers[c];
                if let Some(guidance) = slot.guidance.as_ref().filter(|g| g.guided[lane]) {
                    frame.tilt = Some(guidance.references(lane));
                }
                run.vehicles[c].sense(&x, attitudes.get(lane), frame, sample, sensors);
            }
        }
    }

    /// What controller `c` sees, in lanes: each lane's true state and attitude, or what its
    /// sensors read at the last sample and its attitude.
    #[inline(always)]
    pub fn seen(&self, c: usize) -> (States<S>, Attitude<Lanes<S>>) {
        let slot = &self.slots[c];
        if self.runs.iter().all(|run| run.vehicles[c].seen.is_none()) {
            return (slot.states, slot.attitude);
        }
        let truths = Each::<[f64; 12], S>::new(&slot.states);
        let runs = &self.runs;
        let states = <[f64; 12]>::gather(self.simd, |lane| {
            (runs[lane].vehicles[c].seen).map_or_else(|| truths.get(lane), |seen| seen.to_array())
        });
        let sensed = bool::gather(self.simd, |lane| runs[lane].vehicles[c].seen.is_some());
        let seen = Attitude::from_angles(lanes::angles(&states));
        let truth = &slot.attitude;
        let attitude = Attitude {
            sin_phi: Lanes::select(sensed, seen.sin_phi, truth.sin_phi),
            cos_phi: Lanes::select(sensed, seen.cos_phi, truth.cos_phi),
            sin_theta: Lanes::select(sensed, seen.sin_theta, truth.sin_theta),
            cos_theta: Lanes::select(sensed, seen.cos_theta, truth.cos_theta),
            sin_psi: Lanes::select(sensed, seen.sin_psi, truth.sin_psi),
            cos_psi: Lanes::select(sensed, seen.cos_psi, truth.cos_psi),
        };
        (states, attitude)
    }
}
