//! Scenario files (TOML): the schema, and its validation into a checked [`Scenario`].
//!
//! Every number is checked once, here; past this door the simulator trusts the types. The
//! commented reference of every field, with units and defaults, is `scenarios/reference.toml`.

mod error;

pub use error::{Diagnostic, FieldPath, ScenarioError};

use std::path::Path;

use serde::Deserialize;
use toml_edit::{ImDocument, Item, Value};

use crate::channel::Channel;
use crate::control::{Controller, DisturbanceTerm, Equations, Gains, Law, SlidingLaw};
use crate::disturbance::Disturbance;
use crate::model::Vehicle;
use crate::reference::Reference;
use error::Locator;

/// The longest run quadviz accepts, s (one day of simulated time).
pub const MAX_DURATION: f64 = 86_400.0;
/// The most steps one run may take.
pub const MAX_STEPS: f64 = 1e9;

/// A validated scenario: everything one run needs.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// Shown in the viewer and the summary. Default: the file's stem.
    pub name: String,
    /// Simulated time, s.
    pub duration: f64,
    /// Integration and control step, s.
    pub dt: f64,
    /// Number of steps: duration / dt, rounded.
    pub steps: u64,
    /// Seeds the disturbance noise.
    pub seed: u64,
    pub vehicle: Vehicle,
    pub start: Start,
    /// Per channel, in [`Channel::ALL`] order.
    pub channels: [ChannelSpec; 4],
    pub controllers: Vec<ControllerSpec>,
    pub record: RecordSettings,
    pub metrics: MetricsSettings,
    /// Things that are valid but probably not meant (e.g. a disturbance beyond L_δ).
    pub warnings: Vec<String>,
}

/// One channel's task: track `reference` within `constraint`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChannelSpec {
    pub reference: Reference,
    /// (y(0), ẏ(0)), channel units and per second.
    pub initial: (f64, f64),
    /// Output constraint h_c: |y| ≤ h_c (eq. 14), channel units.
    pub constraint: f64,
    /// Error barrier h_b: |η1| < h_b, channel units.
    pub barrier: f64,
    pub gains: Gains,
    pub disturbance: Disturbance,
}

/// One controller to run, on its own copy of the plant.
#[derive(Debug, Clone, PartialEq)]
pub struct ControllerSpec {
    /// Unique; names its entities in the recording.
    pub name: String,
    /// RGB, used for every series of this controller.
    pub color: [u8; 3],
    pub controller: Controller,
}

/// Horizontal initial state (x and y are not controlled).
#[derive(Debug, Clone, Copy, PartialEq, Default, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Start {
    /// m. Default 0.
    pub x: f64,
    /// m. Default 0.
    pub y: f64,
    /// m/s. Default 0.
    pub vx: f64,
    /// m/s. Default 0.
    pub vy: f64,
}

/// What is logged, and how often.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RecordSettings {
    /// Rate of every scalar series, Hz. Default: every step (1/dt). Rounded to whole steps.
    pub scalar_rate: Option<f64>,
    /// Rate of the 3D poses, Hz. Default: every step (1/dt). Rounded to whole steps.
    pub pose_rate: Option<f64>,
    /// Length of the path trail drawn behind each vehicle, s. Default 3.
    pub trail: f64,
    /// Sideways distance between controllers in the 3D view (display only), m. Default 1.
    pub spacing: f64,
    /// Where the 3D view draws the vehicles horizontally. Default: pinned.
    pub horizontal: HorizontalDisplay,
}

/// x and y are not controlled, so a vehicle drifts (tens of metres in the paper's run); the 3D
/// view can follow that or keep each vehicle over its lane.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum HorizontalDisplay {
    /// Each vehicle over its lane's origin: attitude and altitude as simulated, x = y = 0.
    #[default]
    Pinned,
    /// Each vehicle at its simulated x and y.
    Free,
}

impl Default for RecordSettings {
    fn default() -> Self {
        Self {
            scalar_rate: None,
            pose_rate: None,
            trail: 3.0,
            spacing: 1.0,
            horizontal: HorizontalDisplay::Pinned,
        }
    }
}

