//! The `quadviz` command: parse arguments, validate the scenario, run, report. All the work is in
//! the library; this file maps it to a command line and to exit codes.

use std::net::{TcpStream, ToSocketAddrs};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Duration;

use anyhow::Context as _;
use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};
use signal_hook::consts::{SIGINT, SIGTERM};

use quadviz::record::blueprint;
use quadviz::scenario::Scenario;
use quadviz::session::{self, RunOptions};
use quadviz::sim::Pacing;
use rerun::sink::SinkFlushError;

/// Exit code for a scenario or command line that is not valid.
const EXIT_BAD_INPUT: u8 = 2;
/// Exit code for a failure while running (I/O, recording).
const EXIT_FAILURE: u8 = 1;

#[derive(Parser)]
#[command(
    name = "quadviz",
    version,
    about = "Simulate a quadrotor under finite-time SMC and SMC-BLF and record it to Rerun",
    long_about = "Simulate a quadrotor under finite-time sliding mode control (SMC) and SMC with a \
barrier Lyapunov function (SMC-BLF), at 1 kHz, and stream poses, constraint bands, sliding \
variables and inputs to Rerun.\n\n\
Examples:\n  quadviz scenarios/paper.toml --save paper.rrd   # headless: record to a file\n  \
quadviz scenarios/paper.toml                     # live, in a spawned Rerun viewer\n  \
quadviz check scenarios/paper.toml               # validate only\n\n\
Exit codes: 0 success, 1 run failure, 2 invalid scenario or arguments, 130/143 stopped by SIGINT/SIGTERM \
(the recording of what ran is kept and valid).",
    args_conflicts_with_subcommands = true,
    subcommand_negates_reqs = true
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
    #[command(flatten)]
    run: RunArgs,
}

#[derive(Subcommand)]
enum Command {
    /// Validate a scenario file without running it.
    Check {
        /// Scenario file (TOML).
        scenario: PathBuf,
    },
}

#[derive(clap::Args)]
struct RunArgs {
    /// Scenario file (TOML). Every field is documented in scenarios/reference.toml.
    #[arg(required = true)]
    scenario: Option<PathBuf>,

    #[command(flatten)]
    rerun: rerun::clap::RerunArgs,

    /// Pace the run in real time (the default when a viewer watches live: --spawn, --connect).
    #[arg(long, conflicts_with_all = ["speed", "fast"])]
    realtime: bool,

    /// Pace the run at X simulated seconds per wall second, 0.001 to 1000 (e.g. 0.25 for slow motion).
    #[arg(long, value_name = "X", conflicts_with = "fast")]
    speed: Option<f64>,

    /// Run as fast as possible (the default when saving with --save or --stdout).
    #[arg(long)]
    fast: bool,

    /// Also write the summary table's numbers as JSON to this file.
    #[arg(long, value_name = "FILE.json")]
    summary: Option<PathBuf>,

    /// Print only warnings and errors, not the summary table.
    #[arg(long, short)]
    quiet: bool,
}

fn main() -> ExitCode {
    // First thing, so that a signal at any moment stops the run cleanly instead of killing it.
    let signals = match Signals::install() {
        Ok(signals) => signals,
        Err(e) => {
            eprintln!("quadviz: installing signal handlers: {e}");
            return ExitCode::from(EXIT_FAILURE);
        }
    };
    let matches = Cli::command().get_matches();
    let cli = match Cli::from_arg_matches(&matches) {
        Ok(cli) => cli,
        Err(e) => e.exit(),
    };
    if let Some(Command::Check { scenario }) = &cli.command {
        return match Scenario::load(scenario) {
            Ok(s) => {
                for warning in &s.warnings {
                    eprintln!("warning: {warning}");
                }
                println!(
                    "{}: ok ({} steps of {} s, {} controller(s): {})",
                    scenario.display(),
                    s.steps,
                    s.dt,
                    s.controllers.len(),
                    s.controllers
                        .iter()
                        .map(|c| c.name.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                );
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("{e}");
                ExitCode::from(EXIT_BAD_INPUT)
            }
        };
    }
    let args = cli.run;
    let Some(path) = args.scenario.as_deref() else {
        eprintln!("quadviz: a scenario file is needed (see quadviz --help)");
        return ExitCode::from(EXIT_BAD_INPUT);
    };
    let scenario = match Scenario::load(path) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("{e}");
            return ExitCode::from(EXIT_BAD_INPUT);
        }
    };
    for warning in &scenario.warnings {
        eprintln!("warning: {warning}");
    }
    let sink = Sink::from_matches(&matches);
    if let Some(speed) = args.speed
        && !(1e-3..=1e3).contains(&speed)
    {
        eprintln!("quadviz: --speed is simulated seconds per wall second and must be in [0.001, 1000], got {speed}");
        return ExitCode::from(EXIT_BAD_INPUT);
    }
    let explicit_pacing = args.realtime || args.speed.is_some();
    let pacing = match (args.fast, args.realtime, args.speed) {
        (true, _, _) => Pacing::AsFastAsPossible,
        (_, true, _) => Pacing::RealTime { speed: 1.0 },
        (_, _, Some(speed)) => Pacing::RealTime { speed },
        _ if sink.is_live() => Pacing::RealTime { speed: 1.0 },
        _ => Pacing::AsFastAsPossible,
    };
    match run(&scenario, &args, &sink, pacing, explicit_pacing, &signals) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("quadviz: {e:#}");
            if let Sink::File(path) = &sink
                && path.is_file()
                && std::fs::remove_file(path).is_ok()
            {
                eprintln!("quadviz: removed the incomplete {}", path.display());
            }
            ExitCode::from(EXIT_FAILURE)
        }
    }
}

