#![allow(clippy::unwrap_used, clippy::expect_used)] // test code: a failed unwrap is a failed test

//! glTF 2.0 written by stepwise (`mocap_io::gltf`, `stepwise export`,
//! `stepwise compose --out X.glb`) passes the Khronos glTF validator with
//! zero errors, and read back with the `gltf` crate gives the joint world
//! positions of the BVH (`mocap_io::fk`) within 1e-4 m on every frame.
//!
//! Inputs: the first clip of every skeleton set in the shared captures, in
//! metres (`--metres`), and the output of `stepwise demo`. Without the
//! captures the tests print a notice and pass.
//!
//! The validator runs under node through `scripts/gltf-validate/validate.mjs`,
//! whose package `npm ci --prefix scripts/gltf-validate` installs. Without
//! node or that package the validation is skipped with a notice, except under
//! CI (the `CI` environment variable set), where the tests fail.

mod common;

use base64::Engine as _;
use common::{in_ci, stepwise_in as stepwise, text, workspace_root};
use glam::{DMat4, DQuat, DVec3};
use mocap_io::Clip;
use mocap_io::fk::ClipPositions;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

const TOLERANCE_M: f64 = 1e-4;

/// `validate.mjs` when node and the gltf-validator package are there;
/// otherwise `None` after a notice, or a panic under CI.
fn validator() -> Option<PathBuf> {
    let dir = workspace_root().join("scripts/gltf-validate");
    let package = dir.join("node_modules/gltf-validator");
    let missing = match Command::new("node").arg("--version").output() {
        Err(e) => Some(format!("`node` cannot be run ({e})")),
        Ok(out) if !out.status.success() => Some("`node --version` failed".to_string()),
        Ok(_) if !package.is_dir() => Some(format!("{} is missing", package.display())),
        Ok(_) => None,
    };
    match missing {
        None => Some(dir.join("validate.mjs")),
        Some(why) => {
            let msg = format!(
                "{why}: install node and run `npm ci --prefix scripts/gltf-validate` \
                 in the workspace root to check glTF output with the Khronos validator"
            );
            assert!(!in_ci(), "CI is set: {msg}");
            eprintln!("skipped: {msg}");
            None
        }
    }
}

/// Runs the Khronos validator on `file`; panics on any error. Returns the
/// summary line of `validate.mjs`, or `None` when skipped.
fn validate(file: &Path) -> Option<Value> {
    let script = validator()?;
    let out = Command::new("node")
        .arg(&script)
        .arg(file)
        .output()
        .expect("run node");
    let (stdout, stderr) = (text(&out.stdout), text(&out.stderr));
    let report: Value = serde_json::from_str(stdout.trim()).unwrap_or_else(|e| {
        panic!(
            "validate.mjs printed no JSON line for {} ({e}):\n{stderr}{stdout}",
            file.display()
        )
    });
    assert!(
        out.status.success() && report["errors"] == 0,
        "the glTF validator found errors in {}:\n{stderr}{report:#}",
        file.display()
    );
    // Allowed: the skin is not used by a mesh (there is none), an
    // information. Anything else is worth a look.
    for m in report["messages"].as_array().unwrap() {
        assert_eq!(
            m["code"],
            "UNUSED_OBJECT",
            "{}: unexpected validator issue {m}",
            file.display()
        );
    }
    println!(
        "validator {} on {}: {} errors, {} warnings, {} infos, {} hints {}",
        report["validator"],
        file.file_name().unwrap().to_string_lossy(),
        report["errors"],
        report["warnings"],
        report["infos"],
        report["hints"],
        report["codes"]
    );
    Some(report)
}

