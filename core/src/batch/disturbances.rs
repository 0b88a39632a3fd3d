//! The disturbances of a group's runs over the lanes: δ's deterministic parts at each RK4 stage
//! point in lanes, as `DisturbanceSource::step` composes them for a run alone, plus each run's
//! own noise, drawn per run from its own streams.

use pulp::Simd;

use super::group::Group;
use super::vectors::{MAX, gather};
use crate::channel::PerChannel;
use crate::disturbance::DisturbanceParts;
use crate::lanes::sin_cos;

/// A group's disturbances per channel, in lanes.
pub(super) struct Disturbances<S: Simd> {
    parts: PerChannel<DisturbanceParts<S::f64s>>,
    /// The deterministic parts at the runs' current time: the next step's start.
    deterministic: PerChannel<S::f64s>,
    /// Whether any run's disturbance draws noise.
    noisy: bool,
}

impl Group {
    /// This group's disturbances, at t = 0.
    #[inline(always)]
    pub fn disturbances<S: Simd>(&self, simd: S) -> Disturbances<S> {
        let each: Vec<PerChannel<DisturbanceParts>> = (self.runs.iter())
            .map(|run| run.disturbance.channels().map(|d| d.parts()))
            .collect();
        let parts = PerChannel::from_fn(|channel| {
            let lanes = |f: fn(&DisturbanceParts) -> f64| gather::<S>(|lane| f(&each[lane][channel]));
            DisturbanceParts {
                constant: lanes(|p| p.constant),
                amplitude: lanes(|p| p.amplitude),
                omega: lanes(|p| p.omega),
                phase: lanes(|p| p.phase),
                gust_start: lanes(|p| p.gust_start),
                gust_end: lanes(|p| p.gust_end),
                gust_magnitude: lanes(|p| p.gust_magnitude),
            }
        });
        let start = simd.splat_f64s(0.0);
        Disturbances {
            deterministic: PerChannel::from_fn(|channel| composed(simd, &parts[channel], start)),
            parts,
            noisy: (self.runs.iter()).any(|run| run.disturbance.channels().values().any(|d| d.noise != 0.0)),
        }
    }

    /// δ per channel at the start, middle and end of the step from the runs' current time, in
    /// lanes, each running run's noise held over it; then the next step's noise is drawn.
    #[inline(always)]
    pub fn disturb<S: Simd>(&mut self, simd: S, disturbances: &mut Disturbances<S>) -> [PerChannel<S::f64s>; 3] {
        let mut noise = [PerChannel::<f64>::default(); MAX];
        if disturbances.noisy {
            for (noise, run) in noise.iter_mut().zip(&mut self.runs).filter(|(_, run)| !run.done) {
                *noise = run.disturbance.take_noise();
            }
        }
        let runs = &self.runs;
        let time = gather::<S>(|lane| runs[lane].frame.time);
        let dt = simd.splat_f64s(runs[0].dt);
        let middle = simd.add_f64s(time, simd.mul_f64s(simd.splat_f64s(0.5), dt));
        let end = simd.add_f64s(time, dt);
        let mut points = [PerChannel::from_fn(|_| simd.splat_f64s(0.0)); 3];
        for (channel, parts) in disturbances.parts.iter() {
            let held = gather::<S>(|lane| noise[lane][channel]);
            let at_end = composed(simd, parts, end);
            points[0][channel] = simd.add_f64s(disturbances.deterministic[channel], held);
            points[1][channel] = simd.add_f64s(composed(simd, parts, middle), held);
            points[2][channel] = simd.add_f64s(at_end, held);
            disturbances.deterministic[channel] = at_end;
        }
        points
    }
}

/// The deterministic parts of δ at `t`, in each lane.
#[inline(always)]
fn composed<S: Simd>(simd: S, parts: &DisturbanceParts<S::f64s>, t: S::f64s) -> S::f64s {
    let (sine, _) = sin_cos(simd, parts.lane_argument(simd, t));
    parts.lane_compose(simd, t, sine)
}
