//! Real-time pacing: release each step at its wall-clock deadline, sleeping most of the way and
//! spinning the last stretch, because OS sleeps overshoot by tens to hundreds of µs.

use std::time::{Duration, Instant};

use serde::Serialize;

/// How fast simulated time runs against the wall clock.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Pacing {
    /// No waiting: as fast as the machine goes (saving to a file).
    AsFastAsPossible,
    /// `speed` simulated seconds per wall second (1 = real time, for a live viewer).
    RealTime { speed: f64 },
}

/// Sleep until this close to a deadline, then spin: more than the usual sleep overshoot here
/// (~60 µs of timer slack), far less than a 1 ms period.
const SPIN_MARGIN: Duration = Duration::from_micros(250);

/// Histogram range for step-period errors: 1 µs buckets up to 50 ms.
const BUCKETS: usize = 50_000;

/// How one step's release went, in a real-time run.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Release {
    /// Wall time after the step's deadline at which it was released, s.
    pub lateness: f64,
    /// |wall period since the previous release − nominal period|, s.
    pub period_error: f64,
    /// Released more than one period late: the previous step overran its slot.
    pub missed: bool,
}

/// How well the deadlines were kept over a run.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct PacingStats {
    /// Steps released.
    pub steps: u64,
    /// Steps released more than one nominal period after their deadline.
    pub missed_deadlines: u64,
    /// Median step-period error, s (1 µs resolution).
    pub p50_period_error: f64,
    /// 99th-percentile step-period error, s (1 µs resolution).
    pub p99_period_error: f64,
    /// Worst step-period error, s.
    pub max_period_error: f64,
    /// Worst lateness of a release after its deadline, s.
    pub max_lateness: f64,
    /// Whether the simulation thread got real-time (SCHED_FIFO) scheduling; without it the OS
    /// may preempt it for milliseconds on a busy machine.
    pub realtime_scheduling: bool,
}

/// Releases steps at their deadlines and keeps O(1)-memory statistics of how well it did.
pub struct Pacer {
    pacing: Pacing,
    start: Instant,
    /// Nominal wall period, s.
    period: f64,
    previous: Option<Instant>,
    period_errors: Histogram,
    stats: PacingStats,
}

impl Pacer {
    /// A pacer whose clock starts now; `dt` is the simulated step, s. Call it on the thread it
    /// paces: a real-time pacer asks for real-time scheduling of that thread.
    pub fn new(pacing: Pacing, dt: f64) -> Self {
        let mut stats = PacingStats::default();
        let (period, period_errors) = match pacing {
            Pacing::RealTime { speed } => {
                stats.realtime_scheduling = request_realtime_scheduling();
                (dt / speed, Histogram::new(BUCKETS))
            }
            Pacing::AsFastAsPossible => (0.0, Histogram::new(0)),
        };
        Self {
            pacing,
            start: Instant::now(),
            period,
            previous: None,
            period_errors,
            stats,
        }
    }

    /// Wait until the wall-clock deadline of simulated time `sim_time` (s). Returns how the
    /// release went, or none when not pacing.
    pub fn release(&mut self, sim_time: f64) -> Option<Release> {
        self.stats.steps += 1;
        let Pacing::RealTime { speed } = self.pacing else {
            return None;
        };
        let deadline = self.start + Duration::from_secs_f64(sim_time / speed);
        let now = Instant::now();
        if deadline > now + SPIN_MARGIN {
            std::thread::sleep(deadline - now - SPIN_MARGIN);
        }
        let mut now = Instant::now();
        while now < deadline {
            std::hint::spin_loop();
            now = Instant::now();
        }
        let lateness = now.duration_since(deadline).as_secs_f64();
        let period_error = self
            .previous
            .map_or(0.0, |p| (now.duration_since(p).as_secs_f64() - self.period).abs());
        self.previous = Some(now);
        let missed = lateness > self.period;
        self.stats.missed_deadlines += u64::from(missed);
        self.stats.max_lateness = self.stats.max_lateness.max(lateness);
        self.stats.max_period_error = self.stats.max_period_error.max(period_error);
        self.period_errors.record(period_error);
        Some(Release {
            lateness,
            period_error,
            missed,
        })
    }

