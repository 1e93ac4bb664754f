//! The job's contract on real data: bad input gets a clear error (never a
//! panic), the blended step follows the conventions the composer relies on
//! (support frame, contacts, landing frames), and the spatial index answers
//! like a linear scan.

#![allow(clippy::unwrap_used, clippy::expect_used)] // test code

use blend::{
    BlendError, BlendJob, BlendSolver, CandidateOptions, CandidateSet, ExampleWeight, Footprint,
    IndexKind, LabelMatch, LocalTarget, MousasSolver, Pool, Rig, Selection, StepSpaceIdw,
    TargetStep, Tolerance, measure_landing, parse_behaviour,
};
use glam::DVec3;
use mocap_io::Side;
use std::sync::{Arc, OnceLock};
use step_db::build::{BuildOptions, build_database};
use step_db::db::StepDatabase;
use step_db::steps::StepLabel;

fn db(set: &str) -> &'static (StepDatabase, CandidateSet) {
    static DEEPMIMIC: OnceLock<(StepDatabase, CandidateSet)> = OnceLock::new();
    static BANDAI: OnceLock<(StepDatabase, CandidateSet)> = OnceLock::new();
    let cell = if set == "cmu-deepmimic" {
        &DEEPMIMIC
    } else {
        &BANDAI
    };
    cell.get_or_init(|| {
        let dir = mocap_io::data::mocap_dir(None).unwrap();
        let (db, _) = build_database(&BuildOptions::new(dir, set).unwrap()).unwrap();
        let set = CandidateSet::from_database(&db).unwrap();
        (db, set)
    })
}

fn a_target(set: &str, label: StepLabel) -> TargetStep {
    let (db, _) = db(set);
    let s = db
        .steps
        .iter()
        .find(|s| s.is_complete() && s.label == label)
        .unwrap();
    TargetStep::from_record(s).unwrap()
}

#[test]
fn non_finite_and_absurd_targets_are_errors() {
    let (_, set) = db("cmu-deepmimic");
    let good = a_target("cmu-deepmimic", StepLabel::Walk);
    let solver = MousasSolver::default();
    let mut t = good;
    t.end.position.x = f64::NAN;
    assert_eq!(
        BlendJob::new(t, set).run(&solver).unwrap_err(),
        BlendError::NonFinite {
            field: "end position"
        }
    );
    let mut t = good;
    t.support.heading_deg = f64::INFINITY;
    assert_eq!(
        BlendJob::new(t, set).run(&solver).unwrap_err(),
        BlendError::NonFinite {
            field: "support heading"
        }
    );
    let mut t = good;
    t.start.position.z = 2.0e4;
    let e = BlendJob::new(t, set).run(&solver).unwrap_err();
    assert!(
        matches!(
            e,
            BlendError::OutOfRange {
                field: "start position",
                ..
            }
        ),
        "{e}"
    );
    assert!(e.to_string().contains("start position"), "{e}");
}

#[test]
fn unknown_behaviours_and_behaviours_without_examples_are_errors() {
    let e = parse_behaviour("moonwalk").unwrap_err();
    assert!(
        e.to_string().contains("moonwalk") && e.to_string().contains("walk-turn"),
        "{e}"
    );
    assert_eq!(parse_behaviour(" Run-Turn ").unwrap(), StepLabel::RunTurn);
    assert_eq!(parse_behaviour("sidestep").unwrap(), StepLabel::SideStep);
    assert_eq!(parse_behaviour("hop-one-foot").unwrap(), StepLabel::Hop);
    // No stair steps in the shared data.
    let (_, set) = db("cmu-deepmimic");
    let mut t = a_target("cmu-deepmimic", StepLabel::Walk);
    t.behaviour = StepLabel::StairUp;
    let e = BlendJob::new(t, set)
        .run(&MousasSolver::default())
        .unwrap_err();
    assert!(
        matches!(
            e,
            BlendError::NoCandidates {
                behaviour: StepLabel::StairUp,
                ..
            }
        ),
        "{e}"
    );
    assert!(
        e.to_string().contains("walk Left"),
        "the message lists what there is: {e}"
    );
    // bandai-namco has no jumps at all.
    let (_, bandai) = db("bandai-namco");
    t.behaviour = StepLabel::JumpTwoFeet;
    let e = BlendJob::new(t, bandai)
        .run(&StepSpaceIdw::default())
        .unwrap_err();
    assert!(matches!(e, BlendError::NoCandidates { .. }), "{e}");
}

