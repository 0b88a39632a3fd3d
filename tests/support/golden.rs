//! Golden files, shared by the core's tests and the binary's: compared exactly, or rewritten when
//! blessing (`QUADVIZ_BLESS=1`).

use std::path::Path;

/// Compare `actual` with the golden file `dir/name`, or write it when blessing.
pub fn compare(dir: &Path, name: &str, actual: &str) -> Result<(), String> {
    let path = dir.join(name);
    if std::env::var_os("QUADVIZ_BLESS").is_some() {
        std::fs::write(&path, actual).unwrap();
        return Ok(());
    }
    let expected =
        std::fs::read_to_string(&path).map_err(|e| format!("{}: {e} (QUADVIZ_BLESS=1 writes it)", path.display()))?;
    if expected == actual {
        return Ok(());
    }
    let first = expected
        .lines()
        .zip(actual.lines())
        .position(|(e, a)| e != a)
        .unwrap_or(expected.lines().count().min(actual.lines().count()));
    Err(format!(
        "{} differs from the run, first at line {}:\n  golden: {}\n  now:    {}",
        path.display(),
        first + 1,
        expected.lines().nth(first).unwrap_or("(end)"),
        actual.lines().nth(first).unwrap_or("(end)")
    ))
}
