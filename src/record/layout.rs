//! Entity paths of a quadviz recording. They are a public interface (documented in docs/watching.md):
//! keep them stable.
//!
//! Series that are plotted together share one entity, one value per series per row (all
//! controllers of a quantity, the reference with its bands): a row costs a row id and a time
//! stamp however many values it holds, so this keeps recordings small and fast to write.

use crate::channel::{Channel, PerChannel};
use crate::control::MAX_SIGNALS;
use crate::scenario::Scenario;

/// Root of the 3D scene, in the model's NED axes (x forward, y right, z down).
pub const WORLD: &str = "world";
/// The altitude constraint's floor (z = h_c, or the upper bound y_hi on z), in the 3D scene.
pub const FLOOR: &str = "world/constraint";
/// The altitude constraint's ceiling (the lower bound y_lo on z), when it has one.
pub const CEILING: &str = "world/ceiling";
/// Fault, actuator and pacing events, as a text log.
pub const EVENTS: &str = "events";
/// Rotor speeds Ω1..Ω4 commanded by every controller.
pub const ROTORS: &str = "plots/rotors";
/// Rotor speeds Ω1..Ω4 as the rotors turn (only with `[motors]`): under [`ROTORS`], so that its
/// view shows both.
pub const ACTUAL_ROTORS: &str = "plots/rotors/actual";
/// Horizontal position x, y of every controller (not controlled).
pub const HORIZONTAL: &str = "plots/horizontal";
/// The trajectory p_d(t) over the run, under `[position]`, in the 3D scene.
pub const TRAJECTORY: &str = "world/trajectory";
/// Its waypoints, if it has them.
pub const WAYPOINTS: &str = "world/trajectory/waypoints";
/// The position axes, in the order of [`position`]'s.
pub const AXES: [&str; 3] = ["x", "y", "z"];

/// x, y or z (`axis` 0, 1, 2) of the trajectory and of every vehicle, m, under `[position]`.
pub fn position(axis: usize) -> String {
    format!("plots/position/{}", AXES[axis])
}

/// Each vehicle's own reference on roll or pitch, under `[position]` (its position loop's tilt),
/// under the plot of the output.
pub fn tilt_reference(channel: Channel) -> String {
    format!("{}/reference", plot(channel, Quantity::Output))
}

/// Real-time pacing: lateness and step-period error, µs.
pub const PACING: &str = "plots/pacing";

/// What each per-channel plot shows, besides the controllers' own signals.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    /// y_d, y_d + h_b, y_d − h_b, +h_c, −h_c, then y of each controller.
    Output,
    /// The channel's input (U2, U3, U4 or U1) of each controller.
    Input,
    /// δ.
    Disturbance,
}

impl Quantity {
    pub const ALL: [Quantity; 3] = [Quantity::Output, Quantity::Input, Quantity::Disturbance];

    pub fn name(self) -> &'static str {
        match self {
            Quantity::Output => "output",
            Quantity::Input => "input",
            Quantity::Disturbance => "disturbance",
        }
    }
}

/// One signal the controllers declare (σ, V, …), plotted per channel: its series are the
/// controllers that record it, in scenario order.
#[derive(Debug, Clone, PartialEq)]
pub struct SignalPlot {
    pub name: &'static str,
    pub symbol: &'static str,
    /// (controller index, slot of the signal in its values), one per series.
    pub series: Vec<(usize, usize)>,
    /// Each series' unit per channel: laws may define a signal of one name differently (SMC's V
    /// = σ²/2 is in (rad/s)², SMC-BLF's V = |σ| + ½ ln(k²/(k² − η1²)) in rad/s).
    pub units: Vec<PerChannel<&'static str>>,
}

/// The signal plots of a scenario's controllers, in the order they first declare them. A
/// signal no controller declares has no plot.
pub fn signal_plots(scenario: &Scenario) -> Vec<SignalPlot> {
    let mut plots: Vec<SignalPlot> = Vec::new();
    for (i, spec) in scenario.controllers.iter().enumerate() {
        for (slot, signal) in spec.design.build().signals().iter().take(MAX_SIGNALS).enumerate() {
            match plots.iter_mut().find(|p| p.name == signal.name) {
                Some(plot) => {
                    plot.series.push((i, slot));
                    plot.units.push(signal.units);
                }
                None => plots.push(SignalPlot {
                    name: signal.name,
                    symbol: signal.symbol,
                    series: vec![(i, slot)],
                    units: vec![signal.units],
                }),
            }
        }
    }
    plots
}

/// The entity of one channel's plot of a controller signal named `name`.
pub fn signal(channel: Channel, name: &str) -> String {
    format!("plots/{}/{name}", channel.name())
}

/// The entity of one channel's plot of `quantity`.
pub fn plot(channel: Channel, quantity: Quantity) -> String {
    format!("plots/{}/{}", channel.name(), quantity.name())
}

/// The input each controller's rotors realise (only with `[motors]`), under the plot of the
/// commanded input.
pub fn realised_input(channel: Channel) -> String {
    format!("{}/realised", plot(channel, Quantity::Input))
}

/// The output each controller's sensors measure (only with noisy, biased or delayed sensors),
/// under the plot of the true output.
pub fn measured_output(channel: Channel) -> String {
    format!("{}/measured", plot(channel, Quantity::Output))
}

/// The command each filtered controller's own law gave (with a `safety_filter`), under the plot
/// of the input it flew.
pub fn nominal_input(channel: Channel) -> String {
    format!("{}/nominal", plot(channel, Quantity::Input))
}

/// What a controller flying at the rates or attitude level commanded on an attitude channel:
/// φ̇_d (rad/s) or φ_d (rad).
pub fn level_command(channel: Channel) -> String {
    format!("plots/{}/command", channel.name())
}

/// h_lo = y − y_lo and h_hi = y_hi − y as each filtered controller's safety filter saw them,
/// channel units: ≥ 0 while the output is inside its bounds.
pub fn safety(channel: Channel) -> String {
    format!("plots/{}/safety", channel.name())
}

/// Which controllers fly with a safety filter, by index.
pub fn filtered(scenario: &Scenario) -> Vec<usize> {
    (0..scenario.controllers.len())
        .filter(|&i| scenario.controllers[i].safety_filter.is_some())
        .collect()
}

/// A controller's lane in the 3D view (displaced sideways so that vehicles do not overlap).
pub fn lane(controller: &str) -> String {
    format!("{WORLD}/{controller}")
}
