//! One group of runs stepped together, one per lane, in the order of `Simulation`'s steps:
//! sense (`sense.rs`), decide (`decide.rs`), observe (`observe.rs`) and integrate
//! (`integrate.rs`). Here: the group, its controllers' coefficients and laws in lanes, and the
//! loop. Every lane's arithmetic is the one its run does alone, operation for operation.

use pulp::{Simd, WithSimd};

use super::run::Run;
use super::vectors::{States, lanes_of};
use crate::channel::{Channel, PerChannel};
use crate::control::{SlidingLaw, Slope};
use crate::lanes::{Gather, Lanes, Real};
use crate::plant::{Attitude, Coefficients, State, Vehicle};
use crate::scenario::Scenario;
use crate::summary::Summary;

/// Runs that can share lanes ([`super::key`]), as many as there are lanes.
pub(super) struct Group {
    pub runs: Vec<Run>,
    pub controllers: usize,
}

impl Group {
    /// `lanes` runs of `group`: a group short of them fills the rest with copies of its last run.
    pub fn new(group: &[&Scenario], lanes: usize) -> Self {
        let runs = (0..lanes)
            .map(|lane| Run::new(group[lane.min(group.len() - 1)]))
            .collect();
        Self {
            runs,
            controllers: group[0].controllers.len(),
        }
    }
}

/// What the channels' figures are observed with, in lanes: the settling bands, the start of the
/// steady-state window (s) and the step (s).
pub(super) struct Windows<S: Simd> {
    pub bands: PerChannel<Lanes<S>>,
    pub steady_from: Lanes<S>,
    pub dt: Lanes<S>,
}

/// One controller over the lanes: the coefficients of the vehicle it believes in, and its law
/// on each channel.
pub(super) struct Controller<S: Simd> {
    pub model: Coefficients<Lanes<S>>,
    pub laws: PerChannel<SlidingLaw<Lanes<S>>>,
}

impl<S: Simd> Controller<S> {
    /// The slope of `channel`'s surface: c1, constant for SMC and SMC-BLF.
    #[inline(always)]
    pub fn slope(&self, channel: Channel) -> Slope<Lanes<S>> {
        let c1 = self.laws[channel].gains.c1;
        let zero = c1.splat(0.0);
        Slope {
            c1,
            compensation: zero,
            rate: zero,
        }
    }
}

impl WithSimd for Group {
    type Output = Vec<Summary>;

    #[inline(always)]
    fn with_simd<S: Simd>(mut self, simd: S) -> Vec<Summary> {
        assert_eq!(self.runs.len(), S::F64_LANES, "a group fills its lanes");
        let plant = self.coefficients(simd, |run| run.vehicle);
        let controllers: Vec<Controller<S>> = (0..self.controllers)
            .map(|c| Controller {
                model: self.coefficients(simd, |run| run.vehicles[c].model),
                laws: PerChannel::from_fn(|channel| {
                    SlidingLaw::gather(simd, |lane| self.runs[lane].vehicles[c].law.sliding_law(channel))
                }),
            })
            .collect();
        // Each controller's true states in lanes, from frame 0 on; a run's frame is given its
        // state only where it stops (the summary counts it there).
        let mut states: Vec<States<S>> = (0..self.controllers)
            .map(|c| {
                let each: [State; crate::lanes::MAX] =
                    std::array::from_fn(|lane| self.runs[lane.min(self.runs.len() - 1)].frame.controllers[c].state);
                lanes_of(simd, &each)
            })
            .collect();
        // Each controller's true attitudes in lanes, as sensed at the current step.
        let zero = Lanes::splat_in(simd, 0.0);
        let mut attitudes = vec![Attitude::from_angles([zero; 3]); self.controllers];
        let mut kept = self.kept(simd);
        let windows = self.windows(simd);
        let mut channels = self.channels(simd);
        let mut disturbances = self.disturbances(simd);
        let mut rotors: Vec<_> = (0..self.controllers).map(|c| self.exact_rotors(simd, c)).collect();
        self.sense(simd, &mut channels, &states, &mut attitudes);
        self.decide(simd, &channels, &controllers, &mut rotors, &states, &attitudes);
        loop {
            self.observe(simd, &channels, &mut kept, &controllers, &rotors, &states, &windows);
            for run in self.runs.iter_mut().filter(|run| !run.done) {
                run.done = run.is_done();
            }
            if self.runs.iter().all(|run| run.done) {
                break;
            }
            self.integrate(simd, &plant, &mut disturbances, &rotors, &mut states, &attitudes);
            self.sense(simd, &mut channels, &states, &mut attitudes);
            self.decide(simd, &channels, &controllers, &mut rotors, &states, &attitudes);
        }
        let lanes = self.runs.into_iter().enumerate();
        lanes
            .map(|(lane, mut run)| {
                run.summary.keep(run.frame.time, kept.iter().map(|k| k.lane(lane)));
                run.summary.finish(false)
            })
            .collect()
    }
}

impl Group {
    /// The coefficients of each run's `vehicle`, in lanes.
    #[inline(always)]
    fn coefficients<S: Simd>(&self, simd: S, vehicle: impl Fn(&Run) -> Vehicle) -> Coefficients<Lanes<S>> {
        let each: Vec<Coefficients> = self.runs.iter().map(|run| vehicle(run).coefficients()).collect();
        Coefficients::gather(simd, |lane| each[lane])
    }
}