impl RecordSettings {
    /// Steps between two logged samples at `rate` (Hz), for step `dt` (s): at least 1.
    pub fn every(rate: Option<f64>, dt: f64) -> u64 {
        rate.map_or(1, |r| ((1.0 / (r * dt)).round() as u64).max(1))
    }
}

/// How the summary's metrics are measured.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MetricsSettings {
    /// Settling band as a fraction of the channel's barrier h_b: a channel has settled once |η1|
    /// stays below `settling_band · h_b`. Default 0.05.
    pub settling_band: f64,
    /// Start of the steady-state window over which `steady_chattering` is measured, s.
    /// Default: half the duration.
    pub steady_from: Option<f64>,
}

impl Default for MetricsSettings {
    fn default() -> Self {
        Self {
            settling_band: 0.05,
            steady_from: None,
        }
    }
}

// ---- The file format, as serde reads it. ----

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawScenario {
    name: Option<String>,
    #[allow(dead_code)] // documentation for the reader of the file
    description: Option<String>,
    duration: f64,
    #[serde(default = "default_dt")]
    dt: f64,
    #[serde(default)]
    seed: u64,
    #[serde(default)]
    vehicle: Vehicle,
    #[serde(default)]
    start: Start,
    #[serde(default)]
    record: RecordSettings,
    #[serde(default)]
    metrics: MetricsSettings,
    channels: RawChannels,
    controllers: Vec<RawController>,
}

