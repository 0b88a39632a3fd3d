//! The stepper: W runs, one per SIMD lane (W = 1 for a run alone, which a recording, a paced run
//! and a Gymnasium environment fly; 4 or 8 for a campaign's runs), through one lifecycle: sense
//! (`sense.rs`), decide (`decide.rs`) and integrate (`integrate.rs`). Each vehicle's state, its
//! attitude, checks, plant and RK4 steps, the references, corridors and disturbances are in
//! lanes, and so is every built-in law; what cannot be in lanes (a user's or Python's
//! controller, the safety filter, the inner loops, lagging rotors, sensors, the position loop)
//! is called per lane inside the same step. Every lane's arithmetic is the one its run does
//! alone, operation for operation, so a run's numbers do not depend on its lane or on W.

mod channels;
mod decide;
mod disturbances;
mod exact;
mod integrate;
mod run;
mod sense;
mod vectors;

use pulp::Simd;

pub(crate) use channels::{ChannelLanes, Channels};
pub(crate) use exact::ExactRotors;
pub(crate) use run::Run;
pub(crate) use vectors::States;

use crate::channel::{Channel, PerChannel};
use crate::control::{Equations, Law, SlidingController, SlidingLaw, Slope};
use crate::lanes::{Gather, Lanes, MAX, Mask, Real};
use crate::plant::{Attitude, Coefficients, Inputs, State};
use crate::scenario::ControllerSpec;
use disturbances::Disturbances;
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
    pub law: Option<LaneLaw<S>>,
}

/// A built-in sliding law over the lanes: the coefficients of the vehicle it believes in, its
/// law on each channel, and super-twisting's integral term.
pub(crate) struct LaneLaw<S: Simd> {
    pub model: Coefficients<Lanes<S>>,
    /// Each channel's law, with super-twisting's w at the last sample.
    pub laws: PerChannel<SlidingLaw<Lanes<S>>>,
    pub equations: Equations,
    /// Every lane's controller has a safety filter (which filters its command per lane).
    pub filtered: bool,
    /// Super-twisting's integral term's rate at each lane's last sample.
    twisting: Option<Twisting<S>>,
}

/// Super-twisting's ẇ = −k2 sgn σ per channel at each lane's last sample, that sample's time
/// (s), and the lanes that have had one.
struct Twisting<S: Simd> {
    rates: PerChannel<Lanes<S>>,
    last: Lanes<S>,
    started: Mask<S>,
}

impl<S: Simd> LaneLaw<S> {
    /// The law on every channel.
    pub fn law(&self) -> Law {
        self.laws[Channel::Roll].law
    }

    /// The slope of `channel`'s surface where its barrier is `now`'s: c1, or smc-blf-rate's
    /// c1 + k̄.
    #[inline(always)]
    pub fn slope(&self, channel: Channel, now: &ChannelLanes<S>) -> Slope<Lanes<S>> {
        let gains = &self.laws[channel].gains;
        if self.law() == Law::SmcBlfRate {
            return Slope::following(gains.c1, gains.beta, &now.barriers);
        }
        let zero = gains.c1.splat(0.0);
        Slope {
            c1: gains.c1,
            compensation: zero,
            rate: zero,
        }
    }

    /// Super-twisting's w at the sample `time` in the lanes `sampling`, from its ẇ at the last.
    #[inline(always)]
    pub fn integrate_twisting(&mut self, time: Lanes<S>, sampling: Mask<S>) {
        let Some(twisting) = &self.twisting else {
            return;
        };
        let moved = sampling & twisting.started;
        for (channel, law) in self.laws.iter_mut() {
            let w = law.twisting + twisting.rates[channel] * (time - twisting.last);
            law.twisting = Lanes::select(moved, w, law.twisting);
        }
    }

    /// Super-twisting's ẇ = −k2 sgn σ at the sample `time` in the lanes `sampling`, from each
    /// channel's σ there.
    #[inline(always)]
    pub fn hold_twisting(&mut self, time: Lanes<S>, sampling: Mask<S>, sigma: &PerChannel<Lanes<S>>) {
        let Some(twisting) = &mut self.twisting else {
            return;
        };
        for (channel, rate) in twisting.rates.iter_mut() {
            let now = -self.laws[channel].gains.k2 * sigma[channel].sgn();
            *rate = Lanes::select(sampling, now, *rate);
        }
        twisting.last = Lanes::select(sampling, time, twisting.last);
        twisting.started = twisting.started | sampling;
    }
}

/// The built-in law a controller flies in lanes, if it is one the lanes have: a sliding law.
pub(crate) fn lane_law(spec: &ControllerSpec) -> Option<&SlidingController> {
    spec.design.sliding()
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
                let in_lanes = runs.iter().all(|run| run.vehicles[c].lane_law.is_some());
                let law = in_lanes.then(|| {
                    let first = runs[0].vehicles[c].lane_law.as_ref().expect("in lanes");
                    let zero = Lanes::splat_in(simd, 0.0);
                    LaneLaw {
                        model: Coefficients::gather(simd, |lane| runs[lane].vehicles[c].model.coefficients()),
                        laws: PerChannel::from_fn(|channel| {
                            SlidingLaw::gather(simd, |lane| {
                                let law = runs[lane].vehicles[c].lane_law.as_ref();
                                law.map_or_else(
                                    || unreachable!("every lane's law is in lanes"),
                                    |l| l.sliding_law(channel),
                                )
                            })
                        }),
                        equations: first.equations,
                        filtered: runs[0].vehicles[c].is_filtered(),
                        twisting: (first.law == Law::SuperTwisting).then(|| Twisting {
                            rates: PerChannel::from_fn(|_| zero),
                            last: zero,
                            started: Mask::splat_in(simd, false),
                        }),
                    }
                });
                let exact = law.as_ref().is_some_and(|law| !law.filtered) && !frames;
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
                }
            })
            .collect();
        let channels = Channels::new(simd, &runs);
        let disturbances = Disturbances::new(simd, &runs);
        let refresh = frames
            || slots
                .iter()
                .any(|slot| slot.law.as_ref().is_none_or(|law| law.filtered))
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
