//! The running figures of one channel of one controller, over lanes: what the summary derives
//! max |y|, the margin, the time outside, max |η1|, the RMS error, the reaching and settling
//! times and the chattering from. `V` is one run's `f64` (as [`super::SummaryBuilder`] keeps
//! them) or W runs' [`Lanes`](crate::lanes::Lanes) (as runs stepped in lanes keep them), so that
//! a lane's figures are its run's alone, operation for operation. A time not yet reached is NaN.

use crate::lanes::Real;

/// One channel's figures so far, in each lane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChannelFigures<V> {
    /// max |y|, channel units.
    pub max_abs_output: V,
    /// The least distance from y to its nearer bound, channel units.
    pub margin: V,
    /// s.
    pub time_outside: V,
    /// max |η1|, channel units.
    pub max_abs_error: V,
    /// Σ η1², channel units².
    pub sum_sq_error: V,
    /// First time σ reached or crossed 0, s.
    pub reaching_time: V,
    pub previous_sigma: V,
    /// The last time |η1| was outside the settling band, s.
    pub last_outside_band: V,
    /// Σ |Δu| over the run and over the steady-state window, input units.
    pub total_variation: V,
    pub steady_variation: V,
    pub previous_input: V,
}

/// One sample of a channel's true state, in each lane.
#[derive(Debug, Clone, Copy)]
pub struct StateSample<V> {
    /// s.
    pub time: V,
    pub output: V,
    pub eta1: V,
    pub sigma: V,
    /// The bounds y_lo ≤ y ≤ y_hi at the sample.
    pub lower: V,
    pub upper: V,
    /// The settling band on |η1|.
    pub band: V,
}

impl<V: Real> ChannelFigures<V> {
    /// Nothing observed yet, in the lanes of `zero`.
    #[inline(always)]
    pub fn new(zero: V) -> Self {
        let none = zero.splat(f64::NAN);
        Self {
            max_abs_output: zero,
            margin: zero.splat(f64::INFINITY),
            time_outside: zero,
            max_abs_error: zero,
            sum_sq_error: zero,
            reaching_time: none,
            previous_sigma: none,
            last_outside_band: none,
            total_variation: zero,
            steady_variation: zero,
            previous_input: none,
        }
    }

    /// Take `sample` into account in the lanes of `counted`; `dt` is the step (s), and
    /// `surface` whether σ is a sliding surface (else no reaching time).
    #[inline(always)]
    pub fn observe_state(&mut self, counted: V::Mask, sample: &StateSample<V>, dt: V, surface: bool) {
        let StateSample {
            time,
            output,
            eta1,
            sigma,
            lower,
            upper,
            band,
        } = *sample;
        self.max_abs_output = V::select(counted, self.max_abs_output.larger(output.abs()), self.max_abs_output);
        let nearer = (upper - output).smaller(output - lower);
        self.margin = V::select(counted, self.margin.smaller(nearer), self.margin);
        let outside = output.greater_than(upper) | output.less_than(lower);
        let with_step = V::select(outside, self.time_outside + dt, self.time_outside);
        self.time_outside = V::select(counted, with_step, self.time_outside);
        let error = eta1.abs();
        self.max_abs_error = V::select(counted, self.max_abs_error.larger(error), self.max_abs_error);
        if surface {
            let zero = sigma.splat(0.0);
            let previous = self.previous_sigma;
            let crossed = (previous.greater_than(zero) & sigma.less_than(zero))
                | (previous.less_than(zero) & sigma.greater_than(zero));
            let reached = sigma.equals(zero) | crossed;
            let now = V::select(reached & self.reaching_time.is_nan(), time, self.reaching_time);
            self.reaching_time = V::select(counted, now, self.reaching_time);
        }
        self.previous_sigma = V::select(counted, sigma, self.previous_sigma);
        let out_of_band = V::select(error.greater_than(band), time, self.last_outside_band);
        self.last_outside_band = V::select(counted, out_of_band, self.last_outside_band);
        self.sum_sq_error = V::select(counted, self.sum_sq_error + eta1 * eta1, self.sum_sq_error);
    }

    /// Take the input `input` flown at `time` into the chattering in the lanes of `flown`, the
    /// steady-state window starting after `steady_from` (s).
    #[inline(always)]
    pub fn observe_input(&mut self, flown: V::Mask, input: V, time: V, steady_from: V) {
        let variation = (input - self.previous_input).abs();
        let varied = flown & !self.previous_input.is_nan();
        self.total_variation = V::select(varied, self.total_variation + variation, self.total_variation);
        let steady = varied & time.greater_than(steady_from);
        self.steady_variation = V::select(steady, self.steady_variation + variation, self.steady_variation);
        self.previous_input = V::select(flown, input, self.previous_input);
    }
}

crate::lanewise!(ChannelFigures {
    max_abs_output,
    margin,
    time_outside,
    max_abs_error,
    sum_sq_error,
    reaching_time,
    previous_sigma,
    last_outside_band,
    total_variation,
    steady_variation,
    previous_input
});
