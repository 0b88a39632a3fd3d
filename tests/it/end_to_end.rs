//! The binary, end to end: record a scenario headless, read the `.rrd` back with Rerun's query
//! engine, and check what a user would look for.

use crate::common::{Recording, assert_rrd_verifies, quadviz, run_ok, scenario};

#[test]
fn records_the_paper_scenario_with_every_stream_at_1khz() {
    let dir = tempfile::tempdir().unwrap();
    let rrd = dir.path().join("paper.rrd");
    let summary = dir.path().join("summary.json");
    let output = run_ok(
        quadviz()
            .arg(scenario("paper.toml"))
            .arg("--save")
            .arg(&rrd)
            .arg("--summary")
            .arg(&summary),
    );
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(
        stdout.contains("SMC-BLF") && stdout.contains("held"),
        "summary table printed:\n{stdout}"
    );
    assert_rrd_verifies(&rrd);

    let recording = Recording::open(&rrd);
    let entities = recording.entities();
    // Per channel and quantity one entity, one value per series: (series count, columns to check).
    for channel in ["roll", "pitch", "yaw", "altitude"] {
        for (quantity, width) in [
            ("output", 7),
            ("sigma", 2),
            ("lyapunov", 2),
            ("input", 2),
            ("disturbance", 1),
        ] {
            let entity = format!("/plots/{channel}/{quantity}");
            let rows = recording.scalars(&entity);
            assert_eq!(rows.len(), 10_001, "{entity}: one row per step, t = 0..10 s");
            assert_eq!(rows[0].0, 0);
            assert_eq!(rows[10_000].0, 10_000_000_000, "{entity}: last row at 10 s");
            assert!(
                rows.iter()
                    .all(|(_, v)| v.len() == width && v.iter().all(|x| x.is_finite())),
                "{entity}"
            );
        }
        // y_d, y_d + h_b, y_d − h_b, +h_c, −h_c, SMC, SMC-BLF.
        for (_, row) in recording.scalars(&format!("/plots/{channel}/output")) {
            assert!(
                (row[1] - row[0] - (row[0] - row[2])).abs() < 1e-12,
                "{channel}: band symmetric about y_d"
            );
            assert!(row[3] > 0.0 && row[3] == -row[4], "{channel}: ±h_c");
        }
    }
    let rotors = recording.scalars("/plots/rotors");
    assert_eq!(rotors.len(), 10_001);
    assert!(
        rotors
            .iter()
            .all(|(_, v)| v.len() == 8 && v.iter().all(|w| w.is_finite() && *w >= 0.0)),
        "Ω1..Ω4 per controller"
    );
    let last_second = &rotors[9_000..];
    let mean = last_second.iter().flat_map(|(_, v)| v).sum::<f64>() / (8 * last_second.len()) as f64;
    assert!(
        (mean - 225.7).abs() < 0.1 * 225.7,
        "mean Ω over the last second {mean}, hover is 225.7 rad/s"
    );
    assert_eq!(
        recording.scalars("/plots/horizontal")[0].1.len(),
        4,
        "x, y per controller"
    );
    for controller in ["SMC", "SMC-BLF"] {
        let poses = recording.translations(&format!("/world/{controller}/body"));
        assert_eq!(poses.len(), 10_001);
        assert!((poses[0].1[2] - 1.30).abs() < 1e-6, "body starts at z = 1.30 m");
        assert!(
            entities.contains(&format!("/world/{controller}/body/airframe")),
            "airframe geometry logged"
        );
        assert!(
            entities.contains(&format!("/world/{controller}/reference/airframe")),
            "reference ghost logged"
        );
        // The trail at 10 Hz: its last 30 positions (3 s), ending where the body is.
        let trail = recording.strips(&format!("/world/{controller}/trail"));
        assert_eq!(trail.len(), 101, "a trail every 100 steps");
        assert_eq!(trail[0].1.len(), 1);
        assert!(trail.iter().all(|(_, points)| points.len() <= 30));
        let (t_last, last) = trail.last().unwrap();
        assert_eq!(*t_last, 10_000_000_000);
        assert_eq!(last.len(), 30);
        assert_eq!(
            last.last().unwrap().to_vec(),
            poses.last().unwrap().1,
            "ends where the body is"
        );
    }
    // Values: roll starts at its initial condition 0.25 for both controllers; y_d = 0.1 cos 0 = 0.1;
    // the barrier band is y_d ± 0.25 and the constraint ±0.35.
    let roll0 = &recording.scalars("/plots/roll/output")[0].1;
    assert_eq!(roll0[0], 0.1);
    assert!(
        (roll0[1] - 0.35).abs() < 1e-12 && (roll0[2] + 0.15).abs() < 1e-12,
        "{roll0:?}"
    );
    assert_eq!((roll0[3], roll0[4], roll0[5], roll0[6]), (0.35, -0.35, 0.25, 0.25));

    let json = crate::common::read_json(&summary);
    let controllers = json["metrics"]["controllers"].as_array().unwrap();
    assert_eq!(controllers.len(), 2);
    assert_eq!(controllers[1]["channels"][0]["constraint_held"], true);
    assert_eq!(controllers[0]["channels"][0]["constraint_held"], false);
}

