//! The properties every [`BlendSolver`] must have, as plain functions that
//! return `Err(message)` on a violation. `tests/solver_properties.rs` runs
//! them (through one macro) against every solver of this crate with
//! proptest-generated problems; a new solver gets the same checks by adding
//! one line there (or by calling these from its own tests).
//!
//! - [`weights_sum_to_one`]: the selection's weights are finite, sum to 1,
//!   and name distinct members of the pool.
//! - [`reproduces_example`]: a target equal to an example's own landing
//!   (and start) is met by that example alone, and the blended clip is the
//!   example's motion.
//! - [`invariant_under_rigid_motion`]: translating the target's footprints
//!   and turning them about the vertical changes neither the weights nor the
//!   landing in the support frame, and moves the world clip rigidly.
//! - [`reproduces_inside_hull`]: a target that is a convex combination of
//!   examples' landings (ankle *and* toe) is met within the solver's
//!   [`crate::Tolerance`] (forward kinematics of the blended step).
//! - [`finite_for_any_input`]: any finite target gives a result with only
//!   finite numbers, or an error; never a panic or a NaN.

use crate::candidates::{CandidateSet, LabelMatch};
use crate::solver::{BlendJob, BlendResult, BlendSolver};
use crate::synth::measure_landing;
use crate::target::{Footprint, TargetStep};
use glam::{DQuat, DVec2, DVec3};
use mocap_io::fk::Pose;
use mocap_io::geometry::{wrap_deg, yaw_deg};

fn run(solver: &dyn BlendSolver, set: &CandidateSet, t: TargetStep) -> Result<BlendResult, String> {
    BlendJob::new(t, set).run(solver).map_err(|e| e.to_string())
}

/// A target whose end footprint is candidate `i`'s own landing (ground
/// point under its landing ankle, its landing heading) and whose start is
/// its start, with the support footprint at `support`.
pub fn example_target(set: &CandidateSet, i: usize, support: Footprint) -> Option<TargetStep> {
    let c = set.candidates().get(i)?;
    let f = support.frame();
    let end = DVec3::new(c.params.ankle.x, c.ground, c.params.ankle.z);
    Some(TargetStep {
        action: c.step.action,
        support,
        start: Footprint::new(
            f.to_world(c.start),
            wrap_deg(c.start_heading_deg + support.heading_deg),
        ),
        end: Footprint::new(
            f.to_world(end),
            wrap_deg(c.params.heading_deg + support.heading_deg),
        ),
        behaviour: c.step.label,
    })
}

/// Radius (metres) around a seed example within which [`inside_target`]
/// takes the other examples it combines.
pub const INSIDE_RADIUS_M: f64 = 0.15;

/// A target inside the examples: the convex combination, with `weights`
/// (made positive and normalised), of the landings (ankle, toe, ground) and
/// starts of candidate `i` and its nearest neighbours of the same label and
/// action foot whose landing ankle is within [`INSIDE_RADIUS_M`] of its own
/// (as many as there are weights, fewer if there are not enough).
pub fn inside_target(
    set: &CandidateSet,
    i: usize,
    weights: &[f64],
    support: Footprint,
) -> Option<TargetStep> {
    let c = set.candidates().get(i)?;
    let pool = set
        .pool(c.step.label, c.step.action, LabelMatch::Exact)
        .ok()?;
    let near: Vec<(usize, f64)> = pool
        .nearest_ankle(c.params.ankle_xz(), weights.len())
        .into_iter()
        .filter(|&(_, d)| d <= INSIDE_RADIUS_M)
        .collect();
    let w: Vec<f64> = weights
        .iter()
        .take(near.len())
        .map(|x| x.abs() + 1e-3)
        .collect();
    let total: f64 = w.iter().sum();
    let (mut a, mut t, mut g, mut s) = (DVec2::ZERO, DVec2::ZERO, 0.0, DVec3::ZERO);
    for (&(k, _), wk) in near.iter().zip(&w) {
        let e = pool.candidate(k);
        let wk = wk / total;
        a += e.params.ankle_xz() * wk;
        t += e.params.toe_xz() * wk;
        g += e.ground * wk;
        s += e.start * wk;
    }
    let f = support.frame();
    let d = t - a;
    Some(TargetStep {
        action: c.step.action,
        support,
        start: Footprint::new(
            f.to_world(s),
            wrap_deg(c.start_heading_deg + support.heading_deg),
        ),
        end: Footprint::new(
            f.to_world(DVec3::new(a.x, g, a.y)),
            wrap_deg(yaw_deg(DVec3::new(d.x, 0.0, d.y)) + support.heading_deg),
        ),
        behaviour: c.step.label,
    })
}

