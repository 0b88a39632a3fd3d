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
    /// The simulated time, s, and lateness, s, of the latest miss not yet reported.
    latest_miss: (f64, f64),
    last_miss_report: f64,
    thinned: Option<Thinned>,
    last_thinning_report: f64,
}

impl Notices {
    pub fn new() -> Self {
        Self {
            misses: 0,
            latest_miss: (0.0, 0.0),
            last_miss_report: f64::NEG_INFINITY,
            thinned: None,
            last_thinning_report: f64::NEG_INFINITY,
        }
    }

    /// A step's release at `sim_time`, s (`None`: the end of the run, when whatever is left is
    /// due): the simulated time and text to log, if a report is due.
    pub fn release(&mut self, release: Option<(f64, Release)>) -> Option<(f64, String)> {
        if let Some((sim_time, release)) = release {
            if release.missed {
                self.misses += 1;
                self.latest_miss = (sim_time, release.lateness);
            }
            if sim_time - self.last_miss_report < REPORT_PERIOD {
                return None;
            }
        }
        if self.misses == 0 {
            return None;
        }
        let (time, lateness) = self.latest_miss;
        let text = format!(
            "{} real-time deadline(s) missed (the last {:.0} µs late): the run fell behind the wall clock",
            self.misses,
            lateness * 1e6
        );
        (self.misses, self.last_miss_report) = (0, time);
        Some((time, text))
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

#[cfg(test)]
mod tests {
    use super::*;

    fn release(missed: bool, lateness: f64) -> Release {
        Release {
            lateness,
            period_error: 0.0,
            missed,
        }
    }

    #[test]
    fn misses_after_the_last_report_are_reported_at_the_end_of_the_run() {
        let mut notices = Notices::new();
        let first = notices.release(Some((0.0, release(true, 2e-3))));
        assert!(first.unwrap().1.starts_with("1 real-time"));
        assert_eq!(notices.release(Some((0.5, release(true, 3e-3)))), None);
        assert_eq!(notices.release(Some((0.6, release(false, 0.0)))), None);
        let (time, text) = notices.release(None).unwrap();
        assert_eq!(time, 0.5, "logged when the latest miss happened");
        assert!(
            text.starts_with("1 real-time deadline(s) missed (the last 3000 µs late)"),
            "{text}"
        );
        assert_eq!(notices.release(None), None, "nothing is reported twice");
    }
}
