//! The plant's state and input, with named access: nothing outside this file knows the layout.

use std::ops::{Add, Mul, Sub};

use nalgebra::{SVector, Vector4};

use crate::channel::{Channel, PerChannel};

/// The 12-state plant state `[φ, φ̇, θ, θ̇, ψ, ψ̇, z, ż, x, ẋ, y, ẏ]` (rad, m, per s), z down.
/// A plant's derivative ẋ has the same layout, and the same type.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct State(SVector<f64, 12>);

/// Index of a channel's output y; its rate ẏ follows it.
pub(super) fn output_index(channel: Channel) -> usize {
    match channel {
        Channel::Roll => 0,
        Channel::Pitch => 2,
        Channel::Yaw => 4,
        Channel::Altitude => 6,
    }
}

/// Index of the horizontal x; then ẋ, y, ẏ.
pub(super) const HORIZONTAL: usize = 8;

impl State {
    /// At rest, level, at the origin.
    pub fn zeros() -> Self {
        Self(SVector::zeros())
    }

    /// The channel's output y: φ, θ, ψ (rad) or z (m, down).
    pub fn output(&self, channel: Channel) -> f64 {
        self.0[output_index(channel)]
    }

    /// The rate ẏ of the channel's output, per s.
    pub fn rate(&self, channel: Channel) -> f64 {
        self.0[output_index(channel) + 1]
    }

    /// Set the channel's output y and its rate ẏ.
    pub fn set_output(&mut self, channel: Channel, value: f64, rate: f64) {
        let i = output_index(channel);
        self.0[i] = value;
        self.0[i + 1] = rate;
    }

    /// The Euler angles `[φ, θ, ψ]`, rad.
    pub fn angles(&self) -> [f64; 3] {
        [Channel::Roll, Channel::Pitch, Channel::Yaw].map(|c| self.output(c))
    }

    /// The uncontrolled horizontal motion `[x, y, ẋ, ẏ]`, m and m/s.
    pub fn horizontal(&self) -> [f64; 4] {
        let h = HORIZONTAL;
        [self.0[h], self.0[h + 2], self.0[h + 1], self.0[h + 3]]
    }

    /// The position `[x, y, z]`, m (z down).
    pub fn position(&self) -> [f64; 3] {
        let h = HORIZONTAL;
        [self.0[h], self.0[h + 2], self.output(Channel::Altitude)]
    }

    /// Every component in the plant's order x1..x12: φ, φ̇, θ, θ̇, ψ, ψ̇, z, ż, x, ẋ, y, ẏ.
    pub fn to_array(&self) -> [f64; 12] {
        self.0.into()
    }

    /// The state of components x1..x12 in the plant's order (see [`Self::to_array`]).
    pub fn from_array(components: [f64; 12]) -> Self {
        Self(components.into())
    }

    /// Set the horizontal motion `[x, y, ẋ, ẏ]`, m and m/s.
    pub fn set_horizontal(&mut self, [x, y, vx, vy]: [f64; 4]) {
        let h = HORIZONTAL;
        (self.0[h], self.0[h + 1], self.0[h + 2], self.0[h + 3]) = (x, vx, y, vy);
    }

    /// Every component, in no particular order: for checks that look at all of them.
    pub fn components(&self) -> impl Iterator<Item = f64> + '_ {
        self.0.iter().copied()
    }

    /// The largest |component|.
    pub fn max_abs(&self) -> f64 {
        self.0.amax()
    }
}

impl Add for State {
    type Output = State;

    fn add(self, other: State) -> State {
        State(self.0 + other.0)
    }
}

impl Sub for State {
    type Output = State;

    fn sub(self, other: State) -> State {
        State(self.0 - other.0)
    }
}

impl Mul<f64> for State {
    type Output = State;

    fn mul(self, k: f64) -> State {
        State(self.0 * k)
    }
}

/// The plant input: U1 (total thrust, N) and U2, U3, U4 (roll, pitch, yaw torques, N·m).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Inputs(Vector4<f64>);

impl Inputs {
    /// `[U1, U2, U3, U4]`, N and N·m.
    pub fn new(u1: f64, u2: f64, u3: f64, u4: f64) -> Self {
        Self(Vector4::new(u1, u2, u3, u4))
    }

    /// No thrust, no torque.
    pub fn zeros() -> Self {
        Self::default()
    }

    /// The inputs the channels' laws set, each its own ([`Self::channel`]).
    pub fn from_channels(values: PerChannel<f64>) -> Self {
        let mut inputs = Self::zeros();
        for (channel, value) in values.iter() {
            inputs.set_channel(channel, *value);
        }
        inputs
    }

    /// `[U1, U2, U3, U4]`.
    pub fn as_array(&self) -> [f64; 4] {
        self.0.into()
    }

    /// U1, the total thrust, N.
    pub fn thrust(&self) -> f64 {
        self.0[0]
    }

    /// The input a channel's law sets: U2, U3, U4 (N·m) or U1 (N).
    pub fn channel(&self, channel: Channel) -> f64 {
        self.0[input_index(channel)]
    }

    /// Set the input of `channel`.
    pub fn set_channel(&mut self, channel: Channel, value: f64) {
        self.0[input_index(channel)] = value;
    }

    /// Whether every input is finite.
    pub fn is_finite(&self) -> bool {
        self.0.iter().all(|v| v.is_finite())
    }
}

/// Index of the input a channel's law sets, in U1..U4.
pub(crate) fn input_index(channel: Channel) -> usize {
    match channel {
        Channel::Altitude => 0,
        Channel::Roll => 1,
        Channel::Pitch => 2,
        Channel::Yaw => 3,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn named_access_round_trips() {
        let mut x = State::zeros();
        for (k, channel) in Channel::ALL.into_iter().enumerate() {
            x.set_output(channel, k as f64, 10.0 + k as f64);
        }
        x.set_horizontal([1.0, 2.0, 3.0, 4.0]);
        for (k, channel) in Channel::ALL.into_iter().enumerate() {
            assert_eq!((x.output(channel), x.rate(channel)), (k as f64, 10.0 + k as f64));
        }
        assert_eq!(x.horizontal(), [1.0, 2.0, 3.0, 4.0]);
        assert_eq!(x.angles(), [0.0, 1.0, 2.0]);
        let mut sorted: Vec<f64> = x.components().collect();
        sorted.sort_by(f64::total_cmp);
        assert_eq!(sorted, [0.0, 1.0, 1.0, 2.0, 2.0, 3.0, 3.0, 4.0, 10.0, 11.0, 12.0, 13.0]);
    }

    #[test]
    fn each_channel_owns_one_input() {
        let mut u = Inputs::zeros();
        for (k, channel) in Channel::ALL.into_iter().enumerate() {
            u.set_channel(channel, k as f64 + 1.0);
        }
        // Altitude (the 4th channel) sets U1; roll, pitch, yaw set U2, U3, U4.
        assert_eq!(u.as_array(), [4.0, 1.0, 2.0, 3.0]);
        assert_eq!(u.thrust(), 4.0);
    }
}