/// Weights finite, summing to 1, distinct pool members.
pub fn weights_sum_to_one(
    solver: &dyn BlendSolver,
    set: &CandidateSet,
    target: TargetStep,
) -> Result<(), String> {
    let r = run(solver, set, target)?;
    let sum: f64 = r.selection.examples.iter().map(|e| e.weight).sum();
    if (sum - 1.0).abs() > 1e-9 {
        return Err(format!("weights sum to {sum}"));
    }
    let pool = set
        .pool(
            target.behaviour,
            target.action,
            BlendJob::new(target, set).options.labels,
        )
        .map_err(|e| e.to_string())?;
    let mut seen = std::collections::BTreeSet::new();
    for e in &r.selection.examples {
        if !e.weight.is_finite() || !pool.contains(e.candidate) || !seen.insert(e.candidate) {
            return Err(format!("bad example {e:?}"));
        }
        if set.candidates()[e.candidate].step.id != e.step {
            return Err(format!("example {e:?} names the wrong step"));
        }
    }
    Ok(())
}

/// A target equal to example `i`'s landing is met by example `i` alone,
/// and the blended clip is its motion (forward kinematics within 1e-9 m).
pub fn reproduces_example(
    solver: &dyn BlendSolver,
    set: &CandidateSet,
    i: usize,
    support: Footprint,
) -> Result<(), String> {
    let target = example_target(set, i, support).ok_or("no such candidate")?;
    let r = run(solver, set, target)?;
    let w = r
        .selection
        .examples
        .iter()
        .find(|e| e.candidate == i)
        .map_or(0.0, |e| e.weight);
    if (w - 1.0).abs() > 1e-9 {
        return Err(format!(
            "weight of the example is {w}: {:?}",
            r.selection.examples
        ));
    }
    if r.residual.ankle_m > 1e-9 || r.residual.heading_deg.abs() > 1e-7 {
        return Err(format!("residual {:?}", r.residual));
    }
    // The clip is the example's motion, frame for frame.
    let c = &set.candidates()[i];
    let rig = set.rig();
    let clip = &r.step.clip;
    if clip.frame_count() != c.keys.frames {
        return Err(format!(
            "{} frames, the example has {}",
            clip.frame_count(),
            c.keys.frames
        ));
    }
    let n = rig.skeleton.joint_count();
    let (mut t, mut q) = (vec![DVec3::ZERO; n], vec![DQuat::IDENTITY; n]);
    let (mut a, mut b) = (
        Pose::for_skeleton(&rig.skeleton),
        Pose::for_skeleton(&rig.skeleton),
    );
    for f in 0..clip.frame_count() {
        rig.step_pose(&c.step.motion, f, &mut t, &mut q);
        mocap_io::fk::compute_local(&rig.skeleton, &t, &q, &mut a);
        b.compute(clip, f);
        // Joints above the motion carrier are static in canonical form.
        for j in 0..n {
            if rig.skeleton.is_ancestor(rig.carrier(), j) || j == rig.carrier() {
                let d = (a.positions[j] - b.positions[j]).length();
                if d > 1e-9 {
                    return Err(format!("frame {f} joint {j} differs by {d} m"));
                }
            }
        }
    }
    if r.step.contacts != c.step.contacts {
        return Err(format!(
            "contacts {:?}, the example's {:?}",
            r.step.contacts, c.step.contacts
        ));
    }
    Ok(())
}

