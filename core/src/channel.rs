//! The four controlled channels, and [`PerChannel`], a value for each of them. Each channel is
//! the second-order system of eq. 13, ξ̈ = f(ξ) + g(ξ) u + δ; the plant's f and g are in
//! [`crate::plant`].

use std::ops::{Index, IndexMut};

use serde::Serialize;

use pulp::Simd;

use crate::lanes::{Gather, MAX};

/// A controlled output: roll φ, pitch θ, yaw ψ (rad) or altitude z (m, down).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Channel {
    Roll,
    Pitch,
    Yaw,
    Altitude,
}

impl Channel {
    /// Every channel, in the order of every per-channel list in quadviz (the recording's plots
    /// and the summary's rows).
    pub const ALL: [Channel; 4] = [Channel::Roll, Channel::Pitch, Channel::Yaw, Channel::Altitude];

    /// The attitude channels, in the order of a rates or attitude command's values.
    pub const ATTITUDE: [Channel; 3] = [Channel::Roll, Channel::Pitch, Channel::Yaw];

    /// Lower-case name, as used in scenario files and entity paths.
    pub fn name(self) -> &'static str {
        match self {
            Channel::Roll => "roll",
            Channel::Pitch => "pitch",
            Channel::Yaw => "yaw",
            Channel::Altitude => "altitude",
        }
    }

    /// Unit of the output y.
    pub fn unit(self) -> &'static str {
        match self {
            Channel::Altitude => "m",
            _ => "rad",
        }
    }

    /// Name of the channel's input.
    pub fn input_name(self) -> &'static str {
        match self {
            Channel::Roll => "U2",
            Channel::Pitch => "U3",
            Channel::Yaw => "U4",
            Channel::Altitude => "U1",
        }
    }

    /// Unit of the channel's input.
    pub fn input_unit(self) -> &'static str {
        match self {
            Channel::Altitude => "N",
            _ => "N·m",
        }
    }

    /// Position in [`Channel::ALL`].
    fn index(self) -> usize {
        self as usize
    }
}

/// One `T` per channel, indexed by [`Channel`]. Serialised as a list in [`Channel::ALL`] order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(transparent)]
pub struct PerChannel<T>([T; 4]);

impl<T> PerChannel<T> {
    /// Values in [`Channel::ALL`] order (roll, pitch, yaw, altitude), in a constant too.
    pub const fn new(values: [T; 4]) -> Self {
        Self(values)
    }

    /// The value `f(channel)` for each channel.
    pub fn from_fn(mut f: impl FnMut(Channel) -> T) -> Self {
        Self(Channel::ALL.map(&mut f))
    }

    /// The value `f(channel)` for each channel, evaluated in [`Channel::ALL`] order, or the first
    /// error.
    pub fn try_from_fn<E>(mut f: impl FnMut(Channel) -> Result<T, E>) -> Result<Self, E> {
        let [roll, pitch, yaw, altitude] = Channel::ALL;
        Ok(Self([f(roll)?, f(pitch)?, f(yaw)?, f(altitude)?]))
    }

    /// `f` applied to each channel's value.
    pub fn map<U>(self, f: impl FnMut(T) -> U) -> PerChannel<U> {
        PerChannel(self.0.map(f))
    }

    /// Each channel with its value, in [`Channel::ALL`] order.
    pub fn iter(&self) -> impl Iterator<Item = (Channel, &T)> {
        Channel::ALL.into_iter().zip(&self.0)
    }

    /// Each channel with its value, mutably, in [`Channel::ALL`] order.
    pub fn iter_mut(&mut self) -> impl Iterator<Item = (Channel, &mut T)> {
        Channel::ALL.into_iter().zip(&mut self.0)
    }

    /// The values, in [`Channel::ALL`] order.
    pub fn values(&self) -> impl Iterator<Item = &T> {
        self.0.iter()
    }

    /// The values, mutably, in [`Channel::ALL`] order.
    pub fn values_mut(&mut self) -> impl Iterator<Item = &mut T> {
        self.0.iter_mut()
    }
}

impl<T> From<[T; 4]> for PerChannel<T> {
    /// Values in [`Channel::ALL`] order.
    fn from(values: [T; 4]) -> Self {
        Self(values)
    }
}

impl<'a, T> IntoIterator for &'a PerChannel<T> {
    type Item = &'a T;
    type IntoIter = std::slice::Iter<'a, T>;

    /// The values, in [`Channel::ALL`] order.
    fn into_iter(self) -> Self::IntoIter {
        self.0.iter()
    }
}

impl<T> Index<Channel> for PerChannel<T> {
    type Output = T;

    fn index(&self, channel: Channel) -> &T {
        &self.0[channel.index()]
    }
}

impl<T> IndexMut<Channel> for PerChannel<T> {
    fn index_mut(&mut self, channel: Channel) -> &mut T {
        &mut self.0[channel.index()]
    }
}

/// Each channel's value in lanes.
impl<T: Gather> Gather for PerChannel<T> {
    type Lanes<S: Simd> = PerChannel<T::Lanes<S>>;

    #[inline(always)]
    fn gather<S: Simd>(simd: S, each: impl Fn(usize) -> Self) -> Self::Lanes<S> {
        PerChannel(<[T; 4]>::gather(simd, |lane| each(lane).0))
    }

    #[inline(always)]
    fn scatter<S: Simd>(lanes: &Self::Lanes<S>) -> [Self; MAX] {
        <[T; 4]>::scatter::<S>(&lanes.0).map(PerChannel)
    }

    #[inline(always)]
    fn lane<S: Simd>(lanes: &Self::Lanes<S>, lane: usize) -> Self {
        PerChannel(<[T; 4]>::lane::<S>(&lanes.0, lane))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn indexing_follows_the_order_of_all() {
        let names = PerChannel::from_fn(Channel::name);
        for (k, channel) in Channel::ALL.into_iter().enumerate() {
            assert_eq!(names[channel], channel.name());
            assert_eq!(names.values().nth(k), Some(&channel.name()));
        }
        let listed: Vec<Channel> = names.iter().map(|(c, _)| c).collect();
        assert_eq!(listed, Channel::ALL);
    }

    #[test]
    fn serialises_as_a_list() {
        let values = PerChannel::from([1.0, 2.0, 3.0, 4.0]);
        assert_eq!(serde_json::to_string(&values).unwrap(), "[1.0,2.0,3.0,4.0]");
    }
}
