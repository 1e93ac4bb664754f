#![allow(clippy::unwrap_used, clippy::expect_used)] // test code
//! Leave-one-clip-out composition on real clips (issue 8's acceptance):
//! for each clip, the database without it composes the clip's own
//! footprints; the planted ankles must land on the footprints, and the
//! joins and skating criteria may not be met on fewer of these clips than
//! when the guard was set. `cargo run --release -p composer --example heldout` prints the full table.

use composer::compose::ComposeOptions;
use composer::eval::{clips_of, held_out, real_frame_accel_p99};
use step_db::build::{BuildOptions, build_database};

/// 21 cmu-deepmimic clips (walks, side steps, runs, turns, the walk → run
/// clip 127_04, leaps, one- and two-feet jumps, hops, 127_27's one-foot
/// take-off with a two-feet landing) and 4 bandai-namco clips.
const CLIPS: &[&str] = &[
    "cmu-deepmimic/02_02.bvh",
    "cmu-deepmimic/06_09.bvh",
    "cmu-deepmimic/07_03.bvh",
    "cmu-deepmimic/07_05.bvh",
    "cmu-deepmimic/08_07.bvh",
    "cmu-deepmimic/09_02.bvh",
    "cmu-deepmimic/127_03.bvh",
    "cmu-deepmimic/127_04.bvh",
    "cmu-deepmimic/127_05.bvh",
    "cmu-deepmimic/127_09.bvh",
    "cmu-deepmimic/127_17.bvh",
    "cmu-deepmimic/127_21.bvh",
    "cmu-deepmimic/127_22.bvh",
    "cmu-deepmimic/127_25.bvh",
    "cmu-deepmimic/127_27.bvh",
    "cmu-deepmimic/127_28.bvh",
    "cmu-deepmimic/13_11.bvh",
    "cmu-deepmimic/13_19.bvh",
    "cmu-deepmimic/13_42.bvh",
    "cmu-deepmimic/16_40.bvh",
    "cmu-deepmimic/49_02.bvh",
    "bandai-namco/dataset-1_walk_normal_001.bvh",
    "bandai-namco/dataset-2_run_normal_001.bvh",
    "bandai-namco/dataset-2_walk-turn-left_normal_002.bvh",
    "bandai-namco/dataset-2_walk_normal_003.bvh",
];

/// The capture folders and the cmu-deepmimic database (`None`, with a
/// message, without the shared captures).
fn cmu_deepmimic() -> Option<(mocap_io::data::MocapRoots, step_db::db::StepDatabase)> {
    let Ok(dir) = mocap_io::data::mocap_roots(&[]) else {
        eprintln!("skipped: no capture folder (set STEPWISE_MOCAP)");
        return None;
    };
    let (db, _) = build_database(&BuildOptions::new(&dir, "cmu-deepmimic").unwrap()).unwrap();
    Some((dir, db))
}

/// `clip` of cmu-deepmimic held out and composed with the default options
/// (`None`, with a message, without the shared captures).
fn cmu_held_out(clip: &str) -> Option<composer::eval::HeldOut> {
    let (dir, db) = cmu_deepmimic()?;
    Some(held_out(&dir, &db, clip, &ComposeOptions::default()).unwrap())
}

/// The counts `held_out_clips_land_on_their_footprints` guards (see there).
const MEASURED_WITHIN: usize = 23;
const MEASURED_NO_WORSE: usize = 25;
const MEASURED_SKATING: usize = 25;
const MEASURED_JOINS: usize = 24;

