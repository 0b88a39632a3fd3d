//! What the arguments mean together: which sink, which pacing, which outputs. The one place the
//! pacing policy lives.

use std::path::PathBuf;
use std::str::FromStr;

use rerun::external::re_uri::ProxyUri;

use super::args::{Cli, Command, RunArgs, SinkArgs};
use super::campaign::{CampaignPlan, MergePlan};
use crate::sim::Pacing;

/// What the command line asks for.
#[derive(Debug, Clone, PartialEq)]
pub enum Plan {
    /// Validate a scenario and say so.
    Check { scenario: PathBuf },
    /// Run a scenario.
    Run(RunPlan),
    /// Run a campaign, or this process's shard of it.
    Campaign(CampaignPlan),
    /// Merge shard results.
    Merge(MergePlan),
}

/// A run, resolved.
#[derive(Debug, Clone, PartialEq)]
pub struct RunPlan {
    pub scenario: PathBuf,
    pub sink: Sink,
    /// Pacing asked for on the command line; otherwise [`RunPlan::pacing`] decides.
    pub explicit_pacing: Option<Pacing>,
    /// Where to write the summary as JSON.
    pub summary: Option<PathBuf>,
    /// Print no summary table.
    pub quiet: bool,
}

/// Where the recording goes.
#[derive(Debug, Clone, PartialEq)]
pub enum Sink {
    /// An .rrd file.
    File(PathBuf),
    /// Standard output (the recording itself; the table then goes to stderr).
    Stdout,
    /// A viewer already running at this URL.
    Connect(ProxyUri),
    /// A viewer that quadviz starts.
    Spawn,
}

impl Sink {
    /// Whether someone watches the run as it happens.
    pub fn is_live(&self) -> bool {
        matches!(self, Sink::Connect(_) | Sink::Spawn)
    }

    /// The sink, for messages.
    pub fn describe(&self) -> String {
        match self {
            Sink::File(path) => path.display().to_string(),
            Sink::Stdout => "standard output".to_owned(),
            Sink::Connect(url) => url.to_string(),
            Sink::Spawn => "a spawned viewer".to_owned(),
        }
    }
}

impl Cli {
    /// Resolve the arguments, and for a campaign's shard the environment, into what to do; or
    /// say why they make no sense together.
    pub fn plan(self) -> Result<Plan, String> {
        match (self.command, self.run) {
            (Some(Command::Check { scenario }), _) => Ok(Plan::Check { scenario }),
            (Some(Command::Campaign(args)), _) => (*args).plan(|name| std::env::var(name).ok()),
            (None, run) => Ok(Plan::Run(run.plan())),
        }
    }
}

impl RunArgs {
    fn plan(self) -> RunPlan {
        let explicit_pacing = match (self.fast, self.realtime, self.speed) {
            (true, _, _) => Some(Pacing::AsFastAsPossible),
            (_, true, _) => Some(Pacing::RealTime { speed: 1.0 }),
            (_, _, Some(speed)) => Some(Pacing::RealTime { speed }),
            _ => None,
        };
        RunPlan {
            // clap requires the scenario whenever there is no subcommand.
            scenario: self.scenario.unwrap_or_default(),
            sink: self.sink.sink(),
            explicit_pacing,
            summary: self.summary,
            quiet: self.quiet,
        }
    }
}

impl SinkArgs {
    fn sink(self) -> Sink {
        if self.stdout {
            Sink::Stdout
        } else if let Some(path) = self.save {
            Sink::File(path)
        } else if let Some(url) = self.connect {
            Sink::Connect(url.unwrap_or_else(default_viewer_url))
        } else {
            Sink::Spawn
        }
    }
}

/// Rerun's default viewer address, rerun+http://127.0.0.1:9876/proxy.
fn default_viewer_url() -> ProxyUri {
    // A constant of the rerun crate, in the form its own parser reads.
    ProxyUri::from_str(rerun::DEFAULT_CONNECT_URL).unwrap_or_else(|e| unreachable!("rerun's default URL: {e}"))
}

impl RunPlan {
    /// How fast the run goes: as asked; otherwise in real time when a viewer watches live, and as
    /// fast as possible when saving or when there is no recording at all (nobody would be
    /// watching).
    pub fn pacing(&self, recording: bool) -> Pacing {
        match self.explicit_pacing {
            Some(pacing) => pacing,
            None if recording && self.sink.is_live() => Pacing::RealTime { speed: 1.0 },
            None => Pacing::AsFastAsPossible,
        }
    }
}