/// Where the recording goes, as the flattened Rerun arguments chose.
enum Sink {
    File(PathBuf),
    Stdout,
    /// A viewer watching live: at a URL (--connect), or spawned (--spawn, the default).
    Live {
        connect: Option<String>,
    },
}

impl Sink {
    fn from_matches(matches: &clap::ArgMatches) -> Self {
        if matches.get_flag("stdout") {
            Sink::Stdout
        } else if let Some(path) = matches.get_one::<PathBuf>("save") {
            Sink::File(path.clone())
        } else {
            let given = matches
                .value_source("connect")
                .is_some_and(|s| s == clap::parser::ValueSource::CommandLine);
            Sink::Live {
                connect: given.then(|| {
                    matches
                        .get_one::<String>("connect")
                        .cloned()
                        .unwrap_or_else(|| rerun::DEFAULT_CONNECT_URL.to_owned())
                }),
            }
        }
    }

    fn is_live(&self) -> bool {
        matches!(self, Sink::Live { .. })
    }
}

/// True where a viewer window can open.
fn has_display() -> bool {
    cfg!(not(target_os = "linux"))
        || std::env::var_os("DISPLAY").is_some_and(|d| !d.is_empty())
        || std::env::var_os("WAYLAND_DISPLAY").is_some_and(|d| !d.is_empty())
}

/// What SIGINT and SIGTERM do: the first stops the run at the next step (so the stream is
/// dropped properly and an .rrd gets its footer); a second ends the process at once.
struct Signals {
    /// Set by either signal; the simulation thread polls it.
    stop: Arc<AtomicBool>,
    /// The number of the first signal received, 0 if none.
    received: Arc<AtomicUsize>,
}

impl Signals {
    fn install() -> std::io::Result<Self> {
        let stop = Arc::new(AtomicBool::new(false));
        let received = Arc::new(AtomicUsize::new(0));
        for sig in [SIGINT, SIGTERM] {
            // Order matters: the shutdown fires only once `stop` was set by an earlier signal.
            signal_hook::flag::register_conditional_shutdown(sig, 128 + sig, stop.clone())?;
            signal_hook::flag::register(sig, stop.clone())?;
            signal_hook::flag::register_usize(sig, received.clone(), sig as usize)?;
        }
        Ok(Self { stop, received })
    }

    fn exit_code(&self) -> ExitCode {
        match self.received.load(Ordering::SeqCst) {
            0 => ExitCode::SUCCESS,
            sig => ExitCode::from(128 + sig as u8),
        }
    }
}

/// How long a live viewer may take to accept what was sent before the run gives up on it.
const VIEWER_TIMEOUT: Duration = Duration::from_secs(5);

