#![allow(clippy::unwrap_used, clippy::expect_used)] // test code: a failed unwrap is a failed test

//! `composer::compose` (the library) on the footprint files of `examples/`
//! and the `cmu-deepmimic` database of the shared data (built once per test
//! binary, `common::shared`; the program's `stepwise compose` and `stepwise
//! demo` are tested in `crates/stepwise/tests/compose_cli.rs`). Without the
//! shared captures every test prints a notice and passes. Run with `--nocapture`
//! to see the measured numbers (placement errors per file, continuity).

mod common;

use blend::{
    BlendError, BlendJob, BlendResult, BlendSolver, LocalTarget, MousasSolver, Pool, Selection,
    Tolerance,
};
use common::shared::{Shared, example, example_files, examples_dir, shared};
use common::stages::{EditingCleaner, NO_PROMISE, selection_of};
use common::{UNPLACED, joint_names};
use composer::compose::{
    BlendingOptions, CleanupOptions, ComposeJob, ComposeOptions, Composer, Composition,
    PlantOptions, SpeedOptions, Stages,
};
use composer::database::Database;
use footskate_ik::{Cleaned, CleanupError, FootskateCleaner, KovarCleaner, PlantConstraint};
use glam::DVec3;
use mocap_io::feet::FootJoints;
use mocap_io::fk::ClipPositions;
use mocap_io::{Clip, Side};
use patterns::classify::ClassifyError;
use patterns::{BehaviourClassifier, Classification, PaperClassifier, Patterns};
use std::sync::atomic::{AtomicUsize, Ordering};
use step_db::footprint::{Footprint, FootprintFile};
use transitions::model::PlanKind;
use transitions::{Behaviour, TransitionError, TransitionModel, TransitionPlan};

fn compose_with(f: &[Footprint], composer: &Composer, options: ComposeOptions) -> Composition {
    let mut job = ComposeJob::new(f, composer);
    job.options = options;
    job.run().unwrap_or_else(|e| panic!("compose: {e}"))
}

/// `options` fail validation with an error that names `field`.
fn rejects(options: ComposeOptions, field: &str) {
    let err = options.validate().unwrap_err().to_string();
    assert!(err.contains(field), "{err}");
}

fn compose(f: &[Footprint], composer: &Composer) -> Composition {
    compose_with(f, composer, ComposeOptions::default())
}

fn clip_is_finite(clip: &Clip) -> bool {
    (0..clip.frame_count()).all(|f| {
        clip.frame_translations(f).iter().all(|t| t.is_finite())
            && clip.frame_rotations(f).iter().all(|q| q.is_finite())
    })
}

fn ankle(clip_positions: &ClipPositions, composer: &Composer, frame: usize, side: Side) -> DVec3 {
    clip_positions.joint(frame, composer.database().steps.feet.side(side).ankle)
}

fn horizontal(v: DVec3) -> f64 {
    v.x.hypot(v.z)
}

/// The composer's default solver (`mousas2014-convex`) never weighs an
/// example below 0; the blend stage's own (`mousas2014`) does, on the same
/// paths. Why: docs/decisions/compose-convex-blends.md.
#[test]
fn the_composers_blends_never_extrapolate_their_examples() {
    let Some(s) = shared() else { return };
    let lowest = |solver: &str| {
        let mut options = ComposeOptions::default();
        options.blending.solver = solver.into();
        let mut lowest = f64::INFINITY;
        for path in example_files() {
            let file = FootprintFile::read(&path).unwrap();
            let c = compose_with(&file.footprints, &s.composer, options.clone());
            for st in &c.report.steps {
                for src in &st.sources {
                    lowest = lowest.min(src.weight);
                }
            }
        }
        lowest
    };
    assert_eq!(
        ComposeOptions::default().blending.solver,
        "mousas2014-convex"
    );
    let (convex, paper) = (lowest("mousas2014-convex"), lowest("mousas2014"));
    println!("lowest weight: {convex} convex, {paper} mousas2014");
    assert!(convex >= -1e-9, "a weight of {convex}");
    assert!(paper < -0.1, "mousas2014's lowest weight {paper}");
}