/// Moving the target rigidly (translation, then a turn of `yaw_deg` about
/// the vertical through the origin) changes nothing in the support frame
/// and moves the world clip with it.
pub fn invariant_under_rigid_motion(
    solver: &dyn BlendSolver,
    set: &CandidateSet,
    target: TargetStep,
    translation: DVec3,
    yaw_deg_turn: f64,
) -> Result<(), String> {
    let yaw = DQuat::from_rotation_y(yaw_deg_turn.to_radians());
    let mv = |f: Footprint| {
        Footprint::new(
            yaw * (f.position + translation),
            wrap_deg(f.heading_deg + yaw_deg_turn),
        )
    };
    let moved = TargetStep {
        support: mv(target.support),
        start: mv(target.start),
        end: mv(target.end),
        ..target
    };
    let a = run(solver, set, target)?;
    let b = run(solver, set, moved)?;
    let wa: Vec<(usize, f64)> = a
        .selection
        .examples
        .iter()
        .map(|e| (e.candidate, e.weight))
        .collect();
    let wb: Vec<(usize, f64)> = b
        .selection
        .examples
        .iter()
        .map(|e| (e.candidate, e.weight))
        .collect();
    // Weights: 1e-5 (the projection's regularised least squares leaves
    // ~1e-6 of rounding in combinations that do not move the landing);
    // positions: 1 µm per metre moved.
    let tol = 1e-5;
    let ptol = 1e-6 * (1.0 + translation.length());
    if wa.len() != wb.len()
        || wa
            .iter()
            .zip(&wb)
            .any(|(x, y)| x.0 != y.0 || (x.1 - y.1).abs() > tol)
    {
        return Err(format!("weights differ: {wa:?} vs {wb:?}"));
    }
    if (a.landing.ankle - b.landing.ankle).length() > tol
        || (a.landing.toe - b.landing.toe).length() > tol
    {
        return Err(format!(
            "landing differs: {:?} vs {:?}",
            a.landing, b.landing
        ));
    }
    let ca = a.step.to_world(&target.support);
    let cb = b.step.to_world(&moved.support);
    let (mut pa, mut pb) = (Pose::default(), Pose::default());
    for f in 0..ca.frame_count().min(cb.frame_count()) {
        pa.compute(&ca, f);
        pb.compute(&cb, f);
        let rig = set.rig();
        for (j, (x, y)) in pa.positions.iter().zip(&pb.positions).enumerate() {
            // Joints above the motion carrier stay at the world origin.
            if j != rig.carrier() && !rig.skeleton.is_ancestor(rig.carrier(), j) {
                continue;
            }
            let expect = yaw * (*x + translation);
            let d = (expect - *y).length();
            if d > ptol {
                return Err(format!("world clip frame {f} differs by {d} m"));
            }
        }
    }
    Ok(())
}

/// A target inside the examples ([`inside_target`]) is met within the
/// solver's declared tolerance (landing by forward kinematics).
pub fn reproduces_inside_hull(
    solver: &dyn BlendSolver,
    set: &CandidateSet,
    target: TargetStep,
) -> Result<(), String> {
    let r = run(solver, set, target)?;
    let tol = solver.tolerance();
    let l = measure_landing(set.rig(), &r.step);
    let local = target.local();
    let ankle = DVec2::new(l.ankle.x - local.end.x, l.ankle.z - local.end.z).length();
    let heading = wrap_deg(l.heading_deg - local.end_heading_deg).abs();
    if ankle > tol.position_m || heading > tol.heading_deg {
        return Err(format!(
            "{}: landed {ankle:.4} m and {heading:.2}° from the target (tolerance {:?})",
            solver.name(),
            tol
        ));
    }
    Ok(())
}

/// Any finite target: a result whose numbers are all finite, or an error.
pub fn finite_for_any_input(
    solver: &dyn BlendSolver,
    set: &CandidateSet,
    target: TargetStep,
) -> Result<(), String> {
    let Ok(r) = BlendJob::new(target, set).run(solver) else {
        return Ok(());
    };
    let finite_landing =
        |l: &crate::Landing| l.ankle.is_finite() && l.toe.is_finite() && l.heading_deg.is_finite();
    if !(r.residual.is_finite()
        && r.predicted_residual.is_finite()
        && finite_landing(&r.landing)
        && finite_landing(&r.predicted)
        && r.target_toe.is_finite()
        && r.selection.examples.iter().all(|e| e.weight.is_finite()))
    {
        return Err(format!(
            "non-finite result: {:?} {:?}",
            r.residual, r.selection
        ));
    }
    let clip = &r.step.clip;
    for f in 0..clip.frame_count() {
        if clip.frame_translations(f).iter().any(|v| !v.is_finite())
            || clip.frame_rotations(f).iter().any(|q| !q.is_finite())
        {
            return Err(format!("non-finite pose at frame {f}"));
        }
    }
    Ok(())
}