#[test]
fn the_same_scenario_recorded_twice_gives_identical_numbers() {
    let dir = tempfile::tempdir().unwrap();
    let paths = [dir.path().join("a.rrd"), dir.path().join("b.rrd")];
    let summaries = [dir.path().join("a.json"), dir.path().join("b.json")];
    for (rrd, summary) in paths.iter().zip(&summaries) {
        run_ok(
            quadviz()
                .arg(scenario("paper.toml"))
                .arg("--save")
                .arg(rrd)
                .arg("--summary")
                .arg(summary)
                .arg("-q"),
        );
    }
    let [a, b] = paths.map(|p| Recording::open(&p));
    let entities = a.entities();
    assert_eq!(entities, b.entities());
    let mut compared = 0;
    for entity in entities.iter().filter(|e| e.starts_with("/plots/")) {
        let (ra, rb) = (a.scalars(entity), b.scalars(entity));
        assert!(!ra.is_empty(), "{entity} has rows");
        assert_eq!(ra, rb, "{entity} differs between two runs");
        compared += ra.len();
    }
    assert_eq!(compared, 22 * 10_001, "every plot entity, every step: {compared} rows");
    let strip_wall_time = |path: &std::path::Path| {
        let mut json = crate::common::read_json(path);
        json.as_object_mut().unwrap().remove("wall_time");
        json
    };
    assert_eq!(strip_wall_time(&summaries[0]), strip_wall_time(&summaries[1]));
}

#[test]
fn check_accepts_every_shipped_scenario() {
    for entry in std::fs::read_dir(scenario("")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            let output = run_ok(quadviz().arg("check").arg(&path));
            assert!(
                String::from_utf8_lossy(&output.stdout).contains(": ok"),
                "{}",
                path.display()
            );
        }
    }
}

#[test]
fn every_shipped_scenario_runs_headless() {
    let dir = tempfile::tempdir().unwrap();
    for entry in std::fs::read_dir(scenario("")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            let rrd = dir.path().join(path.file_stem().unwrap()).with_extension("rrd");
            run_ok(quadviz().arg(&path).arg("--save").arg(&rrd).arg("-q"));
            assert_rrd_verifies(&rrd);
        }
    }
}

#[test]
fn help_explains_every_flag() {
    let output = run_ok(quadviz().arg("--help"));
    let help = String::from_utf8_lossy(&output.stdout);
    for flag in [
        "--save",
        "--connect",
        "--spawn",
        "--stdout",
        "--realtime",
        "--speed",
        "--fast",
        "--summary",
        "--serve",
        "--bind",
        "--web-port",
        "--grpc-port",
        "--server-memory-limit",
        "--live-scalar-rate",
        "--live-pose-rate",
        "check",
    ] {
        assert!(help.contains(flag), "--help mentions {flag}:\n{help}");
    }
}

