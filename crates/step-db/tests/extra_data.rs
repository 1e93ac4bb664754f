//! The `cmu-deepmimic` set from every capture folder: `../shared/mocap`
//! (30 fps) and `../shared/mocap-extra` (120 fps, labelled by the project in
//! `data/labels-mocap-extra.csv`). The manifest rows of the extra clips
//! agree with their files and with the detector's contacts; the clip the
//! manifest leaves out is the one whose planted foot slides; and the
//! default build uses both folders at one frame rate.

#![allow(clippy::unwrap_used, clippy::expect_used)] // test code

use mocap_io::data::MocapRoots;
use mocap_io::{Clip, FootJoints, Side};
use step_db::build::{BuildOptions, build_database};
use step_db::contact::{ContactDetector, SoleTracks, VelocityHeightDetector};
use step_db::manifest::DataManifest;

const SET: &str = "cmu-deepmimic";

/// Both folders, or `None` (with a notice) when the extra one is missing.
fn roots() -> Option<MocapRoots> {
    let roots = mocap_io::data::mocap_roots(&[]).ok()?;
    if roots.resolve("cmu-deepmimic/long_walk1.bvh").is_err() {
        eprintln!(
            "skipped: ../shared/mocap-extra is not among {}",
            roots.describe()
        );
        return None;
    }
    Some(roots)
}

fn in_metres(roots: &MocapRoots, rel: &str) -> Clip {
    let mut clip = mocap_io::bvh::read_file(roots.resolve(rel).unwrap())
        .unwrap()
        .clip;
    let s = mocap_io::summary::summarize(&clip, &Default::default());
    clip.scale_lengths(s.metres_per_unit).unwrap();
    clip
}

/// The number before `suffix` in a manifest row's notes.
fn number_before(notes: &str, suffix: &str) -> Option<usize> {
    notes
        .split(';')
        .find_map(|p| {
            let p = p.trim();
            let i = p.find(suffix)?;
            p[..i].split_whitespace().last().map(str::to_owned)
        })
        .and_then(|n| n.parse().ok())
}

