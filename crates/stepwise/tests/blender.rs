#![allow(clippy::unwrap_used, clippy::expect_used)] // test code: a failed unwrap is a failed test

//! Composed animation opens in Blender: `stepwise compose` of
//! `examples/mixed.json` on cmu-deepmimic (13 joints, no toes) and of
//! `examples/walk-run-walk.json` on bandai-namco (22 joints with toes),
//! written as BVH and as GLB, is imported by Blender's own importers
//! (headless, `scripts/blender/check.py`), and what Blender reads — bone
//! names, frame range and rate, and every bone's world position at a few
//! times across the clip — matches `mocap_io`'s forward kinematics of the
//! BVH (Blender's world is Z up: `(x, y, z)` here is `(x, −z, y)` there).
//!
//! Blender comes from the system packages (`blender`, and `python3-numpy`
//! for its glTF importer; `.ci/run` installs them when missing). Without
//! Blender the tests print a notice and pass, except under CI (the `CI`
//! environment variable set), where they fail. Without the shared captures
//! they print a notice and pass.

mod common;

use common::{in_ci, joint_names, stepwise_in as stepwise, text, workspace_root};
use glam::DVec3;
use mocap_io::Clip;
use mocap_io::fk::ClipPositions;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Blender reads float32 and interpolates at subframes: 1 mm.
const TOLERANCE_M: f64 = 1e-3;

/// True when `blender` runs; otherwise a notice (or a panic under CI).
fn blender_available() -> bool {
    // Its glTF importer needs numpy in Blender's Python.
    let missing = match Command::new("blender")
        .args(["-b", "--factory-startup", "--python-exit-code", "1"])
        .args(["--python-expr", "import numpy"])
        .output()
    {
        Err(e) => Some(format!("`blender` cannot be run ({e})")),
        Ok(out) if !out.status.success() => {
            Some("Blender runs but its Python cannot import numpy".to_string())
        }
        Ok(_) => None,
    };
    match missing {
        None => true,
        Some(why) => {
            let msg = format!(
                "{why}: install Blender (Debian: `apt-get install blender python3-numpy`) \
                 to check that composed BVH and glTF files open in Blender"
            );
            assert!(!in_ci(), "CI is set: {msg}");
            eprintln!("skipped: {msg}");
            false
        }
    }
}

/// What Blender read from `file` at `times` (seconds).
fn blender_report(file: &Path, times: &[f64]) -> Value {
    let out_json = file.with_extension("blender.json");
    let times: Vec<String> = times.iter().map(|t| format!("{t:.9}")).collect();
    let out = Command::new("blender")
        .args(["-b", "--factory-startup", "--python"])
        .arg(workspace_root().join("scripts/blender/check.py"))
        .arg("--")
        .arg(file)
        .arg(&out_json)
        .arg(times.join(","))
        .output()
        .expect("run blender");
    let report: Value = std::fs::read_to_string(&out_json)
        .ok()
        .and_then(|s| serde_json::from_str(&s).ok())
        .unwrap_or_else(|| {
            panic!(
                "Blender wrote no report for {} ({}):\n{}{}",
                file.display(),
                out.status,
                text(&out.stderr),
                text(&out.stdout)
            )
        });
    assert!(
        report.get("error").is_none() && out.status.success(),
        "Blender could not import {}: {}",
        file.display(),
        report["error"].as_str().unwrap_or("(no message)")
    );
    report
}

/// `examples/EXAMPLE` composed on the database of `set` to `dir/EXAMPLE.bvh`
/// and `dir/EXAMPLE.glb`, and the BVH read back.
fn composed(dir: &Path, set: &str, example: &str) -> Option<(PathBuf, PathBuf, Clip)> {
    let mocap = match mocap_io::data::mocap_dir(None) {
        Ok(m) => m,
        Err(e) => {
            eprintln!("skipped: {e}");
            return None;
        }
    };
    let input = workspace_root().join("examples").join(example);
    let stem = format!("{set}-{}", example.trim_end_matches(".json"));
    let (bvh, glb) = (
        dir.join(format!("{stem}.bvh")),
        dir.join(format!("{stem}.glb")),
    );
    for out in [&bvh, &glb] {
        stepwise(
            &[
                "compose".as_ref(),
                input.as_os_str(),
                "--mocap".as_ref(),
                mocap.as_os_str(),
                "--set".as_ref(),
                set.as_ref(),
                "--out".as_ref(),
                out.as_os_str(),
            ],
            dir,
        );
    }
    let clip = mocap_io::bvh::read_file(&bvh).unwrap().clip;
    Some((bvh, glb, clip))
}

/// The bone names in Blender's report.
fn bone_names(report: &Value) -> Vec<&str> {
    report["bones"]
        .as_array()
        .expect("bones")
        .iter()
        .map(|b| b.as_str().expect("a bone name"))
        .collect()
}

/// Sampled frames: first, a third, two thirds, last.
fn sample_frames(clip: &Clip) -> Vec<usize> {
    let n = clip.frame_count();
    vec![0, n / 3, 2 * n / 3, n - 1]
}