    /// The statistics so far, percentiles included.
    pub fn stats(&self) -> PacingStats {
        let mut stats = self.stats;
        if let (Some(p50), Some(p99)) = (self.period_errors.percentile(0.50), self.period_errors.percentile(0.99)) {
            stats.p50_period_error = p50;
            stats.p99_period_error = p99;
        }
        stats
    }
}

/// Durations in 1 µs buckets, the last bucket holding everything beyond: percentiles in O(1)
/// memory, however long the run.
struct Histogram {
    counts: Vec<u32>,
}

impl Histogram {
    /// Buckets for 0 to `buckets` µs, and one for longer.
    fn new(buckets: usize) -> Self {
        Self {
            counts: vec![0; buckets + 1],
        }
    }

    /// Count a duration, s.
    fn record(&mut self, seconds: f64) {
        let last = self.counts.len() - 1;
        self.counts[((seconds * 1e6) as usize).min(last)] += 1;
    }

    /// The smallest bucket (s) at or below which a fraction `p` of the durations lie; none if
    /// nothing was recorded.
    fn percentile(&self, p: f64) -> Option<f64> {
        let total: u64 = self.counts.iter().map(|&n| u64::from(n)).sum();
        let rank = ((p * total as f64).ceil() as u64).max(1);
        let mut seen = 0;
        for (us, &n) in self.counts.iter().enumerate() {
            seen += u64::from(n);
            if seen >= rank {
                return Some(us as f64 * 1e-6);
            }
        }
        None
    }
}

/// Ask for SCHED_FIFO on the calling thread, at a low real-time priority. It is granted to root or
/// with CAP_SYS_NICE / an rtprio limit, and refused otherwise; either way the run goes on. The
/// thread sleeps most of each period, so it cannot starve the machine.
#[cfg(target_os = "linux")]
fn request_realtime_scheduling() -> bool {
    let param = libc::sched_param { sched_priority: 10 };
    // SAFETY: sched_setscheduler on the calling thread (pid 0) with a valid, initialised param.
    unsafe { libc::sched_setscheduler(0, libc::SCHED_FIFO, &param) == 0 }
}

#[cfg(not(target_os = "linux"))]
fn request_realtime_scheduling() -> bool {
    false
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `n` µs, as the histogram reports it.
    fn us(n: u32) -> Option<f64> {
        Some(f64::from(n) * 1e-6)
    }

    #[test]
    fn percentiles_of_a_known_spread() {
        let mut h = Histogram::new(BUCKETS);
        // 1, 2, …, 100 µs.
        for us in 1..=100 {
            h.record(us as f64 * 1e-6 + 1e-9);
        }
        assert_eq!(h.percentile(0.50), us(50));
        assert_eq!(h.percentile(0.99), us(99));
        assert_eq!(h.percentile(1.0), us(100));
        assert_eq!(h.percentile(0.0), us(1), "the smallest recorded");
    }

    #[test]
    fn one_outlier_moves_only_the_top_percentile() {
        let mut h = Histogram::new(BUCKETS);
        for _ in 0..999 {
            h.record(3e-6);
        }
        h.record(2.0); // beyond the range: the overflow bucket
        assert_eq!(h.percentile(0.50), us(3));
        assert_eq!(h.percentile(0.99), us(3));
        assert_eq!(h.percentile(1.0), us(BUCKETS as u32));
    }

    #[test]
    fn an_empty_histogram_has_no_percentiles() {
        assert_eq!(Histogram::new(10).percentile(0.5), None);
        assert_eq!(Histogram::new(0).percentile(0.99), None);
    }

    #[test]
    fn a_pacer_that_does_not_pace_reports_no_releases() {
        let mut pacer = Pacer::new(Pacing::AsFastAsPossible, 1e-3);
        assert_eq!(pacer.release(0.0), None);
        let stats = pacer.stats();
        assert_eq!(
            (stats.steps, stats.missed_deadlines, stats.p99_period_error),
            (1, 0, 0.0)
        );
    }
}
