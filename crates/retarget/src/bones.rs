//! [`BoneDirections`]: the target's bones pointed where the source's point.

use crate::roles::{Point, Role, Roles};
use crate::{RetargetError, Retargeter};
use glam::{DQuat, DVec3};
use mocap_io::fk::{ClipPositions, Pose, compute_local};
use mocap_io::{Clip, Side, Skeleton};

/// Retargets by bone directions, never by copying local rotations, so two
/// skeletons with different rest poses (T-pose, A-pose, a DeepMimic
/// humanoid's arms down, Bandai's bones all along one axis) and bone axes
/// still move alike. Per frame, in the target's joint order (parents
/// first), each joint's world rotation is:
///
/// - the pelvis and the chest: the rotation that takes the target's rest
///   frame of two directions to the source's.
///   - Pelvis: to the chest, and from the right upper leg to the left. The
///     source's chest is taken where its rest offset from the pelvis,
///     turned by the pelvis's rotation, puts it, so that a source whose
///     spine bends between the two does not tilt the target's pelvis.
///   - Chest: to the neck, and from the right upper arm to the left. Where
///     the neck sits on the chest at rest, as CMU's `Neck` on `Spine1`
///     does, the chest aims at the first point after it on the way to the
///     head instead;
/// - an upper leg: its bone where the source's points, turned about it so
///   that the leg bends about the target's rest lateral axis (the knee is
///   then a hinge in its own frame; see `limb_root`);
/// - the other limb joints (shoulder, upper and lower arm, lower leg,
///   foot) and the neck: the parent's, turned by the shortest arc that
///   points the bone to the next role down the limb ([`Role::aim`]) where
///   the source's does; the twist about the bone is the parent's;
/// - the target's spine joints between the pelvis and the chest: equal
///   shares of the chest's turn from the pelvis (the k-th of m joints
///   turned k / (m + 1) of the way, by slerp), so the spine bends along its
///   length and not only at the chest;
/// - every other joint (hands, toes, fingers, the head, and the target's
///   joints the source has no role for): its parent's (the rest pose
///   relative to it). A role the source lacks (a clavicle, a toe joint) is
///   such a joint; joints the target lacks are folded into the bones that
///   span them (the target's chest points where the source's neck is,
///   whatever lies between).
///
/// The root translation puts the hips (the midpoint of the two upper-leg
/// joints) where the source's are, scaled by the ratio of leg lengths
/// (target ÷ source, thigh plus shank): the legs hang from where the
/// source's do, whatever lies between the root and them (a CMU root sits
/// 10 cm above its hip joints, a humanoid3d's at them). Every other joint
/// keeps its rest offset, so the target's bone lengths are kept exactly.
/// Why: `docs/decisions/retarget-bone-directions.md`.
#[derive(Debug, Clone, Copy, Default)]
pub struct BoneDirections;

impl Retargeter for BoneDirections {
    fn name(&self) -> &str {
        "bone-directions"
    }

