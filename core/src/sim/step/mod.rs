//! The stepper: W runs, one per SIMD lane (W = 1 for a run alone, which a recording, a paced run
//! and a Gymnasium environment fly; 4 or 8 for a campaign's runs), through one lifecycle: sense
//! (`sense.rs`), decide (`decide.rs`) and integrate (`integrate.rs`). Each vehicle's state, its
//! attitude, checks, plant and RK4 steps, the references, corridors and disturbances are in
//! lanes, and so are every built-in law and the position loop; what cannot be in lanes (a user's
//! or Python's controller, the safety filter, the inner loops, lagging rotors, sensors) is called
//! per lane inside the same step. Every lane's arithmetic is the one its run does
//! alone, operation for operation, so a run's numbers do not depend on its lane or on W.

mod channels;
mod decide;
mod disturbances;
mod exact;
mod guidance;
mod integrate;
mod law;
mod run;
mod sense;
mod vectors;

use pulp::Simd;

pub(crate) use crate::sim::vehicle::BuiltIn;
pub(crate) use channels::{ChannelLanes, Channels};
pub(crate) use exact::ExactRotors;
pub(crate) use law::LaneController;
pub(crate) use run::Run;
pub(crate) use vectors::States;

use crate::lanes::{Gather, Lanes, MAX};
use crate::plant::{Attitude, Coefficients, Inputs, State};
use disturbances::Disturbances;
use guidance::Guidance;
use vectors::lanes_of;

/// W runs stepped together, one per lane.
pub(crate) struct Stepper<S: Simd> {
    pub simd: S,
    /// Exactly W: a group short of runs fills its lanes with copies of one.
    pub runs: Vec<Run>,
    /// The plant's coefficients.
    plant: Coefficients<Lanes<S>>,
    /// One per controller, in scenario order.
    pub slots: Vec<Slot<S>>,
    pub channels: Channels<S>,
    disturbances: Disturbances<S>,
    /// Every frame filled in: the signals, the level command, the rotors and each state at
    /// every step (a recording's). Without it, frames carry what the summary needs.
    frames: bool,
    /// Whether the frames carry each vehicle's state and the references at every step: a
    /// recording's, or where a controller, a position loop or the summary reads them per lane.
    refresh: bool,
    /// What each lane's rotors give its plant over the current step, at its start, middle and
    /// end (kept here, so that a step fills it without clearing it).
    held: [[(Inputs, f64); 3]; MAX],
}

/// One controller's vehicles over the lanes.
pub(crate) struct Slot<S: Simd> {
    /// The true states, from frame 0 on.
    pub states: States<S>,
    /// The true attitudes, as sensed at the current step.
    pub attitude: Attitude<Lanes<S>>,
    /// Its rotors in lanes, where every lane's vehicle is exact and its law in lanes.
    pub exact: Option<ExactRotors<S>>,
    /// Its built-in law in lanes, if every lane's controller is one.
    pub law: Option<LaneController<S>>,
    /// Its vehicles' position loops in lanes, under `[position]`.
    pub guidance: Option<Guidance<S>>,
}

impl<S: Simd> Stepper<S> {
    /// `runs` (as many as there are lanes, their controllers' laws alike slot by slot) at frame
    /// 0, nothing sensed yet; `frames`: fill every frame in.
    #[inline(always)]
    pub fn new(simd: S, runs: Vec<Run>, frames: bool) -> Self {
        assert_eq!(runs.len(), S::F64_LANES, "a stepper fills its lanes");
        let controllers = runs[0].vehicles.len();
        let plant = Coefficients::gather(simd, |lane| runs[lane].plant.coefficients);
        let slots: Vec<Slot<S>> = (0..controllers)
            .map(|c| {
                let law = LaneController::new(simd, &runs, c);
                let exact = law.as_ref().is_some_and(|law| !law.law.filtered) && !frames;
                let exact =
                    (exact && runs.iter().all(|run| run.vehicles[c].exact)).then(|| ExactRotors::new(simd, &runs));
                let each: [State; MAX] =
                    std::array::from_fn(|lane| runs[lane.min(runs.len() - 1)].frame.controllers[c].state);
                let zero = Lanes::splat_in(simd, 0.0);
                Slot {
                    states: lanes_of(simd, &each),
                    attitude: Attitude::from_angles([zero; 3]),
                    exact,
                    law,
                    guidance: Guidance::new(simd, &runs, c),
                }
            })
            .collect();
        let channels = Channels::new(simd, &runs);
        let disturbances = Disturbances::new(simd, &runs);
        let refresh = frames
            || slots
                .iter()
                .any(|slot| slot.law.as_ref().is_none_or(|law| law.law.filtered))
            || runs.iter().any(|run| run.trajectory.is_some());
        Self {
            simd,
            runs,
            plant,
            slots,
            channels,
            disturbances,
            frames,
            refresh,
            held: [[(Inputs::zeros(), 0.0); 3]; MAX],
        }
    }
}
