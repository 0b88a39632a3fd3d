//! `[position]`: the trajectory, the outer loop's parameters and the reported box; and which
//! channels' references it sets.

use super::checks::{Checked, Checks};
use super::file::{RawBox, RawChannel, RawPosition, RawSmoothness, RawTrajectory};
use super::{FieldPath, PositionBox, PositionSpec};
use crate::channel::{Channel, PerChannel};
use crate::control::PositionLoop;
use crate::trajectory::{Smoothness, Spline, Trajectory};

/// The channels whose references `[position]` sets: roll and pitch (the outer loop's tilt) and
/// altitude (the trajectory's z).
pub(super) fn sets_reference(channel: Channel) -> bool {
    channel != Channel::Yaw
}

pub(super) fn validate_position(checks: &Checks, raw: RawPosition, path: FieldPath) -> Checked<PositionSpec> {
    let at = |key: &str| path.clone().key(key);
    let trajectory = trajectory(checks, raw.reference, at("reference"))?;
    let defaults = PositionLoop::default();
    let outer_loop = PositionLoop {
        kp: raw.gains.kp.unwrap_or(defaults.kp),
        kd: raw.gains.kd.unwrap_or(defaults.kd),
        max_tilt: raw.max_tilt.unwrap_or(defaults.max_tilt),
        filter: raw.command_filter.unwrap_or(defaults.filter),
    };
    checks.positive(at("gains").key("kp"), outer_loop.kp, "kp (1/s²)")?;
    checks.ensure(outer_loop.kd >= 0.0, at("gains").key("kd"), || {
        format!("kd must be ≥ 0 1/s, got {}", outer_loop.kd)
    })?;
    checks.ensure(
        outer_loop.max_tilt > 0.0 && outer_loop.max_tilt < std::f64::consts::FRAC_PI_2,
        at("max_tilt"),
        || format!("max_tilt must be in (0, π/2) rad, got {}", outer_loop.max_tilt),
    )?;
    checks.positive(at("command_filter"), outer_loop.filter, "command_filter ω_f (rad/s)")?;
    let bounds = raw.bounds.map(|b| position_box(checks, b, at("box"))).transpose()?;
    Ok(PositionSpec {
        trajectory,
        outer_loop,
        bounds,
    })
}

fn trajectory(checks: &Checks, raw: RawTrajectory, path: FieldPath) -> Checked<Trajectory> {
    let at = |key: &str| path.clone().key(key);
    Ok(match raw {
        RawTrajectory::Constant { position } => Trajectory::Constant { position: position.0 },
        RawTrajectory::Circle { center, radius, period } => {
            checks.positive(at("radius"), radius, "radius (m)")?;
            checks.positive(at("period"), period, "period (s)")?;
            Trajectory::Circle {
                center: center.0,
                radius,
                period,
            }
        }
        RawTrajectory::Lemniscate {
            center,
            amplitude,
            period,
        } => {
            checks.positive(at("amplitude"), amplitude, "amplitude (m)")?;
            checks.positive(at("period"), period, "period (s)")?;
            Trajectory::Lemniscate {
                center: center.0,
                amplitude,
                period,
            }
        }
        RawTrajectory::Waypoints {
            points,
            times,
            smoothness,
        } => {
            let points: Vec<[f64; 3]> = points.into_iter().map(|p| p.0).collect();
            let smoothness = match smoothness {
                RawSmoothness::Snap => Smoothness::Snap,
                RawSmoothness::Jerk => Smoothness::Jerk,
            };
            let spline = Spline::new(&points, &times, smoothness);
            match spline {
                Ok(spline) => Trajectory::Waypoints(spline),
                Err(problem) => {
                    let field = if points.len() != times.len() || points.len() < 2 {
                        "points"
                    } else {
                        "times"
                    };
                    return checks.fail(at(field), problem);
                }
            }
        }
    })
}

fn position_box(checks: &Checks, raw: RawBox, path: FieldPath) -> Checked<PositionBox> {
    let (lower, upper) = (raw.lower.0, raw.upper.0);
    for (k, axis) in ["x", "y", "z"].into_iter().enumerate() {
        checks.ensure_jointly(lower[k] < upper[k], path.clone().key("upper"), || {
            format!(
                "the box is empty in {axis}: upper = {} m must exceed lower = {} m",
                upper[k], lower[k]
            )
        })?;
    }
    Ok(PositionBox { lower, upper })
}

/// Each channel's `reference`: given where `[position]` does not set it, absent where it does.
pub(super) fn check_references(
    checks: &Checks,
    channels: &PerChannel<RawChannel>,
    position: bool,
    paths: &PerChannel<FieldPath>,
) -> Checked<()> {
    for (channel, raw) in channels.iter() {
        let at = paths[channel].clone();
        let set = position && sets_reference(channel);
        match (&raw.reference, set) {
            (None, false) => {
                return checks.fail(
                    at,
                    format!(
                        "missing field `reference`: {} needs one, e.g. reference = {{ kind = \"constant\", value = 0.0 }}{}",
                        channel.name(),
                        if position { "" } else { " (or a [position] trajectory sets roll, pitch and altitude's)" }
                    ),
                );
            }
            (Some(_), true) => {
                let what = if channel == Channel::Altitude {
                    "the trajectory's z"
                } else {
                    "the outer loop's tilt towards the trajectory"
                };
                return checks.fail_jointly(
                    at.key("reference"),
                    format!(
                        "[position] sets {}'s reference ({what}): remove this one, or remove [position]",
                        channel.name()
                    ),
                );
            }
            _ => {}
        }
    }
    Ok(())
}
