//! The channels' figures of the runs in a group, observed over the lanes at each step.

use pulp::Simd;

use super::channels::Channels;
use super::group::{Controller, Group, Windows};
use super::vectors::{MAX, gather, mask};
use crate::channel::PerChannel;
use crate::control::Errors;
use crate::plant::lanes;
use crate::summary::{ChannelFigures, StateSample};

impl Group {
    /// Each lane's settling bands and steady-state window start, as its summary has them.
    #[inline(always)]
    pub fn windows<S: Simd>(&self, simd: S) -> Windows<S::f64s> {
        let each: Vec<_> = self.runs.iter().map(|run| run.summary.windows()).collect();
        Windows {
            bands: PerChannel::from_fn(|channel| gather::<S>(|lane| each[lane].0[channel])),
            steady_from: gather::<S>(|lane| each[lane].1),
            dt: simd.splat_f64s(self.runs[0].dt),
        }
    }

    /// The channels' figures of each running run's frame, per controller in lanes, as
    /// `SummaryBuilder::observe` takes them: a vehicle's state counts while it flies and at the
    /// frame it stopped in (if finite), its input while it flies.
    #[inline(always)]
    pub fn observe<S: Simd>(
        &self,
        simd: S,
        channels: &Channels<S>,
        figures: &mut [PerChannel<ChannelFigures<S::f64s>>],
        controllers: &[Controller<S>],
        states: &[[S::f64s; 12]],
        windows: &Windows<S::f64s>,
    ) {
        let runs = &self.runs;
        let time = gather::<S>(|lane| runs[lane].frame.time);
        for (c, ((figures, controller), x)) in figures.iter_mut().zip(controllers).zip(states).enumerate() {
            let mut counted = [false; MAX];
            let mut flown = [false; MAX];
            for ((counted, flown), run) in counted
                .iter_mut()
                .zip(&mut flown)
                .zip(runs)
                .filter(|(_, run)| !run.done)
            {
                let vehicle = &run.frame.controllers[c];
                let stopped_now = run.frame.faults.iter().any(|(i, _)| *i == c);
                *flown = vehicle.active;
                *counted = vehicle.active || (stopped_now && vehicle.state.components().all(f64::is_finite));
            }
            let (counted, flown) = (mask::<S>(simd, &counted), mask::<S>(simd, &flown));
            for (channel, figures) in figures.iter_mut() {
                let [y, rate] = lanes::output(x, channel);
                let now = &channels.now[channel];
                let references = [now.reference[0], now.reference[1]];
                let slope = controller.slope(simd, channel).lane_value(simd);
                let e = Errors::lanes(simd, [y, rate], references, slope);
                let sample = StateSample {
                    time,
                    output: y,
                    eta1: e.eta1,
                    sigma: e.sigma,
                    lower: now.lower,
                    upper: now.upper,
                    band: windows.bands[channel],
                };
                figures.observe_state(simd, counted, &sample, windows.dt, true);
                let input = gather::<S>(|l| runs[l].frame.controllers[c].command.channel(channel));
                figures.observe_input(simd, flown, input, time, windows.steady_from);
            }
        }
    }
}
