//! Analytic two-bone IK (hip–knee–ankle) and the foot's orientation.
//!
//! [`TwoBoneIkJob`] has the shape of ozz-animation's `IKTwoBoneJob`: a plain
//! struct of inputs with [`TwoBoneIkJob::validate`] and [`TwoBoneIkJob::run`];
//! `run` returns the outputs ([`TwoBoneIkOutput`]): local-space corrections
//! for the start (hip) and middle (knee) joints, to be multiplied on the right
//! of their local rotations, plus the resulting world transforms and whether
//! the target was reached. Everything is world space (the model space of the
//! clip), f64.
//!
//! The solve, per pass:
//!
//! 1. **Soften.** The hip → target distance `d0` is kept when it is at most
//!    `da = soften · (L1 + L2)`; beyond, it is replaced by
//!    `da + ds·(1 − e^{−(d0 − da)/ds})` with `ds = L1 + L2 − da`, which is
//!    C¹ at `da` and never reaches full extension, so the knee does not pop
//!    straight. It is also kept at least `|L1 − L2|`.
//! 2. **Knee.** The bend normal is the exact plane normal of hip → knee ×
//!    knee → ankle, signed to agree with the knee's hinge axis
//!    ([`TwoBoneIkJob::mid_axis`], knee-local); when the leg is nearly straight
//!    (sine of the bend below 0.05, about 3°) it is the hinge axis made
//!    perpendicular to the thigh, with a smooth blend up to 0.26 (15°);
//!    for a nearly folded one, within 0.3° and 1.1° of folded (a turn about
//!    an axis off the plane cannot fold a leg completely). The knee
//!    turns about that normal by the angle that puts the ankle at the goal
//!    distance from the hip, solved about that axis itself (the solution
//!    nearest the change from the current signed bend to the bend the law
//!    of cosines gives, in half-angle form, accurate near straight and near
//!    folded; the current bend comes from the same formula, so a distance
//!    that is already right turns nothing), always on the hinge's side (no
//!    knee flips). About the plane's own normal the two are the same angle;
//!    about a blended normal the law-of-cosines turn falls short.
//! 3. **Hip.** The shortest rotation that points hip → ankle at the target
//!    (computed so that it stays exact for tiny angles, unlike glam's
//!    `from_rotation_arc`, which snaps below ~3e-8 rad), then a twist about
//!    hip → target that puts the knee's plane back where the pole says: an
//!    explicit [`TwoBoneIkJob::pole_vector`] (the direction the knee should
//!    point to), or by default the input pose's own bend normal, so an IK
//!    that is asked for the pose it already has changes nothing.
//!
//! Up to three passes, each from the result of the one before, until the
//! ankle is within 1e-12 of the (softened) target; more than one is needed
//! only when no turn about the bend normal reaches the goal distance (an
//! axis nearly along the shank), where each pass takes the closest.
//!
//! Why this bend plane and turn: `docs/decisions/footskate-ik-knee-plane.md`.

use glam::{DQuat, DVec3};
use mocap_io::geometry::{horizontal_yaw_deg, smoothstep, wrap_deg, wrap_rad};
use serde::{Deserialize, Serialize};

/// Position and rotation of a joint in world space.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct JointTransform {
    /// World position.
    pub position: DVec3,
    /// World rotation (unit quaternion).
    pub rotation: DQuat,
}

