//! What an agent sees: the observation's numbers (its action box is its level's, `Level::action_box`).

use quadviz_core::channel::Channel;
use quadviz_core::sim::Frame;

/// Numbers in an observation: the state as the agent's sensors give it (12: φ, φ̇, θ, θ̇, ψ, ψ̇,
/// z, ż, x, ẋ, y, ẏ), its references (12: y_d, ẏ_d, ÿ_d per channel, roll, pitch, yaw,
/// altitude), then the lower and the upper bounds (4 each).
pub const OBSERVATION: usize = 32;
/// Constraint values: y − upper per channel, then lower − y (positive: violated).
pub const CONSTRAINTS: usize = 8;

/// The agent's observation in `frame` (row of [`OBSERVATION`] numbers).
pub fn observe(frame: &Frame, agent: usize, row: &mut [f64]) {
    let vehicle = &frame.controllers[agent];
    let mut seen = vehicle.state;
    for (channel, [value, rate]) in vehicle.measured.iter() {
        seen.set_output(channel, *value, *rate);
    }
    row[..12].copy_from_slice(&seen.to_array());
    for (k, channel) in Channel::ALL.into_iter().enumerate() {
        let r = frame.reference(agent, channel);
        row[12 + 3 * k..15 + 3 * k].copy_from_slice(&[r.value, r.rate, r.acceleration]);
        row[24 + k] = frame.corridors[channel].lower;
        row[28 + k] = frame.corridors[channel].upper;
    }
}
