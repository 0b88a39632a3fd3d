//! Warnings for the events log that could come at every step (missed deadlines, frames a live
//! viewer was not sent): gathered, and reported at most once a second of simulated time, so that
//! a run that keeps falling behind does not flood the log.

use super::live::Thinned;
use crate::sim::Release;

/// Simulated time between two reports of the same kind, s.
const REPORT_PERIOD: f64 = 1.0;

/// What has not been reported yet, and when each kind last was.
pub(super) struct Notices {
    misses: u64,
    last_miss_report: f64,
    thinned: Option<Thinned>,
    last_thinning_report: f64,
}

impl Notices {
    pub fn new() -> Self {
        Self {
            misses: 0,
            last_miss_report: f64::NEG_INFINITY,
            thinned: None,
            last_thinning_report: f64::NEG_INFINITY,
        }
    }

    /// A step's release at `sim_time`, s: the text to log, if a report is due.
    pub fn release(&mut self, sim_time: f64, release: Release) -> Option<String> {
        self.misses += u64::from(release.missed);
        if self.misses == 0 || sim_time - self.last_miss_report < REPORT_PERIOD {
            return None;
        }
        let text = format!(
            "{} real-time deadline(s) missed (the last {:.0} µs late): the run fell behind the wall clock",
            self.misses,
            release.lateness * 1e6
        );
        (self.misses, self.last_miss_report) = (0, sim_time);
        Some(text)
    }

    /// Frames a live viewer was not sent (`None`: nothing new, at the end of the run, when
    /// whatever is left is due): the simulated time and text to log, if a report is due.
    pub fn thinned(&mut self, thinned: Option<Thinned>) -> Option<(f64, String)> {
        let last = thinned.is_none();
        if let Some(later) = thinned {
            self.thinned = Some(self.thinned.map_or(later, |earlier| earlier.merge(later)));
        }
        let gathered = self.thinned?;
        if !last && gathered.to - self.last_thinning_report < REPORT_PERIOD {
            return None;
        }
        let text = format!(
            "the viewer fell behind: {} frame(s) between t = {:.3} s and {:.3} s were not sent to it \
             (the simulation kept its pace; the summary and any --save file are not thinned)",
            gathered.frames, gathered.from, gathered.to
        );
        (self.thinned, self.last_thinning_report) = (None, gathered.to);
        Some((gathered.to, text))
    }
}
