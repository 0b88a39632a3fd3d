//! The paper's figures: `examples/figures.py` draws a recording (read with Rerun's Python
//! dataframe API) and a campaign's results, and every file it says it wrote is a real figure.
//! Needs `python3` with examples/requirements.txt on PATH (the test command's virtual
//! environment).

use std::collections::BTreeSet;
use std::fs::File;
use std::io::BufReader;
use std::path::{Path, PathBuf};
use std::process::Command;

use crate::common::{quadviz, run_ok, scenario, write_paper_lasting};

/// SMC's and SMC-BLF's colours (scenarios/paper.toml leaves them at their defaults).
const CONTROLLER_COLORS: [[u8; 3]; 2] = [[230, 75, 53], [55, 126, 220]];
/// The constraint's colour (`+h_c`, `−h_c`), as the recording styles it.
const CONSTRAINT_COLOR: [u8; 3] = [200, 30, 30];
/// figures.py draws at 200 dpi: a channel is 6.4 × 6.4 in, the margins 6.4 × (1.2 + 1.3 per
/// controller) in.
const CHANNEL_SIZE: (u32, u32) = (1280, 1280);
const MARGINS_SIZE: (u32, u32) = (1280, 760);

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// A campaign of 12 runs in `dir`: the paper shortened to 2 s, random phases, and roll's initial
/// value partly beyond the barrier (0.1 ± 0.25), so that some runs are rejected and SMC leaves
/// its constraint in some.
fn tiny_campaign(dir: &Path) -> PathBuf {
    write_paper_lasting(dir, "short.toml", 2.0);
    let path = dir.join("tiny.toml");
    std::fs::write(
        &path,
        r#"base = "short.toml"
runs = 12
seed = 7

[[vary]]
field = "channels.*.disturbance.phase"
uniform = [0.0, 6.283185307179586]

[[vary]]
field = "channels.roll.initial.value"
uniform = [-0.2, 0.4]
"#,
    )
    .unwrap();
    path
}

/// An 8-bit RGBA PNG (what matplotlib's Agg writes): (width, height, RGB of each pixel).
fn decode_png(path: &Path) -> (u32, u32, Vec<[u8; 3]>) {
    let mut reader = png::Decoder::new(BufReader::new(File::open(path).unwrap()))
        .read_info()
        .unwrap_or_else(|e| panic!("{}: not a PNG: {e}", path.display()));
    let (width, height) = (reader.info().width, reader.info().height);
    assert_eq!(
        (reader.info().color_type, reader.info().bit_depth),
        (png::ColorType::Rgba, png::BitDepth::Eight),
        "{}",
        path.display()
    );
    let mut buf = vec![0; width as usize * height as usize * 4];
    reader.next_frame(&mut buf).unwrap();
    let pixels = buf.chunks_exact(4).map(|p| [p[0], p[1], p[2]]).collect();
    (width, height, pixels)
}

/// A figure, not a blank page: a good share of it drawn, anti-aliased (many colours), and each
/// controller's colour in it (and the constraint's, in a channel's figure).
fn assert_png_is_a_figure(path: &Path, size: (u32, u32), colors: &[[u8; 3]]) {
    let (width, height, pixels) = decode_png(path);
    assert_eq!((width, height), size, "{}", path.display());
    let drawn = pixels.iter().filter(|p| **p != [255, 255, 255]).count();
    assert!(
        drawn * 10 > pixels.len(),
        "{}: only {drawn} of {} pixels drawn",
        path.display(),
        pixels.len()
    );
    let distinct: BTreeSet<[u8; 3]> = pixels.iter().copied().collect();
    assert!(distinct.len() >= 100, "{}: {} colours", path.display(), distinct.len());
    for color in colors {
        let count = pixels.iter().filter(|p| *p == color).count();
        assert!(count >= 1000, "{}: {count} pixels of {color:?}", path.display());
    }
}

/// A vector figure: a whole SVG document, drawn with paths, in the controllers' colours.
fn assert_svg_is_a_figure(path: &Path) {
    let text = std::fs::read_to_string(path).unwrap();
    assert!(text.len() > 20_000, "{}: {} bytes", path.display(), text.len());
    assert!(
        text.starts_with("<?xml") && text.contains("<svg ") && text.trim_end().ends_with("</svg>"),
        "{}",
        path.display()
    );
    assert_eq!(
        text.matches("<g>").count() + text.matches("<g ").count(),
        text.matches("</g>").count(),
        "{}: every group closed",
        path.display()
    );
    assert!(text.matches("<path").count() >= 20, "{}", path.display());
    for hex in ["#e64b35", "#377edc"] {
        assert!(text.contains(hex), "{}: no {hex}", path.display());
    }
}

#[test]
fn figures_py_draws_the_papers_figures_from_a_recording_and_a_campaign() {
    let dir = tempfile::tempdir().unwrap();
    let rrd = dir.path().join("paper.rrd");
    run_ok(quadviz().arg(scenario("paper.toml")).arg("--save").arg(&rrd).arg("-q"));
    let results = dir.path().join("tiny.parquet");
    run_ok(
        quadviz()
            .args(["campaign", "-q"])
            .arg(tiny_campaign(dir.path()))
            .arg("--out")
            .arg(&results),
    );
    let out = dir.path().join("figures");
    let output = crate::common::run(
        Command::new("python3")
            .arg(root().join("examples/figures.py"))
            .arg(&rrd)
            .arg(&out)
            .arg("--campaign")
            .arg(&results),
    );
    assert!(
        output.status.success(),
        "figures.py failed ({:?}); is examples/requirements.txt installed \
         (python3 -m venv target/py && target/py/bin/pip install -r examples/requirements.txt)?\n\
         stdout:\n{}\nstderr:\n{}",
        output.status,
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    );

    // It prints what it wrote, one path a line: a PNG and an SVG per figure, and nothing else in
    // the folder.
    let written: Vec<PathBuf> = String::from_utf8(output.stdout)
        .unwrap()
        .lines()
        .map(PathBuf::from)
        .collect();
    let expected: BTreeSet<String> = ["roll", "pitch", "yaw", "altitude", "margins"]
        .iter()
        .flat_map(|stem| [format!("{stem}.png"), format!("{stem}.svg")])
        .collect();
    let names: BTreeSet<String> = written
        .iter()
        .map(|p| {
            assert_eq!(p.parent(), Some(out.as_path()), "{}", p.display());
            p.file_name().unwrap().to_string_lossy().into_owned()
        })
        .collect();
    assert_eq!((written.len(), &names), (expected.len(), &expected));
    let on_disk: BTreeSet<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(on_disk, expected);

    for path in &written {
        let stem = path.file_stem().unwrap().to_string_lossy();
        match path.extension().and_then(|e| e.to_str()) {
            Some("png") if stem == "margins" => assert_png_is_a_figure(path, MARGINS_SIZE, &CONTROLLER_COLORS),
            Some("png") => assert_png_is_a_figure(
                path,
                CHANNEL_SIZE,
                &[CONTROLLER_COLORS[0], CONTROLLER_COLORS[1], CONSTRAINT_COLOR],
            ),
            Some("svg") => assert_svg_is_a_figure(path),
            _ => panic!("{}: neither PNG nor SVG", path.display()),
        }
    }
}
