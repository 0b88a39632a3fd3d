//! Validation of the file types into a checked [`Scenario`]: every value's range, and the
//! conditions the laws need (κ > L_δ for SMC, |η1(0)| < h_b for SMC-BLF, the reference inside
//! the constraint). Each failure names its field and says what would be valid.

use super::channels::{ChannelContext, check_closing, validate_channel};
use super::checks::{Checked, Checks, round6};
use super::controllers::PALETTE;
use super::diagnostics::Locator;
use super::file::{RawController, RawInnerLoops, RawScenario};
use super::filter::validate_filter;
use super::flight::{check_attitude_loop, check_command_filter, check_hover, check_rate_loop};
use super::gains::{bound_warning, check_fields, check_law, gains_over, gains_path};
use super::names::check_name;
use super::position::{check_references, validate_position};
use super::{ChannelSpec, ControllerSpec, FieldPath, MAX_DURATION, MAX_STEPS, PositionSpec, Scenario};
use crate::channel::PerChannel;
use crate::control::laws::Options;
use crate::control::{AttitudeLoop, Equations, InnerLoops, RateLoop};
use crate::motors::Motors;
use crate::plant::Vehicle;

/// `v` to 12 significant digits, for suggested values (9.999000000000001 reads as 9.999, and a
/// value of 1e-7 keeps its digits, unlike with [`round6`]).
fn significant(v: f64) -> f64 {
    if v == 0.0 || !v.is_finite() {
        return v;
    }
    let scale = 10f64.powi(11 - v.abs().log10().floor() as i32);
    (v * scale).round() / scale
}

