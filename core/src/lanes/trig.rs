//! sin, cos and atan over lanes. libm's exist only for one value at a time, so these are computed from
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
fn horner<V: Real>(coefficients: &[f64], v: V) -> V {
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

/// tan(3π/8), above which atan reduces x to −1/x.
#[expect(clippy::excessive_precision, reason = "Cephes's digits, as published")]
const TAN_3PI_8: f64 = 2.414_213_562_373_095_048_80;

/// π/2's and π/4's bits beyond an f64 (Cephes `MOREBITS`, and half of it).
#[expect(clippy::excessive_precision, reason = "Cephes's digits, as published")]
const MOREBITS: f64 = 6.123_233_995_736_765_886_130e-17;

/// atan z = z + z³ P(z²)/Q(z²) on |z| ≤ 0.66 (Cephes `atan.c`, highest power first; Q's leading
/// coefficient is 1).
#[expect(clippy::excessive_precision, reason = "Cephes's digits, as published")]
const ATAN_P: [f64; 5] = [
    -8.750_608_600_031_904_122_785e-1,
    -1.615_753_718_733_365_076_637e1,
    -7.500_855_792_314_704_667_340e1,
    -1.228_866_684_490_136_173_410e2,
    -6.485_021_904_942_025_371_773e1,
];
#[expect(clippy::excessive_precision, reason = "Cephes's digits, as published")]
const ATAN_Q: [f64; 6] = [
    1.0,
    2.485_846_490_142_306_297_962e1,
    1.650_270_098_316_988_542_046e2,
    4.328_810_604_912_902_668_951e2,
    4.853_903_996_359_136_964_868e2,
    1.945_506_571_482_613_964_425e2,
];

/// atan x of each lane, rad, within about 1 ulp (tested against libm), with Cephes's reduction
/// chosen per lane by a select: |x| > tan(3π/8) as π/2 + atan(−1/|x|), |x| > 0.66 as
/// π/4 + atan((|x| − 1)/(|x| + 1)).
#[inline(always)]
pub fn atan<V: Real>(x: V) -> V {
    let a = x.abs();
    let one = x.splat(1.0);
    let far = a.greater_than(x.splat(TAN_3PI_8));
    let middle = !far & a.greater_than(x.splat(0.66));
    let z = V::select(far, -(one / a), V::select(middle, (a - one) / (a + one), a));
    let base = V::select(
        far,
        x.splat(std::f64::consts::FRAC_PI_2),
        V::select(middle, x.splat(std::f64::consts::FRAC_PI_4), x.splat(0.0)),
    );
    let extra = V::select(
        far,
        x.splat(MOREBITS),
        V::select(middle, x.splat(0.5 * MOREBITS), x.splat(0.0)),
    );
    let zz = z * z;
    let y = base + (z * (zz * horner(&ATAN_P, zz) / horner(&ATAN_Q, zz)) + z + extra);
    V::select(x.less_than(x.splat(0.0)), -y, y)
}

/// (sin x, cos x) for one value: [`sin_cos`] at `V = f64`.
#[inline]
pub fn sin_cos1(x: f64) -> (f64, f64) {
    sin_cos(x)
}