/// Why an IK job cannot run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum IkError {
    /// The named input has a NaN or infinite component.
    #[error("IK input `{0}` is not finite")]
    NonFinite(&'static str),
    /// A joint rotation whose length is more than 1e-6 from 1.
    #[error("IK input `{what}` is not a unit quaternion (length {length})")]
    NotUnitRotation {
        /// `"start.rotation"` or `"mid.rotation"`.
        what: &'static str,
        /// Its length.
        length: f64,
    },
    /// `mid_axis` (its length given here) is more than 1e-6 from unit length.
    #[error("IK mid_axis must be a unit vector; its length is {0}")]
    AxisNotNormalized(f64),
    /// `soften` (given here) is not in (0, 1].
    #[error("IK soften must be in (0, 1], got {0}")]
    BadSoften(f64),
    /// `weight` (given here) is not in [0, 1].
    #[error("IK weight must be in [0, 1], got {0}")]
    BadWeight(f64),
    /// The upper or lower bone (named here) has zero length.
    #[error("the IK chain's {0} bone has zero length")]
    DegenerateBone(&'static str),
}

/// Sine of the knee bend below which the hinge axis alone defines the bend
/// plane (about 3°; see the module docs).
const HINGE_ONLY_SIN: f64 = 0.05;
/// Sine of the knee bend above which the exact plane normal alone is used
/// (about 15°).
const EXACT_PLANE_SIN: f64 = 0.26;
/// The same two for a knee bent beyond 90° (within about 0.3° and 1.1° of
/// folded).
const FOLDED_HINGE_ONLY_SIN: f64 = 0.005;
const FOLDED_EXACT_PLANE_SIN: f64 = 0.02;
/// Maximum number of solve passes.
const MAX_PASSES: usize = 3;

/// Two-bone IK on a hip–knee–ankle chain (see the module documentation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TwoBoneIkJob {
    /// Where the end joint (ankle) should go, world space.
    pub target: DVec3,
    /// The knee's hinge axis in the knee's local space: the direction of
    /// (hip → knee) × (knee → ankle) when the knee bends the way it should.
    /// A positive rotation about it bends the knee further. Must be a unit
    /// vector. [`crate::LegChain`] estimates it from a clip.
    pub mid_axis: DVec3,
    /// The direction the knee should point to (world space). `None`: keep the
    /// knee in the bend plane of the input pose.
    pub pole_vector: Option<DVec3>,
    /// Fraction of the chain length (L1 + L2) from which the reach is
    /// softened, in (0, 1]; 1 turns softening off (hard clamp at full
    /// extension).
    pub soften: f64,
    /// Weight of the correction in [0, 1] (nlerp from identity, as in ozz).
    /// Below 1 the target is reported as not reached.
    pub weight: f64,
    /// World transform of the start joint (hip).
    pub start: JointTransform,
    /// World transform of the middle joint (knee).
    pub mid: JointTransform,
    /// World position of the end joint (ankle).
    pub end: DVec3,
}

impl Default for TwoBoneIkJob {
    fn default() -> Self {
        let joint = JointTransform {
            position: DVec3::ZERO,
            rotation: DQuat::IDENTITY,
        };
        TwoBoneIkJob {
            target: DVec3::ZERO,
            mid_axis: DVec3::Z,
            pole_vector: None,
            soften: 1.0,
            weight: 1.0,
            start: joint,
            mid: joint,
            end: DVec3::ZERO,
        }
    }
}

/// What [`TwoBoneIkJob::run`] computes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TwoBoneIkOutput {
    /// Local-space correction of the start joint: `q_hip' = q_hip · start_correction`.
    pub start_correction: DQuat,
    /// Local-space correction of the middle joint: `q_knee' = q_knee · mid_correction`.
    pub mid_correction: DQuat,
    /// World rotation of the start joint after the correction.
    pub start_rotation: DQuat,
    /// World rotation of the middle joint after the correction.
    pub mid_rotation: DQuat,
    /// World position of the middle joint after the correction.
    pub mid_position: DVec3,
    /// World position of the end joint after the correction.
    pub end_position: DVec3,
    /// Distance from `end_position` to the target.
    pub residual: f64,
    /// True when the end joint is on the target (within 1e-9 of the chain
    /// length) at full weight.
    pub reached: bool,
    /// True when the target was beyond the softening distance (or closer than
    /// the shortest reach) and the solved distance was changed.
    pub softened: bool,
}

/// Tolerance on unit lengths of inputs.
const UNIT_TOLERANCE: f64 = 1e-6;

fn check_unit_rotation(q: DQuat, what: &'static str) -> Result<(), IkError> {
    if !q.is_finite() {
        return Err(IkError::NonFinite(what));
    }
    let length = q.length();
    if (length - 1.0).abs() > UNIT_TOLERANCE {
        return Err(IkError::NotUnitRotation { what, length });
    }
    Ok(())
}

/// The knee bend (0 = straight) that puts the ankle at distance `d` from the
/// hip: the law of cosines in half-angle form, `tan(β/2) = √((L − d)(L + d))
/// / √((d − δ)(d + δ))` with `L = L1 + L2` and `δ = |L1 − L2|`, which stays
/// accurate near full extension and near full flexion, where `acos` loses
/// half its digits.
fn bend_for_distance(d: f64, l1: f64, l2: f64) -> f64 {
    let (long, short) = (l1 + l2, (l1 - l2).abs());
    let open = ((long - d) * (long + d)).max(0.0).sqrt();
    let closed = ((d - short) * (d + short)).max(0.0).sqrt();
    2.0 * open.atan2(closed)
}

