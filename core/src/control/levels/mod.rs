//! The command levels a controller may fly at, each declared in its own file here: its name, what
//! its four numbers are and their units, how they make a [`Command`], the box an agent's action
//! is drawn from, and the inner loop that flies it, if it needs one. The `registry!` line below
//! lists them. The core, the recorder, Python (`quadviz.LEVELS`) and the Gymnasium action spaces
//! read [`Level::spec`].

mod inner;

pub use inner::{InnerLoops, LoopState};
pub use thrust_attitude::AttitudeLoop;
pub use thrust_rates::RateLoop;

use super::Command;
use crate::motors::Motors;
use crate::plant::Vehicle;

/// Lists the levels, `Variant => file::SPEC`, in the order errors and the docs list them.
macro_rules! registry {
    ($($variant:ident => $module:ident),+ $(,)?) => {
        $(mod $module;)+

        /// A command level, by its [`LevelSpec::name`].
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        pub enum Level {
            $($variant),+
        }

        /// How many levels there are.
        const COUNT: usize = [$(stringify!($variant)),+].len();

        impl Level {
            /// Every level, in the registry's order.
            pub const ALL: [Level; COUNT] = [$(Level::$variant),+];

            /// Every level's name, in the registry's order.
            pub const NAMES: [&'static str; COUNT] = [$($module::SPEC.name),+];

            /// What the level declares in its file.
            pub fn spec(self) -> &'static LevelSpec {
                match self {
                    $(Level::$variant => &$module::SPEC),+
                }
            }
        }
    };
}

registry! {
    Wrench => wrench,
    RotorSpeeds => rotor_speeds,
    ThrustRates => thrust_rates,
    ThrustAttitude => thrust_attitude,
}

/// What a command level declares.
pub struct LevelSpec {
    /// Its name where a controller gives it (Python's `level`, a Gymnasium environment's).
    pub name: &'static str,
    /// What its four numbers are, with their units, for messages and the docs.
    pub numbers: &'static str,
    /// The command its four numbers make.
    pub command: fn([f64; 4]) -> Command,
    /// A command's four numbers, if it is of this level.
    pub numbers_of: fn(&Command) -> Option<[f64; 4]>,
    /// The box its numbers are drawn from by an agent.
    pub action: Action,
    /// Whether an inner loop tracks its last three numbers, the attitude channels' wanted values
    /// (the recorder plots them).
    pub tracked: bool,
}

/// The box an agent's four numbers are drawn from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Action {
    /// Each rotor's speed between the rotors' least and greatest, rad/s.
    RotorSpeeds,
    /// The thrust and torques those rotor speeds can make, N and N·m.
    Wrench,
    /// Those thrusts, N, then the attitude channels' wanted values within ± these, in the level's
    /// units.
    Attitude([f64; 3]),
}

/// An inner loop's law on one attitude channel: the angular acceleration (rad/s²) it asks for
/// towards `wanted` (its level's unit) at `angle` (rad) and `rate` (rad/s).
pub trait InnerLoop {
    fn acceleration(&self, wanted: f64, angle: f64, rate: f64) -> f64;
}

impl Level {
    /// The level named `name`.
    pub fn named(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|level| level.spec().name == name)
    }

    /// The level of `command`.
    pub fn of(command: &Command) -> Self {
        Self::ALL
            .into_iter()
            .find(|level| (level.spec().numbers_of)(command).is_some())
            .expect("every command is of a level in the registry")
    }

    /// The action box of this level for `vehicle` and `motors`: (low, high). Rotor speeds run up
    /// to Ω_max, or twice the hover speed without a limit; the wrench's extremes over that box are
    /// at its corners, as the wrench is linear in Ω².
    pub fn action_box(self, vehicle: &Vehicle, motors: &Motors) -> ([f64; 4], [f64; 4]) {
        let hover = (vehicle.hover_thrust() / (4.0 * vehicle.thrust_coefficient)).sqrt();
        let top = motors.max_speed.unwrap_or(2.0 * hover);
        let bottom = motors.min_speed;
        let (mut low, mut high) = ([f64::INFINITY; 4], [f64::NEG_INFINITY; 4]);
        for corner in 0..16u32 {
            let speeds = std::array::from_fn(|k| if corner & (1 << k) != 0 { top } else { bottom });
            let wrench = vehicle.inputs_from_rotor_speeds(&speeds).as_array();
            for k in 0..4 {
                low[k] = low[k].min(wrench[k]);
                high[k] = high[k].max(wrench[k]);
            }
        }
        match self.spec().action {
            Action::RotorSpeeds => ([bottom; 4], [top; 4]),
            Action::Wrench => (low, high),
            Action::Attitude(limits) => (
                [low[0], -limits[0], -limits[1], -limits[2]],
                [high[0], limits[0], limits[1], limits[2]],
            ),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_level_reads_back_the_numbers_it_was_given() {
        let numbers = [6.0, 0.1, -0.2, 0.3];
        for level in Level::ALL {
            let command = (level.spec().command)(numbers);
            assert_eq!(Level::of(&command), level, "{}", level.spec().name);
            assert_eq!((level.spec().numbers_of)(&command), Some(numbers));
            assert_eq!(Level::named(level.spec().name), Some(level));
        }
    }
}
