//! Validation of one channel: its reference, constraint, barrier, disturbance and sensor; and,
//! once the controllers are known, the conditions of the SMC-BLF guarantee on its corridor.

use super::checks::{Checked, Checks, number, round6};
use super::file::{RawBarrier, RawBound, RawChannel};
use super::gains::channel_gains;
use super::source::Source;
use super::{ChannelReference, ChannelSpec, ControllerSpec, FieldPath, PositionSpec, Problem};
use crate::channel::Channel;
use crate::constraint::{self, BarrierSpec, Bounds, ConditionFailure, Constraint, Side};
use crate::reference::Reference;

/// Where the channel is in the file, and what the run is.
pub(super) struct ChannelContext<'a> {
    pub channel: Channel,
    pub path: &'a FieldPath,
    /// `[position]`, which sets roll, pitch and altitude's references.
    pub position: Option<&'a PositionSpec>,
    /// Whether a controller has a barrier law (smc-blf, smc-blf-rate): |η1(0)| must be inside.
    pub any_blf: bool,
    pub steps: u64,
    pub dt: f64,
    /// s.
    pub control_period: f64,
}

impl ChannelContext<'_> {
    fn at(&self, key: &str) -> FieldPath {
        self.path.clone().key(key)
    }
}

pub(super) fn validate_channel(checks: &Checks, raw: &RawChannel, cx: &ChannelContext) -> Checked<ChannelSpec> {
    let unit = cx.channel.unit();
    let reference_path = cx.at("reference");
    let Some(source) = Source::of(raw.reference.as_ref(), cx.channel, cx.position) else {
        return checks.fail(
            cx.path.clone(),
            format!("missing field `reference` in {}", cx.channel.name()),
        );
    };
    if let Source::Signal(reference) = source {
        check_signal(checks, reference, &reference_path)?;
    }
    if let Some(gust) = raw.disturbance.gust {
        checks.ensure(
            gust.duration > 0.0,
            cx.at("disturbance").key("gust").key("duration"),
            || format!("gust duration must be > 0 s, got {}", gust.duration),
        )?;
    }
    checks.ensure(raw.disturbance.noise >= 0.0, cx.at("disturbance").key("noise"), || {
        format!("noise is a half-width and must be ≥ 0, got {}", raw.disturbance.noise)
    })?;
    let sensor_delay = check_sensor(checks, raw, cx)?;
    let bounds = bounds(checks, raw, cx)?;
    if let Source::Tilt(max_tilt) = source {
        check_tilt(checks, raw, bounds, max_tilt, cx)?;
    }
    let reference0 = source.initial(raw.initial.as_ref().map_or(0.0, |i| i.value));
    let sup = source.sup_abs();
    let barrier = match (bounds, &raw.barrier) {
        (Bounds::Symmetric(h_c), None | Some(RawBarrier::Fixed(_))) => {
            let given = match raw.barrier {
                Some(RawBarrier::Fixed(h_b)) => Some(h_b),
                _ => None,
            };
            BarrierSpec::Fixed(symmetric_barrier(checks, h_c, sup, given, &source, cx)?)
        }
        (_, Some(RawBarrier::Corridor)) | (Bounds::Between { .. }, None) => BarrierSpec::Corridor,
        (Bounds::Between { .. }, Some(RawBarrier::Fixed(h_b))) => {
            checks.ensure(*h_b > 0.0, cx.at("barrier"), || {
                format!("barrier h_b must be > 0 {unit}, got {h_b}")
            })?;
            BarrierSpec::Fixed(*h_b)
        }
    };
    let finite = [reference0.value, reference0.rate, reference0.acceleration, sup]
        .iter()
        .all(|v| v.is_finite());
    checks.ensure(finite, reference_path, || {
        format!(
            "the reference overflows: at t = 0, y_d = {}, ẏ_d = {}, ÿ_d = {}, and sup|y_d| = {}: use amplitudes and frequencies of a sane size",
            number(reference0.value),
            number(reference0.rate),
            number(reference0.acceleration),
            number(sup)
        )
    })?;
    let constraint = Constraint { bounds, barrier };
    let narrowest_barrier = match constraint.fixed_barrier() {
        Some(h_b) if !constraint.varies() => h_b,
        _ => constraint::check(&constraint, &|t| source.sample(t), cx.steps, cx.dt, None)
            .map_err(|failure| condition_error(checks, &constraint, failure, None, cx))?,
    };
    let (gains, pid) = channel_gains(checks, &raw.gains, &cx.at("gains"))?;
    let initial = raw
        .initial
        .as_ref()
        .map_or((reference0.value, reference0.rate), |i| (i.value, i.rate));
    let eta10 = initial.0 - reference0.value;
    let k0 = constraint.at(0.0, &reference0).barrier.for_error(eta10);
    checks.ensure_jointly(!cx.any_blf || eta10.abs() < k0, cx.at("initial").key("value"), || {
        let barrier = match barrier {
            BarrierSpec::Fixed(_) => "h_b",
            BarrierSpec::Corridor if eta10 > 0.0 => "k_b(0)",
            BarrierSpec::Corridor => "k_a(0)",
        };
        format!(
            "the initial error |η1(0)| = |{} − {}| = {} {unit} is not inside the barrier {barrier} = {} {unit}: the SMC-BLF law is defined only for |η1(0)| < {barrier}",
            initial.0,
            reference0.value,
            round6(eta10.abs()),
            round6(k0)
        )
    })?;
    Ok(ChannelSpec {
        reference: match source {
            Source::Signal(reference) => ChannelReference::Signal(*reference),
            Source::Trajectory(_) | Source::Tilt(_) => ChannelReference::Position,
        },
        initial,
        constraint,
        narrowest_barrier,
        gains,
        pid,
        disturbance: raw.disturbance,
        sensor: raw.sensor,
        sensor_delay,
    })
}