#[test]
fn the_extra_clips_manifest_rows_agree_with_their_motion() {
    let Some(roots) = roots() else { return };
    let manifest = DataManifest::shared().unwrap();
    let extra: Vec<_> = manifest
        .clips
        .iter()
        .filter(|c| c.notes.starts_with("mocap-extra:"))
        .collect();
    let files = roots.set_clips(SET).unwrap();
    let in_extra: Vec<&str> = files
        .iter()
        .filter(|c| c.root > 0)
        .map(|c| c.rel.as_str())
        .collect();
    assert_eq!(
        extra.iter().map(|c| c.file.as_str()).collect::<Vec<_>>(),
        in_extra,
        "one manifest row per clip of ../shared/mocap-extra"
    );
    let mut problems = Vec::new();
    for row in extra {
        let clip = in_metres(&roots, &row.file);
        let feet = FootJoints::detect(clip.skeleton()).unwrap();
        let contacts =
            VelocityHeightDetector::default().detect(&SoleTracks::from_clip(&clip, &feet));
        let flights = contacts
            .flights()
            .iter()
            .filter(|f| f.len() as f64 * clip.frame_time() >= 0.05)
            .count();
        let onsets = contacts.onsets().len();
        let want_onsets = number_before(&row.notes, "foot-contact onsets after frame 0");
        let want_flights = number_before(&row.notes, "flight phase(s)");
        if clip.frame_count() != row.frames || clip.nominal_fps() != row.fps {
            problems.push(format!(
                "{}: {} frames at {} fps, the row says {} at {}",
                row.file,
                clip.frame_count(),
                clip.nominal_fps(),
                row.frames,
                row.fps
            ));
        }
        if want_onsets != Some(onsets) || want_flights != Some(flights) {
            problems.push(format!(
                "{}: {onsets} onsets and {flights} flights, the row says {want_onsets:?} and {want_flights:?}",
                row.file
            ));
        }
        // Runs have flights; walks, starts and stops none.
        let runs = row.behaviour.starts_with("run");
        if runs != (flights > 0) {
            problems.push(format!(
                "{}: behaviour {} with {flights} flights",
                row.file, row.behaviour
            ));
        }
        if row.segments.last().map(|s| s.end + 1) != Some(row.frames)
            || row.segments.first().map(|s| s.start) != Some(0)
        {
            problems.push(format!("{}: segments do not cover the clip", row.file));
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

/// The largest horizontal speed of a planted ankle away from its contact's
/// ends (0.1 s cut off each end), at the set's 30 fps, m/s.
fn worst_planted_slide(clip: &Clip) -> f64 {
    let clip = if clip.nominal_fps() == 30.0 {
        clip.clone()
    } else {
        clip.resample(30.0).unwrap()
    };
    let feet = FootJoints::detect(clip.skeleton()).unwrap();
    let soles = SoleTracks::from_clip(&clip, &feet);
    let contacts = VelocityHeightDetector::default().detect(&soles);
    let cut = (0.1 / clip.frame_time()).round() as usize;
    let mut worst: f64 = 0.0;
    for side in [Side::Left, Side::Right] {
        let ankle = &soles.foot(side).points[0].1;
        for c in contacts.foot(side).iter().filter(|c| c.len() > 2 * cut + 1) {
            for f in c.start + cut..c.end - cut {
                let v = (ankle[f + 1] - ankle[f]).with_y(0.0).length() / clip.frame_time();
                worst = worst.max(v);
            }
        }
    }
    worst
}

#[test]
fn the_clip_left_out_is_the_one_whose_planted_foot_slides() {
    let Some(roots) = roots() else { return };
    let manifest = DataManifest::shared().unwrap();
    let mut kept: Vec<(String, f64)> = Vec::new();
    let mut left_out: Vec<(String, f64)> = Vec::new();
    for c in roots.set_clips(SET).unwrap() {
        let slide = worst_planted_slide(&in_metres(&roots, &c.rel));
        let row = manifest.clip(&c.rel);
        eprintln!("{:<44} worst planted slide {slide:.3} m/s", c.rel);
        if row.is_some_and(|r| r.left_out.is_some()) {
            left_out.push((c.rel, slide));
        } else {
            kept.push((c.rel, slide));
        }
    }
    let worst_kept = kept
        .iter()
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .cloned()
        .unwrap();
    assert_eq!(
        left_out.iter().map(|c| c.0.as_str()).collect::<Vec<_>>(),
        ["cmu-deepmimic/amass_walk_to_ready.bvh"]
    );
    for (rel, slide) in &left_out {
        assert!(
            *slide > 1.3 * worst_kept.1,
            "{rel} slides at {slide:.3} m/s, a kept clip ({}) at {:.3}",
            worst_kept.0,
            worst_kept.1
        );
    }
    let note = &manifest
        .clip("cmu-deepmimic/amass_walk_to_ready.bvh")
        .unwrap()
        .left_out;
    let text = format!(
        "{:.2} m/s in mid-contact at 30 fps (the shuffle into the ready pose held as one contact); every other clip of the set stays at or under {:.2} m/s",
        left_out[0].1, worst_kept.1
    );
    assert!(
        note.as_deref().is_some_and(|n| n.ends_with(&text)),
        "the manifest's reason {note:?} does not give the measured `{text}`"
    );
}

#[test]
fn the_default_build_uses_both_folders_at_one_frame_rate() {
    let Some(roots) = roots() else { return };
    assert_eq!(roots.roots().len(), 2, "{}", roots.describe());
    let (db, report) = build_database(&BuildOptions::new(&roots, SET).unwrap()).unwrap();
    assert_eq!(db.build.fps, 30.0);
    assert!(
        db.build.fps_rule.contains("most clips"),
        "{}",
        db.build.fps_rule
    );
    let per_root = |i: usize| {
        let r = roots.roots()[i].display().to_string();
        db.build.sources.iter().filter(|s| s.root == r).count()
    };
    assert_eq!(per_root(0), 39);
    assert_eq!(per_root(1), 24);
    assert_eq!(db.build.skipped.len(), 1, "{:?}", db.build.skipped);
    assert_eq!(
        db.build.skipped[0].path,
        "cmu-deepmimic/amass_walk_to_ready.bvh"
    );
    assert!(
        db.build.skipped[0]
            .reason
            .starts_with("left out by the manifest: ")
    );
    assert!(
        db.build.sources.len() >= 60 && db.steps.len() >= 600,
        "{} clips, {} steps",
        db.build.sources.len(),
        db.steps.len()
    );
    let frame_time = db.steps[0].motion.frame_time;
    assert!(db.steps.iter().all(|s| s.motion.frame_time == frame_time));
    assert!((frame_time - 1.0 / 30.0).abs() < 1e-6);
    let table = report.table(&db);
    assert!(
        table.contains("left out cmu-deepmimic/amass_walk_to_ready.bvh: left out by the manifest"),
        "{table}"
    );
    assert!(table.contains("24 clips used (24 resampled)"), "{table}");
    let summary = db.summary();
    assert!(summary.contains("resampled from 120 fps"), "{summary}");
    eprintln!("{table}");
}
