//! A vehicle's position loop over a run: the tilt it commands towards the trajectory, held
//! between control samples, and the command filters that make the roll and pitch references of
//! its inner laws from it.

use crate::channel::Channel;
use crate::control::{CommandFilter, PositionLoop};
use crate::plant::State;
use crate::reference::ReferenceSample;

pub(super) struct Guidance {
    outer_loop: PositionLoop,
    /// (φ_c, θ_c), rad, held since the last control sample.
    command: [f64; 2],
    /// Roll's and pitch's.
    filters: [CommandFilter; 2],
}

impl Guidance {
    /// The references start at rest at the vehicle's initial roll and pitch (which validation
    /// keeps within ±max_tilt): the filters then stay within ±max_tilt.
    pub fn new(outer_loop: PositionLoop, x0: &State) -> Self {
        let angles = [Channel::Roll, Channel::Pitch].map(|c| x0.output(c));
        Self {
            outer_loop,
            command: angles,
            filters: angles.map(|angle| CommandFilter::new(outer_loop.filter, angle)),
        }
    }

    /// At a control sample: command the tilt towards `trajectory` = (x, y, z) references from the
    /// true state `x` (a motion-capture system's, not the scenario's channel sensors), under
    /// gravity `g` (m/s²).
    pub fn steer(&mut self, x: &State, trajectory: &[ReferenceSample; 3], g: f64) {
        self.command = self.outer_loop.tilt(x, trajectory, g);
    }

    /// The roll and pitch references now.
    pub fn references(&self) -> [ReferenceSample; 2] {
        [0, 1].map(|k| self.filters[k].sample(self.command[k]))
    }

    /// Advance the references over a step of `dt` (s) under the held command. Both filters have
    /// the loop's ω_f, so they share one decay.
    pub fn advance(&mut self, dt: f64) {
        let decay = self.filters[0].decay(dt);
        for (filter, command) in self.filters.iter_mut().zip(self.command) {
            filter.advance(command, dt, decay);
        }
    }
}