/// Under `[position]`, roll and pitch have the paper's constraint |y| ≤ h_c with a fixed barrier
/// (the tilt reference is not known before the run), and start within ±max_tilt.
fn check_tilt(checks: &Checks, raw: &RawChannel, bounds: Bounds, max_tilt: f64, cx: &ChannelContext) -> Checked<()> {
    let name = cx.channel.name();
    checks.ensure_jointly(matches!(bounds, Bounds::Symmetric(_)), cx.at("lower"), || {
        format!("under [position], {name} is constrained by `constraint = h_c` (|y| ≤ h_c) only: its reference is the outer loop's tilt, known only as the run flies")
    })?;
    checks.ensure_jointly(!matches!(raw.barrier, Some(RawBarrier::Corridor)), cx.at("barrier"), || {
        format!("under [position], {name}'s barrier is fixed (h_b = h_c − max_tilt by default): a corridor barrier would move with a tilt known only as the run flies")
    })?;
    let initial = raw.initial.as_ref().map_or(0.0, |i| i.value);
    checks.ensure_jointly(initial.abs() <= max_tilt, cx.at("initial").key("value"), || {
        format!(
            "under [position], {name} must start within ±max_tilt = ±{max_tilt} rad, where its reference starts (got {initial}): raise [position] max_tilt or start closer to level"
        )
    })
}

/// A reference's or a bound's own parameters.
fn check_signal(checks: &Checks, signal: &Reference, path: &FieldPath) -> Checked<()> {
    match *signal {
        Reference::MinimumJerk { duration, .. } => checks.ensure(duration > 0.0, path.clone().key("duration"), || {
            format!("a minimum-jerk move needs duration > 0 s, got {duration}")
        }),
        Reference::Funnel { rate, .. } => checks.ensure(rate > 0.0, path.clone().key("rate"), || {
            format!("a funnel needs rate > 0 1/s, got {rate}")
        }),
        _ => Ok(()),
    }
}