#[test]
fn an_empty_candidate_set_is_an_error() {
    let (db, _) = db("cmu-deepmimic");
    let empty =
        CandidateSet::from_steps(Rig::of(db), Vec::new(), CandidateOptions::default()).unwrap();
    assert!(empty.is_empty());
    let t = a_target("cmu-deepmimic", StepLabel::Walk);
    for solver in [
        &MousasSolver::default() as &dyn BlendSolver,
        &StepSpaceIdw::default(),
    ] {
        assert_eq!(
            BlendJob::new(t, &empty).run(solver).unwrap_err(),
            BlendError::EmptyCandidates
        );
    }
    // Open steps only: also empty.
    let open: Vec<_> = db
        .steps
        .iter()
        .filter(|s| !s.is_complete())
        .map(|s| Arc::new(s.clone()))
        .collect();
    assert!(!open.is_empty());
    let n = open.len();
    let set = CandidateSet::from_steps(Rig::of(db), open, CandidateOptions::default()).unwrap();
    assert!(set.is_empty());
    assert_eq!(set.open_steps(), n);
}

#[test]
fn inconsistent_candidates_and_settings_are_errors() {
    let (db, set) = db("cmu-deepmimic");
    let mut broken = db.steps.iter().find(|s| s.is_complete()).unwrap().clone();
    broken.motion.rotations.pop();
    let e = CandidateSet::from_steps(Rig::of(db), [Arc::new(broken)], CandidateOptions::default())
        .unwrap_err();
    assert!(matches!(e, BlendError::BadCandidate { .. }), "{e}");
    let mut nan = db.steps.iter().find(|s| s.is_complete()).unwrap().clone();
    nan.motion.root_translation[0].x = f64::NAN;
    let e = CandidateSet::from_steps(Rig::of(db), [Arc::new(nan)], CandidateOptions::default())
        .unwrap_err();
    assert!(e.to_string().contains("non-finite"), "{e}");
    let t = a_target("cmu-deepmimic", StepLabel::Walk);
    let bad = MousasSolver {
        neighbours: 0,
        ..MousasSolver::default()
    };
    assert!(matches!(
        BlendJob::new(t, set).run(&bad).unwrap_err(),
        BlendError::BadSettings(_)
    ));
    let bad = StepSpaceIdw {
        power: f64::NAN,
        ..StepSpaceIdw::default()
    };
    assert!(matches!(
        BlendJob::new(t, set).run(&bad).unwrap_err(),
        BlendError::BadSettings(_)
    ));
    let mut job = BlendJob::new(t, set);
    job.options.refine_iterations = 100;
    assert!(matches!(
        job.run(&MousasSolver::default()).unwrap_err(),
        BlendError::BadSettings(_)
    ));
}

/// A solver that returns what it is told, to check the job's checks.
struct Fixed(Vec<(usize, f64)>);

impl BlendSolver for Fixed {
    fn name(&self) -> &str {
        "fixed"
    }
    fn tolerance(&self) -> Tolerance {
        Tolerance {
            position_m: 0.0,
            heading_deg: 0.0,
        }
    }
    fn select(&self, _: &LocalTarget, pool: &Pool<'_>) -> Result<Selection, BlendError> {
        Ok(Selection {
            examples: self
                .0
                .iter()
                .map(|&(candidate, weight)| ExampleWeight {
                    candidate,
                    step: pool
                        .set()
                        .candidates()
                        .get(candidate)
                        .map_or(0, |c| c.step.id),
                    weight,
                })
                .collect(),
            enclosed: true,
            target_toe: DVec3::ZERO,
            polygons: Vec::new(),
            mix: None,
        })
    }
}

