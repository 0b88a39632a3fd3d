//! The position loops over the lanes: each vehicle's tilt towards its trajectory, commanded at
//! its control samples and held between them, and the command filters that make its roll and
//! pitch references from it, stepped exactly at every step.

use pulp::Simd;

use super::Run;
use super::vectors::States;
use crate::channel::Channel;
use crate::control::{CommandFilter, PositionLoop};
use crate::lanes::{Gather, Lanes, MAX, Mask, Real};
use crate::plant::{Attitude, lanes};
use crate::reference::ReferenceSample;

/// One controller's position loops over the lanes.
pub(crate) struct Guidance<S: Simd> {
    outer_loop: PositionLoop<Lanes<S>>,
    /// (φ_c, θ_c), rad, held since each lane's last control sample.
    command: [Lanes<S>; 2],
    /// Roll's and pitch's.
    filters: [CommandFilter<Lanes<S>>; 2],
    /// Each lane's step (s), and e^(−ω_f dt) over it: both filters of a run share it.
    dt: Lanes<S>,
    decay: Lanes<S>,
    /// The gravity of each lane's controller's model, m/s².
    gravity: Lanes<S>,
    /// The lanes whose vehicle flies a position loop (a lane without one carries a default).
    pub guided: [bool; MAX],
}

impl<S: Simd> Guidance<S> {
    /// Controller `c`'s position loops in `runs`, if any lane's vehicle flies one: at rest at
    /// each vehicle's initial roll and pitch (which validation keeps within ±max_tilt, so that
    /// the filters stay within it).
    pub fn new(simd: S, runs: &[Run], c: usize) -> Option<Self> {
        let loops: Vec<Option<PositionLoop>> = runs.iter().map(|run| run.vehicles[c].outer_loop).collect();
        if loops.iter().all(Option::is_none) {
            return None;
        }
        let each = |lane: usize| loops[lane].unwrap_or_default();
        let outer_loop = PositionLoop::gather(simd, each);
        let angle = |channel| f64::gather(simd, |lane| runs[lane].frame.controllers[c].state.output(channel));
        let command = [angle(Channel::Roll), angle(Channel::Pitch)];
        Some(Self {
            outer_loop,
            command,
            filters: command.map(|angle| CommandFilter::new(outer_loop.filter, angle)),
            dt: f64::gather(simd, |lane| runs[lane].dt),
            decay: f64::gather(simd, |lane| {
                CommandFilter::new(each(lane).filter, 0.0).decay(runs[lane].dt)
            }),
            gravity: f64::gather(simd, |lane| runs[lane].vehicles[c].model.gravity),
            guided: std::array::from_fn(|lane| loops.get(lane).is_some_and(Option::is_some)),
        })
    }

    /// In the lanes `sampled`, command the tilt towards each lane's `path` (x, y and z's
    /// `[value, rate, acceleration]`) from the true states `x` and their `attitude` (a
    /// motion-capture system's, not the scenario's channel sensors).
    #[inline(always)]
    pub fn steer(&mut self, sampled: Mask<S>, x: &States<S>, attitude: &Attitude<Lanes<S>>, path: &[[Lanes<S>; 3]; 3]) {
        let psi = (attitude.sin_psi, attitude.cos_psi);
        let tilt = self.outer_loop.lane_tilt(lanes::horizontal(x), psi, path, self.gravity);
        for (command, tilt) in self.command.iter_mut().zip(tilt) {
            *command = Lanes::select(sampled, tilt, *command);
        }
    }

    /// Lane `lane`'s roll and pitch references now.
    pub fn references(&self, lane: usize) -> [ReferenceSample; 2] {
        [0, 1].map(|k| {
            let [value, rate, acceleration] = self.filters[k]
                .lane_sample(self.command[k])
                .map(|v| f64::lane::<S>(&v, lane));
            ReferenceSample {
                value,
                rate,
                acceleration,
            }
        })
    }

    /// Advance the references over a step under the held commands.
    #[inline(always)]
    pub fn advance(&mut self) {
        for (filter, command) in self.filters.iter_mut().zip(self.command) {
            filter.advance(command, self.dt, self.decay);
        }
    }
}
