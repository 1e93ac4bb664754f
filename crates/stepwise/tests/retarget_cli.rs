//! `stepwise retarget` on files: a clip onto another skeleton writes a
//! clip with the character's joints, and bad input (a character without
//! legs, a map naming a joint the skeleton lacks, a map that does not
//! parse) is one error naming the file, with nothing written.

#![allow(clippy::unwrap_used, clippy::expect_used)] // test code

mod common;

use common::{stepwise, text};
use std::path::Path;

/// A small humanoid in centimetres (names as the humanoid3d's), without
/// its motion ([`humanoid`] adds three frames).
const HIERARCHY: &str = "HIERARCHY
ROOT root
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation
  JOINT chest
  {
    OFFSET 0 25 0
    CHANNELS 3 Zrotation Yrotation Xrotation
    JOINT neck
    {
      OFFSET 0 22 0
      CHANNELS 3 Zrotation Yrotation Xrotation
      End Site
      {
        OFFSET 0 20 0
      }
    }
    JOINT right_shoulder
    {
      OFFSET -18 20 0
      CHANNELS 3 Zrotation Yrotation Xrotation
      JOINT right_elbow
      {
        OFFSET 0 -27 0
        CHANNELS 3 Zrotation Yrotation Xrotation
        End Site
        {
          OFFSET 0 -26 0
        }
      }
    }
    JOINT left_shoulder
    {
      OFFSET 18 20 0
      CHANNELS 3 Zrotation Yrotation Xrotation
      JOINT left_elbow
      {
        OFFSET 0 -27 0
        CHANNELS 3 Zrotation Yrotation Xrotation
        End Site
        {
          OFFSET 0 -26 0
        }
      }
    }
  }
  JOINT right_hip
  {
    OFFSET -8.5 0 0
    CHANNELS 3 Zrotation Yrotation Xrotation
    JOINT right_knee
    {
      OFFSET 0 -42 0
      CHANNELS 3 Zrotation Yrotation Xrotation
      JOINT right_ankle
      {
        OFFSET 0 -41 0
        CHANNELS 3 Zrotation Yrotation Xrotation
        End Site
        {
          OFFSET 0 -5 13
        }
      }
    }
  }
  JOINT left_hip
  {
    OFFSET 8.5 0 0
    CHANNELS 3 Zrotation Yrotation Xrotation
    JOINT left_knee
    {
      OFFSET 0 -42 0
      CHANNELS 3 Zrotation Yrotation Xrotation
      JOINT left_ankle
      {
        OFFSET 0 -41 0
        CHANNELS 3 Zrotation Yrotation Xrotation
        End Site
        {
          OFFSET 0 -5 13
        }
      }
    }
  }
}
";

/// The humanoid with three frames: walking-ish turns of the hips and knees
/// (6 root channels and 12 joints × 3 rotations).
fn humanoid() -> String {
    let mut s = format!("{HIERARCHY}MOTION\nFrames: 3\nFrame Time: 0.0333333\n");
    for f in 0..3 {
        let a = 10.0 * f as f64;
        let mut v = vec![f as f64, 88.0, 0.0, 0.0, a / 2.0, 0.0];
        v.extend(std::iter::repeat_n(0.0, 36));
        // right_hip, right_knee, left_hip, left_knee: X rotations.
        for (k, x) in [(7, a), (8, 2.0 * a), (10, -a), (11, 2.0 * a)] {
            v[6 + 3 * (k - 1) + 2] = x;
        }
        let line: Vec<String> = v.iter().map(|x| x.to_string()).collect();
        s += &(line.join(" ") + "\n");
    }
    s
}

fn retarget(dir: &Path, extra: &[&str]) -> std::process::Output {
    let (a, b, out) = (dir.join("a.bvh"), dir.join("b.bvh"), dir.join("out.bvh"));
    let mut args: Vec<String> = vec![
        "retarget".into(),
        a.display().to_string(),
        "--character".into(),
        b.display().to_string(),
        "--out".into(),
        out.display().to_string(),
    ];
    args.extend(extra.iter().map(|s| s.to_string()));
    stepwise(&args)
}

