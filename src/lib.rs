//! quadviz: a real-time visualising quadrotor simulator that compares finite-time sliding mode
//! control (SMC) with SMC plus a barrier Lyapunov function (SMC-BLF) for output-constrained
//! altitude and attitude tracking, and records everything to Rerun.
//!
//! Data flows one way: a [`scenario::Scenario`] (validated TOML) sets up a
//! [`sim::Simulation`], which produces [`sim::Frame`]s and knows nothing of who reads them. The
//! driver, the simulation thread and [`session`], hands each frame to the consumers: the
//! [`record::Recorder`], which writes them to Rerun in columns, and the
//! [`summary::SummaryBuilder`], which finishes into the [`summary::Summary`] table. The command
//! line is resolved into a plan in [`cli`]; the binary only maps its outcome to an exit code.
//!
//! The layers, each importing only those before it: `channel` → `plant`, `integrate`,
//! `reference`, `trajectory`, `disturbance`, `motors`, `sensors` → `control` → `constraint` → `scenario` →
//! `sim` → `summary`, `record` → `session` → `campaign` → `cli`; `output` (how every file is
//! written without destroying what was there) imports none of them. A [`campaign`] runs many
//! scenarios made from one, headless, on every core, into Parquet rows and a summary of them.

pub mod campaign;
pub mod cli;
pub mod output;
pub mod record;
pub mod session;

// The simulation core, re-exported.
pub use quadviz_core::{
    channel, constraint, control, disturbance, integrate, motors, plant, reference, runs, scenario, sensors, sim,
    simulate, summary, trajectory,
};

/// The README's examples, compiled and run as doctests.
#[doc = include_str!("../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;
