//! The scenario file as serde reads it, before validation. Every field's unit and default is
//! documented in `scenarios/reference.toml`.

use serde::Deserialize;

use super::{MetricsSettings, RecordSettings, Start};
use crate::channel::PerChannel;
use crate::control::{DisturbanceTerm, Equations, Law};
use crate::disturbance::Disturbance;
use crate::model::Vehicle;
use crate::reference::Reference;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawScenario {
    pub name: Option<String>,
    #[allow(dead_code)] // documentation for the reader of the file
    pub description: Option<String>,
    pub duration: f64,
    #[serde(default = "default_dt")]
    pub dt: f64,
    #[serde(default)]
    pub seed: u64,
    #[serde(default)]
    pub vehicle: Vehicle,
    #[serde(default)]
    pub start: Start,
    #[serde(default)]
    pub record: RecordSettings,
    #[serde(default)]
    pub metrics: MetricsSettings,
    pub channels: RawChannels,
    pub controllers: Vec<RawController>,
}

fn default_dt() -> f64 {
    1e-3
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawChannels {
    roll: RawChannel,
    pitch: RawChannel,
    yaw: RawChannel,
    altitude: RawChannel,
}

impl RawChannels {
    pub fn into_per_channel(self) -> PerChannel<RawChannel> {
        PerChannel::from([self.roll, self.pitch, self.yaw, self.altitude])
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawChannel {
    pub reference: Reference,
    pub initial: Option<Initial>,
    pub constraint: f64,
    pub barrier: Option<f64>,
    pub gains: RawGains,
    #[serde(default)]
    pub disturbance: Disturbance,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct Initial {
    pub value: f64,
    #[serde(default)]
    pub rate: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawGains {
    pub c1: f64,
    pub kappa: f64,
    pub l_delta: f64,
}

/// A controller's own value for some of a channel's gains.
#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub(super) struct GainOverride {
    pub c1: Option<f64>,
    pub kappa: Option<f64>,
    pub l_delta: Option<f64>,
}

#[derive(Deserialize, Default)]
#[serde(default, deny_unknown_fields)]
pub(super) struct GainOverrides {
    roll: Option<GainOverride>,
    pitch: Option<GainOverride>,
    yaw: Option<GainOverride>,
    altitude: Option<GainOverride>,
}

impl GainOverrides {
    pub fn into_per_channel(self) -> PerChannel<Option<GainOverride>> {
        PerChannel::from([self.roll, self.pitch, self.yaw, self.altitude])
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawController {
    pub name: String,
    pub law: Law,
    #[serde(default)]
    pub equations: Equations,
    pub disturbance_term: Option<DisturbanceTerm>,
    pub color: Option<[u8; 3]>,
    #[serde(default)]
    pub gains: GainOverrides,
}