#[test]
fn a_solver_returning_bad_weights_gets_an_error() {
    let (_, set) = db("cmu-deepmimic");
    let t = a_target("cmu-deepmimic", StepLabel::Walk);
    let pool = set
        .pool(t.behaviour, t.action, LabelMatch::default())
        .unwrap();
    let members: Vec<usize> = pool.members().take(2).collect();
    let outside = (0..set.len()).find(|&i| !pool.contains(i)).unwrap();
    for (weights, what) in [
        (vec![(members[0], 0.5), (members[1], 0.4)], "sum"),
        (vec![(members[0], f64::NAN), (members[1], 1.0)], "weight"),
        (vec![(outside, 1.0)], "not in the pool"),
        (vec![(members[0], 0.5), (members[0], 0.5)], "twice"),
        (vec![], "no example"),
    ] {
        let e = BlendJob::new(t, set).run(&Fixed(weights)).unwrap_err();
        assert!(
            matches!(e, BlendError::BadSelection(_)) && e.to_string().contains(what),
            "{e}"
        );
    }
    // Good weights pass.
    assert!(
        BlendJob::new(t, set)
            .run(&Fixed(vec![(members[0], 0.3), (members[1], 0.7)]))
            .is_ok()
    );
}

#[test]
fn the_blended_step_follows_the_composer_conventions() {
    for (name, label) in [
        ("cmu-deepmimic", StepLabel::Walk),
        ("cmu-deepmimic", StepLabel::Run),
        ("cmu-deepmimic", StepLabel::JumpTwoFeet),
        ("bandai-namco", StepLabel::WalkTurn),
    ] {
        let (db, set) = db(name);
        let mut t = a_target(name, label);
        // Somewhere else in the world, nudged off the example.
        let moved =
            |f: Footprint| Footprint::new(f.position + DVec3::new(12.0, 0.3, -7.0), f.heading_deg);
        t.support = moved(t.support);
        t.start = moved(t.start);
        t.end = moved(t.end);
        t.end.position.x += 0.03;
        let r = BlendJob::new(t, set).run(&MousasSolver::default()).unwrap();
        let s = &r.step;
        let clip = &s.clip;
        assert_eq!(
            clip.skeleton(),
            &db.skeleton,
            "{name}: the database skeleton"
        );
        assert!(clip.frame_count() >= 2);
        assert_eq!(s.action, t.action);
        // The action foot: planted from touch-down to the last frame, in the
        // air between lift-off and touch-down.
        let last = clip.frame_count() - 1;
        assert!(
            s.liftoff < s.touchdown && s.touchdown <= last,
            "{name}: {} {} {last}",
            s.liftoff,
            s.touchdown
        );
        for f in 0..=last {
            let c = s.contacts.in_contact(s.action, f);
            if f >= s.touchdown {
                assert!(c, "{name}: action foot planted at {f}");
            } else if f >= s.liftoff {
                assert!(!c, "{name}: action foot in the air at {f}");
            }
        }
        assert_eq!(s.landing_frames(), s.touchdown..=last);
        if label == StepLabel::Run || label == StepLabel::JumpTwoFeet {
            assert!(!s.flights.is_empty(), "{name} {label}: a flight");
        } else {
            assert!(s.flights.is_empty(), "{name} {label}: no flight");
        }
        // Landing in the support frame, measured again from the clip.
        let l = measure_landing(set.rig(), s);
        assert!((l.ankle - r.landing.ankle).length() < 1e-9);
        assert!(
            r.residual.ankle_m < 0.02,
            "{name} {label}: {:?}",
            r.residual
        );
        // World placement: the landing ankle near the end footprint.
        let world = s.to_world(&t.support);
        let mut pose = mocap_io::Pose::for_skeleton(world.skeleton());
        pose.compute(&world, last);
        let ankle = pose.positions[db.feet.side(t.action).ankle];
        let d = ((ankle - t.end.position) * DVec3::new(1.0, 0.0, 1.0)).length();
        assert!(
            d < 0.02,
            "{name} {label}: world landing {d} m from the footprint"
        );
        // While the support foot is planted (in a run it lands during the
        // step: the step starts at the action foot's lift-off), its ankle
        // is near its footprint.
        let sup_side = t.action.other();
        let sup = db.feet.side(sup_side).ankle;
        // Its first contact (after a two-feet jump it lands again, elsewhere).
        let first = s.contacts.foot(sup_side).first().copied();
        let planted: Vec<usize> = first.map_or(Vec::new(), |i| (i.start..=i.end).collect());
        assert!(
            !planted.is_empty(),
            "{name} {label}: the support foot is planted at some frame"
        );
        for f in planted {
            pose.compute(&world, f);
            let ds =
                ((pose.positions[sup] - t.support.position) * DVec3::new(1.0, 0.0, 1.0)).length();
            assert!(
                ds < 0.1,
                "{name} {label}: support ankle {ds} m from its footprint at frame {f}"
            );
        }
    }
}

