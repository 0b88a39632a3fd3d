//! A reservoir: a uniform sample of at most [`RESERVOIR`] runs, the same whatever order the runs come in and
//! however they are sharded: the runs with the least hash of their index (a bottom-k sample).
//! The campaign's quantiles are exact up to [`RESERVOIR`] runs, and its memory bounded beyond.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// The most runs a reservoir keeps: exact quantiles for every campaign up to this size, and for
/// larger ones a rank error of √(p(1 − p) / RESERVOIR), at most 0.2 % (one standard deviation).
pub const RESERVOIR: usize = 1 << 16;

/// Values of type `T`, one per run.
#[derive(Debug, Clone, Default)]
pub struct Reservoir<T> {
    kept: BinaryHeap<Keyed<T>>,
    seen: u64,
}

#[derive(Debug, Clone)]
struct Keyed<T> {
    key: u64,
    value: T,
}

impl<T> PartialEq for Keyed<T> {
    fn eq(&self, other: &Self) -> bool {
        self.key == other.key
    }
}
impl<T> Eq for Keyed<T> {}
impl<T> PartialOrd for Keyed<T> {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl<T> Ord for Keyed<T> {
    fn cmp(&self, other: &Self) -> Ordering {
        self.key.cmp(&other.key)
    }
}

/// SplitMix64's finaliser: a bijection, so distinct runs never tie.
fn mix(run: u64) -> u64 {
    let mut z = run.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

impl<T> Reservoir<T> {
    /// Run `run`'s value (each run once).
    pub fn offer(&mut self, run: u64, value: T) {
        self.seen += 1;
        let key = mix(run);
        if self.kept.len() < RESERVOIR {
            self.kept.push(Keyed { key, value });
        } else if self.kept.peek().is_some_and(|top| key < top.key) {
            self.kept.pop();
            self.kept.push(Keyed { key, value });
        }
    }

    /// Runs offered.
    pub fn seen(&self) -> u64 {
        self.seen
    }

    /// The values kept, in no particular order.
    pub fn values(&self) -> impl Iterator<Item = &T> {
        self.kept.iter().map(|k| &k.value)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_sample_does_not_depend_on_the_order_of_the_runs() {
        let runs = RESERVOIR as u64 + 5000;
        let mut forward = Reservoir::default();
        let mut backward = Reservoir::default();
        for run in 0..runs {
            forward.offer(run, run);
            backward.offer(runs - 1 - run, runs - 1 - run);
        }
        let sorted = |s: &Reservoir<u64>| {
            let mut v: Vec<u64> = s.values().copied().collect();
            v.sort_unstable();
            v
        };
        assert_eq!(forward.seen(), runs);
        assert_eq!(sorted(&forward).len(), RESERVOIR);
        assert_eq!(sorted(&forward), sorted(&backward));
        // Uniform: the kept median is near the middle of all runs.
        let median = sorted(&forward)[RESERVOIR / 2] as f64 / runs as f64;
        assert!((median - 0.5).abs() < 0.01, "{median}");
    }

    #[test]
    fn small_campaigns_keep_every_run() {
        let mut sample = Reservoir::default();
        for run in 0..1000u64 {
            sample.offer(run, run);
        }
        assert_eq!(sample.values().count(), 1000);
    }
}
