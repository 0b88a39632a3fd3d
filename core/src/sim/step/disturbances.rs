//! The disturbances of the stepper's runs over the lanes: δ's deterministic parts (constant,
//! sinusoid, gust) at each RK4 stage point in lanes, plus each run's own noise, drawn per run from
//! its own streams and held over the step.

use pulp::Simd;

use super::{Run, Stepper};
use crate::channel::PerChannel;
use crate::disturbance::DisturbanceParts;
use crate::lanes::{Gather, Lanes, MAX, Real, sin_cos};

/// A group's disturbances per channel, in lanes.
pub(crate) struct Disturbances<S: Simd> {
    parts: PerChannel<DisturbanceParts<Lanes<S>>>,
    /// The deterministic parts at the runs' current time: the next step's start.
    deterministic: PerChannel<Lanes<S>>,
    /// Whether any run's disturbance draws noise.
    noisy: bool,
}

impl<S: Simd> Disturbances<S> {
    /// The disturbances of `runs` (one per lane), at t = 0.
    #[inline(always)]
    pub fn new(simd: S, runs: &[Run]) -> Self {
        let parts =
            PerChannel::<DisturbanceParts>::gather(simd, |lane| runs[lane].disturbance.channels().map(|d| d.parts()));
        let start = Lanes::splat_in(simd, 0.0);
        Disturbances {
            deterministic: PerChannel::from_fn(|channel| composed(&parts[channel], start)),
            parts,
            noisy: (runs.iter()).any(|run| run.disturbance.channels().values().any(|d| d.noise != 0.0)),
        }
    }
}

impl<S: Simd> Stepper<S> {
    /// δ per channel now into each running run's frame (a recording's).
    pub fn report_disturbance(&mut self) {
        let deterministic = PerChannel::<f64>::scatter::<S>(&self.disturbances.deterministic);
        for (lane, run) in self.runs.iter_mut().enumerate().filter(|(_, run)| !run.done) {
            let noise = run.disturbance.held_noise();
            run.frame.disturbance = PerChannel::from_fn(|channel| deterministic[lane][channel] + noise[channel]);
        }
    }

    /// δ per channel at the start, middle and end of the step from the runs' current time, in
    /// lanes, each running run's noise held over it; then the next step's noise is drawn.
    #[inline(always)]
    pub fn disturb(&mut self) -> [PerChannel<Lanes<S>>; 3] {
        let (simd, disturbances) = (self.simd, &mut self.disturbances);
        let mut noise = [PerChannel::<f64>::default(); MAX];
        if disturbances.noisy {
            for (noise, run) in noise.iter_mut().zip(&mut self.runs).filter(|(_, run)| !run.done) {
                *noise = run.disturbance.take_noise();
            }
        }
        let runs = &self.runs;
        let time = f64::gather(simd, |lane| runs[lane].frame.time);
        let dt = runs[0].dt;
        let middle = time + dt * 0.5;
        let end = time + dt;
        let held = PerChannel::<f64>::gather(simd, |lane| noise[lane]);
        let mut points = [PerChannel::from_fn(|_| time.splat(0.0)); 3];
        for (channel, parts) in disturbances.parts.iter() {
            let held = held[channel];
            let at_end = composed(parts, end);
            points[0][channel] = disturbances.deterministic[channel] + held;
            points[1][channel] = composed(parts, middle) + held;
            points[2][channel] = at_end + held;
            disturbances.deterministic[channel] = at_end;
        }
        points
    }
}

/// The deterministic parts of δ at `t`, in each lane.
#[inline(always)]
fn composed<S: Simd>(parts: &DisturbanceParts<Lanes<S>>, t: Lanes<S>) -> Lanes<S> {
    let (sine, _) = sin_cos(parts.lane_argument(t));
    parts.lane_compose(t, sine)
}
