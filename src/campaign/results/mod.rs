//! The results file's rows: one per run × controller × channel, as Arrow batches for Parquet
//! (`writer` writes them, `reader` reads them back). Its columns are defined once, in
//! [`COLUMNS`]: the schema, the writer and the reader all go by that table.

mod columns;

pub use columns::schema;
pub(in crate::campaign) use columns::{COLUMNS, VARIED_AT, batch, blank, layout};

use super::runs::RunResult;
use super::spec::Campaign;
use crate::channel::Channel;
use crate::control::Law;
use crate::scenario::ControllerSpec;

/// One run × controller × channel.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    pub run: u64,
    pub seed: u64,
    /// One per varied column, in the campaign's order.
    pub values: Vec<f64>,
    pub controller: String,
    pub law: Law,
    pub channel: Channel,
    /// Why the run's scenario was rejected; then every metric is none.
    pub rejected: Option<String>,
    pub metrics: Option<Metrics>,
}

/// A channel's summary figures in a row (units as in the run summary). A figure with no finite
/// value (one that overflowed) is NaN, or none where it is optional: null in the file, as in the
/// run's JSON summary.
#[derive(Debug, Clone, PartialEq)]
pub struct Metrics {
    pub max_abs_output: f64,
    pub constraint_held: bool,
    pub margin: f64,
    pub time_outside_constraint: f64,
    pub max_abs_error: f64,
    pub reaching_time: Option<f64>,
    pub reaching_bound: Option<f64>,
    pub settling_time: Option<f64>,
    pub rms_error: f64,
    pub chattering: f64,
    pub steady_chattering: f64,
    pub fault: Option<String>,
    pub fault_time: Option<f64>,
    /// With a safety filter: the share of its control samples at which it changed the command,
    /// and at which no input met every barrier condition (0–1); none without one.
    pub filter_changed: Option<f64>,
    pub filter_infeasible: Option<f64>,
    /// With a safety filter: this channel's mean |u − u_nom| over the changed samples, N·m (N for
    /// altitude); none without one.
    pub filter_mean_change: Option<f64>,
    /// Under `[position]`: the vehicle's RMS and max |p − p_d| over the run, m (the same on each
    /// of its channels' rows); none without one.
    pub position_rms_error: Option<f64>,
    pub position_max_error: Option<f64>,
    /// With a `[position] box`: the least distance from p to a face, m, negative where p left it;
    /// none without one.
    pub box_margin: Option<f64>,
}

/// The rows of one run, in controller then channel order.
pub fn rows(campaign: &Campaign, result: &RunResult) -> Vec<Row> {
    let spec = &result.spec;
    let mut rows = Vec::with_capacity(campaign.base.controllers.len() * 4);
    for (i, controller) in campaign.base.controllers.iter().enumerate() {
        for channel in Channel::ALL {
            let metrics = result.outcome.as_ref().ok().map(|summary| {
                let c = &summary.controllers[i];
                let m = &c.channels[channel];
                Metrics {
                    max_abs_output: finite_or_nan(m.max_abs_output),
                    constraint_held: m.constraint_held,
                    margin: finite_or_nan(m.margin),
                    time_outside_constraint: finite_or_nan(m.time_outside_constraint),
                    max_abs_error: finite_or_nan(m.max_abs_error),
                    reaching_time: finite(m.reaching_time),
                    reaching_bound: finite(m.reaching_bound),
                    settling_time: finite(m.settling_time),
                    rms_error: finite_or_nan(m.rms_error),
                    chattering: finite_or_nan(m.chattering),
                    steady_chattering: finite_or_nan(m.steady_chattering),
                    fault: c.fault.as_ref().map(|f| f.cause.clone()),
                    fault_time: c.fault.as_ref().map(|f| f.time),
                    filter_changed: c.safety_filter.as_ref().map(|f| share(f.changed, f.samples)),
                    filter_infeasible: c.safety_filter.as_ref().map(|f| share(f.infeasible, f.samples)),
                    filter_mean_change: finite(c.safety_filter.as_ref().map(|f| f.mean_change[channel])),
                    position_rms_error: finite(c.position.as_ref().map(|p| p.rms_error)),
                    position_max_error: finite(c.position.as_ref().map(|p| p.max_error)),
                    box_margin: finite(c.position.as_ref().and_then(|p| p.box_margin)),
                }
            });
            rows.push(Row {
                run: spec.index,
                seed: spec.seed,
                values: spec.values.clone(),
                controller: controller.name.clone(),
                law: law_of(controller),
                channel,
                rejected: result.outcome.as_ref().err().cloned(),
                metrics,
            });
        }
    }
    rows
}

impl Metrics {
    /// What a row holds before the file sets its figures: a figure the file leaves null is then
    /// NaN, or none.
    fn unread() -> Self {
        Self {
            max_abs_output: f64::NAN,
            constraint_held: false,
            margin: f64::NAN,
            time_outside_constraint: f64::NAN,
            max_abs_error: f64::NAN,
            reaching_time: None,
            reaching_bound: None,
            settling_time: None,
            rms_error: f64::NAN,
            chattering: f64::NAN,
            steady_chattering: f64::NAN,
            fault: None,
            fault_time: None,
            filter_changed: None,
            filter_infeasible: None,
            filter_mean_change: None,
            position_rms_error: None,
            position_max_error: None,
            box_margin: None,
        }
    }
}

/// `v`, or NaN if it is not finite: the file holds both as null, as the run's JSON does.
fn finite_or_nan(v: f64) -> f64 {
    if v.is_finite() { v } else { f64::NAN }
}

/// `v` if it is finite.
fn finite(v: Option<f64>) -> Option<f64> {
    v.filter(|v| v.is_finite())
}

/// `count` of `samples` as a share, 0–1.
fn share(count: u64, samples: u64) -> f64 {
    count as f64 / samples.max(1) as f64
}

/// The law of a controller of a campaign's base scenario: a scenario file's ([`super::execute`]
/// refuses a base with a controller of a library user's own).
fn law_of(controller: &ControllerSpec) -> Law {
    controller
        .design
        .law()
        .expect("execute refuses bases with custom controllers")
}