/// The sensor's noise and delay; returns the delay in control samples.
fn check_sensor(checks: &Checks, raw: &RawChannel, cx: &ChannelContext) -> Checked<usize> {
    let sensor = raw.sensor;
    let at = |key: &str| cx.at("sensor").key(key);
    for (key, std) in [("noise", sensor.noise), ("rate_noise", sensor.rate_noise)] {
        checks.ensure(std >= 0.0, at(key), || {
            format!("{key} is a standard deviation and must be ≥ 0, got {std}")
        })?;
    }
    let samples = sensor.delay / cx.control_period;
    let whole = samples.round();
    checks.ensure(sensor.delay >= 0.0, at("delay"), || {
        format!("delay must be ≥ 0 s, got {}", sensor.delay)
    })?;
    let duration = cx.steps as f64 * cx.dt;
    checks.ensure_jointly(sensor.delay <= duration, at("delay"), || {
        format!("delay = {} s is longer than the run ({duration} s)", sensor.delay)
    })?;
    checks.ensure_jointly((samples - whole).abs() <= 1e-9 * whole.max(1.0), at("delay"), || {
        format!(
            "delay = {} s is not a whole number of control periods of {} s: use a multiple such as {} s",
            sensor.delay,
            cx.control_period,
            whole.max(1.0) * cx.control_period
        )
    })?;
    Ok(whole as usize)
}

/// `constraint = h_c`, or `lower` and `upper`.
fn bounds(checks: &Checks, raw: &RawChannel, cx: &ChannelContext) -> Checked<Bounds> {
    let unit = cx.channel.unit();
    match (raw.constraint, &raw.lower, &raw.upper) {
        (Some(h_c), None, None) => {
            checks.ensure(h_c > 0.0, cx.at("constraint"), || {
                format!("constraint h_c must be > 0 {unit}, got {h_c}")
            })?;
            Ok(Bounds::Symmetric(h_c))
        }
        (None, Some(RawBound(lower)), Some(RawBound(upper))) => {
            for (key, bound) in [("lower", lower), ("upper", upper)] {
                checks.ensure(!matches!(bound, Reference::Step { .. }), cx.at(key), || {
                    format!("{key} must be smooth in time, and a step jumps: use kind = \"minimum-jerk\"")
                })?;
                check_signal(checks, bound, &cx.at(key))?;
            }
            Ok(Bounds::Between {
                lower: *lower,
                upper: *upper,
            })
        }
        (Some(_), _, _) => checks.fail(
            cx.at(if raw.lower.is_some() { "lower" } else { "upper" }),
            "give either `constraint = h_c` (|y| ≤ h_c) or `lower` and `upper` bounds, not both".into(),
        ),
        (None, Some(_), None) => checks.fail(
            cx.at("upper"),
            "missing field `upper`: with `lower`, a channel needs `upper` too".into(),
        ),
        (None, None, Some(_)) => checks.fail(
            cx.at("lower"),
            "missing field `lower`: with `upper`, a channel needs `lower` too".into(),
        ),
        (None, None, None) => checks.fail(
            cx.at("constraint"),
            "missing field `constraint`: a channel needs `constraint = h_c` (|y| ≤ h_c), or `lower` and `upper` bounds"
                .into(),
        ),
    }
}

/// The paper's barrier under |y| ≤ h_c: as given, or h_c − sup|y_d|, where `source` gives y_d.
fn symmetric_barrier(
    checks: &Checks,
    h_c: f64,
    sup: f64,
    given: Option<f64>,
    source: &Source,
    cx: &ChannelContext,
) -> Checked<f64> {
    let unit = cx.channel.unit();
    let room = h_c - sup;
    // Where y_d comes from, to be named and blamed: under [position] the channel has no
    // `reference` of its own.
    let position = |key: &str| FieldPath::default().key("position").key(key);
    let (reference_at, reference, remedy) = match source {
        Source::Signal(_) => (cx.at("reference"), "the reference".to_owned(), "shrink the reference"),
        Source::Tilt(_) => (
            position("max_tilt"),
            format!(
                "{}'s reference, the position loop's tilt within ±max_tilt,",
                cx.channel.name()
            ),
            "lower [position] max_tilt",
        ),
        Source::Trajectory(_) => (
            position("reference"),
            format!("{}'s reference, the [position] path,", cx.channel.name()),
            "move the path",
        ),
    };
    match given {
        Some(h_b) if h_b <= 0.0 => checks.fail(cx.at("barrier"), format!("barrier h_b must be > 0 {unit}, got {h_b}")),
        Some(h_b) if h_b > room + 1e-12 => checks.fail_jointly(
            cx.at("barrier"),
            format!(
                "barrier h_b = {h_b} {unit} is wider than h_c − sup|y_d| = {h_c} − {sup} = {room}: |y| could leave the constraint"
            ),
        ),
        Some(h_b) => Ok(h_b),
        None if room <= 0.0 => checks.fail_jointly(
            reference_at,
            format!(
                "{reference} leaves the constraint: sup|y_d| = {} {unit} ≥ h_c = {} {unit}, so h_b = h_c − sup|y_d| = {} ≤ 0; the reference must stay strictly inside |y| < h_c (raise {}.constraint or {remedy})",
                number(sup),
                number(h_c),
                number(round6(room)),
                cx.path
            ),
        ),
        None => Ok(room),
    }
}

