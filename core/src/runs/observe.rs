//! What the summaries of a group's runs take of each frame. A controller flying a built-in law in
//! lanes (and no position loop) is summarised over the lanes: its tally and its channels'
//! figures, as `SummaryBuilder::observe_controller` takes them for a run alone; only a fault
//! (its record) and the first sample (the reaching bounds the controller declares) go to a
//! run's own summary as they happen, and its safety filter's counts at the end. Any other controller is summarised per lane, from its
//! frame, by the summary's own code.

use pulp::Simd;

use crate::channel::PerChannel;
use crate::control::Errors;
use crate::lanes::{Gather, Lanes, MAX, Mask, Real};
use crate::plant::{input_index, lanes};
use crate::sim::step::Stepper;
use crate::summary::{ChannelFigures, Moment, StateSample, Summary, SummaryBuilder, Tally};

/// One controller's summary figures over the lanes.
struct Figures<S: Simd> {
    tally: Tally<Lanes<S>>,
    channels: PerChannel<ChannelFigures<Lanes<S>>>,
}

/// What a group's summaries keep in lanes, and what they are observed with: the settling bands,
/// the start of the steady-state window (s) and the step (s).
pub(super) struct Kept<S: Simd> {
    /// Per controller, its figures if they are kept in lanes.
    figures: Vec<Option<Figures<S>>>,
    bands: PerChannel<Lanes<S>>,
    steady_from: Lanes<S>,
    dt: Lanes<S>,
}

impl<S: Simd> Kept<S> {
    /// Nothing kept yet, for each controller of `stepper`'s runs, whose summaries are
    /// `summaries` (one per lane).
    #[inline(always)]
    pub fn new(stepper: &Stepper<S>, summaries: &[SummaryBuilder]) -> Self {
        let simd = stepper.simd;
        let zero = Lanes::splat_in(simd, 0.0);
        let guided = stepper.runs.iter().any(|run| run.trajectory.is_some());
        let figures = (stepper.slots.iter())
            .map(|slot| {
                (slot.law.is_some() && !guided).then(|| Figures {
                    tally: Tally::new(zero),
                    channels: PerChannel::from_fn(|_| ChannelFigures::new(zero)),
                })
            })
            .collect();
        let windows: Vec<_> = summaries.iter().map(SummaryBuilder::windows).collect();
        Kept {
            figures,
            bands: PerChannel::<f64>::gather(simd, |lane| windows[lane].0),
            steady_from: f64::gather(simd, |lane| windows[lane].1),
            dt: Lanes::splat_in(simd, stepper.runs[0].dt),
        }
    }

    /// Each running run's frame into its summary, per controller: in lanes where its figures
    /// are kept there, else per lane. A vehicle's state counts while it flies and at the frame
    /// it stopped in (if finite), its input while it flies.
    #[inline(always)]
    pub fn observe(&mut self, stepper: &mut Stepper<S>, summaries: &mut [SummaryBuilder]) {
        let simd = stepper.simd;
        let runs = &stepper.runs;
        let time = f64::gather(simd, |lane| runs[lane].frame.time);
        let zero = time.splat(0.0);
        for (c, kept) in self.figures.iter_mut().enumerate() {
            let Some(kept) = kept else {
                for (run, summary) in runs.iter().zip(summaries.iter_mut()).filter(|(run, _)| !run.done) {
                    summary.observe_controller(&run.frame, c);
                }
                continue;
            };
            let (mut counted, mut flown, mut stopped) = ([false; MAX], [false; MAX], [false; MAX]);
            for (lane, run) in runs.iter().enumerate().filter(|(_, run)| !run.done) {
                stopped[lane] = run.frame.faults.iter().any(|(i, _)| *i == c);
                flown[lane] = run.frame.controllers[c].active;
                counted[lane] = run.frame.shows_state(c);
            }
            if stopped.iter().any(|s| *s) {
                let end_times = f64::scatter::<S>(&kept.tally.end_time);
                for (lane, (run, summary)) in runs.iter().zip(summaries.iter_mut()).enumerate() {
                    let Some((_, fault)) = run.frame.faults.iter().find(|(i, _)| *i == c && stopped[lane]) else {
                        continue;
                    };
                    let t = run.frame.time;
                    let figures_to = if counted[lane] { t } else { end_times[lane] };
                    summary.record_fault(c, t, fault, figures_to);
                }
            }
            for (lane, (run, summary)) in runs.iter().zip(summaries.iter_mut()).enumerate() {
                if counted[lane] && run.frame.step == 0 {
                    summary.first_sample(c, &run.frame);
                }
            }
            let slot = &stepper.slots[c];
            let clamped = match &slot.exact {
                Some(exact) => exact.clamped,
                None => f64::gather(simd, |l| f64::from(runs[l].frame.controllers[c].clamped)),
            }
            .greater_than(zero);
            let saturated = match &slot.exact {
                Some(_) => [Mask::splat_in(simd, false); 4],
                None => <[bool; 4]>::gather(simd, |l| runs[l].frame.controllers[c].saturated),
            };
            let (counted, flown) = (bool::gather(simd, |l| counted[l]), bool::gather(simd, |l| flown[l]));
            let moment = Moment {
                time,
                counted,
                flown,
                stopped: bool::gather(simd, |l| stopped[l]),
                clamped,
                saturated,
            };
            kept.tally.observe(&moment, self.dt);
            let Some(law) = slot.law.as_ref().map(|l| &l.law) else {
                continue;
            };
            for (channel, figures) in kept.channels.iter_mut() {
                let [y, rate] = lanes::output(&slot.states, channel);
                let now = &stepper.channels.now[channel];
                let references = [now.reference[0], now.reference[1]];
                let e = Errors::lanes([y, rate], references, law.slope(channel, now).lane_value());
                let sample = StateSample {
                    time,
                    output: y,
                    eta1: e.eta1,
                    sigma: e.sigma,
                    lower: now.lower,
                    upper: now.upper,
                    band: self.bands[channel],
                };
                figures.observe_state(counted, &sample, self.dt, law.slides());
                let input = match &slot.exact {
                    Some(exact) => exact.command[input_index(channel)],
                    None => f64::gather(simd, |l| runs[l].frame.controllers[c].command.channel(channel)),
                };
                figures.observe_input(flown, input, time, self.steady_from);
            }
        }
    }

    /// Each run's summary, with what was kept in lanes.
    pub fn into_summaries(self, stepper: &Stepper<S>, summaries: Vec<SummaryBuilder>) -> Vec<Summary> {
        let lanes = stepper.runs.iter().zip(summaries).enumerate();
        lanes
            .map(|(lane, (run, mut summary))| {
                summary.reach(run.frame.time);
                for (c, kept) in self.figures.iter().enumerate() {
                    if let Some(kept) = kept {
                        let tally = Tally::lane::<S>(&kept.tally, lane);
                        summary.keep(c, tally, PerChannel::lane::<S>(&kept.channels, lane));
                        summary.keep_filter(c, run.vehicles[c].filter_totals());
                    }
                }
                summary.finish(false)
            })
            .collect()
    }
}
