//! A controller's gains: the channel's (each law's gain at its default where the channel's table
//! gives none), with the controller's overrides, checked against the conditions its law's file
//! declares (`control/laws/`). Each failure names its field and says what would be valid.

use super::checks::{Checked, Checks};
use super::file::GainTable;
use super::{ChannelSpec, FieldPath};
use crate::channel::Channel;
use crate::control::laws::{Assumes, ChannelGains, GainSpec, gain_named, gain_names};
use crate::control::{Gains, Law, PidGains};

/// Where a controller's gains on one channel are reported, field by field.
pub(super) struct GainsAt<'a> {
    controller: FieldPath,
    channel: FieldPath,
    over: Option<&'a GainTable>,
}

impl GainsAt<'_> {
    /// The controller's override if it gives `field`, or the channel's table, which gave the
    /// value (or left it at its default).
    pub fn at(&self, field: &str) -> FieldPath {
        match self.over {
            Some(over) if over.given().any(|given| given == field) => self.controller.clone().key(field),
            _ => self.channel.clone().key(field),
        }
    }

    /// Where a condition on several fields is reported: at the first of `fields` that the file
    /// gives, in the controller's override or the channel's table, rather than at a default
    /// the author never wrote; at the first if the file gives none.
    pub fn at_any(&self, checks: &Checks, fields: &[&str]) -> FieldPath {
        fields
            .iter()
            .map(|field| self.at(field))
            .find(|path| checks.locator.gives(path))
            .unwrap_or_else(|| self.at(fields[0]))
    }
}

/// Where controller `controller`'s gains on `channel` are reported: see [`GainsAt::at`].
pub(super) fn gains_path<'a>(controller: &FieldPath, channel: Channel, over: Option<&'a GainTable>) -> GainsAt<'a> {
    GainsAt {
        controller: controller.clone().key("gains").key(channel.name()),
        channel: FieldPath::default().key("channels").key(channel.name()).key("gains"),
        over,
    }
}

/// A channel's gains table: the gains no law gives a default required (at `path`), every law's
/// other gains at their defaults where it gives none.
pub(super) fn channel_gains(checks: &Checks, raw: &GainTable, path: &FieldPath) -> Checked<(Gains, PidGains)> {
    let gains: Vec<&GainSpec> = gain_names().iter().filter_map(|name| gain_named(name)).collect();
    let required: Vec<&str> = gains.iter().filter(|g| g.default.is_none()).map(|g| g.name).collect();
    let mut base = ChannelGains {
        sliding: Gains::paper(f64::NAN, f64::NAN, f64::NAN),
        pid: PidGains::default(),
    };
    for name in &required {
        if !raw.given().any(|given| given == *name) {
            let (last, first) = required.split_last().expect("some gain is required");
            return checks.fail(
                path.clone(),
                format!(
                    "missing field `{name}`: a channel's gains need {} and {last}",
                    first.join(", ")
                ),
            );
        }
    }
    for gain in gains {
        if let Some(default) = gain.default {
            *(gain.slot)(&mut base) = default;
        }
    }
    let gains = raw.over(base);
    Ok((gains.sliding, gains.pid))
}

/// An override gives only the gains of its controller's law.
pub(super) fn check_fields(checks: &Checks, law: Law, over: &GainTable, path: &FieldPath) -> Checked<()> {
    match over.given().find(|field| !law.gain_names().any(|own| own == *field)) {
        None => Ok(()),
        Some(field) => {
            let owners: Vec<&str> = Law::ALL
                .iter()
                .filter(|l| l.gain_names().any(|own| own == field))
                .map(|l| l.name())
                .collect();
            let own: Vec<&str> = law.gain_names().collect();
            checks.fail(
                path.clone().key(field),
                format!(
                    "{field} is a gain of law = \"{}\", not of law = \"{}\", whose gains are {}",
                    owners.join("\" or \""),
                    law.name(),
                    own.join(", ")
                ),
            )
        }
    }
}

/// Every law's gains on one channel: the channel's, with `over`'s values where it gives them.
pub(super) fn gains_over(spec: &ChannelSpec, over: Option<&GainTable>) -> ChannelGains {
    let base = ChannelGains {
        sliding: spec.gains,
        pid: spec.pid,
    };
    over.map_or(base, |table| table.over(base))
}

/// `law`'s conditions on its gains on one channel, in its file's order: the first that fails is
/// reported at the first of its gains the file gives.
pub(super) fn check_law(checks: &Checks, gains: &ChannelGains, law: Law, path: &GainsAt) -> Checked<()> {
    for condition in law.spec().conditions {
        if (condition.holds)(gains) {
            continue;
        }
        let message = (condition.why)(gains);
        return match condition.fields {
            [field] => checks.fail(path.at(field), message),
            fields => checks.fail_jointly(path.at_any(checks, fields), message),
        };
    }
    Ok(())
}

/// A warning where `channel`'s disturbance exceeds the bound `law`'s guarantee assumes.
pub(super) fn bound_warning(
    name: &str,
    law: Law,
    spec: &ChannelSpec,
    gains: &Gains,
    channel: Channel,
) -> Option<String> {
    match law.spec().assumes {
        Assumes::Bound => {
            let bound = spec.disturbance.bound();
            (bound > gains.l_delta).then(|| {
                format!(
                    "{name}: {} disturbance reaches {bound} but l_delta = {}: the finite-time guarantees assume |δ| ≤ L_δ",
                    channel.name(),
                    gains.l_delta
                )
            })
        }
        Assumes::RateBound => {
            let rate = spec.disturbance.rate_bound();
            (rate > gains.l_rate).then(|| {
                format!(
                    "{name}: {} disturbance's rate reaches {rate} but l_rate = {}: {}'s exact convergence assumes |δ̇| ≤ L",
                    channel.name(),
                    gains.l_rate,
                    law.name()
                )
            })
        }
        Assumes::Nothing => None,
    }
}