/// Fail fast, with a clear message, when nothing listens at a `--connect` URL: the gRPC sink
/// would otherwise buffer the whole run for a viewer that never comes.
fn check_viewer_listens(url: &str) -> anyhow::Result<()> {
    let authority = url.split_once("://").map_or(url, |(_, rest)| rest);
    let authority = authority.split('/').next().unwrap_or(authority);
    let address = if authority.contains(':') {
        authority.to_owned()
    } else {
        format!("{authority}:9876")
    };
    let reachable = address
        .to_socket_addrs()
        .ok()
        .and_then(|mut addrs| addrs.find_map(|a| TcpStream::connect_timeout(&a, Duration::from_secs(1)).ok()));
    anyhow::ensure!(
        reachable.is_some(),
        "no Rerun viewer is listening at {url}: start one (`rerun`), or record headless with --save FILE.rrd"
    );
    Ok(())
}

fn run(
    scenario: &Scenario,
    args: &RunArgs,
    sink: &Sink,
    pacing: Pacing,
    explicit_pacing: bool,
    signals: &Signals,
) -> anyhow::Result<ExitCode> {
    if let Sink::Live { connect: Some(url) } = sink {
        check_viewer_listens(url)?;
    }
    let spawn = matches!(sink, Sink::Live { connect: None });
    let rec = if spawn && !has_display() {
        eprintln!(
            "quadviz: no display, so no viewer can be spawned: running without a recording. \
             Record headless with --save FILE.rrd, or stream to a viewer with --connect URL."
        );
        None
    } else {
        match args
            .rerun
            .init_with_blueprint("quadviz", blueprint(matches!(pacing, Pacing::RealTime { .. })))
        {
            Ok((rec, _guard)) => Some(rec),
            Err(e) if spawn => {
                eprintln!(
                    "quadviz: could not start the Rerun viewer ({e:#}): running without a recording. \
                     Install the viewer with `pip install rerun-sdk==0.36.3`, or record with --save FILE.rrd."
                );
                None
            }
            Err(e) => {
                let target = match sink {
                    Sink::File(path) => path.display().to_string(),
                    Sink::Stdout => "standard output".to_owned(),
                    Sink::Live { connect } => connect.clone().unwrap_or_else(|| "a spawned viewer".to_owned()),
                };
                anyhow::bail!("cannot write the recording to {target}: {}", e.root_cause());
            }
        }
    };
    if let Some(rec) = &rec {
        rec.send_recording_name(scenario.name.clone()).ok();
    }
    // Nobody watches a run without a recording: do not make them wait for it in real time.
    let pacing = if rec.is_none() && !explicit_pacing {
        Pacing::AsFastAsPossible
    } else {
        pacing
    };
    let mut options = RunOptions::new(pacing);
    options.stop = signals.stop.clone();
    options.check_sink = !sink.is_live();
    let (report, rec) = session::run(scenario, rec, &options)?;
    if let Some(rec) = rec {
        match rec.flush_with_timeout(VIEWER_TIMEOUT) {
            Err(SinkFlushError::Timeout) if sink.is_live() => {
                anyhow::bail!(
                    "the viewer did not take the recording within {} s",
                    VIEWER_TIMEOUT.as_secs()
                )
            }
            result => result.map_err(|e| anyhow::anyhow!("writing the recording failed: {e}"))?,
        }
        drop(rec); // writes the .rrd footer
    }
    if !args.quiet {
        let text = format!(
            "{}{} frames in {:.3} s wall{}",
            report.metrics.table(),
            report.frames,
            report.wall_time,
            match pacing {
                Pacing::AsFastAsPossible => String::new(),
                Pacing::RealTime { .. } => format!(
                    "; real-time pacing: {} missed deadlines in {} steps, step-period error p50 {:.0} µs, p99 {:.0} µs, max {:.0} µs",
                    report.pacing.missed_deadlines,
                    report.pacing.steps,
                    report.pacing.p50_period_error * 1e6,
                    report.pacing.p99_period_error * 1e6,
                    report.pacing.max_period_error * 1e6
                ),
            }
        );
        // With --stdout the recording itself is on standard output.
        if matches!(sink, Sink::Stdout) {
            eprintln!("{text}");
        } else {
            println!("{text}");
        }
    }
    if let Some(summary) = &args.summary
        && let Err(e) = write_summary(summary, &report)
    {
        // The recording is complete: report the failure without touching it.
        eprintln!("quadviz: {e:#}");
        return Ok(ExitCode::from(EXIT_FAILURE));
    }
    Ok(signals.exit_code())
}

fn write_summary(path: &Path, report: &session::RunReport) -> anyhow::Result<()> {
    let json = serde_json::to_string_pretty(report).context("encoding the summary")?;
    std::fs::write(path, json + "\n").with_context(|| format!("writing the summary to {}", path.display()))
}
