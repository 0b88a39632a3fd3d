//! [`Real`], and its two kinds: `f64` (one run) and [`Lanes`] (W runs, one per lane).

use std::ops::{Add, BitAnd, BitOr, Div, Mul, Neg, Not, Sub};

use pulp::Simd;

/// A number of one run, or of W runs in lanes, with the operations the simulation takes. The
/// comparisons give a [`Real::Mask`] (a `bool`, or one per lane), and [`Real::select`] takes a
/// value lane by lane: lane code has no branches.
pub trait Real:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + Add<f64, Output = Self>
    + Sub<f64, Output = Self>
    + Mul<f64, Output = Self>
    + Div<f64, Output = Self>
{
    /// Whether a condition holds, in each lane.
    type Mask: Copy + BitAnd<Output = Self::Mask> + BitOr<Output = Self::Mask> + Not<Output = Self::Mask>;

    /// `v` in every lane, of `self`'s kind.
    fn splat(self, v: f64) -> Self;
    /// |self|: the sign bit cleared (NaN stays NaN).
    fn abs(self) -> Self;
    /// √self, correctly rounded.
    fn sqrt(self) -> Self;
    fn less_than(self, other: Self) -> Self::Mask;
    fn less_or_equal(self, other: Self) -> Self::Mask;
    fn greater_than(self, other: Self) -> Self::Mask;
    fn equals(self, other: Self) -> Self::Mask;
    /// `if_true` in the lanes of `mask`, else `if_false`.
    fn select(mask: Self::Mask, if_true: Self, if_false: Self) -> Self;

    /// The lanes that are NaN (a time not yet reached, say).
    #[inline(always)]
    fn is_nan(self) -> Self::Mask {
        !self.equals(self)
    }

    /// The larger of `self` and `other` in each lane (`other` where they are equal).
    #[inline(always)]
    fn larger(self, other: Self) -> Self {
        Self::select(self.greater_than(other), self, other)
    }

    /// The smaller of `self` and `other` in each lane (`other` where they are equal).
    #[inline(always)]
    fn smaller(self, other: Self) -> Self {
        Self::select(self.less_than(other), self, other)
    }

    /// sgn with sgn(0) = 0 and sgn(NaN) = 0 (docs/model.md), unlike `f64::signum`.
    #[inline(always)]
    fn sgn(self) -> Self {
        let zero = self.splat(0.0);
        let negative = Self::select(self.less_than(zero), self.splat(-1.0), zero);
        Self::select(self.greater_than(zero), self.splat(1.0), negative)
    }

    /// `self` clamped to [`low`, `high`] (NaN stays NaN), as `f64::clamp` does it.
    #[inline(always)]
    fn clamp_to(self, low: Self, high: Self) -> Self {
        let above = Self::select(self.less_than(low), low, self);
        Self::select(above.greater_than(high), high, above)
    }

    /// `self` clamped to [−1, 1] (NaN stays NaN, as with `f64::clamp`).
    #[inline(always)]
    fn sat(self) -> Self {
        let (low, high) = (self.splat(-1.0), self.splat(1.0));
        let below = Self::select(self.less_than(low), low, self);
        Self::select(self.greater_than(high), high, below)
    }
}

impl Real for f64 {
    type Mask = bool;

    #[inline(always)]
    fn splat(self, v: f64) -> Self {
        v
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f64::abs(self)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn less_than(self, other: Self) -> bool {
        self < other
    }
    #[inline(always)]
    fn less_or_equal(self, other: Self) -> bool {
        self <= other
    }
    #[inline(always)]
    fn greater_than(self, other: Self) -> bool {
        self > other
    }
    #[inline(always)]
    fn equals(self, other: Self) -> bool {
        self == other
    }
    #[inline(always)]
    fn select(mask: bool, if_true: Self, if_false: Self) -> Self {
        if mask { if_true } else { if_false }
    }
}

/// W runs' values, one per lane, and the instructions that hold them (`S`, zero-sized).
pub struct Lanes<S: Simd> {
    simd: S,
    value: S::f64s,
}

impl<S: Simd> Clone for Lanes<S> {
    #[inline(always)]
    fn clone(&self) -> Self {
        *self
    }
}

impl<S: Simd> Copy for Lanes<S> {}

/// W runs' conditions, one per lane.
pub struct Mask<S: Simd> {
    simd: S,
    mask: S::m64s,
}

impl<S: Simd> Clone for Mask<S> {
    #[inline(always)]
    fn clone(&self) -> Self {
        *self
    }
}

impl<S: Simd> Copy for Mask<S> {}

impl<S: Simd> Lanes<S> {
    /// The lanes of `value`.
    #[inline(always)]
    pub fn new(simd: S, value: S::f64s) -> Self {
        Self { simd, value }
    }

