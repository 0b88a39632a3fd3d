//! Entity paths of a quadviz recording. They are a public interface (documented in the README):
//! keep them stable.

use crate::channel::Channel;

/// Root of the 3D scene, in the model's NED axes (x forward, y right, z down).
pub const WORLD: &str = "world";
/// Fault and actuator events, as a text log.
pub const EVENTS: &str = "events";
/// Rotor speed plots, one entity per controller.
pub const ROTORS: &str = "plots/rotors";
/// Real-time pacing: lateness and step-period error, µs.
pub const PACING: &str = "plots/pacing";
/// Horizontal position x, y plots (not controlled), one entity per controller.
pub const HORIZONTAL: &str = "plots/horizontal";

/// Plots of one channel (output with bands, σ, V, input, disturbance).
pub fn channel_plots(channel: Channel) -> String {
    format!("plots/{}", channel.name())
}

/// A controller's lane in the 3D view (displaced sideways so that vehicles do not overlap).
pub fn lane(controller: &str) -> String {
    format!("{WORLD}/{controller}")
}

/// Per-channel series; `quantity` is one of [`OUTPUT`], [`SIGMA`], [`LYAPUNOV`], [`INPUT`].
pub fn series(channel: Channel, quantity: &str, name: &str) -> String {
    format!("plots/{}/{quantity}/{name}", channel.name())
}

pub const OUTPUT: &str = "output";
pub const SIGMA: &str = "sigma";
pub const LYAPUNOV: &str = "lyapunov";
pub const INPUT: &str = "input";

/// Names of the shared series under a channel's [`OUTPUT`] plot.
pub const REFERENCE: &str = "reference";
pub const BARRIER_BAND: &str = "barrier";
pub const CONSTRAINT_BAND: &str = "constraint";

/// The disturbance δ of one channel.
pub fn disturbance(channel: Channel) -> String {
    format!("plots/{}/disturbance", channel.name())
}
