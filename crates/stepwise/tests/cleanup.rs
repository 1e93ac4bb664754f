//! `stepwise cleanup` on every shared clip with its own footprints, and with
//! footprint files. The acceptance numbers of the footskate stage are
//! measured here from the written BVH files, not taken from the reports.
//! Run with `--nocapture` to see the per-clip table.

#![allow(clippy::unwrap_used, clippy::expect_used)] // test code: a failed unwrap is a failed test

use footskate_ik::metrics::{
    FootTracks, SkatingSettings, boundary_jump, foot_skating, motion_percentile, plant_drift,
};
use footskate_ik::{CleanupOptions, Legs, PlantConstraint};
use mocap_io::fk::ClipPositions;
use mocap_io::{Clip, FootJoints};
use serde_json::{Value, json};
use std::path::{Path, PathBuf};
use std::process::Command;

fn mocap() -> PathBuf {
    mocap_io::data::mocap_dir(None).unwrap_or_else(|e| panic!("{e}"))
}

fn stepwise(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_stepwise"))
        .args(args)
        .output()
        .expect("run stepwise")
}

fn run_ok(args: &[&str]) -> String {
    let out = stepwise(args);
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "stepwise {args:?} failed: {stderr}");
    stderr
}

/// A clip in metres and its feet, as the command reads it.
fn metres(path: &Path) -> (Clip, FootJoints) {
    let mut clip = mocap_io::bvh::read_file(path).unwrap().clip;
    let s = mocap_io::summary::summarize(&clip, &Default::default());
    clip.scale_lengths(s.metres_per_unit).unwrap();
    let feet = FootJoints::detect(clip.skeleton()).unwrap();
    (clip, feet)
}