/// The angle to turn the shank `v` about the unit axis `n` (at the knee)
/// that puts the ankle at distance `d` from the hip (`u` = hip → knee):
/// the solution of `|u + R(n, θ) v| = d` nearest `guess` (the change of
/// bend the law of cosines gives, which is exact when `n` is the plane's
/// own normal). When `n` is a blend of that normal and the hinge (a leg
/// nearly straight), turning by `guess` misses `d` by a share of the turn
/// that further passes only shrink geometrically; solving for the angle
/// about `n` itself reaches it in one. Where no angle reaches `d` (an axis
/// nearly along the shank), the closest one.
fn turn_for_distance(u: DVec3, v: DVec3, n: DVec3, d: f64, guess: f64) -> f64 {
    // u · R(n, θ) v = A cos θ + B sin θ + C (Rodrigues).
    let (nu, nv) = (n.dot(u), n.dot(v));
    let (a, b, c) = (u.dot(v) - nu * nv, u.dot(n.cross(v)), nu * nv);
    let r = a.hypot(b);
    let want = 0.5 * (d * d - u.length_squared() - v.length_squared()) - c;
    if r <= 1e-12 * (u.length() * v.length()).max(1e-300) {
        return guess;
    }
    let phi = b.atan2(a);
    let spread = (want / r).clamp(-1.0, 1.0).acos();
    let near = |t: f64| guess + wrap_rad(t - guess);
    let (t1, t2) = (near(phi + spread), near(phi - spread));
    if (t1 - guess).abs() <= (t2 - guess).abs() {
        t1
    } else {
        t2
    }
}

/// The knee's bend normal: the exact plane normal of `u × v` signed to agree
/// with `hinge` (world), or, for a nearly straight leg, `hinge` made
/// perpendicular to the thigh `u`, blended smoothly in between.
fn bend_normal(u: DVec3, v: DVec3, hinge: DVec3) -> DVec3 {
    let u_hat = u.normalize_or_zero();
    let hinge_perp = (hinge - u_hat * u_hat.dot(hinge))
        .try_normalize()
        .unwrap_or_else(|| u_hat.any_orthonormal_vector());
    let c = u.cross(v);
    let lengths = u.length() * v.length();
    let sin = if lengths > 0.0 {
        c.length() / lengths
    } else {
        0.0
    };
    // A nearly straight knee leans on its hinge over 3°–15°; a nearly
    // folded one only within about 1° of folded: a turn about an axis off
    // the plane cannot fold the leg completely (it needs the axis square to
    // the shank), and folding happens from the exact plane.
    let (hinge_only, exact_plane) = if u.dot(v) >= 0.0 {
        (HINGE_ONLY_SIN, EXACT_PLANE_SIN)
    } else {
        (FOLDED_HINGE_ONLY_SIN, FOLDED_EXACT_PLANE_SIN)
    };
    if sin <= hinge_only {
        return hinge_perp;
    }
    let mut exact = c.normalize_or_zero();
    if exact.dot(hinge) < 0.0 {
        exact = -exact;
    }
    if sin >= exact_plane {
        return exact;
    }
    let s = smoothstep((sin - hinge_only) / (exact_plane - hinge_only));
    (exact * s + hinge_perp * (1.0 - s))
        .try_normalize()
        .unwrap_or(exact)
}

/// The reach distance after softening and the shortest-reach clamp.
fn softened_distance(d0: f64, l1: f64, l2: f64, soften: f64) -> f64 {
    let chain = l1 + l2;
    let da = soften * chain;
    let ds = chain - da;
    let d = if d0 <= da {
        d0
    } else if ds <= chain * 1e-12 {
        chain
    } else {
        da + ds * (1.0 - (-(d0 - da) / ds).exp())
    };
    d.max((l1 - l2).abs())
}

