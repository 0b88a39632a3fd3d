//! What the arguments mean together: which sink, which pacing, which outputs. The one place the
//! pacing policy lives.

use std::net::Ipv4Addr;
use std::path::PathBuf;
use std::str::FromStr;

use rerun::external::re_uri::ProxyUri;

use super::args::{Cli, Command, DEFAULT_MEMORY_LIMIT, RunArgs, SinkArgs, check_speed};
use super::campaign_plan::{CampaignPlan, CampaignTask, MergePlan};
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
    pub sinks: Sinks,
    /// Pacing asked for on the command line; otherwise [`RunPlan::pacing`] decides.
    pub explicit_pacing: Option<Pacing>,
    /// Where to write the summary as JSON.
    pub summary: Option<PathBuf>,
    /// Print no summary table.
    pub quiet: bool,
    /// Write a complete recording however large its estimate.
    pub large: bool,
    /// A live viewer's display rates from the command line, Hz: (scalars, poses). Otherwise the
    /// scenario's.
    pub live_rates: (Option<f64>, Option<f64>),
}

/// Where the recording goes: a complete recording, a live viewer, or both.
#[derive(Debug, Clone, PartialEq)]
pub struct Sinks {
    pub complete: Option<Complete>,
    pub live: Option<Live>,
}

/// A recording that holds every step.
#[derive(Debug, Clone, PartialEq)]
pub enum Complete {
    /// An .rrd file.
    File(PathBuf),
    /// Standard output (the recording itself; the table then goes to stderr).
    Stdout,
}

/// A viewer that watches the run as it happens.
#[derive(Debug, Clone, PartialEq)]
pub enum Live {
    /// A viewer that quadviz starts.
    Spawn,
    /// A viewer already running at this URL.
    Connect(ProxyUri),
    /// The web viewer and the recording, served by quadviz.
    Serve(Serve),
}

/// Where `--serve` listens.
#[derive(Debug, Clone, PartialEq)]
pub struct Serve {
    pub bind: Ipv4Addr,
    pub web_port: u16,
    pub grpc_port: u16,
    /// As `--server-memory-limit` gave it (already checked).
    pub memory_limit: String,
}

impl Serve {
    /// On this machine only, on these ports, keeping the default share of memory.
    pub fn local(web_port: u16, grpc_port: u16) -> Self {
        Serve {
            bind: Ipv4Addr::LOCALHOST,
            web_port,
            grpc_port,
            memory_limit: DEFAULT_MEMORY_LIMIT.to_owned(),
        }
    }
}

impl Live {
    /// A viewer running at `url`, or why `url` is not a viewer's address.
    pub fn connect(url: &str) -> Result<Live, String> {
        ProxyUri::from_str(url).map(Live::Connect).map_err(|e| {
            format!(
                "{url:?} is not a viewer's address ({e}); e.g. {}",
                rerun::DEFAULT_CONNECT_URL
            )
        })
    }
}

impl Complete {
    /// The recording's destination, for messages.
    pub fn describe(&self) -> String {
        match self {
            Complete::File(path) => path.display().to_string(),
            Complete::Stdout => "standard output".to_owned(),
        }
    }
}

impl Cli {
    /// Resolve the arguments, and for a campaign's shard the environment, into what to do; or
    /// say why they make no sense together.
    pub fn plan(self) -> Result<Plan, String> {
        match (self.command, self.run) {
            (Some(Command::Check { scenario }), _) => Ok(Plan::Check { scenario }),
            (Some(Command::Campaign(args)), _) => Ok(match (*args).plan(|name| std::env::var(name).ok())? {
                CampaignTask::Run(plan) => Plan::Campaign(plan),
                CampaignTask::Merge(plan) => Plan::Merge(plan),
            }),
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
            sinks: self.sink.sinks(),
            explicit_pacing,
            summary: self.summary,
            quiet: self.quiet,
            large: self.allow_large,
            live_rates: (self.live_scalar_rate, self.live_pose_rate),
        }
    }
}

impl SinkArgs {
    /// Rerun's precedence within each kind: --stdout over --save; --serve over --connect over
    /// --spawn. With neither kind asked for, a spawned viewer.
    fn sinks(self) -> Sinks {
        let complete = if self.stdout {
            Some(Complete::Stdout)
        } else {
            self.save.map(Complete::File)
        };
        let live = if self.serve {
            Some(Live::Serve(Serve {
                bind: self.bind,
                web_port: self.web_port,
                grpc_port: self.grpc_port,
                memory_limit: self.server_memory_limit,
            }))
        } else if let Some(url) = self.connect {
            Some(Live::Connect(url.unwrap_or_else(default_viewer_url)))
        } else if self.spawn || complete.is_none() {
            Some(Live::Spawn)
        } else {
            None
        };
        Sinks { complete, live }
    }
}

/// Rerun's default viewer address, rerun+http://127.0.0.1:9876/proxy.
fn default_viewer_url() -> ProxyUri {
    // A constant of the rerun crate, in the form its own parser reads.
    ProxyUri::from_str(rerun::DEFAULT_CONNECT_URL).unwrap_or_else(|e| unreachable!("rerun's default URL: {e}"))
}