/// Every joint's position in Blender's report at each sampled frame equals
/// forward kinematics of the BVH.
fn check_positions(report: &Value, clip: &Clip, frames: &[usize], what: &str) -> f64 {
    let fk = ClipPositions::compute(clip);
    let mut worst: f64 = 0.0;
    for (k, &f) in frames.iter().enumerate() {
        let bones = &report["frames"][k];
        for (j, joint) in clip.skeleton().joints().iter().enumerate() {
            let p = bones[&joint.name]
                .as_array()
                .unwrap_or_else(|| panic!("{what}: no bone `{}` at frame {f}", joint.name));
            let v: Vec<f64> = p.iter().map(|x| x.as_f64().unwrap()).collect();
            let theirs = DVec3::new(v[0], v[2], -v[1]);
            let d = (theirs - fk.joint(f, j)).length();
            assert!(
                d <= TOLERANCE_M,
                "{what}: bone `{}` at frame {f} is {d} from mocap_io's FK",
                joint.name
            );
            worst = worst.max(d);
        }
    }
    worst
}

#[test]
fn composed_bvh_and_glb_open_in_blender_with_the_same_motion() {
    if !blender_available() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    // The 13-joint skeleton without toes, and the 22-joint one with toes
    // whose capture carries its motion below a static root.
    for (set, example) in [
        ("cmu-deepmimic", "mixed.json"),
        ("bandai-namco", "walk-run-walk.json"),
    ] {
        let Some((bvh, glb, clip)) = composed(dir.path(), set, example) else {
            return;
        };
        check_in_blender(&bvh, &glb, &clip, &format!("{set} {example}"));
    }
}

fn check_in_blender(bvh: &Path, glb: &Path, clip: &Clip, what: &str) {
    let names = joint_names(clip.skeleton());
    let frames = sample_frames(clip);
    let times: Vec<f64> = frames
        .iter()
        .map(|&f| f as f64 * clip.frame_time())
        .collect();
    let duration = (clip.frame_count() - 1) as f64 * clip.frame_time();

    // BVH: one bone per joint in file order, frames 1..=n at the file's rate.
    let r = blender_report(bvh, &times);
    let bones = bone_names(&r);
    assert_eq!(bones, names, "BVH: Blender's bones");
    let range = r["frame_range"].as_array().unwrap();
    assert_eq!(range[0].as_f64(), Some(1.0), "BVH: {r}");
    assert_eq!(
        range[1].as_f64(),
        Some(clip.frame_count() as f64),
        "BVH frame range"
    );
    let fps = r["fps"].as_f64().unwrap();
    assert!(
        (fps * clip.frame_time() - 1.0).abs() < 1e-4,
        "BVH: Blender's rate {fps} fps, the file's frame time {} s",
        clip.frame_time()
    );
    let worst_bvh = check_positions(&r, clip, &frames, &format!("{what}: BVH"));

    // GLB: the joints (plus one `_end` leaf per End Site), animated over the
    // clip's duration at Blender's scene rate.
    let r = blender_report(glb, &times);
    let bones = bone_names(&r);
    let end_leaves: Vec<&str> = bones
        .iter()
        .copied()
        .filter(|b| !names.contains(b) && b.ends_with("_end"))
        .collect();
    assert_eq!(
        end_leaves.len() + names.len(),
        bones.len(),
        "GLB: bones that are neither joints nor End Site leaves among {bones:?}"
    );
    assert_eq!(
        end_leaves.len(),
        clip.skeleton().end_sites().len(),
        "GLB: End Site leaves among {bones:?}"
    );
    let kept: Vec<&str> = bones
        .iter()
        .copied()
        .filter(|b| names.contains(b))
        .collect();
    assert_eq!(kept, names, "GLB: Blender's bones for the joints");
    let fps = r["fps"].as_f64().unwrap();
    let range = r["frame_range"].as_array().unwrap();
    let (start, end) = (range[0].as_f64().unwrap(), range[1].as_f64().unwrap());
    assert!(
        start.abs() < 1e-6 && (end / fps - duration).abs() < 1e-3,
        "GLB: frames {start}..{end} at {fps} fps, the clip lasts {duration} s"
    );
    let worst_glb = check_positions(&r, clip, &frames, &format!("{what}: GLB"));
    eprintln!(
        "{what}: Blender {}: {} joints, {} frames; largest distance from mocap_io's FK at frames {frames:?}: BVH {:.2e}, GLB {:.2e}",
        r["blender"],
        names.len(),
        clip.frame_count(),
        worst_bvh,
        worst_glb
    );
}

/// A clip retargeted onto another skeleton (`stepwise retarget`: the
/// humanoid3d walk `02_02` onto cmu `01_01`'s 31 joints), as BVH and
/// exported to GLB, opens in Blender with the target's joint names and the
/// same motion.
#[test]
fn a_retargeted_clip_opens_in_blender_with_the_targets_joints() {
    if !blender_available() {
        return;
    }
    let Some([input, character]) =
        common::shared::shared_clips(["cmu-deepmimic/02_02.bvh", "cmu-hahne/01_01.bvh"])
    else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let (bvh, glb) = (
        dir.path().join("onto-cmu.bvh"),
        dir.path().join("onto-cmu.glb"),
    );
    stepwise(
        &[
            "retarget".as_ref(),
            input.as_os_str(),
            "--character".as_ref(),
            character.as_os_str(),
            "--out".as_ref(),
            bvh.as_os_str(),
        ],
        dir.path(),
    );
    stepwise(
        &[
            "export".as_ref(),
            bvh.as_os_str(),
            "--out".as_ref(),
            glb.as_os_str(),
        ],
        dir.path(),
    );
    let clip = mocap_io::bvh::read_file(&bvh).unwrap().clip;
    let target = mocap_io::bvh::read_file(&character).unwrap().clip;
    assert_eq!(
        joint_names(clip.skeleton()),
        joint_names(target.skeleton()),
        "the retargeted clip's joints"
    );
    check_in_blender(&bvh, &glb, &clip, "02_02 onto cmu 01_01");
}
