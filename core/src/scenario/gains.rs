//! A controller's gains: the channel's (each law parameter at its default where the channel's
//! table gives none), with the controller's overrides, checked against the conditions of that law. Each failure names its field
//! and says what would be valid.

use super::checks::{Checked, Checks, number, round6};
use super::file::GainTable;
use super::{ChannelSpec, FieldPath};
use crate::channel::Channel;
use crate::control::{Gains, Law, PidGains};

/// The parameters each law reads (beside `pid`'s, the sliding laws all read c1, κ and L_δ).
fn fields_of(law: Law) -> &'static [&'static str] {
    match law {
        Law::Smc | Law::SmcBlf => &["c1", "kappa", "l_delta"],
        Law::SmcBlfRate => &["c1", "kappa", "l_delta", "beta"],
        Law::SmcSat => &["c1", "kappa", "l_delta", "phi"],
        Law::SuperTwisting => &["c1", "kappa", "l_delta", "k1", "k2", "l_rate"],
        Law::Pid => &["kp", "ki", "kd", "i_limit"],
    }
}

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

/// A channel's gains table: c1, kappa and l_delta required (at `path`), the other laws'
/// parameters at their defaults where it gives none.
pub(super) fn channel_gains(checks: &Checks, raw: &GainTable, path: &FieldPath) -> Checked<(Gains, PidGains)> {
    let required = |value: Option<f64>, field: &str| {
        value.map_or_else(
            || {
                checks.fail(
                    path.clone(),
                    format!("missing field `{field}`: a channel's gains need c1, kappa and l_delta"),
                )
            },
            Ok,
        )
    };
    let d = Gains::paper(
        required(raw.c1, "c1")?,
        required(raw.kappa, "kappa")?,
        required(raw.l_delta, "l_delta")?,
    );
    Ok((sliding_over(raw, d), pid_over(raw, PidGains::default())))
}

/// `base` with the values `table` gives: a channel's table over the laws' defaults, a
/// controller's override over its channel's gains.
fn sliding_over(table: &GainTable, base: Gains) -> Gains {
    Gains {
        c1: table.c1.unwrap_or(base.c1),
        kappa: table.kappa.unwrap_or(base.kappa),
        l_delta: table.l_delta.unwrap_or(base.l_delta),
        phi: table.phi.unwrap_or(base.phi),
        k1: table.k1.unwrap_or(base.k1),
        k2: table.k2.unwrap_or(base.k2),
        l_rate: table.l_rate.unwrap_or(base.l_rate),
        beta: table.beta.unwrap_or(base.beta),
    }
}

/// The PID's `base` with the values `table` gives, as [`sliding_over`].
fn pid_over(table: &GainTable, base: PidGains) -> PidGains {
    PidGains {
        kp: table.kp.unwrap_or(base.kp),
        ki: table.ki.unwrap_or(base.ki),
        kd: table.kd.unwrap_or(base.kd),
        i_limit: table.i_limit.unwrap_or(base.i_limit),
    }
}

