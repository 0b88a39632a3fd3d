//! The default viewer layout: the 3D scene, rotor speeds, drift and events on the left, one column of plots per
//! channel on the right (output with its bands, σ, V, input).

use rerun::blueprint::components::PanelState;
use rerun::blueprint::{
    Blueprint, BlueprintPanel, ContainerLike, Horizontal, SelectionPanel, Spatial3DView, TextLogView, TimePanel,
    TimeSeriesView, Vertical,
};

use super::layout::{self, Quantity};
use crate::channel::Channel;

/// The layout; `paced` adds the real-time pacing plot (runs as fast as possible have none).
pub fn blueprint(paced: bool) -> Blueprint {
    let mut left = vec![
        ContainerLike::from(Spatial3DView::new("3D (NED: z down)").with_origin(format!("/{}", layout::WORLD))),
        TimeSeriesView::new("rotor speeds Ω (rad/s)")
            .with_origin(format!("/{}", layout::ROTORS))
            .into(),
        TimeSeriesView::new("horizontal drift x, y (m)")
            .with_origin(format!("/{}", layout::HORIZONTAL))
            .into(),
    ];
    let mut shares = vec![3.0, 1.2, 1.0];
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
        let views = [
            (Quantity::Output, format!("{name} ({unit}) with y_d ± h_b and ±h_c")),
            (Quantity::Sigma, format!("{name}: σ")),
            (Quantity::Lyapunov, format!("{name}: V")),
            (
                Quantity::Input,
                format!("{name}: {} ({})", channel.input_name(), channel.input_unit()),
            ),
        ]
        .map(|(q, title)| {
            ContainerLike::from(TimeSeriesView::new(title).with_origin(format!("/{}", layout::plot(channel, q))))
        });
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