/// For each controller of a law with a closing limit (smc-blf: [`Sliding::closing_limit`](crate::control::laws::Sliding::closing_limit)), the
/// corridor barrier closes no faster than e^(−c1 t) on `channel`. Not for smc-blf-rate, whose
/// surface keeps c1 + k̄ + k̇/k ≥ c1 at any closing rate (its other
/// conditions, the reference inside the bounds and |η1(0)| inside the barrier, are
/// [`validate_channel`]'s, for every law).
pub(super) fn check_closing(
    checks: &Checks,
    spec: &ChannelSpec,
    controllers: &[ControllerSpec],
    cx: &ChannelContext,
) -> Checked<()> {
    if spec.constraint.barrier != BarrierSpec::Corridor {
        return Ok(());
    }
    let barrier_laws = controllers.iter().filter_map(|c| {
        c.design
            .sliding()
            .filter(|s| s.law.spec().sliding.as_ref().is_some_and(|l| l.closing_limit))
            .map(|s| (c, s))
    });
    for (controller, sliding) in barrier_laws {
        let c1 = sliding.gains[cx.channel].c1;
        // A validated channel has a source; a tilt's barrier is fixed (`check_tilt`).
        let Some(source) = Source::of(spec.reference.signal(), cx.channel, cx.position) else {
            return Ok(());
        };
        constraint::check(&spec.constraint, &|t| source.sample(t), cx.steps, cx.dt, Some(c1))
            .map_err(|failure| condition_error(checks, &spec.constraint, failure, Some((controller, c1)), cx))?;
    }
    Ok(())
}

/// A failed condition, located at the bound or barrier it is about.
fn condition_error(
    checks: &Checks,
    constraint: &Constraint,
    failure: ConditionFailure,
    controller: Option<(&ControllerSpec, f64)>,
    cx: &ChannelContext,
) -> super::ScenarioError {
    let unit = cx.channel.unit();
    let bound_path = |side: Side| match constraint.bounds {
        Bounds::Between { .. } => cx.at(if side == Side::Below { "lower" } else { "upper" }),
        Bounds::Symmetric(_) => cx.at("constraint"),
    };
    let (path, message) = match failure {
        ConditionFailure::ReferenceOutside { time, side, room } => (
            bound_path(side),
            format!(
                "the bound crosses the reference: at t = {time:.3} s, {} = {} {unit} ≤ 0; the reference must stay strictly between lower and upper",
                side.name(),
                round6(room)
            ),
        ),
        ConditionFailure::BarrierWider { time, side, room } => (
            cx.at("barrier"),
            format!(
                "the barrier is wider than the corridor: at t = {time:.3} s, {} = {} {unit}; use barrier ≤ that, or barrier = \"corridor\"",
                side.name(),
                round6(room)
            ),
        ),
        ConditionFailure::ClosesTooFast { time, side, rate } => {
            let (spec, c1) = controller.expect("closing is checked with a controller's c1");
            let mut advice = format!("raise c1 to at least {:.3}", -rate);
            if let Bounds::Between { lower, upper } = constraint.bounds
                && let Reference::Funnel { rate: r, .. } = if side == Side::Below { lower } else { upper }
            {
                advice += &format!(", or slow the funnel to about rate = {:.3} 1/s", r * c1 / -rate);
            }
            (
                bound_path(side),
                format!(
                    "the barrier {} closes too fast for controller \"{}\": at t = {time:.3} s, k̇/k = {:.3} 1/s, and c1 + k̇/k = {} + {:.3} < 0 (the guarantee needs the barrier to close no faster than e^(−c1 t)): {advice}",
                    side.name(),
                    spec.name,
                    rate,
                    c1,
                    rate
                ),
            )
        }
    };
    checks.locator.field(&path, message).of_kind(Problem::Infeasible)
}