#[test]
fn every_example_composes_with_its_feet_on_the_footprints() {
    let Some(s) = shared() else { return };
    let files = example_files();
    assert!(
        files.len() >= 10,
        "expected the footprint files of {}",
        examples_dir().display()
    );
    println!(
        "{:22} {:>6} {:>5} {:>5} {:>11} {:>11} {:>9} {:>9}",
        "file", "frames", "fps", "steps", "mean err m", "max err m", "FK m", "head °"
    );
    let mut failures = Vec::new();
    for path in &files {
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        let file = FootprintFile::read(path).unwrap();
        let c = match ComposeJob::new(&file.footprints, &s.composer).run() {
            Ok(c) => c,
            Err(e) => {
                failures.push(format!("{name}: {e}"));
                continue;
            }
        };
        let (r, clip) = (&c.report, &c.clip);
        let mut fail = |m: String| failures.push(format!("{name}: {m}"));
        if r.frames != clip.frame_count() {
            fail(format!(
                "report.frames {} != clip frames {}",
                r.frames,
                clip.frame_count()
            ));
        }
        if (r.frame_time - clip.frame_time()).abs() > 1e-12 {
            fail(format!("report.frame_time {}", r.frame_time));
        }
        if r.start != "standing" || r.end != "standing" {
            fail(format!("starts {:?}, ends {:?}", r.start, r.end));
        }
        if !clip_is_finite(clip) {
            fail("the clip has a NaN or an infinity".into());
        }
        if r.footprints.len() < file.footprints.len() {
            fail(format!(
                "{} footprints in the report, {} in the file",
                r.footprints.len(),
                file.footprints.len()
            ));
        }
        // One step per footprint after the standing pair; a two-feet
        // landing lands two footprints in one step.
        let two_feet = r.steps.iter().filter(|st| st.also.is_some()).count();
        let n = r.footprints.len();
        if r.steps.len() + 2 + two_feet < n {
            fail(format!(
                "{} steps for {n} footprints ({two_feet} two-feet landings)",
                r.steps.len()
            ));
        }
        let mut landed = vec![0usize; n];
        for st in &r.steps {
            for k in std::iter::once(st.footprint).chain(st.also) {
                if k < n {
                    landed[k] += 1;
                }
            }
        }
        for (k, &count) in landed.iter().enumerate().skip(2) {
            if count != 1 {
                fail(format!("footprint {k} is landed by {count} steps"));
            }
        }
        // Independently of the report: forward kinematics of the output at
        // the first and last frame every footprint's ankle is held (before
        // its toe-off pivot).
        let positions = ClipPositions::compute(clip);
        let (mut mean_max, mut max_max, mut fk_max, mut head_max) =
            (0.0_f64, 0.0_f64, 0.0_f64, 0.0_f64);
        for fr in &r.footprints {
            let i = fr.index;
            let Some([a, b]) = fr.ankle_frames() else {
                fail(format!("footprint {i} is never planted"));
                continue;
            };
            if a > b || b >= clip.frame_count() {
                fail(format!(
                    "footprint {i}: planted frames {a}–{b} outside 0–{}",
                    clip.frame_count() - 1
                ));
                continue;
            }
            let (Some(e), Some(h)) = (fr.placement_error_m, fr.heading_error_deg) else {
                fail(format!("footprint {i} has no placement or heading error"));
                continue;
            };
            if e.is_nan() || e > 0.001 {
                fail(format!(
                    "footprint {i}: placement error {:.2} mm",
                    e * 1000.0
                ));
            }
            if h.is_nan() || h > 2.0 {
                fail(format!("footprint {i}: heading error {h:.2}°"));
            }
            mean_max = mean_max.max(e);
            max_max = max_max.max(fr.max_placement_error_m.unwrap_or(f64::NAN));
            head_max = head_max.max(h);
            let target = DVec3::from_array(fr.position);
            for f in [a, b] {
                let d = horizontal(ankle(&positions, &s.composer, f, fr.foot) - target);
                fk_max = fk_max.max(d);
            }
        }
        if fk_max.is_nan() || fk_max > 0.005 {
            fail(format!(
                "an ankle is {:.1} mm from its footprint at a plant's first or last frame",
                fk_max * 1000.0
            ));
        }
        println!(
            "{name:22} {:>6} {:>5.1} {:>5} {:>11.2e} {:>11.2e} {:>9.2e} {:>9.2e}",
            r.frames,
            1.0 / r.frame_time,
            r.steps.len(),
            mean_max,
            max_max,
            fk_max,
            head_max
        );
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// Mean and maximum of the report's per-footprint placement errors.
fn placement_errors(c: &Composition) -> (f64, f64) {
    let e: Vec<f64> = c
        .report
        .footprints
        .iter()
        .map(|f| f.placement_error_m.unwrap_or(f64::INFINITY))
        .collect();
    let mean = e.iter().sum::<f64>() / e.len() as f64;
    (mean, e.iter().copied().fold(0.0, f64::max))
}

#[test]
fn without_cleanup_the_feet_miss_their_footprints() {
    let Some(s) = shared() else { return };
    let file = example("straight-walk.json");
    let with = compose(&file.footprints, &s.composer);
    let without = compose_with(
        &file.footprints,
        &s.composer,
        ComposeOptions {
            cleanup: CleanupOptions {
                enabled: false,
                ..CleanupOptions::default()
            },
            ..ComposeOptions::default()
        },
    );
    let (mean_with, max_with) = placement_errors(&with);
    let (mean_without, max_without) = placement_errors(&without);
    println!(
        "straight-walk.json placement error: cleanup mean {:.3} mm, max {:.3} mm; \
         --no-cleanup mean {:.3} mm, max {:.3} mm",
        mean_with * 1000.0,
        max_with * 1000.0,
        mean_without * 1000.0,
        max_without * 1000.0
    );
    assert!(with.report.cleanup && !without.report.cleanup);
    assert_eq!(with.clip.frame_count(), without.clip.frame_count());
    assert_eq!(with.report.frames, without.report.frames);
    assert!(
        max_without > 0.002,
        "without cleanup the feet are already on the footprints ({:.3} mm): the test shows nothing",
        max_without * 1000.0
    );
    assert!(
        mean_without > mean_with && max_without > max_with,
        "cleanup did not bring the feet closer: mean {mean_without} → {mean_with} m, max {max_without} → {max_with} m"
    );
    assert_ne!(
        mocap_io::bvh::to_string(&with.clip),
        mocap_io::bvh::to_string(&without.clip)
    );
}

/// Mean ankle height of each foot over the standing pose (ground y = 0).
fn standing_ankle_height(composer: &Composer) -> [f64; 2] {
    let rig = composer.candidates().rig();
    let clip = composer.standing().placed(rig, DVec3::ZERO, 0.0).unwrap();
    let p = ClipPositions::compute(&clip);
    [Side::Left, Side::Right].map(|side| {
        (0..clip.frame_count())
            .map(|f| ankle(&p, composer, f, side).y)
            .sum::<f64>()
            / clip.frame_count() as f64
    })
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

#[test]
fn stairs_are_adapted_and_the_character_stands_on_the_upper_level() {
    let Some(s) = shared() else { return };
    let file = example("stair-rise.json");
    let c = compose(&file.footprints, &s.composer);
    let r = &c.report;
    let f = &r.footprints;
    assert!(r.corrections.is_empty(), "{:?}", r.corrections);
    let threshold = s.composer.database().patterns.height.stair_threshold;
    let mut rises = 0;
    for st in &r.steps {
        let rise = f[st.footprint].position[1] - f[st.support].position[1];
        if rise.abs() >= threshold {
            rises += 1;
            assert!(
                st.adapted && f[st.footprint].adapted,
                "step to footprint {} rises {rise:.2} m but is not adapted: {st:?}",
                st.footprint
            );
        }
    }
    assert!(
        rises >= 3,
        "only {rises} steps change height by {threshold} m"
    );
    // The character stands on the top: over the planted frames of the
    // footprints at the top height the ankle is at the standing pose's
    // ankle height above them (median) and the foot's lowest sole point on
    // them (mean height; a rolling foot's ankle dips below the standing
    // height at heel strike and toe-off while its heel or toe is down).
    let top = f
        .iter()
        .map(|x| x.position[1])
        .fold(f64::NEG_INFINITY, f64::max);
    assert!(top >= 0.5, "stair-rise.json rises {top} m");
    let stand = standing_ankle_height(&s.composer);
    let p = ClipPositions::compute(&c.clip);
    let plants: Vec<composer::eval::PlantSpan> = f
        .iter()
        .filter_map(|x| x.planted_frames.map(|[a, b]| (x.foot, a, b, x.position[1])))
        .collect();
    let soles =
        composer::eval::SoleHeights::of(&c.clip, &s.composer.candidates().rig().feet, &plants)
            .unwrap();
    let mut worst = 0.0_f64;
    let mut count = 0;
    for fr in f.iter().filter(|x| (x.position[1] - top).abs() < 1e-9) {
        let [a, b] = fr.planted_frames.expect("planted");
        let side = usize::from(fr.foot == Side::Right);
        let heights: Vec<f64> = (a..=b)
            .map(|t| ankle(&p, &s.composer, t, fr.foot).y - fr.position[1])
            .collect();
        let med = median(heights.clone());
        let sole = composer::eval::plant_height(&soles, &[(fr.foot, a, b, fr.position[1])]);
        println!(
            "footprint {:>2} (y {:.2} m) frames {a}–{b}: ankle above it median {:.1} mm, lowest sole point {:.1} mm above it on average; standing ankle {:.1} mm",
            fr.index,
            fr.position[1],
            med * 1000.0,
            sole * 1000.0,
            stand[side] * 1000.0
        );
        worst = worst.max((med - stand[side]).abs());
        assert!(
            (med - stand[side]).abs() <= 0.02,
            "footprint {}: median planted ankle height {:.1} mm above it, standing pose {:.1} mm",
            fr.index,
            med * 1000.0,
            stand[side] * 1000.0
        );
        assert!(
            (-0.001..=0.02).contains(&sole),
            "footprint {}: lowest sole point {:.1} mm above it on average",
            fr.index,
            sole * 1000.0
        );
        count += 1;
    }
    assert!(count >= 3, "{count} footprints on the top");
    println!(
        "largest difference from the standing ankle height: {:.1} mm",
        worst * 1000.0
    );
}

/// Angle between two rotations, degrees.
fn angle_deg(a: glam::DQuat, b: glam::DQuat) -> f64 {
    2.0 * a.dot(b).abs().min(1.0).acos().to_degrees()
}

#[test]
fn the_mixed_path_has_no_teleport_and_no_pop() {
    let Some(s) = shared() else { return };
    let file = example("mixed.json");
    let c = compose(&file.footprints, &s.composer);
    let clip = &c.clip;
    let names = joint_names(clip.skeleton());
    let (mut root_max, mut root_at) = (0.0_f64, 0);
    let (mut rot_max, mut rot_at, mut rot_joint) = (0.0_f64, 0, 0);
    for f in 1..clip.frame_count() {
        let d = (clip.root_translation(f) - clip.root_translation(f - 1)).length();
        if d > root_max {
            (root_max, root_at) = (d, f);
        }
        let (q0, q1) = (clip.frame_rotations(f - 1), clip.frame_rotations(f));
        for (j, (a, b)) in q0.iter().zip(q1).enumerate() {
            let d = angle_deg(*a, *b);
            if d > rot_max {
                (rot_max, rot_at, rot_joint) = (d, f, j);
            }
        }
    }
    println!(
        "mixed.json, {} frames: largest root displacement {:.1} mm/frame (frame {root_at}), \
         largest local rotation change {:.2}°/frame ({} at frame {rot_at})",
        clip.frame_count(),
        root_max * 1000.0,
        rot_max,
        names[rot_joint]
    );
    assert!(
        root_max < 0.2,
        "the root moves {root_max:.3} m between frames {} and {root_at}",
        root_at - 1
    );
    // The real cmu-deepmimic clips change a local rotation by up to 28° per
    // frame at their 99.9th percentile, 32.6° at the 99.99th and 48° at
    // most (49_04, left ankle); a pop is beyond what the data itself does.
    assert!(
        rot_max < 33.0,
        "{} turns {rot_max:.1}° between frames {} and {rot_at}",
        names[rot_joint],
        rot_at - 1
    );
}

#[test]
fn composing_twice_gives_the_same_clip() {
    let Some(s) = shared() else { return };
    for name in ["mixed.json", "walk-run-walk.json"] {
        let file = example(name);
        let a = compose(&file.footprints, &s.composer);
        let b = compose(&file.footprints, &s.composer);
        assert!(
            mocap_io::bvh::to_string(&a.clip) == mocap_io::bvh::to_string(&b.clip),
            "{name}: two compositions differ"
        );
        // Everything but the timings is the same too.
        let (mut ra, mut rb) = (a.report, b.report);
        ra.timings_ms.clear();
        rb.timings_ms.clear();
        assert_eq!(ra, rb, "{name}");
    }
}

// --- stages swapped in ----------------------------------------------------

/// Counts the calls of a stage it passes through to the composer's own.
#[derive(Default)]
struct Calls(AtomicUsize);

impl Calls {
    fn tick(&self) {
        self.0.fetch_add(1, Ordering::Relaxed);
    }
    fn get(&self) -> usize {
        self.0.load(Ordering::Relaxed)
    }
}

struct CountingClassifier<'a>(PaperClassifier, &'a Calls);

impl BehaviourClassifier for CountingClassifier<'_> {
    fn classify(
        &self,
        footprints: &[Footprint],
        patterns: &Patterns,
    ) -> Result<Vec<Classification>, ClassifyError> {
        self.1.tick();
        self.0.classify(footprints, patterns)
    }
}

struct CountingModel<'a>(&'a (dyn TransitionModel + Sync), &'a Calls);

impl TransitionModel for CountingModel<'_> {
    fn plan(
        &self,
        from: Behaviour,
        from_speed: f64,
        to: Behaviour,
        to_speed: f64,
    ) -> Result<TransitionPlan, TransitionError> {
        self.1.tick();
        self.0.plan(from, from_speed, to, to_speed)
    }
}

struct CountingSolver<'a>(MousasSolver, &'a Calls);

impl BlendSolver for CountingSolver<'_> {
    fn name(&self) -> &str {
        "counting-mousas2014"
    }
    fn tolerance(&self) -> Tolerance {
        self.0.tolerance()
    }
    fn select(&self, target: &LocalTarget, pool: &Pool<'_>) -> Result<Selection, BlendError> {
        self.1.tick();
        self.0.select(target, pool)
    }
}

struct CountingCleaner<'a>(KovarCleaner, &'a Calls);

impl FootskateCleaner for CountingCleaner<'_> {
    fn clean(
        &self,
        clip: &Clip,
        feet: &FootJoints,
        constraints: &[PlantConstraint],
    ) -> Result<Cleaned, CleanupError> {
        self.1.tick();
        self.0.clean(clip, feet, constraints)
    }
}

/// A solver of one example: the candidate whose own landing ankle is
/// nearest the target (no blending at all).
struct NearestExample;

impl BlendSolver for NearestExample {
    fn name(&self) -> &str {
        "nearest-example"
    }
    fn tolerance(&self) -> Tolerance {
        NO_PROMISE
    }
    fn select(&self, target: &LocalTarget, pool: &Pool<'_>) -> Result<Selection, BlendError> {
        let miss = |i: usize| horizontal(pool.candidate(i).params.ankle - target.end);
        let best = pool
            .members()
            .min_by(|&a, &b| miss(a).total_cmp(&miss(b)))
            .ok_or(BlendError::EmptyCandidates)?;
        Ok(selection_of(pool, &[(best, 1.0)]))
    }
}

