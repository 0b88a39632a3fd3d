//! The command line: arguments as clap parses them ([`args`]), resolved into a [`Plan`] that says
//! what to do ([`plan`]), carried out by [`execute`]. The binary only maps the outcome to an exit
//! code.

/// `println!` for what quadviz prints on standard output: a reader that went away (`| head`)
/// ends nothing but the printing (`println!` would panic, and the run's files would not be
/// written).
macro_rules! say {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout().lock(), $($arg)*);
    }};
}

mod args;
mod campaign;
mod campaign_plan;
mod execute;
mod failure;
mod plan;
mod serve;
mod signals;
mod size;

pub use args::{CampaignArgs, CampaignCommand, Cli, Command, DEFAULT_GRPC_PORT, DEFAULT_WEB_PORT, RunArgs, SinkArgs};
pub use campaign::run_campaign;
pub use campaign_plan::{CampaignPlan, MergePlan};
pub use execute::{execute, run_scenario};
pub use failure::Failure;
pub use plan::{Complete, Live, Plan, RunPlan, Serve, Sinks};
pub use serve::ServedViewer;
pub use signals::Signals;
