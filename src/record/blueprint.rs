//! The default viewer layout: the 3D scene, rotor speeds, drift and events on the left, one column of plots per
//! channel on the right (output with its bands, the controllers' signals such as σ and V, input).

use rerun::blueprint::components::PanelState;
use rerun::blueprint::{
    Blueprint, BlueprintPanel, ContainerLike, Horizontal, SelectionPanel, Spatial3DView, TextLogView, TimePanel,
    TimeSeriesView, Vertical,
};

use rerun::RecordingStreamBuilder;

use super::layout::{self, Quantity, SignalPlot};
use crate::channel::Channel;
use crate::scenario::Scenario;

/// A recording of `scenario`'s runs, with its layout: `.save(path)`, `.spawn()` or
/// `.connect_grpc()` it. `paced`: the run keeps to the wall clock (it then has a pacing plot).
pub fn stream_builder(scenario: &Scenario, paced: bool) -> RecordingStreamBuilder {
    let filtered = !layout::filtered(scenario).is_empty();
    let positioned = scenario.position.is_some();
    RecordingStreamBuilder::new("quadviz").with_blueprint(blueprint(
        paced,
        &layout::signal_plots(scenario),
        filtered,
        positioned,
    ))
}

/// The layout; `paced` adds the real-time pacing plot (runs as fast as possible have none), and
/// each channel's column has a plot of every signal its controllers declare, and of the safety
/// filters' h if a controller has one (`filtered`); under `[position]` (`positioned`), x and y
/// against the trajectory's stand where the horizontal drift would.
fn blueprint(paced: bool, signals: &[SignalPlot], filtered: bool, positioned: bool) -> Blueprint {
    let mut left = vec![
        ContainerLike::from(Spatial3DView::new("3D (NED: z down)").with_origin(format!("/{}", layout::WORLD))),
        TimeSeriesView::new("rotor speeds Ω (rad/s)")
            .with_origin(format!("/{}", layout::ROTORS))
            .into(),
    ];
    let mut shares = vec![3.0, 1.2];
    if positioned {
        for (k, axis) in layout::AXES.into_iter().enumerate() {
            left.push(
                TimeSeriesView::new(format!("{axis} (m) with {axis}_d"))
                    .with_origin(format!("/{}", layout::position(k)))
                    .into(),
            );
            shares.push(0.8);
        }
    } else {
        left.push(
            TimeSeriesView::new("horizontal drift x, y (m)")
                .with_origin(format!("/{}", layout::HORIZONTAL))
                .into(),
        );
        shares.push(1.0);
    }
    if paced {
        left.push(
            TimeSeriesView::new("real-time pacing (µs)")
                .with_origin(format!("/{}", layout::PACING))
                .into(),
        );
        shares.push(0.7);
    }
    left.push(
        TextLogView::new("events")
            .with_origin(format!("/{}", layout::EVENTS))
            .into(),
    );
    shares.push(0.8);
    let left = Vertical::new(left).with_row_shares(shares);
    let columns = Channel::ALL.map(|channel| {
        let (name, unit) = (channel.name(), channel.unit());
        let view = |title: String, entity: String| {
            ContainerLike::from(TimeSeriesView::new(title).with_origin(format!("/{entity}")))
        };
        let mut views = vec![view(
            format!("{name} ({unit}) with y_d ± h_b and ±h_c"),
            layout::plot(channel, Quantity::Output),
        )];
        views.extend(signals.iter().map(|plot| {
            let title = match plot.units[channel] {
                Some(unit) => format!("{name}: {} ({unit})", plot.symbol),
                None => format!("{name}: {}", plot.symbol),
            };
            view(title, layout::signal(channel, plot.name))
        }));
        if filtered {
            views.push(view(
                format!("{name}: safety filter's h_lo = y − y_lo, h_hi = y_hi − y ({unit})"),
                layout::safety(channel),
            ));
        }
        views.push(view(
            format!("{name}: {} ({})", channel.input_name(), channel.input_unit()),
            layout::plot(channel, Quantity::Input),
        ));
        ContainerLike::from(Vertical::new(views))
    });
    Blueprint::new(
        Horizontal::new([ContainerLike::from(left), Horizontal::new(columns).into()]).with_column_shares([1.0, 2.4]),
    )
    .with_auto_views(false)
    .with_blueprint_panel(BlueprintPanel::new().with_state(PanelState::Collapsed))
    .with_selection_panel(SelectionPanel::new().with_state(PanelState::Collapsed))
    .with_time_panel(
        TimePanel::new()
            .with_timeline(super::TIMELINE)
            .with_state(PanelState::Collapsed),
    )
}
