#![allow(clippy::unwrap_used, clippy::expect_used)] // test code: a failed unwrap is a failed test

//! BVH written by stepwise opens in three.js's BVHLoader with the frame count,
//! frame time and joint names that `mocap_io` reads back from the same file.
//!
//! The loader runs under node through `scripts/threejs-bvh/check.mjs`, whose
//! packages `npm ci --prefix scripts/threejs-bvh` installs. Without node or
//! those packages the tests print a notice and pass, except under CI (the `CI`
//! environment variable set), where they fail.
//!
//! To check another output, write it to a file and call
//! [`common::check_in_threejs`] on it (see `converted_clip_opens_in_threejs`).

mod common;

use common::{check_in_threejs, text};
use std::process::Command;

#[test]
fn converted_clip_opens_in_threejs() {
    let mocap = match mocap_io::data::mocap_dir(None) {
        Ok(dir) => dir,
        Err(e) => {
            eprintln!("skipped: {e}");
            return;
        }
    };
    let input = mocap.join("cmu-deepmimic/127_04.bvh");
    if !input.is_file() {
        eprintln!("skipped: {} is missing", input.display());
        return;
    }
    let dir = tempfile::Builder::new()
        .prefix("stepwise-threejs-")
        .tempdir()
        .expect("temp dir");
    let out_path = dir.path().join("127_04.bvh");
    let out = Command::new(env!("CARGO_BIN_EXE_stepwise"))
        .arg("convert")
        .arg(&input)
        .arg("--out")
        .arg(&out_path)
        .output()
        .expect("run stepwise");
    assert!(
        out.status.success(),
        "stepwise convert failed:\n{}",
        text(&out.stderr)
    );
    if let Some(report) = check_in_threejs(&out_path) {
        println!("three.js BVHLoader: {report}");
        assert_eq!(
            report["joints"].as_array().map(Vec::len),
            Some(13),
            "{report}"
        );
    }
}
