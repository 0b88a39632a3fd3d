//! Every documented flag, through the binary. [`FLAGS`] lists each long flag of
//! `src/cli/args.rs` with the test that runs it; a test reads `args.rs` as text and fails when a
//! flag has no entry (or its entry names a test that does not exist). The campaign flags are
//! tested here; the live ones (display rates, pacing, the viewer that never reads, the second
//! signal) in `flags_live.rs`.

use std::path::{Path, PathBuf};

use quadviz::campaign::{self, ResultsReader, Row};

use crate::common::{quadviz, run, run_ok, scenario, timing_sensitive, write_campaign, write_paper_lasting};

/// (command, flag, "file::test" that runs it through the binary). `run` is `quadviz SCENARIO`,
/// `campaign` is `quadviz campaign FILE`, `merge` is `quadviz campaign merge`.
pub const FLAGS: &[(&str, &str, &str)] = &[
    (
        "run",
        "--realtime",
        "signals::sigint_leaves_a_valid_recording_of_what_ran_and_exits_130",
    ),
    (
        "run",
        "--speed",
        "faults::results_do_not_depend_on_pacing_or_thread_timing",
    ),
    (
        "run",
        "--fast",
        "faults::results_do_not_depend_on_pacing_or_thread_timing",
    ),
    (
        "run",
        "--summary",
        "end_to_end::records_the_paper_scenario_with_every_stream_at_1khz",
    ),
    (
        "run",
        "--quiet",
        "flags::quiet_prints_no_table_and_without_it_the_table_is_printed",
    ),
    (
        "run",
        "--allow-large",
        "never_destroy::runaway_inputs_are_refused_before_they_run",
    ),
    (
        "run",
        "--live-scalar-rate",
        "flags_live::a_live_viewer_gets_the_display_rates_and_the_flags_change_them",
    ),
    (
        "run",
        "--live-pose-rate",
        "flags_live::a_live_viewer_gets_the_display_rates_and_the_flags_change_them",
    ),
    (
        "run",
        "--spawn",
        "flags_live::spawn_without_a_viewer_still_runs_and_says_how_to_record",
    ),
    (
        "run",
        "--save",
        "recorded_values::every_recorded_series_equals_the_simulation_at_several_instants",
    ),
    (
        "run",
        "--stdout",
        "end_to_end::stdout_sink_keeps_the_summary_off_the_piped_recording",
    ),
    (
        "run",
        "--connect",
        "flags_live::a_live_only_run_whose_viewer_never_reads_exits_1",
    ),
    (
        "run",
        "--serve",
        "serve::a_served_run_shows_in_a_real_browser_and_ctrl_c_ends_it",
    ),
    (
        "run",
        "--bind",
        "serve::a_served_run_shows_in_a_real_browser_and_ctrl_c_ends_it",
    ),
    (
        "run",
        "--web-port",
        "serve::a_served_run_shows_in_a_real_browser_and_ctrl_c_ends_it",
    ),
    ("run", "--grpc-port", "serve::a_taken_port_is_a_clear_error"),
    (
        "run",
        "--server-memory-limit",
        "flags_live::a_server_memory_limit_is_parsed_and_a_bad_one_refused",
    ),
    (
        "campaign",
        "--out",
        "campaign_golden::the_reference_campaigns_rows_and_summary_match_their_golden_files_exactly",
    ),
    (
        "campaign",
        "--summary",
        "campaign_golden::the_reference_campaigns_rows_and_summary_match_their_golden_files_exactly",
    ),
    (
        "campaign",
        "--save",
        "campaigns::a_campaign_recorded_to_rerun_shows_each_controllers_margin_histogram_and_scatters",
    ),
    (
        "campaign",
        "--keep-worst",
        "flags::each_kept_worst_run_alone_gives_its_rows_figures_exactly",
    ),
    (
        "campaign",
        "--shard",
        "flags::a_shard_holds_its_block_of_the_whole_campaigns_rows",
    ),
    (
        "campaign",
        "--shards",
        "campaigns::kubernetes_shards_from_job_completion_index_merge_into_the_same_rows",
    ),
    ("campaign", "--threads", "flags::the_thread_count_changes_no_row"),
    (
        "campaign",
        "--quiet",
        "flags::quiet_prints_no_table_and_without_it_the_table_is_printed",
    ),
    (
        "merge",
        "--out",
        "merge::every_shard_merges_into_the_rows_of_one_process",
    ),
    (
        "merge",
        "--summary",
        "slurm::a_slurm_job_array_and_its_dependent_merge_give_the_rows_of_one_process",
    ),
    (
        "merge",
        "--partial",
        "merge::a_partial_merge_says_so_in_the_file_the_json_and_the_table",
    ),
    (
        "merge",
        "--quiet",
        "flags::quiet_prints_no_table_and_without_it_the_table_is_printed",
    ),
];

