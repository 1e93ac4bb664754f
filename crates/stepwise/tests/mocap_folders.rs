//! The program on a set drawn from several capture folders: `build-db`
//! with the default data uses `../shared/mocap` and `../shared/mocap-extra`
//! and says which clips it took from each and which it left out, the same
//! folders given with `--mocap` twice build the same database, `db-info`
//! lists them, composing on it writes one frame rate, and a folder given
//! twice is an error naming a clip, with nothing written.

#![allow(clippy::unwrap_used, clippy::expect_used)] // test code

mod common;

use common::{stepwise_command, text};

use std::ffi::OsStr;
use std::path::PathBuf;
use std::process::Output;

/// The program with the default capture folders (`STEPWISE_MOCAP` unset).
fn stepwise<I, S>(args: I) -> Output
where
    I: IntoIterator<Item = S>,
    S: AsRef<OsStr>,
{
    stepwise_command(args)
        .env_remove(mocap_io::data::ENV_VAR)
        .output()
        .expect("run stepwise")
}

/// The two default folders, or `None` with a notice.
fn roots() -> Option<Vec<PathBuf>> {
    let roots = mocap_io::data::mocap_roots(&[]).ok()?;
    if roots.roots().len() < 2 {
        eprintln!(
            "skipped: no ../shared/mocap-extra among {}",
            roots.describe()
        );
        return None;
    }
    Some(roots.roots().to_vec())
}

#[test]
fn build_db_uses_every_folder_and_db_info_lists_them() {
    let Some(roots) = roots() else { return };
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("cmu.stepdb");
    let o = stepwise([OsStr::new("build-db"), OsStr::new("--out"), db.as_os_str()]);
    let out = text(&o.stdout);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(out.contains("clips used: 63, left out: 1"), "{out}");
    assert!(
        out.contains("frame rate: 30 fps (the rate of most clips: 39 at 30 fps, 24 at 120 fps"),
        "{out}"
    );
    assert!(out.contains("24 clips used (24 resampled)"), "{out}");
    assert!(
        out.contains("left out cmu-deepmimic/amass_walk_to_ready.bvh: left out by the manifest"),
        "{out}"
    );
    // The same folders named with --mocap, twice: the same database.
    let again = dir.path().join("again.stepdb");
    let mut args = vec![OsStr::new("build-db")];
    for r in &roots {
        args.extend([OsStr::new("--mocap"), r.as_os_str()]);
    }
    args.extend([OsStr::new("--out"), again.as_os_str()]);
    let o = stepwise(&args);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let info = |p: &std::path::Path| {
        let o = stepwise([OsStr::new("db-info"), p.as_os_str()]);
        assert!(o.status.success(), "{}", text(&o.stderr));
        text(&o.stdout)
    };
    let summary = info(&db);
    assert_eq!(summary, info(&again));
    for r in &roots {
        assert!(
            summary.contains(&format!("  {}: ", r.display())),
            "{} not listed:\n{summary}",
            r.display()
        );
    }
    assert!(
        summary.contains("sie_run_forward12.bvh (634 frames, resampled from 120 fps"),
        "{summary}"
    );
    assert!(
        summary.contains("left out cmu-deepmimic/amass_walk_to_ready.bvh"),
        "{summary}"
    );
    // Composing on it writes one frame rate.
    let example =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/walk-run-walk.json");
    let bvh = dir.path().join("out.bvh");
    let report = dir.path().join("out.json");
    let o = stepwise([
        OsStr::new("compose"),
        example.as_os_str(),
        OsStr::new("--db"),
        db.as_os_str(),
        OsStr::new("--out"),
        bvh.as_os_str(),
        OsStr::new("--report"),
        report.as_os_str(),
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let written = std::fs::read_to_string(&bvh).unwrap();
    let times: Vec<&str> = written
        .lines()
        .filter(|l| l.starts_with("Frame Time:"))
        .collect();
    assert_eq!(times, ["Frame Time: 0.0333333"]);
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    assert!(
        (r["frame_time"].as_f64().unwrap() - 1.0 / 30.0).abs() < 1e-6,
        "{}",
        r["frame_time"]
    );
}

#[test]
fn a_folder_given_twice_is_an_error_naming_a_clip() {
    let Some(roots) = roots() else { return };
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("twice.stepdb");
    let o = stepwise([
        OsStr::new("build-db"),
        OsStr::new("--mocap"),
        roots[1].as_os_str(),
        OsStr::new("--mocap"),
        roots[1].as_os_str(),
        OsStr::new("--out"),
        db.as_os_str(),
    ]);
    assert!(!o.status.success());
    let e = text(&o.stderr);
    assert!(
        e.contains("clip cmu-deepmimic/amass_ready_to_walk.bvh is in more than one capture folder"),
        "{e}"
    );
    assert!(!db.exists());
}
