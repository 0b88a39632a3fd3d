//! The channels of a group's runs over the lanes: each step's references and corridors, in
//! lanes, for the laws and the summary. A channel whose runs' references are all sines (or all
//! cosines) is sampled in lanes, and one whose constraints are all fixed keeps its corridors
//! from frame 0; any other is sampled per run into its frame, as a run alone does it, and
//! gathered. Frame 0 is sampled per run in every channel: the summary's first sample reads it.

use pulp::Simd;

use super::group::Group;
use crate::channel::{Channel, PerChannel};
use crate::lanes::{Gather, Lanes, MAX, sin_cos};
use crate::reference::{ReferenceSample, Sinusoid};

/// One channel's reference and corridor at the current step, in lanes.
#[derive(Clone, Copy)]
pub(super) struct ChannelLanes<S: Simd> {
    /// y_d, ẏ_d, ÿ_d.
    pub reference: [Lanes<S>; 3],
    /// The bounds y_lo ≤ y ≤ y_hi.
    pub lower: Lanes<S>,
    pub upper: Lanes<S>,
    /// The barrier: k_a below the reference, k_b above.
    pub below: Lanes<S>,
    pub above: Lanes<S>,
}

/// How each channel of a group is sampled, and its lanes now.
pub(super) struct Channels<S: Simd> {
    /// The channel's sinusoids, where every lane's reference is one of the same kind.
    sinusoids: PerChannel<Option<Sinusoid<Lanes<S>>>>,
    /// Whether every lane's constraint on the channel is fixed.
    fixed: PerChannel<bool>,
    pub now: PerChannel<ChannelLanes<S>>,
}

impl Group {
    /// How this group's channels are sampled.
    #[inline(always)]
    pub fn channels<S: Simd>(&self, simd: S) -> Channels<S> {
        let zero = Lanes::splat_in(simd, 0.0);
        let sinusoids = PerChannel::from_fn(|channel| {
            let each: Vec<Sinusoid> = (self.runs.iter())
                .filter_map(|run| run.references[channel].signal().and_then(|r| r.sinusoid()))
                .collect();
            let alike = each.len() == self.runs.len() && each.iter().all(|s| s.cosine == each[0].cosine);
            alike.then(|| Sinusoid::gather(simd, |lane| each[lane]))
        });
        let now = ChannelLanes {
            reference: [zero; 3],
            lower: zero,
            upper: zero,
            below: zero,
            above: zero,
        };
        Channels {
            sinusoids,
            fixed: PerChannel::from_fn(|channel| self.runs.iter().all(|run| !run.constraints[channel].varies())),
            now: PerChannel::from_fn(|_| now),
        }
    }

    /// Each channel's reference and corridor at the runs' current step into `channels.now`, and
    /// into the frames of the runs that sample them alone.
    #[inline(always)]
    pub fn sample_channels<S: Simd>(&mut self, simd: S, channels: &mut Channels<S>) {
        let first = self.runs.iter().all(|run| run.frame.step == 0);
        let time = f64::gather(simd, |lane| self.runs[lane].frame.time);
        for channel in Channel::ALL {
            let sinusoid = channels.sinusoids[channel].filter(|_| !first);
            let lanes = &mut channels.now[channel];
            if let Some(sinusoid) = sinusoid {
                let (s, c) = sin_cos(sinusoid.lane_argument(time));
                lanes.reference = sinusoid.lane_sample(s, c);
            } else {
                self.sample_alone(simd, channel);
                let runs = &self.runs;
                let reference = |lane: usize| runs[lane].frame.references[channel];
                lanes.reference = <[f64; 3]>::gather(simd, |lane| {
                    let r = reference(lane);
                    [r.value, r.rate, r.acceleration]
                });
            }
            if first || !channels.fixed[channel] {
                if sinusoid.is_some() {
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
                for run in self.runs.iter_mut().filter(|run| !run.done) {
                    let t = run.frame.time;
                    let reference = &run.frame.references[channel];
                    run.frame.corridors[channel] = run.constraints[channel].at(t, reference);
                }
                let runs = &self.runs;
                let corridor = |lane: usize| &runs[lane].frame.corridors[channel];
                [lanes.lower, lanes.upper, lanes.below, lanes.above] = <[f64; 4]>::gather(simd, |lane| {
                    let c = corridor(lane);
                    [c.lower, c.upper, c.barrier.below, c.barrier.above]
                });
            }
        }
    }

    /// `channel`'s reference at the current step into each running run's frame, as a run alone
    /// samples it (a sinusoid's sine and cosine over the lanes).
    #[inline(always)]
    fn sample_alone<S: Simd>(&mut self, simd: S, channel: Channel) {
        let mut arguments = [None; MAX];
        for (argument, run) in arguments.iter_mut().zip(&self.runs) {
            *argument = run.references[channel]
                .signal()
                .and_then(|r| r.argument(run.frame.time));
        }
        let (s, c) = if arguments.iter().any(Option::is_some) {
            let (s, c) = sin_cos(f64::gather(simd, |lane| arguments[lane].unwrap_or(0.0)));
            (f64::scatter::<S>(&s), f64::scatter::<S>(&c))
        } else {
            ([0.0; MAX], [0.0; MAX])
        };
        for (lane, run) in self.runs.iter_mut().enumerate().filter(|(_, run)| !run.done) {
            let t = run.frame.time;
            run.frame.references[channel] = run.references[channel]
                .signal()
                .map_or_else(Default::default, |r| r.sample_from(t, (s[lane], c[lane])));
        }
    }
}
