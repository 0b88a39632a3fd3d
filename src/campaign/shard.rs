//! Which share of a campaign's runs one process takes.

/// Which share of the runs this process takes: shard `index` of `count`, a contiguous block.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    pub index: u64,
    pub count: u64,
}

impl Shard {
    pub const WHOLE: Shard = Shard { index: 0, count: 1 };

    /// The run indices of this shard of `total` runs.
    pub fn runs(&self, total: u64) -> std::ops::Range<u64> {
        // In 128 bits: index × total may not fit in 64.
        let at = |i: u64| (u128::from(i) * u128::from(total) / u128::from(self.count)) as u64;
        at(self.index)..at(self.index + 1)
    }
}