/// The world position of every node on every frame, computed from the
/// glTF nodes (rest TRS) and the animation sampled at `frame × frame_time`
/// (linear translations, slerp rotations), and checked against `clip`'s
/// forward kinematics; also checks names, hierarchy, skin and bind matrices.
fn check_against_fk(file: &Path, clip: &Clip) {
    let bytes = std::fs::read(file).unwrap();
    let gltf = gltf::Gltf::from_slice(&bytes)
        .unwrap_or_else(|e| panic!("{}: the gltf crate cannot read it: {e}", file.display()));
    let buffer: Vec<u8> = match gltf.buffers().next().unwrap().source() {
        gltf::buffer::Source::Bin => gltf.blob.clone().expect("GLB has a BIN chunk"),
        gltf::buffer::Source::Uri(uri) => {
            let data = uri
                .strip_prefix("data:application/octet-stream;base64,")
                .unwrap_or_else(|| panic!("{}: buffer URI is not embedded", file.display()));
            base64::engine::general_purpose::STANDARD
                .decode(data)
                .unwrap()
        }
    };
    let get = |_: gltf::Buffer| Some(buffer.as_slice());

    let skeleton = clip.skeleton();
    let joints = skeleton.joints();
    let n = joints.len();
    let nodes: Vec<gltf::Node> = gltf.nodes().collect();
    assert_eq!(nodes.len(), n + skeleton.end_sites().len());
    let mut parent = vec![None; nodes.len()];
    for node in &nodes {
        for c in node.children() {
            assert!(
                parent[c.index()].is_none(),
                "node {} has two parents",
                c.index()
            );
            parent[c.index()] = Some(node.index());
        }
    }
    for (j, joint) in joints.iter().enumerate() {
        assert_eq!(nodes[j].name(), Some(joint.name.as_str()));
        assert_eq!(parent[j], joint.parent, "parent of `{}`", joint.name);
    }
    for (e, site) in skeleton.end_sites().iter().enumerate() {
        assert_eq!(parent[n + e], Some(site.parent));
        let name = nodes[n + e].name().unwrap();
        assert!(
            name.starts_with(&format!("{}_end", joints[site.parent].name)),
            "{name}"
        );
    }
    let scene = gltf.default_scene().unwrap();
    assert_eq!(
        scene.nodes().map(|n| n.index()).collect::<Vec<_>>(),
        vec![0]
    );

    // Rest pose of the nodes, then the animation on top.
    let frames = clip.frame_count();
    let rest: Vec<(DVec3, DQuat)> = nodes
        .iter()
        .map(|node| {
            let (t, r, s) = node.transform().decomposed();
            assert_eq!(s, [1.0, 1.0, 1.0]);
            (
                DVec3::from(t.map(f64::from)),
                DQuat::from_array(r.map(f64::from)),
            )
        })
        .collect();
    let mut local_t: Vec<Vec<DVec3>> = rest.iter().map(|(t, _)| vec![*t; frames]).collect();
    let mut local_r: Vec<Vec<DQuat>> = rest.iter().map(|(_, r)| vec![*r; frames]).collect();
    let animations: Vec<gltf::Animation> = gltf.animations().collect();
    assert_eq!(animations.len(), 1);
    let mut rotated = vec![false; nodes.len()];
    let mut translated = vec![false; nodes.len()];
    for channel in animations[0].channels() {
        assert_eq!(
            channel.sampler().interpolation(),
            gltf::animation::Interpolation::Linear
        );
        let node = channel.target().node().index();
        let reader = channel.reader(get);
        let times: Vec<f64> = reader.read_inputs().unwrap().map(f64::from).collect();
        assert_eq!(times.len(), frames);
        for (f, t) in times.iter().enumerate() {
            let want = f as f64 * clip.frame_time();
            assert!((t - want).abs() <= 1e-6 * want.max(1.0), "key {f} at {t} s");
        }
        match reader.read_outputs().unwrap() {
            gltf::animation::util::ReadOutputs::Translations(it) => {
                let keys: Vec<DVec3> = it.map(|v| DVec3::from(v.map(f64::from))).collect();
                for (f, t) in local_t[node].iter_mut().enumerate() {
                    let (i, a) = key_at(&times, f as f64 * clip.frame_time());
                    *t = keys[i].lerp(keys[(i + 1).min(frames - 1)], a);
                }
                translated[node] = true;
            }
            gltf::animation::util::ReadOutputs::Rotations(it) => {
                let keys: Vec<DQuat> = it
                    .into_f32()
                    .map(|v| DQuat::from_array(v.map(f64::from)))
                    .collect();
                for (f, pair) in keys.windows(2).enumerate() {
                    assert!(
                        pair[0].dot(pair[1]) >= 0.0,
                        "node {node}: keys {f} and {} are on opposite sides",
                        f + 1
                    );
                }
                for (f, r) in local_r[node].iter_mut().enumerate() {
                    let (i, a) = key_at(&times, f as f64 * clip.frame_time());
                    *r = keys[i].slerp(keys[(i + 1).min(frames - 1)], a);
                }
                rotated[node] = true;
            }
            _ => panic!("{}: unexpected animation path", file.display()),
        }
    }
    assert!(
        rotated[..n].iter().all(|&r| r),
        "a joint has no rotation channel"
    );
    assert!(translated[0], "the root has no translation channel");
    assert!(!rotated[n..].iter().any(|&r| r) && !translated[n..].iter().any(|&t| t));

    // The skin: every node, its bind matrices the inverse rest transforms.
    let skins: Vec<gltf::Skin> = gltf.skins().collect();
    assert_eq!(skins.len(), 1);
    let skin_joints: Vec<usize> = skins[0].joints().map(|j| j.index()).collect();
    assert_eq!(skin_joints, (0..nodes.len()).collect::<Vec<_>>());
    let ibms: Vec<DMat4> = skins[0]
        .reader(get)
        .read_inverse_bind_matrices()
        .unwrap()
        .map(|m| DMat4::from_cols_array_2d(&m.map(|c| c.map(f64::from))))
        .collect();
    let mut rest_world = vec![DMat4::IDENTITY; nodes.len()];
    for i in 0..nodes.len() {
        let local = DMat4::from_rotation_translation(rest[i].1, rest[i].0);
        rest_world[i] = parent[i].map_or(DMat4::IDENTITY, |p| rest_world[p]) * local;
        let product = rest_world[i] * ibms[i];
        assert!(
            product.abs_diff_eq(DMat4::IDENTITY, 1e-4),
            "node {i}: rest × inverse bind = {product}"
        );
    }

    // World positions against forward kinematics of the BVH.
    let fk = ClipPositions::compute(clip);
    let mut worst = 0.0f64;
    let mut world = vec![DMat4::IDENTITY; nodes.len()];
    for f in 0..frames {
        for i in 0..nodes.len() {
            let local = DMat4::from_rotation_translation(local_r[i][f], local_t[i][f]);
            world[i] = parent[i].map_or(DMat4::IDENTITY, |p| world[p]) * local;
        }
        for j in 0..n {
            let d = (world[j].w_axis.truncate() - fk.joint(f, j)).length();
            worst = worst.max(d);
            assert!(
                d <= TOLERANCE_M,
                "{}: frame {f}, joint `{}`: glTF and FK differ by {d} m",
                file.display(),
                joints[j].name
            );
        }
        for e in 0..skeleton.end_sites().len() {
            let d = (world[n + e].w_axis.truncate() - fk.end_site(f, e)).length();
            worst = worst.max(d);
            assert!(d <= TOLERANCE_M, "frame {f}, end site {e}: {d} m");
        }
    }
    println!(
        "{}: {} nodes, {frames} frames, largest difference to FK {:.2e} m",
        file.file_name().unwrap().to_string_lossy(),
        nodes.len(),
        worst
    );
}