fn swapped(
    f: &[Footprint],
    composer: &Composer,
    stages: Stages<'_>,
) -> Result<Composition, String> {
    swapped_with(f, composer, ComposeOptions::default(), stages)
}

fn swapped_with(
    f: &[Footprint],
    composer: &Composer,
    options: ComposeOptions,
    stages: Stages<'_>,
) -> Result<Composition, String> {
    let mut job = ComposeJob::new(f, composer);
    job.options = options;
    job.stages = stages;
    job.run().map_err(|e| e.to_string())
}

/// A transition model whose every plan is three steps at one speed.
struct ConstantModel(f64);

impl TransitionModel for ConstantModel {
    fn plan(
        &self,
        from: Behaviour,
        _from_speed: f64,
        to: Behaviour,
        _to_speed: f64,
    ) -> Result<TransitionPlan, TransitionError> {
        Ok(TransitionPlan {
            from,
            to,
            speeds: vec![self.0; 3],
            onset: 1,
            kind: PlanKind::Baseline,
        })
    }
}

/// The error of a composition that must fail.
fn refused(f: &[Footprint], composer: &Composer, stages: Stages<'_>) -> String {
    match swapped(f, composer, stages) {
        Ok(_) => panic!("composed with a stage that breaks its contract"),
        Err(e) => e,
    }
}

#[test]
fn stages_swapped_in_run_in_place_of_the_composers_own() {
    // A job, with whatever stages, can be shared by threads.
    fn shareable<T: Send + Sync>() {}
    shareable::<ComposeJob<'static>>();
    let Some(s) = shared() else { return };
    let c = &s.composer;
    let file = example("walk-run-walk.json");
    let f = &file.footprints;
    let (classified, planned, blended, cleaned) = Default::default();
    let classifier = CountingClassifier(
        PaperClassifier {
            lookahead: c.lookahead(),
        },
        &classified,
    );
    let model = CountingModel(&c.database().transitions, &planned);
    let solver = CountingSolver(MousasSolver::convex(), &blended);
    let cleaner = CountingCleaner(
        KovarCleaner::new(ComposeOptions::default().cleanup.footskate),
        &cleaned,
    );
    let ours = swapped(
        f,
        c,
        Stages {
            classifier: Some(&classifier),
            transitions: Some(&model),
            solver: Some(&solver),
            cleaner: Some(&cleaner),
        },
    )
    .unwrap();
    let own = compose(f, c);
    // Each stage ran; passing through to the composer's own, they give its
    // motion bit for bit.
    assert_eq!(classified.get(), 1);
    assert!(
        planned.get() >= 2,
        "a walk → run → walk plans 2 transitions, {} planned",
        planned.get()
    );
    assert!(
        blended.get() >= ours.report.steps.len(),
        "{} blends for {} steps",
        blended.get(),
        ours.report.steps.len()
    );
    assert_eq!(cleaned.get(), 1);
    assert_eq!(ours.report.solver, "counting-mousas2014");
    assert!(
        ours.report
            .steps
            .iter()
            .all(|st| st.solver == "counting-mousas2014")
    );
    assert!(
        mocap_io::bvh::to_string(&ours.clip) == mocap_io::bvh::to_string(&own.clip),
        "the stages passed through changed the motion"
    );
    // A transition model's speeds are the steps' target speeds in its
    // windows (both transitions plan 0.777 m/s here; the walk's and the
    // run's own speeds are elsewhere).
    let constant = swapped(
        f,
        c,
        Stages {
            transitions: Some(&ConstantModel(0.777)),
            ..Stages::default()
        },
    )
    .unwrap();
    let planned_speeds: Vec<f64> = constant
        .report
        .steps
        .iter()
        .filter_map(|st| st.target_speed_m_s)
        .collect();
    let at = planned_speeds
        .iter()
        .filter(|v| (**v - 0.777).abs() < 1e-12)
        .count();
    assert!(
        (2..planned_speeds.len()).contains(&at),
        "target speeds {planned_speeds:?}"
    );
    // A solver that does not blend at all changes the motion; the rest of
    // the pipeline still puts every foot on its footprint. The solver the
    // options name, which is not one of the composer's, is not used.
    let nearest = swapped_with(
        f,
        c,
        ComposeOptions {
            blending: BlendingOptions {
                solver: "nearest-example".into(),
                ..BlendingOptions::default()
            },
            ..ComposeOptions::default()
        },
        Stages {
            solver: Some(&NearestExample),
            ..Stages::default()
        },
    )
    .unwrap();
    assert_eq!(nearest.report.solver, "nearest-example");
    // Without one, the report names the solver the options name (two of
    // them are the same solver type, MousasSolver, with other settings).
    let printed = compose_with(
        f,
        c,
        ComposeOptions {
            blending: BlendingOptions {
                solver: "mousas2014-as-printed".into(),
                ..BlendingOptions::default()
            },
            ..ComposeOptions::default()
        },
    );
    assert_eq!(printed.report.solver, "mousas2014-as-printed");
    assert!(mocap_io::bvh::to_string(&nearest.clip) != mocap_io::bvh::to_string(&own.clip));
    assert!(nearest.report.steps.iter().all(|st| st.sources.len() == 1));
    assert!(clip_is_finite(&nearest.clip));
    let (mean, max) = placement_errors(&nearest);
    eprintln!(
        "nearest-example solver: placement mean {:.3} mm, max {:.3} mm",
        mean * 1e3,
        max * 1e3
    );
    assert!(
        max <= ComposeOptions::default().cleanup.placement_tolerance_m,
        "max placement error {max} m"
    );
    // Nor are footskate settings with a cleaner swapped in.
    let mut options = ComposeOptions::default();
    options.cleanup.footskate.blend_s = f64::NAN;
    assert!(options.validate().is_err());
    let calls = Calls::default();
    let kovar = CountingCleaner(
        KovarCleaner::new(ComposeOptions::default().cleanup.footskate),
        &calls,
    );
    let cleaned_own = swapped_with(
        f,
        c,
        options,
        Stages {
            cleaner: Some(&kovar),
            ..Stages::default()
        },
    )
    .unwrap();
    assert!(mocap_io::bvh::to_string(&cleaned_own.clip) == mocap_io::bvh::to_string(&own.clip));
}

/// A classifier with one label too few.
struct ShortClassifier(PaperClassifier);

impl BehaviourClassifier for ShortClassifier {
    fn classify(
        &self,
        footprints: &[Footprint],
        patterns: &Patterns,
    ) -> Result<Vec<Classification>, ClassifyError> {
        let mut labels = self.0.classify(footprints, patterns)?;
        labels.pop();
        Ok(labels)
    }
}

/// A way of breaking a blend result.
type Break = fn(&mut BlendResult);

/// A solver whose own `run` breaks the step it returns the given way.
struct BrokenSolver(Break);

impl BlendSolver for BrokenSolver {
    fn name(&self) -> &str {
        "broken"
    }
    fn tolerance(&self) -> Tolerance {
        MousasSolver::default().tolerance()
    }
    fn select(&self, target: &LocalTarget, pool: &Pool<'_>) -> Result<Selection, BlendError> {
        MousasSolver::default().select(target, pool)
    }
    fn run(&self, job: &BlendJob<'_>) -> Result<BlendResult, BlendError> {
        let mut r = MousasSolver::default().run(job)?;
        (self.0)(&mut r);
        Ok(r)
    }
}

/// `clip` with its frame time, or its first `frames` frames only.
fn reclocked(clip: &Clip, frame_time: f64, frames: usize) -> Clip {
    reposed(clip, clip.skeleton().clone(), frame_time, frames)
}

/// `clip`'s motion on `skeleton` (of as many joints).
fn reposed(clip: &Clip, skeleton: mocap_io::Skeleton, frame_time: f64, frames: usize) -> Clip {
    Clip::from_poses(
        skeleton,
        frame_time,
        frames,
        (0..frames)
            .flat_map(|fr| clip.frame_translations(fr).to_vec())
            .collect(),
        (0..frames)
            .flat_map(|fr| clip.frame_rotations(fr).to_vec())
            .collect(),
    )
    .unwrap()
}