/// The shortest rotation taking unit vector `from` to unit vector `to`.
/// Unlike glam's `from_rotation_arc`, which returns the identity below about
/// 3e-8 rad, it stays exact for tiny angles (an ankle 1e-8 m off target).
fn rotation_arc(from: DVec3, to: DVec3) -> DQuat {
    let c = from.cross(to);
    let d = from.dot(to);
    if d < 0.0 && c.length() < 1e-9 {
        return DQuat::from_axis_angle(from.any_orthonormal_vector(), std::f64::consts::PI);
    }
    DQuat::from_xyzw(c.x, c.y, c.z, 1.0 + d).normalize()
}

/// Signed angle from `from` to `to` about the unit axis `axis` (both
/// perpendicular to it).
fn signed_angle(from: DVec3, to: DVec3, axis: DVec3) -> f64 {
    axis.dot(from.cross(to)).atan2(from.dot(to))
}

impl TwoBoneIkJob {
    /// Checks the inputs: finite, unit rotations and axis, soften in (0, 1],
    /// weight in [0, 1], bones of non-zero length.
    pub fn validate(&self) -> Result<(), IkError> {
        if !self.target.is_finite() {
            return Err(IkError::NonFinite("target"));
        }
        if !self.start.position.is_finite() {
            return Err(IkError::NonFinite("start.position"));
        }
        if !self.mid.position.is_finite() {
            return Err(IkError::NonFinite("mid.position"));
        }
        if !self.end.is_finite() {
            return Err(IkError::NonFinite("end"));
        }
        check_unit_rotation(self.start.rotation, "start.rotation")?;
        check_unit_rotation(self.mid.rotation, "mid.rotation")?;
        if !self.mid_axis.is_finite() {
            return Err(IkError::NonFinite("mid_axis"));
        }
        let axis_length = self.mid_axis.length();
        if (axis_length - 1.0).abs() > UNIT_TOLERANCE {
            return Err(IkError::AxisNotNormalized(axis_length));
        }
        if let Some(p) = self.pole_vector
            && !p.is_finite()
        {
            return Err(IkError::NonFinite("pole_vector"));
        }
        if !(self.soften > 0.0 && self.soften <= 1.0) {
            return Err(IkError::BadSoften(self.soften));
        }
        if !(0.0..=1.0).contains(&self.weight) {
            return Err(IkError::BadWeight(self.weight));
        }
        if (self.mid.position - self.start.position).length() <= f64::MIN_POSITIVE {
            return Err(IkError::DegenerateBone("upper (start → mid)"));
        }
        if (self.end - self.mid.position).length() <= f64::MIN_POSITIVE {
            return Err(IkError::DegenerateBone("lower (mid → end)"));
        }
        Ok(())
    }

