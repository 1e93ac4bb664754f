//! Acceptance on real held-out steps (leave-one-clip-out over the shared
//! captures, `blend::eval`): the blended step's landing ankle, by forward
//! kinematics of its clip before any IK, against the target footprint, and
//! its heading. `cargo run --release -p blend --example accuracy` prints the
//! full table (both solvers, 200 motions and the whole set, all and covered
//! targets).
//!
//! What is asserted, per solver:
//! - bandai-namco, whole database: mean ankle error < 2 cm and mean heading
//!   error < 5° over every target;
//! - both sets, whole database and 200 motions: the same over the targets
//!   the examples cover (inside the hull of the pool's landings). Over all
//!   cmu-deepmimic targets the means are larger (about 6–8 cm): its
//!   side-step, leap, jump-one-foot and walk-back steps come from one to
//!   four clips, so holding a clip out leaves targets no blend of the
//!   others can reach; the flag and residual report them, IK must close
//!   them.

#![allow(clippy::unwrap_used, clippy::expect_used)] // test code

use blend::eval::{EvalOptions, Report, leave_one_clip_out};
use blend::{BlendSolver, CandidateSet, MousasSolver, StepSpaceIdw};
use step_db::build::{BuildOptions, build_database};

fn evaluate(set: &str, solver: &dyn BlendSolver, motions: Option<usize>) -> Report {
    let dir = mocap_io::data::mocap_dir(None).expect("the shared captures (../shared/mocap)");
    let (db, _) = build_database(&BuildOptions::new(dir, set).unwrap()).unwrap();
    let full = CandidateSet::from_database(&db).unwrap();
    leave_one_clip_out(
        &db,
        &full,
        solver,
        EvalOptions {
            motions,
            ..Default::default()
        },
    )
}

fn check(set: &str, solver: &dyn BlendSolver, motions: Option<usize>, all_targets: bool) {
    let r = evaluate(set, solver, motions);
    let (ankle, heading) = r.covered();
    let (ankle, heading) = (ankle.unwrap(), heading.unwrap());
    let what = format!("{set} {} {motions:?}", solver.name());
    eprintln!(
        "{what}: covered {} of {}: ankle mean {:.2} cm, heading mean {:.2}°",
        ankle.n,
        r.cases.len(),
        ankle.mean * 100.0,
        heading.mean
    );
    assert!(
        ankle.n * 2 > r.cases.len(),
        "{what}: only {} covered",
        ankle.n
    );
    assert!(
        ankle.mean < 0.02,
        "{what}: covered ankle mean {} m",
        ankle.mean
    );
    assert!(
        heading.mean < 5.0,
        "{what}: covered heading mean {}°",
        heading.mean
    );
    if all_targets {
        let (a, h) = (r.ankle().unwrap(), r.heading().unwrap());
        eprintln!(
            "{what}: all {}: ankle mean {:.2} cm, heading mean {:.2}°",
            a.n,
            a.mean * 100.0,
            h.mean
        );
        assert!(r.failures().is_empty(), "{what}: {:?}", r.failures());
        assert!(a.mean < 0.02, "{what}: ankle mean {} m", a.mean);
        assert!(h.mean < 5.0, "{what}: heading mean {}°", h.mean);
    }
}

#[test]
fn bandai_namco_paper_solver() {
    check("bandai-namco", &MousasSolver::default(), None, true);
    check("bandai-namco", &MousasSolver::default(), Some(200), false);
}

#[test]
fn bandai_namco_step_space_solver() {
    check("bandai-namco", &StepSpaceIdw::default(), None, true);
    check("bandai-namco", &StepSpaceIdw::default(), Some(200), false);
}

#[test]
fn cmu_deepmimic_paper_solver() {
    check("cmu-deepmimic", &MousasSolver::default(), None, false);
    check("cmu-deepmimic", &MousasSolver::default(), Some(200), false);
}

#[test]
fn cmu_deepmimic_step_space_solver() {
    check("cmu-deepmimic", &StepSpaceIdw::default(), None, false);
    check("cmu-deepmimic", &StepSpaceIdw::default(), Some(200), false);
}

/// Eq. (1)–(3) as printed (no heading term, no exact fit) is clearly
/// worse in heading than the default: the completion is doing its job.
#[test]
fn the_default_beats_the_paper_as_printed_in_heading() {
    let printed = MousasSolver {
        heading_weight_m_per_deg: 0.0,
        exact_heading: false,
        ..MousasSolver::default()
    };
    let a = evaluate("bandai-namco", &MousasSolver::default(), None)
        .heading()
        .unwrap();
    let b = evaluate("bandai-namco", &printed, None).heading().unwrap();
    assert!(a.mean < 0.75 * b.mean, "default {a:?} vs as printed {b:?}");
}
