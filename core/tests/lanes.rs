//! The lanes' sin, cos and atan: within about 1 ulp of libm's, and the same bits at every lane width
//! (one value at a time, AVX2's 4 and AVX-512's 8), so that a run's numbers do not depend on the
//! width it was stepped at.

use pulp::{Simd, WithSimd};
use quadviz_core::lanes::{Lanes, atan, sin_cos, sin_cos1};

#[path = "support/widths.rs"]
mod widths;
use widths::at_every_width;

/// Distance in units in the last place between `a` and the libm value `b`.
fn ulps(a: f64, b: f64) -> f64 {
    if a == b {
        return 0.0;
    }
    let spacing = f64::EPSILON * b.abs().max(f64::MIN_POSITIVE);
    (a - b).abs() / spacing
}

/// Values across the ranges a simulation feeds sin and cos: angles, and ω t + φ up to 10⁶ rad,
/// with the multiples of π/4 and their neighbours, where the quadrants change.
fn samples() -> Vec<f64> {
    let mut values = Vec::new();
    let mut state = 0x2545_f491_4f6c_dd1d_u64;
    let mut uniform = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    for scale in [1e-3, 1.0, 4.0, 100.0, 1e4, 1e6] {
        for _ in 0..50_000 {
            values.push((2.0 * uniform() - 1.0) * scale);
        }
    }
    for k in -400..=400 {
        let x = f64::from(k) * std::f64::consts::FRAC_PI_4;
        values.extend([x, x.next_up(), x.next_down()]);
    }
    values.extend([0.0, -0.0, 1e-300, -1e-300, 5e-324]);
    values
}

#[test]
fn sin_and_cos_are_within_about_an_ulp_of_libm() {
    let (mut worst_sin, mut worst_cos) = (0.0_f64, 0.0_f64);
    for x in samples() {
        let (s, c) = sin_cos1(x);
        let (ls, lc) = x.sin_cos();
        // Near a zero of the function the result is tiny; measure against the unit of the
        // argument's reduction (|z| ≤ π/4) there.
        let floor = f64::EPSILON * 1e-3;
        worst_sin = worst_sin.max(if ls.abs() < 1e-3 {
            (s - ls).abs() / floor
        } else {
            ulps(s, ls)
        });
        worst_cos = worst_cos.max(if lc.abs() < 1e-3 {
            (c - lc).abs() / floor
        } else {
            ulps(c, lc)
        });
    }
    eprintln!("worst: sin {worst_sin:.3} ulp, cos {worst_cos:.3} ulp");
    assert!(worst_sin <= 1.0, "sin: {worst_sin} ulp");
    assert!(worst_cos <= 1.0, "cos: {worst_cos} ulp");
}

#[test]
fn sin_and_cos_of_non_finite_values_are_nan() {
    for x in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let (s, c) = sin_cos1(x);
        assert!(s.is_nan() && c.is_nan(), "{x}");
    }
}

/// Every value of `values` through `sin_cos` at the width of `S`, lane by lane.
struct AtWidth<'a>(&'a [f64]);

impl WithSimd for AtWidth<'_> {
    type Output = Vec<(f64, f64)>;

    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) -> Self::Output {
        let (head, tail) = S::as_simd_f64s(self.0);
        let mut out = Vec::with_capacity(self.0.len());
        for lanes in head {
            let (s, c) = sin_cos(Lanes::new(simd, *lanes));
            let (s, c) = (s.value(), c.value());
            let s: &[f64] = bytemuck::cast_slice(std::slice::from_ref(&s));
            let c: &[f64] = bytemuck::cast_slice(std::slice::from_ref(&c));
            out.extend(s.iter().copied().zip(c.iter().copied()));
        }
        out.extend(tail.iter().map(|x| sin_cos1(*x)));
        out
    }
}

#[test]
fn every_lane_width_gives_the_same_bits() {
    let values = samples();
    let one: Vec<(f64, f64)> = values.iter().map(|x| sin_cos1(*x)).collect();
    let same = |a: &(f64, f64), b: &(f64, f64)| a.0.to_bits() == b.0.to_bits() && a.1.to_bits() == b.1.to_bits();
    let mut widths = Vec::new();
    for (width, got) in at_every_width(|| AtWidth(&values)) {
        assert!(
            got.iter().zip(&one).all(|(a, b)| same(a, b)),
            "{width} lanes differ from one value at a time"
        );
        widths.push(width);
    }
    eprintln!("lane widths compared with one lane: {widths:?}");
}

/// Values atan meets: tilts' tangents, and either side of Cephes's reduction points 0.66 and
/// tan(3π/8), out to 10³⁰⁰.
fn tangents() -> Vec<f64> {
    let mut values: Vec<f64> = samples().into_iter().filter(|x| x.is_finite()).collect();
    for edge in [0.66, 2.414_213_562_373_095, 1.0] {
        for x in [edge, -edge] {
            values.extend([x, f64::next_up(x), f64::next_down(x)]);
        }
    }
    values.extend([1e30, -1e30, 1e300, f64::MAX, f64::INFINITY, f64::NEG_INFINITY]);
    values
}

#[test]
fn atan_is_within_about_an_ulp_of_libm() {
    let mut worst = 0.0_f64;
    for x in tangents() {
        let (ours, libm) = (atan(x), x.atan());
        worst = worst.max(ulps(ours, libm));
    }
    eprintln!("worst: atan {worst:.3} ulp");
    assert!(worst <= 1.0, "atan: {worst} ulp");
    assert!(atan(f64::NAN).is_nan());
}

/// Every value of `values` through `atan` at the width of `S`, lane by lane.
struct AtanAtWidth<'a>(&'a [f64]);

impl WithSimd for AtanAtWidth<'_> {
    type Output = Vec<f64>;

    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) -> Self::Output {
        let (head, tail) = S::as_simd_f64s(self.0);
        let mut out = Vec::with_capacity(self.0.len());
        for lanes in head {
            let y = atan(Lanes::new(simd, *lanes)).value();
            out.extend_from_slice(bytemuck::cast_slice(std::slice::from_ref(&y)));
        }
        out.extend(tail.iter().map(|x| atan(*x)));
        out
    }
}

#[test]
fn atan_gives_the_same_bits_at_every_lane_width() {
    let values = tangents();
    let one: Vec<u64> = values.iter().map(|x| atan(*x).to_bits()).collect();
    for (width, got) in at_every_width(|| AtanAtWidth(&values)) {
        assert!(
            got.iter().map(|y| y.to_bits()).eq(one.iter().copied()),
            "{width} lanes differ from one value at a time"
        );
    }
}