/// The key interval holding time `t`: index of its first key and the
/// fraction into it.
fn key_at(times: &[f64], t: f64) -> (usize, f64) {
    let i = times.partition_point(|&k| k <= t).saturating_sub(1);
    match times.get(i + 1) {
        Some(&next) if next > times[i] => (i, ((t - times[i]) / (next - times[i])).clamp(0.0, 1.0)),
        _ => (i, 0.0),
    }
}

fn load_in_metres(path: &Path) -> Clip {
    let mut clip = mocap_io::bvh::read_file(path).unwrap().clip;
    let summary = mocap_io::summary::summarize(&clip, &Default::default());
    clip.scale_lengths(summary.metres_per_unit).unwrap();
    clip
}

/// `stepwise export --metres` of the first and the last clip of every
/// skeleton set, as `.gltf` and as `.glb`.
#[test]
fn exported_clips_of_every_set_validate_and_match_fk() {
    let mocap = match mocap_io::data::mocap_dir(None) {
        Ok(dir) => dir,
        Err(e) => {
            eprintln!("skipped: {e}");
            return;
        }
    };
    let mut sets: Vec<PathBuf> = std::fs::read_dir(&mocap)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_dir())
        .collect();
    sets.sort();
    let tmp = tempfile::Builder::new()
        .prefix("stepwise-gltf-")
        .tempdir()
        .unwrap();
    let mut checked = 0;
    for set in &sets {
        let files = mocap_io::data::bvh_files(set).unwrap();
        let mut inputs: Vec<&PathBuf> = files.first().into_iter().chain(files.last()).collect();
        inputs.dedup();
        for input in inputs {
            checked += export_and_check(input, tmp.path());
        }
    }
    assert!(checked >= 2, "no clips found under {}", mocap.display());
}

