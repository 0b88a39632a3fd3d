//! The `quadviz` command: the library resolves the command line into a plan and carries it out;
//! this file only maps the outcome to an exit code.

use std::process::ExitCode;

use clap::Parser;

use quadviz::cli::{Cli, Signals, execute};

fn main() -> ExitCode {
    // First thing, so that a signal at any moment stops the run cleanly instead of killing it.
    let signals = match Signals::install() {
        Ok(signals) => signals,
        Err(e) => {
            eprintln!("quadviz: installing signal handlers: {e}");
            return ExitCode::FAILURE;
        }
    };
    // A usage error exits 2 with clap's message.
    let plan = match Cli::parse().plan() {
        Ok(plan) => plan,
        Err(e) => {
            eprintln!("quadviz: {e}");
            return ExitCode::from(2);
        }
    };
    let outcome = execute(plan, signals.stop.clone());
    signals.yield_to_hard_stop();
    match outcome {
        Ok(()) => signals.exit_code(),
        Err(failure) => {
            eprintln!("{failure}");
            if failure.is_stop() {
                signals.exit_code()
            } else {
                ExitCode::from(failure.exit_code())
            }
        }
    }
}
