//! Properties of contact detection and mirroring: contacts do not depend on
//! the frame rate (real clips resampled, synthetic sole tracks sampled at 30,
//! 60 and 120 fps), height alone does not decide (a scene raised by up to
//! 2 m gives the same contacts), and mirroring a clip twice gives it back.

#![allow(clippy::unwrap_used, clippy::expect_used)] // test code

use glam::DVec3;
use mocap_io::fk::ClipPositions;
use mocap_io::{Clip, FootJoints, Side};
use proptest::prelude::*;
use std::sync::OnceLock;
use step_db::contact::{
    ContactDetector, FootContacts, FootTrack, Interval, SolePoint, SoleTracks,
    VelocityHeightDetector,
};
use step_db::mirror::MirrorMap;

fn read(rel: &str) -> Clip {
    let dir = mocap_io::data::mocap_dir(None).expect("the shared captures (../shared/mocap)");
    mocap_io::bvh::read_file(dir.join(rel))
        .unwrap_or_else(|e| panic!("{rel}: {e}"))
        .clip
}

/// A clip in metres, the way `build::prepare` scales it.
fn in_metres(rel: &str) -> Clip {
    let mut clip = read(rel);
    let summary =
        mocap_io::summary::summarize(&clip, &mocap_io::summary::SummaryOptions::default());
    assert!(
        summary.feet_error.is_none(),
        "{rel}: {:?}",
        summary.feet_error
    );
    assert_eq!(summary.up_axis.as_deref(), Some("+Y"), "{rel}");
    assert!(summary.leg_length_m.is_some(), "{rel}: unit not detected");
    clip.scale_lengths(summary.metres_per_unit).unwrap();
    clip
}

fn contacts_of(clip: &Clip) -> FootContacts {
    let feet = FootJoints::detect(clip.skeleton()).unwrap();
    VelocityHeightDetector::default().detect(&SoleTracks::from_clip(clip, &feet))
}

/// Pairs the intervals of `a` (frame time `dt_a`) and `b` (`dt_b`) one to
/// one and returns the largest start/end time difference, seconds.
fn compare(a: &[Interval], dt_a: f64, b: &[Interval], dt_b: f64) -> Result<f64, String> {
    let times = |v: &[Interval], dt: f64| -> Vec<(f64, f64)> {
        v.iter()
            .map(|i| (i.start as f64 * dt, i.end as f64 * dt))
            .collect()
    };
    let (ta, tb) = (times(a, dt_a), times(b, dt_b));
    if ta.len() != tb.len() {
        return Err(format!(
            "{} vs {} contacts: {:.3?} vs {:.3?}",
            ta.len(),
            tb.len(),
            ta,
            tb
        ));
    }
    Ok(ta
        .iter()
        .zip(&tb)
        .map(|(x, y)| (x.0 - y.0).abs().max((x.1 - y.1).abs()))
        .fold(0.0, f64::max))
}