#[test]
fn a_swapped_in_stage_that_breaks_its_contract_is_named() {
    let Some(s) = shared() else { return };
    let c = &s.composer;
    let file = example("straight-walk.json");
    let f = &file.footprints;
    let short = ShortClassifier(PaperClassifier {
        lookahead: c.lookahead(),
    });
    let dropped = EditingCleaner(|clip| {
        *clip = reclocked(clip, clip.frame_time(), clip.frame_count() - 1);
    });
    let slower = EditingCleaner(|clip| *clip = reclocked(clip, 0.05, clip.frame_count()));
    let nan = EditingCleaner(|clip| clip.frame_mut(3).0[0].x = f64::NAN);
    let own = compose(f, c).clip;
    let frames = own.frame_count();
    let none = Stages::default();
    let cleaner = |b| Stages {
        cleaner: Some(b),
        ..none
    };
    let solver = |b| Stages {
        solver: Some(b),
        ..none
    };
    let breaks: [(&str, Break); 8] = [
        ("a clip on another skeleton", |r| {
            let c = &r.step.clip;
            let mut joints = c.skeleton().joints().to_vec();
            joints[1].name.push_str("_renamed");
            let s = mocap_io::Skeleton::new(joints, c.skeleton().end_sites().to_vec()).unwrap();
            r.step.clip = reposed(c, s, c.frame_time(), c.frame_count());
        }),
        ("lift-off at frame", |r| {
            r.step.liftoff = r.step.touchdown + 1;
        }),
        ("and touch-down at", |r| {
            r.step.touchdown = r.step.clip.frame_count() + 3;
        }),
        ("sole heights for", |r| {
            r.step.action_sole_height.pop();
        }),
        ("contacts over", |r| r.step.contacts.frames += 1),
        ("carrier joint 99", |r| r.step.carrier.0 = 99),
        ("a frame time of 0.00001 s (expected", |r| {
            r.step.clip = reclocked(&r.step.clip, 1e-5, r.step.clip.frame_count());
        }),
        (
            "a non-finite joint translation or rotation at frame 0",
            |r| {
                r.step.clip.frame_mut(0).1[1].w = f64::NAN;
            },
        ),
    ];
    let broken: Vec<(BrokenSolver, &str)> = breaks
        .into_iter()
        .map(|(says, b)| (BrokenSolver(b), says))
        .collect();
    let labels = format!(
        "recognition: the classifier returned {} labels for {} footprints",
        f.len() - 1,
        f.len()
    );
    // (stages, the error's start, what it says after that)
    let mut cases = vec![
        (
            Stages {
                classifier: Some(&short),
                ..none
            },
            labels,
            "",
        ),
        (
            cleaner(&dropped),
            format!(
                "footskate cleanup: the cleaner returned {} frames for {frames}",
                frames - 1
            ),
            "",
        ),
        (
            cleaner(&slower),
            format!(
                "footskate cleanup: the cleaner returned a frame time of 0.05 s for {} s",
                own.frame_time()
            ),
            "",
        ),
        (
            cleaner(&nan),
            "footskate cleanup: the cleaner returned a non-finite joint translation or rotation at frame 3".into(),
            "",
        ),
    ];
    for (b, says) in &broken {
        cases.push((
            solver(b),
            "blend: step to footprint 2 (corrected sequence): solver `broken` returned ".into(),
            says,
        ));
    }
    for (stages, start, says) in cases {
        let err = refused(f, c, stages);
        assert!(
            err.starts_with(&start) && err[start.len()..].contains(says),
            "{err}\nexpected: {start}…{says}"
        );
    }
}

/// After a two-feet landing, a hop on one foot (from examples that hold the
/// free foot up) still puts the other foot down on its footprint: it stands
/// there for `landing_stance_s` from the join. A path found by composing
/// random ones: a hop, a one-foot jump landing on both feet (3 and 4), a
/// hop on the right foot down a 0.17 m step. Without the hold footprint 3
/// was never stood on.
#[test]
fn the_other_foot_of_a_two_feet_landing_stands_before_a_hop() {
    let Some(s) = shared() else { return };
    let f = step_db::footprint::FootprintFile::parse(
        r#"{"footprints": [
  {"foot": "left", "position": [4.164970885258766, 0.0, 3.7683545829948764], "heading_deg": -68.54834693814853},
  {"foot": "right", "position": [4.091827685726036, 0.0, 3.5822092839349344], "heading_deg": -68.54834693814853},
  {"foot": "right", "position": [4.072410922946071, 0.0, 3.62570914848152], "heading_deg": -68.10707439511576},
  {"foot": "left", "position": [2.5357393381920503, 0.0, 3.315568816170731], "heading_deg": -123.85026050846167},
  {"foot": "right", "position": [2.3828231601781704, 0.0, 3.038363155664214], "heading_deg": -79.74720428687009},
  {"foot": "right", "position": [1.284961358978735, -0.17, 2.5744640895824973], "heading_deg": -113.65167007856303}
]}"#,
        step_db::footprint::Encoding::Json,
        "landing-then-hop.json",
    )
    .unwrap()
    .footprints;
    let c = compose(&f, &s.composer);
    let labels: Vec<&str> = c
        .report
        .footprints
        .iter()
        .map(|x| x.behaviour.as_str())
        .collect();
    assert_eq!(
        labels[3..],
        ["jump-two-feet", "jump-two-feet", "hop"],
        "{labels:?}"
    );
    let left = &c.report.footprints[3];
    let [a, b] = left.planted_frames.expect("footprint 3 is stood on");
    let hold =
        (ComposeOptions::default().plants.landing_stance_s / c.report.frame_time).round() as usize;
    assert!(b - a < hold, "{a}..={b}");
    assert!(left.max_placement_error_m.unwrap() <= 0.001, "{left:?}");
    assert!(c.report.notes.is_empty(), "{:?}", c.report.notes);
}

/// A footprint whose planted ankle stays more than
/// `placement_tolerance_m` from it is noted in the report (the clip is
/// still made), and refused in strict mode with an error naming it.
#[test]
fn a_footprint_its_foot_cannot_reach_is_noted_or_refused() {
    let Some(s) = shared() else { return };
    let f = step_db::footprint::FootprintFile::parse(
        UNPLACED,
        step_db::footprint::Encoding::Json,
        "unplaced.json",
    )
    .unwrap()
    .footprints;
    let c = compose(&f, &s.composer);
    let tol = ComposeOptions::default().cleanup.placement_tolerance_m;
    let unplaced: Vec<usize> = c
        .report
        .footprints
        .iter()
        .filter(|x| x.max_placement_error_m.is_some_and(|d| d > tol))
        .map(|x| x.index)
        .collect();
    assert!(unplaced.contains(&0), "{unplaced:?}");
    for i in &unplaced {
        let tag = format!("footprint {i} ");
        assert!(
            c.report
                .notes
                .iter()
                .any(|n| n.starts_with(&tag) && n.contains("cannot be reached")),
            "{tag} not in {:?}",
            c.report.notes
        );
    }
    let mut job = ComposeJob::new(&f, &s.composer);
    job.options.correction = patterns::correct::CorrectionMode::Strict;
    match job.run() {
        Err(composer::compose::ComposeError::Unreached {
            index, distance_m, ..
        }) => {
            assert_eq!(index, unplaced[0]);
            assert!(distance_m.is_some_and(|d| d > tol), "{distance_m:?}");
        }
        Err(e) => panic!("another error: {e}"),
        Ok(_) => panic!("strict mode composed a path it cannot place"),
    }
    // Without the cleanup nothing is checked: the feet are the blends'.
    let raw = compose_with(
        &f,
        &s.composer,
        ComposeOptions {
            cleanup: CleanupOptions {
                enabled: false,
                ..CleanupOptions::default()
            },
            ..ComposeOptions::default()
        },
    );
    assert!(
        raw.report
            .notes
            .iter()
            .all(|n| !n.contains("cannot be reached"))
    );
    rejects(
        ComposeOptions {
            cleanup: CleanupOptions {
                placement_tolerance_m: 0.0,
                ..CleanupOptions::default()
            },
            ..ComposeOptions::default()
        },
        "placement_tolerance_m",
    );
}

/// When one foot hops, the other is held up: it is not planted back on the
/// footprint it left before the hops, which they have carried the body
/// away from (examples/hop.json with 0.6 m hops: the right foot's last
/// footprint ends up 2.1 m behind). Before, that foot was pinned there
/// through the hops and the last hop's landing missed by 5 cm.
#[test]
fn a_foot_held_up_through_hops_is_not_planted_back_where_it_left() {
    let Some(s) = shared() else { return };
    let mut f = example("hop.json").footprints;
    let z = [
        0.0, 0.0, 0.34, 0.68, 1.02, 1.62, 2.22, 2.82, 2.82, 3.16, 3.5, 3.84, 3.84,
    ];
    assert_eq!(f.len(), z.len());
    for (x, z) in f.iter_mut().zip(z) {
        x.position[2] = z;
    }
    let c = compose(&f, &s.composer);
    let fp = &c.report.footprints;
    let hops: Vec<usize> = fp
        .iter()
        .filter(|x| x.behaviour == "hop")
        .map(|x| x.index)
        .collect();
    assert_eq!(hops, [5, 6, 7], "{:?}", c.report.table());
    // Footprint 3 is the right foot's last before the hops.
    assert_eq!(fp[3].foot, Side::Right);
    let [_, last_3] = fp[3].planted_frames.expect("planted");
    let [hops_begin, _] = fp[5].planted_frames.expect("planted");
    assert!(
        last_3 < hops_begin,
        "the right foot stands on footprint 3 until frame {last_3}, after the hops begin at {hops_begin}"
    );
    let (_, max) = placement_errors(&c);
    assert!(
        max < 1e-3,
        "a footprint is {max} m off\n{}",
        c.report.table()
    );
    assert!(c.report.notes.is_empty(), "{:?}", c.report.notes);
}

/// Bandai Namco's skeleton has position channels on every joint and its
/// motion on the pelvis under a static `joint_Root`; three.js adds non-root
/// position channels to the OFFSET (the character would be twice its
/// height there). The composed clip carries its motion on the root and has
/// no position channel below it, with the world positions unchanged.
#[test]
fn composed_bandai_motion_is_on_the_root_only() {
    let Ok(dir) = mocap_io::data::mocap_dir(None) else {
        eprintln!("skipped: no capture folder");
        return;
    };
    let opts = step_db::build::BuildOptions::new(&dir, "bandai-namco").unwrap();
    let (db, _) = step_db::build::build_database(&opts).unwrap();
    let composer = Composer::new(composer::database::Database::from_steps(db).unwrap()).unwrap();
    let file = example("straight-walk.json");
    let c = compose(&file.footprints, &composer);
    let skeleton = c.clip.skeleton();
    for j in &skeleton.joints()[1..] {
        assert!(
            !j.has_position_channels(),
            "{} keeps position channels",
            j.name
        );
    }
    assert!(skeleton.joints()[0].has_position_channels());
    // The planted ankles are still on their footprints, i.e. the forward
    // kinematics did not change when the motion moved to the root.
    let positions = ClipPositions::compute(&c.clip);
    for fp in &c.report.footprints {
        let Some([a, b]) = fp.ankle_frames() else {
            continue;
        };
        for f in [a, b] {
            let p = ankle(&positions, &composer, f, fp.foot);
            let d = horizontal(p - DVec3::from_array(fp.position));
            assert!(
                d < 1e-3,
                "footprint {} frame {f}: ankle {d} m away",
                fp.index
            );
        }
    }
    // And the written file reads back the same.
    let text = mocap_io::bvh::to_string(&c.clip);
    let back = mocap_io::bvh::read_bytes(text.as_bytes()).unwrap().clip;
    let again = ClipPositions::compute(&back);
    let n = back.skeleton().joint_count();
    for f in 0..back.frame_count() {
        for j in 0..n {
            assert!((again.joint(f, j) - positions.joint(f, j)).length() < 1e-6);
        }
    }
}

