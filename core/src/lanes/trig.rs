//! sin and cos over lanes. libm's exist only for one value at a time, so these are computed from
//! operations that round the same at every width: no fused multiply-add, no table, and no branch
//! (a lane's quadrant is chosen by a select). One run uses the same function at `V = f64`.

use super::Real;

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
fn round<V: Real>(v: V) -> V {
    v + ROUNDER - ROUNDER
}

/// A polynomial by Horner's rule, highest power first.
#[inline(always)]
fn horner<V: Real>(coefficients: &[f64; 6], v: V) -> V {
    let mut sum = v.splat(coefficients[0]);
    for c in &coefficients[1..] {
        sum = sum * v + *c;
    }
    sum
}

/// (sin x, cos x) of each lane, within about 1 ulp for |x| up to 8 · 10⁸ (tested against
/// libm); NaN for an infinite or NaN x.
#[inline(always)]
pub fn sin_cos<V: Real>(x: V) -> (V, V) {
    // x = j·π/2 + z with j the nearest integer to 2x/π, so |z| ≤ π/4.
    let j = round(x * TWO_OVER_PI);
    let z = x - j * PIO2_1 - j * PIO2_2 - j * PIO2_3;
    let zz = z * z;
    let s = z + z * zz * horner(&SIN, zz);
    let c = x.splat(1.0) - zz * 0.5 + zz * zz * horner(&COS, zz);
    // The quadrant q = j mod 4, exactly: floor(j/4) is the integer nearest to (j − 1.5)/4.
    let k = round((j - 1.5) / 4.0);
    let q = j - k * 4.0;
    let is = |value: f64| q.equals(q.splat(value));
    // sin x = (s, c, −s, −c) and cos x = (c, −s, −c, s) in quadrants 0, 1, 2, 3.
    let swap = is(1.0) | is(3.0);
    let sin_negative = is(2.0) | is(3.0);
    let cos_negative = is(1.0) | is(2.0);
    let sin = V::select(swap, c, s);
    let cos = V::select(swap, s, c);
    (V::select(sin_negative, -sin, sin), V::select(cos_negative, -cos, cos))
}

/// (sin x, cos x) for one value: [`sin_cos`] at `V = f64`.
#[inline]
pub fn sin_cos1(x: f64) -> (f64, f64) {
    sin_cos(x)
}
