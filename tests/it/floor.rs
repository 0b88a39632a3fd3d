//! What a stalled viewer looks like, judged against this machine's own floor.
//!
//! A shared virtual machine keeps no deadline perfectly: an empty C loop at 1 kHz with
//! SCHED_FIFO misses 5–10 % of its deadlines here, late by up to 4–11 ms, and more beside a busy
//! test suite or CPU hogs. So a test never compares pacing with a fixed share or time. It
//! measures the floor, the same paced run with no viewer, just before and just after the run
//! under test, and asks whether that run carries a stall's signature: a step held back
//! [`STALL`] longer than the worse floor's worst. The pacer keeps absolute deadlines, so a
//! simulation held back by its viewer is late by as long as it was held, and the tests pause
//! their viewers for seconds.
//!
//! The count of missed deadlines is no signature. A viewer fed every stream at 1 kHz loads the
//! machine, and the run misses more deadlines than its floor, each by a few ms: 318 of 8001,
//! late by at most 12 ms, against floors of 40 and 0 (late by at most 5 ms), measured here
//! beside the rest of the suite. Nothing in that was held back.

use std::path::Path;

use quadviz::scenario::Scenario;
use quadviz::session::{self, Recordings, RunOptions};
use quadviz::sim::{Pacing, PacingStats};

use crate::common::{quadviz, read_json, run_ok};

/// How long a step must be held back, beyond the floor's worst, to count as a stall, s.
pub const STALL: f64 = 0.05;

/// The floor's pacing, measured before and after the run under test.
#[derive(Debug, Default)]
pub struct Floor {
    measured: Vec<PacingStats>,
}

impl Floor {
    /// The binary's paced run of the scenario file `scenario`, recorded to a file in `dir`, with
    /// no viewer: its pacing, added to the floor.
    pub fn measure_binary(&mut self, dir: &Path, scenario: &Path) {
        let summary = dir.join("floor.json");
        run_ok(
            quadviz()
                .arg(scenario)
                .args(["--realtime", "-q", "--save"])
                .arg(dir.join("floor.rrd"))
                .arg("--summary")
                .arg(&summary),
        );
        self.measured.push(pacing_of(&read_json(&summary)));
    }

    /// [`Floor::measure_binary`] in this process: `scenario` in real time, recorded to a file.
    pub fn measure_in_process(&mut self, dir: &Path, scenario: &Scenario) {
        let file = rerun::RecordingStreamBuilder::new("quadviz")
            .save(dir.join("floor.rrd"))
            .unwrap();
        let recordings = Recordings {
            complete: Some(file),
            live: None,
        };
        let options = RunOptions::new(Pacing::RealTime { speed: 1.0 });
        let (report, _) = session::run(scenario, recordings, &options).unwrap();
        self.measured.push(report.pacing);
    }

    /// Assert that `run` shows no stall beyond this floor.
    pub fn assert_no_stall(&self, run: &PacingStats) {
        assert!(!self.measured.is_empty(), "the floor was measured");
        let worst_lateness = self.measured.iter().map(|p| p.max_lateness).fold(0.0, f64::max);
        assert!(
            run.max_lateness < worst_lateness + STALL,
            "the viewer stalled the simulation: {run:?}\nthe same run with no viewer: {:?}",
            self.measured
        );
    }
}

/// The pacing statistics of a `--summary` file.
pub fn pacing_of(summary: &serde_json::Value) -> PacingStats {
    let pacing = &summary["pacing"];
    let seconds = |field: &str| {
        pacing[field]
            .as_f64()
            .unwrap_or_else(|| panic!("pacing.{field}: {pacing}"))
    };
    PacingStats {
        steps: pacing["steps"].as_u64().expect("pacing.steps"),
        missed_deadlines: pacing["missed_deadlines"].as_u64().expect("pacing.missed_deadlines"),
        p50_period_error: seconds("p50_period_error"),
        p99_period_error: seconds("p99_period_error"),
        max_period_error: seconds("max_period_error"),
        max_lateness: seconds("max_lateness"),
        realtime_scheduling: pacing["realtime_scheduling"]
            .as_bool()
            .expect("pacing.realtime_scheduling"),
    }
}
