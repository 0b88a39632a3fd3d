//! One sample of a controller's state: its true errors, the reaching bounds asked at its first
//! sample, and its channels' figures.

use super::{ChannelFigures, ControllerSummary, Declared, StateSample};
use crate::channel::{Channel, PerChannel};
use crate::control::Errors;
use crate::sim::Frame;

/// One sample of a controller's state: what every figure of the state (all but the input's)
/// is made of.
pub(super) struct Sample<'a> {
    /// The controller's, in the frame.
    pub index: usize,
    pub frame: &'a Frame,
    pub declared: &'a Declared,
}

impl Sample<'_> {
    /// The true errors of `channel`: the controller's own may come from noisy or delayed sensors.
    fn errors(&self, channel: Channel) -> Errors {
        let x = &self.frame.controllers[self.index].state;
        let corridor = &self.frame.corridors[channel];
        let slope = (self.declared.surface).map_or(0.0, |s| s[channel].slope(corridor).value());
        Errors::new(
            x.output(channel),
            x.rate(channel),
            self.frame.reference(self.index, channel),
            slope,
        )
    }

    /// At the controller's first sample: its own bounds on the reaching times, into `summary`.
    pub fn reaching_bounds(&self, summary: &mut ControllerSummary) {
        for (channel, m) in summary.channels.iter_mut() {
            let barrier = &self.frame.corridors[channel].barrier;
            m.reaching_bound = (self.declared.controller).reaching_bound(channel, &self.errors(channel), barrier);
        }
    }

    /// The sample into `figures`; `bands` are the settling bands, `dt` the step (s).
    pub fn observe(&self, figures: &mut PerChannel<ChannelFigures<f64>>, bands: &PerChannel<f64>, dt: f64) {
        let x = &self.frame.controllers[self.index].state;
        for (channel, figures) in figures.iter_mut() {
            let e = self.errors(channel);
            let corridor = &self.frame.corridors[channel];
            let sample = StateSample {
                time: self.frame.time,
                output: x.output(channel),
                eta1: e.eta1,
                sigma: e.sigma,
                lower: corridor.lower,
                upper: corridor.upper,
                band: bands[channel],
            };
            let surface = self.declared.surface.is_some();
            figures.observe_state(true, &sample, dt, surface);
        }
    }
}
