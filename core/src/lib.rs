//! quadviz's simulation core: everything a run needs except its recording. It knows no Rerun,
//! Parquet or command line, so that the physics builds and tests in seconds, and a campaign, a
//! Python package or your own program can fly it.
//!
//! Data flows one way: a [`scenario::Scenario`] (validated TOML) sets up a
//! [`sim::Simulation`], which produces [`sim::Frame`]s and knows nothing of who reads them; a
//! [`summary::SummaryBuilder`] fed every frame finishes into the [`summary::Summary`] table.
//!
//! The layers, each importing only those before it: `channel` → `model`, `integrate`,
//! `reference`, `disturbance`, `motors`, `sensors` → `control` → `constraint` → `scenario` →
//! `sim` → `summary`.

pub mod channel;
pub mod constraint;
pub mod control;
pub mod disturbance;
pub mod integrate;
pub mod model;
pub mod motors;
pub mod reference;
pub mod scenario;
pub mod sensors;
pub mod sim;
pub mod summary;

/// Simulate `scenario` to its end on this thread, unpaced and unrecorded, and summarise it.
pub fn simulate(scenario: &scenario::Scenario) -> summary::Summary {
    let mut summary = summary::SummaryBuilder::new(scenario);
    sim::Simulation::new(scenario).run_to_end(|frame| summary.observe(frame));
    summary.finish(false)
}