/// Footprint `k` of `f` blended as `behaviour` (paper solver), from
/// footprint `k − 2` with support `k − 1`.
fn blended(
    composer: &Composer,
    f: &[Footprint],
    k: usize,
    behaviour: step_db::steps::StepLabel,
) -> blend::BlendedStep {
    let bf = blend::Footprint::from;
    let target = blend::TargetStep {
        action: f[k].foot,
        support: bf(&f[k - 1]),
        start: bf(&f[k - 2]),
        end: bf(&f[k]),
        behaviour,
    };
    let job = blend::BlendJob::new(target, composer.candidates());
    job.run(&blend::MousasSolver::default()).unwrap().step
}

/// A blended step lifted by `compose::clearance::lift_swing`: the largest
/// lift, joint positions before and after, and the fade in frames.
struct Lifted {
    most: f64,
    before: ClipPositions,
    after: ClipPositions,
    fade: f64,
}

fn lifted(step: &blend::BlendedStep, feet: &mocap_io::FootJoints) -> Option<Lifted> {
    let (clip, most) = composer::compose::clearance::lift_swing(step, feet).unwrap()?;
    Some(Lifted {
        most,
        before: ClipPositions::compute(&step.clip),
        after: ClipPositions::compute(&clip),
        fade: (composer::compose::clearance::FADE_S / step.clip.frame_time()).max(1.0),
    })
}

/// Height of a foot's lowest point (ankle or toe) at frame `fr`.
fn lowest_sole(p: &ClipPositions, foot: mocap_io::Foot, fr: usize) -> f64 {
    let toe = match foot.toe {
        mocap_io::ToePoint::Joint(j) => p.joint(fr, j),
        mocap_io::ToePoint::EndSite(e) => p.end_site(fr, e),
    };
    p.joint(fr, foot.ankle).y.min(toe.y)
}

/// Swing clearance: blended walking steps of the straight and curved
/// example paths, lifted by `compose::clearance::lift_swing`, keep every
/// frame outside the swing, are never lowered, and in the middle of the
/// swing (fade = 1) put the foot's lowest point exactly at the examples'
/// clearance wherever the blend was lower. At least one step needs a lift
/// of more than 1 mm (blends of rotations do lower the swing).
#[test]
fn swing_clearance_raises_low_swings_to_the_examples_clearance() {
    let Some(s) = shared() else { return };
    let composer = &s.composer;
    let rig = composer.candidates().rig();
    let (mut largest, mut checked): (f64, usize) = (0.0, 0);
    for name in ["straight-walk.json", "curved-walk.json"] {
        let f = example(name).footprints;
        for k in 2..f.len() {
            let step = blended(composer, &f, k, step_db::steps::StepLabel::Walk);
            let Some(Lifted {
                most,
                before,
                after,
                fade,
            }) = lifted(&step, &rig.feet)
            else {
                continue;
            };
            largest = largest.max(most);
            let foot = rig.feet.side(step.action);
            let sole = |p: &ClipPositions, fr: usize| lowest_sole(p, foot, fr);
            for fr in 0..step.clip.frame_count() {
                let moved = (after.joint(fr, foot.ankle) - before.joint(fr, foot.ankle)).length();
                if fr < step.liftoff || fr >= step.touchdown {
                    assert!(
                        moved < 1e-12,
                        "{name} step {k}: frame {fr} outside the swing moved {moved} m"
                    );
                    continue;
                }
                let rise = after.joint(fr, foot.ankle).y - before.joint(fr, foot.ankle).y;
                assert!(
                    rise > -1e-9,
                    "{name} step {k}: frame {fr} lowered by {rise} m"
                );
                let from_plant = (fr - step.liftoff).min(step.touchdown - fr) as f64;
                let (was, wanted) = (sole(&before, fr), step.action_sole_height[fr]);
                if from_plant >= fade && wanted > was {
                    let now = sole(&after, fr);
                    checked += 1;
                    assert!(
                        (now - wanted).abs() < 1e-6,
                        "{name} step {k}: frame {fr} sole {now} m, examples' {wanted} m"
                    );
                }
            }
        }
    }
    assert!(
        largest > 1e-3,
        "no blended step needed more than {largest} m of lift"
    );
    assert!(
        checked > 10,
        "only {checked} lifted mid-swing frames checked"
    );
    eprintln!(
        "largest lift {:.1} mm, {checked} mid-swing frames at the examples' clearance",
        largest * 1e3
    );
}

/// Swing clearance of the support foot: running steps start in the flight,
/// with the support foot coming down to its touch-down. Blended running
/// steps along the walk → run → walk path, lifted by `lift_swing`, keep that
/// foot's frames from its touch-down on, never lower it, and before the
/// fade put its lowest point at the examples' clearance wherever the blend
/// was lower; at least one such frame is lifted.
#[test]
fn swing_clearance_raises_a_running_steps_support_foot_before_it_lands() {
    let Some(s) = shared() else { return };
    let composer = &s.composer;
    let rig = composer.candidates().rig();
    let f = example("walk-run-walk.json").footprints;
    let mut checked = 0;
    for k in 2..f.len() {
        let step = blended(composer, &f, k, step_db::steps::StepLabel::Run);
        let frames = step.clip.frame_count();
        // (A hop's support foot is its action foot.)
        let Some(down) = (0..frames)
            .find(|&fr| step.contacts.in_contact(step.support, fr))
            .filter(|_| step.support != step.action)
        else {
            continue;
        };
        let Some(Lifted {
            before,
            after,
            fade,
            ..
        }) = lifted(&step, &rig.feet)
        else {
            continue;
        };
        let foot = rig.feet.side(step.support);
        let sole = |p: &ClipPositions, fr: usize| lowest_sole(p, foot, fr);
        for fr in 0..frames {
            let (a, b) = (before.joint(fr, foot.ankle), after.joint(fr, foot.ankle));
            if fr >= down {
                let moved = (b - a).length();
                assert!(
                    moved < 1e-12,
                    "step {k}: support frame {fr} moved {moved} m"
                );
                continue;
            }
            assert!(b.y - a.y > -1e-9, "step {k}: support frame {fr} lowered");
            let (was, wanted) = (sole(&before, fr), step.support_sole_height[fr]);
            if (down - fr) as f64 >= fade && wanted > was + 1e-4 {
                let now = sole(&after, fr);
                checked += 1;
                assert!(
                    (now - wanted).abs() < 1e-6,
                    "step {k}: support frame {fr} sole {now} m, examples' {wanted} m"
                );
            }
        }
    }
    assert!(checked > 0, "no running step's support foot was lifted");
    eprintln!("{checked} support-foot frames lifted to the examples' clearance");
}

/// `BlendingOptions::swing_clearance` is applied by the composition (and
/// `false` turns it off): the straight walk's feet swing higher with it.
#[test]
fn the_composition_applies_swing_clearance() {
    let Some(s) = shared() else { return };
    let f = example("straight-walk.json").footprints;
    let with = compose(&f, &s.composer);
    let without = compose_with(
        &f,
        &s.composer,
        ComposeOptions {
            blending: BlendingOptions {
                swing_clearance: false,
                ..BlendingOptions::default()
            },
            ..ComposeOptions::default()
        },
    );
    assert_eq!(with.clip.frame_count(), without.clip.frame_count());
    let (a, b) = (
        ClipPositions::compute(&with.clip),
        ClipPositions::compute(&without.clip),
    );
    let mut higher: f64 = 0.0;
    for fr in 0..with.clip.frame_count() {
        for side in [Side::Left, Side::Right] {
            let rise = ankle(&a, &s.composer, fr, side).y - ankle(&b, &s.composer, fr, side).y;
            higher = higher.max(rise);
        }
    }
    assert!(
        higher > 1e-3,
        "the feet swing at most {higher} m higher with clearance"
    );
}

/// The planted frames of every footprint planted in both compositions
/// (index, `a`'s, `b`'s); the others must be unplanted in both.
fn planted_pairs(a: &Composition, b: &Composition) -> Vec<(usize, [usize; 2], [usize; 2])> {
    let (fa, fb) = (&a.report.footprints, &b.report.footprints);
    assert_eq!(fa.len(), fb.len());
    fa.iter()
        .zip(fb)
        .filter_map(|(x, y)| match (x.planted_frames, y.planted_frames) {
            (Some(p), Some(q)) => Some((x.index, p, q)),
            (p, q) => {
                assert_eq!(p, q, "footprint {}", x.index);
                None
            }
        })
        .collect()
}

#[test]
fn plants_are_released_early_by_at_most_their_limit() {
    let Some(s) = shared() else { return };
    let f = example("mixed.json").footprints;
    let held = compose_with(
        &f,
        &s.composer,
        ComposeOptions {
            plants: PlantOptions {
                plant_trim_max_share: 0.0,
                ..PlantOptions::default()
            },
            ..ComposeOptions::default()
        },
    );
    let options = ComposeOptions::default();
    let share = options.plants.plant_trim_max_share;
    let trimmed = compose_with(&f, &s.composer, options);
    assert_eq!(held.clip.frame_count(), trimmed.clip.frame_count());
    let mut shortened = 0;
    for (index, [h0, h1], [t0, t1]) in planted_pairs(&held, &trimmed) {
        let len = h1 - h0 + 1;
        assert_eq!(t0, h0, "footprint {index}: the plant starts elsewhere");
        assert!(
            t1 <= h1 && h1 - t1 <= (len as f64 * share).floor() as usize,
            "footprint {index}: contact {h0}..={h1}, held {t0}..={t1}"
        );
        shortened += usize::from(t1 < h1);
    }
    // The roll onto the toe is released on the mixed path's walking steps.
    assert!(shortened > 0, "no plant was released early");
    rejects(
        ComposeOptions {
            plants: PlantOptions {
                plant_trim_max_share: 1.5,
                ..PlantOptions::default()
            },
            ..ComposeOptions::default()
        },
        "plant_trim_max_share",
    );
}