    /// Solves the chain. Unreachable targets are not errors: the chain
    /// reaches as far as it can and the output says so.
    pub fn run(&self) -> Result<TwoBoneIkOutput, IkError> {
        self.validate()?;
        let h = self.start.position;
        let (k0, a0) = (self.mid.position, self.end);
        let (ws0, wm0) = (self.start.rotation, self.mid.rotation);
        let l1 = (k0 - h).length();
        let l2 = (a0 - k0).length();
        let chain = l1 + l2;
        let tolerance = 1e-9 * chain;
        if self.weight <= 0.0 {
            return Ok(TwoBoneIkOutput {
                start_correction: DQuat::IDENTITY,
                mid_correction: DQuat::IDENTITY,
                start_rotation: ws0,
                mid_rotation: wm0,
                mid_position: k0,
                end_position: a0,
                residual: (a0 - self.target).length(),
                reached: false,
                softened: false,
            });
        }

        let to_target = self.target - h;
        let d0 = to_target.length();
        let w = to_target
            .try_normalize()
            .or_else(|| (a0 - h).try_normalize())
            .unwrap_or(DVec3::NEG_Y);
        let d = softened_distance(d0, l1, l2, self.soften);
        let softened = (d - d0).abs() > 1e-12 * chain;
        let goal = h + w * d;

        // The reference plane normal (perpendicular to hip → target).
        let perp = |n: DVec3| (n - w * w.dot(n)).try_normalize();
        let pose_normal = || perp(bend_normal(k0 - h, a0 - k0, wm0 * self.mid_axis));
        let reference = match self.pole_vector.and_then(&perp) {
            Some(p) => p.cross(w).try_normalize().or_else(pose_normal),
            None => pose_normal(),
        };

        // Desired signed bend (always on the hinge's side).
        let bend_goal = bend_for_distance(d, l1, l2);

        let (mut k, mut a, mut ws, mut wm) = (k0, a0, ws0, wm0);
        for _ in 0..MAX_PASSES {
            let u = k - h;
            let v = a - k;
            let n = bend_normal(u, v, wm * self.mid_axis);
            // The current bend from the same formula as the goal, so that a
            // distance that is already right gives no rotation at all.
            let sign = if u.cross(v).dot(n) < 0.0 { -1.0 } else { 1.0 };
            let bend_now = sign * bend_for_distance((a - h).length(), l1, l2);
            let knee =
                DQuat::from_axis_angle(n, turn_for_distance(u, v, n, d, bend_goal - bend_now));
            let reach = u + knee * v;
            let align = match reach.try_normalize() {
                Some(r) => rotation_arc(r, w),
                None => DQuat::IDENTITY,
            };
            let twist = match (reference, perp(align * n)) {
                (Some(r), Some(m)) => DQuat::from_axis_angle(w, signed_angle(m, r, w)),
                _ => DQuat::IDENTITY,
            };
            let hip = (twist * align).normalize();
            ws = (hip * ws).normalize();
            wm = (hip * knee * wm).normalize();
            k = h + hip * u;
            a = h + hip * reach;
            if (a - goal).length() <= 1e-12 * chain.max(1.0) {
                break;
            }
        }

        let mut start_correction = (ws0.inverse() * ws).normalize();
        let mut mid_correction = (wm0.inverse() * ws0 * ws.inverse() * wm).normalize();
        if self.weight < 1.0 {
            let blend = |q: DQuat| {
                let q = if q.w < 0.0 { -q } else { q };
                DQuat::IDENTITY.lerp(q, self.weight).normalize()
            };
            start_correction = blend(start_correction);
            mid_correction = blend(mid_correction);
            ws = (ws0 * start_correction).normalize();
            wm = (ws * ws0.inverse() * wm0 * mid_correction).normalize();
            k = h + ws * (ws0.inverse() * (k0 - h));
            a = k + wm * (wm0.inverse() * (a0 - k0));
        }
        let residual = (a - self.target).length();
        Ok(TwoBoneIkOutput {
            start_correction,
            mid_correction,
            start_rotation: ws,
            mid_rotation: wm,
            mid_position: k,
            end_position: a,
            residual,
            reached: self.weight >= 1.0 && residual <= tolerance,
            softened,
        })
    }
}

/// Pitch of a foot's ankle → toe vector in radians: positive when the toe
/// is below the ankle. `None` for a zero vector.
pub(crate) fn foot_pitch(toe_vector: DVec3) -> Option<f64> {
    let length = toe_vector.length();
    (length > 0.0).then(|| (-toe_vector.y / length).clamp(-1.0, 1.0).asin())
}

/// The world rotation about the ankle that turns a foot whose ankle → toe
/// vector is `toe_vector` to `heading_deg` and, if given, to `pitch`
/// (radians, [`foot_pitch`]'s sign): first a pitch about the horizontal axis
/// across the foot, then a yaw about the vertical, so the foot never rolls.
/// `None` when the toe vector has no horizontal direction.
pub(crate) fn foot_correction(
    toe_vector: DVec3,
    heading_deg: f64,
    pitch: Option<f64>,
) -> Option<DQuat> {
    let length = toe_vector.length();
    let heading_now = horizontal_yaw_deg(toe_vector)?;
    let yaw = DQuat::from_rotation_y(wrap_deg(heading_deg - heading_now).to_radians());
    let Some(pitch) = pitch else {
        return Some(yaw);
    };
    let from = toe_vector / length;
    let flat = DVec3::new(from.x, 0.0, from.z).normalize_or_zero();
    let to = flat * pitch.cos() - DVec3::Y * pitch.sin();
    Some((yaw * rotation_arc(from, to)).normalize())
}