#[test]
fn contacts_of_real_clips_do_not_depend_on_the_frame_rate() {
    let clips = [
        ("bandai-namco/dataset-2_walk_normal_001.bvh", "walk"),
        (
            "bandai-namco/dataset-2_walk-turn-left_normal_001.bvh",
            "walk-turn",
        ),
        ("bandai-namco/dataset-2_run_normal_001.bvh", "run"),
        ("cmu-deepmimic/07_03.bvh", "walk"),
        ("cmu-deepmimic/127_06.bvh", "run"),
        ("cmu-deepmimic/127_09.bvh", "run-turn"),
        ("cmu-deepmimic/13_11.bvh", "jump"),
        ("cmu-deepmimic/127_25.bvh", "run-jump"),
        ("cmu-deepmimic/49_02.bvh", "jumps and hops"),
        ("cmu-hahne/01_01.bvh", "jumps (120 fps)"),
    ];
    let mut failures = Vec::new();
    let mut worst = (0.0f64, String::new());
    for (rel, what) in clips {
        let clip = in_metres(rel);
        let native = contacts_of(&clip);
        let fps = clip.nominal_fps();
        let mut rates = vec![2.0 * fps];
        if rel == "cmu-hahne/01_01.bvh" {
            rates.push(60.0);
        }
        for rate in rates {
            let resampled = clip.resample(rate).unwrap();
            let other = contacts_of(&resampled);
            // One frame of the coarser rate.
            let tol = 1.0 / fps.min(rate);
            for side in [Side::Left, Side::Right] {
                let label = format!("{rel} ({what}) {fps} → {rate} fps, {side:?} foot");
                // Source time at the nominal rate, as `Clip::resample` measures it.
                match compare(
                    native.foot(side),
                    1.0 / fps,
                    other.foot(side),
                    resampled.frame_time(),
                ) {
                    Ok(d) => {
                        eprintln!(
                            "{label}: {} contacts, worst difference {:.4} s ({:.2} coarse frames)",
                            native.foot(side).len(),
                            d,
                            d / tol
                        );
                        if d / tol > worst.0 {
                            worst = (d / tol, format!("{label}: {d:.4} s"));
                        }
                        if d > tol + 1e-9 {
                            failures
                                .push(format!("{label}: a contact moved by {d:.4} s > {tol:.4} s"));
                        }
                    }
                    Err(e) => failures.push(format!("{label}: {e}")),
                }
            }
        }
    }
    eprintln!(
        "worst resampling difference: {:.2} coarse frames ({})",
        worst.0, worst.1
    );
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

// ---------------------------------------------------------------------------
// Synthetic gait-like sole tracks.

/// One foot: planted phases separated by swings, in continuous time.
#[derive(Debug, Clone)]
struct FootPlan {
    /// First plant's duration, then (swing, plant) pairs; the last plant is
    /// extended to the end of the scene.
    first_plant: f64,
    cycles: Vec<(f64, f64)>,
    /// Horizontal direction of travel (radians, yaw).
    heading: f64,
    /// Horizontal swing speed, m/s.
    speed: f64,
    /// Height of the sole above the ground at lift-off and touch-down, and
    /// at mid-swing, metres.
    lift_min: f64,
    lift_peak: f64,
    /// Ground height of each plant relative to the scene's ground.
    plant_heights: Vec<f64>,
    /// Lateral position of the foot.
    lateral: f64,
}

/// Phase boundaries of a foot: `(start, end, planted)`, half-open times.
fn phases(plan: &FootPlan, scene_end: f64) -> Vec<(f64, f64, bool)> {
    let mut out = vec![(0.0, plan.first_plant, true)];
    let mut t = plan.first_plant;
    for &(swing, plant) in &plan.cycles {
        out.push((t, t + swing, false));
        out.push((t + swing, t + swing + plant, true));
        t += swing + plant;
    }
    if let Some(last) = out.last_mut() {
        last.1 = scene_end;
    }
    out
}

fn plan_end(plan: &FootPlan) -> f64 {
    plan.first_plant + plan.cycles.iter().map(|(s, p)| s + p).sum::<f64>()
}

/// The toe (on the ground when planted) and the ankle (7 cm up, 15 cm back)
/// of a foot at time `t`, and whether it is planted.
fn sole_at(plan: &FootPlan, ph: &[(f64, f64, bool)], ground: f64, t: f64) -> (DVec3, DVec3, bool) {
    let dir = DVec3::new(plan.heading.sin(), 0.0, plan.heading.cos());
    let side = DVec3::new(dir.z, 0.0, -dir.x) * plan.lateral;
    // Plant k's toe position (horizontal) and height.
    let mut toe_xz = side;
    let mut plant = 0;
    let mut out = None;
    for &(a, b, planted) in ph {
        if planted {
            if t < b {
                let h = ground + plan.plant_heights[plant];
                out = Some((toe_xz + DVec3::Y * h, true));
                break;
            }
            plant += 1;
        } else {
            let step = dir * plan.speed * (b - a);
            if t < b {
                let u = (t - a) / (b - a);
                let h0 = ground + plan.plant_heights[plant - 1];
                let h1 = ground + plan.plant_heights[plant];
                let lift = plan.lift_min
                    + (plan.lift_peak - plan.lift_min) * (std::f64::consts::PI * u).sin();
                let h = h0 + (h1 - h0) * u + lift;
                out = Some((toe_xz + step * u + DVec3::Y * h, false));
                break;
            }
            toe_xz += step;
        }
    }
    let (toe, planted) = out.expect("t inside the scene");
    let ankle = toe - dir * 0.15 + DVec3::Y * 0.07;
    (toe, ankle, planted)
}

/// The sole tracks at `fps`, raised by `raise`, and the planted intervals.
fn scene(
    plans: &[FootPlan; 2],
    ground: f64,
    raise: f64,
    fps: f64,
) -> (SoleTracks, [Vec<Interval>; 2]) {
    let end = plan_end(&plans[0]).max(plan_end(&plans[1])) + 0.3;
    let dt = 1.0 / fps;
    let frames = (end / dt).floor() as usize;
    let mut tracks = Vec::new();
    let mut expected = Vec::new();
    for plan in plans {
        let ph = phases(plan, end + dt);
        let (mut toes, mut ankles, mut on) = (Vec::new(), Vec::new(), Vec::new());
        for f in 0..frames {
            let (toe, ankle, planted) = sole_at(plan, &ph, ground + raise, f as f64 * dt);
            toes.push(toe);
            ankles.push(ankle);
            on.push(planted);
        }
        tracks.push(FootTrack {
            points: vec![(SolePoint::Ankle, ankles), (SolePoint::Toe, toes)],
        });
        expected.push(intervals(&on));
    }
    let right = tracks.pop().unwrap();
    let left = tracks.pop().unwrap();
    let e1 = expected.pop().unwrap();
    let e0 = expected.pop().unwrap();
    (
        SoleTracks {
            frame_time: dt,
            frames,
            left,
            right,
        },
        [e0, e1],
    )
}

fn intervals(on: &[bool]) -> Vec<Interval> {
    let mut out = Vec::new();
    let mut start = None;
    for (f, &v) in on.iter().chain([&false]).enumerate() {
        match (v, start) {
            (true, None) => start = Some(f),
            (false, Some(s)) => {
                out.push(Interval {
                    start: s,
                    end: f - 1,
                });
                start = None;
            }
            _ => {}
        }
    }
    out
}

fn foot_plan() -> impl Strategy<Value = FootPlan> {
    (
        0.15f64..0.8,
        prop::collection::vec((0.15f64..0.6, 0.15f64..0.8), 1..5),
        0.0f64..std::f64::consts::TAU,
        // Fast enough to be unmistakably moving (the detector's limits are
        // 0.8 m/s, 1.5 m/s on the ground), slow enough that the ±1/30 s
        // velocity window does not delay a touch-down by more than one frame
        // at 120 fps: that window is ±4 frames there, and a foot still moving
        // at 4 m/s when it lands is found 2 frames (17 ms) late, at 6 m/s 3.
        1.2f64..3.5,
        0.05f64..0.08,
        0.08f64..0.3,
        -0.2f64..0.2,
    )
        .prop_flat_map(
            |(first_plant, cycles, heading, speed, lift_min, lift_peak, lateral)| {
                let n = cycles.len() + 1;
                (
                    Just((
                        first_plant,
                        cycles,
                        heading,
                        speed,
                        lift_min,
                        lift_peak,
                        lateral,
                    )),
                    // Flat ground, ±5 mm from plant to plant.
                    prop::collection::vec(-0.005f64..0.005, n),
                )
            },
        )
        .prop_map(
            |(
                (first_plant, cycles, heading, speed, lift_min, lift_peak, lateral),
                plant_heights,
            )| {
                FootPlan {
                    first_plant,
                    cycles,
                    heading,
                    speed,
                    lift_min,
                    lift_peak: lift_peak.max(lift_min),
                    plant_heights,
                    lateral,
                }
            },
        )
}

fn check_scene(plans: &[FootPlan; 2], ground: f64, raise: f64) -> Result<(), TestCaseError> {
    for fps in [30.0, 60.0, 120.0] {
        let (soles, expected) = scene(plans, ground, raise, fps);
        let got = VelocityHeightDetector::default().detect(&soles);
        for (k, side) in [Side::Left, Side::Right].into_iter().enumerate() {
            let (g, e) = (got.foot(side), &expected[k]);
            let ok = g.len() == e.len()
                && g.iter()
                    .zip(e)
                    .all(|(g, e)| g.start.abs_diff(e.start) <= 1 && g.end.abs_diff(e.end) <= 1);
            prop_assert!(
                ok,
                "{fps} fps, ground {ground:.3} m raised by {raise:.3} m, {side:?} foot: \
                 detected {g:?}, planted {e:?}"
            );
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, failure_persistence: None, ..ProptestConfig::default() })]

    /// Gait-like tracks sampled at 30, 60 and 120 fps give the planted
    /// intervals within one frame at each end, on the floor and with the
    /// whole scene raised by up to 2 m.
    #[test]
    fn synthetic_plants_are_found_at_every_frame_rate(
        left in foot_plan(),
        right in foot_plan(),
        ground in -0.05f64..0.05,
        raise in 0.0f64..2.0,
    ) {
        let plans = [left, right];
        check_scene(&plans, ground, 0.0)?;
        check_scene(&plans, ground, raise)?;
    }
}

