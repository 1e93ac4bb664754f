//! The contact detector at sprint speed: on the fast runs of
//! `mocap-extra/cmu-deepmimic` (contacts of about 0.1 s), at their own
//! 120 fps and resampled to 30 fps as the database build does, every plant
//! is found once: no two plants merged into one contact, none missed, no
//! contact without a plant.
//!
//! The plants it is checked against come from a second method that knows
//! nothing of speeds: the height of each foot's lowest sole point. A plant
//! is a run of frames with that point within `LOW_M` of the ground (the
//! clip's 2nd percentile of it), and two such runs are one plant unless the
//! foot rises more than `SWING_M` between them (a swing) or lands more than
//! `MOVED_M` away (a low first or last step). The plant's frame is its
//! lowest. Both thresholds are far from the sprints' numbers: the
//! sole rises 25–45 cm in a sprint's swing and sits within 2 cm of the
//! ground at mid-stance.

#![allow(clippy::unwrap_used, clippy::expect_used)] // test code

use mocap_io::{Clip, FootJoints, Side};
use step_db::contact::{ContactDetector, Interval, SoleTracks, VelocityHeightDetector};

/// Sole within this of the ground: the foot may be planted.
const LOW_M: f64 = 0.05;
/// Sole above this between two low runs: they are two plants.
const SWING_M: f64 = 0.12;
/// Lowest points of two low runs this far apart: two plants.
const MOVED_M: f64 = 0.15;

/// The sprints and fast runs (3–3.6 m/s at their fastest).
const SPRINTS: [&str; 4] = [
    "cmu-deepmimic/sie_run_forward04.bvh",
    "cmu-deepmimic/sie_run_forward08.bvh",
    "cmu-deepmimic/sie_run_forward10.bvh",
    "cmu-deepmimic/sie_run_forward12.bvh",
];

fn in_metres(path: &std::path::Path) -> Clip {
    let mut clip = mocap_io::bvh::read_file(path)
        .unwrap_or_else(|e| panic!("{e}"))
        .clip;
    let s = mocap_io::summary::summarize(&clip, &Default::default());
    clip.scale_lengths(s.metres_per_unit).unwrap();
    clip
}

/// The lowest sole point of one foot at every frame.
fn lowest(soles: &SoleTracks, side: Side) -> Vec<glam::DVec3> {
    (0..soles.frames)
        .map(|f| {
            soles
                .foot(side)
                .points
                .iter()
                .map(|(_, p)| p[f])
                .min_by(|a, b| a.y.total_cmp(&b.y))
                .unwrap()
        })
        .collect()
}

/// The second method's plants of one foot: (first, lowest, last) frame.
fn height_plants(p: &[glam::DVec3], ground: f64) -> Vec<(usize, usize, usize)> {
    let h: Vec<f64> = p.iter().map(|q| q.y).collect();
    let apart = |a: usize, b: usize| (p[a] - p[b]).with_y(0.0).length() > MOVED_M;
    let low: Vec<bool> = h.iter().map(|&y| y < ground + LOW_M).collect();
    let mut plants: Vec<(usize, usize, usize)> = Vec::new();
    for run in Interval::runs(&low) {
        let lowest = (run.start..=run.end)
            .min_by(|&a, &b| h[a].total_cmp(&h[b]))
            .unwrap();
        match plants.last_mut() {
            Some(last)
                if h[last.2..run.start].iter().all(|&y| y <= ground + SWING_M)
                    && !apart(last.1, lowest) =>
            {
                if h[lowest] < h[last.1] {
                    last.1 = lowest;
                }
                last.2 = run.end;
            }
            _ => plants.push((run.start, lowest, run.end)),
        }
    }
    plants
}

fn percentile(v: &[f64], q: f64) -> f64 {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    s[((s.len() - 1) as f64 * q).round() as usize]
}

/// Problems of one clip at one rate (empty: every plant found once).
fn check(rel: &str, clip: &Clip) -> (Vec<String>, usize, f64) {
    let feet = FootJoints::detect(clip.skeleton()).unwrap();
    let soles = SoleTracks::from_clip(clip, &feet);
    let contacts = VelocityHeightDetector::default().detect(&soles);
    let heights = [lowest(&soles, Side::Left), lowest(&soles, Side::Right)];
    let all: Vec<f64> = heights.iter().flatten().map(|q| q.y).collect();
    let ground = percentile(&all, 0.02);
    let fps = clip.fps().round();
    let mut problems = Vec::new();
    let mut count = 0;
    let mut shortest = f64::INFINITY;
    for (k, side) in [Side::Left, Side::Right].into_iter().enumerate() {
        let plants = height_plants(&heights[k], ground);
        let found = contacts.foot(side);
        count += plants.len();
        for c in found {
            shortest = shortest.min(c.len() as f64 * clip.frame_time());
        }
        // Within one frame of a contact: the lowest frame may be the one
        // before the detector's hysteresis lets the contact begin.
        let near = |c: &Interval, f: usize| f + 1 >= c.start && f <= c.end + 1;
        for &(a, low, b) in &plants {
            let n = found.iter().filter(|c| near(c, low)).count();
            if n != 1 {
                problems.push(format!(
                    "{rel} at {fps} fps, {side:?} foot: the plant of frames {a}-{b} (lowest {low}) is in {n} contacts"
                ));
            }
        }
        for c in found {
            let n = plants.iter().filter(|p| near(c, p.1)).count();
            if n != 1 {
                problems.push(format!(
                    "{rel} at {fps} fps, {side:?} foot: contact {}-{} holds {n} plants{}",
                    c.start,
                    c.end,
                    if n > 1 { " (merged)" } else { " (no plant)" }
                ));
            }
        }
        eprintln!(
            "{rel} at {fps} fps, {side:?}: {} plants by height, {} contacts",
            plants.len(),
            found.len()
        );
    }
    (problems, count, shortest)
}

#[test]
fn every_plant_of_the_sprints_is_one_contact_at_120_and_at_30_fps() {
    let Ok(roots) = mocap_io::data::mocap_roots(&[]) else {
        eprintln!("skipped: no capture folder (set STEPWISE_MOCAP)");
        return;
    };
    let Ok(first) = roots.resolve(SPRINTS[0]) else {
        eprintln!(
            "skipped: {} is in none of {} (../shared/mocap-extra)",
            SPRINTS[0],
            roots.describe()
        );
        return;
    };
    assert!(first.is_file());
    let mut problems = Vec::new();
    let mut counts = Vec::new();
    for rel in SPRINTS {
        let clip = in_metres(&roots.resolve(rel).unwrap());
        assert_eq!(clip.nominal_fps(), 120.0, "{rel}");
        let at_30 = clip.resample(30.0).unwrap();
        let (p120, n120, short120) = check(rel, &clip);
        let (p30, n30, short30) = check(rel, &at_30);
        eprintln!(
            "{rel}: {n120} plants at 120 fps, {n30} at 30 fps; shortest contact {short120:.3} s and {short30:.3} s"
        );
        counts.push((n120, n30));
        problems.extend(p120);
        problems.extend(p30);
    }
    // The second method sees the same plants at both rates.
    for (rel, (a, b)) in SPRINTS.iter().zip(&counts) {
        assert_eq!(a, b, "{rel}: {a} plants by height at 120 fps, {b} at 30");
        assert!(*a >= 9, "{rel}: only {a} plants by height");
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}
