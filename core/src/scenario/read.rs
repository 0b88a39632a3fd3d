//! Reading an input file whole, with a cap: a scenario or campaign is a small text file, and an
//! endless input (`/dev/zero`, a pipe that never ends) must be refused, not read until the memory
//! runs out.

use std::io::Read as _;
use std::path::Path;

/// The largest scenario or campaign file, bytes.
pub const MAX_FILE_BYTES: u64 = 16 << 20;

/// The bytes of `path`, or why they cannot be had (for the caller's located error).
pub fn read_capped(path: &Path) -> Result<Vec<u8>, String> {
    let file = std::fs::File::open(path).map_err(|e| e.to_string())?;
    let mut bytes = Vec::new();
    file.take(MAX_FILE_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| e.to_string())?;
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(format!(
            "it is larger than {} MiB: a scenario or campaign is a small TOML text file",
            MAX_FILE_BYTES >> 20
        ));
    }
    Ok(bytes)
}
