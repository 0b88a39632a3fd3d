//! Scenario files (TOML): the checked [`Scenario`] a run is made from, and how a file becomes one.
//!
//! Every number is checked once, at this door (`validate`); past it the simulator trusts the
//! types. The file as serde reads it is in `file`, the located errors in `diagnostics`. The
//! commented reference of every field, with units and defaults, is `scenarios/reference.toml`.

mod channels;
mod checks;
mod controllers;
mod diagnostics;
pub mod fields;
mod file;
mod filter;
mod flight;
mod gains;
mod names;
mod position;
mod read;
mod source;
mod validate;

pub use checks::check_finite;
pub use diagnostics::Locator;
pub use diagnostics::{Diagnostic, FieldPath, Problem, ScenarioError, Segment};
pub use file::Exactly;
pub use read::{MAX_FILE_BYTES, read_capped};

use std::path::Path;

use serde::Deserialize;
use toml_edit::ImDocument;

use crate::channel::PerChannel;
use crate::constraint::Constraint;
use crate::control::{Cbf, Design, Gains, InnerLoops, PidGains, PositionLoop};
use crate::disturbance::Disturbance;
use crate::motors::Motors;
use crate::plant::Vehicle;
use crate::reference::Reference;
use crate::sensors::Sensor;
use crate::trajectory::Trajectory;
use file::RawScenario;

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
    /// Integration step, s.
    pub dt: f64,
    /// Number of steps: duration / dt, rounded.
    pub steps: u64,
    /// Steps between two control updates (the command is held in between): 1 unless
    /// `control_rate` is below the simulation rate 1/dt.
    pub control_every: u64,
    /// Seeds the disturbance noise.
    pub seed: u64,
    /// The plant.
    pub vehicle: Vehicle,
    /// The plant's rotors.
    pub motors: Motors,
    pub start: Start,
    pub channels: PerChannel<ChannelSpec>,
    /// A position reference and the outer loop that flies it, if the scenario has `[position]`.
    pub position: Option<PositionSpec>,
    /// The inner loops that fly a controller's rates or attitude command (`[inner_loops]`).
    pub inner_loops: InnerLoops,
    pub controllers: Vec<ControllerSpec>,
    pub record: RecordSettings,
    pub metrics: MetricsSettings,
    /// Things that are valid but probably not meant (e.g. a disturbance beyond L_δ).
    pub warnings: Vec<String>,
}

/// One channel's task: track `reference` within `constraint`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChannelSpec {
    pub reference: ChannelReference,
    /// (y(0), ẏ(0)), channel units and per second.
    pub initial: (f64, f64),
    /// The output constraint and the barrier SMC-BLF puts on the error.
    pub constraint: Constraint,
    /// The narrowest the barrier gets over the run (h_b for a fixed one), channel units: the
    /// settling band is a fraction of it.
    pub narrowest_barrier: f64,
    /// The gains every sliding controller uses unless it overrides them.
    pub gains: Gains,
    /// The gains every PID uses unless it overrides them.
    pub pid: PidGains,
    pub disturbance: Disturbance,
    /// What the controllers' sensor adds to this channel.
    pub sensor: Sensor,
    /// The sensor's delay in control samples.
    pub sensor_delay: usize,
}

/// Where a channel's reference y_d(t) comes from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ChannelReference {
    /// The channel's own `reference`, a signal of time.
    Signal(Reference),
    /// The position loop's (`[position]`): the trajectory's z for altitude; for roll and pitch,
    /// each vehicle's own tilt towards it, within ±max_tilt.
    Position,
}

impl ChannelReference {
    /// The channel's own signal, if it has one.
    pub fn signal(&self) -> Option<&Reference> {
        match self {
            ChannelReference::Signal(reference) => Some(reference),
            ChannelReference::Position => None,
        }
    }
}

/// `[position]`: a trajectory p_d(t) for x, y and z, and the outer loop that turns the error from it
/// into roll and pitch references (docs/trajectories.md).
#[derive(Debug, Clone, PartialEq)]
pub struct PositionSpec {
    pub trajectory: Trajectory,
    pub outer_loop: PositionLoop,
    /// A box the position is reported against in the summary (held, margin), if given.
    pub bounds: Option<PositionBox>,
}

/// lower ≤ (x, y, z) ≤ upper, m (NED: z down).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PositionBox {
    pub lower: [f64; 3],
    pub upper: [f64; 3],
}

impl PositionBox {
    /// The smallest distance from `p` to a face, m: negative outside.
    pub fn margin(&self, p: [f64; 3]) -> f64 {
        (0..3)
            .map(|k| (p[k] - self.lower[k]).min(self.upper[k] - p[k]))
            .fold(f64::INFINITY, f64::min)
    }
}