#[test]
fn held_out_clips_land_on_their_footprints() {
    let Ok(dir) = mocap_io::data::mocap_roots(&[]) else {
        eprintln!("skipped: no capture folder (set STEPWISE_MOCAP)");
        return;
    };
    let mut failures = Vec::new();
    let (mut join_ratios, mut skating_excess) = (Vec::new(), Vec::new());
    let (mut joined, mut smooth, mut skating_ok) = (0, 0, 0);
    let (mut smooth_whole, mut no_worse) = (0, 0);
    for set in ["cmu-deepmimic", "bandai-namco"] {
        let (db, _) = build_database(&BuildOptions::new(&dir, set).unwrap()).unwrap();
        let set_clips = clips_of(&db);
        let p99 = real_frame_accel_p99(&dir, &set_clips, db.build.fps).unwrap();
        for clip in CLIPS.iter().filter(|c| c.starts_with(set)) {
            let h = held_out(&dir, &db, clip, &ComposeOptions::default())
                .unwrap_or_else(|e| panic!("{clip}: {e}"));
            eprintln!(
                "{clip}: {} footprints, placement mean {:.4} mm max {:.4} mm, heading {:.3}°, drift {:.4} mm/frame, skating {:.3} (real {:.3}), join acceleration {:.1} mm/frame² (real at touch-downs {:.1})",
                h.footprints,
                h.mean_error_m * 1e3,
                h.max_error_m * 1e3,
                h.mean_heading_deg,
                h.mean_drift_mm,
                h.skating,
                h.skating_real,
                h.join_accel * 1e3,
                h.real_join_accel * 1e3
            );
            let mut check = |ok: bool, what: String| {
                if !ok {
                    failures.push(format!("{clip}: {what}"));
                }
            };
            check(
                h.never_stood_on == 0,
                format!("{} footprints never stood on", h.never_stood_on),
            );
            check(
                h.mean_error_m <= 0.001,
                format!("mean placement {:.4} m", h.mean_error_m),
            );
            check(
                h.max_error_m <= 0.005,
                format!("max placement {:.4} m", h.max_error_m),
            );
            check(
                h.mean_heading_deg <= 2.0,
                format!("heading {:.2}°", h.mean_heading_deg),
            );
            check(
                h.mean_drift_mm <= 1.0,
                format!("drift {:.3} mm/frame", h.mean_drift_mm),
            );
            // Planted feet stand on the ground: the lowest sole point is on
            // average at most 15 mm above the footprint over the planted
            // frames (these clips: at most 11.8 mm, cmu 127_09; 15.5 mm there
            // before a foot up in the air at a join stayed off its start
            // footprint, `segments::AIRBORNE_AT_JOIN_M`: the cleanup pulled
            // it back onto footprint 1 from 20 cm up; the real clips' own
            // contacts reach 24 mm; 62 mm when plants kept the blend's
            // vertical motion).
            check(
                h.plant_height_m <= 0.015,
                format!(
                    "planted feet {:.1} mm above their footprints",
                    h.plant_height_m * 1e3
                ),
            );
            // Swinging feet stay out of the floor: at most 3 mm below the
            // nearer footprint (these clips: 0.0 mm but bandai run_001's
            // 2.6 mm at frames 60–61, where the walk step after a run puts
            // its action foot, up in the air at the join, down again by its
            // double-support start; before `segments::AIRBORNE_AT_JOIN_M`
            // it was planted back on its footprint there, a double tap, and
            // these clips all had 0.0; blended swings went up to 131 mm
            // through the floor before the cleanup lifted them, toes 11.4
            // mm in the frame after a toe-off before the lift counted the
            // toe-off lag's release; the real clips go up to 26 mm on
            // their sloping floors).
            check(
                h.swing_below_m <= 0.003,
                format!(
                    "a swinging foot {:.1} mm below the ground",
                    h.swing_below_m * 1e3
                ),
            );
            join_ratios.push(h.join_accel / h.real_join_accel.max(0.01));
            skating_excess.push(h.skating - h.skating_real);
            if h.join_accel > 0.0 {
                joined += 1;
                smooth += usize::from(h.join_accel <= 1.2 * p99);
            }
            let (ours, raw, real) = (h.accel, h.accel_no_cleanup, h.accel_real);
            let within = ours.largest_m_s2 <= 1.2 * real.largest_m_s2
                && ours.p99_m_s2 <= 1.2 * real.p99_m_s2;
            smooth_whole += usize::from(within);
            no_worse += usize::from(
                within
                    || (ours.largest_m_s2 <= 1.1 * raw.largest_m_s2
                        && ours.p99_m_s2 <= 1.1 * raw.p99_m_s2),
            );
            skating_ok += usize::from(h.skating <= h.skating_real);
        }
    }
    // Regression guards on the medians, not the targets (see the
    // closing note of issue 8): joins about as smooth as the real clips' own
    // touch-downs, skating close to the real clips'.
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let (j, k) = (median(&mut join_ratios), median(&mut skating_excess));
    eprintln!("median join acceleration / real touch-downs {j:.2}; median skating excess {k:+.3}");
    if j > 1.5 {
        failures.push(format!("median join acceleration ratio {j:.2} > 1.5"));
    }
    if k > 0.1 {
        failures.push(format!("median skating excess {k:.3} > 0.1"));
    }
    // Issue 28's lines over the whole output, counted over these clips as
    // measured when this guard was set, on the default data (both capture
    // folders; `cargo run --release -p composer --example heldout` prints
    // every clip and says which miss): the largest and the 99th percentile
    // of each frame's largest joint acceleration within 1.2× the real
    // clip's over the frames its footprints describe on 23 of 25 (22 before
    // a swing carried its join's height difference, which brought 127_27's
    // p99 in, 21 before
    // steps were slowed for their reach, `SpeedOptions::reach_time_scale`,
    // which brought 06_09 in; 17 with
    // the extrapolating completion, `mousas2014`, before
    // docs/decisions/compose-convex-blends.md; 16 with
    // the swing's correction as a Hermite curve and the root's flat-topped
    // spread, docs/decisions/footskate-ik-calm-swing.md; 11 with
    // the settling held to a plant's last frame,
    // `footskate_ik::CleanupOptions::unsettle_s` 0; 15 with planted legs
    // stretched up to `soften`, `extension_slack` None; 17 without the
    // lead-in, which leaves 6 of these clips' first footprints unstood),
    // and the others within 1.1× of their own composition without cleanup
    // on 25 of 25 (24 before the reach time scale; 23 with free contacts
    // held in the air, before
    // `PlantOptions::free_contact_height_m`: 16_40's p99 1.47× real, 1.26×
    // without cleanup; 22 with `mousas2014`, 21 before the calm swing);
    // skating
    // ≤ the real clip's over those frames on 25 (24 before a swing carried
    // its join's height difference, `clearance::keep_swing_heights`: 127_04
    // skated 0.151 against 0.143).
    // Joins ≤ 1.2× the set's p99 (the older yardstick): 24 of 25 (20 with
    // `mousas2014`, 21
    // without the lead-out, which puts the last touch-down's join inside
    // the output, 22 without the lead-in too, which puts a join in front
    // of a first run; 23 of 25 on `../shared/mocap` alone before both,
    // where runs are blended from fewer subjects).
    eprintln!(
        "whole output within 1.2× real on {smooth_whole}, or ≤ 1.1× without cleanup on {no_worse}; joins ≤ 1.2× p99 on {smooth} of {joined}; skating ≤ real (same span) on {skating_ok}"
    );
    for (what, got, least) in [
        (
            "whole-output acceleration within 1.2× the real clip's",
            smooth_whole,
            MEASURED_WITHIN,
        ),
        (
            "within 1.2× real or 1.1× without cleanup",
            no_worse,
            MEASURED_NO_WORSE,
        ),
        (
            "skating ≤ real over the same span",
            skating_ok,
            MEASURED_SKATING,
        ),
        ("joins ≤ 1.2× p99", smooth, MEASURED_JOINS),
    ] {
        if got < least {
            failures.push(format!("{what} on {got} clips (was {least})"));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// cmu 127_28 runs on from a two-feet landing (right foot first). Held out,
/// its database has fewer than eight running examples that start standing
/// on their action foot, but at least three: the run takes them
/// (`PlantOptions::landing_stance_s`), so the foot that landed first
/// stands before it sets off. With running examples, which start in the
/// flight, it stood one frame and slid 12 cm along the ground.
#[test]
fn a_run_after_a_two_feet_landing_sets_off_from_the_landed_foot() {
    let Some(h) = cmu_held_out("cmu-deepmimic/127_28.bvh") else {
        return;
    };
    let options = ComposeOptions::default();
    let r = &h.report;
    let landing = r
        .steps
        .iter()
        .position(|s| s.also.is_some())
        .expect("a two-feet landing");
    let run = r.steps.get(landing + 1).expect("a step after the landing");
    assert_eq!(run.blended_as, "run", "{run:?}");
    assert_eq!(run.start, r.steps[landing].footprint, "{run:?}");
    let [a, b] = r.footprints[run.start]
        .planted_frames
        .expect("the landing footprint is stood on");
    let hold = (options.plants.landing_stance_s / r.frame_time).round() as usize;
    assert!(
        b + 1 - a >= hold,
        "footprint {} stands {} frames ({a}..={b}), fewer than {hold}",
        run.start,
        b + 1 - a
    );
    assert!(h.max_error_m <= 0.001, "placement {} m", h.max_error_m);
}

/// cmu long_walk1, held out: its blend lifts the left foot about 11 frames
/// before footprint 23's plant ends (the stitched ankle 25–34 cm up and
/// slower than `plant_speed_m_s`), so the plant held it down and the
/// settling's release threw the ankle up: 92 m/s² within 5 frames of the
/// plant's last frame (433) when this test was written, against 56 m/s²
/// with `plant_lift_m` (0.08 m), whose plant ends where the foot rises
/// (frame 421). Measured again on 2026-12-24 (at 4d098ac): the plant
/// ends at 442 without
/// `plant_lift_m`, 430 with it, and the largest within 5 frames of 442 is
/// 76.7 m/s² without, 29.8 with. Composed with `mousas2014`, whose blends
/// these are.
#[test]
fn a_plant_ends_where_its_blend_lifts_the_foot() {
    let Some((dir, db)) = cmu_deepmimic() else {
        return;
    };
    let clip = "cmu-deepmimic/long_walk1.bvh";
    // The blends of the extrapolating completion (`mousas2014`), where it
    // was seen; the default's convex blends lift that foot 2 frames early.
    let mut extrapolating = ComposeOptions::default();
    extrapolating.blending.solver = "mousas2014".into();
    let with = held_out(&dir, &db, clip, &extrapolating).unwrap();
    let mut options = extrapolating.clone();
    options.plants.plant_lift_m = None;
    let without = held_out(&dir, &db, clip, &options).unwrap();
    let plant_end = |h: &composer::eval::HeldOut| {
        h.report.footprints[23]
            .planted_frames
            .expect("footprint 23 stood on")[1]
    };
    let end = plant_end(&without);
    assert!(
        plant_end(&with) + 5 <= end,
        "footprint 23's plant ends at {} with, {end} without",
        plant_end(&with)
    );
    let near = |h: &composer::eval::HeldOut| {
        let p = mocap_io::fk::ClipPositions::compute(&h.composed);
        let s2 = 1.0 / (h.composed.frame_time() * h.composed.frame_time());
        (end - 5..=end + 5)
            .flat_map(|f| (0..h.composed.skeleton().joint_count()).map(move |j| (f, j)))
            .filter_map(|(f, j)| p.acceleration(f, j))
            .fold(0.0, f64::max)
            * s2
    };
    let (a, b) = (near(&with), near(&without));
    println!(
        "footprint 23's plant ends at {} with, {end} without; near frame {end}: {a:.1} m/s² with, {b:.1} without",
        plant_end(&with)
    );
    assert!(
        a < 0.8 * b,
        "largest near frame {end}: {a:.1} m/s² with, {b:.1} without"
    );
    assert!(
        with.max_error_m <= 0.001,
        "placement {} m",
        with.max_error_m
    );
}

/// cmu 127_09, held out: the run step after the lead-in starts with its
/// action foot (the left) down, on footprint 1, which that foot left in the
/// previous step's flight; at the join it is 20 cm up. Planted back there,
/// the cleanup pulled it down and up again (footprint 1 planted at frames
/// 0–2 and 11–12, the planted feet 15.5 mm above their footprints on
/// average). It stays in the air (`AIRBORNE_AT_JOIN_M`): footprint 1 is
/// planted at frames 0–2 only, 11.3 mm (11.8 since toe-offs pivot about
/// the toe, `PlantOptions::toe_pivot_m`, and the lead-in begins halfway
/// through that plant's held-ankle frames: footprint 1 at frames 0–4).
#[test]
fn a_foot_up_in_the_air_at_a_join_is_not_planted_back() {
    let Some(h) = cmu_held_out("cmu-deepmimic/127_09.bvh") else {
        return;
    };
    let first = h.report.footprints[1]
        .planted_frames
        .expect("footprint 1 stood on");
    println!(
        "footprint 1 planted at {first:?}, planted feet {:.1} mm up",
        h.plant_height_m * 1e3
    );
    assert!(first[1] <= 6, "footprint 1 planted at {first:?}");
    assert!(h.plant_height_m <= 0.013, "{} m", h.plant_height_m);
    assert_eq!(h.never_stood_on, 0);
}

/// cmu 127_10, held out, ends in motion: the lead-out's inserted footprint
/// is past the output's end, and holding the left foot on it (a one-frame
/// plant at the composition's last frame) carried a correction of 10 cm a
/// frame across the last visible swing: a 131 m/s² left ankle at frame 51,
/// 93 without cleanup. Nothing holds a foot on it: 99 (95.6 against 93.3
/// since toe-offs pivot about the toe).
#[test]
fn the_lead_outs_inserted_footprint_holds_no_foot() {
    let Some(h) = cmu_held_out("cmu-deepmimic/127_10.bvh") else {
        return;
    };
    let (a, raw) = (h.accel.largest_m_s2, h.accel_no_cleanup.largest_m_s2);
    println!("largest {a:.1} m/s², {raw:.1} without cleanup");
    assert!(
        a <= 1.1 * raw,
        "largest {a:.1} m/s², {raw:.1} without cleanup"
    );
    assert!(
        h.report.notes.iter().any(|n| n.contains("lead-out")),
        "{:?}",
        h.report.notes
    );
    assert_eq!(h.never_stood_on, 0);
}

/// cmu sie_run_left01, held out: the blend of the step to footprint 4 votes
/// the left foot onto the ground for a few frames of its swing (half its
/// examples are in stance there), 34 cm up in the stitched motion. Held
/// there as a free contact, the cleanup pulled that foot 24 cm down
/// mid-swing and let it go again: a 76 m/s² left knee at frame 32 (60
/// without cleanup), the output's p99 1.14× the composition's without
/// cleanup. A free contact holds the foot only where it is on the ground
/// (`PlantOptions::free_contact_height_m`): the swing stays up, and the
/// p99 is within 1.1× of the composition without cleanup.
#[test]
fn a_free_contact_up_in_the_air_holds_no_foot() {
    let Some(h) = cmu_held_out("cmu-deepmimic/sie_run_left01.bvh") else {
        return;
    };
    let feet = mocap_io::FootJoints::detect(h.composed.skeleton()).unwrap();
    let p = mocap_io::fk::ClipPositions::compute(&h.composed);
    let [left_end, left_next] = [3, 5].map(|i| h.report.footprints[i].planted_frames.unwrap());
    let highest = (left_end[1]..left_next[0])
        .map(|f| p.joint(f, feet.left.ankle).y)
        .fold(f64::NEG_INFINITY, f64::max);
    let (p99, raw) = (h.accel.p99_m_s2, h.accel_no_cleanup.p99_m_s2);
    println!(
        "left swing frames {}..{}: ankle up to {highest:.3} m; p99 {p99:.1} m/s², {raw:.1} without cleanup",
        left_end[1], left_next[0]
    );
    assert!(highest >= 0.3, "left ankle up to {highest:.3} m");
    assert!(
        p99 <= 1.1 * raw,
        "p99 {p99:.1} m/s², {raw:.1} without cleanup"
    );
    assert_eq!(h.never_stood_on, 0);
}

/// A plant starts once the landing foot, carried on by the join's
/// inertialization, has slowed below `plant_speed_m_s`, at most
/// `plant_start_trim_s` late; its end does not move. cmu
/// amass_ready_to_walk (a start from standing into a walk) held out: its
/// largest join acceleration is 0.75× the real clips' p99 with the late
/// starts and 1.36× with every plant starting at its contact (1.56× before
/// toe-offs pivoted about the toe). There the late
/// start is a free contact's (`PlantOptions::hold_free_contacts`; without
/// them it is 0.69× either way), which the report does not list: the
/// footprints' plants are the same. (cmu 49_02 showed it, 0.82× against
/// 1.16×, until free contacts in the air stopped holding feet,
/// `PlantOptions::free_contact_height_m`: now 0.83× either way.)
#[test]
fn plants_start_once_the_landing_foot_has_slowed() {
    let Some((dir, db)) = cmu_deepmimic() else {
        return;
    };
    let clip = "cmu-deepmimic/amass_ready_to_walk.bvh";
    let options = ComposeOptions::default();
    let trim_s = options.plants.plant_start_trim_s;
    let ours = held_out(&dir, &db, clip, &options).unwrap();
    let mut at_contact_options = options.clone();
    at_contact_options.plants.plant_start_trim_s = 0.0;
    let at_contact = held_out(&dir, &db, clip, &at_contact_options).unwrap();
    let most = (trim_s / ours.composed.frame_time()).round() as usize;
    assert!(most >= 1, "plant_start_trim_s {trim_s} is under a frame");
    for (x, y) in at_contact
        .report
        .footprints
        .iter()
        .zip(&ours.report.footprints)
    {
        // (The last footprint of a path that ends in motion may be past
        // the output's end: then neither holds it.)
        let (Some([c0, c1]), Some([o0, o1])) = (x.planted_frames, y.planted_frames) else {
            assert_eq!(x.planted_frames, y.planted_frames, "footprint {}", x.index);
            continue;
        };
        assert_eq!(o1, c1, "footprint {}: the plant ends elsewhere", x.index);
        assert!(
            o0 >= c0 && o0 - c0 <= most && o0 <= o1,
            "footprint {}: contact from {c0}, planted {o0}..={o1}",
            x.index
        );
    }
    assert!(ours.max_error_m < 1e-4, "placement {} m", ours.max_error_m);
    let p99 = composer::eval::real_frame_accel_p99(&dir, &clips_of(&db), db.build.fps).unwrap();
    let join = |h: &composer::eval::HeldOut| {
        composer::eval::largest_join_acceleration(
            &mocap_io::fk::ClipPositions::compute(&h.composed),
            &h.report,
        )
        .map_or(0.0, |w| w.accel)
            / p99
    };
    let (a_ours, a_contact) = (join(&ours), join(&at_contact));
    println!(
        "{clip}: largest join acceleration {a_ours:.2}× p99, {a_contact:.2}× from the contacts"
    );
    assert!(
        a_ours < a_contact && a_ours <= 1.2,
        "{a_ours:.2}× against {a_contact:.2}×"
    );
}

/// cmu sie_run_left12, held out: in its toe-offs the blended ankle travels
/// forward over the plant's last frames as the heel rises. Holding the
/// ankle there to the plant's end stretched the leg behind the body, and
/// the release turned the knee from extending to folding in one frame: the
/// output's p99 1.12× the composition's without cleanup (1.53× against
/// 1.37× the real clip's). Each toe-off pivots about the held toe
/// (`PlantOptions::toe_pivot_m`): the p99 is the composition's own, and the
/// ankles are still exactly on their footprints while they are held.
#[test]
fn a_toe_off_pivots_about_the_toe() {
    let Some((dir, db)) = cmu_deepmimic() else {
        return;
    };
    let clip = "cmu-deepmimic/sie_run_left12.bvh";
    let with = held_out(&dir, &db, clip, &ComposeOptions::default()).unwrap();
    let mut options = ComposeOptions::default();
    options.plants.toe_pivot_m = None;
    let without = held_out(&dir, &db, clip, &options).unwrap();
    let ratio = |h: &composer::eval::HeldOut| h.accel.p99_m_s2 / h.accel_no_cleanup.p99_m_s2;
    println!(
        "p99 ÷ without cleanup: {:.3} pivoting, {:.3} holding the ankle",
        ratio(&with),
        ratio(&without)
    );
    assert!(ratio(&with) <= 1.05, "pivoting: {:.3}", ratio(&with));
    assert!(
        ratio(&without) > 1.1,
        "holding the ankle: {:.3}",
        ratio(&without)
    );
    assert!(with.max_error_m < 1e-4, "placement {} m", with.max_error_m);
    assert_eq!(with.never_stood_on, 0);
}

/// cmu 06_09 (side steps), held out: the database has no side steps then,
/// and the side-step blends (odd steps of walks and runs) carry the
/// action foot 0.41–0.69 m where its footprints ask 0.73–0.97 m, in 8–21
/// frames. The cleanup then moved the right foot 0.87 m in 7 frames (the
/// real clip's side-step swings take 11–12): the output's largest joint
/// acceleration 1.78× the real clip's (p99 1.57×) and 2.2× the
/// composition's without cleanup. Each such step is played longer for its
/// reach (`SpeedOptions::reach_time_scale`): 0.99× (p99 0.86×) the real
/// clip's.
#[test]
fn a_step_whose_foot_must_travel_farther_is_given_the_time() {
    let Some((dir, db)) = cmu_deepmimic() else {
        return;
    };
    let clip = "cmu-deepmimic/06_09.bvh";
    let with = held_out(&dir, &db, clip, &ComposeOptions::default()).unwrap();
    let mut options = ComposeOptions::default();
    options.speeds.reach_time_scale = 1.0;
    let without = held_out(&dir, &db, clip, &options).unwrap();
    let ratio = |h: &composer::eval::HeldOut| {
        (
            h.accel.largest_m_s2 / h.accel_real.largest_m_s2,
            h.accel.p99_m_s2 / h.accel_real.p99_m_s2,
        )
    };
    let (w, wo) = (ratio(&with), ratio(&without));
    println!("largest, p99 ÷ the real clip's: {w:.2?} given the time, {wo:.2?} without");
    assert!(w.0 <= 1.2 && w.1 <= 1.2, "given the time: {w:.2?}");
    assert!(wo.0 > 1.2 && wo.1 > 1.2, "without: {wo:.2?}");
    let max = ComposeOptions::default().speeds.reach_time_scale;
    // (reach part, whole time scale) of the steps given more time.
    let scaled: Vec<(f64, f64)> = with
        .report
        .steps
        .iter()
        .map(|st| (st.reach_time_scale, st.time_scale))
        .filter(|&(r, _)| r > 1.0)
        .collect();
    assert!(scaled.len() >= 3, "only {scaled:?} given more time");
    assert!(scaled.iter().all(|&(_, t)| t <= max + 1e-9), "{scaled:?}");
    assert!(with.max_error_m < 1e-4, "placement {} m", with.max_error_m);
    assert_eq!(with.never_stood_on, 0);
}

/// cmu 07_06 (a walk), held out. Before the left foot lands (footprint 3,
/// frame 39) its correction, fading in, stretches the left leg beyond the
/// blend's own extension, and the right foot lifts off two frames later.
/// With the root moved only for planted frames, the left knee opens to
/// 165° and the right knee snaps to 175° at its lift-off: 75 m/s² at
/// frame 41, against 52 without cleanup. With the root also serving the
/// landing leg (`footskate_ik::CleanupOptions::root_for_landing`) the hips
/// are 8 mm lower there, the knees 160° and 163°, and the output's largest
/// anywhere is 43 m/s² (0.82× without cleanup, 1.44× with the option off).
#[test]
fn a_leg_reaching_for_its_footprint_lowers_the_hips_first() {
    let Some((dir, db)) = cmu_deepmimic() else {
        return;
    };
    let clip = "cmu-deepmimic/07_06.bvh";
    let run = |f: &dyn Fn(&mut ComposeOptions)| {
        let mut options = ComposeOptions::default();
        f(&mut options);
        held_out(&dir, &db, clip, &options).unwrap()
    };
    let with = run(&|_| {});
    let without = run(&|o| o.cleanup.footskate.root_for_landing = false);
    let raw = run(&|o| o.cleanup.enabled = false);
    let ratio = |h: &composer::eval::HeldOut| {
        (
            h.accel.largest_m_s2 / raw.accel.largest_m_s2,
            h.accel.p99_m_s2 / raw.accel.p99_m_s2,
        )
    };
    let (w, wo) = (ratio(&with), ratio(&without));
    println!("largest, p99 ÷ without cleanup: {w:.2?} with, {wo:.2?} without root_for_landing");
    // The hips at the right foot's lift-off (frame 41).
    let hips = |h: &composer::eval::HeldOut| {
        mocap_io::fk::ClipPositions::compute(&h.composed)
            .joint(41, 0)
            .y
    };
    let lower = hips(&without) - hips(&with);
    println!("the hips {:.1} mm lower at frame 41", lower * 1e3);
    assert!(lower > 0.005, "the hips {lower:.4} m lower");
    assert!(w.0 <= 1.1 && w.1 <= 1.1, "with: {w:.2?}");
    assert!(wo.0 > 1.2, "without: {wo:.2?}");
    assert!(with.max_error_m < 1e-4, "placement {} m", with.max_error_m);
    assert_eq!(with.never_stood_on, 0);
}
