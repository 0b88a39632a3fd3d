//! Helpers shared by the end-to-end tests: running the binary and reading recordings back.

use std::collections::BTreeMap;
use std::net::{TcpListener, TcpStream};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

use rerun::dataframe::external::arrow::array::{Array, AsArray};
use rerun::dataframe::external::arrow::datatypes::{DurationNanosecondType, Float64Type};
use rerun::dataframe::{ChunkStoreConfig, EntityPath, QueryEngine, QueryExpression, ViewContentsSelector};

/// Held by the tests whose assertions depend on real-time pacing (and by the heaviest
/// neighbour, the headless browser), so that they do not run at once on a 2-core machine.
static TIMING: std::sync::Mutex<()> = std::sync::Mutex::new(());

pub fn timing_sensitive() -> std::sync::MutexGuard<'static, ()> {
    // A test that failed while holding it leaves nothing to repair.
    TIMING.lock().unwrap_or_else(std::sync::PoisonError::into_inner)
}

/// The binary, started as from a terminal: with SIGINT at its default ([`default_sigint`]).
pub fn quadviz() -> Command {
    let mut command = Command::new(env!("CARGO_BIN_EXE_quadviz"));
    default_sigint(&mut command);
    command
}

/// Start `command` with SIGINT at its default disposition, as a terminal's Ctrl-C finds a
/// program. A test binary that was itself started with SIGINT ignored (a background job of a
/// script, `env --ignore-signal=INT`) passes that on to every child, and a child that keeps an
/// ignored SIGINT ignored, as quadviz and Python do, would never see a test's Ctrl-C.
pub fn default_sigint(command: &mut Command) -> &mut Command {
    use std::os::unix::process::CommandExt as _;
    // SAFETY: signal(2) is async-signal-safe, so it may run between fork and exec.
    unsafe {
        command.pre_exec(|| {
            libc::signal(libc::SIGINT, libc::SIG_DFL);
            Ok(())
        })
    }
}

/// Start `command` with SIGINT ignored, as a background job of a non-interactive shell starts.
pub fn ignored_sigint(command: &mut Command) -> &mut Command {
    use std::os::unix::process::CommandExt as _;
    // SAFETY: as in [`default_sigint`].
    unsafe {
        command.pre_exec(|| {
            libc::signal(libc::SIGINT, libc::SIG_IGN);
            Ok(())
        })
    }
}

pub fn scenario(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios").join(name)
}

/// The paper's scenario shortened (or stretched) to `seconds`, as its text.
pub fn paper_lasting(seconds: f64) -> String {
    let text = std::fs::read_to_string(scenario("paper.toml")).expect("paper.toml");
    text.replace("duration = 10.0", &format!("duration = {seconds}"))
}

/// [`paper_lasting`] written to `dir/name`; its path.
pub fn write_paper_lasting(dir: &Path, name: &str, seconds: f64) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, paper_lasting(seconds)).expect("the scenario is written");
    path
}

/// A free TCP port on the loopback interface.
pub fn free_port() -> u16 {
    let listener = TcpListener::bind("127.0.0.1:0").expect("a free port");
    listener.local_addr().expect("its address").port()
}