impl RunPlan {
    /// A run of `scenario` into `sinks` for a library caller: at `speed` simulated seconds per
    /// wall second (0: as fast as possible; none: as [`RunPlan::pacing`] decides), with no
    /// summary table or file; or why `speed` is not valid.
    pub fn library(scenario: PathBuf, sinks: Sinks, speed: Option<f64>) -> Result<Self, String> {
        let explicit_pacing = match speed {
            None => None,
            Some(0.0) => Some(Pacing::AsFastAsPossible),
            Some(speed) => Some(Pacing::RealTime {
                speed: check_speed(speed).map_err(|e| format!("{e}, or 0 for as fast as possible"))?,
            }),
        };
        Ok(RunPlan {
            scenario,
            sinks,
            explicit_pacing,
            summary: None,
            quiet: true,
            large: false,
            live_rates: (None, None),
        })
    }

    /// How fast the run goes: as asked; otherwise in real time when a live viewer watches
    /// (`watched`: one was asked for and could be opened), and as fast as possible when only
    /// saving or when there is no recording at all (nobody would be watching).
    pub fn pacing(&self, watched: bool) -> Pacing {
        match self.explicit_pacing {
            Some(pacing) => pacing,
            None if watched => Pacing::RealTime { speed: 1.0 },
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

    fn file(path: &str) -> Option<Complete> {
        Some(Complete::File(path.into()))
    }

    #[test]
    fn the_sinks_follow_rerun_precedence_and_a_file_combines_with_a_live_viewer() {
        let sinks = |args: &[&str]| run(args).sinks;
        let only = |live| Sinks { complete: None, live };
        assert_eq!(sinks(&["s.toml"]), only(Some(Live::Spawn)));
        assert_eq!(sinks(&["s.toml", "--spawn"]), only(Some(Live::Spawn)));
        assert_eq!(
            sinks(&["s.toml", "--save", "a.rrd"]),
            Sinks {
                complete: file("a.rrd"),
                live: None
            }
        );
        assert_eq!(
            sinks(&["s.toml", "--stdout", "--save", "a.rrd"]).complete,
            Some(Complete::Stdout)
        );
        assert_eq!(
            sinks(&["s.toml", "--save", "a.rrd", "--spawn"]),
            Sinks {
                complete: file("a.rrd"),
                live: Some(Live::Spawn)
            }
        );
        let with_connect = sinks(&["s.toml", "--save", "a.rrd", "--connect"]);
        assert_eq!(with_connect.complete, file("a.rrd"));
        let Some(Live::Connect(url)) = with_connect.live else {
            panic!("--connect with --save connects too")
        };
        assert_eq!(
            (url.origin.host.to_string(), url.origin.port),
            ("127.0.0.1".into(), 9876)
        );
        let Some(Live::Connect(url)) = sinks(&["s.toml", "--connect", "rerun+http://lab:9000/proxy"]).live else {
            panic!("--connect URL connects")
        };
        assert_eq!((url.origin.host.to_string(), url.origin.port), ("lab".into(), 9000));
        let served = sinks(&[
            "s.toml",
            "--serve",
            "--connect",
            "--bind",
            "127.0.0.1",
            "--web-port",
            "8000",
        ]);
        assert_eq!(
            served.live,
            Some(Live::Serve(Serve {
                bind: [127, 0, 0, 1].into(),
                web_port: 8000,
                grpc_port: 9876,
                memory_limit: "25%".into()
            }))
        );
    }

    #[test]
    fn live_viewers_go_in_real_time_and_files_as_fast_as_possible() {
        let pacing = |args: &[&str]| {
            let plan = run(args);
            plan.pacing(plan.sinks.live.is_some())
        };
        assert_eq!(pacing(&["s.toml"]), REAL_TIME);
        assert_eq!(pacing(&["s.toml", "--connect"]), REAL_TIME);
        assert_eq!(pacing(&["s.toml", "--serve"]), REAL_TIME);
        assert_eq!(pacing(&["s.toml", "--save", "a.rrd", "--spawn"]), REAL_TIME);
        assert_eq!(pacing(&["s.toml", "--save", "a.rrd"]), FAST);
        assert_eq!(pacing(&["s.toml", "--stdout"]), FAST);
    }

    #[test]
    fn explicit_pacing_wins_either_way() {
        assert_eq!(run(&["s.toml", "--fast"]).pacing(true), FAST);
        assert_eq!(
            run(&["s.toml", "--save", "a.rrd", "--realtime"]).pacing(false),
            REAL_TIME
        );
        assert_eq!(
            run(&["s.toml", "--save", "a.rrd", "--speed", "0.25"]).pacing(false),
            Pacing::RealTime { speed: 0.25 }
        );
    }

    #[test]
    fn a_run_without_a_viewer_does_not_wait_for_nobody() {
        // A viewer was asked for but could not be opened (no display).
        assert_eq!(run(&["s.toml"]).pacing(false), FAST);
    }

    #[test]
    fn display_rates_from_the_command_line() {
        assert_eq!(run(&["s.toml"]).live_rates, (None, None));
        assert_eq!(
            run(&["s.toml", "--live-scalar-rate", "50", "--live-pose-rate", "10"]).live_rates,
            (Some(50.0), Some(10.0))
        );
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
            &["s.toml", "--bind", "127.0.0.1"],
            &["s.toml", "--serve", "--bind", "localhost"],
            &["s.toml", "--serve", "--server-memory-limit", "lots"],
            &["s.toml", "--live-scalar-rate", "0"],
            &["s.toml", "--live-pose-rate", "inf"],
            &[],
        ] {
            let e = Cli::try_parse_from(std::iter::once("quadviz").chain(args.iter().copied())).unwrap_err();
            assert_eq!(e.exit_code(), 2, "{args:?}: {e}");
        }
    }
}
