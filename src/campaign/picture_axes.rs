//! Axes for a scatter in a 2D view, which draws none: the frame, ticks at round values of the
//! field (right) and of the margin (up), each axis' name, and the line of zero margin (below it,
//! a run left a constraint). The scatter spans [0, 1] on both axes, y down.

use rerun::{Color, LineStrips2D, Points2D, Radius, RecordingStream};

/// About this many ticks per axis.
const TICKS: f64 = 5.0;

/// The part of the 2D scene a scatter's view shows: the unit square with room for the labels.
pub(super) const SHOWN: ([f64; 2], [f64; 2]) = ([-0.3, 1.08], [-0.12, 1.2]);

/// Log the axes of the scatter at `entity`, whose x spans `field` (named `name`) and y `margin`.
pub(super) fn log(
    rec: &RecordingStream,
    entity: &str,
    name: &str,
    field: (f64, f64),
    margin: (f64, f64),
) -> Result<(), rerun::RecordingStreamError> {
    let grey = Color::from_rgb(110, 110, 110);
    let (x_ticks, y_ticks) = (ticks(field), ticks(margin));
    let mut lines = vec![vec![[0.0, 1.0], [1.0, 1.0]], vec![[0.0, 0.0], [0.0, 1.0]]];
    lines.extend(x_ticks.iter().map(|&(t, _)| vec![[t, 1.0], [t, 1.02]]));
    lines.extend(y_ticks.iter().map(|&(t, _)| vec![[0.0, 1.0 - t], [-0.02, 1.0 - t]]));
    let mut colors = vec![grey; lines.len()];
    let (lo, hi) = margin;
    if lo < 0.0 && hi > 0.0 {
        let y = (hi / (hi - lo)) as f32;
        lines.push(vec![[0.0, y], [1.0, y]]);
        colors.push(Color::from_rgb(200, 30, 30));
    }
    rec.log_static(
        format!("{entity}/axes"),
        &LineStrips2D::new(lines)
            .with_colors(colors)
            .with_radii([Radius::new_ui_points(0.75)]),
    )?;
    let mut positions = Vec::new();
    let mut labels = Vec::new();
    // The viewer draws a label under its point: each is lifted by about its height.
    for (t, label) in x_ticks {
        positions.push([t, 1.03]);
        labels.push(label);
    }
    for (t, label) in y_ticks {
        positions.push([-0.12, 0.975 - t]);
        labels.push(label);
    }
    positions.extend([[0.5, 1.1], [-0.12, -0.09]]);
    labels.extend([name.to_owned(), "least margin (rad or m)".to_owned()]);
    rec.log_static(
        format!("{entity}/ticks"),
        &Points2D::new(positions)
            .with_labels(labels)
            .with_show_labels(true)
            .with_colors([grey])
            .with_radii([Radius::new_ui_points(0.5)]),
    )
}

/// The ticks of an axis spanning `(a, b)`: where each lies over [0, 1], and its label. Round
/// values (1, 2 or 5 times a power of ten apart); the one value in the middle if the range is a
/// point, none if it is empty.
fn ticks((a, b): (f64, f64)) -> Vec<(f32, String)> {
    if !a.is_finite() || !b.is_finite() {
        // No run gave a value.
        return Vec::new();
    }
    if b <= a {
        return vec![(0.5, format!("{a}"))];
    }
    let rough = (b - a) / TICKS;
    let power = 10f64.powf(rough.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|k| k * power)
        .find(|s| *s >= rough)
        .unwrap_or(10.0 * power);
    let decimals = (-step.log10()).ceil().max(0.0) as usize;
    let first = (a / step).ceil() as i64;
    let last = (b / step).floor() as i64;
    (first..=last)
        .map(|k| {
            let v = k as f64 * step;
            (((v - a) / (b - a)) as f32, format!("{v:.decimals$}"))
        })
        .collect()
}
