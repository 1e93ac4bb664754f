//! Issue 30's acceptance: composing the held-out footprints of every real
//! clip of a set onto another skeleton, measured on it.
//!
//! `cargo run --release -p composer --example onto [-- SET=TARGET.bvh …]`
//! (default: the three pairs of the issue: `cmu-deepmimic` onto
//! `cmu-hahne/01_01.bvh` and onto a `bandai-namco` skeleton, and
//! `bandai-namco` onto `cmu-deepmimic`'s).
//!
//! Per clip: footprints, never stood on, placement mean and max (mm),
//! largest heading error (°) and drift (mm/frame) on the target; the
//! target's bone lengths kept (largest change, m); the largest and the 99th
//! percentile of each frame's largest joint acceleration of the target's
//! output against the same held-out composition on the database's skeleton
//! (×), over every joint and then over the joints both skeletons have (the
//! roles that are joints in both: a toe joint the source lacks moves
//! faster than any joint the source has), and where the target's largest
//! is. Then the same two over the joints both have against the
//! composition the character's plays: the database's skeleton scaled to the
//! character's legs composing the same footprints (the same scaled
//! footprints on the database, played by a skeleton of the database's own
//! build), so that what is left is the retargeting and the cleanup on the
//! character's skeleton, and where the target's largest over those joints
//! is. Then the counts of the lines. `ONTO_CLIPS=a,b` keeps the clips whose names contain one of
//! these; `ONTO_DUMP=DIR` writes each composed clip (BVH) and report;
//! `ONTO_NO_CLEANUP=1` composes both without the footskate stage;
//! `ONTO_NO_TOE_PIVOT=1` without toe-off pivots
//! (`PlantOptions::toe_pivot_m` `None`).

#![allow(clippy::unwrap_used, clippy::expect_used)] // example code

