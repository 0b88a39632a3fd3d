//! `"rotor_speeds"`: Ω1..Ω4 straight to the rotors; no inner loop.

use super::{Action, LevelSpec};
use crate::control::Command;

pub const SPEC: LevelSpec = LevelSpec {
    name: "rotor_speeds",
    numbers: "Ω1..Ω4 rad/s",
    command: Command::RotorSpeeds,
    numbers_of: |command| match command {
        Command::RotorSpeeds(speeds) => Some(*speeds),
        _ => None,
    },
    action: Action::RotorSpeeds,
    tracked: false,
};
