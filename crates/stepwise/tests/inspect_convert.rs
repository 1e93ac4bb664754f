//! `stepwise inspect` and `stepwise convert` on every shared clip.

#![allow(clippy::unwrap_used, clippy::expect_used)] // test code: a failed unwrap is a failed test

use std::collections::HashMap;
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

/// `file under mocap/` → (fps, frames) from the clip table of MANIFEST.md.
fn manifest_clips(dir: &Path) -> HashMap<String, (f64, usize)> {
    let text = std::fs::read_to_string(dir.join("MANIFEST.md")).expect("MANIFEST.md");
    let mut out = HashMap::new();
    let mut columns: Option<(usize, usize, usize)> = None;
    for line in text.lines() {
        let cells: Vec<&str> = line.split('|').map(str::trim).collect();
        if cells.len() < 4 {
            columns = None;
            continue;
        }
        if cells.get(1) == Some(&"#") {
            let find = |name: &str| cells.iter().position(|c| *c == name);
            columns = match (find("file (under mocap/)"), find("fps"), find("frames")) {
                (Some(a), Some(b), Some(c)) => Some((a, b, c)),
                _ => None,
            };
            continue;
        }
        let Some((file, fps, frames)) = columns else {
            continue;
        };
        if let (Some(f), Some(r), Some(n)) = (cells.get(file), cells.get(fps), cells.get(frames))
            && let (Ok(r), Ok(n)) = (r.parse::<f64>(), n.parse::<usize>())
        {
            out.insert(f.to_string(), (r, n));
        }
    }
    out
}