#[cfg(test)]
mod tests {
    use clap::Parser;

    use super::*;

    fn plan(args: &[&str]) -> Plan {
        Cli::try_parse_from(std::iter::once("quadviz").chain(args.iter().copied()))
            .unwrap_or_else(|e| panic!("{args:?}: {e}"))
            .plan()
            .unwrap_or_else(|e| panic!("{args:?}: {e}"))
    }

    fn run(args: &[&str]) -> RunPlan {
        match plan(args) {
            Plan::Run(run) => run,
            other => panic!("{args:?} gave {other:?}"),
        }
    }

    const REAL_TIME: Pacing = Pacing::RealTime { speed: 1.0 };
    const FAST: Pacing = Pacing::AsFastAsPossible;

    #[test]
    fn the_sink_follows_rerun_precedence() {
        assert_eq!(run(&["s.toml"]).sink, Sink::Spawn);
        assert_eq!(run(&["s.toml", "--spawn"]).sink, Sink::Spawn);
        assert_eq!(run(&["s.toml", "--save", "a.rrd"]).sink, Sink::File("a.rrd".into()));
        assert_eq!(run(&["s.toml", "--stdout", "--save", "a.rrd"]).sink, Sink::Stdout);
        assert_eq!(
            run(&["s.toml", "--save", "a.rrd", "--connect"]).sink,
            Sink::File("a.rrd".into())
        );
        let Sink::Connect(url) = run(&["s.toml", "--connect"]).sink else {
            panic!("--connect alone connects")
        };
        assert_eq!(
            (url.origin.host.to_string(), url.origin.port),
            ("127.0.0.1".into(), 9876)
        );
        let Sink::Connect(url) = run(&["s.toml", "--connect", "rerun+http://lab:9000/proxy"]).sink else {
            panic!("--connect URL connects")
        };
        assert_eq!((url.origin.host.to_string(), url.origin.port), ("lab".into(), 9000));
    }

    #[test]
    fn live_viewers_go_in_real_time_and_files_as_fast_as_possible() {
        assert_eq!(run(&["s.toml"]).pacing(true), REAL_TIME);
        assert_eq!(run(&["s.toml", "--connect"]).pacing(true), REAL_TIME);
        assert_eq!(run(&["s.toml", "--save", "a.rrd"]).pacing(true), FAST);
        assert_eq!(run(&["s.toml", "--stdout"]).pacing(true), FAST);
    }

    #[test]
    fn explicit_pacing_wins_either_way() {
        assert_eq!(run(&["s.toml", "--fast"]).pacing(true), FAST);
        assert_eq!(
            run(&["s.toml", "--save", "a.rrd", "--realtime"]).pacing(true),
            REAL_TIME
        );
        assert_eq!(
            run(&["s.toml", "--save", "a.rrd", "--speed", "0.25"]).pacing(true),
            Pacing::RealTime { speed: 0.25 }
        );
        // Asked for, real time holds even with nobody watching.
        assert_eq!(run(&["s.toml", "--realtime"]).pacing(false), REAL_TIME);
    }

    #[test]
    fn a_run_without_a_recording_does_not_wait_for_nobody() {
        assert_eq!(run(&["s.toml"]).pacing(false), FAST);
    }

    #[test]
    fn outputs_and_the_check_subcommand() {
        let plan_ = run(&["s.toml", "--summary", "out.json", "-q"]);
        assert_eq!((plan_.summary, plan_.quiet), (Some("out.json".into()), true));
        assert_eq!(
            plan(&["check", "s.toml"]),
            Plan::Check {
                scenario: "s.toml".into()
            }
        );
    }

    #[test]
    fn contradictions_and_bad_values_are_usage_errors() {
        for args in [
            &["s.toml", "--fast", "--realtime"][..],
            &["s.toml", "--speed", "2", "--fast"],
            &["s.toml", "--speed", "0"],
            &["s.toml", "--connect", "not a url"],
            &[],
        ] {
            let e = Cli::try_parse_from(std::iter::once("quadviz").chain(args.iter().copied())).unwrap_err();
            assert_eq!(e.exit_code(), 2, "{args:?}: {e}");
        }
    }
}
