//! How large a complete recording will be, said before the run: a warning when it would not fit
//! on its disk, and a refusal above [`LIMIT`] unless `--allow-large` (a mistyped `dt` would
//! otherwise fill the disk for hours).

use std::ffi::CString;
use std::fmt;
use std::os::unix::ffi::OsStrExt as _;
use std::path::Path;

use super::failure::Failure;
use super::plan::Complete;
use crate::output::{self, Output};
use crate::scenario::{RecordSettings, Scenario};

/// Bytes a complete recording takes per controller and logged step: measured 492 on
/// `scenarios/paper.toml` (9.84 MB for 2 controllers × 10,001 steps) and 390 on
/// `scenarios/actuators.toml`; a little above, so that the estimate errs large.
const BYTES_PER_CONTROLLER_STEP: f64 = 550.0;

/// The largest recording written without `--allow-large`, bytes.
pub const LIMIT: u64 = 16 << 30;

/// A byte count, printed in the unit that suits it.
pub struct Bytes(pub u64);

impl fmt::Display for Bytes {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let b = self.0 as f64;
        match self.0 {
            n if n < 1 << 20 => write!(f, "{:.0} kB", b / 1e3),
            n if n < 1 << 30 => write!(f, "{:.0} MB", b / 1e6),
            _ => write!(f, "{:.1} GB", b / 1e9),
        }
    }
}

/// The estimated size of a complete recording of `scenario`, bytes.
pub fn estimate(scenario: &Scenario) -> u64 {
    let every = RecordSettings::every(scenario.record.scalar_rate, scenario.dt);
    let logged_steps = (scenario.steps / every + 1) as f64;
    (logged_steps * scenario.controllers.len() as f64 * BYTES_PER_CONTROLLER_STEP) as u64
}

/// Refuse a recording above [`LIMIT`] unless `allow_large`; warn when it exceeds the free
/// space where it goes.
pub fn check(
    scenario: &Scenario,
    complete: &Complete,
    output: Option<&Output>,
    allow_large: bool,
) -> Result<(), Failure> {
    let bytes = estimate(scenario);
    if bytes > LIMIT && !allow_large {
        return Err(Failure::BadInput(format!(
            "quadviz: a complete recording of {} steps × {} controller(s) would take about {} (more than {}), \
             written to {}: give --allow-large to write it anyway, or record less (a larger dt, a shorter \
             duration, or [record] scalar_rate and pose_rate)",
            scenario.steps,
            scenario.controllers.len(),
            Bytes(bytes),
            Bytes(LIMIT),
            complete.describe()
        )));
    }
    let free = output.filter(|o| !o.in_place()).and_then(|o| free_space(o.path()));
    if let Some(free) = free
        && bytes > free
    {
        eprintln!(
            "warning: the recording would take about {}, and {} has {} free",
            Bytes(bytes),
            complete.describe(),
            Bytes(free)
        );
    }
    Ok(())
}

/// Free bytes on the file system that holds `path`'s directory.
fn free_space(path: &Path) -> Option<u64> {
    let c_dir = CString::new(output::directory_of(path).as_os_str().as_bytes()).ok()?;
    let mut stat = std::mem::MaybeUninit::<libc::statvfs>::uninit();
    // SAFETY: a NUL-terminated path and a buffer of the right type; read only if it succeeded.
    let stat = unsafe {
        if libc::statvfs(c_dir.as_ptr(), stat.as_mut_ptr()) != 0 {
            return None;
        }
        stat.assume_init()
    };
    Some(stat.f_bavail as u64 * stat.f_frsize as u64)
}