/// `PlantOptions::plant_start_trim_s` must be in 0–1 s (its effect on a
/// held-out clip: `plants_start_once_the_landing_foot_has_slowed` in
/// tests/heldout.rs).
#[test]
fn a_plant_start_trim_out_of_range_is_rejected() {
    for bad in [-0.1, f64::NAN, 2.0] {
        rejects(
            ComposeOptions {
                plants: PlantOptions {
                    plant_start_trim_s: bad,
                    ..PlantOptions::default()
                },
                ..ComposeOptions::default()
            },
            "plant_start_trim_s",
        );
    }
}

/// After a two-feet landing (or a hop) the foot that steps next stood on
/// its footprint for a few frames in the capture; examples that lift their
/// action foot at once gave it a one-frame plant. With
/// `landing_stance_s` the step blends examples that start standing.
#[test]
fn a_foot_that_has_just_landed_stands_before_it_steps_again() {
    let Some(s) = shared() else { return };
    // Planted frames of every footprint the next step leaves right after
    // the step that landed on it.
    let stances = |options: ComposeOptions, name: &str| -> Vec<(usize, usize)> {
        let file = example(name);
        let c = compose_with(&file.footprints, &s.composer, options);
        let steps = &c.report.steps;
        steps
            .windows(2)
            .filter_map(|w| {
                let (prev, next) = (&w[0], &w[1]);
                let start = next.start;
                (prev.footprint == start || prev.also == Some(start)).then(|| {
                    let [a, b] = c.report.footprints[start].planted_frames.unwrap_or([1, 0]);
                    (start, (b + 1).saturating_sub(a))
                })
            })
            .collect()
    };
    let mut longer = 0;
    for name in [
        "jump-one-foot.json",
        "jump-two-feet.json",
        "hop.json",
        "mixed.json",
    ] {
        let on = stances(ComposeOptions::default(), name);
        let off = stances(
            ComposeOptions {
                plants: PlantOptions {
                    landing_stance_s: 0.0,
                    ..PlantOptions::default()
                },
                ..ComposeOptions::default()
            },
            name,
        );
        println!("{name}: (footprint, planted frames) with {on:?}, without {off:?}");
        assert_eq!(on.len(), off.len());
        for ((fp, with), (_, without)) in on.iter().zip(&off) {
            assert!(
                with >= without,
                "{name}: footprint {fp} stands {with} frames, {without} without"
            );
            longer += usize::from(with > without);
        }
    }
    assert!(
        longer > 0,
        "no landing stands longer: the test shows nothing"
    );
}

/// A blended step that lands beside its footprint (the one-foot jump of
/// examples/jump-one-foot.json lands 0.26 m off on the shared data) has its
/// body moved by `landing_warp` of the miss: the report says how far, and
/// without the cleanup the landing foot's planted frames are that much
/// nearer the footprint than with the warp off.
#[test]
fn the_body_carries_a_share_of_the_landing_miss() {
    let Some(s) = shared() else { return };
    let f = example("jump-one-foot.json").footprints;
    let run = |share: f64| {
        compose_with(
            &f,
            &s.composer,
            ComposeOptions {
                blending: BlendingOptions {
                    landing_warp: share,
                    ..BlendingOptions::default()
                },
                cleanup: CleanupOptions {
                    enabled: false,
                    ..CleanupOptions::default()
                },
                ..ComposeOptions::default()
            },
        )
    };
    let (off, on) = (run(0.0), run(0.75));
    let mut checked = 0;
    for (a, b) in off.report.steps.iter().zip(&on.report.steps) {
        assert_eq!(a.footprint, b.footprint);
        assert_eq!(a.carried_m, 0.0);
        assert!(
            (b.carried_m - 0.75 * b.blend_ankle_error_m).abs() < 1e-9,
            "step to footprint {}: carried {} m of a {} m miss",
            b.footprint,
            b.carried_m,
            b.blend_ankle_error_m
        );
        if b.blend_ankle_error_m < 0.1 {
            continue;
        }
        let placed = |c: &Composition| {
            c.report.footprints[b.footprint]
                .placement_error_m
                .expect("planted")
        };
        let (was, now) = (placed(&off), placed(&on));
        eprintln!(
            "footprint {}: miss {:.3} m, planted ankle {was:.3} → {now:.3} m off",
            b.footprint, b.blend_ankle_error_m
        );
        assert!(
            now < 0.6 * was,
            "footprint {}: planted ankle {was} → {now} m off",
            b.footprint
        );
        checked += 1;
    }
    assert!(checked > 0, "no step of the path misses its footprint");
    rejects(
        ComposeOptions {
            blending: BlendingOptions {
                landing_warp: 1.5,
                ..BlendingOptions::default()
            },
            ..ComposeOptions::default()
        },
        "landing_warp",
    );
}

/// A run that sets off from a standing foot (after a walking step)
/// blends examples that start on that foot, which then pushes off instead
/// of leaving the ground mid-flight: on examples/walk-run-walk.json and
/// mixed.json that foot stands longer at every walk → run change, and the
/// joints move more smoothly there (`landing_stance_s` 0 turns it off).
#[test]
fn a_run_sets_off_from_a_standing_foot() {
    let Some(s) = shared() else { return };
    // Per walk → run change: the run's start footprint, its planted frames,
    // and the largest joint acceleration within two frames of the join.
    let changes = |options: ComposeOptions, name: &str| -> Vec<(usize, usize, f64)> {
        let file = example(name);
        let c = compose_with(&file.footprints, &s.composer, options);
        let p = ClipPositions::compute(&c.clip);
        let steps = &c.report.steps;
        steps
            .windows(2)
            .filter(|w| w[0].behaviour.starts_with("walk") && w[1].behaviour.starts_with("run"))
            .map(|w| {
                let start = w[1].start;
                let [a, b] = c.report.footprints[start].planted_frames.unwrap_or([1, 0]);
                let most = composer::eval::largest_acceleration_near(&p, w[1].first_frame).0;
                (start, (b + 1).saturating_sub(a), most)
            })
            .collect()
    };
    let mut checked = 0;
    for name in ["walk-run-walk.json", "mixed.json"] {
        let on = changes(ComposeOptions::default(), name);
        let off = changes(
            ComposeOptions {
                plants: PlantOptions {
                    landing_stance_s: 0.0,
                    ..PlantOptions::default()
                },
                ..ComposeOptions::default()
            },
            name,
        );
        println!("{name}: (footprint, planted frames, join accel) with {on:?}, without {off:?}");
        assert_eq!(on.len(), off.len());
        for ((fp, with, a_on), (_, without, a_off)) in on.iter().zip(&off) {
            assert!(
                with > without,
                "{name}: footprint {fp} stands {with} frames, {without} without"
            );
            assert!(
                a_on < a_off,
                "{name}: footprint {fp}: join acceleration {a_on} m/frame², {a_off} without"
            );
            checked += 1;
        }
    }
    assert!(checked > 0, "no walk → run change in the example paths");
}

/// The shared database without the steps of `clip` (a path relative to the
/// capture folder), and that clip's footprints: what the held-out
/// evaluation composes (`composer::eval::held_out`).
fn held_out(s: &Shared, clip: &str) -> (Composer, Vec<Footprint>) {
    let captured = composer::eval::read_metres(&s.mocap.join(clip)).unwrap();
    let rest =
        composer::eval::held_out_database(&s.mocap, &s.composer.database().steps, clip).unwrap();
    let composer = Composer::new(Database::from_steps(rest).unwrap()).unwrap();
    let f = composer::eval::footprints_of(&captured, s.composer.database().steps.feet);
    (composer, f)
}

/// The largest joint acceleration (m/frame²) within two frames of any join
/// of a composition, as the held-out evaluation measures it.
fn largest_join_acceleration(c: &Composition) -> f64 {
    composer::eval::largest_join_acceleration(&ClipPositions::compute(&c.clip), &c.report)
        .map_or(0.0, |w| w.accel)
}

