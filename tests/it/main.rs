//! quadviz's integration tests, in one binary so that the suite links Rerun once.

mod common;

mod campaign_golden;
mod campaigns;
mod control_laws;
mod deploy;
mod end_to_end;
mod faults;
mod figures;
mod flags;
mod flags_live;
mod golden;
mod hostile_inputs;
mod live;
mod merge;
mod never_destroy;
mod option_errors;
mod options;
mod paper_claims;
mod physics;
mod recorded_values;
mod scenario_errors;
mod scenario_fuzz;
mod serve;
mod signals;
mod slurm;
mod structure;
