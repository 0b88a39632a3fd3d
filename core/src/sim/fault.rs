//! Why a controller's run stops before the end.

use std::fmt;

use crate::control::BarrierFault;

/// States beyond this magnitude (rad, m, per s) count as divergence.
pub const DIVERGENCE_LIMIT: f64 = 1e6;

/// Tilt beyond which a vehicle counts as flipped: cos φ cos θ below cos 89°. There the thrust
/// no longer acts on altitude and the altitude law, which divides by cos φ cos θ, is singular.
pub const FLIP_TILT_COS: f64 = 0.017_452_406_437_283_5;

/// Why a controller's run stopped before the end.
#[derive(Debug, Clone, PartialEq)]
pub enum Fault {
    /// The error reached the barrier, where the SMC-BLF law is undefined.
    Barrier(BarrierFault),
    /// The controller could not command, for the reason it gives.
    Controller(String),
    /// A NaN or infinity appeared in the input or the state.
    NonFinite,
    /// The state grew beyond [`DIVERGENCE_LIMIT`].
    Diverged,
    /// The vehicle tilted past 89° (see [`FLIP_TILT_COS`]).
    Flipped { tilt_cos: f64 },
}

impl fmt::Display for Fault {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Fault::Barrier(b) => write!(
                f,
                "{}: |η1| = {:.6} {} reached the barrier h_b = {} {}",
                b.channel.name(),
                b.outside.eta1.abs(),
                b.channel.unit(),
                // Six decimals, so that 0.5 − 0.4 reads as 0.1.
                (b.outside.barrier * 1e6).round() / 1e6,
                b.channel.unit()
            ),
            Fault::Controller(cause) => write!(f, "the controller stopped: {cause}"),
            Fault::NonFinite => write!(f, "non-finite value (NaN or ∞) in the input or state"),
            Fault::Diverged => write!(f, "the state diverged beyond {DIVERGENCE_LIMIT:e}"),
            Fault::Flipped { tilt_cos } => write!(
                f,
                "flipped: cos φ cos θ = {tilt_cos:.4}, past 89° of tilt the thrust cannot hold altitude (a gain too large?)"
            ),
        }
    }
}
