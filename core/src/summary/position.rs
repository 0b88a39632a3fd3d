//! A vehicle's position against the trajectory, under `[position]`.

use serde::Serialize;

use super::ControllerSummary;
use crate::scenario::PositionBox;
use crate::sim::Frame;

/// A vehicle's position p = (x, y, z) against the trajectory p_d over the run, m.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PositionSummary {
    /// √(mean |p − p_d|²), m.
    pub rms_error: f64,
    /// max |p − p_d|, m.
    pub max_error: f64,
    /// √(mean (p_k − p_d,k)²) for x, y and z, m.
    pub rms_error_axes: [f64; 3],
    /// The scenario's `[position] box`: whether p stayed inside it throughout (none without one).
    pub box_held: Option<bool>,
    /// The least distance from p to a face of the box over the run, m: negative where p left it.
    pub box_margin: Option<f64>,
    /// Time spent outside the box, s.
    pub time_outside_box: Option<f64>,
}

/// What a [`PositionSummary`]'s root-mean-squares are derived from.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(super) struct PositionAccumulator {
    samples: u64,
    sum_sq: [f64; 3],
}

impl PositionSummary {
    /// Nothing observed yet; with the box's figures if the scenario has a box.
    pub(super) fn new(boxed: bool) -> Self {
        Self {
            rms_error: 0.0,
            max_error: 0.0,
            rms_error_axes: [0.0; 3],
            box_held: boxed.then_some(true),
            box_margin: boxed.then_some(f64::INFINITY),
            time_outside_box: boxed.then_some(0.0),
        }
    }
}

impl PositionAccumulator {
    /// Take vehicle `i` of `frame` into `summary`'s position figures; `dt`, s, is the step.
    pub(super) fn observe(
        &mut self,
        summary: &mut ControllerSummary,
        frame: &Frame,
        i: usize,
        bounds: Option<&PositionBox>,
        dt: f64,
    ) {
        let (Some(position), Some(trajectory)) = (&mut summary.position, &frame.trajectory) else {
            return;
        };
        let p = frame.controllers[i].state.position();
        let error: [f64; 3] = std::array::from_fn(|k| p[k] - trajectory[k].value);
        for (sum, e) in self.sum_sq.iter_mut().zip(error) {
            *sum += e * e;
        }
        self.samples += 1;
        position.max_error = position.max_error.max(error.iter().map(|e| e * e).sum::<f64>().sqrt());
        if let (Some(bounds), Some(held), Some(margin), Some(outside)) = (
            bounds,
            &mut position.box_held,
            &mut position.box_margin,
            &mut position.time_outside_box,
        ) {
            let now = bounds.margin(p);
            *margin = margin.min(now);
            if now < 0.0 {
                *held = false;
                *outside += dt;
            }
        }
    }

    /// The root-mean-squares, into `position`.
    pub(super) fn finish(&self, position: &mut PositionSummary) {
        if self.samples > 0 {
            let n = self.samples as f64;
            position.rms_error_axes = self.sum_sq.map(|s| (s / n).sqrt());
            position.rms_error = (self.sum_sq.iter().sum::<f64>() / n).sqrt();
        }
    }
}
