#![allow(clippy::unwrap_used, clippy::expect_used)] // test code: a failed unwrap is a failed test

//! Composition of random footprint paths on both shared databases.
//!
//! - **Plausible paths** — walking and running stretches of 3–8 steps
//!   (strides 0.55–0.8 m and 1.1–1.8 m, turning up to 20° and 12° a step),
//!   optionally climbing or descending three 0.17 m stairs, from standing
//!   to standing — compose with every footprint stood on and its ankle
//!   within 1 mm of it, and no note that a foot could not be placed.
//! - **Arbitrary paths** — strides of 0–3 m, turns of up to 30°, 0.17 m
//!   height changes anywhere, hops and two-feet landings at random — never
//!   panic; a composition either fails with an error that names a
//!   footprint or succeeds, and then every footprint its foot never stands
//!   on or stays more than `placement_tolerance_m` from is named in a
//!   note; in strict mode no composition leaves a footprint unplaced.
//!
//! Without the shared captures every property prints a notice and passes.

mod common;

use blend::{BlendError, BlendSolver, LocalTarget, Pool, Selection, Tolerance};
use common::stages::{EditingCleaner, NO_PROMISE, selection_of};
use composer::compose::{ComposeError, ComposeJob, ComposeOptions, Composer, Composition, Stages};
use composer::database::Database;
use footskate_ik::FootskateCleaner;
use glam::DVec3;
use mocap_io::Side;
use patterns::classify::ClassifyError;
use patterns::correct::CorrectionMode;
use patterns::{BehaviourClassifier, Classification, Patterns};
use proptest::prelude::*;
use std::sync::LazyLock;
use std::sync::atomic::{AtomicU64, Ordering};
use step_db::build::{BuildOptions, build_database};
use step_db::footprint::Footprint;
use step_db::steps::{Feet, StepLabel};
use transitions::model::PlanKind;
use transitions::{Behaviour, TransitionError, TransitionModel, TransitionPlan};

/// The composers of both sets, or `None` without the shared captures.
static COMPOSERS: LazyLock<Option<Vec<Composer>>> = LazyLock::new(|| {
    let dir = match mocap_io::data::mocap_dir(None) {
        Ok(d) => d,
        Err(e) => {
            eprintln!("skipped: {e}");
            return None;
        }
    };
    let composer = |set: &str| {
        let opts = BuildOptions::new(&dir, set).unwrap();
        let (steps, _) = build_database(&opts).unwrap();
        Composer::new(Database::from_steps(steps).unwrap()).unwrap()
    };
    Some(vec![composer("cmu-deepmimic"), composer("bandai-namco")])
});

/// A small deterministic generator, so that one proptest case (a seed) is
/// one path.
struct Rng(u64);

impl Rng {
    fn new(seed: u64) -> Rng {
        Rng(seed | 1)
    }
    fn unit(&mut self) -> f64 {
        // xorshift64*
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.unit()
    }
    fn chance(&mut self, p: f64) -> bool {
        self.unit() < p
    }
}

fn forward(h: f64) -> DVec3 {
    mocap_io::geometry::heading_dir(h)
}

/// The unit vector to the right of heading `h` (Y up).
fn right(h: f64) -> DVec3 {
    forward(h).cross(DVec3::Y)
}

fn footprint(foot: Side, p: DVec3, heading_deg: f64) -> Footprint {
    Footprint {
        foot,
        position: p.to_array(),
        heading_deg,
        behaviour: None,
        time: None,
    }
}

/// Offset of a foot from the path's centre line (left is −).
fn side_sign(foot: Side) -> f64 {
    match foot {
        Side::Left => -1.0,
        Side::Right => 1.0,
    }
}

/// The standing pair at the start, heading `h` at `c`.
fn standing(c: DVec3, h: f64) -> Vec<Footprint> {
    [Side::Left, Side::Right]
        .map(|s| footprint(s, c + right(h) * (0.1 * side_sign(s)), h))
        .to_vec()
}

/// A random heading and place, the standing pair there, and the foot that
/// steps first.
fn start(r: &mut Rng) -> (f64, DVec3, Vec<Footprint>, Side) {
    let h = r.range(-180.0, 180.0);
    let c = DVec3::new(r.range(-5.0, 5.0), 0.0, r.range(-5.0, 5.0));
    let foot = if r.chance(0.5) {
        Side::Left
    } else {
        Side::Right
    };
    (h, c, standing(c, h), foot)
}

