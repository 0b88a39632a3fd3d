//! Whether a scenario can fly at all, checked before it runs: the loops quadviz closes stable as
//! they are sampled, gravity that rotors could answer, and rotors that can hold the vehicle up.

use super::FieldPath;
use super::checks::{Checked, Checks, number, round6};
use crate::control::InnerLoops;
use crate::motors::Motors;
use crate::plant::Vehicle;

/// The strongest gravity a scenario may give, m/s²: beyond any body a vehicle could fly near (the
/// Sun's surface has 274 m/s²), and far below where the hover thrust's rounding alone, g·ε, would
/// move the vehicle.
const MAX_GRAVITY: f64 = 1000.0;

/// The inner loops run at every step of `dt` s with their command held over it, so they are
/// stable only as sampled loops. The rate loop, ω̇ = k (ω_d − ω), steps ω by (1 − k dt): stable
/// iff k dt < 2.
pub(super) fn check_rate_loop(checks: &Checks, loops: &InnerLoops, dt: f64, path: &FieldPath) -> Checked<()> {
    let at = |key: &str| path.clone().key(key);
    let k = loops.rate.gain;
    checks.ensure(k * dt < 2.0, at("rate_gain"), || {
        format!(
            "rate_gain = {} 1/s with dt = {} s gives k_rate·dt = {} ≥ 2: the rate loop, applied once a step, overshoots more every step and diverges; use rate_gain < {} 1/s (below {} for no overshoot)",
            number(k),
            number(dt),
            number(round6(k * dt)),
            number(2.0 / dt),
            number(1.0 / dt)
        )
    })
}

/// The attitude loop, θ̈ = kp (θ_d − θ) − kd θ̇, applied once a step of `dt` s, has the
/// characteristic polynomial z² − (2 − kd dt − kp dt²/2) z + (1 − kd dt + kp dt²/2), whose roots
/// lie inside the unit circle iff kd dt < 2 and kp dt < 2 kd (Jury). Undamped (kd = 0), it grows
/// at every step.
pub(super) fn check_attitude_loop(checks: &Checks, loops: &InnerLoops, dt: f64, path: &FieldPath) -> Checked<()> {
    let at = |key: &str| path.clone().key(key);
    let (kp, kd) = (loops.attitude.kp, loops.attitude.kd);
    checks.ensure(kd * dt < 2.0, at("attitude_kd"), || {
        format!(
            "attitude_kd = {} 1/s with dt = {} s gives kd·dt = {} ≥ 2: the attitude loop, applied once a step, diverges; use attitude_kd < {} 1/s",
            number(kd),
            number(dt),
            number(round6(kd * dt)),
            number(2.0 / dt)
        )
    })?;
    checks.ensure(kp * dt < 2.0 * kd, at("attitude_kp"), || {
        format!(
            "attitude_kp = {} 1/s² with attitude_kd = {} 1/s and dt = {} s: the attitude loop, applied once a step, is stable only for kp·dt < 2 kd (here {} ≥ {}); lower attitude_kp below {}, or raise attitude_kd",
            number(kp),
            number(kd),
            number(dt),
            number(round6(kp * dt)),
            number(2.0 * kd),
            number(2.0 * kd / dt)
        )
    })
}

/// The position loop's command filter turns a tilt held for each control period into a smooth
/// reference: it can only if it is slower than the samples, ω_f·T < π (the Nyquist frequency).
/// Faster, it passes each held step through, with ÿ_d ≈ ω_f² times the step.
pub(super) fn check_command_filter(checks: &Checks, omega: f64, control_period: f64, at: FieldPath) -> Checked<()> {
    let limit = std::f64::consts::PI / control_period;
    checks.ensure_jointly(omega < limit, at, || {
        format!(
            "command_filter ω_f = {} rad/s is not slower than the outer loop's samples every {} s (ω_f must be below π/T = {} rad/s): it would pass each held tilt through as a step, with ÿ_d ≈ ω_f² times it; use at most {} rad/s",
            number(omega),
            number(control_period),
            number(round6(limit)),
            number((limit / 10.0).floor())
        )
    })
}

/// Gravity within [`MAX_GRAVITY`], and rotors whose speed limit can make the hover thrust m g.
pub(super) fn check_hover(
    checks: &Checks,
    vehicle: &Vehicle,
    motors: &Motors,
    (vehicle_at, motors_at): (FieldPath, FieldPath),
    preset_max: &str,
) -> Checked<()> {
    checks.ensure(vehicle.gravity <= MAX_GRAVITY, vehicle_at.key("gravity"), || {
        format!(
            "gravity = {} m/s² is beyond any body a vehicle flies near (Earth 9.81, the Sun's surface 274): give at most {MAX_GRAVITY} m/s²",
            number(vehicle.gravity)
        )
    })?;
    let hover = (vehicle.hover_thrust() / (4.0 * vehicle.thrust_coefficient)).sqrt();
    match motors.max_speed {
        Some(max) => checks.ensure_jointly(hover < max, motors_at.key("max_speed"), || {
            format!(
                "max_speed = {} rad/s{preset_max} is below the {} rad/s each rotor needs to hover (Ω = √(m g / 4b)): the rotors cannot hold the vehicle up; raise max_speed above {} rad/s",
                number(max),
                number(round6(hover)),
                number(hover.ceil())
            )
        }),
        None => Ok(()),
    }
}
