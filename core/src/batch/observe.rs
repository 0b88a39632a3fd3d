//! What the summaries of a group's runs take of each frame, over the lanes: each controller's
//! tally and its channels' figures. Only a fault (its record) and the first sample (the reaching
//! bounds the controller declares) go to a run's own summary as they happen.

use pulp::Simd;

use super::channels::Channels;
use super::group::{Controller, Group, Windows};
use super::rotors::ExactRotors;
use super::vectors::{MAX, gather, mask, scatter};
use crate::channel::PerChannel;
use crate::control::Errors;
use crate::plant::{input_index, lanes};
use crate::summary::{ChannelFigures, Moment, StateSample, Tally};

/// One controller's summary figures over the lanes.
pub(super) struct Kept<V> {
    pub tally: Tally<V>,
    pub figures: PerChannel<ChannelFigures<V>>,
}

impl<V: Copy> Kept<V> {
    /// Lane `lane`'s, as its run's alone.
    pub fn lane<S: Simd<f64s = V>>(&self, lane: usize) -> (Tally<f64>, PerChannel<ChannelFigures<f64>>) {
        let part = |v: V| scatter::<S>(v)[lane];
        let t = &self.tally;
        let tally = Tally {
            samples: part(t.samples),
            first_time: part(t.first_time),
            last_time: part(t.last_time),
            last_input_time: part(t.last_input_time),
            end_time: part(t.end_time),
            clamped_steps: part(t.clamped_steps),
            saturation: t.saturation.map(part),
        };
        (tally, self.figures.map(|f| lane_of::<S>(&f, lane)))
    }
}

/// Lane `lane`'s channel figures, as its run's alone.
fn lane_of<S: Simd>(figures: &ChannelFigures<S::f64s>, lane: usize) -> ChannelFigures<f64> {
    let part = |v: S::f64s| scatter::<S>(v)[lane];
    ChannelFigures {
        max_abs_output: part(figures.max_abs_output),
        margin: part(figures.margin),
        time_outside: part(figures.time_outside),
        max_abs_error: part(figures.max_abs_error),
        sum_sq_error: part(figures.sum_sq_error),
        reaching_time: part(figures.reaching_time),
        previous_sigma: part(figures.previous_sigma),
        last_outside_band: part(figures.last_outside_band),
        total_variation: part(figures.total_variation),
        steady_variation: part(figures.steady_variation),
        previous_input: part(figures.previous_input),
    }
}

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

    /// Nothing kept yet, for each controller.
    #[inline(always)]
    pub fn kept<S: Simd>(&self, simd: S) -> Vec<Kept<S::f64s>> {
        (0..self.controllers)
            .map(|_| Kept {
                tally: Tally::new(simd),
                figures: PerChannel::from_fn(|_| ChannelFigures::new(simd)),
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
        kept: &mut [Kept<S::f64s>],
        controllers: &[Controller<S>],
        rotors: &[Option<ExactRotors<S::f64s>>],
        states: &[[S::f64s; 12]],
        windows: &Windows<S::f64s>,
    ) {
        let time = gather::<S>(|lane| self.runs[lane].frame.time);
        let zero = simd.splat_f64s(0.0);
        let none = simd.less_than_f64s(zero, zero);
        for (c, (((kept, controller), exact), x)) in
            kept.iter_mut().zip(controllers).zip(rotors).zip(states).enumerate()
        {
            let (mut counted, mut flown, mut stopped) = ([false; MAX], [false; MAX], [false; MAX]);
            for (lane, run) in self.runs.iter().enumerate().filter(|(_, run)| !run.done) {
                let vehicle = &run.frame.controllers[c];
                stopped[lane] = run.frame.faults.iter().any(|(i, _)| *i == c);
                flown[lane] = vehicle.active;
                counted[lane] = vehicle.active || (stopped[lane] && vehicle.state.components().all(f64::is_finite));
            }
            if stopped.iter().any(|s| *s) {
                let end_times = scatter::<S>(kept.tally.end_time);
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
                Some(exact) => simd.greater_than_f64s(exact.clamped, zero),
                None => simd.greater_than_f64s(gather::<S>(|l| f64::from(runs[l].frame.controllers[c].clamped)), zero),
            };
            let mut saturated = [none; 4];
            if exact.is_none() {
                for (k, saturated) in saturated.iter_mut().enumerate() {
                    let each: [bool; MAX] =
                        std::array::from_fn(|l| runs.get(l).is_some_and(|r| r.frame.controllers[c].saturated[k]));
                    *saturated = mask::<S>(simd, &each);
                }
            }
            let (counted, flown) = (mask::<S>(simd, &counted), mask::<S>(simd, &flown));
            let moment = Moment {
                time,
                counted,
                flown,
                stopped: mask::<S>(simd, &stopped),
                clamped,
                saturated,
            };
            kept.tally.observe(simd, &moment, windows.dt);
            for (channel, figures) in kept.figures.iter_mut() {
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
                let input = match exact {
                    Some(exact) => exact.command[input_index(channel)],
                    None => gather::<S>(|l| runs[l].frame.controllers[c].command.channel(channel)),
                };
                figures.observe_input(simd, flown, input, time, windows.steady_from);
            }
        }
    }
}
