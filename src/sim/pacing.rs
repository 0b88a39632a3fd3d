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

/// Histogram resolution and range for step-period errors: 1 µs buckets up to 50 ms.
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
    histogram: Vec<u32>,
    stats: PacingStats,
}

impl Pacer {
    /// A pacer whose clock starts now; `dt` is the simulated step, s. Call it on the thread it
    /// paces: a real-time pacer asks for real-time scheduling of that thread.
    pub fn new(pacing: Pacing, dt: f64) -> Self {
        let mut stats = PacingStats::default();
        let (period, histogram) = match pacing {
            Pacing::RealTime { speed } => {
                stats.realtime_scheduling = request_realtime_scheduling();
                (dt / speed, vec![0; BUCKETS + 1])
            }
            Pacing::AsFastAsPossible => (0.0, Vec::new()),
        };
        Self {
            pacing,
            start: Instant::now(),
            period,
            previous: None,
            histogram,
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
        self.histogram[((period_error * 1e6) as usize).min(BUCKETS)] += 1;
        Some(Release {
            lateness,
            period_error,
            missed,
        })
    }

    /// The statistics so far, percentiles included.
    pub fn stats(&self) -> PacingStats {
        let mut stats = self.stats;
        let total: u64 = self.histogram.iter().map(|&n| u64::from(n)).sum();
        let percentile = |p: f64| {
            let rank = (p * total as f64).ceil() as u64;
            let mut seen = 0;
            for (us, &n) in self.histogram.iter().enumerate() {
                seen += u64::from(n);
                if seen >= rank.max(1) {
                    return us as f64 * 1e-6;
                }
            }
            0.0
        };
        if total > 0 {
            stats.p50_period_error = percentile(0.50);
            stats.p99_period_error = percentile(0.99);
        }
        stats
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
