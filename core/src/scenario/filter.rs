//! A controller's `safety_filter`: its parameters, and the condition under which it can keep
//! the outputs inside their bounds from the initial state on (ψ1(0) ≥ 0 on every side).

use super::checks::{Checked, Checks, number, round6};
use super::file::RawSafetyFilter;
use super::source::initial_reference;
use super::{ChannelSpec, FieldPath, PositionSpec};
use crate::channel::PerChannel;
use crate::control::{Cbf, band};

/// The filter's parameters, robust to each channel's L_δ, checked at the initial state: the
/// high-order CBF holds y inside only if it starts with ψ1 = ḣ + α1 h ≥ 0 on both sides (of the
/// barrier, for a controller that needs its barrier: `barrier`).
pub(super) fn validate_filter(
    checks: &Checks,
    raw: RawSafetyFilter,
    channels: &PerChannel<ChannelSpec>,
    position: Option<&PositionSpec>,
    (barrier, control_period): (bool, f64),
    path: FieldPath,
) -> Checked<Cbf> {
    let RawSafetyFilter::Cbf { alpha1, alpha2 } = raw;
    let cbf = Cbf {
        alpha1: alpha1.unwrap_or(Cbf::DEFAULT_ALPHA1),
        alpha2: alpha2.unwrap_or(Cbf::DEFAULT_ALPHA2),
        l_delta: channels.map(|c| c.gains.l_delta),
    };
    checks.positive(path.clone().key("alpha1"), cbf.alpha1, "alpha1 (1/s)")?;
    checks.positive(path.clone().key("alpha2"), cbf.alpha2, "alpha2 (1/s)")?;
    // The filter acts once a sample: between samples a condition ḣ ≥ −α h lets h fall by
    // α T h, which is a barrier only while α T ≤ 1 (discrete-time CBFs: h(k+1) ≥ (1 − α T) h(k)).
    for (field, alpha) in [("alpha1", cbf.alpha1), ("alpha2", cbf.alpha2)] {
        checks.ensure_jointly(alpha * control_period <= 1.0, path.clone().key(field), || {
            format!(
                "{field} = {} 1/s is too large for the control period T = {} s: α·T = {} > 1, and a filter that acts once a sample keeps h(k+1) ≥ (1 − α T) h(k) ≥ 0 only for α·T ≤ 1; use {field} ≤ {} 1/s",
                number(alpha),
                number(control_period),
                number(round6(alpha * control_period)),
                number((1.0 / control_period).floor())
            )
        })?;
    }
    for (channel, spec) in channels.iter() {
        let reference = initial_reference(spec, channel, position);
        let [lower, upper] = band(&reference, &spec.constraint.at(0.0, &reference), barrier);
        let (y, rate) = spec.initial;
        let (upper_name, lower_name) = if barrier {
            ("barrier's upper edge", "barrier's lower edge")
        } else {
            ("upper bound", "lower bound")
        };
        for (side, h, h_rate) in [
            (upper_name, upper.value - y, upper.rate - rate),
            (lower_name, y - lower.value, rate - lower.rate),
        ] {
            let unit = channel.unit();
            checks.ensure_jointly(h > 0.0, path.clone(), || {
                format!(
                    "the safety filter needs the initial state strictly inside: {} starts {} {unit} from its {side}",
                    channel.name(),
                    round6(h)
                )
            })?;
            checks.ensure_jointly(starts_inside(cbf.alpha1, h, h_rate), path.clone().key("alpha1"), || {
                format!(
                    "alpha1 = {} 1/s is too small for the initial state: {} starts h = {} {unit} from its {side}, closing at {} {unit}/s, so ψ1(0) = ḣ + α1 h = {} < 0 and the filter could not keep it inside; use alpha1 ≥ {}",
                    cbf.alpha1,
                    channel.name(),
                    round6(h),
                    round6(-h_rate),
                    round6(cbf.psi1(h, h_rate)),
                    least_alpha1(h, h_rate)
                )
            })?;
        }
    }
    Ok(cbf)
}

/// ψ1(0) = ḣ + α1 h ≥ 0, up to the rounding of h and ḣ: a bound and a state given in decimal
/// (0.35 − 0.25 = 0.09999999999999998) leave ψ1 a few ulps below 0 on a boundary that is exact
/// on paper (α1 = 15 on the paper's roll), and that is no violation.
fn starts_inside(alpha1: f64, h: f64, h_rate: f64) -> bool {
    h_rate + alpha1 * h >= -1e-12 * (h_rate.abs() + alpha1 * h)
}

/// The least α1 at 0.001 1/s resolution that [`starts_inside`] accepts, to suggest in an error.
fn least_alpha1(h: f64, h_rate: f64) -> f64 {
    let exact = -h_rate / h;
    // Rounded down first past the rounding of −ḣ/h itself, then up until accepted.
    let mut thousandths = (exact * 1000.0 - 1e-6).ceil();
    for _ in 0..3 {
        if starts_inside(thousandths / 1000.0, h, h_rate) {
            return thousandths / 1000.0;
        }
        thousandths += 1.0;
    }
    exact * (1.0 + 1e-9)
}
