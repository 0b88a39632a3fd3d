//! What a recording logs once, statically: axes, lanes, airframes, the constraint plane and the
//! styling (names, colours, widths) of every series.

use rerun::{Color, LineStrips3D, RecordingStream, SeriesLines, Transform3D, ViewCoordinates};

use super::layout::{self, Quantity};
use super::{RecordResult, airframe};
use crate::channel::Channel;
use crate::scenario::Scenario;

/// A colour darkened by `k` in (0, 1].
fn shade(c: Color, k: f32) -> Color {
    let [r, g, b, _] = c.to_array();
    Color::from_rgb((r as f32 * k) as u8, (g as f32 * k) as u8, (b as f32 * k) as u8)
}

/// Each controller's colour, in scenario order.
pub(super) fn colors(scenario: &Scenario) -> Vec<Color> {
    scenario
        .controllers
        .iter()
        .map(|c| Color::from_rgb(c.color[0], c.color[1], c.color[2]))
        .collect()
}

/// Log every static part of the recording.
pub(super) fn log_static(rec: &RecordingStream, scenario: &Scenario) -> RecordResult<()> {
    rec.log_static(layout::WORLD, &ViewCoordinates::FRD())?;
    log_lanes(rec, scenario)?;
    log_series_styles(rec, scenario)?;
    log_constraint_planes(rec, scenario)
}

/// Each controller's lane, its airframe and its reference ghost.
fn log_lanes(rec: &RecordingStream, scenario: &Scenario) -> RecordResult<()> {
    let arm = scenario.vehicle.arm_length as f32;
    let count = scenario.controllers.len();
    let colors = colors(scenario);
    for (i, spec) in scenario.controllers.iter().enumerate() {
        let lane = layout::lane(&spec.name);
        let offset = (i as f64 - (count as f64 - 1.0) / 2.0) * scenario.record.spacing;
        rec.log_static(lane.as_str(), &Transform3D::from_translation([0.0, offset as f32, 0.0]))?;
        rec.log_static(
            format!("{lane}/body/airframe"),
            &LineStrips3D::new(airframe::strips(arm))
                .with_colors([colors[i]])
                .with_radii([0.006]),
        )?;
        rec.log_static(
            format!("{lane}/reference/airframe"),
            &LineStrips3D::new(airframe::strips(arm))
                .with_colors([Color::from_unmultiplied_rgba(160, 160, 160, 140)])
                .with_radii([0.003]),
        )?;
    }
    Ok(())
}

/// Names, colours and widths of every plotted series.
fn log_series_styles(rec: &RecordingStream, scenario: &Scenario) -> RecordResult<()> {
    let count = scenario.controllers.len();
    let colors = colors(scenario);
    let names: Vec<&str> = scenario.controllers.iter().map(|c| c.name.as_str()).collect();
    let (black, grey, red) = (
        Color::from_rgb(20, 20, 20),
        Color::from_rgb(120, 120, 120),
        Color::from_rgb(200, 30, 30),
    );
    for channel in Channel::ALL {
        for quantity in Quantity::ALL {
            let style = match quantity {
                Quantity::Output => SeriesLines::new()
                    .with_colors([black, grey, grey, red, red].into_iter().chain(colors.iter().copied()))
                    .with_names(
                        ["y_d", "y_d + h_b", "y_d − h_b", "+h_c", "−h_c"]
                            .into_iter()
                            .chain(names.iter().copied()),
                    )
                    .with_widths(
                        [1.0, 1.0, 1.0, 2.0, 2.0]
                            .into_iter()
                            .chain(std::iter::repeat_n(1.5, count)),
                    ),
                Quantity::Disturbance => SeriesLines::new()
                    .with_colors([grey])
                    .with_names(["δ"])
                    .with_widths([1.0]),
                _ => SeriesLines::new()
                    .with_colors(colors.iter().copied())
                    .with_names(names.iter().copied())
                    .with_widths([1.5]),
            };
            rec.log_static(layout::plot(channel, quantity), &style)?;
        }
    }
    rec.log_static(
        layout::ROTORS,
        &SeriesLines::new()
            .with_colors(colors.iter().flat_map(|&c| [1.0, 0.8, 0.6, 0.4].map(|k| shade(c, k))))
            .with_names(names.iter().flat_map(|n| (1..=4).map(move |k| format!("{n} Ω{k}"))))
            .with_widths([1.0]),
    )?;
    rec.log_static(
        layout::HORIZONTAL,
        &SeriesLines::new()
            .with_colors(colors.iter().flat_map(|&c| [c, shade(c, 0.6)]))
            .with_names(names.iter().flat_map(|n| [format!("{n} x"), format!("{n} y")]))
            .with_widths([1.0]),
    )
}

/// Styling of the pacing plot, logged with the first real-time release (fast runs have none).
pub(super) fn log_pacing_style(rec: &RecordingStream) -> RecordResult<()> {
    rec.log_static(
        layout::PACING,
        &SeriesLines::new()
            .with_colors([Color::from_rgb(200, 150, 30), Color::from_rgb(120, 120, 120)])
            .with_names(["lateness (µs)", "period error (µs)"])
            .with_widths([1.0]),
    )
}

/// The altitude constraint z ≤ h_c as a rectangle under the lanes (z points down, so this is the
/// floor the vehicles must stay above).
fn log_constraint_planes(rec: &RecordingStream, scenario: &Scenario) -> RecordResult<()> {
    let h_c = scenario.channels[Channel::Altitude].constraint as f32;
    let half_width = (scenario.controllers.len().saturating_sub(1) as f32 * scenario.record.spacing as f32) / 2.0 + 0.5;
    let (x, y) = (0.6, half_width);
    rec.log_static(
        format!("{}/constraint", layout::WORLD),
        &LineStrips3D::new([[[x, -y, h_c], [x, y, h_c], [-x, y, h_c], [-x, -y, h_c], [x, -y, h_c]]])
            .with_colors([Color::from_rgb(200, 30, 30)])
            .with_radii([0.005])
            .with_labels(["altitude constraint z = h_c"]),
    )
}