fn read_json(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// The report's footprint entries as constraints.
fn constraints_of(report: &Value) -> Vec<PlantConstraint> {
    report["footprints"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| {
            serde_json::from_value(json!({
                "foot": f["foot"],
                "first_frame": f["planted_frames"][0],
                "last_frame": f["planted_frames"][1],
                "position": f["position"],
                "heading_deg": f["heading_deg"],
            }))
            .unwrap()
        })
        .collect()
}

struct Measured {
    plants: usize,
    drift_before: f64,
    drift_after: f64,
    skating_before: f64,
    skating_after: f64,
    jump: f64,
    p99: f64,
    bones_changed: f64,
}

/// Cleans `rel` with its own footprints and measures the result.
fn clean_and_measure(dir: &Path, rel: &str, tmp: &Path) -> Measured {
    let input = dir.join(rel);
    let stem = rel.replace(['/', '.'], "_");
    let out = tmp.join(format!("{stem}.bvh"));
    let report = tmp.join(format!("{stem}.json"));
    run_ok(&[
        "cleanup",
        input.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--report",
        report.to_str().unwrap(),
    ]);
    let report = read_json(&report);
    assert_eq!(report["footprints_from"], "detected");
    let constraints = constraints_of(&report);
    let (raw, feet) = metres(&input);
    let (cleaned, _) = metres(&out);
    assert_eq!(raw.frame_count(), cleaned.frame_count());
    assert_eq!(
        raw.skeleton(),
        cleaned.skeleton(),
        "{rel}: skeleton changed"
    );
    let (pr, pc) = (
        ClipPositions::compute(&raw),
        ClipPositions::compute(&cleaned),
    );
    let tracks =
        |p: &ClipPositions| FootTracks::from_positions(p, &feet, raw.frame_time()).unwrap();
    let (tr, tc) = (tracks(&pr), tracks(&pc));
    let (mut drift_before, mut drift_after) = (0.0_f64, 0.0_f64);
    for c in &constraints {
        drift_before = drift_before.max(
            plant_drift(tr.foot(c.foot), c.first_frame, c.last_frame)
                .unwrap()
                .max,
        );
        drift_after = drift_after.max(
            plant_drift(tc.foot(c.foot), c.first_frame, c.last_frame)
                .unwrap()
                .max,
        );
    }
    let settings = SkatingSettings::default();
    let legs = Legs::from_clip(&raw, &feet).unwrap();
    let s = raw.skeleton();
    let (left, right) = (legs.left.joints(s), legs.right.joints(s));
    let window = (CleanupOptions::default().blend_s / raw.frame_time()).round() as usize;
    let jump = boundary_jump(&pr, &pc, &constraints, window, [&left, &right]).unwrap();
    // Bone lengths: every joint's distance to its parent, every frame.
    let mut bones_changed: f64 = 0.0;
    for f in 0..raw.frame_count() {
        for (j, joint) in s.joints().iter().enumerate() {
            if let Some(p) = joint.parent {
                let a = (pr.joint(f, j) - pr.joint(f, p)).length();
                let b = (pc.joint(f, j) - pc.joint(f, p)).length();
                bones_changed = bones_changed.max((a - b).abs());
            }
        }
    }
    Measured {
        plants: constraints.len(),
        drift_before,
        drift_after,
        skating_before: foot_skating(&tr, &settings).ratio,
        skating_after: foot_skating(&tc, &settings).ratio,
        jump: jump.max_m_per_frame,
        p99: motion_percentile(&pr, 0.99),
        bones_changed,
    }
}

#[test]
fn every_shared_clip_keeps_its_planted_feet_still() {
    let dir = mocap();
    let tmp = tempfile::tempdir().unwrap();
    let files = mocap_io::data::bvh_files(&dir).unwrap();
    assert!(
        files.len() >= 60,
        "expected the shared clips under {}",
        dir.display()
    );
    println!(
        "{:52} {:>6} {:>17} {:>15} {:>19}",
        "clip", "plants", "drift mm/frame", "skating ratio", "jump / p99 mm/frame"
    );
    let mut failures = Vec::new();
    let (mut skating_before, mut skating_after) = (0.0, 0.0);
    for path in &files {
        let rel = path
            .strip_prefix(&dir)
            .unwrap()
            .to_string_lossy()
            .replace('\\', "/");
        let m = clean_and_measure(&dir, &rel, tmp.path());
        skating_before += m.skating_before;
        skating_after += m.skating_after;
        println!(
            "{rel:52} {:>6} {:>7.2} → {:<7.4} {:.3} → {:.3} {:>7.1} / {:<7.1}",
            m.plants,
            m.drift_before,
            m.drift_after,
            m.skating_before,
            m.skating_after,
            m.jump * 1000.0,
            m.p99 * 1000.0
        );
        if m.drift_after > 1.0 {
            failures.push(format!(
                "{rel}: planted ankle drift {:.3} mm/frame",
                m.drift_after
            ));
        }
        if m.skating_after >= m.skating_before {
            failures.push(format!(
                "{rel}: skating ratio {:.4} → {:.4}",
                m.skating_before, m.skating_after
            ));
        }
        let limit = m.p99;
        if m.jump > limit {
            failures.push(format!(
                "{rel}: jump at plant boundaries {:.1} mm/frame > {:.1}",
                m.jump * 1000.0,
                limit * 1000.0
            ));
        }
        // BVH stores rotations as Euler angles in text: lengths survive to
        // the writer's precision, far below a micrometre.
        if m.bones_changed > 1e-6 {
            failures.push(format!(
                "{rel}: a bone changed length by {} m",
                m.bones_changed
            ));
        }
    }
    let n = files.len() as f64;
    println!(
        "mean skating ratio {:.4} → {:.4}",
        skating_before / n,
        skating_after / n
    );
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn footprint_files_are_matched_to_plants() {
    let dir = mocap();
    let clip = dir.join("cmu-deepmimic/07_03.bvh");
    let clip = clip.to_str().unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let path = |name: &str| tmp.path().join(name).to_str().unwrap().to_owned();
    run_ok(&["footprints", clip, "--out", &path("own.json")]);
    let own = read_json(Path::new(&path("own.json")));

    // The clip's own footprints match its plants one to one.
    run_ok(&[
        "cleanup",
        clip,
        "--footprints",
        &path("own.json"),
        "--out",
        &path("own.bvh"),
        "--report",
        &path("own-report.json"),
    ]);
    let report = read_json(Path::new(&path("own-report.json")));
    let entries = report["footprints"].as_array().unwrap();
    assert_eq!(entries.len(), own["footprints"].as_array().unwrap().len());
    assert_eq!(report["footprints_from"], path("own.json"));

    // Moved and turned footprints, without times (matched by position): the
    // ankles go where the file says.
    let mut edited = own.clone();
    for (i, f) in edited["footprints"]
        .as_array_mut()
        .unwrap()
        .iter_mut()
        .enumerate()
    {
        f.as_object_mut().unwrap().remove("time");
        let x = f["position"][0].as_f64().unwrap();
        f["position"][0] = json!(x + 0.03 * (i % 2) as f64);
        let h = f["heading_deg"].as_f64().unwrap();
        f["heading_deg"] = json!(h + 8.0);
    }
    std::fs::write(path("edited.json"), edited.to_string()).unwrap();
    let stderr = run_ok(&[
        "cleanup",
        clip,
        "--footprints",
        &path("edited.json"),
        "--out",
        &path("edited.bvh"),
        "--report",
        &path("edited-report.json"),
    ]);
    assert!(stderr.contains("wrote"), "{stderr}");
    let report = read_json(Path::new(&path("edited-report.json")));
    let constraints = constraints_of(&report);
    let (cleaned, feet) = metres(Path::new(&path("edited.bvh")));
    let tracks = FootTracks::from_clip(&cleaned, &feet).unwrap();
    for c in &constraints {
        let m = footskate_ik::metrics::plant_metrics(&tracks, c).unwrap();
        assert!(m.target_distance_mm.max < 0.1, "{m:?}");
        assert!(m.heading_error_deg.max < 0.01, "{m:?}");
        assert!(m.drift_mm_per_frame.max < 1.0, "{m:?}");
    }

    // A footprint far from every plant of its foot is an error naming it.
    let mut far = own.clone();
    far["footprints"][2]["position"][0] = json!(25.0);
    far["footprints"][2].as_object_mut().unwrap().remove("time");
    std::fs::write(path("far.json"), far.to_string()).unwrap();
    let out = stepwise(&[
        "cleanup",
        clip,
        "--footprints",
        &path("far.json"),
        "--out",
        &path("far.bvh"),
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(stderr.contains("footprint 2"), "{stderr}");
    assert!(!Path::new(&path("far.bvh")).exists());

    // A time far from every plant is an error too.
    let mut late = own.clone();
    let last = late["footprints"].as_array().unwrap().len() - 1;
    late["footprints"][last]["time"] = json!(60.0);
    std::fs::write(path("late.json"), late.to_string()).unwrap();
    let out = stepwise(&[
        "cleanup",
        clip,
        "--footprints",
        &path("late.json"),
        "--out",
        &path("late.bvh"),
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(stderr.contains(&format!("footprint {last}")), "{stderr}");

    // Invalid footprint files are refused with the file's own message.
    std::fs::write(
        path("bad.json"),
        r#"{"footprints": [{"foot": "left", "position": [0, 0], "heading_deg": 0}]}"#,
    )
    .unwrap();
    let out = stepwise(&[
        "cleanup",
        clip,
        "--footprints",
        &path("bad.json"),
        "--out",
        &path("bad.bvh"),
    ]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("bad.json"));
}

#[test]
fn stretching_needs_position_channels() {
    // The DeepMimic skeleton has rotation channels only below the root.
    let clip = mocap().join("cmu-deepmimic/07_03.bvh");
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("s.bvh");
    let result = stepwise(&[
        "cleanup",
        clip.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--max-length-change",
        "0.05",
    ]);
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert!(!result.status.success());
    assert!(stderr.contains("position channels"), "{stderr}");
    // Bandai Namco joints all have position channels.
    let clip = mocap().join("bandai-namco/dataset-2_walk_normal_001.bvh");
    run_ok(&[
        "cleanup",
        clip.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--max-length-change",
        "0.05",
    ]);
}

#[test]
fn cleaning_a_cleaned_clip_again_changes_nothing() {
    use footskate_ik::FootskateCleaner;
    use step_db::steps::detect_plants;
    // One clip of each skeleton set, straight knees included: the constraints
    // hold after one cleanup, so a second one returns the clip unchanged.
    for rel in [
        "cmu-deepmimic/07_03.bvh",
        "bandai-namco/dataset-2_walk_normal_001.bvh",
        "cmu-hahne/01_01.bvh",
    ] {
        let (clip, feet) = metres(&mocap().join(rel));
        let constraints: Vec<PlantConstraint> = detect_plants(&clip, feet)
            .iter()
            .map(|p| {
                serde_json::from_value(json!({
                    "foot": p.foot,
                    "first_frame": p.frames.start,
                    "last_frame": p.frames.end,
                    "position": p.position,
                    "heading_deg": p.heading_deg,
                }))
                .unwrap()
            })
            .collect();
        let cleaner = footskate_ik::KovarCleaner::default();
        let once = cleaner.clean(&clip, &feet, &constraints).unwrap();
        let twice = cleaner.clean(&once.clip, &feet, &constraints).unwrap();
        let (a, b) = (
            ClipPositions::compute(&once.clip),
            ClipPositions::compute(&twice.clip),
        );
        let moved = a
            .positions
            .iter()
            .zip(&b.positions)
            .map(|(x, y)| (*x - *y).length())
            .fold(0.0, f64::max);
        assert!(
            moved < 1e-6,
            "{rel}: the second cleanup moved a joint by {moved} m"
        );
        assert!(
            once.residuals.iter().all(|r| r.unreached_frames == 0),
            "{rel}"
        );
    }
}
