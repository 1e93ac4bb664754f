//! Helpers shared by the integration tests of this crate (`mod common;`)
//! and of the `stepwise` crate (its `tests/common` includes this module).
//!
//! [`check_in_threejs`] opens a BVH file with three.js's BVHLoader under
//! node through `scripts/threejs-bvh/check.mjs`, whose packages `npm ci
//! --prefix scripts/threejs-bvh` installs. Without node or those packages it
//! prints a notice and returns `None`, except under CI (the `CI` environment
//! variable set), where it panics.

// Each test binary uses only some of these helpers.
#![allow(dead_code)]
#![allow(clippy::unwrap_used, clippy::expect_used)] // test code: a failed unwrap is a failed test

use std::path::{Path, PathBuf};
use std::process::Command;

pub mod shared;
pub mod stages;

/// The workspace root (this crate is `crates/composer`).
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The joint names of `skeleton`, in order.
pub fn joint_names(skeleton: &mocap_io::Skeleton) -> Vec<&str> {
    skeleton.joints().iter().map(|j| j.name.as_str()).collect()
}

pub fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

pub fn in_ci() -> bool {
    std::env::var_os("CI").is_some()
}

/// `check.mjs` when node and the npm packages are there. Otherwise `None`
/// after a notice, or a panic under CI.
pub fn threejs_checker() -> Option<PathBuf> {
    let dir = workspace_root().join("scripts/threejs-bvh");
    let missing = match Command::new("node").arg("--version").output() {
        Err(e) => Some(format!("`node` cannot be run ({e})")),
        Ok(out) if !out.status.success() => Some("`node --version` failed".to_string()),
        Ok(_) if !dir.join("node_modules/three").is_dir() => Some(format!(
            "{} is missing",
            dir.join("node_modules/three").display()
        )),
        Ok(_) => None,
    };
    match missing {
        None => Some(dir.join("check.mjs")),
        Some(why) => {
            let msg = format!(
                "{why}: install node and run `npm ci --prefix scripts/threejs-bvh` \
                 in the workspace root to check BVH output with three.js's BVHLoader"
            );
            assert!(!in_ci(), "CI is set: {msg}");
            eprintln!("skipped: {msg}");
            None
        }
    }
}

/// Opens `bvh` with three.js's BVHLoader and checks that it reads the same
/// frame count, frame time and joint names (End Sites left out, depth-first
/// order) as `mocap_io::bvh::read_file`. Panics with the checker's message on
/// any difference, a loader exception or a loader complaint. Returns the
/// checker's JSON report, or `None` when the check was skipped (no node or
/// npm packages outside CI; a notice is printed).
pub fn check_in_threejs(bvh: &Path) -> Option<serde_json::Value> {
    let script = threejs_checker()?;
    let loaded = mocap_io::bvh::read_file(bvh)
        .unwrap_or_else(|e| panic!("{}: mocap_io cannot read it: {e}", bvh.display()));
    let clip = &loaded.clip;
    let joints = joint_names(clip.skeleton());
    for name in &joints {
        assert!(
            !name.contains(','),
            "{}: joint name `{name}` has a comma, which check.mjs --joints cannot carry",
            bvh.display()
        );
    }
    let out = Command::new("node")
        .arg(&script)
        .arg(bvh)
        .args(["--frames", &clip.frame_count().to_string()])
        .args(["--joints", &joints.join(",")])
        .output()
        .expect("run node");
    let (stdout, stderr) = (text(&out.stdout), text(&out.stderr));
    assert!(
        out.status.success(),
        "three.js's BVHLoader disagrees with mocap_io on {} ({}):\n{stderr}{stdout}",
        bvh.display(),
        out.status
    );
    let report: serde_json::Value = serde_json::from_str(stdout.trim())
        .unwrap_or_else(|e| panic!("check.mjs printed no JSON line ({e}):\n{stdout}"));
    assert_eq!(report["ok"], true, "{report}");
    assert_eq!(report["frames"], clip.frame_count(), "{report}");
    // BVHLoader keeps key times as float32: compare to float32 precision.
    if let Some(t) = report["frame_time"].as_f64() {
        let want = clip.frame_time();
        assert!(
            (t - want).abs() <= 1e-6 * want.abs().max(1.0),
            "{}: BVHLoader's frame time {t} s, mocap_io's {want} s",
            bvh.display()
        );
    }
    Some(report)
}

/// A path (found by composing random ones) whose feet cannot all be
/// placed: it begins mid-stride with the feet 1.98 m apart, farther than
/// legs span, so the left foot cannot stand on footprint 0 while the right
/// stands on footprint 1 (no stride is beyond the database's longest step,
/// so strict mode's correction lets it through). Earlier paths here, a
/// 2.65 m stride up a 0.17 m step and a running stride landing 1.8 m from
/// its support, are now recognised as a run and a leap, and placed.
pub const UNPLACED: &str = r#"{"footprints": [
  {"foot": "left", "position": [-4.240531054672407, 0.0, 6.405124857207497], "heading_deg": 3.6421924569219364},
  {"foot": "right", "position": [-4.26693295938229, 0.0, 8.384978594383176], "heading_deg": 10.182840540656908},
  {"foot": "left", "position": [-3.8825750284730183, 0.0, 8.341616631701156], "heading_deg": 6.436700368743086}
]}"#;
