//! `"wrench"`: the paper's inputs, thrust U1 and torques U2, U3, U4, as its laws command; no inner
//! loop.

use super::{Action, LevelSpec};
use crate::control::Command;
use crate::plant::Inputs;

pub const SPEC: LevelSpec = LevelSpec {
    name: "wrench",
    numbers: "U1 N, U2, U3, U4 N·m",
    command: |[a, b, c, d]| Command::Inputs(Inputs::new(a, b, c, d)),
    numbers_of: |command| match command {
        Command::Inputs(inputs) => Some(inputs.as_array()),
        _ => None,
    },
    action: Action::Wrench,
    tracked: false,
};