    fn retarget(
        &self,
        source: &Clip,
        source_roles: &Roles,
        target: &Skeleton,
        target_roles: &Roles,
    ) -> Result<Clip, RetargetError> {
        let needed = [
            Role::Pelvis,
            Role::Chest,
            Role::UpperLeg(Side::Left),
            Role::UpperLeg(Side::Right),
            Role::LowerLeg(Side::Left),
            Role::LowerLeg(Side::Right),
            Role::Foot(Side::Left),
            Role::Foot(Side::Right),
        ];
        source_roles
            .require(&needed)
            .and_then(|()| source_roles.fit(source.skeleton()))
            .map_err(|e| RetargetError::Source(e.to_string()))?;
        target_roles
            .require(&needed)
            .and_then(|()| target_roles.fit(target))
            .map_err(|e| RetargetError::Target(e.to_string()))?;
        let scale = leg_length(target, target_roles) / leg_length(source.skeleton(), source_roles);
        if !(scale.is_finite() && scale > 0.0) {
            return Err(RetargetError::Target(format!(
                "leg lengths give a scale of {scale}"
            )));
        }
        let rest = rest_pose(target);
        let at_rest = |p: Point| point_of(&rest.positions, &rest.end_sites, p);
        let positions = ClipPositions::compute(source);
        // The points the chest aims at in place of the neck (see
        // `neck_point`).
        let neck_t = neck_point(target, &rest, target_roles);
        let rest_s = rest_pose(source.skeleton());
        let neck_s = neck_point(source.skeleton(), &rest_s, source_roles);
        let n = target.joint_count();
        let frames = source.frame_count();
        let mut translations = Vec::with_capacity(frames * n);
        let mut rotations = Vec::with_capacity(frames * n);
        let upper_legs_t = [Side::Left, Side::Right].map(|side| {
            target_roles
                .get(Role::UpperLeg(side))
                .and_then(Point::joint)
        });
        let mut world = vec![DQuat::IDENTITY; n];
        let mut local = vec![DQuat::IDENTITY; n];
        // Per target joint, its share of the chest's turn from the pelvis:
        // the k-th of the m joints between them (`spine`) turns
        // k / (m + 1) of the way.
        let pelvis_t = target_roles.get(Role::Pelvis).and_then(Point::joint);
        let mut spine_share = vec![None; n];
        let spine_t = spine(target, target_roles);
        for (i, &j) in spine_t.iter().enumerate() {
            spine_share[j] = Some((i + 1) as f64 / (spine_t.len() + 1) as f64);
        }
        // The source's pelvis and its chest's rest offset from it, and the
        // pelvis and its ancestors, root first (see `pelvis_src` below).
        let pelvis_s = source_roles.get(Role::Pelvis).and_then(Point::joint);
        let chest_rest_s = match (pelvis_s, source_roles.get(Role::Chest)) {
            (Some(p), Some(c)) => {
                Some(point_of(&rest_s.positions, &rest_s.end_sites, c) - rest_s.positions[p])
            }
            _ => None,
        };
        let mut pelvis_chain_s: Vec<usize> = pelvis_s
            .map(|p| {
                std::iter::once(p)
                    .chain(ancestors(source.skeleton(), p))
                    .collect()
            })
            .unwrap_or_default();
        pelvis_chain_s.reverse();
        let mut pose = Pose::for_skeleton(target);
        let target_role: Vec<Option<Role>> = (0..n).map(|j| target_roles.role_of(j)).collect();
        // Per leg, the previous frame's bend normal (see `limb_root`).
        let mut bends: [Option<DVec3>; 2] = [None, None];
        for f in 0..frames {
            let src_at = |p: Point| match p {
                Point::Joint(j) => positions.joint(f, j),
                Point::EndSite(e) => positions.end_site(f, e),
            };
            let src = |r: Role| source_roles.get(r).map(src_at);
            let tgt = |r: Role| target_roles.get(r).map(at_rest);
            // The pelvis is turned by the direction to where the chest would
            // be if the spine did not bend (its rest offset, turned by the
            // pelvis's rotation), so a source whose spine bends between the
            // two (Bandai's `Spine`) does not tilt the target's pelvis.
            let pelvis_src = |r: Role| match (r, pelvis_s, chest_rest_s) {
                (Role::Chest, Some(p), Some(offset)) => {
                    let turn = pelvis_chain_s
                        .iter()
                        .fold(DQuat::IDENTITY, |q, &j| q * source.frame_rotations(f)[j]);
                    Some(positions.joint(f, p) + turn * offset)
                }
                _ => src(r),
            };
            let chest_src = |r: Role| match r {
                Role::Neck => neck_s.map(src_at),
                _ => src(r),
            };
            let chest_tgt = |r: Role| match r {
                Role::Neck => neck_t.map(at_rest),
                _ => tgt(r),
            };
            // (Before the joints: the spine below the chest turns by shares
            // of it.)
            let chest_w = two_directions(
                &chest_tgt,
                &chest_src,
                (Role::Chest, Role::Neck),
                (Role::UpperArm(Side::Right), Role::UpperArm(Side::Left)),
            );
            for (j, joint) in target.joints().iter().enumerate() {
                let parent = joint.parent.map_or(DQuat::IDENTITY, |p| world[p]);
                let shared = match (spine_share[j], pelvis_t, chest_w) {
                    (Some(k), Some(p), Some(wc)) => Some(world[p].slerp(wc, k)),
                    _ => None,
                };
                let w = match target_role[j] {
                    _ if shared.is_some() => shared,
                    Some(Role::Pelvis) => two_directions(
                        &tgt,
                        &pelvis_src,
                        (Role::Pelvis, Role::Chest),
                        (Role::UpperLeg(Side::Right), Role::UpperLeg(Side::Left)),
                    ),
                    Some(Role::Chest) => chest_w,
                    Some(r @ Role::UpperLeg(side)) => {
                        let previous = &mut bends[usize::from(side == Side::Right)];
                        match limb_root(&tgt, &src, r, side, *previous) {
                            Some((w, bend)) => {
                                *previous = Some(bend);
                                Some(w)
                            }
                            None => aim_arc(&tgt, &src, r, parent),
                        }
                    }
                    Some(r) => aim_arc(&tgt, &src, r, parent),
                    None => None,
                }
                .unwrap_or(parent);
                world[j] = w.normalize();
                local[j] = (parent.inverse() * world[j]).normalize();
            }
            // Root translation: the hips where the source's are, scaled.
            let mut t: Vec<DVec3> = target.joints().iter().map(|j| j.offset).collect();
            t[0] = DVec3::ZERO;
            compute_local(target, &t, &local, &mut pose);
            let want = hips(&src).unwrap_or(DVec3::ZERO) * scale;
            let have = match upper_legs_t {
                [Some(l), Some(r)] => (pose.positions[l] + pose.positions[r]) / 2.0,
                _ => DVec3::ZERO,
            };
            t[0] = want - have;
            translations.extend_from_slice(&t);
            rotations.extend_from_slice(&local);
        }
        Clip::from_poses(
            target.clone(),
            source.frame_time(),
            frames,
            translations,
            rotations,
        )
        .map_err(|e| RetargetError::Target(e.to_string()))
    }
}

