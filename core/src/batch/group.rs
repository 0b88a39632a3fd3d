//! One group of runs stepped together, one per lane, in the order of `Simulation`'s steps:
//! sense (`sense.rs`), decide (`decide.rs`), observe (`observe.rs`) and integrate
//! (`integrate.rs`). Here: the group, its controllers' coefficients and laws in lanes, and the
//! loop. Every lane's arithmetic is the one its run does alone, operation for operation.

use pulp::{Simd, WithSimd};

use super::run::Run;
use super::vectors::{MAX, gather};
use crate::channel::{Channel, PerChannel};
use crate::control::{Gains, SlidingLaw, Slope};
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
pub(super) struct Windows<V> {
    pub bands: PerChannel<V>,
    pub steady_from: V,
    pub dt: V,
}

/// One controller over the lanes: the coefficients of the vehicle it believes in, and its law
/// on each channel.
pub(super) struct Controller<S: Simd> {
    pub model: Coefficients<S::f64s>,
    pub laws: PerChannel<SlidingLaw<S::f64s>>,
}

impl<S: Simd> Controller<S> {
    /// The slope of `channel`'s surface: c1, constant for SMC and SMC-BLF.
    #[inline(always)]
    pub fn slope(&self, simd: S, channel: Channel) -> Slope<S::f64s> {
        let zero = simd.splat_f64s(0.0);
        Slope {
            c1: self.laws[channel].gains.c1,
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
        let plant = self.coefficients::<S>(|run| run.vehicle);
        let controllers: Vec<Controller<S>> = (0..self.controllers)
            .map(|c| Controller {
                model: self.coefficients::<S>(|run| run.vehicles[c].model),
                laws: self.laws::<S>(c),
            })
            .collect();
        // Each controller's true states and attitudes in lanes, as sensed at the current step.
        let zero = simd.splat_f64s(0.0);
        // Each controller's true states in lanes, from frame 0 on; a run's frame is given its
        // state only where it stops (the summary counts it there).
        let mut states: Vec<[S::f64s; 12]> = (0..self.controllers)
            .map(|c| {
                Self::lanes_of::<S>(&std::array::from_fn(|lane| {
                    self.runs[lane.min(self.runs.len() - 1)].frame.controllers[c].state
                }))
            })
            .collect();
        let mut attitudes = vec![Attitude::from_angles(simd, [zero; 3]); self.controllers];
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
                run.summary.keep(run.frame.time, kept.iter().map(|k| k.lane::<S>(lane)));
                run.summary.finish(false)
            })
            .collect()
    }
}

impl Group {
    /// The coefficients of each run's `vehicle`, in lanes.
    #[inline(always)]
    fn coefficients<S: Simd>(&self, vehicle: impl Fn(&Run) -> Vehicle) -> Coefficients<S::f64s> {
        let each: Vec<Coefficients> = self.runs.iter().map(|run| vehicle(run).coefficients()).collect();
        let lanes = |f: fn(&Coefficients) -> f64| gather::<S>(|lane| f(&each[lane]));
        Coefficients {
            a1: lanes(|k| k.a1),
            a2: lanes(|k| k.a2),
            a3: lanes(|k| k.a3),
            a4: lanes(|k| k.a4),
            a5: lanes(|k| k.a5),
            b1: lanes(|k| k.b1),
            b2: lanes(|k| k.b2),
            b3: lanes(|k| k.b3),
            mass: lanes(|k| k.mass),
            gravity: lanes(|k| k.gravity),
        }
    }

    /// Controller `c`'s law on each channel, its gains in lanes (the law and its options are
    /// the same in every lane: [`super::key`]).
    #[inline(always)]
    fn laws<S: Simd>(&self, c: usize) -> PerChannel<SlidingLaw<S::f64s>> {
        PerChannel::from_fn(|channel| {
            let each: Vec<SlidingLaw> = self
                .runs
                .iter()
                .map(|run| run.vehicles[c].law.sliding_law(channel))
                .collect();
            let lanes = |f: fn(&SlidingLaw) -> f64| gather::<S>(|lane| f(&each[lane]));
            SlidingLaw {
                law: each[0].law,
                gains: Gains {
                    c1: lanes(|l| l.gains.c1),
                    kappa: lanes(|l| l.gains.kappa),
                    l_delta: lanes(|l| l.gains.l_delta),
                    phi: lanes(|l| l.gains.phi),
                    k1: lanes(|l| l.gains.k1),
                    k2: lanes(|l| l.gains.k2),
                    l_rate: lanes(|l| l.gains.l_rate),
                    beta: lanes(|l| l.gains.beta),
                },
                disturbance_term: each[0].disturbance_term,
                signed_barrier_term: each[0].signed_barrier_term,
                twisting: lanes(|l| l.twisting),
            }
        })
    }

    /// `states(lane)` in lanes.
    #[inline(always)]
    pub fn lanes_of<S: Simd>(states: &[State; MAX]) -> [S::f64s; 12] {
        let arrays = states.map(|x| x.to_array());
        let mut lanes = [S::as_simd_f64s(&[0.0; MAX]).0[0]; 12];
        for (i, lane) in lanes.iter_mut().enumerate() {
            *lane = gather::<S>(|l| arrays[l][i]);
        }
        lanes
    }
}
