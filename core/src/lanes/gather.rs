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
        if S::F64_LANES == 1 {
            return Lanes::new(simd, S::as_simd_f64s(&[each(0)]).0[0]);
        }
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

    #[inline(always)]
    fn lane<S: Simd>(lanes: &Lanes<S>, lane: usize) -> f64 {
        let mut values = [0.0; MAX];
        S::as_mut_simd_f64s(&mut values).0[0] = lanes.value();
        values[lane.min(S::F64_LANES - 1)]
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
        if S::F64_LANES == 1 {
            let one = each(0);
            return std::array::from_fn(|i| T::gather(simd, |_| one[i]));
        }
        let all = each_lane::<Self, S>(each);
        std::array::from_fn(|i| T::gather(simd, |lane| all[lane][i]))
    }

    #[inline(always)]
    fn scatter<S: Simd>(lanes: &Self::Lanes<S>) -> [Self; MAX] {
        let parts: [[T; MAX]; N] = std::array::from_fn(|i| T::scatter::<S>(&lanes[i]));
        std::array::from_fn(|lane| std::array::from_fn(|i| parts[i][lane]))
    }

    #[inline(always)]
    fn lane<S: Simd>(lanes: &Self::Lanes<S>, lane: usize) -> Self {
        std::array::from_fn(|i| T::lane::<S>(&lanes[i], lane))
    }
}

/// `each(lane)` for every lane of `S`, each asked for once (the lanes past `S`'s repeat the
/// last).
#[inline(always)]
pub fn each_lane<T: Copy, S: Simd>(each: impl Fn(usize) -> T) -> [T; MAX] {
    std::array::from_fn(|lane| each(lane.min(S::F64_LANES - 1)))
}

/// Every lane's value of lanes of `T`, to read lane by lane: scattered at once for wide lanes,
/// and read in place for one (where a scatter would fill every lane there could be).
pub struct Each<'a, T: Gather, S: Simd> {
    lanes: &'a T::Lanes<S>,
    all: Option<[T; MAX]>,
}

impl<'a, T: Gather, S: Simd> Each<'a, T, S> {
    #[inline(always)]
    pub fn new(lanes: &'a T::Lanes<S>) -> Self {
        let all = (S::F64_LANES > 1).then(|| T::scatter::<S>(lanes));
        Self { lanes, all }
    }

    /// Lane `lane`'s value.
    #[inline(always)]
    pub fn get(&self, lane: usize) -> T {
        match &self.all {
            Some(all) => all[lane],
            None => T::lane::<S>(self.lanes, lane),
        }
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
                if S::F64_LANES == 1 {
                    let one = each(0);
                    return $name {
                        $($field: $crate::lanes::Gather::gather(simd, |_| one.$field),)*
                        $($($same: one.$same,)*)?
                    };
                }
                let all = $crate::lanes::each_lane::<Self, S>(each);
                $name {
                    $($field: $crate::lanes::Gather::gather(simd, |lane| all[lane].$field),)*
                    $($($same: all[0].$same,)*)?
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

            #[inline(always)]
            fn lane<S: ::pulp::Simd>(lanes: &Self::Lanes<S>, lane: usize) -> Self {
                $name {
                    $($field: $crate::lanes::Gather::lane::<S>(&lanes.$field, lane),)*
                    $($($same: lanes.$same,)*)?
                }
            }
        }
    };
}