/// Steps whose own capture is abrupt where steps are joined (`join_accel`
/// above `ROUGH_JOIN_RATIO` × the database's `frame_accel_p99`) are left out
/// of blending. cmu 127_16 (runs) held out: with them, a join reaches 1.56×
/// the real clips' 99th percentile; without, 1.24×. (cmu 127_22 was the
/// example, 1.80× → 0.85×, until blends stopped skipping through examples,
/// `blend::BlendOptions::drop_skipped`: now 1.08× → 0.88×.)
#[test]
fn steps_rough_at_their_joins_are_not_blended() {
    use composer::joins::{ROUGH_JOIN_RATIO, smooth_join_candidates};
    let Some(s) = shared() else { return };
    let steps = &s.composer.database().steps;
    let limit = ROUGH_JOIN_RATIO * steps.frame_accel_p99;
    let rough: Vec<usize> = steps
        .steps
        .iter()
        .filter(|st| st.join_accel > limit)
        .map(|st| st.id)
        .collect();
    assert!(!rough.is_empty(), "no step over {limit} m/s² at its joins");
    let all = blend::CandidateSet::from_database(steps).unwrap();
    let smooth = smooth_join_candidates(&all, steps, ROUGH_JOIN_RATIO);
    let rough_candidates = all.filtered(|st| st.join_accel > limit).len();
    assert!(rough_candidates > 0, "no rough step is a candidate");
    assert_eq!(smooth.len() + rough_candidates, all.len());
    assert_eq!(s.composer.candidates().len(), smooth.len());
    // A ratio nothing is over keeps the set whole.
    assert_eq!(smooth_join_candidates(&all, steps, 1e9).len(), all.len());

    let clip = "cmu-deepmimic/127_16.bvh";
    let (gated, f) = held_out(s, clip);
    let rest = gated.database().clone();
    let every = blend::CandidateSet::from_database(&rest.steps).unwrap();
    let ungated = Composer::with_candidates(rest, every).unwrap();
    let p99 = composer::eval::real_frame_accel_p99(
        &s.mocap,
        &composer::eval::clips_of(steps),
        steps.build.fps,
    )
    .unwrap();
    let ours = largest_join_acceleration(&compose_with(&f, &gated, ComposeOptions::default()));
    let with_rough =
        largest_join_acceleration(&compose_with(&f, &ungated, ComposeOptions::default()));
    println!(
        "{clip}: largest join acceleration {:.2}× p99, {:.2}× with the rough steps",
        ours / p99,
        with_rough / p99
    );
    assert!(
        ours <= 0.85 * with_rough,
        "{clip}: {:.2}× p99, {:.2}× with the rough steps",
        ours / p99,
        with_rough / p99
    );
    assert!(
        with_rough > 1.2 * p99,
        "{clip}: {:.2}× p99 with the rough steps",
        with_rough / p99
    );
}

/// A step whose action foot was already up as the previous step touched
/// down began its swing in that step, and is not slowed for its reach
/// (`SpeedOptions::reach_time_scale`). In examples/hop.json the right foot
/// is held up through three hops; the walk that puts it down (to footprint
/// 8, from footprint 3) asks it to travel far beyond its blend, which
/// starts with that foot on the ground. Counted as its own swing (the
/// previous step's support foot, the hopping one, was down), that walk was
/// played 1.5× as long.
#[test]
fn a_swing_begun_in_an_earlier_step_is_not_slowed_for_its_reach() {
    let Some(s) = shared() else { return };
    let c = compose(&example("hop.json").footprints, &s.composer);
    let steps = &c.report.steps;
    let after_hops = (1..steps.len())
        .find(|&i| steps[i - 1].behaviour == "hop" && steps[i].behaviour != "hop")
        .expect("a step after the hops");
    let st = &steps[after_hops];
    assert!(
        st.start + 1 < st.footprint,
        "the step to footprint {} starts from footprint {}, not from before the hops",
        st.footprint,
        st.start
    );
    assert_eq!(
        st.reach_time_scale, 1.0,
        "the step to footprint {} (from {}) is slowed for its reach",
        st.footprint, st.start
    );
    // Every other step stays within the cap, speed plan included.
    let cap = ComposeOptions::default().speeds.reach_time_scale;
    for st in steps {
        assert!(
            st.reach_time_scale == 1.0 || st.time_scale <= cap + 1e-9,
            "step to footprint {}: {} in all",
            st.footprint,
            st.time_scale
        );
    }
}

/// The reach time scale's settings are checked: a scale below 1 (which
/// would quicken a step for its reach) or not a number, and a slack below 1.
#[test]
fn reach_time_scale_settings_are_checked() {
    for reach_time_scale in [0.9, f64::NAN, 5.0] {
        rejects(
            ComposeOptions {
                speeds: SpeedOptions {
                    reach_time_scale,
                    ..SpeedOptions::default()
                },
                ..ComposeOptions::default()
            },
            "reach_time_scale",
        );
    }
    for reach_slack in [0.9, f64::NAN] {
        rejects(
            ComposeOptions {
                speeds: SpeedOptions {
                    reach_slack,
                    ..SpeedOptions::default()
                },
                ..ComposeOptions::default()
            },
            "reach_slack",
        );
    }
    let mut off = ComposeOptions::default();
    off.speeds.reach_time_scale = 1.0;
    assert!(off.validate().is_ok(), "1 (never) is refused");
}

/// Running steps in a transition window are slowed towards the planned
/// speed but never played faster (`run_time_scale`); walking steps still
/// are. The paths: the example files, and the footprints of cmu 127_21
/// (run → walk → hop) composed without that clip's steps, as the held-out
/// evaluation does; two of its runs are quickened with the walking range,
/// so the default is what keeps them at their pace.
#[test]
fn running_steps_are_never_played_faster() {
    let Some(s) = shared() else { return };
    let clip = "cmu-deepmimic/127_21.bvh";
    let (held_out, f) = held_out(s, clip);
    let mut paths: Vec<(String, Vec<Footprint>, &Composer)> = example_files()
        .iter()
        .map(|path| {
            let name = path.file_name().unwrap().to_string_lossy().into_owned();
            (
                name,
                FootprintFile::read(path).unwrap().footprints,
                &s.composer,
            )
        })
        .collect();
    paths.push((clip.into(), f, &held_out));
    let runs = |options: &ComposeOptions| -> Vec<(String, usize, f64)> {
        paths
            .iter()
            .flat_map(|(name, f, composer)| {
                let c = compose_with(f, composer, options.clone());
                c.report
                    .steps
                    .into_iter()
                    .filter(|st| st.blended_as.starts_with("run"))
                    .map(move |st| (name.clone(), st.footprint, st.time_scale))
                    .collect::<Vec<_>>()
            })
            .collect()
    };
    let default = ComposeOptions::default();
    let ours = runs(&default);
    assert!(!ours.is_empty(), "no running step in the example paths");
    for (name, fp, scale) in &ours {
        assert!(
            *scale >= 1.0,
            "{name}: the run to footprint {fp} is played at {scale}"
        );
    }
    let quickened = runs(&ComposeOptions {
        speeds: SpeedOptions {
            run_time_scale: default.speeds.time_scale,
            ..default.speeds
        },
        ..default.clone()
    });
    let faster: Vec<_> = quickened.iter().filter(|(_, _, sc)| *sc < 1.0).collect();
    println!("runs quickened with the walking range: {faster:?}");
    assert!(
        !faster.is_empty(),
        "no run is quickened with the walking range either"
    );
    rejects(
        ComposeOptions {
            speeds: SpeedOptions {
                run_time_scale: (1.1, 1.25),
                ..SpeedOptions::default()
            },
            ..ComposeOptions::default()
        },
        "run_time_scale",
    );
}

/// Hops without hop examples (cmu 49_02, the only capture of hops, held
/// out) are blended from the first substitute behaviour that lands within
/// `substitute_miss_m` of the footprint, else the closest: they land
/// 0.08–0.38 m off. The first substitute that merely stands (a running
/// one-foot jump) landed them 1.2–2.0 m off. The free foot those two-feet
/// jumps put down is held where it lands (`hold_free_contacts`).
#[test]
fn a_substitute_behaviour_lands_near_its_footprint() {
    let Some(s) = shared() else { return };
    let (held_out, f) = held_out(s, "cmu-deepmimic/49_02.bvh");
    // (footprint, blended as, blend's miss) of every hop.
    let hops = |options: ComposeOptions| -> Vec<(usize, String, f64)> {
        let c = compose_with(&f, &held_out, options);
        c.report
            .steps
            .iter()
            .filter(|st| st.behaviour == "hop")
            .map(|st| (st.footprint, st.blended_as.clone(), st.blend_ankle_error_m))
            .collect()
    };
    let ours = hops(ComposeOptions::default());
    println!("hops: {ours:?}");
    assert!(ours.len() >= 10, "{} hops", ours.len());
    for (fp, as_, miss) in &ours {
        assert_ne!(as_, "hop", "footprint {fp}: blended from hop examples");
        assert!(
            *miss < 0.4,
            "footprint {fp}: blended as {as_}, {miss:.3} m off"
        );
    }
    let first = hops(ComposeOptions {
        blending: BlendingOptions {
            substitute_miss_m: 1e6,
            ..BlendingOptions::default()
        },
        ..ComposeOptions::default()
    });
    let worst = first.iter().map(|h| h.2).fold(0.0, f64::max);
    assert!(
        worst > 1.0,
        "the first standing substitute lands at most {worst:.3} m off"
    );
    // The free foot, which the two-feet jumps put down, is held where it
    // lands: much less skating than without.
    let skating = |options: ComposeOptions| {
        let c = compose_with(&f, &held_out, options);
        let tracks = footskate_ik::metrics::FootTracks::from_clip(
            &c.clip,
            &s.composer.database().steps.feet,
        )
        .unwrap();
        footskate_ik::metrics::foot_skating(&tracks, &Default::default()).ratio
    };
    let (held, free) = (
        skating(ComposeOptions::default()),
        skating(ComposeOptions {
            plants: PlantOptions {
                hold_free_contacts: false,
                ..PlantOptions::default()
            },
            ..ComposeOptions::default()
        }),
    );
    println!("skating {held:.3}, {free:.3} with the free foot not held");
    assert!(
        held < 0.75 * free,
        "skating {held:.3}, {free:.3} with the free foot not held"
    );
    rejects(
        ComposeOptions {
            blending: BlendingOptions {
                substitute_miss_m: f64::NAN,
                ..BlendingOptions::default()
            },
            ..ComposeOptions::default()
        },
        "substitute_miss_m",
    );
}

