//! The default viewer layout: the 3D scene and the events on the left; on the right, the four
//! outputs with their bounds, always in view, and below them one tab per topic (each signal the
//! controllers declare, the safety filters' h, the inputs, the rotors), only for what is recorded.
//!
//! No plot shows a legend (one listing the bands and every controller covered a third of the
//! data): titles name the series, and the 3D view labels each vehicle in its colour.

use rerun::RecordingStream;
use rerun::external::re_sdk_types::blueprint::archetypes::{EyeControls3D, PlotLegend};

use super::layout::{self, Quantity, SignalPlot};
use super::viewport::{Container, Node, View};
use super::{RecordResult, TIMELINE};
use crate::channel::Channel;
use crate::scenario::{ChannelReference, Scenario};

/// The stream of a recording: `.save(path)`, `.spawn()` or `.connect_grpc()` it, then give it
/// its layout with [`send_layout`] (rerun's builder takes only a blueprint without properties).
pub fn stream_builder() -> rerun::RecordingStreamBuilder {
    rerun::RecordingStreamBuilder::new(APPLICATION)
}

const APPLICATION: &str = "quadviz";

/// Send `scenario`'s layout to `rec`. `paced`: the run keeps to the wall clock (it then has a
/// pacing plot).
pub fn send_layout(rec: &RecordingStream, scenario: &Scenario, paced: bool) -> RecordResult<()> {
    super::viewport::send(rec, APPLICATION, layout_of(scenario, paced), Some(TIMELINE))
}

/// A time series view without a legend.
fn plot(title: String, entity: &str) -> Node {
    View::time_series(title, format!("/{entity}"))
        .with(&PlotLegend::new().with_visible(false))
        .into()
}

/// Four plots, one per channel, two by two (four in a row left each title a quarter of the width).
fn per_channel(view: impl Fn(Channel) -> Node) -> Container {
    Container::grid(Channel::ALL.map(view)).with_columns(2)
}

fn layout_of(scenario: &Scenario, paced: bool) -> Container {
    let scale = super::style::airframe_scale(scenario);
    let title = if scale > 1.0 {
        format!("3D (NED: z down), airframes drawn ×{scale:.1}")
    } else {
        "3D (NED: z down)".to_owned()
    };
    let scene = View::spatial_3d(title, format!("/{}", layout::WORLD)).with(&eye(scenario));
    let left = Container::vertical([
        scene.into(),
        View::text_log("events", format!("/{}", layout::EVENTS)).into(),
    ])
    .with_shares([4.0, 1.0]);
    let outputs = per_channel(|channel| {
        plot(
            output_title(scenario, channel),
            &layout::plot(channel, Quantity::Output),
        )
    });
    let right = Container::vertical([outputs.into(), Container::tabs(topics(scenario, paced)).into()]);
    Container::horizontal([left.into(), right.with_shares([1.2, 1.0]).into()]).with_shares([1.0, 1.5])
}

/// The 3D view's eye: behind the lanes (−x), to their left and above (z is down), far enough
/// back that the whole scene fits, looking at its centre; the viewer's own framing cut off the
/// outer lanes and left the figure eight small.
fn eye(scenario: &Scenario) -> EyeControls3D {
    let (lo, hi) = super::style::scene_bounds(scenario);
    let centre: [f32; 3] = std::array::from_fn(|k| (lo[k] + hi[k]) / 2.0);
    let radius = (0..3).map(|k| (hi[k] - lo[k]).powi(2)).sum::<f32>().sqrt() / 2.0;
    let direction = [-1.0f32, -0.35, -0.75];
    let norm = direction.iter().map(|d| d * d).sum::<f32>().sqrt();
    let position: [f32; 3] = std::array::from_fn(|k| centre[k] + direction[k] / norm * 2.2 * radius);
    EyeControls3D::new()
        .with_position(position)
        .with_look_target(centre)
        .with_eye_up([0.0, 0.0, -1.0])
}

