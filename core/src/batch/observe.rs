//! What the summaries of a group's runs take of each frame, over the lanes: each controller's
//! tally and its channels' figures. Only a fault (its record) and the first sample (the reaching
//! bounds the controller declares) go to a run's own summary as they happen.

use pulp::Simd;

use super::channels::Channels;
use super::group::{Controller, Group, Windows};
use super::rotors::ExactRotors;
use super::vectors::States;
use crate::channel::PerChannel;
use crate::control::Errors;
use crate::lanes::{Gather, Lanes, MAX, Mask, Real};
use crate::plant::{input_index, lanes};
use crate::summary::{ChannelFigures, Moment, StateSample, Tally};

/// One controller's summary figures over the lanes.
pub(super) struct Kept<S: Simd> {
    pub tally: Tally<Lanes<S>>,
    pub figures: PerChannel<ChannelFigures<Lanes<S>>>,
}

impl<S: Simd> Kept<S> {
    /// Lane `lane`'s, as its run's alone.
    pub fn lane(&self, lane: usize) -> (Tally<f64>, PerChannel<ChannelFigures<f64>>) {
        (
            Tally::lane::<S>(&self.tally, lane),
            PerChannel::lane::<S>(&self.figures, lane),
        )
    }
}

impl Group {
    /// Each lane's settling bands and steady-state window start, as its summary has them.
    #[inline(always)]
    pub fn windows<S: Simd>(&self, simd: S) -> Windows<S> {
        let each: Vec<_> = self.runs.iter().map(|run| run.summary.windows()).collect();
        Windows {
            bands: PerChannel::<f64>::gather(simd, |lane| each[lane].0),
            steady_from: f64::gather(simd, |lane| each[lane].1),
            dt: Lanes::splat_in(simd, self.runs[0].dt),
        }
    }

    /// Nothing kept yet, for each controller.
    #[inline(always)]
    pub fn kept<S: Simd>(&self, simd: S) -> Vec<Kept<S>> {
        let zero = Lanes::splat_in(simd, 0.0);
        (0..self.controllers)
            .map(|_| Kept {
                tally: Tally::new(zero),
                figures: PerChannel::from_fn(|_| ChannelFigures::new(zero)),
            })
            .collect()
    }

    /// Each running run's frame into what its summary keeps, per controller in lanes, as
    /// `SummaryBuilder::observe` takes it: a vehicle's state counts while it flies and at the
    /// frame it stopped in (if finite), its input while it flies.
    #[inline(always)]
    #[expect(
        clippy::too_many_arguments,
        reason = "the lanes' state, passed apart so that each borrow is its own"
    )]
    pub fn observe<S: Simd>(
        &mut self,
        simd: S,
        channels: &Channels<S>,
        kept: &mut [Kept<S>],
        controllers: &[Controller<S>],
        rotors: &[Option<ExactRotors<S>>],
        states: &[States<S>],
        windows: &Windows<S>,
    ) {
        let time = f64::gather(simd, |lane| self.runs[lane].frame.time);
        let zero = time.splat(0.0);
        for (c, (((kept, controller), exact), x)) in
            kept.iter_mut().zip(controllers).zip(rotors).zip(states).enumerate()
        {
            let (mut counted, mut flown, mut stopped) = ([false; MAX], [false; MAX], [false; MAX]);
            for (lane, run) in self.runs.iter().enumerate().filter(|(_, run)| !run.done) {
                stopped[lane] = run.frame.faults.iter().any(|(i, _)| *i == c);
                flown[lane] = run.frame.controllers[c].active;
                counted[lane] = run.frame.shows_state(c);
            }
            if stopped.iter().any(|s| *s) {
                let end_times = f64::scatter::<S>(&kept.tally.end_time);
                for (lane, run) in self.runs.iter_mut().enumerate().filter(|(lane, _)| stopped[*lane]) {
                    let t = run.frame.time;
                    let figures_to = if counted[lane] { t } else { end_times[lane] };
                    if let Some((_, fault)) = run.frame.faults.iter().find(|(i, _)| *i == c) {
                        run.summary.record_fault(c, t, fault, figures_to);
                    }
                }
            }
            for (lane, run) in self.runs.iter_mut().enumerate() {
                if counted[lane] && run.frame.step == 0 {
                    run.summary.first_sample(c, &run.frame);
                }
            }
            let runs = &self.runs;
            let clamped = match exact {
                Some(exact) => exact.clamped,
                None => f64::gather(simd, |l| f64::from(runs[l].frame.controllers[c].clamped)),
            }
            .greater_than(zero);
            let saturated = match exact {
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
            kept.tally.observe(&moment, windows.dt);
            for (channel, figures) in kept.figures.iter_mut() {
                let [y, rate] = lanes::output(x, channel);
                let now = &channels.now[channel];
                let references = [now.reference[0], now.reference[1]];
                let slope = controller.slope(channel).lane_value();
                let e = Errors::lanes([y, rate], references, slope);
                let sample = StateSample {
                    time,
                    output: y,
                    eta1: e.eta1,
                    sigma: e.sigma,
                    lower: now.lower,
                    upper: now.upper,
                    band: windows.bands[channel],
                };
                figures.observe_state(counted, &sample, windows.dt, true);
                let input = match exact {
                    Some(exact) => exact.command[input_index(channel)],
                    None => f64::gather(simd, |l| runs[l].frame.controllers[c].command.channel(channel)),
                };
                figures.observe_input(flown, input, time, windows.steady_from);
            }
        }
    }
}
