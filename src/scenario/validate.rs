//! Validation of the file types into a checked [`Scenario`]: every value's range, and the
//! conditions the laws need (κ > L_δ for SMC, |η1(0)| < h_b for SMC-BLF, the reference inside
//! the constraint). Each failure names its field and says what would be valid.

use toml_edit::{Item, Value};

use super::diagnostics::{Locator, Segment};
use super::file::{GainOverride, RawChannel, RawController, RawScenario};
use super::{ChannelSpec, ControllerSpec, FieldPath, MAX_DURATION, MAX_STEPS, Scenario, ScenarioError};
use crate::channel::{Channel, PerChannel};
use crate::control::{ChannelTuning, Controller, Gains, Law};
use crate::reference::Reference;

type Checked<T> = Result<T, ScenarioError>;

/// Colours given to controllers that do not choose one (colour-blind-safe, high contrast).
const PALETTE: [[u8; 3]; 6] = [
    [230, 75, 53],
    [55, 126, 220],
    [60, 175, 80],
    [170, 90, 200],
    [250, 160, 30],
    [30, 190, 190],
];

/// Located failures for one file.
struct Checks<'a> {
    locator: &'a Locator<'a>,
}

impl Checks<'_> {
    /// Fail at `path` with `message`.
    fn fail<T>(&self, path: FieldPath, message: String) -> Checked<T> {
        Err(self.locator.field(&path, message))
    }

    /// Fail at `path` with `message` unless `ok`.
    fn ensure(&self, ok: bool, path: FieldPath, message: impl FnOnce() -> String) -> Checked<()> {
        if ok { Ok(()) } else { self.fail(path, message()) }
    }

    /// `value` > 0, or "`what` must be > 0, got `value`".
    fn positive(&self, path: FieldPath, value: f64, what: &str) -> Checked<()> {
        self.ensure(value > 0.0, path, || format!("{what} must be > 0, got {value}"))
    }
}

/// `v` with at most six decimals, for messages (0.30000000000000004 reads as 0.3).
fn round6(v: f64) -> f64 {
    (v * 1e6).round() / 1e6
}