/// The long flags declared in `src/cli/args.rs`, by command: each `#[arg(long…)]` and the field
/// under it, `snake_case` → `--kebab-case`.
fn declared_flags() -> Vec<(String, String)> {
    let text = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("src/cli/args.rs")).unwrap();
    let mut command = "run";
    let mut pending = false;
    let mut flags = Vec::new();
    for line in text.lines().map(str::trim) {
        if line.starts_with("pub struct CampaignArgs") {
            command = "campaign";
        } else if line.starts_with("pub enum CampaignCommand") {
            command = "merge";
        } else if line.starts_with("pub struct RunArgs") || line.starts_with("pub struct SinkArgs") {
            command = "run";
        } else if line.starts_with("#[arg(long") {
            pending = true;
        } else if pending && !line.starts_with("#[") && !line.starts_with("//") {
            let name = line.trim_start_matches("pub ").split(':').next().unwrap().trim();
            flags.push((command.to_owned(), format!("--{}", name.replace('_', "-"))));
            pending = false;
        }
    }
    flags
}

#[test]
fn every_flag_in_args_rs_has_a_test_in_the_list_and_each_listed_test_exists() {
    let declared = declared_flags();
    assert!(declared.len() >= 25, "the parse of args.rs found {declared:?}");
    let missing: Vec<_> = declared
        .iter()
        .filter(|(c, f)| !FLAGS.iter().any(|(lc, lf, _)| lc == c && lf == f))
        .collect();
    assert!(missing.is_empty(), "flags with no test in flags::FLAGS: {missing:?}");
    let stale: Vec<_> = FLAGS
        .iter()
        .filter(|(c, f, _)| !declared.iter().any(|(dc, df)| dc == c && df == f))
        .collect();
    assert!(stale.is_empty(), "listed flags args.rs no longer has: {stale:?}");
    for (_, flag, test) in FLAGS {
        let (file, name) = test.split_once("::").unwrap();
        let source = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("tests/it/{file}.rs"));
        let text = std::fs::read_to_string(&source).unwrap_or_else(|e| panic!("{flag}: {test}: {e}"));
        assert!(text.contains(&format!("fn {name}(")), "{flag}: no test {test}");
        let spelled = flag.trim_start_matches("--");
        assert!(
            text.contains(flag) || text.contains(&format!("\"-{}\"", &spelled[..1])) || text.contains(spelled),
            "{flag}: {file}.rs never passes it"
        );
    }
}

/// A small campaign in `dir`: the paper shortened to 2 s, random phases and roll initial errors,
/// 12 runs.
fn small_campaign(dir: &Path) -> PathBuf {
    write_paper_lasting(dir, "short.toml", 2.0);
    write_campaign(
        dir,
        "small.toml",
        "base = \"short.toml\"\nruns = 12\nseed = 5\n\n[[vary]]\nfield = \"channels.*.disturbance.phase\"\n\
         uniform = [0.0, 6.28]\n\n[[vary]]\nfield = \"channels.roll.initial.value\"\nuniform = [0.0, 0.3]\n",
    )
}

fn rows(path: &Path) -> Vec<Row> {
    campaign::read_results(path).unwrap().1
}

/// The JSON text of `value` as quadviz writes it (serde_json's shortest round-trip form). The
/// figures are compared as this text: serde_json, without its `float_roundtrip` feature, reads
/// some 17-digit numbers back one ulp off, so a parsed `Value` cannot be compared exactly.
fn json_number(value: f64) -> String {
    serde_json::to_string(&value).unwrap()
}

/// The text of the `n`-th `"channel": …` object of a summary JSON (controller-major).
fn channel_block(text: &str, n: usize) -> &str {
    let starts: Vec<usize> = text.match_indices("\"channel\": ").map(|(i, _)| i).collect();
    &text[starts[n]..starts.get(n + 1).copied().unwrap_or(text.len())]
}

