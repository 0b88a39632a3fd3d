//! The Python package's own tests (`python/tests`, pytest), run from here so that they run in the
//! README's one test command, after the binary they compare `quadviz.run` with is built. That
//! command installs the package into `target/py` first (`pip install ./python[test]`).

use std::path::Path;
use std::process::Command;

use crate::common::{run, timing_sensitive};

#[test]
fn the_python_packages_tests_pass() {
    // pytest runs whole scenarios; not beside a real-time pacing test.
    let _cpu = timing_sensitive();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let python = root.join("target/py/bin/python");
    assert!(
        python.is_file(),
        "{} is missing: run the README's test command, which installs the package into target/py",
        python.display()
    );
    let output = run(Command::new(&python)
        .args(["-m", "pytest", "python/tests", "-q", "-p", "no:cacheprovider"])
        .current_dir(root));
    assert!(
        output.status.success(),
        "pytest failed:\n{}\n{}",
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    );
}