pub(super) fn validate(raw: RawScenario, default_name: String, locator: &Locator) -> Checked<Scenario> {
    let checks = Checks { locator };
    let root = FieldPath::default();
    let at = |key: &str| root.clone().key(key);

    checks.positive(at("duration"), raw.duration, "duration (s)")?;
    checks.ensure(raw.duration <= MAX_DURATION, at("duration"), || {
        format!(
            "duration = {} s is longer than the {MAX_DURATION} s (one day) quadviz accepts",
            raw.duration
        )
    })?;
    checks.positive(at("dt"), raw.dt, "dt (s)")?;
    checks.ensure_jointly(raw.dt <= raw.duration, at("dt"), || {
        format!(
            "dt = {} s is longer than duration = {} s: dt must be in (0, duration]",
            raw.dt, raw.duration
        )
    })?;
    let exact_steps = raw.duration / raw.dt;
    let steps = exact_steps.round();
    checks.ensure_jointly(steps <= MAX_STEPS, at("dt"), || {
        format!(
            "duration / dt = {steps:.0} steps is more than the {MAX_STEPS:.0} quadviz accepts: raise dt or shorten the run"
        )
    })?;
    // A run is a whole number of steps: rounding would end it early or late without a word.
    // Relatively, as 10 / 0.001 is 9999.999999999998 in floating point.
    checks.ensure_jointly((exact_steps - steps).abs() <= 1e-9 * steps, at("duration"), || {
        let (below, above) = (exact_steps.floor().max(1.0), exact_steps.ceil());
        format!(
            "duration = {} s is not a whole number of steps of dt = {} s (it is {} steps): use duration = {} or {} s, or a dt that divides it",
            raw.duration,
            raw.dt,
            round6(exact_steps),
            significant(below * raw.dt),
            significant(above * raw.dt)
        )
    })?;

    let vehicle = raw.vehicle.over(Vehicle::default());
    let motors = raw.motors.over(raw.vehicle.preset.unwrap_or_default().motors());
    check_vehicle(&checks, &vehicle, at("vehicle"))?;
    // A limit the file does not give is the preset's: say so where it conflicts.
    let preset_max = match raw.vehicle.preset {
        Some(preset) if !raw.motors.gives_max_speed() => format!(" (the `{}` preset's)", preset.name()),
        _ => String::new(),
    };
    check_motors(&checks, &motors, at("motors"), &preset_max)?;
    check_hover(&checks, &vehicle, &motors, (at("vehicle"), at("motors")), &preset_max)?;
    let control_every = match raw.control_rate {
        None => 1,
        Some(rate) => {
            checks.positive(at("control_rate"), rate, "control_rate (Hz)")?;
            let every = 1.0 / (rate * raw.dt);
            let whole = every.round();
            checks.ensure_jointly(whole >= 1.0 && (every - whole).abs() <= 1e-9 * whole, at("control_rate"), || {
                let sim_rate = 1.0 / raw.dt;
                format!(
                    "control_rate = {rate} Hz does not divide the simulation rate 1/dt = {sim_rate} Hz: use {sim_rate}/k Hz, e.g. {} or {} Hz",
                    sim_rate / 2.0,
                    sim_rate / 4.0
                )
            })?;
            checks.ensure_jointly(whole <= steps, at("control_rate"), || {
                format!(
                    "control_rate = {rate} Hz samples every {} s, longer than the run (duration = {} s): use at least {} Hz",
                    significant(whole * raw.dt),
                    raw.duration,
                    significant(1.0 / raw.duration)
                )
            })?;
            whole as u64
        }
    };
    let record = raw.record;
    for (field, rate) in [
        ("scalar_rate", record.scalar_rate),
        ("pose_rate", record.pose_rate),
        ("live_scalar_rate", Some(record.live_scalar_rate)),
        ("live_pose_rate", Some(record.live_pose_rate)),
    ] {
        if let Some(rate) = rate {
            checks.positive(at("record").key(field), rate, &format!("record.{field} (Hz)"))?;
        }
    }
    checks.ensure(record.trail >= 0.0, at("record").key("trail"), || {
        format!("record.trail must be ≥ 0 s, got {}", record.trail)
    })?;
    checks.ensure(record.spacing >= 0.0, at("record").key("spacing"), || {
        format!("record.spacing must be ≥ 0 m, got {}", record.spacing)
    })?;
    let band = raw.metrics.settling_band;
    checks.ensure(band > 0.0 && band < 1.0, at("metrics").key("settling_band"), || {
        format!("settling_band must be in (0, 1), got {band}")
    })?;
    if let Some(from) = raw.metrics.steady_from {
        checks.ensure(
            (0.0..raw.duration).contains(&from),
            at("metrics").key("steady_from"),
            || {
                format!(
                    "steady_from must be in [0, duration) = [0, {}) s, got {from}",
                    raw.duration
                )
            },
        )?;
    }
    checks.ensure(!raw.controllers.is_empty(), at("controllers"), || {
        "at least one [[controllers]] entry is needed".into()
    })?;
    let any_blf = raw.controllers.iter().any(|c| c.law.has_barrier());
    let inner_loops = inner_loops(&checks, &raw.inner_loops, at("inner_loops"))?;
    // A loop the file tunes must be stable at its dt; defaults that are not (a coarse dt) are
    // only a warning, since no controller of the file may command at their level.
    let mut unstable_defaults = Vec::new();
    let given = &raw.inner_loops;
    for (tuned, check) in [
        (
            given.rate_gain.is_some(),
            check_rate_loop as fn(&Checks, &InnerLoops, f64, &FieldPath) -> _,
        ),
        (
            given.attitude_kp.is_some() || given.attitude_kd.is_some(),
            check_attitude_loop,
        ),
    ] {
        match check(&checks, &inner_loops, raw.dt, &at("inner_loops")) {
            Err(error) if tuned => return Err(error),
            Err(error) => unstable_defaults.extend(error.diagnostic().map(|d| d.message.clone())),
            Ok(()) => {}
        }
    }

    let raw_channels = raw.channels.into_per_channel();
    let paths = PerChannel::from_fn(|channel| at("channels").key(channel.name()));
    check_references(&checks, &raw_channels, raw.position.is_some(), &paths)?;
    let position = raw
        .position
        .map(|p| validate_position(&checks, p, at("position")))
        .transpose()?;
    if let Some(position) = &position {
        let control_period = control_every as f64 * raw.dt;
        check_command_filter(
            &checks,
            position.outer_loop.filter,
            control_period,
            at("position").key("command_filter"),
        )?;
    }
    let context = |channel| ChannelContext {
        channel,
        path: &paths[channel],
        position: position.as_ref(),
        any_blf,
        steps: steps as u64,
        dt: raw.dt,
        control_period: control_every as f64 * raw.dt,
    };
    let channels =
        PerChannel::try_from_fn(|channel| validate_channel(&checks, &raw_channels[channel], &context(channel)))?;

    let mut warnings: Vec<String> = unstable_defaults
        .into_iter()
        .map(|why| format!("the default [inner_loops] are unstable at this dt, so a controller commanding thrust with rates or attitude would diverge: {why}"))
        .collect();
    let mut controllers: Vec<ControllerSpec> = Vec::with_capacity(raw.controllers.len());
    for (i, rc) in raw.controllers.into_iter().enumerate() {
        let spec = validate_controller(
            &checks,
            i,
            rc,
            &controllers,
            (&channels, position.as_ref(), control_every as f64 * raw.dt),
            &vehicle,
            &mut warnings,
        )?;
        controllers.push(spec);
    }
    for (channel, spec) in channels.iter() {
        check_closing(&checks, spec, &controllers, &context(channel))?;
    }

    Ok(Scenario {
        name: raw.name.unwrap_or(default_name),
        duration: raw.duration,
        dt: raw.dt,
        steps: steps as u64,
        control_every,
        seed: raw.seed,
        vehicle,
        motors,
        start: raw.start,
        channels,
        position,
        inner_loops,
        controllers,
        record: raw.record,
        metrics: raw.metrics,
        warnings,
    })
}