#[test]
fn each_kept_worst_run_alone_gives_its_rows_figures_exactly() {
    let dir = tempfile::tempdir().unwrap();
    let file = small_campaign(dir.path());
    let out = dir.path().join("small.parquet");
    let summary = dir.path().join("small.json");
    run_ok(
        quadviz()
            .args(["campaign", "-q", "--keep-worst", "2"])
            .arg(&file)
            .arg("--summary")
            .arg(&summary)
            .arg("--out")
            .arg(&out),
    );
    let all = rows(&out);
    let summary = std::fs::read_to_string(&summary).unwrap();
    for (c, controller) in ["SMC", "SMC-BLF"].into_iter().enumerate() {
        let mut margins = Vec::new();
        for k in 1..=2 {
            let worst = dir.path().join(format!("small.worst/worst-{controller}-{k}.toml"));
            let alone = dir.path().join(format!("alone-{controller}-{k}.json"));
            run_ok(quadviz().arg(&worst).arg("--summary").arg(&alone).arg("-q"));
            let alone = std::fs::read_to_string(&alone).unwrap();
            let text = std::fs::read_to_string(&worst).unwrap();
            // The run it is: the one whose noise seed it carries.
            let seed: u64 = text
                .lines()
                .find_map(|l| l.strip_prefix("seed = "))
                .expect("the worst run's seed is written in")
                .trim()
                .parse()
                .unwrap();
            let run_rows: Vec<&Row> = all
                .iter()
                .filter(|r| r.seed == seed && r.controller == controller)
                .collect();
            assert_eq!(run_rows.len(), 4, "{controller} {k}: the run of seed {seed}");
            let mut least = f64::INFINITY;
            for (j, row) in run_rows.iter().enumerate() {
                let block = channel_block(&alone, 4 * c + j);
                assert!(
                    block.starts_with(&format!("\"channel\": \"{}\"", row.channel.name())),
                    "{block}"
                );
                let m = row.metrics.as_ref().unwrap();
                let mut figures = vec![
                    ("margin", m.margin),
                    ("max_abs_output", m.max_abs_output),
                    ("max_abs_error", m.max_abs_error),
                    ("rms_error", m.rms_error),
                    ("chattering", m.chattering),
                    ("steady_chattering", m.steady_chattering),
                ];
                figures.extend(m.reaching_bound.map(|b| ("reaching_bound", b)));
                figures.extend(m.reaching_time.map(|t| ("reaching_time", t)));
                figures.extend(m.settling_time.map(|t| ("settling_time", t)));
                for (name, value) in figures {
                    let line = format!("\"{name}\": {}", json_number(value));
                    assert!(
                        block.contains(&format!("{line},")) || block.contains(&format!("{line}\n")),
                        "{controller} {k}, {}: the row's {line} is not in the run alone:\n{block}",
                        row.channel.name()
                    );
                }
                least = least.min(m.margin);
            }
            margins.push(least);
        }
        // worst-…-1 is the campaign's worst margin, and -2 the next.
        let worst_line = summary
            .lines()
            .filter(|l| l.contains("\"worst_margin\""))
            .nth(c)
            .unwrap();
        assert_eq!(
            worst_line.trim(),
            format!("\"worst_margin\": {},", json_number(margins[0])),
            "{controller}"
        );
        assert!(margins[0] <= margins[1], "{controller}: {margins:?}");
    }
}

#[test]
fn a_shard_holds_its_block_of_the_whole_campaigns_rows() {
    let dir = tempfile::tempdir().unwrap();
    let file = small_campaign(dir.path());
    let whole = dir.path().join("whole.parquet");
    run_ok(quadviz().args(["campaign", "-q"]).arg(&file).arg("--out").arg(&whole));
    let whole = rows(&whole);
    // Without --out, next to the campaign file, named after the shard.
    run_ok(quadviz().args(["campaign", "-q", "--shard", "1/3"]).arg(&file));
    let shard = dir.path().join("small.shard-1-of-3.parquet");
    let provenance = ResultsReader::open(&shard).unwrap().provenance.unwrap();
    assert_eq!(
        (
            provenance.shard,
            provenance.runs,
            provenance.runs_done,
            provenance.partial
        ),
        ([1, 3], [4, 8], 4, None)
    );
    assert_eq!(rows(&shard), whole[4 * 8..8 * 8], "runs 4..8 of 12, 8 rows each");
}

#[test]
fn the_thread_count_changes_no_row() {
    let dir = tempfile::tempdir().unwrap();
    let file = small_campaign(dir.path());
    let [one, two] = ["1", "2"].map(|threads| {
        let out = dir.path().join(format!("t{threads}.parquet"));
        run_ok(
            quadviz()
                .args(["campaign", "-q", "--threads", threads])
                .arg(&file)
                .arg("--out")
                .arg(&out),
        );
        rows(&out)
    });
    assert_eq!(one.len(), 12 * 8);
    assert_eq!(one, two);
}

#[test]
fn shards_of_campaigns_with_other_columns_do_not_merge() {
    let dir = tempfile::tempdir().unwrap();
    let file = small_campaign(dir.path());
    let other = write_campaign(
        dir.path(),
        "other.toml",
        "base = \"short.toml\"\nruns = 12\nseed = 5\n\n[[vary]]\nfield = \"vehicle.mass\"\nuniform = [0.6, 0.7]\n",
    );
    let shard = |file: &Path, name: &str, index: u64| {
        let out = dir.path().join(name);
        run_ok(
            quadviz()
                .args(["campaign", "-q", "--shard", &format!("{index}/2")])
                .arg(file)
                .arg("--out")
                .arg(&out),
        );
        out
    };
    let (a, b) = (shard(&file, "a0.parquet", 0), shard(&other, "b1.parquet", 1));
    let merged = dir.path().join("merged.parquet");
    let output = run(quadviz()
        .args(["campaign", "merge"])
        .arg(&a)
        .arg(&b)
        .arg("--out")
        .arg(&merged));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("one run of one campaign"), "{stderr}");
    assert!(!merged.exists(), "nothing written");
}