    /// `v` in every lane.
    #[inline(always)]
    pub fn splat_in(simd: S, v: f64) -> Self {
        Self::new(simd, simd.splat_f64s(v))
    }

    /// The lanes as `pulp` holds them.
    #[inline(always)]
    pub fn value(self) -> S::f64s {
        self.value
    }
}

impl<S: Simd> Mask<S> {
    #[inline(always)]
    pub fn new(simd: S, mask: S::m64s) -> Self {
        Self { simd, mask }
    }

    /// The same condition `set` in every lane.
    #[inline(always)]
    pub fn splat_in(simd: S, set: bool) -> Self {
        let zero = simd.splat_f64s(0.0);
        let mask = if set {
            simd.equal_f64s(zero, zero)
        } else {
            simd.less_than_f64s(zero, zero)
        };
        Self { simd, mask }
    }

    /// The mask as `pulp` holds it.
    #[inline(always)]
    pub fn value(self) -> S::m64s {
        self.mask
    }

    /// The instructions this mask is computed with.
    #[inline(always)]
    pub fn simd(self) -> S {
        self.simd
    }
}

macro_rules! binary {
    ($trait:ident, $method:ident, $op:ident) => {
        impl<S: Simd> $trait for Lanes<S> {
            type Output = Self;
            #[inline(always)]
            fn $method(self, other: Self) -> Self {
                Self::new(self.simd, self.simd.$op(self.value, other.value))
            }
        }

        impl<S: Simd> $trait<f64> for Lanes<S> {
            type Output = Self;
            #[inline(always)]
            fn $method(self, other: f64) -> Self {
                Self::new(self.simd, self.simd.$op(self.value, self.simd.splat_f64s(other)))
            }
        }
    };
}

binary!(Add, add, add_f64s);
binary!(Sub, sub, sub_f64s);
binary!(Mul, mul, mul_f64s);
binary!(Div, div, div_f64s);

impl<S: Simd> Neg for Lanes<S> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Self::new(self.simd, self.simd.neg_f64s(self.value))
    }
}

impl<S: Simd> BitAnd for Mask<S> {
    type Output = Self;
    #[inline(always)]
    fn bitand(self, other: Self) -> Self {
        Self::new(self.simd, self.simd.and_m64s(self.mask, other.mask))
    }
}

impl<S: Simd> BitOr for Mask<S> {
    type Output = Self;
    #[inline(always)]
    fn bitor(self, other: Self) -> Self {
        Self::new(self.simd, self.simd.or_m64s(self.mask, other.mask))
    }
}

impl<S: Simd> Not for Mask<S> {
    type Output = Self;
    #[inline(always)]
    fn not(self) -> Self {
        Self::new(self.simd, self.simd.not_m64s(self.mask))
    }
}

impl<S: Simd> Real for Lanes<S> {
    type Mask = Mask<S>;

    #[inline(always)]
    fn splat(self, v: f64) -> Self {
        Self::splat_in(self.simd, v)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        Self::new(self.simd, self.simd.abs_f64s(self.value))
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        Self::new(self.simd, self.simd.sqrt_f64s(self.value))
    }
    #[inline(always)]
    fn less_than(self, other: Self) -> Mask<S> {
        Mask::new(self.simd, self.simd.less_than_f64s(self.value, other.value))
    }
    #[inline(always)]
    fn less_or_equal(self, other: Self) -> Mask<S> {
        Mask::new(self.simd, self.simd.less_than_or_equal_f64s(self.value, other.value))
    }
    #[inline(always)]
    fn greater_than(self, other: Self) -> Mask<S> {
        Mask::new(self.simd, self.simd.greater_than_f64s(self.value, other.value))
    }
    #[inline(always)]
    fn equals(self, other: Self) -> Mask<S> {
        Mask::new(self.simd, self.simd.equal_f64s(self.value, other.value))
    }
    #[inline(always)]
    fn select(mask: Mask<S>, if_true: Self, if_false: Self) -> Self {
        Self::new(
            mask.simd,
            mask.simd.select_f64s(mask.mask, if_true.value, if_false.value),
        )
    }
}