/// `[inner_loops]` over the defaults: k_rate > 0, kp > 0, kd ≥ 0 (and, sampled every step,
/// [`check_inner_loops`]).
fn inner_loops(checks: &Checks, raw: &RawInnerLoops, path: FieldPath) -> Checked<InnerLoops> {
    let defaults = InnerLoops::default();
    let loops = InnerLoops {
        rate: RateLoop {
            gain: raw.rate_gain.unwrap_or(defaults.rate.gain),
        },
        attitude: AttitudeLoop {
            kp: raw.attitude_kp.unwrap_or(defaults.attitude.kp),
            kd: raw.attitude_kd.unwrap_or(defaults.attitude.kd),
        },
    };
    checks.positive(path.clone().key("rate_gain"), loops.rate.gain, "rate_gain k_rate (1/s)")?;
    checks.positive(path.clone().key("attitude_kp"), loops.attitude.kp, "attitude_kp (1/s²)")?;
    checks.ensure(loops.attitude.kd >= 0.0, path.key("attitude_kd"), || {
        format!("attitude_kd must be ≥ 0 1/s, got {}", loops.attitude.kd)
    })?;
    Ok(loops)
}

/// A vehicle's parameters: every one > 0 but the rotor inertia, which may be 0.
fn check_vehicle(checks: &Checks, vehicle: &Vehicle, path: FieldPath) -> Checked<()> {
    for (field, value, unit) in vehicle.parameters() {
        if field == "rotor_inertia" {
            checks.ensure(value >= 0.0, path.clone().key(field), || {
                format!("rotor_inertia must be ≥ 0 {unit}, got {value}")
            })?;
        } else {
            checks.positive(path.clone().key(field), value, &format!("vehicle.{field}"))?;
        }
    }
    Ok(())
}

/// `[motors]`; `preset_max` names where an upper limit the file does not give comes from.
fn check_motors(checks: &Checks, motors: &Motors, path: FieldPath, preset_max: &str) -> Checked<()> {
    let at = |key: &str| path.clone().key(key);
    checks.ensure(motors.time_constant >= 0.0, at("time_constant"), || {
        format!(
            "time_constant τ_m must be ≥ 0 s (0 = ideal rotors), got {}",
            motors.time_constant
        )
    })?;
    checks.ensure(motors.min_speed >= 0.0, at("min_speed"), || {
        format!("min_speed must be ≥ 0 rad/s, got {}", motors.min_speed)
    })?;
    if let Some(max) = motors.max_speed {
        checks.ensure_jointly(max > motors.min_speed, at("max_speed"), || {
            format!(
                "max_speed = {max} rad/s{preset_max} must exceed min_speed = {} rad/s",
                motors.min_speed
            )
        })?;
    }
    checks.ensure(motors.noise >= 0.0, at("noise"), || {
        format!(
            "noise is a standard deviation and must be ≥ 0 rad/s, got {}",
            motors.noise
        )
    })
}

/// Controller `i`, against those before it (names are unique), the channels' defaults and the
/// plant its model defaults to.
fn validate_controller(
    checks: &Checks,
    i: usize,
    rc: RawController,
    earlier: &[ControllerSpec],
    (channels, position, control_period): (&PerChannel<ChannelSpec>, Option<&PositionSpec>, f64),
    plant: &Vehicle,
    warnings: &mut Vec<String>,
) -> Checked<ControllerSpec> {
    let path = FieldPath::default().key("controllers").index(i);
    check_name(checks, path.clone().key("name"), &rc.name, earlier)?;
    checks.ensure(
        rc.disturbance_term.is_none() || rc.law.has_barrier(),
        path.clone().key("disturbance_term"),
        || "disturbance_term applies to law = \"smc-blf\" and \"smc-blf-rate\" only".into(),
    )?;
    checks.ensure(
        rc.equations == Equations::Corrected || rc.law.is_sliding(),
        path.clone().key("equations"),
        || "equations = \"printed\" reproduces the paper's typos in its sliding laws: it does not apply to law = \"pid\"".into(),
    )?;
    let model = rc.model.over(*plant);
    check_vehicle(checks, &model, path.clone().key("model"))?;
    let overrides = rc.gains.into_per_channel();
    for (channel, over) in overrides.iter() {
        if let Some(over) = over {
            check_fields(checks, rc.law, over, &path.clone().key("gains").key(channel.name()))?;
        }
    }
    let gains = PerChannel::try_from_fn(|channel| {
        let over = overrides[channel].as_ref();
        let gains = gains_over(&channels[channel], over);
        check_law(checks, &gains, rc.law, &gains_path(&path, channel, over))?;
        warnings.extend(bound_warning(
            &rc.name,
            rc.law,
            &channels[channel],
            &gains.sliding,
            channel,
        ));
        Ok(gains)
    })?;
    let design = (rc.law.spec().build)(&Options {
        law: rc.law,
        disturbance_term: rc.disturbance_term.unwrap_or_default(),
        equations: rc.equations,
        gains,
    });
    let safety_filter = rc
        .safety_filter
        .map(|raw| {
            let barrier = design.build().needs_barrier();
            validate_filter(
                checks,
                raw,
                channels,
                position,
                (barrier, control_period),
                path.clone().key("safety_filter"),
            )
        })
        .transpose()?;
    Ok(ControllerSpec {
        name: rc.name,
        color: rc.color.map_or(PALETTE[i % PALETTE.len()], |c| c.0),
        design,
        model,
        ideal: rc.ideal,
        safety_filter,
    })
}
