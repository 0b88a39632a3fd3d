//! The channels of the stepper's runs over the lanes: each step's references and corridors, in
//! lanes, for the laws and the summary. A channel whose runs' references are all sines (or all
//! cosines) is sampled in lanes, and one whose constraints are all fixed keeps its corridors
//! from frame 0; any other is sampled per run into its frame, as `Frame::sample_reference` has
//! it, and gathered. Frame 0 is sampled per run in every channel: the summary's first sample
//! reads it.

use pulp::Simd;

use super::{Run, Stepper};
use crate::channel::{Channel, PerChannel};
use crate::control::Barrier;
use crate::lanes::{Gather, Lanes, sin_cos};
use crate::reference::{ReferenceSample, Sinusoid};

/// One channel's reference and corridor at the current step, in lanes.
#[derive(Clone, Copy)]
pub(crate) struct ChannelLanes<S: Simd> {
    /// y_d, ẏ_d, ÿ_d.
    pub reference: [Lanes<S>; 3],
    /// The bounds y_lo ≤ y ≤ y_hi.
    pub lower: Lanes<S>,
    pub upper: Lanes<S>,
    /// The barrier (k_a below the reference, k_b above), its rate and its acceleration.
    pub barriers: [Barrier<Lanes<S>>; 3],
}

/// How each channel of the runs is sampled, and its lanes now.
pub(crate) struct Channels<S: Simd> {
    /// The channel's sinusoids, where every lane's reference is one of the same kind.
    sinusoids: PerChannel<Option<Sinusoid<Lanes<S>>>>,
    /// Whether every lane's constraint on the channel is fixed.
    fixed: PerChannel<bool>,
    pub now: PerChannel<ChannelLanes<S>>,
}

impl<S: Simd> Channels<S> {
    /// How the channels of `runs` (one per lane) are sampled.
    #[inline(always)]
    pub fn new(simd: S, runs: &[Run]) -> Self {
        let zero = Lanes::splat_in(simd, 0.0);
        let sinusoids = PerChannel::from_fn(|channel| {
            let each: Vec<Sinusoid> = (runs.iter())
                .filter_map(|run| run.references[channel].signal().and_then(|r| r.sinusoid()))
                .collect();
            let alike = each.len() == runs.len() && each.iter().all(|s| s.cosine == each[0].cosine);
            alike.then(|| Sinusoid::gather(simd, |lane| each[lane]))
        });
        let barrier = Barrier {
            below: zero,
            above: zero,
        };
        let now = ChannelLanes {
            reference: [zero; 3],
            lower: zero,
            upper: zero,
            barriers: [barrier; 3],
        };
        Channels {
            sinusoids,
            fixed: PerChannel::from_fn(|channel| runs.iter().all(|run| !run.constraints[channel].varies())),
            now: PerChannel::from_fn(|_| now),
        }
    }
}

impl<S: Simd> Stepper<S> {
    /// Each channel's reference and corridor at the runs' current step into `channels.now`, and
    /// into the frames of the runs that sample them alone (and of every run, when the frames
    /// carry the references at every step).
    #[inline(always)]
    pub fn sample_channels(&mut self) {
        let simd = self.simd;
        let first = self.runs.iter().all(|run| run.frame.step == 0);
        let refresh = self.refresh;
        let time = f64::gather(simd, |lane| self.runs[lane].frame.time);
        for channel in Channel::ALL {
            let sinusoid = self.channels.sinusoids[channel].filter(|_| !first);
            let lanes = &mut self.channels.now[channel];
            if let Some(sinusoid) = sinusoid {
                let (s, c) = sin_cos(sinusoid.lane_argument(time));
                lanes.reference = sinusoid.lane_sample(s, c);
            } else {
                for run in self.runs.iter_mut().filter(|run| !run.done) {
                    run.frame.references[channel] = run.frame.sample_reference(&run.references[channel], channel);
                }
                let runs = &self.runs;
                lanes.reference = <[f64; 3]>::gather(simd, |lane| {
                    let r = runs[lane].frame.references[channel];
                    [r.value, r.rate, r.acceleration]
                });
            }
            let corridors = first || !self.channels.fixed[channel];
            if sinusoid.is_some() && (corridors || refresh) {
                // The runs' frames need the references their corridors move with.
                let each = <[f64; 3]>::scatter::<S>(&lanes.reference);
                for (lane, run) in self.runs.iter_mut().enumerate().filter(|(_, run)| !run.done) {
                    let [value, rate, acceleration] = each[lane];
                    run.frame.references[channel] = ReferenceSample {
                        value,
                        rate,
                        acceleration,
                    };
                }
            }
            if corridors {
                for run in self.runs.iter_mut().filter(|run| !run.done) {
                    let t = run.frame.time;
                    let reference = &run.frame.references[channel];
                    run.frame.corridors[channel] = run.constraints[channel].at(t, reference);
                }
                let runs = &self.runs;
                [lanes.lower, lanes.upper] = <[f64; 2]>::gather(simd, |lane| {
                    let c = &runs[lane].frame.corridors[channel];
                    [c.lower, c.upper]
                });
                lanes.barriers = <[Barrier; 3]>::gather(simd, |lane| {
                    let c = &runs[lane].frame.corridors[channel];
                    [c.barrier, c.rate.barrier, c.acceleration.barrier]
                });
            }
        }
    }
}
