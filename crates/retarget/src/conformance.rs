//! Checks every [`crate::Retargeter`] is held to (its tests call them on
//! the shared skeletons and on synthetic ones):
//!
//! - [`keeps_bone_lengths`]: every joint of the result is its rest offset
//!   away from its parent in every frame;
//! - [`follows_bones`]: each limb bone of the result (a role to the role
//!   it aims at, [`crate::Role::aim`]) points where the source's does;
//! - [`scales_the_hips`]: the result's hips (the midpoint of the upper-leg
//!   joints) are where the source's are, times the ratio of leg lengths.

use crate::roles::{Point, Role, Roles};
use glam::DVec3;
use mocap_io::Clip;
use mocap_io::fk::ClipPositions;

fn at(p: &ClipPositions, f: usize, point: Point) -> DVec3 {
    match point {
        Point::Joint(j) => p.joint(f, j),
        Point::EndSite(e) => p.end_site(f, e),
    }
}

/// Fails naming the first joint and frame whose distance from its parent
/// differs from its rest offset's length by more than `tol` (clip units).
pub fn keeps_bone_lengths(out: &Clip, tol: f64) -> Result<(), String> {
    let p = ClipPositions::compute(out);
    let s = out.skeleton();
    for f in 0..out.frame_count() {
        for (j, joint) in s.joints().iter().enumerate() {
            let Some(parent) = joint.parent else { continue };
            let d = (p.joint(f, j) - p.joint(f, parent)).length();
            let e = (d - joint.offset.length()).abs();
            if e > tol {
                return Err(format!(
                    "bone {} changed length by {e} at frame {f}",
                    joint.name
                ));
            }
        }
    }
    Ok(())
}

/// The largest angle (degrees) between a limb bone of `out` and the
/// source's same bone, over every frame and every bone both skeletons have
/// (roles and the roles they aim at); fails when it is above `tol_deg`.
pub fn follows_bones(
    source: &Clip,
    source_roles: &Roles,
    out: &Clip,
    target_roles: &Roles,
    tol_deg: f64,
) -> Result<f64, String> {
    let (ps, pt) = (ClipPositions::compute(source), ClipPositions::compute(out));
    let mut worst: (f64, String, usize) = (0.0, String::new(), 0);
    for role in Role::ALL {
        let Some(aim) = role.aim() else { continue };
        let (Some(s0), Some(s1), Some(t0), Some(t1)) = (
            source_roles.get(role),
            source_roles.get(aim),
            target_roles.get(role),
            target_roles.get(aim),
        ) else {
            continue;
        };
        for f in 0..source.frame_count().min(out.frame_count()) {
            let a = at(&ps, f, s1) - at(&ps, f, s0);
            let b = at(&pt, f, t1) - at(&pt, f, t0);
            let angle = a.angle_between(b).to_degrees();
            if angle.is_finite() && angle > worst.0 {
                worst = (angle, role.name(), f);
            }
        }
    }
    if worst.0 > tol_deg {
        return Err(format!(
            "the {} bone is {:.2}° off the source's at frame {}",
            worst.1, worst.0, worst.2
        ));
    }
    Ok(worst.0)
}

/// Fails when `out`'s hips (the midpoint of its upper-leg joints) are
/// farther than `tol` from `scale` times the source's in some frame.
pub fn scales_the_hips(
    source: &Clip,
    source_roles: &Roles,
    out: &Clip,
    target_roles: &Roles,
    scale: f64,
    tol: f64,
) -> Result<(), String> {
    let (ps, pt) = (ClipPositions::compute(source), ClipPositions::compute(out));
    for f in 0..source.frame_count().min(out.frame_count()) {
        let a = crate::bones::hips(&|r| source_roles.get(r).map(|p| at(&ps, f, p)));
        let b = crate::bones::hips(&|r| target_roles.get(r).map(|p| at(&pt, f, p)));
        let (Some(a), Some(b)) = (a, b) else {
            return Err("no upper legs".into());
        };
        let e = (b - a * scale).length();
        if e > tol {
            return Err(format!("the hips are {e} off at frame {f}"));
        }
    }
    Ok(())
}
