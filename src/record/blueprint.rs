//! The default viewer layout: the 3D scene, rotor speeds, drift and events on the left, one column of plots per
//! channel on the right (output with its bands, σ, V, input).

use rerun::blueprint::components::PanelState;
use rerun::blueprint::{
    Blueprint, BlueprintPanel, ContainerLike, Horizontal, SelectionPanel, Spatial3DView, TextLogView, TimePanel,
    TimeSeriesView, Vertical,
};

use super::layout;
use crate::channel::Channel;

pub fn blueprint() -> Blueprint {
    let left = Vertical::new([
        ContainerLike::from(Spatial3DView::new("3D (NED: z down)").with_origin(format!("/{}", layout::WORLD))),
        TimeSeriesView::new("rotor speeds Ω (rad/s)")
            .with_origin(format!("/{}", layout::ROTORS))
            .into(),
        TimeSeriesView::new("horizontal drift x, y (m)")
            .with_origin(format!("/{}", layout::HORIZONTAL))
            .into(),
        TimeSeriesView::new("real-time pacing (µs)")
            .with_origin(format!("/{}", layout::PACING))
            .into(),
        TextLogView::new("events")
            .with_origin(format!("/{}", layout::EVENTS))
            .into(),
    ])
    .with_row_shares([3.0, 1.2, 1.0, 0.7, 0.8]);
    let columns = Channel::ALL.map(|channel| {
        let root = format!("/{}", layout::channel_plots(channel));
        let (unit, input) = (channel.unit(), channel.input_name());
        ContainerLike::from(Vertical::new([
            TimeSeriesView::new(format!("{} ({unit}) with y_d ± h_b and ±h_c", channel.name()))
                .with_origin(format!("{root}/{}", layout::OUTPUT))
                .into(),
            TimeSeriesView::new(format!("{}: σ", channel.name()))
                .with_origin(format!("{root}/{}", layout::SIGMA))
                .into(),
            TimeSeriesView::new(format!("{}: V", channel.name()))
                .with_origin(format!("{root}/{}", layout::LYAPUNOV))
                .into(),
            TimeSeriesView::new(format!("{}: {input} ({})", channel.name(), channel.input_unit()))
                .with_origin(format!("{root}/{}", layout::INPUT))
                .into(),
        ]))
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