/// The point the chest aims at: the neck, or where the neck sits on the
/// chest at rest (CMU's `Neck` on `Spine1`), the first point after it on
/// the way to the head that does not: a bone of no length has no
/// direction to align. The neck itself without a head to walk to; `None`
/// without a chest or a neck.
fn neck_point(s: &Skeleton, rest: &Pose, roles: &Roles) -> Option<Point> {
    let at = |p: Point| point_of(&rest.positions, &rest.end_sites, p);
    let chest = at(roles.get(Role::Chest)?);
    let neck = roles.get(Role::Neck)?;
    let Some(head) = roles.get(Role::Head) else {
        return Some(neck);
    };
    // (The joint at or above the head.)
    let head_joint = match head {
        Point::Joint(j) => j,
        Point::EndSite(e) => s.end_sites()[e].parent,
    };
    let mut p = neck;
    while at(p).distance(chest) <= 1e-9 && p != head {
        let Point::Joint(j) = p else { break };
        let next = if j == head_joint {
            Some(head)
        } else {
            s.children(j)
                .find(|&c| c == head_joint || s.is_ancestor(c, head_joint))
                .map(Point::Joint)
        };
        match next {
            Some(n) => p = n,
            None => return Some(neck),
        }
    }
    Some(p)
}

/// The joints of `s` strictly between the pelvis and the chest, pelvis side
/// first; empty when the chest is not below the pelvis.
fn spine(s: &Skeleton, roles: &Roles) -> Vec<usize> {
    let (Some(p), Some(c)) = (
        roles.get(Role::Pelvis).and_then(Point::joint),
        roles.get(Role::Chest).and_then(Point::joint),
    ) else {
        return Vec::new();
    };
    if c == p || !s.is_ancestor(p, c) {
        return Vec::new();
    }
    let mut between: Vec<usize> = ancestors(s, c).take_while(|&k| k != p).collect();
    between.reverse();
    between
}