/// Table-driven: each command with and without -q (and --quiet).
#[test]
fn quiet_prints_no_table_and_without_it_the_table_is_printed() {
    let _cpu = timing_sensitive();
    let dir = tempfile::tempdir().unwrap();
    let file = small_campaign(dir.path());
    let shards: Vec<PathBuf> = (0..2)
        .map(|i| {
            let out = dir.path().join(format!("s{i}.parquet"));
            run_ok(
                quadviz()
                    .args(["campaign", "-q", "--shard", &format!("{i}/2")])
                    .arg(&file)
                    .arg("--out")
                    .arg(&out),
            );
            out
        })
        .collect();
    let hover = scenario("hover.toml");
    let merged = dir.path().join("merged.parquet");
    let cases: [(&str, Vec<std::ffi::OsString>, &str); 3] = [
        (
            "run",
            vec![hover.into(), "--save".into(), dir.path().join("h.rrd").into()],
            "controller       channel",
        ),
        (
            "campaign",
            vec![
                "campaign".into(),
                file.clone().into(),
                "--out".into(),
                dir.path().join("c.parquet").into(),
            ],
            "95% Wilson",
        ),
        (
            "merge",
            vec![
                "campaign".into(),
                "merge".into(),
                shards[0].clone().into(),
                shards[1].clone().into(),
                "--out".into(),
                merged.into(),
            ],
            "95% Wilson",
        ),
    ];
    for (name, args, table) in cases {
        let loud = run_ok(quadviz().args(&args));
        assert!(
            String::from_utf8_lossy(&loud.stdout).contains(table),
            "{name} prints its table"
        );
        for quiet in ["-q", "--quiet"] {
            let output = run_ok(quadviz().args(&args).arg(quiet));
            assert!(
                output.stdout.is_empty(),
                "{name} {quiet}: {}",
                String::from_utf8_lossy(&output.stdout)
            );
            assert!(
                !String::from_utf8_lossy(&output.stderr).contains(table),
                "{name} {quiet}: {}",
                String::from_utf8_lossy(&output.stderr)
            );
        }
    }
}

/// Flags the README and the docs show that belong to other programs: cargo, rerun, sbatch,
/// kubectl, kubernetes-validate, valgrind, examples/figures.py.
const OTHER_PROGRAMS_FLAGS: &[&str] = &[
    "--release",
    "--bench",
    "--example",
    "--test",
    "--all-targets",
    "--profile",
    "--tool",
    "--headless",
    "--renderer",
    "--window-size",
    "--screenshot-to",
    "--serve-web",
    "--serve-grpc",
    "--parsable",
    "--array",
    "--dependency",
    "--wait",
    "--for",
    "--timeout",
    "--strict",
    "--campaign",
    "--ignore-signal",
];

/// What users read: README.md and every page under docs/.
fn user_docs() -> Vec<(PathBuf, String)> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = vec![root.join("README.md")];
    let mut pages: Vec<PathBuf> = std::fs::read_dir(root.join("docs"))
        .unwrap()
        .map(|entry| entry.unwrap().path())
        .filter(|path| path.extension().is_some_and(|ext| ext == "md"))
        .collect();
    pages.sort();
    files.extend(pages);
    files
        .into_iter()
        .map(|file| {
            let text = std::fs::read_to_string(&file).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
            (file, text)
        })
        .collect()
}

#[test]
fn every_flag_the_readme_and_the_docs_show_is_in_the_list() {
    let docs = user_docs();
    let mut unlisted: Vec<String> = docs
        .iter()
        .flat_map(|(file, text)| {
            let name = file
                .strip_prefix(env!("CARGO_MANIFEST_DIR"))
                .unwrap_or(file)
                .display()
                .to_string();
            text.split(|c: char| !(c.is_ascii_alphanumeric() || c == '-'))
                .filter(|word| word.starts_with("--") && word.len() > 2 && word.as_bytes()[2].is_ascii_lowercase())
                .filter(|flag| *flag != "--help") // end_to_end::help_explains_every_flag
                .filter(|flag| !FLAGS.iter().any(|(_, f, _)| f == flag) && !OTHER_PROGRAMS_FLAGS.contains(flag))
                .map(move |flag| format!("{flag} ({name})"))
        })
        .collect();
    unlisted.sort_unstable();
    unlisted.dedup();
    assert!(
        unlisted.is_empty(),
        "flags in README.md or docs/*.md with no entry in flags::FLAGS: {unlisted:?}"
    );
}
