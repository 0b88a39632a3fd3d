//! Column buffers: rows gathered per entity, sent in one `send_columns` call.

use std::sync::Arc;

use arrow_array::Float64Array;
use nalgebra::UnitQuaternion;
use rerun::{
    Color, LineStrips3D, Quaternion, Radius, RecordingStream, Scalars, SerializedComponentBatch, TimeColumn, Timeline,
    Transform3D,
};

use super::{RecordResult, TIMELINE};

pub(super) fn nanos(time: f64) -> i64 {
    (time * 1e9).round() as i64
}

/// The buffered times, ns, as the timeline's column (the buffer moves into it).
fn time_column(times: &mut Vec<i64>) -> TimeColumn {
    TimeColumn::new(None, Timeline::new_duration(TIMELINE), handed_over(times).into())
}

/// The buffer, leaving an empty one as large in its place: the next block fills it without
/// growing it.
fn handed_over<T>(buffer: &mut Vec<T>) -> Vec<T> {
    let capacity = buffer.len();
    std::mem::replace(buffer, Vec::with_capacity(capacity))
}

/// One entity's scalar columns: `width` values per row.
pub(super) struct ScalarColumn {
    entity: String,
    width: usize,
    times: Vec<i64>,
    values: Vec<f64>,
}

impl ScalarColumn {
    pub(super) fn new(entity: String, width: usize) -> Self {
        Self {
            entity,
            width,
            times: Vec::new(),
            values: Vec::new(),
        }
    }

    pub(super) fn push(&mut self, time: i64, values: &[f64]) {
        debug_assert_eq!(values.len(), self.width);
        self.times.push(time);
        self.values.extend_from_slice(values);
    }

    /// Send the buffered rows; returns how many numbers they held.
    pub(super) fn send(&mut self, rec: &RecordingStream) -> RecordResult<u64> {
        if self.times.is_empty() {
            return Ok(0);
        }
        let rows = self.times.len();
        let values = self.values.len() as u64;
        // The buffers become Arrow's as they are (`Scalars::new` would copy each value twice).
        let times = time_column(&mut self.times);
        let array = Arc::new(Float64Array::from(handed_over(&mut self.values)));
        let scalars = SerializedComponentBatch::new(array, Scalars::descriptor_scalars())
            .partitioned(std::iter::repeat_n(self.width, rows))?;
        rec.send_columns(self.entity.as_str(), [times], [scalars])?;
        Ok(values)
    }
}

/// One entity's pose columns.
pub(super) struct PoseColumn {
    entity: String,
    times: Vec<i64>,
    translations: Vec<[f32; 3]>,
    rotations: Vec<Quaternion>,
}

impl PoseColumn {
    pub(super) fn new(entity: String) -> Self {
        Self {
            entity,
            times: Vec::new(),
            translations: Vec::new(),
            rotations: Vec::new(),
        }
    }

    pub(super) fn push(&mut self, time: i64, position: [f64; 3], [roll, pitch, yaw]: [f64; 3]) {
        let q = UnitQuaternion::from_euler_angles(roll, pitch, yaw);
        self.times.push(time);
        self.translations.push(position.map(|v| v as f32));
        self.rotations
            .push(Quaternion::from_xyzw([q.i as f32, q.j as f32, q.k as f32, q.w as f32]));
    }

    /// Send the buffered poses; returns how many numbers they held (3 + 4 per pose).
    pub(super) fn send(&mut self, rec: &RecordingStream) -> RecordResult<u64> {
        if self.times.is_empty() {
            return Ok(0);
        }
        let values = 7 * self.times.len() as u64;
        let times = time_column(&mut self.times);
        let columns = Transform3D::update_fields()
            .with_many_translation(self.translations.drain(..))
            .with_many_quaternion(self.rotations.drain(..))
            .columns_of_unit_batches()?;
        rec.send_columns(self.entity.as_str(), [times], columns)?;
        Ok(values)
    }
}

/// One vehicle's trail: the line through its last positions, one row per update.
pub(super) struct TrailColumn {
    entity: String,
    color: Color,
    times: Vec<i64>,
    strips: Vec<Vec<[f32; 3]>>,
}

impl TrailColumn {
    /// Drawn this thick on screen (UI points), however large the scene.
    const RADIUS: f32 = 2.0;

    pub(super) fn new(entity: String, color: Color) -> Self {
        Self {
            entity,
            color,
            times: Vec::new(),
            strips: Vec::new(),
        }
    }

    pub(super) fn push(&mut self, time: i64, points: impl Iterator<Item = [f32; 3]>) {
        self.times.push(time);
        self.strips.push(points.collect());
    }

    /// Send the buffered trails; returns how many numbers they held (3 per point).
    pub(super) fn send(&mut self, rec: &RecordingStream) -> RecordResult<u64> {
        if self.times.is_empty() {
            return Ok(0);
        }
        let rows = self.times.len();
        let values = 3 * self.strips.iter().map(Vec::len).sum::<usize>() as u64;
        let times = time_column(&mut self.times);
        let columns = LineStrips3D::update_fields()
            .with_strips(self.strips.drain(..))
            .with_colors(std::iter::repeat_n(self.color, rows))
            .with_radii(std::iter::repeat_n(Radius::new_ui_points(Self::RADIUS), rows))
            .columns_of_unit_batches()?;
        rec.send_columns(self.entity.as_str(), [times], columns)?;
        Ok(values)
    }
}
