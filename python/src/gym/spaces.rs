//! What an agent sees and does: the observation's numbers and the action box.

use quadviz_core::channel::Channel;
use quadviz_core::scenario::Scenario;
use quadviz_core::sim::Frame;

use crate::controller::Level;

/// Numbers in an observation: the state as the agent's sensors give it (12: φ, φ̇, θ, θ̇, ψ, ψ̇,
/// z, ż, x, ẋ, y, ẏ), its references (12: y_d, ẏ_d, ÿ_d per channel, roll, pitch, yaw,
/// altitude), then the lower and the upper bounds (4 each).
pub const OBSERVATION: usize = 32;
/// Constraint values: y − upper per channel, then lower − y (positive: violated).
pub const CONSTRAINTS: usize = 8;

/// The action box of `level` for `scenario`'s vehicle and rotors: the thrust and torques its
/// rotors can make (rotor speeds up to Ω_max, or twice the hover speed without a limit), rates
/// within ±2π rad/s, roll and pitch within ±π/3 and yaw within ±π.
pub fn action_box(level: Level, scenario: &Scenario) -> ([f64; 4], [f64; 4]) {
    let vehicle = &scenario.vehicle;
    let hover = (vehicle.hover_thrust() / (4.0 * vehicle.thrust_coefficient)).sqrt();
    let top = scenario.motors.max_speed.unwrap_or(2.0 * hover);
    let bottom = scenario.motors.min_speed;
    if matches!(level, Level::RotorSpeeds) {
        return ([bottom; 4], [top; 4]);
    }
    // The wrench is linear in Ω², so its extremes over the box are at corners.
    let (mut low, mut high) = ([f64::INFINITY; 4], [f64::NEG_INFINITY; 4]);
    for corner in 0..16u32 {
        let speeds = std::array::from_fn(|k| if corner & (1 << k) != 0 { top } else { bottom });
        let wrench = vehicle.inputs_from_rotor_speeds(&speeds).as_array();
        for k in 0..4 {
            low[k] = low[k].min(wrench[k]);
            high[k] = high[k].max(wrench[k]);
        }
    }
    let angles = |limits: [f64; 3]| {
        let low = [low[0], -limits[0], -limits[1], -limits[2]];
        let high = [high[0], limits[0], limits[1], limits[2]];
        (low, high)
    };
    match level {
        Level::Wrench | Level::RotorSpeeds => (low, high),
        Level::ThrustRates => angles([std::f64::consts::TAU; 3]),
        Level::ThrustAttitude => {
            let tilt = std::f64::consts::FRAC_PI_3;
            angles([tilt, tilt, std::f64::consts::PI])
        }
    }
}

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
