//! quadviz: a real-time visualising quadrotor simulator that compares finite-time sliding mode
//! control (SMC) with SMC plus a barrier Lyapunov function (SMC-BLF) for output-constrained
//! altitude and attitude tracking, and records everything to Rerun.
//!
//! Data flows one way: a [`scenario::Scenario`] (validated TOML) sets up a
//! [`sim::Simulation`]; the simulation thread ([`sim::spawn`]) streams [`sim::Frame`]s over a
//! bounded channel to the [`record::Recorder`], which writes them to Rerun in columns; the
//! [`metrics::Metrics`] accumulate alongside and become the summary table.
//!
//! The simulation core knows nothing of Rerun, and the recorder nothing of control laws.

pub mod channel;
pub mod control;
pub mod disturbance;
pub mod integrate;
pub mod metrics;
pub mod model;
pub mod record;
pub mod reference;
pub mod scenario;
pub mod session;
pub mod sim;
