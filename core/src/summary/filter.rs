//! What a controller's safety filter did over the run.

use serde::Serialize;

use crate::channel::PerChannel;
use crate::control::FilterTotals;

/// A safety filter over the run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FilterSummary {
    /// Control samples filtered.
    pub samples: u64,
    /// Samples at which the filter changed the controller's command.
    pub changed: u64,
    /// Samples at which no input met every barrier condition (the relaxed QP's least violation
    /// was flown instead).
    pub infeasible: u64,
    /// Per channel, the mean |u − u_nom| over the changed samples, input units (N·m, or N for
    /// altitude's U1); 0 if none changed.
    pub mean_change: PerChannel<f64>,
}

impl From<FilterTotals> for FilterSummary {
    fn from(totals: FilterTotals) -> Self {
        let changed = totals.changed.max(1) as f64;
        Self {
            samples: totals.samples,
            changed: totals.changed,
            infeasible: totals.infeasible,
            mean_change: totals.change.map(|sum| sum / changed),
        }
    }
}
