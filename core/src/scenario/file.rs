//! The scenario file as serde reads it, before validation. Every field's unit and default is
//! documented in `scenarios/reference.toml`.

use std::fmt;

use serde::de::{self, Deserializer, MapAccess, Visitor};
use serde::{Deserialize, de::value::MapAccessDeserializer};

use super::{MetricsSettings, RecordSettings, Start};
use crate::channel::PerChannel;
use crate::control::laws::{self, ChannelGains};
use crate::control::{DisturbanceTerm, Equations, Law};
use crate::disturbance::Disturbance;
use crate::motors::Motors;
use crate::plant::{Preset, Vehicle};
use crate::reference::Reference;
use crate::sensors::Sensor;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawScenario {
    pub name: Option<String>,
    #[allow(dead_code)] // documentation for the reader of the file
    pub description: Option<String>,
    pub duration: f64,
    #[serde(default = "default_dt")]
    pub dt: f64,
    pub control_rate: Option<f64>,
    #[serde(default)]
    pub seed: u64,
    #[serde(default)]
    pub vehicle: VehicleOverride,
    #[serde(default)]
    pub motors: MotorsOverride,
    #[serde(default)]
    pub start: Start,
    #[serde(default)]
    pub record: RecordSettings,
    #[serde(default)]
    pub metrics: MetricsSettings,
    pub channels: RawChannels,
    pub position: Option<RawPosition>,
    #[serde(default)]
    pub inner_loops: RawInnerLoops,
    pub controllers: Vec<RawController>,
}

/// `[inner_loops]`: the gains that fly a rates or attitude command.
#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub(super) struct RawInnerLoops {
    pub rate_gain: Option<f64>,
    pub attitude_kp: Option<f64>,
    pub attitude_kd: Option<f64>,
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
    /// Required, but for the channels `[position]` sets.
    pub reference: Option<Reference>,
    pub initial: Option<Initial>,
    pub constraint: Option<f64>,
    pub lower: Option<RawBound>,
    pub upper: Option<RawBound>,
    pub barrier: Option<RawBarrier>,
    pub gains: GainTable,
    #[serde(default)]
    pub disturbance: Disturbance,
    #[serde(default)]
    pub sensor: Sensor,
}

/// `[position]`: a trajectory and its outer loop's parameters.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawPosition {
    pub reference: RawTrajectory,
    #[serde(default)]
    pub gains: RawPositionGains,
    pub max_tilt: Option<f64>,
    pub command_filter: Option<f64>,
    #[serde(rename = "box")]
    pub bounds: Option<RawBox>,
}

/// `[position] reference = { kind = "…", … }`: points are (x, y, z), m.
#[derive(Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub(super) enum RawTrajectory {
    Constant {
        position: Exactly<f64, 3>,
    },
    Waypoints {
        points: Vec<Exactly<f64, 3>>,
        times: Vec<f64>,
        #[serde(default)]
        smoothness: RawSmoothness,
    },
    Circle {
        center: Exactly<f64, 3>,
        radius: f64,
        period: f64,
    },
    Lemniscate {
        center: Exactly<f64, 3>,
        amplitude: f64,
        period: f64,
    },
}

/// How waypoints are joined: `"snap"` (the default) or `"jerk"`.
#[derive(Deserialize, Default, Clone, Copy)]
#[serde(rename_all = "kebab-case")]
pub(super) enum RawSmoothness {
    #[default]
    Snap,
    Jerk,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub(super) struct RawPositionGains {
    pub kp: Option<f64>,
    pub kd: Option<f64>,
}

/// `box = { lower = [x, y, z], upper = [x, y, z] }`, m.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawBox {
    pub lower: Exactly<f64, 3>,
    pub upper: Exactly<f64, 3>,
}

/// A bound on an output: a number (constant), or a signal in the forms of a reference.
pub(super) struct RawBound(pub Reference);

impl<'de> Deserialize<'de> for RawBound {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct BoundVisitor;
        impl<'de> Visitor<'de> for BoundVisitor {
            type Value = RawBound;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a number, or a table such as { kind = \"funnel\", from = 0.5, to = 0.2, rate = 1.0 }")
            }
            fn visit_f64<E: de::Error>(self, value: f64) -> Result<RawBound, E> {
                Ok(RawBound(Reference::Constant { value }))
            }
            fn visit_i64<E: de::Error>(self, value: i64) -> Result<RawBound, E> {
                self.visit_f64(value as f64)
            }
            fn visit_map<M: MapAccess<'de>>(self, map: M) -> Result<RawBound, M::Error> {
                Reference::deserialize(MapAccessDeserializer::new(map)).map(RawBound)
            }
        }
        deserializer.deserialize_any(BoundVisitor)
    }
}

/// A channel's barrier: a number (a fixed symmetric h_b), or "corridor".
pub(super) enum RawBarrier {
    Fixed(f64),
    Corridor,
}

impl<'de> Deserialize<'de> for RawBarrier {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct BarrierVisitor;
        impl Visitor<'_> for BarrierVisitor {
            type Value = RawBarrier;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a number (h_b) or \"corridor\"")
            }
            fn visit_f64<E: de::Error>(self, value: f64) -> Result<RawBarrier, E> {
                Ok(RawBarrier::Fixed(value))
            }
            fn visit_i64<E: de::Error>(self, value: i64) -> Result<RawBarrier, E> {
                self.visit_f64(value as f64)
            }
            fn visit_str<E: de::Error>(self, value: &str) -> Result<RawBarrier, E> {
                match value {
                    "corridor" => Ok(RawBarrier::Corridor),
                    _ => Err(E::unknown_variant(value, &["corridor"])),
                }
            }
        }
        deserializer.deserialize_any(BarrierVisitor)
    }
}

