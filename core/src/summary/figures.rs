//! The running figures of one channel of one controller, over lanes: what the summary derives
//! max |y|, the margin, the time outside, max |η1|, the RMS error, the reaching and settling
//! times and the chattering from. `V` is one run's `f64` (through `pulp::Scalar`, as
//! [`super::SummaryBuilder`] keeps them) or W runs' `pulp::Simd::f64s` (as runs stepped in
//! lanes keep them), so that a lane's figures are its run's alone, operation for operation. A
//! time not yet reached is NaN.

use pulp::Simd;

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

impl<V: Copy> ChannelFigures<V> {
    /// Nothing observed yet.
    #[inline(always)]
    pub fn new<S: Simd<f64s = V>>(simd: S) -> Self {
        let (zero, none) = (simd.splat_f64s(0.0), simd.splat_f64s(f64::NAN));
        Self {
            max_abs_output: zero,
            margin: simd.splat_f64s(f64::INFINITY),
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
    pub fn observe_state<S: Simd<f64s = V>>(
        &mut self,
        simd: S,
        counted: S::m64s,
        sample: &StateSample<V>,
        dt: V,
        surface: bool,
    ) {
        let StateSample {
            time,
            output,
            eta1,
            sigma,
            lower,
            upper,
            band,
        } = *sample;
        self.max_abs_output = simd.select_f64s(
            counted,
            larger(simd, self.max_abs_output, simd.abs_f64s(output)),
            self.max_abs_output,
        );
        let nearer = smaller(simd, simd.sub_f64s(upper, output), simd.sub_f64s(output, lower));
        self.margin = simd.select_f64s(counted, smaller(simd, self.margin, nearer), self.margin);
        let outside = simd.or_m64s(
            simd.greater_than_f64s(output, upper),
            simd.less_than_f64s(output, lower),
        );
        let with_step = simd.add_f64s(self.time_outside, dt);
        self.time_outside = simd.select_f64s(
            counted,
            simd.select_f64s(outside, with_step, self.time_outside),
            self.time_outside,
        );
        let error = simd.abs_f64s(eta1);
        self.max_abs_error = simd.select_f64s(counted, larger(simd, self.max_abs_error, error), self.max_abs_error);
        if surface {
            let zero = simd.splat_f64s(0.0);
            let crossed = simd.or_m64s(
                simd.and_m64s(
                    simd.greater_than_f64s(self.previous_sigma, zero),
                    simd.less_than_f64s(sigma, zero),
                ),
                simd.and_m64s(
                    simd.less_than_f64s(self.previous_sigma, zero),
                    simd.greater_than_f64s(sigma, zero),
                ),
            );
            let reached = simd.or_m64s(simd.equal_f64s(sigma, zero), crossed);
            let not_yet = is_none(simd, self.reaching_time);
            let now = simd.select_f64s(simd.and_m64s(reached, not_yet), time, self.reaching_time);
            self.reaching_time = simd.select_f64s(counted, now, self.reaching_time);
        }
        self.previous_sigma = simd.select_f64s(counted, sigma, self.previous_sigma);
        let out_of_band = simd.select_f64s(simd.greater_than_f64s(error, band), time, self.last_outside_band);
        self.last_outside_band = simd.select_f64s(counted, out_of_band, self.last_outside_band);
        let squares = simd.add_f64s(self.sum_sq_error, simd.mul_f64s(eta1, eta1));
        self.sum_sq_error = simd.select_f64s(counted, squares, self.sum_sq_error);
    }

    /// Take the input `input` flown at `time` into the chattering in the lanes of `flown`, the
    /// steady-state window starting after `steady_from` (s).
    #[inline(always)]
    pub fn observe_input<S: Simd<f64s = V>>(&mut self, simd: S, flown: S::m64s, input: V, time: V, steady_from: V) {
        let variation = simd.abs_f64s(simd.sub_f64s(input, self.previous_input));
        let varied = simd.and_m64s(flown, simd.not_m64s(is_none(simd, self.previous_input)));
        let total = simd.add_f64s(self.total_variation, variation);
        self.total_variation = simd.select_f64s(varied, total, self.total_variation);
        let steady = simd.and_m64s(varied, simd.greater_than_f64s(time, steady_from));
        let steady_total = simd.add_f64s(self.steady_variation, variation);
        self.steady_variation = simd.select_f64s(steady, steady_total, self.steady_variation);
        self.previous_input = simd.select_f64s(flown, input, self.previous_input);
    }
}

/// The larger of a and b in each lane (b where they are equal).
#[inline(always)]
fn larger<S: Simd>(simd: S, a: S::f64s, b: S::f64s) -> S::f64s {
    simd.select_f64s(simd.greater_than_f64s(a, b), a, b)
}

/// The smaller of a and b in each lane (b where they are equal).
#[inline(always)]
fn smaller<S: Simd>(simd: S, a: S::f64s, b: S::f64s) -> S::f64s {
    simd.select_f64s(simd.less_than_f64s(a, b), a, b)
}

/// The lanes of `v` that hold no time yet (NaN).
#[inline(always)]
fn is_none<S: Simd>(simd: S, v: S::f64s) -> S::m64s {
    simd.not_m64s(simd.equal_f64s(v, v))
}