/// Long runs from standing (1.6–3.0 m from footprint to footprint, which
/// correction splits where too long) stand on every footprint. A blend's negative weights can extrapolate its
/// examples' timings until the support foot's stance before lift-off
/// vanishes, and a run after a two-feet landing blended from running
/// examples (which start in the flight) lifts the foot that has just
/// landed at once; such a blend is now used only when no other candidate
/// set or behaviour gives one that stands. Before, footprint 4 of the
/// first path, 6 of the second and 9 of the third (one of the two-feet
/// landing of a one-foot jump, followed by a run) had no planted frame
/// (random cmu-deepmimic paths with 0–3 m strides: 125 unstood footprints
/// in 1,000 became 41, then 7).
#[test]
fn a_blend_that_never_stands_on_its_support_footprint_is_a_last_resort() {
    let Some(s) = shared() else { return };
    let fp = |foot: Side, p: [f64; 3], heading_deg: f64| Footprint {
        foot,
        position: p,
        heading_deg,
        behaviour: None,
        time: None,
    };
    use Side::{Left as L, Right as R};
    let paths = [
        vec![
            fp(L, [-0.648, 0.0, 0.338], 69.0),
            fp(R, [-0.720, 0.0, 0.525], 69.0),
            fp(L, [1.359, 0.0, 0.766], 72.0),
            fp(R, [2.679, 0.0, 2.224], 66.0),
            fp(L, [5.034, 0.0, 2.505], 58.0),
            fp(R, [6.253, 0.0, 3.672], 45.0),
        ],
        vec![
            fp(R, [-3.786, 0.0, -3.167], 152.0),
            fp(L, [-2.844, 0.0, -3.968], 127.0),
            fp(R, [0.079, 0.0, -4.632], 110.0),
            fp(L, [1.117, 0.0, -5.796], 145.0),
            fp(R, [3.641, 0.0, -6.944], 99.0),
        ],
        vec![
            fp(L, [0.251, 0.0, -4.606], 84.0),
            fp(R, [2.188, 0.0, -4.973], 115.0),
            fp(L, [4.602, 0.0, -5.186], 88.0),
            fp(R, [6.455, 0.0, -5.071], 113.0),
            fp(L, [8.678, 0.0, -4.624], 96.0),
            fp(R, [11.068, 0.0, -4.913], 117.0),
            fp(L, [13.078, 0.0, -6.173], 122.0),
        ],
    ];
    for (k, f) in paths.iter().enumerate() {
        let c = compose(f, &s.composer);
        for x in &c.report.footprints {
            assert!(
                x.planted_frames.is_some() || c.report.may_be_unplanted(x.index),
                "path {k}: footprint {} is never stood on\n{}",
                x.index,
                c.report.table()
            );
        }
        let max = c
            .report
            .footprints
            .iter()
            .filter_map(|x| x.max_placement_error_m)
            .fold(0.0, f64::max);
        assert!(max < 1e-3, "path {k}: a footprint is {max} m off");
    }
}

/// A path that begins mid-run (the footprints of real running clips, held
/// out of the database) begins with a lead-in step from a footprint the
/// composer inserts a stride behind the second one: the output begins
/// halfway through the first footprint's plant, that foot on it, and every
/// footprint of the input is stood on. The first frames' largest joint
/// acceleration stays within 1.5× the data's 99th percentile of each
/// frame's largest (measured with the lead-in: 29 and 26 mm/frame², p99
/// 102; the blend's own one or two frames of stance before a run's
/// lift-off, played without a lead-in, gave 378 and 298 at frame 1).
#[test]
fn a_path_that_begins_mid_run_begins_with_its_first_footprint_stood_on() {
    let Some(s) = shared() else { return };
    let steps = &s.composer.database().steps;
    let p99 = composer::eval::real_frame_accel_p99(
        &s.mocap,
        &composer::eval::clips_of(steps),
        steps.build.fps,
    )
    .unwrap();
    for clip in ["cmu-deepmimic/127_16.bvh", "cmu-deepmimic/127_10.bvh"] {
        let h =
            composer::eval::held_out(&s.mocap, steps, clip, &ComposeOptions::default()).unwrap();
        let r = &h.report;
        assert_eq!(r.start, "in motion", "{clip}");
        assert!(r.steps[1].behaviour.starts_with("run"), "{clip}");
        // The lead-in: an inserted footprint of the second footprint's foot,
        // never stood on, and a step from it to that footprint.
        let lead = &r.footprints[0];
        assert_eq!(lead.original_index, None, "{clip}");
        assert_eq!(lead.planted_frames, None, "{clip}");
        assert_eq!(lead.foot, r.footprints[2].foot, "{clip}");
        assert_eq!((r.steps[0].start, r.steps[0].footprint), (0, 2), "{clip}");
        assert!(
            r.notes.iter().any(|n| n.contains("lead-in")),
            "{clip}: {:?}",
            r.notes
        );
        // The input's first footprint is stood on from the first frame.
        let first = &r.footprints[1];
        assert_eq!(first.original_index, Some(0), "{clip}");
        assert_eq!(first.planted_frames.map(|[a, _]| a), Some(0), "{clip}");
        assert!(first.placement_error_m.is_some_and(|e| e < 1e-3), "{clip}");
        assert_eq!(h.never_stood_on, 0, "{clip}");
        // Frames 1–3 (the first frame has no predecessor).
        let p = ClipPositions::compute(&h.composed);
        let most = composer::eval::largest_acceleration_near(&p, 1).0;
        eprintln!(
            "{clip}: first frames' largest acceleration {:.1} mm/frame² (p99 {:.1})",
            most * 1e3,
            p99 * 1e3
        );
        assert!(
            most <= 1.5 * p99,
            "{clip}: {most} m/frame² in the first frames, p99 {p99}"
        );
    }
}

/// A path that ends mid-stride (the footprints of real clips, held out of
/// the database) ends with a lead-out step to a footprint the composer
/// inserts a stride past the second-to-last one: the output ends halfway
/// through the last footprint's plant, that foot on it for frames, not on
/// its touch-down frame alone as without the lead-out.
#[test]
fn a_path_that_ends_mid_stride_ends_halfway_through_its_last_plant() {
    let Some(s) = shared() else { return };
    let steps = &s.composer.database().steps;
    for clip in ["cmu-deepmimic/127_10.bvh", "cmu-deepmimic/02_02.bvh"] {
        let h =
            composer::eval::held_out(&s.mocap, steps, clip, &ComposeOptions::default()).unwrap();
        let r = &h.report;
        assert_eq!(r.end, "in motion", "{clip}");
        let n = r.footprints.len();
        // The lead-out: an inserted footprint of the second-to-last
        // footprint's foot, never stood on, and a step to it.
        let lead = &r.footprints[n - 1];
        assert_eq!(lead.original_index, None, "{clip}");
        assert_eq!(lead.planted_frames, None, "{clip}");
        assert_eq!(lead.foot, r.footprints[n - 3].foot, "{clip}");
        assert_eq!(r.steps.last().map(|s| s.footprint), Some(n - 1), "{clip}");
        assert!(
            r.notes.iter().any(|n| n.contains("lead-out")),
            "{clip}: {:?}",
            r.notes
        );
        // The input's last footprint is stood on to the last frame, from
        // a touch-down frames earlier (half a run's short plant: two).
        let last = &r.footprints[n - 2];
        assert!(last.original_index.is_some(), "{clip}");
        let [a, b] = last.planted_frames.expect("planted");
        assert_eq!(b + 1, r.frames, "{clip}");
        assert!(b > a, "{clip}: planted {a}–{b}");
        assert!(last.placement_error_m.is_some_and(|e| e < 1e-3), "{clip}");
        assert_eq!(h.never_stood_on, 0, "{clip}");
        // Without it, the output ends on that footprint's touch-down.
        let mut options = ComposeOptions::default();
        options.stitch.lead_out = false;
        let without = composer::eval::held_out(&s.mocap, steps, clip, &options).unwrap();
        let w = &without.report;
        let last = w.footprints.last().expect("footprints");
        assert!(last.original_index.is_some(), "{clip}");
        assert_eq!(
            last.planted_frames,
            Some([w.frames - 1, w.frames - 1]),
            "{clip}"
        );
    }
}

/// Every blended step names the captured steps it blended: database ids
/// whose records match the clip, frames and mirroring reported, of the
/// family of the behaviour the step was blended as, heaviest first, with weights summing
/// to 1 (mixed.json: walks, a curve, a run, jumps, stairs).
#[test]
fn the_report_names_the_captured_steps_each_step_blends() {
    let Some(s) = shared() else { return };
    let c = compose(&example("mixed.json").footprints, &s.composer);
    let db = &s.composer.database().steps;
    let mut negative = 0;
    for st in &c.report.steps {
        let what = format!("step to footprint {}", st.footprint);
        assert_eq!(st.sources.len(), st.examples, "{what}");
        assert!(!st.sources.is_empty(), "{what}: no source");
        let total: f64 = st.sources.iter().map(|x| x.weight).sum();
        assert!((total - 1.0).abs() < 1e-9, "{what}: weights sum to {total}");
        for w in st.sources.windows(2) {
            assert!(w[0].weight >= w[1].weight, "{what}: not heaviest first");
        }
        for x in &st.sources {
            let rec = &db.steps[x.step];
            assert_eq!(rec.id, x.step, "{what}");
            assert_eq!(rec.clip, x.clip, "{what}");
            assert_eq!([rec.frames.start, rec.frames.end], x.frames, "{what}");
            assert_eq!(rec.mirrored, x.mirrored, "{what}");
            // The default pools take the behaviour's family
            // (`blend::LabelMatch::Family`): a walk blends walk-turns too.
            assert!(
                blend::target::family(rec.label)
                    .iter()
                    .any(|l| l.name() == st.blended_as),
                "{what}: a {} step blended as {}",
                rec.label.name(),
                st.blended_as
            );
            assert!(s.mocap.join(&x.clip).is_file(), "{what}: {}", x.clip);
            negative += usize::from(x.weight < 0.0);
        }
    }
    eprintln!(
        "{} steps, {} sources, {negative} with a negative weight",
        c.report.steps.len(),
        c.report
            .steps
            .iter()
            .map(|s| s.sources.len())
            .sum::<usize>()
    );
}
