//! Where a channel's reference comes from: its own signal, or `[position]` (the trajectory's z
//! for altitude, the outer loop's tilt for roll and pitch), as validation samples it.

use super::{ChannelSpec, PositionSpec};
use crate::channel::Channel;
use crate::reference::{Reference, ReferenceSample};
use crate::trajectory::Trajectory;

/// Where a channel's reference comes from, as validation samples it.
#[derive(Clone, Copy)]
pub(super) enum Source<'a> {
    /// The channel's own `reference`.
    Signal(&'a Reference),
    /// The trajectory's z (altitude under `[position]`).
    Trajectory(&'a Trajectory),
    /// The outer loop's tilt (roll and pitch under `[position]`), within ±max_tilt (rad). It is
    /// known only as the run flies, but its command filter starts at rest at the vehicle's
    /// initial angle and averages commands within ±max_tilt, so it stays within them.
    Tilt(f64),
}

impl<'a> Source<'a> {
    /// `channel`'s: its own reference `own`, else `[position]`'s; none without either.
    pub(super) fn of(own: Option<&'a Reference>, channel: Channel, position: Option<&'a PositionSpec>) -> Option<Self> {
        match (own, position) {
            (Some(reference), _) => Some(Source::Signal(reference)),
            (None, Some(position)) if channel == Channel::Altitude => Some(Source::Trajectory(&position.trajectory)),
            (None, Some(position)) => Some(Source::Tilt(position.outer_loop.max_tilt)),
            (None, None) => None,
        }
    }

    pub(super) fn sample(&self, t: f64) -> ReferenceSample {
        match self {
            Source::Signal(reference) => reference.sample(t),
            Source::Trajectory(trajectory) => trajectory.sample(t)[2],
            // Only a varying constraint samples it, and a tilt's is constant (`check_tilt`).
            Source::Tilt(_) => ReferenceSample::default(),
        }
    }

    /// y_d, ẏ_d and ÿ_d at t = 0: a tilt's starts at rest at the initial angle `y0`.
    pub(super) fn initial(&self, y0: f64) -> ReferenceSample {
        match self {
            Source::Tilt(_) => ReferenceSample {
                value: y0,
                ..Default::default()
            },
            _ => self.sample(0.0),
        }
    }

    pub(super) fn sup_abs(&self) -> f64 {
        match self {
            Source::Signal(reference) => reference.sup_abs(),
            Source::Trajectory(trajectory) => trajectory.sup_abs(2),
            Source::Tilt(max_tilt) => *max_tilt,
        }
    }
}

/// y_d, ẏ_d and ÿ_d of a validated `channel` at t = 0, from its [`Source`].
pub(super) fn initial_reference(
    spec: &ChannelSpec,
    channel: Channel,
    position: Option<&PositionSpec>,
) -> ReferenceSample {
    Source::of(spec.reference.signal(), channel, position)
        .map_or_else(ReferenceSample::default, |s| s.initial(spec.initial.0))
}