fn plausible(seed: u64, steps: usize, stairs: bool) -> Vec<Footprint> {
    let mut r = Rng::new(seed);
    let (mut h, mut c, mut out, mut foot) = start(&mut r);
    let (mut left, mut first) = (steps, true);
    while left > 0 {
        let run = !first && r.chance(0.4);
        first = false;
        let n = (r.range(3.0, 9.0) as usize).min(left);
        left -= n;
        let stride = if run {
            r.range(1.1, 1.8)
        } else {
            r.range(0.55, 0.8)
        };
        let turn = if run {
            r.range(-12.0, 12.0)
        } else {
            r.range(-20.0, 20.0)
        };
        let stair = stairs && !run && r.chance(0.3);
        let rise = if r.chance(0.5) { 0.17 } else { -0.17 };
        for k in 0..n {
            // The first step of a stretch eases in from the last.
            let d = stride * if k == 0 { 0.7 } else { r.range(0.92, 1.08) };
            h += turn * r.range(0.5, 1.5);
            c += forward(h) * (d / 2.0);
            if stair && k < 3 {
                c.y += rise;
            }
            let p = c + right(h) * (r.range(0.06, 0.14) * side_sign(foot));
            out.push(footprint(foot, p, h + r.range(-8.0, 8.0)));
            foot = foot.other();
        }
    }
    // Standing at the end: the last stepping foot and the other side by side.
    let last = out.len() - 1;
    let stop = foot.other();
    out[last] = footprint(stop, c + right(h) * (0.1 * side_sign(stop)), h);
    out.push(footprint(foot, c + right(h) * (0.1 * side_sign(foot)), h));
    out
}

fn arbitrary(seed: u64, steps: usize) -> Vec<Footprint> {
    let mut r = Rng::new(seed);
    let (mut h, mut c, mut out, mut foot) = start(&mut r);
    let usual = r.range(0.3, 2.2);
    for _ in 0..steps {
        let d = match r.unit() {
            u if u < 0.1 => r.range(0.0, 0.3),
            u if u < 0.2 => r.range(1.5, 3.0),
            _ => usual * r.range(0.8, 1.2),
        };
        h += r.range(-30.0, 30.0);
        if r.chance(0.1) {
            c.y += if r.chance(0.5) { 0.17 } else { -0.17 };
        }
        c += forward(h) * d;
        let lateral = r.range(0.03, 0.25);
        out.push(footprint(
            foot,
            c + right(h) * (lateral * side_sign(foot)),
            h + r.range(-20.0, 20.0),
        ));
        if r.chance(0.08) {
            // A two-feet landing: the other foot beside it.
            let other = foot.other();
            out.push(footprint(
                other,
                c + right(h) * (lateral * side_sign(other)),
                h,
            ));
        } else if r.chance(0.95) {
            foot = foot.other();
        } // else the same foot again: a hop
    }
    out
}

fn run(
    f: &[Footprint],
    composer: &Composer,
    correction: CorrectionMode,
) -> Result<Composition, ComposeError> {
    let mut job = ComposeJob::new(f, composer);
    job.options.correction = correction;
    job.run()
}