/// Exports `input` in metres to `.gltf` and `.glb` in `dir` with the
/// program, validates and checks both; returns the number of files checked.
fn export_and_check(input: &Path, dir: &Path) -> usize {
    let mut checked = 0;
    {
        let clip = load_in_metres(input);
        let stem = input.file_stem().unwrap().to_string_lossy().into_owned();
        for ext in ["gltf", "glb"] {
            let out = dir.join(format!("{stem}.{ext}"));
            stepwise(
                &[
                    "export".as_ref(),
                    input.as_os_str(),
                    "--out".as_ref(),
                    out.as_os_str(),
                    "--metres".as_ref(),
                ],
                dir,
            );
            validate(&out);
            check_against_fk(&out, &clip);
            // The library writes the same bytes as the program.
            let options = mocap_io::gltf::GltfOptions {
                animation_name: stem.clone(),
                ..Default::default()
            };
            let container = mocap_io::gltf::Container::from_path(&out).unwrap();
            assert_eq!(
                mocap_io::gltf::to_bytes(&clip, container, &options).unwrap(),
                std::fs::read(&out).unwrap()
            );
            checked += 1;
        }
    }
    checked
}

/// `stepwise demo` writes BVH; its export and `stepwise compose … --out
/// X.{gltf,glb}` of the same path validate and match the demo's FK.
#[test]
fn demo_output_as_gltf_validates_and_matches_fk() {
    let mocap = match mocap_io::data::mocap_dir(None) {
        Ok(dir) => std::fs::canonicalize(dir).unwrap(),
        Err(e) => {
            eprintln!("skipped: {e}");
            return;
        }
    };
    let cwd = tempfile::Builder::new()
        .prefix("stepwise-gltf-demo-")
        .tempdir()
        .unwrap();
    let out_dir = cwd.path().join("demo-out");
    let out = Command::new(env!("CARGO_BIN_EXE_stepwise"))
        .arg("demo")
        .arg("--out-dir")
        .arg(&out_dir)
        .current_dir(cwd.path())
        .env(mocap_io::data::ENV_VAR, &mocap)
        .output()
        .expect("run stepwise demo");
    assert!(
        out.status.success(),
        "stepwise demo failed:\n{}",
        text(&out.stderr)
    );
    let bvh = out_dir.join("demo.bvh");
    let clip = mocap_io::bvh::read_file(&bvh).unwrap().clip;

    let mixed = workspace_root().join("examples/mixed.json");
    for ext in ["gltf", "glb"] {
        // Export of the demo's BVH (already in metres).
        let exported = out_dir.join(format!("demo.{ext}"));
        stepwise(
            &[
                "export".as_ref(),
                bvh.as_os_str(),
                "--out".as_ref(),
                exported.as_os_str(),
            ],
            cwd.path(),
        );
        validate(&exported);
        check_against_fk(&exported, &clip);

        // compose straight to glTF (the database cached by the demo).
        let composed = out_dir.join(format!("composed.{ext}"));
        let out = Command::new(env!("CARGO_BIN_EXE_stepwise"))
            .arg("compose")
            .arg(&mixed)
            .arg("--out")
            .arg(&composed)
            .current_dir(cwd.path())
            .env(mocap_io::data::ENV_VAR, &mocap)
            .output()
            .expect("run stepwise compose");
        assert!(
            out.status.success(),
            "stepwise compose failed:\n{}",
            text(&out.stderr)
        );
        validate(&composed);
        check_against_fk(&composed, &clip);
    }
}