#[test]
fn a_clip_onto_another_skeleton_and_bad_input_is_an_error_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("a.bvh"), humanoid()).unwrap();
    // The character: the same humanoid 10 % larger, with other names.
    let character = humanoid()
        .replace("OFFSET 0 -42 0", "OFFSET 0 -46.2 0")
        .replace("OFFSET 0 -41 0", "OFFSET 0 -45.1 0")
        .replace("chest", "Spine2");
    std::fs::write(d.join("b.bvh"), &character).unwrap();
    let ok = retarget(d, &[]);
    assert!(ok.status.success(), "{}", text(&ok.stderr));
    assert!(
        text(&ok.stderr).contains("legs × 1.100"),
        "{}",
        text(&ok.stderr)
    );
    let out = mocap_io::bvh::read_file(d.join("out.bvh")).unwrap().clip;
    assert_eq!(out.frame_count(), 3);
    assert!(out.skeleton().find("Spine2").is_some());
    std::fs::remove_file(d.join("out.bvh")).unwrap();

    // A map naming a joint the character lacks.
    std::fs::write(d.join("map.ron"), r#"{"Chest": "Spine9"}"#).unwrap();
    let map = d.join("map.ron").display().to_string();
    let e = retarget(d, &["--character-map", &map]);
    assert!(!e.status.success());
    let msg = text(&e.stderr);
    assert!(msg.contains("map.ron") && msg.contains("Spine9"), "{msg}");
    // A map that does not parse.
    std::fs::write(d.join("map.ron"), "{\"Chest\": ").unwrap();
    let e = retarget(d, &["--character-map", &map]);
    assert!(!e.status.success());
    assert!(text(&e.stderr).contains("map.ron"), "{}", text(&e.stderr));
    // A character without legs.
    let legless = character
        .split("  JOINT right_hip")
        .next()
        .unwrap()
        .to_owned()
        + "}\nMOTION\nFrames: 1\nFrame Time: 0.0333333\n"
        + &"0 ".repeat(6 + 3 * 6)
        + "\n";
    std::fs::write(d.join("b.bvh"), legless).unwrap();
    let e = retarget(d, &[]);
    assert!(!e.status.success());
    assert!(text(&e.stderr).contains("b.bvh"), "{}", text(&e.stderr));
    assert!(
        !d.join("out.bvh").exists(),
        "a failed retarget wrote its output"
    );
}

/// `--footprints`: the humanoid3d walk `02_02` onto cmu `01_01` with its own
/// footprints (`stepwise footprints`) holds every foot on them; footprints
/// that match no plant of the retargeted clip are an error naming the file
/// and the footprint, with nothing written.
#[test]
fn retargeted_feet_are_held_on_footprints() {
    let Some([input, character]) =
        common::shared::shared_clips(["cmu-deepmimic/02_02.bvh", "cmu-hahne/01_01.bvh"])
    else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let (fp, out) = (dir.path().join("fp.json"), dir.path().join("out.bvh"));
    let made = stepwise([
        "footprints".as_ref(),
        input.as_os_str(),
        "--out".as_ref(),
        fp.as_os_str(),
    ]);
    assert!(made.status.success(), "{}", text(&made.stderr));
    let run = || {
        stepwise([
            "retarget".as_ref(),
            input.as_os_str(),
            "--character".as_ref(),
            character.as_os_str(),
            "--footprints".as_ref(),
            fp.as_os_str(),
            "--out".as_ref(),
            out.as_os_str(),
        ])
    };
    let ok = run();
    let said = text(&ok.stderr);
    assert!(ok.status.success(), "{said}");
    assert!(said.contains("largest horizontal miss 0.00 mm"), "{said}");
    std::fs::remove_file(&out).unwrap();
    // Move the last footprint's time far past any plant.
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&fp).unwrap()).unwrap();
    let last = v["footprints"].as_array().unwrap().len() - 1;
    v["footprints"][last]["time"] = serde_json::json!(100.0);
    std::fs::write(&fp, v.to_string()).unwrap();
    let e = run();
    assert!(!e.status.success());
    let msg = text(&e.stderr);
    assert!(
        msg.contains("fp.json") && msg.contains(&format!("footprint {last}")),
        "{msg}"
    );
    assert!(!out.exists(), "a failed retarget wrote its output");
}