// ---------------------------------------------------------------------------
// Mirror involution on the real skeletons.

struct Source {
    clip: Clip,
    map: MirrorMap,
    /// Per channel, the range of the real clip's values.
    lo: Vec<f64>,
    hi: Vec<f64>,
}

fn source(rel: &'static str) -> Source {
    let clip = read(rel);
    let map = MirrorMap::new(clip.skeleton()).unwrap();
    let n = clip.skeleton().channel_count();
    let values = clip.source_channels().expect("an unedited clip").to_vec();
    let mut lo = vec![f64::INFINITY; n];
    let mut hi = vec![f64::NEG_INFINITY; n];
    for row in values.chunks(n) {
        for (c, &v) in row.iter().enumerate() {
            lo[c] = lo[c].min(v);
            hi[c] = hi[c].max(v);
        }
    }
    Source { clip, map, lo, hi }
}

fn deepmimic() -> &'static Source {
    static S: OnceLock<Source> = OnceLock::new();
    S.get_or_init(|| source("cmu-deepmimic/127_25.bvh"))
}

fn bandai() -> &'static Source {
    static S: OnceLock<Source> = OnceLock::new();
    S.get_or_init(|| source("bandai-namco/dataset-2_walk-turn-left_normal_001.bvh"))
}

/// One random frame: per channel (position in the real range, noise), both
/// in 0..1, and the root translation.
type RandomFrame = (Vec<(f64, f64)>, [f64; 3]);

