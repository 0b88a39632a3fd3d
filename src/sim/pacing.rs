//! Real-time pacing: release each step at its wall-clock deadline, sleeping most of the way and
//! spinning the last stretch, because OS sleeps overshoot by tens to hundreds of µs.

use std::time::{Duration, Instant};

/// How fast simulated time runs against the wall clock.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Pacing {
    /// No waiting: as fast as the machine goes (saving to a file).
    AsFastAsPossible,
    /// `speed` simulated seconds per wall second (1 = real time, for a live viewer).
    RealTime { speed: f64 },
}

/// Sleep until this close to a deadline, then spin.
const SPIN_MARGIN: Duration = Duration::from_micros(1500);

/// How well the deadlines were kept.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct PacingStats {
    /// Steps released.
    pub steps: u64,
    /// Steps released later than one nominal period after their deadline.
    pub missed_deadlines: u64,
    /// Worst lateness of a release after its deadline, s.
    pub max_lateness: f64,
}

/// Releases steps at their deadlines.
pub struct Pacer {
    pacing: Pacing,
    start: Instant,
    period: f64,
    stats: PacingStats,
}

impl Pacer {
    /// A pacer whose clock starts now; `period` is the simulated step, s.
    pub fn new(pacing: Pacing, period: f64) -> Self {
        Self {
            pacing,
            start: Instant::now(),
            period,
            stats: PacingStats::default(),
        }
    }

    /// Wait until the wall-clock deadline of simulated time `sim_time` (s); returns how late the
    /// release was, s (0 when not pacing).
    pub fn release(&mut self, sim_time: f64) -> f64 {
        let Pacing::RealTime { speed } = self.pacing else {
            self.stats.steps += 1;
            return 0.0;
        };
        let deadline = self.start + Duration::from_secs_f64(sim_time / speed);
        let now = Instant::now();
        if deadline > now + SPIN_MARGIN {
            std::thread::sleep(deadline - now - SPIN_MARGIN);
        }
        while Instant::now() < deadline {
            std::hint::spin_loop();
        }
        let lateness = Instant::now().saturating_duration_since(deadline).as_secs_f64();
        self.stats.steps += 1;
        if lateness > self.period / speed {
            self.stats.missed_deadlines += 1;
        }
        self.stats.max_lateness = self.stats.max_lateness.max(lateness);
        lateness
    }

    pub fn stats(&self) -> PacingStats {
        self.stats
    }
}
