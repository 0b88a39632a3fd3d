//! Arithmetic over lanes: one implementation for one run (`f64`, through `pulp::Scalar`) and for
//! W runs at once (pulp's SIMD types, W = 4 with AVX2 or 8 with AVX-512, chosen at run time).
//!
//! A run's numbers must not depend on its lane or on W. The basic IEEE operations (+, −, ×, ÷,
//! √) are correctly rounded at every width, but libm's sin and cos exist only for one value at a
//! time. So this module computes them from operations that round the same at every width: no
//! fused multiply-add, no table, and no branch (a lane's quadrant is chosen by a select). The
//! scalar path uses the same functions, so it is the one-lane case of the batched arithmetic.

use pulp::Simd;

/// 1.5 · 2⁵²: adding and subtracting it rounds any |v| < 2⁵¹ to the nearest integer (ties to
/// even), exactly, at every width.
const ROUNDER: f64 = 6_755_399_441_055_744.0;

/// 2/π.
const TWO_OVER_PI: f64 = std::f64::consts::FRAC_2_PI;

/// π/2 in three parts (Cephes's π/4 split, doubled): j · `PIO2_1` and j · `PIO2_2` are exact for
/// |j| < 2²⁹, so that x − j·π/2 loses nothing to cancellation for |x| up to about 8 · 10⁸.
#[expect(clippy::excessive_precision, reason = "Cephes's digits, as published")]
const PIO2_1: f64 = 2.0 * 7.853_981_256_484_985_351_56e-1;
#[expect(clippy::excessive_precision, reason = "Cephes's digits, as published")]
const PIO2_2: f64 = 2.0 * 3.774_894_707_930_798_176_68e-8;
#[expect(clippy::excessive_precision, reason = "Cephes's digits, as published")]
const PIO2_3: f64 = 2.0 * 2.695_151_429_079_059_526_45e-15;

/// sin z = z + z³ P(z²) on |z| ≤ π/4 (Cephes `sincof`, highest power first).
#[expect(clippy::excessive_precision, reason = "Cephes's digits, as published")]
const SIN: [f64; 6] = [
    1.589_623_015_765_465_680_60e-10,
    -2.505_074_776_285_780_728_66e-8,
    2.755_731_362_138_572_452_13e-6,
    -1.984_126_982_958_953_859_96e-4,
    8.333_333_333_322_118_588_78e-3,
    -1.666_666_666_666_663_072_95e-1,
];

/// cos z = 1 − z²/2 + z⁴ Q(z²) on |z| ≤ π/4 (Cephes `coscof`, highest power first).
#[expect(clippy::excessive_precision, reason = "Cephes's digits, as published")]
const COS: [f64; 6] = [
    -1.135_853_652_138_768_173_00e-11,
    2.087_570_084_197_473_167_78e-9,
    -2.755_731_417_929_673_881_12e-7,
    2.480_158_728_885_170_453_48e-5,
    -1.388_888_888_887_305_641_16e-3,
    4.166_666_666_666_659_292_18e-2,
];

/// The nearest integer to each lane of `v` (|v| < 2⁵¹).
#[inline(always)]
fn round<S: Simd>(simd: S, v: S::f64s) -> S::f64s {
    let rounder = simd.splat_f64s(ROUNDER);
    simd.sub_f64s(simd.add_f64s(v, rounder), rounder)
}

/// A polynomial by Horner's rule, highest power first.
#[inline(always)]
fn horner<S: Simd>(simd: S, coefficients: &[f64; 6], v: S::f64s) -> S::f64s {
    let mut sum = simd.splat_f64s(coefficients[0]);
    for c in &coefficients[1..] {
        sum = simd.add_f64s(simd.mul_f64s(sum, v), simd.splat_f64s(*c));
    }
    sum
}

/// (sin x, cos x) of each lane, within about 1 ulp for |x| up to 8 · 10⁸ (tested against
/// libm); NaN for an infinite or NaN x.
#[inline(always)]
pub fn sin_cos<S: Simd>(simd: S, x: S::f64s) -> (S::f64s, S::f64s) {
    // x = j·π/2 + z with j the nearest integer to 2x/π, so |z| ≤ π/4.
    let j = round(simd, simd.mul_f64s(x, simd.splat_f64s(TWO_OVER_PI)));
    let mut z = simd.sub_f64s(x, simd.mul_f64s(j, simd.splat_f64s(PIO2_1)));
    z = simd.sub_f64s(z, simd.mul_f64s(j, simd.splat_f64s(PIO2_2)));
    z = simd.sub_f64s(z, simd.mul_f64s(j, simd.splat_f64s(PIO2_3)));
    let zz = simd.mul_f64s(z, z);
    let s = simd.add_f64s(z, simd.mul_f64s(simd.mul_f64s(z, zz), horner(simd, &SIN, zz)));
    let c = simd.add_f64s(
        simd.sub_f64s(simd.splat_f64s(1.0), simd.mul_f64s(simd.splat_f64s(0.5), zz)),
        simd.mul_f64s(simd.mul_f64s(zz, zz), horner(simd, &COS, zz)),
    );
    // The quadrant q = j mod 4, exactly: floor(j/4) is the integer nearest to (j − 1.5)/4.
    let four = simd.splat_f64s(4.0);
    let k = round(simd, simd.div_f64s(simd.sub_f64s(j, simd.splat_f64s(1.5)), four));
    let q = simd.sub_f64s(j, simd.mul_f64s(k, four));
    let is = |value: f64| simd.equal_f64s(q, simd.splat_f64s(value));
    // sin x = (s, c, −s, −c) and cos x = (c, −s, −c, s) in quadrants 0, 1, 2, 3.
    let swap = simd.or_m64s(is(1.0), is(3.0));
    let sin_negative = simd.or_m64s(is(2.0), is(3.0));
    let cos_negative = simd.or_m64s(is(1.0), is(2.0));
    let sin = simd.select_f64s(swap, c, s);
    let cos = simd.select_f64s(swap, s, c);
    (
        simd.select_f64s(sin_negative, simd.neg_f64s(sin), sin),
        simd.select_f64s(cos_negative, simd.neg_f64s(cos), cos),
    )
}

/// (sin x, cos x) for one value: [`sin_cos`] on one lane.
#[inline]
pub fn sin_cos1(x: f64) -> (f64, f64) {
    sin_cos(pulp::Scalar::new(), x)
}

/// sin x for one value (its cosine comes free, and is dropped).
#[inline]
pub fn sin1(x: f64) -> f64 {
    sin_cos1(x).0
}