/// A random clip on the source's skeleton: every rotation channel uniform
/// in the real clip's range plus up to ±15° of noise, other position
/// channels in their range, and a random root translation (file units).
fn random_clip(src: &Source, frames: &[RandomFrame]) -> Clip {
    let s = src.clip.skeleton();
    let mut values = Vec::new();
    for (channels, root) in frames {
        for (j, joint) in s.joints().iter().enumerate() {
            let start = s.channel_start(j);
            for (k, ch) in joint.channels.iter().enumerate() {
                let c = start + k;
                let (u, noise) = channels[c];
                let v = if ch.is_rotation() {
                    src.lo[c] + u * (src.hi[c] - src.lo[c]) + 30.0 * (noise - 0.5)
                } else if j == 0 {
                    root[ch.axis().index()]
                } else {
                    src.lo[c] + u * (src.hi[c] - src.lo[c])
                };
                values.push(v);
            }
        }
    }
    Clip::from_channels(s.clone(), src.clip.frame_time(), frames.len(), values).unwrap()
}

fn frames_strategy(channels: usize) -> impl Strategy<Value = Vec<RandomFrame>> {
    prop::collection::vec(
        (
            prop::collection::vec((0.0f64..1.0, 0.0f64..1.0), channels),
            (-2000.0f64..2000.0, -50.0f64..300.0, -2000.0f64..2000.0)
                .prop_map(|(x, y, z)| [x, y, z]),
        ),
        1..5,
    )
}

fn check_involution(src: &Source, clip: &Clip) -> Result<(), TestCaseError> {
    let once = src.map.mirror_clip(clip).unwrap();
    let twice = src.map.mirror_clip(&once).unwrap();
    prop_assert_eq!(twice.frame_count(), clip.frame_count());
    let (a, b) = (ClipPositions::compute(clip), ClipPositions::compute(&twice));
    let s = clip.skeleton();
    let mut worst: f64 = 0.0;
    for f in 0..clip.frame_count() {
        for j in 0..s.joint_count() {
            worst = worst.max((a.joint(f, j) - b.joint(f, j)).length());
        }
        for e in 0..s.end_sites().len() {
            worst = worst.max((a.end_site(f, e) - b.end_site(f, e)).length());
        }
    }
    prop_assert!(
        worst < 1e-9,
        "mirroring twice moved a point by {worst:e} file units"
    );
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn mirroring_twice_is_the_identity_on_the_deepmimic_skeleton(
        frames in frames_strategy(deepmimic().clip.skeleton().channel_count()),
    ) {
        let src = deepmimic();
        check_involution(src, &random_clip(src, &frames))?;
    }

    #[test]
    fn mirroring_twice_is_the_identity_on_the_bandai_namco_skeleton(
        frames in frames_strategy(bandai().clip.skeleton().channel_count()),
    ) {
        let src = bandai();
        check_involution(src, &random_clip(src, &frames))?;
    }
}
