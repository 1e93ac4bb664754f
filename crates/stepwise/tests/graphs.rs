//! `stepwise graphs DB --plot DIR` on the shared cmu-deepmimic database:
//! the summary names what is learned and what falls back, every learned
//! pair gets an SVG and a PNG of Figure 8, and bad input is one clear error.

#![allow(clippy::unwrap_used, clippy::expect_used)] // test code

mod common;

use common::{stepwise, text};

use std::ffi::OsStr;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;
use step_db::build::{BuildOptions, build_and_save};

/// The cmu-deepmimic database, built once into Cargo's scratch folder for
/// integration tests (overwritten atomically on every run).
fn database() -> &'static Path {
    static DB: OnceLock<PathBuf> = OnceLock::new();
    DB.get_or_init(|| {
        let path = Path::new(env!("CARGO_TARGET_TMPDIR")).join("graphs-cmu-deepmimic.stepdb");
        let mocap = mocap_io::data::mocap_dir(None).expect("the shared captures");
        let opts = BuildOptions::new(mocap, "cmu-deepmimic").unwrap();
        build_and_save(&opts, &path).unwrap();
        path
    })
}

/// Width and height from a PNG's IHDR chunk.
fn png_size(bytes: &[u8]) -> Option<(u32, u32)> {
    let sig = [0x89, b'P', b'N', b'G', 0x0d, 0x0a, 0x1a, 0x0a];
    if bytes.len() < 24 || bytes[..8] != sig || &bytes[12..16] != b"IHDR" {
        return None;
    }
    let be = |i: usize| u32::from_be_bytes([bytes[i], bytes[i + 1], bytes[i + 2], bytes[i + 3]]);
    Some((be(16), be(20)))
}

#[test]
fn graphs_prints_the_summary_and_draws_every_learned_pair() {
    let out = tempfile::tempdir().unwrap();
    let plots = out.path().join("figure-8");
    let o = stepwise([
        OsStr::new("graphs"),
        database().as_os_str(),
        OsStr::new("--plot"),
        plots.as_os_str(),
    ]);
    let stdout = text(&o.stdout);
    assert!(o.status.success(), "{}\n{stdout}", text(&o.stderr));
    for line in [
        "transition graphs of set cmu-deepmimic",
        "learned:",
        "  walk → run: 3 steps",
        "  run → jump: 2 steps",
        "cmu-deepmimic/127_04.bvh",
        "reversed (inverse learned, the paper's rule):",
        "fall back (no example in the data):",
        "walk → stairs: direct or ramp",
        "wrote 14 plots of 7 graphs",
    ] {
        assert!(stdout.contains(line), "stdout lacks `{line}`:\n{stdout}");
    }
    let mut names: Vec<String> = std::fs::read_dir(&plots)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    for pair in [
        "jump-to-run",
        "jump-to-walk",
        "leap-to-run",
        "run-to-jump",
        "run-to-leap",
        "run-to-walk",
        "walk-to-run",
    ] {
        for ext in ["png", "svg"] {
            let name = format!("{pair}.{ext}");
            assert!(names.contains(&name), "{name} missing from {names:?}");
        }
    }
    assert_eq!(names.len(), 14, "{names:?}");
    let png = std::fs::read(plots.join("walk-to-run.png")).unwrap();
    assert_eq!(png_size(&png), Some((900, 600)));
    let svg = std::fs::read_to_string(plots.join("walk-to-run.svg")).unwrap();
    assert!(svg.starts_with("<svg"), "{}", &svg[..80.min(svg.len())]);
    for t in [
        "walk → run: 3 steps",
        "required footprints",
        "root speed (m/s)",
        "127_04",
        "mean root speed",
    ] {
        assert!(svg.contains(t), "the SVG lacks `{t}`");
    }
    // Without --plot: the summary only.
    let o = stepwise([OsStr::new("graphs"), database().as_os_str()]);
    assert!(o.status.success());
    assert!(text(&o.stdout).contains("walk → run: 3 steps"));
    assert!(!text(&o.stdout).contains("wrote"));
}

#[test]
fn bad_input_is_one_line_on_stderr() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("missing.stepdb");
    let garbage = dir.path().join("garbage.stepdb");
    std::fs::write(&garbage, b"not a database").unwrap();
    let blocked = dir.path().join("a-file");
    std::fs::write(&blocked, b"x").unwrap();
    let cases: [(Vec<&OsStr>, &str); 3] = [
        (
            vec![OsStr::new("graphs"), missing.as_os_str()],
            "missing.stepdb",
        ),
        (
            vec![OsStr::new("graphs"), garbage.as_os_str()],
            "not a stepwise step database",
        ),
        (
            vec![
                OsStr::new("graphs"),
                database().as_os_str(),
                OsStr::new("--plot"),
                blocked.as_os_str(),
            ],
            "a-file",
        ),
    ];
    for (args, expect) in cases {
        let o = stepwise(&args);
        let err = text(&o.stderr);
        assert!(!o.status.success(), "{args:?} succeeded");
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.starts_with("error: ") && err.contains(expect), "{err}");
    }
}