/// What an output plot shows, in a title short enough for a quarter of the window.
fn output_title(scenario: &Scenario, channel: Channel) -> String {
    let spec = &scenario.channels[channel];
    let (name, unit) = (channel.name(), channel.unit());
    let own =
        scenario.position.is_some() && channel != Channel::Altitude && spec.reference == ChannelReference::Position;
    let bands = match (own, spec.constraint.varies()) {
        (true, true) => "each vehicle's y_d (pale), y_lo, y_hi (red)",
        (true, false) => "each vehicle's y_d (pale), ±h_c (red)",
        (false, true) => "y_d (gold), k band (grey), y_lo, y_hi (red)",
        (false, false) => "y_d (gold) ± h_b (grey), ±h_c (red)",
    };
    format!("{name} ({unit}): {bands}")
}

/// The tabs under the outputs, in order: position, each signal, h, inputs, rotors.
fn topics(scenario: &Scenario, paced: bool) -> Vec<Node> {
    let mut tabs = Vec::new();
    if scenario.position.is_some() {
        let axes = layout::AXES
            .into_iter()
            .enumerate()
            .map(|(k, axis)| plot(format!("{axis} (m) with {axis}_d (gold)"), &layout::position(k)));
        tabs.push(Container::horizontal(axes).named("position x, y, z").into());
    }
    for signal in layout::signal_plots(scenario) {
        tabs.push(signal_tab(scenario, &signal).into());
    }
    if !layout::filtered(scenario).is_empty() {
        let h = per_channel(|channel| {
            plot(
                format!(
                    "{}: h_lo = y − y_lo, h_hi = y_hi − y ({})",
                    channel.name(),
                    channel.unit()
                ),
                &layout::safety(channel),
            )
        });
        tabs.push(h.named("safety filter h").into());
    }
    let inputs = per_channel(|channel| {
        plot(
            format!(
                "{}: {} ({})",
                channel.name(),
                channel.input_name(),
                channel.input_unit()
            ),
            &layout::plot(channel, Quantity::Input),
        )
    });
    tabs.push(inputs.named("inputs U").into());
    let mut rotors = vec![plot(
        "rotor speeds Ω1…Ω4 (rad/s), darker for higher k".to_owned(),
        layout::ROTORS,
    )];
    if scenario.position.is_none() {
        rotors.push(plot("horizontal drift x, y (m)".to_owned(), layout::HORIZONTAL));
    }
    if paced {
        rotors.push(plot("real-time pacing (µs)".to_owned(), layout::PACING));
    }
    tabs.push(Container::horizontal(rotors).named("rotors Ω").into());
    tabs
}

/// A signal's tab: its plot on every channel, titled with its unit, or with each unit and the
/// controllers that give it where their laws define the signal differently.
fn signal_tab(scenario: &Scenario, signal: &SignalPlot) -> Container {
    per_channel(|channel| {
        let mut units: Vec<(&str, Vec<&str>)> = Vec::new();
        for (&(i, _), unit) in signal.series.iter().zip(&signal.units) {
            let name = scenario.controllers[i].name.as_str();
            match units.iter_mut().find(|(u, _)| *u == unit[channel]) {
                Some((_, names)) => names.push(name),
                None => units.push((unit[channel], vec![name])),
            }
        }
        let unit = match units.as_slice() {
            [(unit, _)] if unit.starts_with('(') => (*unit).to_owned(),
            [(unit, _)] => format!("({unit})"),
            _ => units
                .iter()
                .map(|(unit, names)| format!("{unit} for {}", names.join(", ")))
                .collect::<Vec<_>>()
                .join("; "),
        };
        plot(
            format!("{}: {} {unit}", channel.name(), signal.symbol),
            &layout::signal(channel, signal.name),
        )
    })
    .named(format!("{} ({})", signal.symbol, signal.name))
}
