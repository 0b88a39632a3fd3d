//! One sample of a controller's state, counted into its span and its channels' figures.

use pulp::Scalar;

use super::{ChannelFigures, ControllerSummary, Declared, Span, StateSample};
use crate::channel::{Channel, PerChannel};
use crate::control::Errors;
use crate::sim::Frame;

/// One sample of a controller's state: what every figure of the state (all but the input's)
/// is made of.
pub(super) struct Sample<'a> {
    /// The controller's, in the frame.
    pub index: usize,
    pub frame: &'a Frame,
    pub dt: f64,
}

impl Sample<'_> {
    /// Count the sample in `span`, and in `figures` unless they are kept elsewhere; at the first,
    /// ask the controller for its reaching bounds.
    pub fn observe(
        &self,
        summary: &mut ControllerSummary,
        span: &mut Span,
        figures: Option<&mut PerChannel<ChannelFigures<f64>>>,
        declared: &Declared,
    ) {
        let (x, t) = (&self.frame.controllers[self.index].state, self.frame.time);
        let surface = declared.surface;
        // The true errors: the controller's own may come from noisy or delayed sensors.
        let errors = |channel: Channel| {
            let corridor = &self.frame.corridors[channel];
            let slope = surface.map_or(0.0, |s| s[channel].slope(corridor).value());
            Errors::new(
                x.output(channel),
                x.rate(channel),
                self.frame.reference(self.index, channel),
                slope,
            )
        };
        if span.samples == 0 {
            span.first_time = t;
            for (channel, m) in summary.channels.iter_mut() {
                let barrier = &self.frame.corridors[channel].barrier;
                m.reaching_bound = declared.controller.reaching_bound(channel, &errors(channel), barrier);
            }
        }
        span.samples += 1;
        span.last_time = t;
        for (channel, figures) in figures.into_iter().flat_map(|f| f.iter_mut()) {
            let e = errors(channel);
            let corridor = &self.frame.corridors[channel];
            let sample = StateSample {
                time: t,
                output: x.output(channel),
                eta1: e.eta1,
                sigma: e.sigma,
                lower: corridor.lower,
                upper: corridor.upper,
                band: summary.channels[channel].settling_band,
            };
            figures.observe_state(Scalar::new(), true, &sample, self.dt, surface.is_some());
        }
    }
}