/// The ancestors of joint `j` of `s`, its parent first.
fn ancestors(s: &Skeleton, j: usize) -> impl Iterator<Item = usize> + '_ {
    std::iter::successors(s.joint(j).and_then(|x| x.parent), |&k| {
        s.joint(k).and_then(|x| x.parent)
    })
}

/// The midpoint of the two upper-leg joints, from `at`.
pub fn hips(at: &dyn Fn(Role) -> Option<DVec3>) -> Option<DVec3> {
    Some((at(Role::UpperLeg(Side::Left))? + at(Role::UpperLeg(Side::Right))?) / 2.0)
}

/// `parent` turned by the shortest arc that points the bone from `role` to
/// the role it aims at where the source's points; `None` without the
/// points.
fn aim_arc(
    tgt: &dyn Fn(Role) -> Option<DVec3>,
    src: &dyn Fn(Role) -> Option<DVec3>,
    role: Role,
    parent: DQuat,
) -> Option<DQuat> {
    let a = role.aim()?;
    let now = parent * (tgt(a)? - tgt(role)?);
    Some(arc(now, src(a)? - src(role)?) * parent)
}

/// The world rotation of an upper leg: its bone (to the knee) where the
/// source's points, turned about it so that the leg bends about the
/// target's rest lateral axis (the line between the two upper legs): the
/// knee's local rotation is then a turn about one fixed axis, as a hinge's
/// is (the footskate cleanup's IK estimates that axis from the clip). The
/// bend plane's normal comes from the source's hip, knee and ankle, eased
/// into the source's lateral axis as the leg straightens (a straight leg
/// has no bend plane), and kept on the side of `previous`, the previous
/// frame's (else of the lateral axis): a knee that straightens past
/// straight (a blend's slight hyperextension) turns back about the same
/// axis instead of turning the thigh half a turn. Returns the rotation
/// and the bend normal used; `None` without the points, or when the
/// target's rest leg lies along its lateral axis.
fn limb_root(
    tgt: &dyn Fn(Role) -> Option<DVec3>,
    src: &dyn Fn(Role) -> Option<DVec3>,
    role: Role,
    side: Side,
    previous: Option<DVec3>,
) -> Option<(DQuat, DVec3)> {
    let (mid, end, other) = (
        Role::LowerLeg(side),
        Role::Foot(side),
        Role::UpperLeg(side.other()),
    );
    let lateral = |at: &dyn Fn(Role) -> Option<DVec3>| -> Option<DVec3> {
        let (l, r) = match side {
            Side::Left => (at(role)?, at(other)?),
            Side::Right => (at(other)?, at(role)?),
        };
        (l - r).try_normalize()
    };
    let main_rest = tgt(mid)? - tgt(role)?;
    let side_rest = lateral(tgt)?;
    let (root, knee, foot) = (src(role)?, src(mid)?, src(end)?);
    let main = knee - root;
    let across = lateral(src)?;
    // A knee bends forward: thigh × shank points to the body's left.
    let mut bend = main
        .normalize_or_zero()
        .cross((foot - knee).normalize_or_zero());
    if bend.dot(previous.unwrap_or(across)) < 0.0 {
        bend = -bend;
    }
    let side_now = bend + across * LATERAL_EASE;
    let (f0, f1) = (frame(main_rest, side_rest)?, frame(main, side_now)?);
    Some((
        DQuat::from_mat3(&(f1 * f0.transpose())).normalize(),
        side_now,
    ))
}

