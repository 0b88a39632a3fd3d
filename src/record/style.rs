//! What a recording logs once, statically: axes, lanes, airframes, the constraint plane and the
//! styling (names, colours, widths) of every series.

use rerun::{Color, LineStrips3D, Radius, RecordingStream, SeriesLines, Transform3D, ViewCoordinates};

use super::layout::{self, Quantity, SignalPlot};
use super::{RecordResult, airframe};
use crate::channel::Channel;
use crate::constraint::Bounds;
use crate::reference::Reference;
use crate::scenario::{ChannelReference, Scenario};

/// The reference's colour (y_d, and the trajectory's x_d, y_d, z_d): gold shows on the viewer's
/// dark plots and on the white of `examples/figures.py` (black did not show in the viewer).
pub(super) const REFERENCE: Color = Color(rerun::datatypes::Rgba32::from_rgb(230, 170, 30));

/// A colour darkened by `k` in (0, 1].
pub(super) fn shade(c: Color, k: f32) -> Color {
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
/// The static parts; `signals` are the scenario's signal plots.
pub(super) fn log_static(rec: &RecordingStream, scenario: &Scenario, signals: &[SignalPlot]) -> RecordResult<()> {
    rec.log_static(layout::WORLD, &ViewCoordinates::FRD())?;
    log_lanes(rec, scenario)?;
    log_series_styles(rec, scenario, signals)?;
    log_constraint_planes(rec, scenario)
}

/// Each controller's lane, its airframe (labelled with its name) and its reference ghost.
fn log_lanes(rec: &RecordingStream, scenario: &Scenario) -> RecordResult<()> {
    let arm = scenario.vehicle.arm_length as f32 * airframe_scale(scenario);
    let count = scenario.controllers.len();
    let colors = colors(scenario);
    for (i, spec) in scenario.controllers.iter().enumerate() {
        let lane = layout::lane(&spec.name);
        let offset = (i as f64 - (count as f64 - 1.0) / 2.0) * lane_spacing(scenario);
        rec.log_static(lane.as_str(), &Transform3D::from_translation([0.0, offset as f32, 0.0]))?;
        rec.log_static(
            format!("{lane}/body/airframe"),
            &LineStrips3D::new(airframe::strips(arm))
                .with_colors([colors[i]])
                .with_radii([Radius::new_ui_points(1.5)])
                .with_labels([spec.name.as_str()])
                .with_show_labels(true),
        )?;
        rec.log_static(
            format!("{lane}/reference/airframe"),
            &LineStrips3D::new(airframe::strips(arm))
                .with_colors([Color::from_unmultiplied_rgba(160, 160, 160, 140)])
                .with_radii([Radius::new_ui_points(0.75)]),
        )?;
    }
    Ok(())
}

/// How much larger than life the airframes are drawn: enough to span a tenth of the scene (a
/// 9 cm Crazyflie over a 2 m figure eight is a speck otherwise), never smaller than life.
pub(super) fn airframe_scale(scenario: &Scenario) -> f32 {
    let across = 2.9 * scenario.vehicle.arm_length as f32;
    let [x, y] = plane_half_extents(scenario);
    (2.0 * x.max(y) / 10.0 / across).max(1.0)
}

/// Names, colours and widths of every plotted series.
fn log_series_styles(rec: &RecordingStream, scenario: &Scenario, signals: &[SignalPlot]) -> RecordResult<()> {
    let count = scenario.controllers.len();
    let colors = colors(scenario);
    let names: Vec<&str> = scenario.controllers.iter().map(|c| c.name.as_str()).collect();
    let (gold, grey, red) = (REFERENCE, Color::from_rgb(120, 120, 120), Color::from_rgb(200, 30, 30));
    for (channel, spec) in scenario.channels.iter() {
        // The paper's names where the constraint is the paper's |y| ≤ h_c with a fixed h_b.
        let bands = if spec.constraint.varies() {
            ["y_d", "y_d + k_b", "y_d − k_a", "y_hi", "y_lo"]
        } else {
            ["y_d", "y_d + h_b", "y_d − h_b", "+h_c", "−h_c"]
        };
        for quantity in Quantity::ALL {
            let style = match quantity {
                Quantity::Output => SeriesLines::new()
                    .with_colors([gold, grey, grey, red, red].into_iter().chain(colors.iter().copied()))
                    .with_names(bands.into_iter().chain(names.iter().copied()))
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
        for plot in signals {
            let style = SeriesLines::new()
                .with_colors(plot.series.iter().map(|&(i, _)| colors[i]))
                .with_names(plot.series.iter().map(|&(i, _)| names[i]))
                .with_widths([1.5]);
            rec.log_static(layout::signal(channel, plot.name), &style)?;
        }
    }
    rec.log_static(
        layout::ROTORS,
        &SeriesLines::new()
            .with_colors(colors.iter().flat_map(|&c| [1.0, 0.8, 0.6, 0.4].map(|k| shade(c, k))))
            .with_names(names.iter().flat_map(|n| (1..=4).map(move |k| format!("{n} Ω{k}"))))
            .with_widths([1.0]),
    )?;
    let shaded = |suffix: &'static str| {
        SeriesLines::new()
            .with_colors(colors.iter().map(|&c| shade(c, 0.6)))
            .with_names(names.iter().map(move |n| format!("{n} {suffix}")))
            .with_widths([1.0])
    };
    if !scenario.motors.is_ideal() {
        rec.log_static(
            layout::ACTUAL_ROTORS,
            &SeriesLines::new()
                .with_colors(colors.iter().flat_map(|&c| [0.9, 0.7, 0.5, 0.3].map(|k| shade(c, k))))
                .with_names(
                    names
                        .iter()
                        .flat_map(|n| (1..=4).map(move |k| format!("{n} Ω{k} actual"))),
                )
                .with_widths([1.0]),
        )?;
        for channel in Channel::ALL {
            rec.log_static(layout::realised_input(channel), &shaded("realised"))?;
        }
    }
    if scenario.channels.values().any(|c| !c.sensor.is_ideal()) {
        for channel in Channel::ALL {
            rec.log_static(layout::measured_output(channel), &shaded("measured"))?;
        }
    }
    let filtered = layout::filtered(scenario);
    if !filtered.is_empty() {
        for channel in Channel::ALL {
            rec.log_static(
                layout::nominal_input(channel),
                &SeriesLines::new()
                    .with_colors(filtered.iter().map(|&i| shade(colors[i], 0.6)))
                    .with_names(filtered.iter().map(|&i| format!("{} nominal", names[i])))
                    .with_widths([1.0]),
            )?;
            rec.log_static(
                layout::safety(channel),
                &SeriesLines::new()
                    .with_colors(filtered.iter().flat_map(|&i| [shade(colors[i], 0.6), colors[i]]))
                    .with_names(
                        filtered
                            .iter()
                            .flat_map(|&i| [format!("{} h_lo", names[i]), format!("{} h_hi", names[i])]),
                    )
                    .with_widths([1.5]),
            )?;
        }
    }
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

/// The altitude constraint as rectangles under and over the lanes (z points down: the upper bound
/// on z is the floor the vehicles must stay above, the lower bound the ceiling). The paper's
/// |z| ≤ h_c draws its floor only; bounds that move are logged over time by the recorder.
fn log_constraint_planes(rec: &RecordingStream, scenario: &Scenario) -> RecordResult<()> {
    let constraint = scenario.channels[Channel::Altitude].constraint;
    match constraint.bounds {
        Bounds::Symmetric(h_c) => rec.log_static(
            layout::FLOOR,
            &plane(plane_half_extents(scenario), h_c, "altitude constraint z = h_c"),
        ),
        Bounds::Between { lower, upper } if is_constant(&lower) && is_constant(&upper) => log_corridor_planes(
            rec,
            plane_half_extents(scenario),
            lower.sample(0.0).value,
            upper.sample(0.0).value,
            true,
        ),
        Bounds::Between { .. } => Ok(()),
    }
}

/// Whether a bound stays put.
pub(super) fn is_constant(bound: &Reference) -> bool {
    matches!(bound, Reference::Constant { .. })
}

/// The floor (z = y_hi) and ceiling (z = y_lo) planes, statically or at the stream's time.
pub(super) fn log_corridor_planes(
    rec: &RecordingStream,
    half_extents: [f32; 2],
    lower: f64,
    upper: f64,
    fixed: bool,
) -> RecordResult<()> {
    let floor = plane(half_extents, upper, "floor: upper bound on z");
    let ceiling = plane(half_extents, lower, "ceiling: lower bound on z");
    if fixed {
        rec.log_static(layout::FLOOR, &floor)?;
        rec.log_static(layout::CEILING, &ceiling)
    } else {
        rec.log(layout::FLOOR, &floor)?;
        rec.log(layout::CEILING, &ceiling)
    }
}

/// The sideways distance between lanes, m: none under `[position]`, where every vehicle flies
/// the same trajectory in the same scene.
fn lane_spacing(scenario: &Scenario) -> f64 {
    if scenario.position.is_some() {
        0.0
    } else {
        scenario.record.spacing
    }
}

/// Half the length (x) and width (y) of a plane that spans every lane and, under `[position]`,
/// the trajectory, m.
pub(super) fn plane_half_extents(scenario: &Scenario) -> [f32; 2] {
    let lanes = (scenario.controllers.len().saturating_sub(1) as f32 * lane_spacing(scenario) as f32) / 2.0 + 0.5;
    let reach = |axis| {
        scenario
            .position
            .as_ref()
            .map_or(0.0, |p| p.trajectory.sup_abs(axis) as f32 + 0.3)
    };
    [reach(0).max(0.6), reach(1).max(lanes)]
}

/// The box the 3D view frames (least and greatest corners, m): the constraint planes across the
/// lanes or the trajectory, in depth from the start and the reference to the planes.
pub(super) fn scene_bounds(scenario: &Scenario) -> ([f32; 3], [f32; 3]) {
    let [x, y] = plane_half_extents(scenario);
    let altitude = &scenario.channels[Channel::Altitude];
    let mut depths = vec![altitude.initial.0];
    if let ChannelReference::Signal(reference) = &altitude.reference {
        depths.push(reference.sample(0.0).value);
    }
    match altitude.constraint.bounds {
        Bounds::Symmetric(h_c) => depths.push(h_c),
        Bounds::Between { lower, upper } => depths.extend([lower.sample(0.0).value, upper.sample(0.0).value]),
    }
    if let Some(position) = &scenario.position {
        depths.extend(
            position
                .trajectory
                .polyline(scenario.duration, 200)
                .iter()
                .map(|p| p[2]),
        );
    }
    let (lo, hi) = depths.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &z| {
        (lo.min(z), hi.max(z))
    });
    ([-x, -y, lo as f32], [x, y, hi as f32])
}

/// A rectangle `2 x` long and `2 y` wide at depth `z`, m.
fn plane([x, y]: [f32; 2], z: f64, label: &str) -> LineStrips3D {
    let z = z as f32;
    LineStrips3D::new([[[x, -y, z], [x, y, z], [-x, y, z], [-x, -y, z], [x, -y, z]]])
        .with_colors([Color::from_rgb(200, 30, 30)])
        .with_radii([Radius::new_ui_points(1.0)])
        .with_labels([label])
}
