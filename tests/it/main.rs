//! quadviz's integration tests, in one binary so that the suite links Rerun once.

mod common;
#[path = "../support/fuzz.rs"]
mod fuzz;
#[path = "../support/golden.rs"]
mod golden;

mod campaign_controllers;
mod campaign_distributions;
mod campaign_fuzz;
mod campaign_golden;
mod campaign_lanes;
mod campaigns;
mod custom_controller;
mod deploy;
mod doc_paths;
mod end_to_end;
mod faults;
mod figures;
mod flags;
mod flags_live;
mod floor;
mod hostile_inputs;
mod hostile_pass;
mod layout;
mod live;
mod merge;
mod never_destroy;
mod option_errors;
mod options;
mod python;
mod recorded_values;
mod safety_filter;
mod scenario_errors;
mod serve;
mod signals;
mod slurm;
mod structure;
mod trajectories;