/// Wait until something listens on `port`; panics after `limit`.
pub fn wait_for_listener(port: u16, limit: Duration) {
    let started = Instant::now();
    while TcpStream::connect(("127.0.0.1", port)).is_err() {
        assert!(
            started.elapsed() < limit,
            "nothing listens on port {port} after {limit:?}"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
}

/// How long any one run of the binary may take before a test fails saying so: far beyond the
/// slowest run in the suite (the 1000-run campaign, seconds), so only a hang reaches it.
pub const RUN_LIMIT: Duration = Duration::from_secs(300);

/// Run `command` to its end, with its output captured: the one way the tests run the binary.
/// Panics, naming the command, if it has not exited within [`RUN_LIMIT`] (it is killed).
pub fn run(command: &mut Command) -> Output {
    run_within(command, RUN_LIMIT)
}

/// [`run`] with its own deadline.
pub fn run_within(command: &mut Command, limit: Duration) -> Output {
    use std::io::Read;
    use std::process::Stdio;
    let mut child = command
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap_or_else(|e| panic!("{command:?} does not start: {e}"));
    let pipe_reader = |mut pipe: Box<dyn Read + Send>| {
        std::thread::spawn(move || {
            let mut bytes = Vec::new();
            let _ = pipe.read_to_end(&mut bytes);
            bytes
        })
    };
    let stdout = pipe_reader(Box::new(child.stdout.take().unwrap()));
    let stderr = pipe_reader(Box::new(child.stderr.take().unwrap()));
    let started = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().expect("the child can be waited for") {
            break status;
        }
        if started.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            panic!("{command:?} did not exit within {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    Output {
        status,
        stdout: stdout.join().expect("stdout read"),
        stderr: stderr.join().expect("stderr read"),
    }
}

/// [`run`], asserting success (printing both streams if not).
pub fn run_ok(command: &mut Command) -> Output {
    let output = run(command);
    assert!(
        output.status.success(),
        "quadviz failed ({:?}):\nstdout:\n{}\nstderr:\n{}",
        output.status,
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    );
    output
}

/// A JSON file the binary wrote (`--summary`), parsed.
pub fn read_json(path: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// `text` written to `dir/name` as a campaign file; its path.
pub fn write_campaign(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, text).expect("the campaign is written");
    path
}

/// `rerun rrd verify FILE`: the recording is complete (it has its footer) and decodes.
pub fn assert_rrd_verifies(path: &Path) {
    assert!(
        Command::new("rerun").arg("--version").output().is_ok(),
        "the `rerun` CLI must be on PATH for this test: pip install rerun-sdk==0.36.3 (.ci/run does)"
    );
    let output = run(Command::new("rerun").args(["rrd", "verify"]).arg(path));
    assert!(
        output.status.success(),
        "rerun rrd verify {} failed:\n{}{}",
        path.display(),
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    );
}

/// A recording read back with Rerun's own query engine.
pub struct Recording {
    engine: QueryEngine<rerun::dataframe::StorageEngine>,
}

impl Recording {
    pub fn open(path: &Path) -> Self {
        let engines = QueryEngine::from_rrd_filepath(&ChunkStoreConfig::DEFAULT, path).expect("the .rrd decodes");
        let engine = engines
            .into_iter()
            .find_map(|(id, engine)| id.is_recording().then_some(engine))
            .expect("the .rrd holds a recording");
        Self { engine }
    }

    /// Every entity path that has data.
    pub fn entities(&self) -> Vec<String> {
        self.engine
            .iter_entity_paths_sorted(&rerun::dataframe::EntityPathFilter::all())
            .map(|p| p.to_string())
            .collect()
    }

    /// Rows of `entity`'s scalars on `sim_time`: (time in ns, values).
    pub fn scalars(&self, entity: &str) -> Vec<(i64, Vec<f64>)> {
        self.column(entity, "Scalars:scalars", |array| {
            array.as_primitive::<Float64Type>().values().to_vec()
        })
    }

    /// Rows of `entity`'s text log messages on `sim_time`.
    pub fn texts(&self, entity: &str) -> Vec<(i64, Vec<String>)> {
        self.column(entity, "TextLog:text", |array| {
            let strings = array.as_string::<i32>();
            (0..strings.len()).map(|i| strings.value(i).to_owned()).collect()
        })
    }

    /// Every text of the `events` log, with its time in ns, in time order.
    pub fn events(&self) -> Vec<(i64, String)> {
        self.texts("/events")
            .into_iter()
            .flat_map(|(t, texts)| texts.into_iter().map(move |text| (t, text)))
            .collect()
    }

    /// Rows of `entity`'s translations (Transform3D) on `sim_time`.
    pub fn translations(&self, entity: &str) -> Vec<(i64, Vec<f32>)> {
        self.column(entity, "Transform3D:translation", |array| {
            let fixed = array.as_fixed_size_list();
            fixed
                .values()
                .as_primitive::<rerun::dataframe::external::arrow::datatypes::Float32Type>()
                .values()
                .to_vec()
        })
    }

    /// Rows of `entity`'s line strips (LineStrips3D) on `sim_time`: each row's first strip.
    pub fn strips(&self, entity: &str) -> Vec<(i64, Vec<[f32; 3]>)> {
        self.column(entity, "LineStrips3D:strips", |array| {
            let strip = array.as_list::<i32>().value(0);
            let xyz = strip
                .as_fixed_size_list()
                .values()
                .as_primitive::<rerun::dataframe::external::arrow::datatypes::Float32Type>()
                .values()
                .to_vec();
            xyz.chunks_exact(3).map(|p| [p[0], p[1], p[2]]).collect()
        })
    }

    fn column<T>(&self, entity: &str, component: &str, decode: impl Fn(&dyn Array) -> Vec<T>) -> Vec<(i64, Vec<T>)> {
        let entity_path = EntityPath::from(entity);
        let query = QueryExpression {
            view_contents: Some(ViewContentsSelector(BTreeMap::from([(entity_path, None)]))),
            filtered_index: Some("sim_time".into()),
            ..Default::default()
        };
        let mut handle = self.engine.query(query);
        let schema = handle.selected_contents().to_vec();
        let time_index = schema
            .iter()
            .position(|(_, c)| c.display_name() == "sim_time")
            .expect("a sim_time column");
        let value_index = schema
            .iter()
            .position(|(_, c)| c.display_name().ends_with(component))
            .unwrap_or_else(|| {
                panic!(
                    "no {component} column for {entity}: {:?}",
                    schema.iter().map(|(_, c)| c.display_name()).collect::<Vec<_>>()
                )
            });
        let mut rows = Vec::new();
        while let Some(row) = handle.next_row() {
            let times = row[time_index].as_primitive::<DurationNanosecondType>();
            let lists = row[value_index].as_list::<i32>();
            for i in 0..times.len() {
                if lists.is_null(i) {
                    continue;
                }
                rows.push((times.value(i), decode(lists.value(i).as_ref())));
            }
        }
        rows
    }
}

/// The temporary files in `dir` that outputs are written to before they take their names
/// (`.NAME.XXXXXX.partial`).
pub fn partial_files(dir: &Path) -> Vec<PathBuf> {
    let mut found: Vec<PathBuf> = std::fs::read_dir(dir)
        .expect("the folder is readable")
        .filter_map(|entry| entry.ok().map(|e| e.path()))
        .filter(|p| {
            p.file_name()
                .is_some_and(|n| n.to_string_lossy().starts_with('.') && n.to_string_lossy().ends_with(".partial"))
        })
        .collect();
    found.sort();
    found
}

/// Bytes in the temporary file that `name` in `dir` is being written to (0 until there is one).
pub fn partial_bytes(dir: &Path, name: &str) -> u64 {
    partial_files(dir)
        .iter()
        .filter(|p| {
            p.file_name()
                .is_some_and(|n| n.to_string_lossy().starts_with(&format!(".{name}.")))
        })
        .filter_map(|p| std::fs::metadata(p).ok())
        .map(|m| m.len())
        .sum()
}

/// Wait, up to `limit`, until `ready()`; panics saying what it waited for.
pub fn wait_until(what: &str, limit: Duration, mut ready: impl FnMut() -> bool) {
    let started = Instant::now();
    while !ready() {
        assert!(started.elapsed() < limit, "waited {limit:?} for {what}");
        std::thread::sleep(Duration::from_millis(2));
    }
}

/// Send `signal` (e.g. "TERM") to process `pid`.
pub fn send(signal: &str, pid: u32) {
    let status = Command::new("kill")
        .arg(format!("-{signal}"))
        .arg(pid.to_string())
        .status()
        .expect("kill runs");
    assert!(status.success(), "kill -{signal} {pid}");
}

/// Wait, up to `limit`, for `child` to exit; its exit code (panics if it is still running, after
/// killing it).
pub fn exit_within(child: &mut std::process::Child, limit: Duration) -> Option<i32> {
    let started = Instant::now();
    loop {
        if let Some(status) = child.try_wait().expect("the child can be waited for") {
            return status.code();
        }
        if started.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            panic!("the process did not exit within {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(10));
    }
}

/// `Command::output` with [`run`]'s deadline: a process that hangs fails the test, naming it,
/// instead of hanging the suite.
pub trait BoundedOutput {
    fn bounded_output(&mut self) -> Output;
}

impl BoundedOutput for Command {
    fn bounded_output(&mut self) -> Output {
        run(self)
    }
}