/// One controller to run, on its own copy of the plant.
#[derive(Debug, Clone, PartialEq)]
pub struct ControllerSpec {
    /// Unique; names its entities in the recording.
    pub name: String,
    /// RGB, used for every series of this controller.
    pub color: [u8; 3],
    /// The paper's sliding law as the file gives it, or a controller of your own.
    pub design: Design,
    /// The vehicle the controller believes it flies: the plant's, unless the scenario gives it a
    /// mismatched `model`.
    pub model: Vehicle,
    /// Fly the paper's ideal vehicle (ideal rotors, perfect sensors) whatever the scenario's
    /// `[motors]` and sensors, for comparison.
    pub ideal: bool,
    /// A CBF safety filter between the controller and its rotors, if the scenario gives one.
    pub safety_filter: Option<Cbf>,
}

impl ControllerSpec {
    /// Whether this controller's rotors are the scenario's non-ideal ones.
    pub fn has_motors(&self, scenario_motors: &Motors) -> bool {
        !self.ideal && !scenario_motors.is_ideal()
    }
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
    /// Rate of every scalar series in a file (`--save`, `--stdout`), Hz. Default: every step
    /// (1/dt). Rounded to whole steps.
    pub scalar_rate: Option<f64>,
    /// Rate of the 3D poses in a file, Hz. Default: every step (1/dt). Rounded to whole steps.
    pub pose_rate: Option<f64>,
    /// Rate of every scalar series sent to a live viewer (`--spawn`, `--connect`, `--serve`), Hz:
    /// no screen shows more, and a viewer fed 1 kHz of every series falls behind. Default 200;
    /// at most every step.
    pub live_scalar_rate: f64,
    /// Rate of the 3D poses sent to a live viewer, Hz. Default 60; at most every step.
    pub live_pose_rate: f64,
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
            live_scalar_rate: 200.0,
            live_pose_rate: 60.0,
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

impl Scenario {
    /// Read and validate a scenario file.
    pub fn load(path: &Path) -> Result<Scenario, ScenarioError> {
        Self::load_document(path).map(|(scenario, _)| scenario)
    }

    /// [`Scenario::load`], and the document it parsed (as [`Scenario::parse_document`] gives it).
    pub fn load_document(path: &Path) -> Result<(Scenario, toml_edit::DocumentMut), ScenarioError> {
        let read_error = |reason: String| ScenarioError::Read {
            path: path.to_owned(),
            reason,
        };
        if path.is_dir() {
            return Err(read_error("it is a directory, not a TOML file".into()));
        }
        let bytes = read::read_capped(path).map_err(read_error)?;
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
        Scenario::parse_document(&text, path)
    }

    /// Validate scenario text; `file` names it in errors and gives the default name.
    pub fn parse(text: &str, file: &Path) -> Result<Scenario, ScenarioError> {
        Self::parse_text(text, file).map(|(scenario, _)| scenario)
    }

    /// [`Scenario::parse`], and the document it parsed: to edit in memory and validate again with
    /// [`Scenario::from_document`] (a campaign's runs are its base with their values written in),
    /// without writing text and parsing it again.
    pub fn parse_document(text: &str, file: &Path) -> Result<(Scenario, toml_edit::DocumentMut), ScenarioError> {
        Self::parse_text(text, file).map(|(scenario, document)| (scenario, document.into_mut()))
    }

    /// Validate a document edited in memory as [`Scenario::parse`] validates text: the same
    /// checks, and errors that name the same field with the same message. An edited document has
    /// no text to point into, so they are located at the start of `file`.
    pub fn from_document(document: toml_edit::DocumentMut, file: &Path) -> Result<Scenario, ScenarioError> {
        let locator = Locator {
            file,
            text: "",
            document: None,
        };
        checks::check_finite(&locator, document.as_item(), &mut FieldPath::default())?;
        let raw: RawScenario = toml_edit::de::from_document(document).map_err(|e| locator.serde(&e))?;
        validate::validate(raw, default_name(file), &locator)
    }

    fn parse_text(text: &str, file: &Path) -> Result<(Scenario, ImDocument<String>), ScenarioError> {
        let mut locator = Locator {
            file,
            text,
            document: None,
        };
        if text.trim().is_empty() {
            return Err(locator.at(0, String::new(), "the file is empty: a scenario needs at least `duration`, `[channels.*]` and `[[controllers]]` (see scenarios/reference.toml)".into()));
        }
        let document = ImDocument::parse(text.to_owned()).map_err(|e| locator.syntax(&e))?;
        locator.document = Some(&document);
        let root = document.as_table();
        if root.contains_key("base") && root.contains_key("runs") {
            return Err(locator.field(
                &FieldPath::default().key("base"),
                format!(
                    "{0} is a campaign file (it has `base` and `runs`), not a scenario: run it with `quadviz campaign {0}`",
                    file.display()
                ),
            ));
        }
        checks::check_finite(&locator, document.as_item(), &mut FieldPath::default())?;
        let raw: RawScenario = toml_edit::de::from_document(document.clone()).map_err(|e| locator.serde(&e))?;
        let scenario = validate::validate(raw, default_name(file), &locator)?;
        Ok((scenario, document))
    }
}

/// A scenario's name when its file gives none: the file's stem.
fn default_name(file: &Path) -> String {
    file.file_stem()
        .map_or("scenario".into(), |s| s.to_string_lossy().into_owned())
}