/// The local rotation of a joint whose parent's world rotation is
/// `parent_world`, such that its world rotation is `correction ·
/// source_world`: the source orientation turned by a world-space correction.
/// Used for the ankle (the foot keeps its source shape, turned to the
/// footprint heading) and the toe joint.
pub fn corrected_local_rotation(
    parent_world: DQuat,
    source_world: DQuat,
    correction: DQuat,
) -> DQuat {
    (parent_world.inverse() * correction * source_world).normalize()
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used)] // test code

    use super::*;

    fn leg(knee_bend_deg: f64) -> TwoBoneIkJob {
        // Hip at 1 m, thigh 0.45 down, shank 0.4 swinging back (−Z) so the
        // knee points forward (+Z); the hinge (hip→knee × knee→ankle) is +X.
        let h = DVec3::new(0.0, 1.0, 0.0);
        let k = h + DVec3::new(0.0, -0.45, 0.0);
        let shank = DQuat::from_rotation_x(knee_bend_deg.to_radians()) * DVec3::new(0.0, -0.4, 0.0);
        TwoBoneIkJob {
            target: k + shank,
            mid_axis: DVec3::X,
            start: JointTransform {
                position: h,
                rotation: DQuat::IDENTITY,
            },
            mid: JointTransform {
                position: k,
                rotation: DQuat::from_rotation_x(knee_bend_deg.to_radians()),
            },
            end: k + shank,
            ..TwoBoneIkJob::default()
        }
    }

    #[test]
    fn the_hinge_convention_matches_a_forward_knee() {
        let job = leg(30.0);
        let u = job.mid.position - job.start.position;
        let v = job.end - job.mid.position;
        assert!(u.cross(v).dot(job.mid.rotation * job.mid_axis) > 0.0);
    }

    #[test]
    fn a_pose_that_already_reaches_is_unchanged() {
        for bend in [0.0, 0.1, 0.5, 1.0, 20.0, 90.0] {
            let out = leg(bend).run().unwrap();
            assert!(out.reached, "bend {bend}: {out:?}");
            assert!(
                out.start_correction.angle_between(DQuat::IDENTITY) < 1e-9,
                "bend {bend}"
            );
            assert!(
                out.mid_correction.angle_between(DQuat::IDENTITY) < 1e-9,
                "bend {bend}"
            );
        }
    }

    #[test]
    fn a_straight_leg_bends_forward_to_a_closer_target() {
        let mut job = leg(0.0);
        job.target = DVec3::new(0.0, 0.3, 0.1);
        let out = job.run().unwrap();
        assert!(out.reached);
        assert!(out.residual < 1e-12, "{}", out.residual);
        // The knee points forward (+Z) of the hip → target line.
        let w = (job.target - job.start.position).normalize();
        let knee = out.mid_position - job.start.position;
        let side = knee - w * w.dot(knee);
        assert!(side.z > 0.0, "{side}");
    }

    /// A knee bent a few degrees has its exact plane set by small
    /// off-hinge rotations (blended motion has them); bending it far must
    /// still turn it about its hinge, not in that plane. Two legs bent 5°
    /// in planes 60° either side of the hinge's, asked to bend about 60°,
    /// put their knees within a few centimetres, forward of the leg (6.5
    /// cm apart; the exact planes put them 0.39 m apart, one to each side).
    #[test]
    fn a_nearly_straight_knee_bends_about_its_hinge() {
        let knee_of = |tilt_deg: f64| {
            let mut job = leg(0.0);
            let axis = DQuat::from_rotation_y(tilt_deg.to_radians()) * DVec3::X;
            let r = DQuat::from_axis_angle(axis, 5f64.to_radians());
            job.mid.rotation = r;
            job.end = job.mid.position + r * DVec3::new(0.0, -0.4, 0.0);
            job.target = job.start.position + DVec3::new(0.0, -0.72, 0.05);
            let out = job.run().unwrap();
            assert!(out.reached, "tilt {tilt_deg}: {out:?}");
            out.mid_position - job.start.position
        };
        let (a, b) = (knee_of(60.0), knee_of(-60.0));
        assert!((a - b).length() < 0.1, "knees {a} and {b}");
        for k in [a, b] {
            assert!(k.z > 3.0 * k.x.abs(), "knee {k} not forward");
        }
    }

    /// A knee bent between 3° and 15° in a plane off its hinge's (the
    /// bend normal is then a blend of the two) still reaches a target that
    /// asks for a little more or less bend, exactly.
    #[test]
    fn a_knee_bent_off_its_hinge_plane_reaches_exactly() {
        for (bend, tilt, goal) in [(8.0, 30.0, 12.0), (8.0, 60.0, 5.0), (12.0, -45.0, 14.0)] {
            let mut job = leg(0.0);
            let axis = DQuat::from_rotation_y(f64::to_radians(tilt)) * DVec3::X;
            let r = DQuat::from_axis_angle(axis, f64::to_radians(bend));
            job.mid.rotation = r;
            job.end = job.mid.position + r * DVec3::new(0.0, -0.4, 0.0);
            let d = (0.45f64 * 0.45 + 0.16 + 2.0 * 0.45 * 0.4 * f64::to_radians(goal).cos()).sqrt();
            job.target = job.start.position + DVec3::new(0.0, -d, 0.0);
            let out = job.run().unwrap();
            assert!(
                out.reached && out.residual < 1e-12,
                "bend {bend}° tilted {tilt}° to {goal}°: residual {} m",
                out.residual
            );
        }
    }

    #[test]
    fn far_targets_are_softened_and_reported() {
        let mut job = leg(10.0);
        job.soften = 0.95;
        job.target = DVec3::new(0.0, -1.0, 0.0);
        let out = job.run().unwrap();
        assert!(!out.reached && out.softened);
        let d = (out.end_position - job.start.position).length();
        assert!(d < 0.85 && d > 0.95 * 0.85, "{d}");
        // No softening at all: a hard clamp at full extension.
        job.soften = 1.0;
        let out = job.run().unwrap();
        assert!(((out.end_position - job.start.position).length() - 0.85).abs() < 1e-12);
    }

    #[test]
    fn bad_input_is_an_error() {
        let mut job = leg(10.0);
        job.target.x = f64::NAN;
        assert_eq!(job.run(), Err(IkError::NonFinite("target")));
        let mut job = leg(10.0);
        job.mid_axis = DVec3::new(0.0, 2.0, 0.0);
        assert!(matches!(job.run(), Err(IkError::AxisNotNormalized(_))));
        let mut job = leg(10.0);
        job.weight = 1.5;
        assert!(matches!(job.run(), Err(IkError::BadWeight(_))));
        let mut job = leg(10.0);
        job.end = job.mid.position;
        assert!(matches!(job.run(), Err(IkError::DegenerateBone(_))));
    }

    #[test]
    fn zero_weight_changes_nothing() {
        let mut job = leg(10.0);
        job.target = DVec3::new(0.2, 0.3, 0.1);
        job.weight = 0.0;
        let out = job.run().unwrap();
        assert_eq!(out.start_correction, DQuat::IDENTITY);
        assert!(!out.reached);
    }

    #[test]
    fn an_explicit_pole_chooses_the_knee_side() {
        let mut job = leg(0.0);
        job.target = DVec3::new(0.0, 0.35, 0.0);
        for pole in [DVec3::X, DVec3::NEG_X, DVec3::Z] {
            job.pole_vector = Some(pole);
            let out = job.run().unwrap();
            assert!(out.reached);
            let knee = out.mid_position - job.start.position;
            assert!(knee.normalize().dot(pole) > 0.3, "{pole} {knee}");
        }
    }

    #[test]
    fn foot_corrections_turn_and_pitch_without_roll() {
        let toe = DVec3::new(0.1, -0.05, 0.08);
        let q = foot_correction(toe, 30.0, Some(0.6)).unwrap();
        let turned = q * toe;
        assert!((horizontal_yaw_deg(turned).unwrap() - 30.0).abs() < 1e-9);
        assert!((foot_pitch(turned).unwrap() - 0.6).abs() < 1e-12);
        assert!((turned.length() - toe.length()).abs() < 1e-15);
        // The axis across the foot stays horizontal.
        let across = toe.cross(DVec3::Y);
        assert!((q * across).y.abs() < 1e-12);
        // Yaw only keeps the pitch.
        let q = foot_correction(toe, -100.0, None).unwrap();
        assert!((foot_pitch(q * toe).unwrap() - foot_pitch(toe).unwrap()).abs() < 1e-12);
        assert_eq!(foot_correction(DVec3::NEG_Y, 0.0, None), None);
    }

    #[test]
    fn yaw_and_wrap() {
        assert!((horizontal_yaw_deg(DVec3::X).unwrap() - 90.0).abs() < 1e-12);
        assert!(horizontal_yaw_deg(DVec3::Z).unwrap().abs() < 1e-12);
        assert_eq!(horizontal_yaw_deg(DVec3::Y), None);
        assert!((wrap_deg(270.0) + 90.0).abs() < 1e-12);
        assert!((wrap_deg(-180.0) - 180.0).abs() < 1e-12);
    }
}