use composer::character::Character;
use composer::compose::{ComposeOptions, Stages};
use composer::eval::{Smoothness, clips_of, held_out, held_out_onto};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let pairs: Vec<(String, String)> = if args.is_empty() {
        vec![
            ("cmu-deepmimic".into(), "cmu-hahne/01_01.bvh".into()),
            (
                "cmu-deepmimic".into(),
                "bandai-namco/dataset-2_walk_normal_001.bvh".into(),
            ),
            ("bandai-namco".into(), "cmu-deepmimic/02_02.bvh".into()),
        ]
    } else {
        args.iter()
            .map(|a| {
                let (s, t) = a.split_once('=').expect("SET=TARGET.bvh");
                (s.to_owned(), t.to_owned())
            })
            .collect()
    };
    let roots = mocap_io::data::mocap_roots(&[]).expect("capture folder");
    let mut options = ComposeOptions::default();
    // `ONTO_NO_CLEANUP=1`: both compositions without the footskate stage.
    options.cleanup.enabled = std::env::var_os("ONTO_NO_CLEANUP").is_none();
    // `ONTO_NO_TOE_PIVOT=1`: plants hold the ankle to their end.
    if std::env::var_os("ONTO_NO_TOE_PIVOT").is_some() {
        options.plants.toe_pivot_m = None;
    }
    for (set, target) in pairs {
        let path = roots.resolve(&target).expect("target skeleton");
        let character = Character::from_file(&path, None).expect("character");
        let opts = step_db::build::BuildOptions::new(&roots, &set).expect("set");
        let (db, _) = step_db::build::build_database(&opts).expect("database");
        let steps = &db;
        println!(
            "== {set} onto {target} ({} joints, legs {:.3} m)",
            character.skeleton.joint_count(),
            character.leg_length_m()
        );
        // The database's skeleton at the character's leg length.
        let own_build = Character::scaled(&steps.skeleton, character.leg_length_m())
            .expect("the database's skeleton, scaled");
        println!(
            "{:<46} {:>3} {:>3} {:>7} {:>7} {:>5} {:>6} {:>9} | {:>5} {:>5} | {:>5} {:>5} | {:>5} {:>5}",
            "clip",
            "fp",
            "not",
            "mean mm",
            "max mm",
            "max°",
            "drift",
            "bones m",
            "max×",
            "p99×",
            "same×",
            "p99×",
            "own×",
            "p99×"
        );
        // The joints both skeletons have: (database joint, target joint).
        let source_roles = retarget::Roles::guess(&steps.skeleton).expect("database roles");
        let shared: Vec<(usize, usize)> = retarget::Role::ALL
            .iter()
            .filter_map(|&r| {
                Some((
                    source_roles.get(r)?.joint()?,
                    character.roles.get(r)?.joint()?,
                ))
            })
            .collect();
        let (mut same_ok, mut own_ok) = (0, 0);
        let (mut n, mut exact, mut smooth, mut bones_ok) = (0, 0, 0, 0);
        let only: Option<Vec<String>> = std::env::var("ONTO_CLIPS")
            .ok()
            .map(|v| v.split(',').map(str::to_owned).collect());
        for clip in clips_of(steps) {
            if only
                .as_ref()
                .is_some_and(|o| !o.iter().any(|x| clip.contains(x.as_str())))
            {
                continue;
            }
            let source = match held_out(&roots, steps, &clip, &options) {
                Ok(h) => h,
                Err(e) => {
                    println!("{clip:<46} failed on the database: {e}");
                    continue;
                }
            };
            let own = match held_out_onto(
                &roots,
                steps,
                &clip,
                &options,
                Stages::default(),
                Some(&own_build),
            ) {
                Ok(h) => h,
                Err(e) => {
                    println!("{clip:<46} failed on the database's skeleton, scaled: {e}");
                    continue;
                }
            };
            let h = match held_out_onto(
                &roots,
                steps,
                &clip,
                &options,
                Stages::default(),
                Some(&character),
            ) {
                Ok(h) => h,
                Err(e) => {
                    println!("{clip:<46} failed: {e}");
                    continue;
                }
            };
            let bones = bone_change(&h.composed);
            if let Some(d) = std::env::var_os("ONTO_DUMP") {
                let stem = clip.replace('/', "_").replace(".bvh", "");
                let dir = std::path::Path::new(&d);
                mocap_io::bvh::write_file(&h.composed, dir.join(format!("{stem}.bvh"))).unwrap();
                let json = serde_json::to_string_pretty(&h.report).unwrap();
                std::fs::write(dir.join(format!("{stem}.json")), json).unwrap();
            }
            let at = format!(
                "{}@{}",
                h.composed.skeleton().joints()[h.accel.joint].name,
                h.accel.frame
            );
            let ratios = |a: &Smoothness, b: &Smoothness| {
                (a.largest_m_s2 / b.largest_m_s2, a.p99_m_s2 / b.p99_m_s2)
            };
            let (x1, x2) = ratios(&h.accel, &source.accel);
            let s = over(&source.composed, shared.iter().map(|p| p.0));
            let t = over(&h.composed, shared.iter().map(|p| p.1));
            let (y1, y2) = ratios(&t, &s);
            same_ok += usize::from(y1 <= 1.2 && y2 <= 1.2);
            let o = over(&own.composed, shared.iter().map(|p| p.0));
            let shared_at = format!(
                "{}@{}",
                h.composed.skeleton().joints()[t.joint].name,
                t.frame
            );
            let (z1, z2) = ratios(&t, &o);
            own_ok += usize::from(z1 <= 1.2 && z2 <= 1.2);
            n += 1;
            let ok = h.never_stood_on == 0
                && h.mean_error_m <= 1e-3
                && h.max_error_m <= 5e-3
                && h.max_heading_deg <= 2.0
                && h.max_drift_mm <= 1.0;
            exact += usize::from(ok);
            smooth += usize::from(x1 <= 1.2 && x2 <= 1.2);
            bones_ok += usize::from(bones <= 1e-6);
            println!(
                "{clip:<46} {:>3} {:>3} {:>7.3} {:>7.3} {:>5.2} {:>6.3} {:>9.1e} | {:>5.2} {:>5.2} | {:>5.2} {:>5.2} | {:>5.2} {:>5.2} {at} {shared_at}",
                h.footprints,
                h.never_stood_on,
                h.mean_error_m * 1e3,
                h.max_error_m * 1e3,
                h.max_heading_deg,
                h.max_drift_mm,
                bones,
                x1,
                x2,
                y1,
                y2,
                z1,
                z2
            );
        }
        println!(
            "{set} onto {target}: {n} clips; every footprint stood on with placement ≤ 1 mm mean, ≤ 5 mm max, heading ≤ 2°, drift ≤ 1 mm/frame on {exact}; bone lengths kept (≤ 1e-6 m) on {bones_ok}; largest and p99 acceleration ≤ 1.2× the database skeleton's composition on {smooth}, over the joints both have on {same_ok}, and over those against the database's skeleton scaled to the character's legs on {own_ok}"
        );
    }
}

/// The largest change of any bone's length from its rest offset (m) over
/// every frame of `clip`.
fn bone_change(clip: &mocap_io::Clip) -> f64 {
    let p = mocap_io::fk::ClipPositions::compute(clip);
    let s = clip.skeleton();
    let mut worst: f64 = 0.0;
    for f in 0..clip.frame_count() {
        for (j, joint) in s.joints().iter().enumerate() {
            if let Some(parent) = joint.parent {
                let d = (p.joint(f, j) - p.joint(f, parent)).length();
                worst = worst.max((d - joint.offset.length()).abs());
            }
        }
    }
    worst
}

/// `eval::Smoothness` over `joints` of `clip` only: the largest and the 99th
/// percentile of each frame's largest acceleration among them (m/s²), and
/// where the largest is.
fn over(clip: &mocap_io::Clip, joints: impl Iterator<Item = usize> + Clone) -> Smoothness {
    let p = mocap_io::fk::ClipPositions::compute(clip);
    let s2 = 1.0 / (clip.frame_time() * clip.frame_time());
    Smoothness::of_peaks((1..clip.frame_count().saturating_sub(1)).map(|f| {
        let (a, joint) = joints
            .clone()
            .filter_map(|j| p.acceleration(f, j).map(|a| (a * s2, j)))
            .fold((0.0, 0), |m, x| if x.0 > m.0 { x } else { m });
        (f, a, joint)
    }))
}