/// TOML allows `inf` and `nan`; quadviz does not, anywhere.
pub(super) fn check_finite(locator: &Locator, item: &Item, path: &mut FieldPath) -> Checked<()> {
    let mut child = |segment: Segment, item: &Item| {
        path.0.push(segment);
        let result = check_finite(locator, item, path);
        path.0.pop();
        result
    };
    if let Some(table) = item.as_table_like() {
        for (key, value) in table.iter() {
            child(Segment::Key(key.to_owned()), value)?;
        }
    } else if let Some(tables) = item.as_array_of_tables() {
        for (i, table) in tables.iter().enumerate() {
            child(Segment::Index(i), &Item::Table(table.clone()))?;
        }
    } else if let Some(value) = item.as_value() {
        match value {
            Value::Float(f) if !f.value().is_finite() => {
                return Err(locator.at(
                    f.span().map_or(0, |s| s.start),
                    path.to_string(),
                    format!("{} is not a finite number: every number must be finite", f.value()),
                ));
            }
            Value::Array(array) => {
                for (i, v) in array.iter().enumerate() {
                    child(Segment::Index(i), &Item::Value(v.clone()))?;
                }
            }
            Value::InlineTable(t) => {
                for (key, v) in t.iter() {
                    child(Segment::Key(key.to_owned()), &Item::Value(v.clone()))?;
                }
            }
            _ => {}
        }
    }
    Ok(())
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
    checks.ensure(raw.dt <= raw.duration, at("dt"), || {
        format!(
            "dt = {} s is longer than duration = {} s: dt must be in (0, duration]",
            raw.dt, raw.duration
        )
    })?;
    let steps = (raw.duration / raw.dt).round();
    checks.ensure(steps <= MAX_STEPS, at("dt"), || {
        format!(
            "duration / dt = {steps:.0} steps is more than the {MAX_STEPS:.0} quadviz accepts: raise dt or shorten the run"
        )
    })?;

    let v = raw.vehicle;
    for (field, value) in [
        ("mass", v.mass),
        ("gravity", v.gravity),
        ("arm_length", v.arm_length),
        ("ix", v.ix),
        ("iy", v.iy),
        ("iz", v.iz),
        ("thrust_coefficient", v.thrust_coefficient),
        ("drag_coefficient", v.drag_coefficient),
    ] {
        checks.positive(at("vehicle").key(field), value, &format!("vehicle.{field}"))?;
    }
    checks.ensure(v.rotor_inertia >= 0.0, at("vehicle").key("rotor_inertia"), || {
        format!("rotor_inertia must be ≥ 0 kg·m², got {}", v.rotor_inertia)
    })?;

    let record = raw.record;
    for (field, rate) in [("scalar_rate", record.scalar_rate), ("pose_rate", record.pose_rate)] {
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
    let any_blf = raw.controllers.iter().any(|c| c.law == Law::SmcBlf);

    let raw_channels = raw.channels.into_per_channel();
    let channels = PerChannel::try_from_fn(|channel| {
        let path = at("channels").key(channel.name());
        validate_channel(&checks, channel, &raw_channels[channel], &path, any_blf)
    })?;

    let mut warnings = Vec::new();
    let mut controllers: Vec<ControllerSpec> = Vec::with_capacity(raw.controllers.len());
    for (i, rc) in raw.controllers.into_iter().enumerate() {
        let spec = validate_controller(&checks, i, rc, &controllers, &channels, &mut warnings)?;
        controllers.push(spec);
    }

    Ok(Scenario {
        name: raw.name.unwrap_or(default_name),
        duration: raw.duration,
        dt: raw.dt,
        steps: steps as u64,
        seed: raw.seed,
        vehicle: raw.vehicle,
        start: raw.start,
        channels,
        controllers,
        record: raw.record,
        metrics: raw.metrics,
        warnings,
    })
}

/// Controller `i`, against those before it (names are unique) and the channels' defaults.
fn validate_controller(
    checks: &Checks,
    i: usize,
    rc: RawController,
    earlier: &[ControllerSpec],
    channels: &PerChannel<ChannelSpec>,
    warnings: &mut Vec<String>,
) -> Checked<ControllerSpec> {
    let path = FieldPath::default().key("controllers").index(i);
    let name_ok = !rc.name.is_empty()
        && rc
            .name
            .chars()
            .all(|ch| ch.is_ascii_alphanumeric() || matches!(ch, '-' | '_' | '.'));
    checks.ensure(name_ok, path.clone().key("name"), || {
        format!(
            "name {:?} must be non-empty ASCII letters, digits, '-', '_' or '.' (it names entities in the recording)",
            rc.name
        )
    })?;
    checks.ensure(
        !earlier.iter().any(|c| c.name == rc.name),
        path.clone().key("name"),
        || format!("two controllers are named {:?}: names must be unique", rc.name),
    )?;
    checks.ensure(
        rc.disturbance_term.is_none() || rc.law == Law::SmcBlf,
        path.clone().key("disturbance_term"),
        || "disturbance_term applies to law = \"smc-blf\" only".into(),
    )?;
    let overrides = rc.gains.into_per_channel();
    let tunings = PerChannel::try_from_fn(|channel| {
        let spec = &channels[channel];
        let over: Option<&GainOverride> = overrides[channel].as_ref();
        let base = spec.gains;
        let gains = Gains {
            c1: over.and_then(|o| o.c1).unwrap_or(base.c1),
            kappa: over.and_then(|o| o.kappa).unwrap_or(base.kappa),
            l_delta: over.and_then(|o| o.l_delta).unwrap_or(base.l_delta),
        };
        let gains_path = match over {
            Some(_) => path.clone().key("gains").key(channel.name()),
            None => FieldPath::default().key("channels").key(channel.name()).key("gains"),
        };
        check_gains(checks, &gains, rc.law, &gains_path)?;
        let bound = spec.disturbance.bound();
        if bound > gains.l_delta {
            warnings.push(format!(
                "{}: {} disturbance reaches {bound} but l_delta = {}: the finite-time guarantees assume |δ| ≤ L_δ",
                rc.name,
                channel.name(),
                gains.l_delta
            ));
        }
        Ok(ChannelTuning {
            gains,
            barrier: spec.barrier,
        })
    })?;
    Ok(ControllerSpec {
        name: rc.name,
        color: rc.color.unwrap_or(PALETTE[i % PALETTE.len()]),
        controller: Controller {
            law: rc.law,
            disturbance_term: rc.disturbance_term.unwrap_or_default(),
            equations: rc.equations,
            channels: tunings,
        },
    })
}

fn validate_channel(
    checks: &Checks,
    channel: Channel,
    raw: &RawChannel,
    path: &FieldPath,
    any_blf: bool,
) -> Checked<ChannelSpec> {
    let unit = channel.unit();
    let at = |key: &str| path.clone().key(key);
    let reference_path = at("reference");
    if let Reference::MinimumJerk { duration, .. } = raw.reference {
        checks.ensure(duration > 0.0, reference_path.clone().key("duration"), || {
            format!("a minimum-jerk move needs duration > 0 s, got {duration}")
        })?;
    }
    if let Some(gust) = raw.disturbance.gust {
        checks.ensure(
            gust.duration > 0.0,
            at("disturbance").key("gust").key("duration"),
            || format!("gust duration must be > 0 s, got {}", gust.duration),
        )?;
    }
    checks.ensure(raw.disturbance.noise >= 0.0, at("disturbance").key("noise"), || {
        format!("noise is a half-width and must be ≥ 0, got {}", raw.disturbance.noise)
    })?;
    let h_c = raw.constraint;
    checks.ensure(h_c > 0.0, at("constraint"), || {
        format!("constraint h_c must be > 0 {unit}, got {h_c}")
    })?;
    let sup = raw.reference.sup_abs();
    let room = h_c - sup;
    let barrier = match raw.barrier {
        Some(h_b) if h_b <= 0.0 => {
            return checks.fail(at("barrier"), format!("barrier h_b must be > 0 {unit}, got {h_b}"));
        }
        Some(h_b) if h_b > room + 1e-12 => {
            return checks.fail(
                at("barrier"),
                format!(
                    "barrier h_b = {h_b} {unit} is wider than h_c − sup|y_d| = {h_c} − {sup} = {room}: |y| could leave the constraint"
                ),
            );
        }
        Some(h_b) => h_b,
        None if room <= 0.0 => {
            return checks.fail(
                reference_path,
                format!(
                    "the reference leaves the constraint: sup|y_d| = {sup} {unit} ≥ h_c = {h_c} {unit}, so h_b = h_c − sup|y_d| = {} ≤ 0; the reference must stay strictly inside |y| < h_c (raise constraint or shrink the reference)",
                    round6(room)
                ),
            );
        }
        None => room,
    };
    let reference0 = raw.reference.sample(0.0);
    let finite = [reference0.value, reference0.rate, reference0.acceleration, sup]
        .iter()
        .all(|v| v.is_finite());
    checks.ensure(finite, reference_path, || {
        format!(
            "the reference overflows (y_d, ẏ_d, ÿ_d at t = 0: {reference0:?}): use amplitudes and frequencies of a sane size"
        )
    })?;
    let initial = raw
        .initial
        .as_ref()
        .map_or((reference0.value, reference0.rate), |i| (i.value, i.rate));
    let eta10 = initial.0 - reference0.value;
    checks.ensure(!any_blf || eta10.abs() < barrier, at("initial").key("value"), || {
        format!(
            "the initial error |η1(0)| = |{} − {}| = {} {unit} is not inside the barrier h_b = {} {unit}: the SMC-BLF law is defined only for |η1(0)| < h_b",
            initial.0,
            reference0.value,
            round6(eta10.abs()),
            round6(barrier)
        )
    })?;
    Ok(ChannelSpec {
        reference: raw.reference,
        initial,
        constraint: h_c,
        barrier,
        gains: Gains {
            c1: raw.gains.c1,
            kappa: raw.gains.kappa,
            l_delta: raw.gains.l_delta,
        },
        disturbance: raw.disturbance,
    })
}

fn check_gains(checks: &Checks, gains: &Gains, law: Law, path: &FieldPath) -> Checked<()> {
    let at = |field: &str| path.clone().key(field);
    checks.ensure(gains.c1 > 0.0, at("c1"), || {
        format!(
            "c1 must be > 0 1/s (it sets the sliding surface's decay), got {}",
            gains.c1
        )
    })?;
    checks.ensure(gains.l_delta >= 0.0, at("l_delta"), || {
        format!("l_delta is a bound on |δ| and must be ≥ 0, got {}", gains.l_delta)
    })?;
    checks.positive(at("kappa"), gains.kappa, "kappa")?;
    checks.ensure(law != Law::Smc || gains.kappa > gains.l_delta, at("kappa"), || {
        format!(
            "for law = \"smc\", kappa = {} must exceed l_delta = {} (eq. 28: κ > L_δ), e.g. kappa = {}",
            gains.kappa,
            gains.l_delta,
            gains.l_delta + 1.0
        )
    })
}