/// Issue 10 §6: a run with warnings was reported to print each one twice.
#[test]
fn each_warning_is_printed_once_by_a_run_a_check_and_a_campaign() {
    let dir = tempfile::tempdir().unwrap();
    let gust = scenario("ceiling_gust.toml");
    let warnings = |output: std::process::Output| -> Vec<String> {
        String::from_utf8_lossy(&output.stderr)
            .lines()
            .filter(|l| l.starts_with("warning:"))
            .map(str::to_owned)
            .collect()
    };
    let run = warnings(run_ok(
        quadviz()
            .arg(&gust)
            .arg("--save")
            .arg(dir.path().join("g.rrd"))
            .arg("-q"),
    ));
    let check = warnings(run_ok(quadviz().arg("check").arg(&gust)));
    // One per controller: the altitude gust exceeds each one's L_δ.
    assert_eq!(run.len(), 3, "{run:#?}");
    assert_eq!(
        run.iter().collect::<std::collections::BTreeSet<_>>().len(),
        3,
        "{run:#?}"
    );
    assert_eq!(check, run);
    std::fs::copy(&gust, dir.path().join("ceiling_gust.toml")).unwrap();
    let campaign = dir.path().join("gusts.toml");
    std::fs::write(
        &campaign,
        "base = \"ceiling_gust.toml\"\nruns = 4\n[[vary]]\nfield = \"channels.*.disturbance.phase\"\nuniform = [0.0, 1.0]\n",
    )
    .unwrap();
    let out = dir.path().join("gusts.parquet");
    let campaign = warnings(run_ok(
        quadviz()
            .arg("campaign")
            .arg(&campaign)
            .arg("--out")
            .arg(&out)
            .arg("-q"),
    ));
    assert_eq!(campaign.len(), 3, "once for the campaign, not per run: {campaign:#?}");
}

#[test]
fn without_a_display_or_a_sink_flag_the_run_still_completes() {
    let output = crate::common::run(
        quadviz()
            .arg(scenario("hover.toml"))
            .env_remove("DISPLAY")
            .env_remove("WAYLAND_DISPLAY"),
    );
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    assert!(
        String::from_utf8_lossy(&output.stderr).contains("--save"),
        "says how to record headless"
    );
}

#[test]
fn stdout_sink_keeps_the_summary_off_the_piped_recording() {
    let output = crate::common::run(quadviz().arg(scenario("hover.toml")).arg("--stdout"));
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    assert!(output.stdout.starts_with(b"RRF2"), "stdout is the recording");
    assert!(!String::from_utf8_lossy(&output.stdout).contains("controller       channel"));
    assert!(
        String::from_utf8_lossy(&output.stderr).contains("controller       channel"),
        "the table goes to stderr"
    );
    let dir = tempfile::tempdir().unwrap();
    let rrd = dir.path().join("piped.rrd");
    std::fs::write(&rrd, &output.stdout).unwrap();
    assert_rrd_verifies(&rrd);
}

#[test]
fn a_summary_that_cannot_be_written_keeps_the_complete_recording() {
    // /proc exists but takes no new file: the failure comes only when the summary is written.
    let (_dir, rrd, output) = hover_saved_with_summary("/proc/quadviz-summary.json");
    assert_eq!(output.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&output.stderr).contains("writing the summary to /proc/quadviz-summary.json"));
    assert_rrd_verifies(&rrd);
}

#[test]
fn a_summary_into_a_missing_directory_is_refused_before_the_run() {
    let (_dir, rrd, output) = hover_saved_with_summary("/nonexistent-dir/summary.json");
    assert_eq!(output.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains("the directory /nonexistent-dir does not exist"),
        "{stderr}"
    );
    assert!(!rrd.exists(), "nothing ran");
}

/// hover.toml saved to a fresh folder's run.rrd, with its summary to `summary`.
fn hover_saved_with_summary(summary: &str) -> (tempfile::TempDir, std::path::PathBuf, std::process::Output) {
    let dir = tempfile::tempdir().unwrap();
    let rrd = dir.path().join("run.rrd");
    let output = crate::common::run(quadviz().arg(scenario("hover.toml")).arg("--save").arg(&rrd).args([
        "--summary",
        summary,
        "-q",
    ]));
    (dir, rrd, output)
}