fn default_dt() -> f64 {
    1e-3
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawChannels {
    roll: RawChannel,
    pitch: RawChannel,
    yaw: RawChannel,
    altitude: RawChannel,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawChannel {
    reference: Reference,
    initial: Option<Initial>,
    constraint: f64,
    barrier: Option<f64>,
    gains: RawGains,
    #[serde(default)]
    disturbance: Disturbance,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Initial {
    value: f64,
    #[serde(default)]
    rate: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawGains {
    c1: f64,
    kappa: f64,
    l_delta: f64,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct GainOverride {
    c1: Option<f64>,
    kappa: Option<f64>,
    l_delta: Option<f64>,
}

#[derive(Deserialize, Default)]
#[serde(default, deny_unknown_fields)]
struct GainOverrides {
    roll: Option<GainOverride>,
    pitch: Option<GainOverride>,
    yaw: Option<GainOverride>,
    altitude: Option<GainOverride>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawController {
    name: String,
    law: Law,
    #[serde(default)]
    equations: Equations,
    disturbance_term: Option<DisturbanceTerm>,
    color: Option<[u8; 3]>,
    #[serde(default)]
    gains: GainOverrides,
}

/// Colours given to controllers that do not choose one (colour-blind-safe, high contrast).
const PALETTE: [[u8; 3]; 6] = [
    [230, 75, 53],
    [55, 126, 220],
    [60, 175, 80],
    [170, 90, 200],
    [250, 160, 30],
    [30, 190, 190],
];

impl Scenario {
    /// Read and validate a scenario file.
    pub fn load(path: &Path) -> Result<Scenario, ScenarioError> {
        let read_error = |reason: String| ScenarioError::Read {
            path: path.to_owned(),
            reason,
        };
        if path.is_dir() {
            return Err(read_error("it is a directory, not a TOML file".into()));
        }
        let bytes = std::fs::read(path).map_err(|e| read_error(e.to_string()))?;
        let text = match String::from_utf8(bytes) {
            Ok(text) => text,
            Err(e) => {
                // Locate the first bad byte in the text before it, which is valid.
                let valid = e.utf8_error().valid_up_to();
                let prefix = String::from_utf8_lossy(&e.as_bytes()[..valid]).into_owned();
                let locator = Locator {
                    file: path,
                    text: &prefix,
                    document: None,
                };
                return Err(locator.at(
                    valid,
                    String::new(),
                    format!("not UTF-8 text (invalid byte at offset {valid}): a scenario is a TOML text file"),
                ));
            }
        };
        Scenario::parse(&text, path)
    }

    /// Validate scenario text; `file` names it in errors and gives the default name.
    pub fn parse(text: &str, file: &Path) -> Result<Scenario, ScenarioError> {
        let mut locator = Locator {
            file,
            text,
            document: None,
        };
        if text.trim().is_empty() {
            return Err(locator.at(0, String::new(), "the file is empty: a scenario needs at least `duration`, `[channels.*]` and `[[controllers]]` (see scenarios/reference.toml)".into()));
        }
        let document = ImDocument::parse(text.to_owned()).map_err(|e| {
            let at = e.span().map_or(0, |s| s.start);
            // toml_edit puts its "expected ..." on a line of its own: keep the message on one line.
            let lines: Vec<&str> = e.message().lines().map(str::trim).filter(|l| !l.is_empty()).collect();
            let message = match lines.join("; ") {
                // toml_edit says nothing when the file ends after a `key =`.
                m if m.is_empty() && at >= text.trim_end().len() => {
                    "the file ends where a value is expected after `=`".to_owned()
                }
                m if m.is_empty() => "unexpected text".to_owned(),
                m => m,
            };
            let field = duplicate_key_field(&message).unwrap_or_default();
            locator.at(at, field, format!("TOML syntax: {message}"))
        })?;
        locator.document = Some(&document);
        check_finite(&locator, document.as_item(), &mut FieldPath::default())?;
        let raw: RawScenario = toml_edit::de::from_document(document.clone()).map_err(|e| {
            let at = e.span().map_or(0, |s| s.start);
            let message = explain_serde(e.message());
            // An error about the root table (a missing top-level field) has the root's span, which
            // starts at the first key: that key is not the field.
            let about_root = e.span().is_none() || e.span() == document.as_item().span();
            let mut field = if about_root { String::new() } else { locator.path_at(at) };
            if let Some(missing) = quoted_after(e.message(), "missing field") {
                field = if field.is_empty() {
                    missing
                } else {
                    format!("{field}.{missing}")
                };
            }
            // Internally tagged enums (`reference`) are buffered by serde, which loses the span of
            // an unknown key: the error points at the table, so find the key in it.
            if let Some(unknown) = quoted_after(e.message(), "unknown field")
                && field != unknown
                && !field.ends_with(&format!(".{unknown}"))
                && let Some((key_at, key_field)) = locator.key_in_table_at(at, &unknown)
            {
                return locator.at(key_at, key_field, message);
            }
            locator.at(at, field, message)
        })?;
        let default_name = file
            .file_stem()
            .map_or("scenario".into(), |s| s.to_string_lossy().into_owned());
        validate(raw, default_name, &locator)
    }
}

/// TOML allows `inf` and `nan`; quadviz does not, anywhere.
fn check_finite(locator: &Locator, item: &Item, path: &mut FieldPath) -> Result<(), ScenarioError> {
    if let Some(table) = item.as_table_like() {
        for (key, child) in table.iter() {
            path.0.push(error::Segment::Key(key.to_owned()));
            check_finite(locator, child, path)?;
            path.0.pop();
        }
    } else if let Some(tables) = item.as_array_of_tables() {
        for (i, table) in tables.iter().enumerate() {
            path.0.push(error::Segment::Index(i));
            check_finite(locator, &Item::Table(table.clone()), path)?;
            path.0.pop();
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
                    path.0.push(error::Segment::Index(i));
                    check_finite(locator, &Item::Value(v.clone()), path)?;
                    path.0.pop();
                }
            }
            Value::InlineTable(t) => {
                for (key, v) in t.iter() {
                    path.0.push(error::Segment::Key(key.to_owned()));
                    check_finite(locator, &Item::Value(v.clone()), path)?;
                    path.0.pop();
                }
            }
            _ => {}
        }
    }
    Ok(())
}

/// The dotted key a toml_edit "duplicate key `K` in table `T`" (or "in document root") names.
fn duplicate_key_field(message: &str) -> Option<String> {
    let marker = "duplicate key `";
    let (key, rest) = message[message.find(marker)? + marker.len()..].split_once('`')?;
    if rest.starts_with(" in document root") {
        return Some(key.to_owned());
    }
    let (table, _) = rest.strip_prefix(" in table `")?.split_once('`')?;
    Some(format!("{table}.{key}"))
}

/// The first back-quoted word after `marker` in a serde message.
fn quoted_after(message: &str, marker: &str) -> Option<String> {
    let rest = &message[message.find(marker)? + marker.len()..];
    let start = rest.find('`')? + 1;
    let end = start + rest[start..].find('`')?;
    Some(rest[start..end].to_owned())
}

/// serde's message, with a "did you mean" for a misspelt key or variant.
fn explain_serde(message: &str) -> String {
    let message = message.trim();
    let unknown = quoted_after(message, "unknown field").or_else(|| quoted_after(message, "unknown variant"));
    let (Some(unknown), Some(list)) = (unknown, message.split_once("expected ").map(|(_, l)| l)) else {
        return message.to_owned();
    };
    let candidates: Vec<&str> = list.split('`').skip(1).step_by(2).collect();
    let best = candidates
        .iter()
        .map(|c| (strsim::damerau_levenshtein(&unknown, c), *c))
        .min()
        // Not when every character would change: `x` is not a misspelt `dt`.
        .filter(|(distance, c)| *distance <= 2.max(c.len() / 3) && *distance < unknown.chars().count());
    match best {
        Some((_, suggestion)) => format!("{message}; did you mean `{suggestion}`?"),
        None => message.to_owned(),
    }
}

/// `v` with at most six decimals, for messages (0.30000000000000004 reads as 0.3).
fn round6(v: f64) -> f64 {
    (v * 1e6).round() / 1e6
}

/// An error at `path`.
fn fail<T>(locator: &Locator, path: FieldPath, message: String) -> Result<T, ScenarioError> {
    Err(locator.field(&path, message))
}

fn validate(raw: RawScenario, default_name: String, locator: &Locator) -> Result<Scenario, ScenarioError> {
    let root = FieldPath::default();
    let positive = |path: FieldPath, value: f64, what: &str| -> Result<(), ScenarioError> {
        if value > 0.0 {
            Ok(())
        } else {
            fail(locator, path, format!("{what} must be > 0, got {value}"))
        }
    };

    positive(root.clone().key("duration"), raw.duration, "duration (s)")?;
    if raw.duration > MAX_DURATION {
        return fail(
            locator,
            root.clone().key("duration"),
            format!(
                "duration = {} s is longer than the {MAX_DURATION} s (one day) quadviz accepts",
                raw.duration
            ),
        );
    }
    positive(root.clone().key("dt"), raw.dt, "dt (s)")?;
    if raw.dt > raw.duration {
        return fail(
            locator,
            root.clone().key("dt"),
            format!(
                "dt = {} s is longer than duration = {} s: dt must be in (0, duration]",
                raw.dt, raw.duration
            ),
        );
    }
    let steps = (raw.duration / raw.dt).round();
    if steps > MAX_STEPS {
        return fail(
            locator,
            root.clone().key("dt"),
            format!(
                "duration / dt = {steps:.0} steps is more than the {MAX_STEPS:.0} quadviz accepts: raise dt or shorten the run"
            ),
        );
    }

    let v = raw.vehicle;
    let vehicle_path = root.clone().key("vehicle");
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
        positive(vehicle_path.clone().key(field), value, &format!("vehicle.{field}"))?;
    }
    if v.rotor_inertia < 0.0 {
        return fail(
            locator,
            vehicle_path.key("rotor_inertia"),
            format!("rotor_inertia must be ≥ 0 kg·m², got {}", v.rotor_inertia),
        );
    }

    let record_path = root.clone().key("record");
    for (field, rate) in [
        ("scalar_rate", raw.record.scalar_rate),
        ("pose_rate", raw.record.pose_rate),
    ] {
        if let Some(rate) = rate {
            positive(record_path.clone().key(field), rate, &format!("record.{field} (Hz)"))?;
        }
    }
    if raw.record.trail < 0.0 {
        return fail(
            locator,
            record_path.clone().key("trail"),
            format!("record.trail must be ≥ 0 s, got {}", raw.record.trail),
        );
    }
    if raw.record.spacing < 0.0 {
        return fail(
            locator,
            record_path.key("spacing"),
            format!("record.spacing must be ≥ 0 m, got {}", raw.record.spacing),
        );
    }
    let band = raw.metrics.settling_band;
    if !(band > 0.0 && band < 1.0) {
        return fail(
            locator,
            root.clone().key("metrics").key("settling_band"),
            format!("settling_band must be in (0, 1), got {band}"),
        );
    }

    if let Some(from) = raw.metrics.steady_from
        && !(0.0..raw.duration).contains(&from)
    {
        return fail(
            locator,
            root.clone().key("metrics").key("steady_from"),
            format!(
                "steady_from must be in [0, duration) = [0, {}) s, got {from}",
                raw.duration
            ),
        );
    }
    if raw.controllers.is_empty() {
        return fail(
            locator,
            root.clone().key("controllers"),
            "at least one [[controllers]] entry is needed".into(),
        );
    }
    let any_blf = raw.controllers.iter().any(|c| c.law == Law::SmcBlf);

    let mut warnings = Vec::new();
    let raw_channels = [
        &raw.channels.roll,
        &raw.channels.pitch,
        &raw.channels.yaw,
        &raw.channels.altitude,
    ];
    let mut channels = Vec::with_capacity(4);
    for (channel, raw_channel) in Channel::ALL.into_iter().zip(raw_channels) {
        let path = root.clone().key("channels").key(channel.name());
        channels.push(validate_channel(channel, raw_channel, &path, any_blf, locator)?);
    }
    let channels: [ChannelSpec; 4] = [channels[0], channels[1], channels[2], channels[3]];

    let mut controllers: Vec<ControllerSpec> = Vec::with_capacity(raw.controllers.len());
    for (i, rc) in raw.controllers.into_iter().enumerate() {
        let path = root.clone().key("controllers").index(i);
        if rc.name.is_empty()
            || !rc
                .name
                .chars()
                .all(|ch| ch.is_ascii_alphanumeric() || matches!(ch, '-' | '_' | '.'))
        {
            return fail(
                locator,
                path.key("name"),
                format!(
                    "name {:?} must be non-empty ASCII letters, digits, '-', '_' or '.' (it names entities in the recording)",
                    rc.name
                ),
            );
        }
        if controllers.iter().any(|c| c.name == rc.name) {
            return fail(
                locator,
                path.key("name"),
                format!("two controllers are named {:?}: names must be unique", rc.name),
            );
        }
        if rc.disturbance_term.is_some() && rc.law != Law::SmcBlf {
            return fail(
                locator,
                path.key("disturbance_term"),
                "disturbance_term applies to law = \"smc-blf\" only".into(),
            );
        }
        let overrides = [&rc.gains.roll, &rc.gains.pitch, &rc.gains.yaw, &rc.gains.altitude];
        let mut laws = Vec::with_capacity(4);
        for (channel, over) in Channel::ALL.into_iter().zip(overrides) {
            let base = channels[channel as usize].gains;
            let o = over.as_ref();
            let gains = Gains {
                c1: o.and_then(|o| o.c1).unwrap_or(base.c1),
                kappa: o.and_then(|o| o.kappa).unwrap_or(base.kappa),
                l_delta: o.and_then(|o| o.l_delta).unwrap_or(base.l_delta),
            };
            let gains_path = if o.is_some() {
                path.clone().key("gains").key(channel.name())
            } else {
                root.clone().key("channels").key(channel.name()).key("gains")
            };
            check_gains(&gains, rc.law, &gains_path, locator)?;
            let bound = channels[channel as usize].disturbance.bound();
            if bound > gains.l_delta {
                warnings.push(format!(
                    "{}: {} disturbance reaches {bound} but l_delta = {}: the finite-time guarantees assume |δ| ≤ L_δ",
                    rc.name,
                    channel.name(),
                    gains.l_delta
                ));
            }
            laws.push(SlidingLaw {
                law: rc.law,
                gains,
                barrier: channels[channel as usize].barrier,
                disturbance_term: rc.disturbance_term.unwrap_or_default(),
                signed_barrier_term: rc.equations == Equations::Printed,
            });
        }
        controllers.push(ControllerSpec {
            name: rc.name,
            color: rc.color.unwrap_or(PALETTE[i % PALETTE.len()]),
            controller: Controller {
                laws: [laws[0], laws[1], laws[2], laws[3]],
                equations: rc.equations,
            },
        });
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

fn validate_channel(
    channel: Channel,
    raw: &RawChannel,
    path: &FieldPath,
    any_blf: bool,
    locator: &Locator,
) -> Result<ChannelSpec, ScenarioError> {
    let unit = channel.unit();
    let reference_path = path.clone().key("reference");
    match raw.reference {
        Reference::MinimumJerk { duration, .. } if duration <= 0.0 => {
            return fail(
                locator,
                reference_path.key("duration"),
                format!("a minimum-jerk move needs duration > 0 s, got {duration}"),
            );
        }
        _ => {}
    }
    if let Some(gust) = raw.disturbance.gust
        && gust.duration <= 0.0
    {
        return fail(
            locator,
            path.clone().key("disturbance").key("gust").key("duration"),
            format!("gust duration must be > 0 s, got {}", gust.duration),
        );
    }
    if raw.disturbance.noise < 0.0 {
        return fail(
            locator,
            path.clone().key("disturbance").key("noise"),
            format!("noise is a half-width and must be ≥ 0, got {}", raw.disturbance.noise),
        );
    }
    let h_c = raw.constraint;
    if h_c <= 0.0 {
        return fail(
            locator,
            path.clone().key("constraint"),
            format!("constraint h_c must be > 0 {unit}, got {h_c}"),
        );
    }
    let sup = raw.reference.sup_abs();
    let room = h_c - sup;
    let barrier = match raw.barrier {
        Some(h_b) if h_b <= 0.0 => {
            return fail(
                locator,
                path.clone().key("barrier"),
                format!("barrier h_b must be > 0 {unit}, got {h_b}"),
            );
        }
        Some(h_b) if h_b > room + 1e-12 => {
            return fail(
                locator,
                path.clone().key("barrier"),
                format!(
                    "barrier h_b = {h_b} {unit} is wider than h_c − sup|y_d| = {h_c} − {sup} = {room}: |y| could leave the constraint"
                ),
            );
        }
        Some(h_b) => h_b,
        None if room <= 0.0 => {
            return fail(
                locator,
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
    if ![reference0.value, reference0.rate, reference0.acceleration, sup]
        .iter()
        .all(|v| v.is_finite())
    {
        return fail(
            locator,
            reference_path,
            format!(
                "the reference overflows (y_d, ẏ_d, ÿ_d at t = 0: {reference0:?}): use amplitudes and frequencies of a sane size"
            ),
        );
    }
    let initial = raw
        .initial
        .as_ref()
        .map_or((reference0.value, reference0.rate), |i| (i.value, i.rate));
    let eta10 = initial.0 - reference0.value;
    if any_blf && eta10.abs() >= barrier {
        return fail(
            locator,
            path.clone().key("initial").key("value"),
            format!(
                "the initial error |η1(0)| = |{} − {}| = {} {unit} is not inside the barrier h_b = {} {unit}: the SMC-BLF law is defined only for |η1(0)| < h_b",
                initial.0,
                reference0.value,
                round6(eta10.abs()),
                round6(barrier)
            ),
        );
    }
    let gains = Gains {
        c1: raw.gains.c1,
        kappa: raw.gains.kappa,
        l_delta: raw.gains.l_delta,
    };
    Ok(ChannelSpec {
        reference: raw.reference,
        initial,
        constraint: h_c,
        barrier,
        gains,
        disturbance: raw.disturbance,
    })
}

fn check_gains(gains: &Gains, law: Law, path: &FieldPath, locator: &Locator) -> Result<(), ScenarioError> {
    let err = |field: &str, message: String| Err(locator.field(&path.clone().key(field), message));
    if gains.c1 <= 0.0 {
        return err(
            "c1",
            format!(
                "c1 must be > 0 1/s (it sets the sliding surface's decay), got {}",
                gains.c1
            ),
        );
    }
    if gains.l_delta < 0.0 {
        return err(
            "l_delta",
            format!("l_delta is a bound on |δ| and must be ≥ 0, got {}", gains.l_delta),
        );
    }
    if gains.kappa <= 0.0 {
        return err("kappa", format!("kappa must be > 0, got {}", gains.kappa));
    }
    if law == Law::Smc && gains.kappa <= gains.l_delta {
        return err(
            "kappa",
            format!(
                "for law = \"smc\", kappa = {} must exceed l_delta = {} (eq. 28: κ > L_δ), e.g. kappa = {}",
                gains.kappa,
                gains.l_delta,
                gains.l_delta + 1.0
            ),
        );
    }
    Ok(())
}
