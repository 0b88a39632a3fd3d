use std::ffi::CString;
use std::os::unix::ffi::OsStrExt as _;

use super::*;

/// A stop never asked for.
static RUNNING: AtomicBool = AtomicBool::new(false);

fn c_path(path: &Path) -> CString {
    CString::new(path.as_os_str().as_bytes()).expect("no NUL in a temporary path")
}

#[test]
fn a_file_is_replaced_only_when_complete() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("out.json");
    fs::write(&path, "previous").unwrap();
    let output = Output::resolve(&path, "the summary").unwrap();
    let mut pending = output.begin(&RUNNING).unwrap();
    pending.file().write_all(b"new").unwrap();
    assert_ne!(pending.path(), path, "written beside, not over, the file");
    assert_eq!(fs::read_to_string(&path).unwrap(), "previous");
    drop(pending);
    assert_eq!(
        fs::read_to_string(&path).unwrap(),
        "previous",
        "a dropped write leaves it"
    );
    assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 1, "and no temporary file");
    output.write(b"new", &RUNNING).unwrap();
    assert_eq!(fs::read_to_string(&path).unwrap(), "new");
}

#[test]
fn a_file_written_back_early_through_another_handle_replaces_the_old_one_whole() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.rrd");
    fs::write(&path, "previous").unwrap();
    let mut pending = Output::resolve(&path, "the recording")
        .unwrap()
        .begin(&RUNNING)
        .unwrap();
    pending.write_back_early().unwrap();
    // As Rerun does: the bytes go through a handle of its own, over several write-back periods.
    let mut writer = File::create(pending.path()).unwrap();
    let block = vec![7u8; 1 << 20];
    for _ in 0..4 {
        writer.write_all(&block).unwrap();
        std::thread::sleep(std::time::Duration::from_millis(6));
    }
    drop(writer);
    assert_eq!(
        fs::read_to_string(&path).unwrap(),
        "previous",
        "untouched until committed"
    );
    pending.commit().unwrap();
    let written = fs::read(&path).unwrap();
    assert_eq!(written.len(), 4 << 20);
    assert!(written.iter().all(|&b| b == 7));
    assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 1, "and no temporary file");
}

#[test]
fn a_new_file_is_committed_without_anything_to_replace() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("new.rrd");
    let mut pending = Output::resolve(&path, "the recording")
        .unwrap()
        .begin(&RUNNING)
        .unwrap();
    pending.write_back_early().unwrap();
    pending.file().write_all(b"new").unwrap();
    pending.commit().unwrap();
    assert_eq!(fs::read_to_string(&path).unwrap(), "new");
}

#[test]
fn a_symlink_is_written_through_to_its_target() {
    let dir = tempfile::tempdir().unwrap();
    let target = dir.path().join("real.json");
    let link = dir.path().join("link.json");
    fs::write(&target, "previous").unwrap();
    std::os::unix::fs::symlink(&target, &link).unwrap();
    Output::resolve(&link, "the summary")
        .unwrap()
        .write(b"new", &RUNNING)
        .unwrap();
    assert!(fs::symlink_metadata(&link).unwrap().file_type().is_symlink());
    assert_eq!(fs::read_to_string(&target).unwrap(), "new");
    // A dangling link gets its target made.
    fs::remove_file(&target).unwrap();
    Output::resolve(&link, "the summary")
        .unwrap()
        .write(b"again", &RUNNING)
        .unwrap();
    assert_eq!(fs::read_to_string(&target).unwrap(), "again");
}

#[test]
fn a_fifo_is_written_in_place() {
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("pipe");
    // SAFETY: a valid C string and mode; mkfifo has no other precondition.
    assert_eq!(unsafe { libc::mkfifo(c_path(&fifo).as_ptr(), 0o600) }, 0);
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || fs::read(fifo).unwrap())
    };
    let output = Output::resolve(&fifo, "the summary").unwrap();
    assert!(output.in_place());
    output.write(b"through the pipe", &RUNNING).unwrap();
    assert_eq!(reader.join().unwrap(), b"through the pipe");
    assert!(fs::metadata(&fifo).unwrap().file_type().is_fifo(), "still a FIFO");
}

#[test]
fn directories_block_devices_and_missing_directories_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let error = Output::resolve(dir.path(), "the results").unwrap_err().to_string();
    assert!(error.contains("it is a directory"), "{error}");
    let missing = dir.path().join("no/such/out.parquet");
    let error = Output::resolve(&missing, "the results").unwrap_err().to_string();
    assert!(error.contains("does not exist") && error.contains("no/such"), "{error}");
}

#[test]
fn an_output_may_not_be_an_input_or_another_output() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("s.toml");
    fs::write(&input, "x").unwrap();
    let hard_link = dir.path().join("alias.toml");
    fs::hard_link(&input, &hard_link).unwrap();
    let over_input = Output::resolve(&hard_link, "the recording").unwrap();
    let error = check_distinct(&[("the scenario", &input)], &[("the recording", &over_input)]).unwrap_err();
    assert!(
        error
            .to_string()
            .contains("the scenario and the recording are the same file"),
        "{error}"
    );
    // Two absent outputs by different spellings of one path.
    let a = Output::resolve(&dir.path().join("x.rrd"), "the recording").unwrap();
    let b = Output::resolve(&dir.path().join("./x.rrd"), "the summary").unwrap();
    assert!(check_distinct(&[], &[("the recording", &a), ("the summary", &b)]).is_err());
    let c = Output::resolve(&dir.path().join("y.json"), "the summary").unwrap();
    assert!(
        check_distinct(
            &[("the scenario", &input)],
            &[("the recording", &a), ("the summary", &c)]
        )
        .is_ok()
    );
}