/// The orthonormal frame whose first axis is along `a` and whose second
/// lies in the plane of `a` and `b`, on `b`'s side; `None` when `a` is
/// zero or `b` is along it.
fn frame(a: DVec3, b: DVec3) -> Option<glam::DMat3> {
    let x = a.try_normalize()?;
    let z = x.cross(b).try_normalize()?;
    Some(glam::DMat3::from_cols(x, z.cross(x), z))
}

/// How much of the lateral axis is added to a leg's bend normal (the sine
/// of the bend: the bend rules from about 6° on).
const LATERAL_EASE: f64 = 0.1;

/// Thigh plus shank of `s` (rest offsets), the mean of both legs.
pub fn leg_length(s: &Skeleton, roles: &Roles) -> f64 {
    let rest = rest_pose(s);
    let at = |r: Role| {
        roles
            .get(r)
            .map(|p| point_of(&rest.positions, &rest.end_sites, p))
    };
    let one = |side: Side| -> f64 {
        match (
            at(Role::UpperLeg(side)),
            at(Role::LowerLeg(side)),
            at(Role::Foot(side)),
        ) {
            (Some(h), Some(k), Some(a)) => (k - h).length() + (a - k).length(),
            _ => f64::NAN,
        }
    };
    (one(Side::Left) + one(Side::Right)) / 2.0
}

/// World positions of `s` at rest: every rotation the identity, the root
/// at the origin, every other joint at its offset.
pub fn rest_pose(s: &Skeleton) -> Pose {
    let mut t: Vec<DVec3> = s.joints().iter().map(|j| j.offset).collect();
    if let Some(root) = t.first_mut() {
        *root = DVec3::ZERO;
    }
    let q = vec![DQuat::IDENTITY; s.joint_count()];
    let mut pose = Pose::for_skeleton(s);
    compute_local(s, &t, &q, &mut pose);
    pose
}

fn point_of(joints: &[DVec3], sites: &[DVec3], p: Point) -> DVec3 {
    match p {
        Point::Joint(j) => joints[j],
        Point::EndSite(e) => sites[e],
    }
}

/// The shortest rotation that turns direction `from` to `to` (identity
/// when either is zero; half a turn about a perpendicular when opposite).
pub fn arc(from: DVec3, to: DVec3) -> DQuat {
    match (from.try_normalize(), to.try_normalize()) {
        (Some(a), Some(b)) => {
            if a.dot(b) < -1.0 + 1e-12 {
                DQuat::from_axis_angle(a.any_orthonormal_vector(), std::f64::consts::PI)
            } else {
                DQuat::from_rotation_arc(a, b)
            }
        }
        _ => DQuat::IDENTITY,
    }
}

/// The rotation that takes the target's rest frame of (`main` bone, `side`
/// line) to the source's: the main bone exactly, the side line as near as
/// it can be kept perpendicular to it. `None` when a role is missing;
/// the main bone's arc alone when the side line is along the main bone.
fn two_directions(
    tgt: &dyn Fn(Role) -> Option<DVec3>,
    src: &dyn Fn(Role) -> Option<DVec3>,
    main: (Role, Role),
    side: (Role, Role),
) -> Option<DQuat> {
    let a0 = tgt(main.1)? - tgt(main.0)?;
    let a1 = src(main.1)? - src(main.0)?;
    let b0 = tgt(side.1).zip(tgt(side.0)).map(|(l, r)| l - r);
    let b1 = src(side.1).zip(src(side.0)).map(|(l, r)| l - r);
    match (b0.and_then(|b| frame(a0, b)), b1.and_then(|b| frame(a1, b))) {
        (Some(f0), Some(f1)) => Some(DQuat::from_mat3(&(f1 * f0.transpose())).normalize()),
        _ => Some(arc(a0, a1)),
    }
}