/// An override gives only the parameters of its controller's law.
pub(super) fn check_fields(checks: &Checks, law: Law, over: &GainTable, path: &FieldPath) -> Checked<()> {
    let own = fields_of(law);
    match over.given().find(|field| !own.contains(field)) {
        None => Ok(()),
        Some(field) => {
            let owners: Vec<&str> = Law::ALL
                .into_iter()
                .filter(|l| fields_of(*l).contains(&field))
                .map(Law::name)
                .collect();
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

/// A sliding law's gains on one channel: the channel's unless overridden.
pub(super) fn sliding_gains(spec: &ChannelSpec, over: Option<&GainTable>) -> Gains {
    over.map_or(spec.gains, |table| sliding_over(table, spec.gains))
}

/// The PID's gains on one channel: the channel's unless overridden.
pub(super) fn pid_gains(spec: &ChannelSpec, over: Option<&GainTable>) -> PidGains {
    over.map_or(spec.pid, |table| pid_over(table, spec.pid))
}

/// A sliding law's conditions: c1 > 0, L_δ ≥ 0, κ > 0, and κ > L_δ for smc and smc-sat; φ > 0 for
/// smc-sat; β > 0 for smc-blf-rate; for super-twisting, Levant's (1998) sufficient condition for
/// |δ̇| ≤ L.
pub(super) fn check_sliding(checks: &Checks, gains: &Gains, law: Law, path: &GainsAt) -> Checked<()> {
    let at = |field: &str| path.at(field);
    checks.ensure(gains.c1 > 0.0, at("c1"), || {
        format!(
            "c1 must be > 0 1/s (it sets the sliding surface's decay), got {}",
            number(gains.c1)
        )
    })?;
    checks.ensure(gains.l_delta >= 0.0, at("l_delta"), || {
        format!(
            "l_delta is a bound on |δ| and must be ≥ 0, got {}",
            number(gains.l_delta)
        )
    })?;
    checks.positive(at("kappa"), gains.kappa, "kappa")?;
    let why = match law {
        Law::Smc => Some("eq. 28: κ > L_δ"),
        Law::SmcSat => Some("κ > L_δ brings σ into the layer and keeps it within φ L_δ/κ"),
        _ => None,
    };
    if let Some(why) = why {
        checks.ensure_jointly(
            gains.kappa > gains.l_delta,
            path.at_any(checks, &["kappa", "l_delta"]),
            || {
                format!(
                    "for law = \"{}\", kappa = {} must exceed l_delta = {} ({why}), e.g. kappa = {}",
                    law.name(),
                    number(gains.kappa),
                    number(gains.l_delta),
                    number(gains.l_delta + 1.0)
                )
            },
        )?;
    }
    match law {
        Law::SmcSat => checks.ensure(gains.phi > 0.0, at("phi"), || {
            format!(
                "phi is the boundary layer's width on σ and must be > 0 (rad/s or m/s), got {}",
                number(gains.phi)
            )
        }),
        Law::SmcBlfRate => checks.ensure(gains.beta > 0.0, at("beta"), || {
            format!(
                "beta is the floor under k̄² of smc-blf-rate's surface and must be > 0 1/s² (k̄̇ divides by k̄ ≥ √β), e.g. beta = {}, got {}",
                Gains::DEFAULT_BETA,
                number(gains.beta)
            )
        }),
        Law::SuperTwisting => check_twisting(checks, gains, path),
        _ => Ok(()),
    }
}

/// Super-twisting, for |δ̇| ≤ L (Levant 1998, Automatica 34(3), the differentiator's condition):
/// k2 > L and k1² ≥ 4 L (k2 + L)/(k2 − L).
fn check_twisting(checks: &Checks, gains: &Gains, path: &GainsAt) -> Checked<()> {
    let at = |field: &str| path.at(field);
    let Gains { k1, k2, l_rate, .. } = *gains;
    checks.ensure(l_rate >= 0.0, at("l_rate"), || {
        format!(
            "l_rate is a bound on |δ̇| and must be ≥ 0 (rad/s³ or m/s³), got {}",
            number(l_rate)
        )
    })?;
    checks.positive(at("k1"), k1, "k1")?;
    checks.ensure_jointly(k2 > l_rate, path.at_any(checks, &["k2", "l_rate"]), || {
        format!(
            "for law = \"super-twisting\", k2 = {} must exceed l_rate = {} (Levant 1998: k2 > L for |δ̇| ≤ L), e.g. k2 = {}",
            number(k2),
            number(l_rate),
            number(4.0 * l_rate.max(0.25))
        )
    })?;
    let least = gains.least_k1();
    checks.ensure_jointly(k1 >= least, path.at_any(checks, &["k1", "k2", "l_rate"]), || {
        format!(
            "for law = \"super-twisting\", k1 = {} is below √(4 L (k2 + L)/(k2 − L)) = {} for k2 = {}, L = l_rate = {} (Levant 1998: k1² ≥ 4 L (k2 + L)/(k2 − L)): use k1 ≥ {}, or a larger k2",
            number(k1),
            number(round6(least)),
            number(k2),
            number(l_rate),
            number((least * 1000.0).ceil() / 1000.0)
        )
    })
}

/// The PID's conditions: kp, kd > 0, ki ≥ 0, i_limit ≥ 0, and kd kp > ki, so that the error's
/// s³ + kd s² + kp s + ki is Hurwitz (Routh).
pub(super) fn check_pid(checks: &Checks, gains: &PidGains, path: &GainsAt) -> Checked<()> {
    let at = |field: &str| path.at(field);
    let PidGains { kp, ki, kd, i_limit } = *gains;
    checks.positive(at("kp"), kp, "kp (1/s²)")?;
    checks.positive(at("kd"), kd, "kd (1/s)")?;
    checks.ensure(ki >= 0.0, at("ki"), || {
        format!("ki must be ≥ 0 1/s³, got {}", number(ki))
    })?;
    checks.ensure(i_limit >= 0.0, at("i_limit"), || {
        format!(
            "i_limit bounds |∫η1 dt| and must be ≥ 0 (rad·s or m·s), got {}",
            number(i_limit)
        )
    })?;
    checks.ensure_jointly(kd * kp > ki, path.at_any(checks, &["ki", "kp", "kd"]), || {
        format!(
            "ki = {} must be below kd × kp = {} × {} = {} for the error's s³ + kd s² + kp s + ki to be stable (Routh–Hurwitz): lower ki, or raise kp or kd",
            number(ki),
            number(kd),
            number(kp),
            number(round6(kd * kp))
        )
    })
}

/// Warnings for a disturbance beyond the bound a sliding law assumes.
pub(super) fn sliding_warnings(
    name: &str,
    law: Law,
    spec: &ChannelSpec,
    gains: &Gains,
    channel: Channel,
) -> Vec<String> {
    let mut warnings = Vec::new();
    let bound = spec.disturbance.bound();
    if law != Law::SuperTwisting && bound > gains.l_delta {
        warnings.push(format!(
            "{name}: {} disturbance reaches {bound} but l_delta = {}: the finite-time guarantees assume |δ| ≤ L_δ",
            channel.name(),
            gains.l_delta
        ));
    }
    let rate = spec.disturbance.rate_bound();
    if law == Law::SuperTwisting && rate > gains.l_rate {
        warnings.push(format!(
            "{name}: {} disturbance's rate reaches {rate} but l_rate = {}: super-twisting's exact convergence assumes |δ̇| ≤ L",
            channel.name(),
            gains.l_rate
        ));
    }
    warnings
}
