//! Moving values between runs and lanes: [`Gather`], for a number, a mask, an array, and (by
//! [`lanewise!`](crate::lanewise), once per struct) every struct the lanes hold.

use pulp::Simd;

use super::{Lanes, Mask};

/// The widest lanes there are (AVX-512's 8 f64).
pub const MAX: usize = 8;

/// A value of one run that W runs hold in lanes as [`Gather::Lanes`]: an `f64` as [`Lanes`], a
/// `bool` as a [`Mask`], a struct `T<f64>` as `T<Lanes<S>>`.
pub trait Gather: Copy {
    type Lanes<S: Simd>: Copy;

    /// `each(lane)` in each of `S`'s lanes (no lane past them is asked for).
    fn gather<S: Simd>(simd: S, each: impl Fn(usize) -> Self) -> Self::Lanes<S>;

    /// Every lane's value (lanes past `S`'s repeat the last one).
    fn scatter<S: Simd>(lanes: &Self::Lanes<S>) -> [Self; MAX];

    /// Lane `lane`'s value.
    #[inline(always)]
    fn lane<S: Simd>(lanes: &Self::Lanes<S>, lane: usize) -> Self {
        Self::scatter::<S>(lanes)[lane]
    }
}

impl Gather for f64 {
    type Lanes<S: Simd> = Lanes<S>;

    #[inline(always)]
    fn gather<S: Simd>(simd: S, each: impl Fn(usize) -> Self) -> Lanes<S> {
        let values: [f64; MAX] = std::array::from_fn(|lane| if lane < S::F64_LANES { each(lane) } else { 0.0 });
        Lanes::new(simd, S::as_simd_f64s(&values).0[0])
    }

    #[inline(always)]
    fn scatter<S: Simd>(lanes: &Lanes<S>) -> [f64; MAX] {
        let mut values = [0.0; MAX];
        S::as_mut_simd_f64s(&mut values).0[0] = lanes.value();
        let last = values[S::F64_LANES - 1];
        values[S::F64_LANES..].fill(last);
        values
    }
}

impl Gather for bool {
    type Lanes<S: Simd> = Mask<S>;

    #[inline(always)]
    fn gather<S: Simd>(simd: S, each: impl Fn(usize) -> Self) -> Mask<S> {
        let ones = f64::gather(simd, |lane| f64::from(u8::from(each(lane))));
        Mask::new(simd, simd.greater_than_f64s(ones.value(), simd.splat_f64s(0.5)))
    }

    #[inline(always)]
    fn scatter<S: Simd>(mask: &Mask<S>) -> [bool; MAX] {
        let simd = mask.simd();
        let ones = simd.select_f64s(mask.value(), simd.splat_f64s(1.0), simd.splat_f64s(0.0));
        f64::scatter::<S>(&Lanes::new(simd, ones)).map(|v| v != 0.0)
    }
}

impl<T: Gather, const N: usize> Gather for [T; N] {
    type Lanes<S: Simd> = [T::Lanes<S>; N];

    #[inline(always)]
    fn gather<S: Simd>(simd: S, each: impl Fn(usize) -> Self) -> Self::Lanes<S> {
        std::array::from_fn(|i| T::gather(simd, |lane| each(lane)[i]))
    }

    #[inline(always)]
    fn scatter<S: Simd>(lanes: &Self::Lanes<S>) -> [Self; MAX] {
        let parts: [[T; MAX]; N] = std::array::from_fn(|i| T::scatter::<S>(&lanes[i]));
        std::array::from_fn(|lane| std::array::from_fn(|i| parts[i][lane]))
    }
}

/// [`Gather`] for a struct `$name<V>` of numbers (`V`), of other such structs and arrays of them,
/// field by field; the fields after `same` are alike in every lane (a law, an option), taken
/// from the first.
#[macro_export]
macro_rules! lanewise {
    ($name:ident { $($field:ident),* $(,)? } $(same { $($same:ident),* $(,)? })?) => {
        impl $crate::lanes::Gather for $name<f64> {
            type Lanes<S: ::pulp::Simd> = $name<$crate::lanes::Lanes<S>>;

            #[inline(always)]
            fn gather<S: ::pulp::Simd>(simd: S, each: impl Fn(usize) -> Self) -> Self::Lanes<S> {
                $name {
                    $($field: $crate::lanes::Gather::gather(simd, |lane| each(lane).$field),)*
                    $($($same: each(0).$same,)*)?
                }
            }

            #[inline(always)]
            fn scatter<S: ::pulp::Simd>(lanes: &Self::Lanes<S>) -> [Self; $crate::lanes::MAX] {
                $(let $field = $crate::lanes::Gather::scatter::<S>(&lanes.$field);)*
                ::std::array::from_fn(|lane| $name {
                    $($field: $field[lane],)*
                    $($($same: lanes.$same,)*)?
                })
            }
        }
    };
}
