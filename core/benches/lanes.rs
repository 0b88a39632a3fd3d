//! `cargo bench -p quadviz-core --bench lanes`: the lanes' sin and cos per value, at one lane and
//! at each width this CPU has (AVX2: 4, AVX-512: 8), against libm's `f64::sin_cos`. Medians of 9
//! timings of 200 passes over 4096 angles in [−π, π], all measured in this run.

use std::hint::black_box;
use std::time::Instant;

use pulp::{Simd, WithSimd};
use quadviz_core::lanes::{Lanes, sin_cos, sin_cos1};

const VALUES: usize = 4096;
const PASSES: usize = 200;
const TIMINGS: usize = 9;

/// Sum of sin + cos over `values` at the width of `S` (the sum keeps the work).
struct Pass<'a>(&'a [f64]);

impl WithSimd for Pass<'_> {
    type Output = f64;

    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) -> f64 {
        let (head, tail) = S::as_simd_f64s(self.0);
        let mut acc = simd.splat_f64s(0.0);
        for lanes in head {
            let (s, c) = sin_cos(Lanes::new(simd, *lanes));
            acc = simd.add_f64s(acc, (s + c).value());
        }
        let lanes: &[f64] = bytemuck::cast_slice(std::slice::from_ref(&acc));
        lanes.iter().sum::<f64>() + tail.iter().map(|x| sin_cos1(*x).0).sum::<f64>()
    }
}

/// Median ns per value of `pass` over the values.
fn ns_per_value(mut pass: impl FnMut() -> f64) -> f64 {
    let mut timings: Vec<f64> = (0..TIMINGS)
        .map(|_| {
            let start = Instant::now();
            for _ in 0..PASSES {
                black_box(pass());
            }
            start.elapsed().as_secs_f64() * 1e9 / (PASSES * VALUES) as f64
        })
        .collect();
    timings.sort_by(f64::total_cmp);
    timings[TIMINGS / 2]
}

fn main() {
    let values: Vec<f64> = (0..VALUES)
        .map(|k| -std::f64::consts::PI + 2.0 * std::f64::consts::PI * k as f64 / VALUES as f64)
        .collect();
    let values = black_box(values);
    let libm = ns_per_value(|| {
        values
            .iter()
            .map(|x| {
                let (s, c) = x.sin_cos();
                s + c
            })
            .sum()
    });
    let one = ns_per_value(|| Simd::vectorize(pulp::Scalar::new(), Pass(&values)));
    println!(
        "sin_cos per value: libm {libm:.2} ns; lanes, 1 wide: {one:.2} ns ({:.2}× libm)",
        libm / one
    );
    #[cfg(target_arch = "x86_64")]
    {
        if let Some(v3) = pulp::x86::V3::try_new() {
            let four = ns_per_value(|| Simd::vectorize(v3, Pass(&values)));
            println!(
                "  4 wide (AVX2): {four:.2} ns ({:.1}× one lane, {:.1}× libm)",
                one / four,
                libm / four
            );
        }
        if let Some(v4) = pulp::x86::V4::try_new() {
            let eight = ns_per_value(|| Simd::vectorize(v4, Pass(&values)));
            println!(
                "  8 wide (AVX-512): {eight:.2} ns ({:.1}× one lane, {:.1}× libm)",
                one / eight,
                libm / eight
            );
        }
    }
}