/// A TOML array of exactly `N` items. serde's `[T; N]` stops reading after `N` items, and
/// toml_edit does not check for more, so `color = [1, 2, 3, 4]` or `[1, 2, 3, "x"]` would pass as
/// `[1, 2, 3]`: this reads every item and checks the count.
pub struct Exactly<T, const N: usize>(pub [T; N]);

impl<'de, T: Deserialize<'de>, const N: usize> Deserialize<'de> for Exactly<T, N> {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let items = Vec::<T>::deserialize(deserializer)?;
        let len = items.len();
        let items: [T; N] = items.try_into().map_err(|_| {
            de::Error::custom(format!(
                "an array of {len} item{} where exactly {N} are needed",
                if len == 1 { "" } else { "s" }
            ))
        })?;
        Ok(Exactly(items))
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct Initial {
    pub value: f64,
    #[serde(default)]
    pub rate: f64,
}

/// A gains table: a channel's, where the gains no law gives a default are required and the rest
/// default, or a controller's override of some of them. It takes the gains of every law in the
/// registry (`control/laws/`) by name, each a number.
#[derive(Default)]
pub(super) struct GainTable {
    given: Vec<(&'static str, f64)>,
}

impl GainTable {
    /// The fields given, by name.
    pub fn given(&self) -> impl Iterator<Item = &'static str> + '_ {
        self.given.iter().map(|(name, _)| *name)
    }

    /// `base` with the values this table gives: a channel's table over the laws' defaults, a
    /// controller's override over its channel's gains.
    pub fn over(&self, mut base: ChannelGains) -> ChannelGains {
        for (name, value) in &self.given {
            let gain = laws::gain_named(name).expect("a table holds only the registry's gains");
            *(gain.slot)(&mut base) = *value;
        }
        base
    }
}

impl<'de> Deserialize<'de> for GainTable {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Table;
        impl<'de> Visitor<'de> for Table {
            type Value = GainTable;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a table of gains")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<GainTable, A::Error> {
                let mut given = Vec::new();
                while let Some(key) = map.next_key::<String>()? {
                    let Some(gain) = laws::gain_named(&key) else {
                        return Err(de::Error::unknown_field(&key, laws::gain_names()));
                    };
                    given.push((gain.name, map.next_value::<f64>()?));
                }
                Ok(GainTable { given })
            }
        }
        d.deserialize_map(Table)
    }
}

#[derive(Deserialize, Default)]
#[serde(default, deny_unknown_fields)]
pub(super) struct GainOverrides {
    roll: Option<GainTable>,
    pitch: Option<GainTable>,
    yaw: Option<GainTable>,
    altitude: Option<GainTable>,
}

impl GainOverrides {
    pub fn into_per_channel(self) -> PerChannel<Option<GainTable>> {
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
    pub color: Option<Exactly<u8, 3>>,
    #[serde(default)]
    pub gains: GainOverrides,
    #[serde(default)]
    pub model: VehicleOverride,
    #[serde(default)]
    pub ideal: bool,
    pub safety_filter: Option<RawSafetyFilter>,
}

/// `safety_filter = { kind = "cbf", alpha1 = …, alpha2 = … }` on a controller.
#[derive(Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub(super) enum RawSafetyFilter {
    Cbf { alpha1: Option<f64>, alpha2: Option<f64> },
}

/// A vehicle as a file gives it: a preset, if any, and the fields that differ from it. The
/// scenario's `[vehicle]` (over the OS4 without a preset) and a controller's `model` (over the
/// plant without one).
#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub(super) struct VehicleOverride {
    pub preset: Option<Preset>,
    mass: Option<f64>,
    gravity: Option<f64>,
    arm_length: Option<f64>,
    ix: Option<f64>,
    iy: Option<f64>,
    iz: Option<f64>,
    rotor_inertia: Option<f64>,
    thrust_coefficient: Option<f64>,
    drag_coefficient: Option<f64>,
}

impl VehicleOverride {
    /// This override's fields over its preset, or over `base` without one.
    pub fn over(&self, base: Vehicle) -> Vehicle {
        let base = self.preset.map_or(base, Preset::vehicle);
        Vehicle {
            mass: self.mass.unwrap_or(base.mass),
            gravity: self.gravity.unwrap_or(base.gravity),
            arm_length: self.arm_length.unwrap_or(base.arm_length),
            ix: self.ix.unwrap_or(base.ix),
            iy: self.iy.unwrap_or(base.iy),
            iz: self.iz.unwrap_or(base.iz),
            rotor_inertia: self.rotor_inertia.unwrap_or(base.rotor_inertia),
            thrust_coefficient: self.thrust_coefficient.unwrap_or(base.thrust_coefficient),
            drag_coefficient: self.drag_coefficient.unwrap_or(base.drag_coefficient),
        }
    }
}

/// `[motors]`: the fields that differ from the vehicle preset's rotors.
#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub(super) struct MotorsOverride {
    time_constant: Option<f64>,
    min_speed: Option<f64>,
    max_speed: Option<f64>,
    noise: Option<f64>,
}

impl MotorsOverride {
    /// Whether the file gives the upper limit itself.
    pub fn gives_max_speed(&self) -> bool {
        self.max_speed.is_some()
    }

    /// This override's fields over `base`, the preset's rotors.
    pub fn over(&self, base: Motors) -> Motors {
        Motors {
            time_constant: self.time_constant.unwrap_or(base.time_constant),
            min_speed: self.min_speed.unwrap_or(base.min_speed),
            max_speed: self.max_speed.or(base.max_speed),
            noise: self.noise.unwrap_or(base.noise),
        }
    }
}
