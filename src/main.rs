//! The `quadviz` command: parse arguments, validate the scenario, run, report. All the work is in
//! the library; this file maps it to a command line and to exit codes.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use anyhow::Context as _;
use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};
use signal_hook::consts::{SIGINT, SIGTERM};

use quadviz::record::blueprint;
use quadviz::scenario::Scenario;
use quadviz::session::{self, RunOptions};
use quadviz::sim::Pacing;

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

    /// Pace the run at X simulated seconds per wall second (e.g. 0.25 for slow motion).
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
        && !(speed.is_finite() && speed > 0.0)
    {
        eprintln!("quadviz: --speed must be a positive number of simulated seconds per wall second, got {speed}");
        return ExitCode::from(EXIT_BAD_INPUT);
    }
    let pacing = match (args.fast, args.realtime, args.speed) {
        (true, _, _) => Pacing::AsFastAsPossible,
        (_, true, _) => Pacing::RealTime { speed: 1.0 },
        (_, _, Some(speed)) => Pacing::RealTime { speed },
        _ if sink.is_live() => Pacing::RealTime { speed: 1.0 },
        _ => Pacing::AsFastAsPossible,
    };
    match run(&scenario, &args, sink, pacing) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("quadviz: {e:#}");
            ExitCode::from(EXIT_FAILURE)
        }
    }
}

/// Where the recording goes, as the flattened Rerun arguments chose.
enum Sink {
    File,
    Stdout,
    /// A viewer watching live (--connect, or --spawn, the default).
    Live {
        spawn: bool,
    },
}

impl Sink {
    fn from_matches(matches: &clap::ArgMatches) -> Self {
        if matches.get_flag("stdout") {
            Sink::Stdout
        } else if matches.get_one::<PathBuf>("save").is_some() {
            Sink::File
        } else {
            Sink::Live {
                spawn: !matches.contains_id("connect") || matches.get_raw("connect").is_none(),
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

fn run(scenario: &Scenario, args: &RunArgs, sink: Sink, pacing: Pacing) -> anyhow::Result<ExitCode> {
    // Signals only raise a flag: the run stops at the next step and the stream is dropped
    // properly, so an .rrd gets its footer. A second signal ends the process at once.
    let signal = Arc::new(AtomicUsize::new(0));
    let armed = Arc::new(AtomicBool::new(false));
    for sig in [SIGINT, SIGTERM] {
        // Registration order matters: the shutdown only fires once `armed` was set by a first signal.
        signal_hook::flag::register_conditional_shutdown(sig, 128 + sig, armed.clone())
            .and_then(|_| signal_hook::flag::register(sig, armed.clone()))
            .and_then(|_| signal_hook::flag::register_usize(sig, signal.clone(), sig as usize))
            .context("installing signal handlers")?;
    }
    let rec = match sink {
        Sink::Live { spawn: true } if !has_display() => {
            eprintln!(
                "quadviz: no display, so no viewer can be spawned: running without a recording. \
                 Record headless with --save FILE.rrd, or stream to a viewer with --connect URL."
            );
            None
        }
        _ => match args
            .rerun
            .init_with_blueprint("quadviz", blueprint(matches!(pacing, Pacing::RealTime { .. })))
        {
            Ok((rec, _guard)) => Some(rec),
            Err(e) if matches!(sink, Sink::Live { spawn: true }) => {
                eprintln!(
                    "quadviz: could not start the Rerun viewer ({e:#}): running without a recording. \
                     Install the viewer with `pip install rerun-sdk==0.36.3`, or record with --save FILE.rrd."
                );
                None
            }
            Err(e) => return Err(e.context("opening the recording")),
        },
    };
    if let Some(rec) = &rec {
        rec.send_recording_name(scenario.name.clone()).ok();
    }
    let mut options = RunOptions::new(pacing);
    let stop = options.stop.clone();
    let watcher_signal = signal.clone();
    // Bridge the signal number to the run's stop flag.
    let bridge = std::thread::spawn(move || {
        while !stop.load(Ordering::SeqCst) {
            if watcher_signal.load(Ordering::SeqCst) != 0 {
                stop.store(true, Ordering::SeqCst);
                break;
            }
            std::thread::sleep(std::time::Duration::from_millis(5));
        }
    });
    options.flush_rows = quadviz::record::DEFAULT_FLUSH_ROWS;
    let result = session::run(scenario, rec, &options);
    options.stop.store(true, Ordering::SeqCst);
    bridge.join().ok();
    let (report, rec) = result?;
    if let Some(rec) = rec {
        rec.flush_blocking().context("flushing the recording")?;
        drop(rec); // writes the .rrd footer
    }
    if !args.quiet {
        print!("{}", report.metrics.table());
        println!(
            "{} frames in {:.3} s wall{}",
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
    }
    if let Some(summary) = &args.summary {
        write_summary(summary, &report)?;
    }
    let signo = signal.load(Ordering::SeqCst);
    Ok(if signo != 0 {
        ExitCode::from(128 + signo as u8)
    } else {
        ExitCode::SUCCESS
    })
}

fn write_summary(path: &Path, report: &session::RunReport) -> anyhow::Result<()> {
    let json = serde_json::to_string_pretty(report).context("encoding the summary")?;
    std::fs::write(path, json + "\n").with_context(|| format!("writing the summary to {}", path.display()))
}