#[test]
fn export_refuses_other_extensions() {
    let tmp = tempfile::tempdir().unwrap();
    let bvh = tmp.path().join("in.bvh");
    std::fs::write(
        &bvh,
        "HIERARCHY\nROOT Hips\n{\nOFFSET 0 0 0\nCHANNELS 3 Xposition Yposition Zposition\n\
         End Site\n{\nOFFSET 0 1 0\n}\n}\nMOTION\nFrames: 2\nFrame Time: 0.5\n0 0 0\n1 0 0\n",
    )
    .unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_stepwise"))
        .arg("export")
        .arg(&bvh)
        .arg("--out")
        .arg(tmp.path().join("out.fbx"))
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(
        text(&out.stderr).contains("must be a .gltf or .glb file"),
        "{}",
        text(&out.stderr)
    );
    assert!(!tmp.path().join("out.fbx").exists());

    // A root without rotation channels still gets a (constant) rotation
    // channel, and the tiny file validates.
    let glb = tmp.path().join("out.glb");
    stepwise(
        &[
            "export".as_ref(),
            bvh.as_os_str(),
            "--out".as_ref(),
            glb.as_os_str(),
        ],
        tmp.path(),
    );
    validate(&glb);
    check_against_fk(&glb, &mocap_io::bvh::read_file(&bvh).unwrap().clip);
}

/// The validator harness is not vacuous: a file with a wrong time bound and
/// a GLB with a wrong length are refused.
#[test]
fn validator_refuses_broken_files() {
    if validator().is_none() {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let bvh = tmp.path().join("in.bvh");
    std::fs::write(
        &bvh,
        "HIERARCHY\nROOT Hips\n{\nOFFSET 0 0 0\nCHANNELS 6 Xposition Yposition Zposition \
         Zrotation Xrotation Yrotation\nEnd Site\n{\nOFFSET 0 1 0\n}\n}\nMOTION\nFrames: 3\n\
         Frame Time: 0.5\n0 0 0 0 0 0\n1 0 0 10 0 0\n2 0 0 20 0 0\n",
    )
    .unwrap();
    let clip = mocap_io::bvh::read_file(&bvh).unwrap().clip;
    let options = mocap_io::gltf::GltfOptions::default();
    let (json, bin) = mocap_io::gltf::to_gltf(&clip, &options).unwrap();

    let script = validator().unwrap();
    let run = |file: &Path| {
        let out = Command::new("node")
            .arg(&script)
            .arg(file)
            .output()
            .unwrap();
        let report: Value = serde_json::from_str(text(&out.stdout).trim()).unwrap();
        (out.status.code(), report)
    };

    let good = tmp.path().join("good.glb");
    std::fs::write(&good, mocap_io::gltf::glb(&json, &bin).unwrap()).unwrap();
    let (code, report) = run(&good);
    assert_eq!(code, Some(0), "{report}");

    let mut doc: Value = serde_json::from_str(&json).unwrap();
    let input = doc["animations"][0]["samplers"][0]["input"]
        .as_u64()
        .unwrap() as usize;
    doc["accessors"][input]["max"] = serde_json::json!([0.75]);
    let bad_bound = tmp.path().join("bad-bound.glb");
    let bytes = mocap_io::gltf::glb(&doc.to_string(), &bin).unwrap();
    std::fs::write(&bad_bound, bytes).unwrap();
    let (code, report) = run(&bad_bound);
    assert_eq!(code, Some(1), "{report}");
    assert_eq!(report["codes"]["ACCESSOR_MAX_MISMATCH"], 1, "{report}");

    let mut bytes = std::fs::read(&good).unwrap();
    bytes.extend_from_slice(&[0; 4]);
    bytes[8] = bytes[8].wrapping_add(1);
    let bad_length = tmp.path().join("bad-length.glb");
    std::fs::write(&bad_length, bytes).unwrap();
    let (code, report) = run(&bad_length);
    assert_eq!(code, Some(1), "{report}");
}