#[test]
fn an_unreachable_target_is_flagged_not_an_error() {
    let (_, set) = db("cmu-deepmimic");
    let mut t = a_target("cmu-deepmimic", StepLabel::Walk);
    // Three metres ahead: no walking step goes that far.
    let f = t.support.frame();
    t.end.position = f.to_world(DVec3::new(0.0, 0.0, 3.0));
    for solver in [
        &MousasSolver::default() as &dyn BlendSolver,
        &StepSpaceIdw::default(),
    ] {
        let r = BlendJob::new(t, set).run(solver).unwrap();
        assert!(!r.selection.enclosed, "{}", solver.name());
        assert!(
            r.residual.ankle_m > 1.0 && r.residual.ankle_m.is_finite(),
            "{:?}",
            r.residual
        );
    }
}

#[test]
fn the_index_answers_like_a_linear_scan() {
    let (_, set) = db("bandai-namco");
    let brute = set.with_index(IndexKind::BruteForce);
    for (i, c) in set.candidates().iter().enumerate().step_by(7) {
        let p = set
            .pool(c.step.label, c.step.action, LabelMatch::Family)
            .unwrap();
        let q = brute
            .pool(c.step.label, c.step.action, LabelMatch::Family)
            .unwrap();
        let x = c.params.ankle_xz() + glam::DVec2::new(0.013 * i as f64 % 0.1, 0.02);
        assert_eq!(p.nearest_ankle(x, 12), q.nearest_ankle(x, 12));
        assert_eq!(p.nearest_toe(x, 5), q.nearest_toe(x, 5));
    }
    let t = a_target("bandai-namco", StepLabel::Walk);
    let a = BlendJob::new(t, set).run(&MousasSolver::default()).unwrap();
    let b = BlendJob::new(t, &brute)
        .run(&MousasSolver::default())
        .unwrap();
    assert_eq!(a.selection, b.selection);
    let _ = Side::Left;
}

#[test]
fn padded_databases_are_laid_out_like_built_ones() {
    let (db, _) = db("bandai-namco");
    let real = db.steps.len();
    for n in [200, real, 600, 2 * real + 3] {
        let steps = blend::eval::padded_steps(db, n);
        assert_eq!(steps.len(), n / 2 * 2, "{n}");
        let half = steps.len() / 2;
        for (i, s) in steps.iter().enumerate() {
            assert_eq!(s.id, i);
            assert_eq!(s.mirrored, i >= half, "{n}: originals first");
            assert_eq!(steps[s.twin].twin, i, "{n}: twin link is not mutual");
            assert_ne!(s.twin, i);
            assert_eq!(steps[s.twin].clip, s.clip);
        }
        if n == real {
            // The real database itself (its own layout).
            assert_eq!(steps, db.steps);
        }
        if n > real {
            assert!(steps[real / 2].clip.ends_with("#copy1"));
            let d = steps[real / 2].p_end.position - db.steps[0].p_end.position;
            assert!(d.length() > 0.0 && d.length() <= 0.05 * 2f64.sqrt() + 1e-12);
        }
        let padded = StepDatabase {
            steps,
            ..db.clone()
        };
        padded.finish_load("padded").unwrap();
    }
}