fn is_finite(c: &Composition) -> bool {
    (0..c.clip.frame_count()).all(|fr| {
        c.clip.frame_translations(fr).iter().all(|t| t.is_finite())
            && c.clip.frame_rotations(fr).iter().all(|q| q.is_finite())
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    #[test]
    fn plausible_paths_put_every_foot_on_its_footprint(
        seed in any::<u64>(),
        steps in 3usize..30,
        stairs in any::<bool>(),
        set in 0usize..2,
    ) {
        let Some(composers) = COMPOSERS.as_ref() else { return Ok(()) };
        let f = plausible(seed, steps, stairs);
        let c = run(&f, &composers[set], CorrectionMode::Correct)
            .unwrap_or_else(|e| panic!("{e}"));
        prop_assert!(is_finite(&c));
        for fp in &c.report.footprints {
            prop_assert!(fp.planted_frames.is_some(), "footprint {} never stood on\n{}", fp.index, c.report.table());
            let d = fp.max_placement_error_m.unwrap_or(f64::INFINITY);
            prop_assert!(d < 1e-3, "footprint {} is {d} m off\n{}", fp.index, c.report.table());
        }
        prop_assert!(
            c.report.notes.iter().all(|n| !n.contains("cannot be reached")),
            "{:?}",
            c.report.notes
        );
    }

    #[test]
    fn arbitrary_paths_compose_or_say_which_footprint_fails(
        seed in any::<u64>(),
        steps in 1usize..25,
        set in 0usize..2,
    ) {
        let Some(composers) = COMPOSERS.as_ref() else { return Ok(()) };
        let f = arbitrary(seed, steps);
        let tol = ComposeOptions::default().cleanup.placement_tolerance_m;
        match run(&f, &composers[set], CorrectionMode::Correct) {
            Ok(c) => {
                prop_assert!(is_finite(&c));
                for fp in &c.report.footprints {
                    // Every footprint is stood on but the first of each foot
                    // of a path that begins in motion (a correction can move
                    // the standing pair apart).
                    let never = fp.planted_frames.is_none() && !c.report.may_be_unplanted(fp.index);
                    if never || fp.max_placement_error_m.is_some_and(|d| d > tol) {
                        let tag = format!("footprint {} ", fp.index);
                        prop_assert!(
                            c.report.notes.iter().any(|n| n.starts_with(&tag) && n.contains("cannot be reached")),
                            "{tag}is not in the notes {:?}\n{}\nstart {}, footprints {:?}",
                            c.report.notes,
                            c.report.table(),
                            c.report.start,
                            f.iter().map(|x| (x.foot, x.position)).collect::<Vec<_>>()
                        );
                    }
                }
            }
            Err(e) => prop_assert!(e.to_string().contains("footprint"), "{e}"),
        }
        match run(&f, &composers[set], CorrectionMode::Strict) {
            Ok(c) => {
                for fp in &c.report.footprints {
                    let d = fp.max_placement_error_m.unwrap_or(0.0);
                    prop_assert!(d <= tol, "strict mode left footprint {} {d} m off", fp.index);
                    // (But an inserted lead-in start or lead-out end.)
                    prop_assert!(
                        fp.planted_frames.is_some() || c.report.may_be_unplanted(fp.index),
                        "strict mode never stands on footprint {}",
                        fp.index
                    );
                }
            }
            Err(e) => prop_assert!(e.to_string().contains("footprint"), "{e}"),
        }
    }
}

// --- stages swapped in that return anything ------------------------------

/// A classifier that labels every footprint at random (any label, any
/// take-off and landing feet, reachable or not), as a researcher's
/// half-finished one might.
struct RandomClassifier(u64);

impl BehaviourClassifier for RandomClassifier {
    fn classify(
        &self,
        footprints: &[Footprint],
        _patterns: &Patterns,
    ) -> Result<Vec<Classification>, ClassifyError> {
        let mut r = Rng::new(self.0);
        let feet = |r: &mut Rng| match (r.unit() * 4.0) as usize {
            0 => None,
            1 => Some(Feet::Both),
            2 => Some(Feet::One(Side::Left)),
            _ => Some(Feet::One(Side::Right)),
        };
        Ok(footprints
            .iter()
            .map(|_| {
                let label = StepLabel::ALL[((r.unit() * 14.0) as usize).min(13)];
                Classification {
                    label,
                    confidence: r.unit(),
                    reason: "random".into(),
                    takeoff: feet(&mut r),
                    landing: feet(&mut r),
                    unreachable: r.chance(0.1),
                }
            })
            .collect())
    }
}

/// A transition model that plans anything: no steps or many, any onset,
/// speeds that are huge or zero among ordinary ones and, unless `.1`
/// (speeds a model may give), negative or not finite.
struct RandomModel(AtomicU64, bool);

impl TransitionModel for RandomModel {
    fn plan(
        &self,
        from: Behaviour,
        _from_speed: f64,
        to: Behaviour,
        _to_speed: f64,
    ) -> Result<TransitionPlan, TransitionError> {
        let mut r = Rng::new(self.0.fetch_add(0x9e37_79b9_7f4a_7c15, Ordering::Relaxed));
        let n = (r.unit() * 7.0) as usize;
        let speeds = (0..n)
            .map(|_| match (r.unit() * 8.0) as usize {
                0 if !self.1 => f64::NAN,
                1 if !self.1 => -1.0,
                4 if !self.1 => f64::INFINITY,
                2 => 1e9,
                3 => 0.0,
                _ => r.range(0.2, 6.0),
            })
            .collect();
        Ok(TransitionPlan {
            from,
            to,
            speeds,
            onset: (r.unit() * (n + 4) as f64) as usize,
            kind: PlanKind::Baseline,
        })
    }
}

/// A solver that blends one to five examples of the pool, at random, with
/// weights from −3 to 3 (summing to 1).
struct RandomSolver(AtomicU64);

impl BlendSolver for RandomSolver {
    fn name(&self) -> &str {
        "random"
    }
    fn tolerance(&self) -> Tolerance {
        NO_PROMISE
    }
    fn select(&self, _target: &LocalTarget, pool: &Pool<'_>) -> Result<Selection, BlendError> {
        let mut r = Rng::new(self.0.fetch_add(0x9e37_79b9_7f4a_7c15, Ordering::Relaxed));
        let members: Vec<usize> = pool.members().collect();
        let mut picked: Vec<usize> = (0..1 + (r.unit() * 5.0) as usize)
            .map(|_| members[((r.unit() * members.len() as f64) as usize).min(members.len() - 1)])
            .collect();
        picked.sort_unstable();
        picked.dedup();
        let mut w: Vec<f64> = picked.iter().map(|_| r.range(-3.0, 3.0)).collect();
        let sum: f64 = w.iter().sum();
        if sum.abs() < 0.1 {
            w = vec![1.0 / w.len() as f64; w.len()];
        } else {
            w.iter_mut().for_each(|x| *x /= sum);
        }
        let examples: Vec<(usize, f64)> = picked.into_iter().zip(w).collect();
        Ok(selection_of(pool, &examples))
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    /// Whatever a swapped-in classifier, transition model, blend solver or
    /// footskate cleaner returns (within its trait's contract: a solver's
    /// weights sum to 1), the composition succeeds with a finite clip or
    /// fails with a message, never a panic.
    #[test]
    fn any_labels_and_speed_plans_of_swapped_in_stages_compose_or_are_refused(
        seed in any::<u64>(),
        steps in 3usize..20,
        set in 0usize..2,
        which in 0usize..5,
    ) {
        let Some(composers) = COMPOSERS.as_ref() else { return Ok(()) };
        let f = plausible(seed, steps, seed % 3 == 0);
        let classifier = RandomClassifier(seed ^ 0x5eed);
        let model = RandomModel(AtomicU64::new(seed), which == 2);
        let solver = RandomSolver(AtomicU64::new(seed ^ 0xb1e4d));
        let no_cleanup = EditingCleaner(|_| {});
        let mut job = ComposeJob::new(&f, &composers[set]);
        job.stages = Stages {
            classifier: (which == 0 || which == 2).then_some(&classifier as &(dyn BehaviourClassifier + Sync)),
            transitions: (which == 1 || which == 2).then_some(&model as &(dyn TransitionModel + Sync)),
            solver: (which >= 3).then_some(&solver as &(dyn BlendSolver + Sync)),
            cleaner: (which == 4).then_some(&no_cleanup as &(dyn FootskateCleaner + Sync)),
        };
        match job.run() {
            Ok(c) => prop_assert!(is_finite(&c)),
            Err(e) => prop_assert!(!e.to_string().is_empty()),
        }
    }
}

/// The footprints `f` made `k` times as large.
fn times(f: &[Footprint], k: f64) -> Vec<Footprint> {
    f.iter()
        .map(|x| Footprint {
            position: x.position.map(|v| v * k),
            ..x.clone()
        })
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// Issue 30: footprints meant for a character whose legs are `k` times
    /// the database's (0.8–1.25), classified at its proportions
    /// (`composer::classify::classify_scaled`, as `stepwise classify
    /// --character` does), get the labels that footprints `k` times smaller
    /// get at the database's, and their corrected positions are `k` times
    /// those, on plausible and arbitrary paths; a path that fails fails at
    /// the same footprint.
    #[test]
    fn a_character_k_times_as_large_gets_the_same_labels(
        seed in any::<u64>(),
        steps in 3usize..25,
        k in 0.8f64..1.25,
        set in 0usize..2,
        plausible_path in any::<bool>(),
    ) {
        let Some(composers) = COMPOSERS.as_ref() else { return Ok(()) };
        let (patterns, lookahead) = (&composers[set].database().patterns, &composers[set].lookahead());
        let f = if plausible_path { plausible(seed, steps, false) } else { arbitrary(seed, steps) };
        let mode = CorrectionMode::Correct;
        let base = composer::classify::classify(&f, patterns, mode, *lookahead);
        let scaled = composer::classify::classify_scaled(&times(&f, k), patterns, mode, *lookahead, k);
        match (base, scaled) {
            (Ok(a), Ok(b)) => {
                prop_assert_eq!(a.labels.len(), b.labels.len());
                for (i, (x, y)) in a.labels.iter().zip(&b.labels).enumerate() {
                    prop_assert_eq!(
                        (x.label, x.takeoff, x.landing, x.unreachable),
                        (y.label, y.takeoff, y.landing, y.unreachable),
                        "footprint {} at ×{}", i, k
                    );
                }
                for (i, (x, y)) in a.corrected.footprints.iter().zip(&b.corrected.footprints).enumerate() {
                    let gap = (DVec3::from(x.position) * k - DVec3::from(y.position)).length();
                    prop_assert!(gap < 1e-9, "footprint {} at ×{}: {} m off", i, k, gap);
                }
            }
            (Err(a), Err(b)) => prop_assert_eq!(a.footprint, b.footprint),
            (a, b) => prop_assert!(false, "×{}: {:?} against {:?}", k, a.map(|_| ()), b.map(|_| ())),
        }
    }
}
