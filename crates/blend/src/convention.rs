//! Mirrored twins in the same local-rotation convention as the originals.
//!
//! step-db mirrors a clip in world space (`step_db::mirror`): a twin's
//! joint positions are exact, but its *local* rotations are conjugated by
//! per-joint corrections that make, for many joints, the twin's rotation
//! differ from an original's for the same pose by a large twist about the
//! bone (about 180° at the hips, spine and shoulders of the shared
//! skeletons, whose joint frames are not the world's at rest), so
//! quaternion blending of such rotations as stored is meaningless.
//! Why: `docs/decisions/blend-mirror-convention.md`.
//!
//! A twist about the axis of a joint's child offsets changes nothing in
//! forward kinematics if the children's rotations are compensated:
//! `L̃_i = Q_p L'_i Q_i⁻¹` (and animated translations `t̃_i = Q_p t'_i`) with
//! `Q_i` fixing joint `i`'s child offsets. So, top-down over the joints,
//! [`MirrorConvention::estimate`] picks for each joint the `Q_i` that best
//! aligns twins with similar originals (same label and action foot, landing
//! ankles within 5 cm; at lift-off, mid-swing and touch-down): a twist
//! about the child axis for single-axis joints (circular mean of the
//! per-pair twist; kept only when the pairs agree, resultant length ≥ 0.5),
//! the mean rotation for joints without children, nothing for joints whose
//! children span a plane (their rotation is fixed by the positions). Poses
//! are compared in canonical form ([`crate::Rig`]).

use glam::{DQuat, DVec3};
use mocap_io::Skeleton;

/// Per-joint conversion `Q_i` of mirrored twins, and how well it aligns them.
#[derive(Debug, Clone, PartialEq)]
pub struct MirrorConvention {
    q: Vec<DQuat>,
    /// Pairs (twin, similar original) it was estimated from.
    pub pairs: usize,
    /// Mean angle between twins' and similar originals' local rotations,
    /// over joints and samples, before and after the conversion (degrees).
    pub mean_angle_before_deg: f64,
    /// The same after the conversion (degrees).
    pub mean_angle_after_deg: f64,
}

/// Sign-consistent normalised mean of unit quaternions.
fn mean(qs: impl Iterator<Item = DQuat>) -> Option<DQuat> {
    let mut acc = DQuat::from_xyzw(0.0, 0.0, 0.0, 0.0);
    let mut first: Option<DQuat> = None;
    for q in qs {
        let f = *first.get_or_insert(q);
        acc += if q.dot(f) < 0.0 { -q } else { q };
    }
    let l = acc.length();
    (l > 1e-9).then(|| acc / l)
}

/// The axis a joint may be twisted about without moving its children:
/// `Ok(None)` when it has none (any rotation keeps FK), `Ok(Some(a))` for
/// collinear child offsets, `Err(())` when they span a plane.
fn free_axis(s: &Skeleton, j: usize) -> Result<Option<DVec3>, ()> {
    let offsets: Vec<DVec3> = s
        .children(j)
        .map(|c| s.joints()[c].offset)
        .chain(s.end_sites_of(j).map(|e| s.end_sites()[e].offset))
        .filter(|o| o.length() > 1e-9)
        .collect();
    let Some(a) = offsets.first().and_then(|o| o.try_normalize()) else {
        return Ok(None);
    };
    if offsets
        .iter()
        .all(|o| a.cross(*o).length() <= 1e-6 * o.length())
    {
        Ok(Some(a))
    } else {
        Err(())
    }
}

/// Twist angle of `q` about the unit axis `a` (radians).
fn twist_angle(q: DQuat, a: DVec3) -> f64 {
    let v = DVec3::new(q.x, q.y, q.z);
    2.0 * a.dot(v).atan2(q.w)
}

impl MirrorConvention {
    /// Estimates the conversion from pairs of canonical local rotations
    /// `(twin, original)`, each a slice of one rotation per joint. `None`
    /// without pairs.
    pub fn estimate(s: &Skeleton, pairs: &[(Vec<DQuat>, Vec<DQuat>)]) -> Option<MirrorConvention> {
        let n = s.joint_count();
        if pairs.is_empty() || pairs.iter().any(|(a, b)| a.len() != n || b.len() != n) {
            return None;
        }
        let mut q = vec![DQuat::IDENTITY; n];
        for i in 0..n {
            let qp = s.joints()[i].parent.map_or(DQuat::IDENTITY, |p| q[p]);
            // D = (Q_p L'_i)⁻¹ L_i: what Q_i⁻¹ should be, per sample.
            let ds = pairs
                .iter()
                .map(|(tw, or)| ((qp * tw[i]).inverse() * or[i]).normalize());
            q[i] = match free_axis(s, i) {
                Err(()) => DQuat::IDENTITY,
                Ok(None) => mean(ds).map_or(DQuat::IDENTITY, |m| m.inverse()),
                Ok(Some(a)) => {
                    let (mut sn, mut cs, mut k) = (0.0, 0.0, 0.0);
                    for d in ds {
                        let t = twist_angle(d, a);
                        sn += t.sin();
                        cs += t.cos();
                        k += 1.0;
                    }
                    let resultant = (sn * sn + cs * cs).sqrt() / f64::max(k, 1.0);
                    if resultant >= 0.5 {
                        DQuat::from_axis_angle(a, -sn.atan2(cs))
                    } else {
                        DQuat::IDENTITY
                    }
                }
            };
        }
        let angle = |conv: Option<&[DQuat]>| {
            let mut sum = 0.0;
            for (tw, or) in pairs {
                for i in 0..n {
                    let r = match conv {
                        Some(q) => {
                            let qp = s.joints()[i].parent.map_or(DQuat::IDENTITY, |p| q[p]);
                            qp * tw[i] * q[i].inverse()
                        }
                        None => tw[i],
                    };
                    sum += r.normalize().angle_between(or[i]).to_degrees();
                }
            }
            sum / (pairs.len() * n) as f64
        };
        Some(MirrorConvention {
            pairs: pairs.len(),
            mean_angle_before_deg: angle(None),
            mean_angle_after_deg: angle(Some(&q)),
            q,
        })
    }

    /// Converts a twin's canonical local pose in place.
    pub fn apply(&self, s: &Skeleton, t: &mut [DVec3], r: &mut [DQuat]) {
        for (i, joint) in s.joints().iter().enumerate() {
            if let Some(p) = joint.parent {
                r[i] = (self.q[p] * r[i] * self.q[i].inverse()).normalize();
                t[i] = self.q[p] * t[i];
            } else {
                r[i] = (r[i] * self.q[i].inverse()).normalize();
            }
        }
    }

    /// Joints whose twin rotations change (`Q_i` not the identity).
    pub fn converted_joints(&self) -> usize {
        self.q
            .iter()
            .filter(|q| q.angle_between(DQuat::IDENTITY) > 1e-9)
            .count()
    }
}
