//! quadviz's simulation core: everything a run needs except its recording. It knows no Rerun,
//! Parquet or command line, so that the physics builds and tests in seconds, and a campaign, a
//! Python package or your own program can fly it.
//!
//! Data flows one way: a [`scenario::Scenario`] (validated TOML) sets up a
//! [`sim::Simulation`], which produces [`sim::Frame`]s and knows nothing of who reads them; a
//! [`summary::SummaryBuilder`] fed every frame finishes into the [`summary::Summary`] table. A
//! simulation is the one-lane case of the stepper (`sim::step`) that steps a campaign's runs W at a
//! time ([`runs::simulate_all`]).
//!
//! The layers, each importing only those before it (a test holds the code to this line):
//! `lanes` (arithmetic over SIMD lanes), `numbers` (numbers in messages) → `channel` → `integrate`, `reference`, `motors` →
//! `plant`, `disturbance`, `trajectory` → `sensors` → `control` → `constraint` → `scenario` →
//! `sim` → `summary` → `runs` (a campaign's runs, summarised in lanes).

//! # Glossary
//!
//! One word for one thing, here, in the recording and in the files:
//!
//! - **channel**: one controlled output, roll φ, pitch θ, yaw ψ (rad) or altitude z (m), with its
//!   input (U2, U3, U4 in N·m, U1 in N) ([`channel::Channel`]).
//! - **controller**: one entry of a scenario (`[[controllers]]`, or
//!   [`scenario::Scenario::add_controller`]): a named [`control::Controller`] flying its own copy of
//!   the plant. `Frame::controllers`, `Summary::controllers` and the campaign rows' `controller`
//!   column each hold one per controller, in scenario order.
//! - **law**: what a controller computes, by its short name (`smc`, `smc-blf`, `pid`):
//!   [`control::Controller::law`].
//! - **plant**: the simulated vehicle, the 12-state model of eq. 12 ([`plant`]).
//! - **vehicle**: one controller's copy of the plant in a run, with its rotors and sensors
//!   (`sim::FlyingVehicle`), and its part of each frame ([`sim::VehicleFrame`], in
//!   `Frame::controllers`, one per controller). [`plant::Vehicle`] is a vehicle's description,
//!   a scenario's `[vehicle]` table or a preset.
//! - **model**: only ever a controller's belief about the vehicle ([`control::Observation::model`],
//!   a scenario's `model` override), which may differ from the plant.
//! - **sensors**: what stands between the plant's state and what a controller sees
//!   ([`sensors::Sensors`]).
//! - **signal**: a per-channel value a controller declares and records, such as σ or V
//!   ([`control::Signal`]).
//! - **corridor**: a channel's bounds y_lo ≤ y ≤ y_hi and the barrier on its error at one instant
//!   ([`control::Corridor`]).
//! - **chattering**: the total variation of a channel's input per second of run, TV(u)/s. The
//!   summary's JSON calls it `chattering` (and `steady_chattering` over the steady window), its
//!   table `TV(u)/s`, a campaign's summary `tv_median` (its median over the runs). The keys stay
//!   as they are, for the programs that read them.
//! - **metrics**: the `--summary` JSON's name for the run's [`summary::Summary`] (a stable key).
//! - **run**: one simulation of a scenario (every controller, lockstep); a campaign has many
//!   ([`runs`] steps them W at a time). A Gymnasium environment's run is an episode.
//! - **lane**: one run's place in the stepper, which steps W runs at once in SIMD lanes (W = 1 for
//!   a run alone; 4 or 8 for a campaign's) with the same numbers in every lane
//!   ([`lanes::Lanes`]).
//! - **sample**: a control sample, a step at which the controllers compute a command (every
//!   `control_every` steps).
//! - **frame**: everything that happened at one step of a run ([`sim::Frame`]); a **block** is
//!   frames handed over together ([`sim::FrameStream`]).

pub mod channel;
pub mod constraint;
pub mod control;
pub mod disturbance;
pub mod integrate;
pub mod lanes;
pub mod motors;
pub mod numbers;
pub mod plant;
pub mod reference;
pub mod runs;
pub mod scenario;
pub mod sensors;
pub mod sim;
pub mod summary;
pub mod trajectory;

/// Simulate `scenario` to its end on this thread, unpaced and unrecorded, and summarise it.
pub fn simulate(scenario: &scenario::Scenario) -> summary::Summary {
    let mut summary = summary::SummaryBuilder::new(scenario);
    sim::Simulation::new(scenario).run_to_end(|frame| summary.observe(frame));
    summary.finish(false)
}