struct Expected {
    joints: usize,
    frame_time: f64,
    feet: [&'static str; 4],
}

fn expected_for(skeleton: &str) -> Expected {
    match skeleton {
        "bandai-namco" => Expected {
            joints: 22,
            frame_time: 0.0333333,
            feet: ["Foot_L", "Toes_L", "Foot_R", "Toes_R"],
        },
        "cmu-deepmimic" => Expected {
            joints: 13,
            frame_time: 0.0333333,
            feet: [
                "left_ankle",
                "End Site of left_ankle",
                "right_ankle",
                "End Site of right_ankle",
            ],
        },
        "cmu-hahne" => Expected {
            joints: 31,
            frame_time: 0.0083333,
            feet: ["LeftFoot", "LeftToeBase", "RightFoot", "RightToeBase"],
        },
        other => panic!("unknown skeleton folder {other}"),
    }
}

#[test]
fn inspect_json_matches_the_manifest_for_every_shared_clip() {
    let dir = mocap();
    let manifest = manifest_clips(&dir);
    let files = mocap_io::data::bvh_files(&dir).expect("list mocap");
    assert!(
        files.len() >= 60,
        "only {} clips found in {}",
        files.len(),
        dir.display()
    );
    let mut problems = Vec::new();
    for path in &files {
        let rel = path
            .strip_prefix(&dir)
            .expect("below mocap")
            .to_string_lossy()
            .replace('\\', "/");
        let skeleton = rel.split('/').next().unwrap_or_default().to_owned();
        let exp = expected_for(&skeleton);
        let out = stepwise(&["inspect", "--json", path.to_str().expect("utf-8 path")]);
        if !out.status.success() {
            problems.push(format!("{rel}: {}", String::from_utf8_lossy(&out.stderr)));
            continue;
        }
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("one JSON object");
        let (fps, frames) = *manifest
            .get(&rel)
            .unwrap_or_else(|| panic!("{rel} is not in MANIFEST.md"));
        let mut check = |ok: bool, what: String| {
            if !ok {
                problems.push(format!("{rel}: {what}"));
            }
        };
        check(
            v["joint_count"] == exp.joints,
            format!("joint_count {}", v["joint_count"]),
        );
        check(
            v["frames"] == frames,
            format!("frames {} vs manifest {frames}", v["frames"]),
        );
        check(
            v["frame_time"].as_f64() == Some(exp.frame_time),
            format!("frame_time {}", v["frame_time"]),
        );
        let our_fps = v["fps"].as_f64().unwrap_or(0.0);
        check(
            (our_fps - fps).abs() < 0.01,
            format!("fps {our_fps} vs manifest {fps}"),
        );
        let hips = v["standing_hips_height_m"].as_f64().unwrap_or(0.0);
        check(
            (0.8..=1.05).contains(&hips),
            format!("standing hips height {hips} m"),
        );
        check(v["up_axis"] == "+Y", format!("up axis {}", v["up_axis"]));
        let feet = [
            &v["left_foot"]["ankle"],
            &v["left_foot"]["toe"],
            &v["right_foot"]["ankle"],
            &v["right_foot"]["toe"],
        ];
        for (got, want) in feet.iter().zip(exp.feet) {
            check(**got == want, format!("foot joint {got} instead of {want}"));
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

#[test]
fn inspect_text_names_the_essentials() {
    let path = mocap().join("cmu-hahne/01_01.bvh");
    let out = stepwise(&["inspect", path.to_str().expect("utf-8")]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    for needle in [
        "joints:        31",
        "frames:        2752",
        "cmu-units",
        "up axis:       +Y",
        "ankle LeftFoot, toe LeftToeBase",
        "root speed:",
        "ground height:",
    ] {
        assert!(text.contains(needle), "missing `{needle}` in\n{text}");
    }
}

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("stepwise-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

#[test]
fn convert_without_options_keeps_every_value() {
    let dir = mocap();
    let tmp = temp_dir("convert");
    for rel in [
        "bandai-namco/dataset-1_dash_normal_001.bvh",
        "cmu-deepmimic/127_04.bvh",
        "cmu-hahne/01_01.bvh",
    ] {
        let input = dir.join(rel);
        let out = tmp.join("out.bvh");
        let o = stepwise(&[
            "convert",
            input.to_str().expect("utf-8"),
            "--out",
            out.to_str().expect("utf-8"),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let a = mocap_io::bvh::read_file(&input).expect("input").clip;
        let b = mocap_io::bvh::read_file(&out).expect("output").clip;
        assert_eq!(a.skeleton(), b.skeleton(), "{rel}");
        assert_eq!(a.frame_time().to_bits(), b.frame_time().to_bits());
        let (va, vb) = (
            a.source_channels().expect("src"),
            b.source_channels().expect("src"),
        );
        assert_eq!(va.len(), vb.len());
        assert!(
            va.iter().zip(vb).all(|(x, y)| x.to_bits() == y.to_bits()),
            "{rel}"
        );
    }
    std::fs::remove_dir_all(&tmp).ok();
}

#[test]
fn convert_to_metres_and_60_fps() {
    let dir = mocap();
    let tmp = temp_dir("convert-m");
    let input = dir.join("cmu-deepmimic/127_04.bvh");
    let out = tmp.join("m60.bvh");
    let o = stepwise(&[
        "convert",
        input.to_str().expect("utf-8"),
        "--out",
        out.to_str().expect("utf-8"),
        "--fps",
        "60",
        "--metres",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let a = mocap_io::bvh::read_file(&input).expect("input").clip;
    let b = mocap_io::bvh::read_file(&out).expect("output").clip;
    assert_eq!(b.frame_count(), 2 * (a.frame_count() - 1) + 1);
    assert!((b.fps() - 60.0).abs() < 1e-9);
    // Every second output frame is an input frame: same pose, in metres.
    let pa = mocap_io::fk::ClipPositions::compute(&a);
    let pb = mocap_io::fk::ClipPositions::compute(&b);
    for f in 0..a.frame_count() {
        for j in 0..a.skeleton().joint_count() {
            let d = (pa.joint(f, j) * 0.01 - pb.joint(2 * f, j)).length();
            assert!(d < 1e-9, "frame {f} joint {j}: {d} m");
        }
    }
    // A metres clip is detected as metres.
    let o = stepwise(&["inspect", "--json", out.to_str().expect("utf-8")]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("json");
    assert_eq!(v["unit"], "metres");
    std::fs::remove_dir_all(&tmp).ok();
}

#[test]
fn errors_are_clear_and_leave_no_output() {
    let tmp = temp_dir("convert-bad");
    let bad = tmp.join("bad.bvh");
    std::fs::write(&bad, "HIERARCHY\nROOT a\n{\n\tOFFSET 0 0\n}\n").expect("write");
    let out = tmp.join("never.bvh");
    let o = stepwise(&[
        "convert",
        bad.to_str().expect("utf-8"),
        "--out",
        out.to_str().expect("utf-8"),
    ]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("bad.bvh: line 4:"), "{err}");
    assert!(!out.exists());
    let o = stepwise(&["inspect", tmp.join("missing.bvh").to_str().expect("utf-8")]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("missing.bvh"));
    std::fs::remove_dir_all(&tmp).ok();
}
