//! Mirroring: the left/right reflection of a clip, so every step gets a twin.
//!
//! The reflection is across the world plane `x = 0` (a vertical plane: any
//! vertical plane gives the same motion up to a rotation about the up axis).
//! It is done in world space, so it works for skeletons whose rest pose is
//! not left/right symmetric in local coordinates (the Bandai Namco rest pose
//! has the two legs' local frames turned against each other):
//!
//! 1. forward kinematics gives every joint's world rotation `G_j` and position;
//! 2. joint `j`'s data goes to its partner `m(j)` (left ↔ right by name;
//!    unpaired joints map to themselves): position `M p_j`, rotation
//!    `M G_j M C_j`, where `M` is the reflection and `C_j` a constant rotation
//!    that turns the partner's child offsets onto the reflected own child
//!    offsets (identity for a symmetric rest pose);
//! 3. local rotations and translations are recovered from the new world
//!    transforms.
//!
//! Joints without position channels keep their rest offsets, so the mirrored
//! clip uses the same skeleton and can be written as BVH. Where partner bones
//! differ in length (the CMU subject of `cmu-hahne/` by up to 1.6 cm; the
//! other shared skeletons by under 0.3 mm), the mirrored joint positions
//! differ from the exact reflection by about that much; the largest
//! mismatch is [`MirrorMap::asymmetry`].

use glam::{DMat3, DQuat, DVec3};
use mocap_io::fk::Pose;
use mocap_io::{Clip, ClipError, Skeleton};
use serde::{Deserialize, Serialize};

/// Left/right joint pairs and the constant corrections of a skeleton.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MirrorMap {
    /// `partner[j]`: the joint on the other side (or `j` itself).
    pub partner: Vec<usize>,
    /// `end_site_partner[e]`: the end site on the other side (or `e`).
    pub end_site_partner: Vec<usize>,
    /// Per joint, the rotation `C_j` (see the module docs).
    correction: Vec<DQuat>,
}

/// Replaces one side word of a name by the other, keeping its case.
pub(crate) fn mirror_name(name: &str) -> Option<String> {
    let words = mocap_io::feet::name_words(name);
    let pairs = [
        ("left", "right"),
        ("right", "left"),
        ("l", "r"),
        ("r", "l"),
        ("lt", "rt"),
        ("rt", "lt"),
        ("lft", "rgt"),
        ("rgt", "lft"),
    ];
    // Find the side word's place in the original string: scan candidates of
    // the same length, case-insensitively, at word boundaries.
    for (from, to) in pairs {
        if !words.iter().any(|w| w == from) {
            continue;
        }
        let lower: Vec<char> = name.chars().collect();
        let n = from.len();
        for start in 0..lower.len().saturating_sub(n - 1) {
            let cand: String = lower[start..start + n].iter().collect();
            if !cand.eq_ignore_ascii_case(from) {
                continue;
            }
            // Word boundaries as mocap_io::feet::name_words defines them.
            let mut rebuilt = String::new();
            rebuilt.extend(&lower[..start]);
            let replaced: String = cand
                .chars()
                .zip(to.chars().chain(std::iter::repeat(' ')))
                .map(|(c, t)| {
                    if c.is_uppercase() {
                        t.to_ascii_uppercase()
                    } else {
                        t
                    }
                })
                .collect();
            let replaced = if to.len() > n {
                // e.g. "left" → "right": extend with the rest of `to` in the case of the last char.
                let last_upper = cand.chars().last().is_some_and(char::is_uppercase);
                let extra: String = to[n..]
                    .chars()
                    .map(|t| {
                        if last_upper {
                            t.to_ascii_uppercase()
                        } else {
                            t
                        }
                    })
                    .collect();
                format!("{replaced}{extra}")
            } else {
                replaced.chars().take(to.len()).collect()
            };
            rebuilt.push_str(&replaced);
            rebuilt.extend(&lower[start + n..]);
            let new_words = mocap_io::feet::name_words(&rebuilt);
            let expected: Vec<String> = words
                .iter()
                .map(|w| if w == from { to.to_owned() } else { w.clone() })
                .collect();
            if new_words == expected {
                return Some(rebuilt);
            }
        }
    }
    None
}

/// Why a skeleton cannot be mirrored.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MirrorError {
    /// A joint names a side (the first name) but the skeleton has no joint
    /// of the mirrored name (the second).
    #[error("joint `{0}` names a side but its mirror `{1}` is not in the skeleton")]
    MissingPartner(String, String),
    /// Two partner joints have different numbers of children.
    #[error("joints `{a}` and `{b}` are partners but have different numbers of children")]
    ChildMismatch {
        /// One joint's name.
        a: String,
        /// Its partner's name.
        b: String,
    },
    /// The mirrored poses do not make a valid clip.
    #[error(transparent)]
    Clip(#[from] ClipError),
}

/// Reflection across x = 0.
fn reflect(v: DVec3) -> DVec3 {
    DVec3::new(-v.x, v.y, v.z)
}

/// `M R M` for a rotation `R` and the reflection `M` across x = 0.
fn reflect_rotation(q: DQuat) -> DQuat {
    DQuat::from_xyzw(q.x, -q.y, -q.z, q.w)
}

/// An orthonormal frame from one or two vectors (columns: a, a×b, a×(a×b)).
fn frame(a: DVec3, b: Option<DVec3>) -> Option<DMat3> {
    let a = a.try_normalize()?;
    let helper = b
        .and_then(|b| a.cross(b).try_normalize())
        .or_else(|| a.any_orthonormal_vector().into())?;
    Some(DMat3::from_cols(a, helper, a.cross(helper)))
}

impl MirrorMap {
    /// Pairs joints by name and computes the corrections.
    pub fn new(s: &Skeleton) -> Result<MirrorMap, MirrorError> {
        let joints = s.joints();
        let mut partner = Vec::with_capacity(joints.len());
        for j in joints {
            match mirror_name(&j.name) {
                Some(other) => {
                    let p = s
                        .find(&other)
                        .ok_or_else(|| MirrorError::MissingPartner(j.name.clone(), other))?;
                    partner.push(p);
                }
                None => partner.push(partner.len()),
            }
        }
        // End sites pair by their parents' partners (first with first, …).
        let mut end_site_partner = vec![0; s.end_sites().len()];
        for (e, site) in s.end_sites().iter().enumerate() {
            let k = s
                .end_sites_of(site.parent)
                .position(|x| x == e)
                .unwrap_or(0);
            let other: Vec<usize> = s.end_sites_of(partner[site.parent]).collect();
            end_site_partner[e] = other.get(k).copied().unwrap_or(e);
        }
        // Child offset vectors of each joint, in a partner-consistent order:
        // each child c of j is matched with the child m(c) of m(j).
        let children = |j: usize| -> Vec<(DVec3, DVec3)> {
            let mut v: Vec<(DVec3, DVec3)> = s
                .children(j)
                .map(|c| (joints[partner[c]].offset, reflect(joints[c].offset)))
                .collect();
            v.extend(s.end_sites_of(j).map(|e| {
                (
                    s.end_sites()[end_site_partner[e]].offset,
                    reflect(s.end_sites()[e].offset),
                )
            }));
            v
        };
        let mut correction = Vec::with_capacity(joints.len());
        for (j, joint) in joints.iter().enumerate() {
            let pairs = children(j);
            let m = partner[j];
            if s.children(m).count() != s.children(j).count() {
                return Err(MirrorError::ChildMismatch {
                    a: joint.name.clone(),
                    b: joints[m].name.clone(),
                });
            }
            // C_j maps partner offsets (src) to reflected own offsets (dst),
            // built from the same children for both frames.
            let idx_first = pairs.iter().position(|(a, _)| a.length() > 1e-9);
            let c = match idx_first {
                None => DQuat::IDENTITY,
                Some(i) => {
                    let (a_src, a_dst) = pairs[i];
                    let second = pairs.iter().find(|(v, _)| {
                        a_src.cross(*v).length() > 1e-6 * a_src.length() * v.length()
                    });
                    match second {
                        Some(&(b_src, b_dst)) => {
                            match (frame(a_src, Some(b_src)), frame(a_dst, Some(b_dst))) {
                                (Some(fs), Some(fd)) => {
                                    DQuat::from_mat3(&(fd * fs.transpose())).normalize()
                                }
                                _ => DQuat::IDENTITY,
                            }
                        }
                        None => DQuat::from_rotation_arc(
                            a_src.normalize(),
                            a_dst.try_normalize().unwrap_or(a_src.normalize()),
                        ),
                    }
                }
            };
            correction.push(c);
        }
        Ok(MirrorMap {
            partner,
            end_site_partner,
            correction,
        })
    }

    /// The largest bone-length difference between partner joints, in the
    /// skeleton's units.
    pub fn asymmetry(&self, s: &Skeleton) -> f64 {
        s.joints()
            .iter()
            .enumerate()
            .map(|(j, joint)| {
                (joint.offset.length() - s.joints()[self.partner[j]].offset.length()).abs()
            })
            .fold(0.0, f64::max)
    }

    /// The mirrored clip (same skeleton, same frame count and time).
    pub fn mirror_clip(&self, clip: &Clip) -> Result<Clip, MirrorError> {
        let s = clip.skeleton();
        let n = s.joint_count();
        let frames = clip.frame_count();
        let mut pose = Pose::for_skeleton(s);
        let mut translations = Vec::with_capacity(frames * n);
        let mut rotations = Vec::with_capacity(frames * n);
        let mut world_pos = vec![DVec3::ZERO; n];
        let mut world_rot = vec![DQuat::IDENTITY; n];
        for f in 0..frames {
            pose.compute(clip, f);
            for j in 0..n {
                let m = self.partner[j];
                world_pos[m] = reflect(pose.positions[j]);
                world_rot[m] =
                    (reflect_rotation(pose.rotations[j]) * self.correction[j]).normalize();
            }
            for (j, joint) in s.joints().iter().enumerate() {
                match joint.parent {
                    None => {
                        translations.push(world_pos[j]);
                        rotations.push(world_rot[j]);
                    }
                    Some(p) => {
                        let inv = world_rot[p].inverse();
                        let t = inv * (world_pos[j] - world_pos[p]);
                        // A joint without position channels keeps its rest
                        // offset: the mirrored clip must be writable with the
                        // same skeleton. Where partner bones differ in length
                        // (CMU subjects), the mirrored joints are off the exact
                        // reflection by that difference. Animated translations
                        // keep their exact values; constant ones their offset.
                        let t = if !joint.has_position_channels()
                            || (t - joint.offset).length() < 1e-9 * (1.0 + joint.offset.length())
                        {
                            joint.offset
                        } else {
                            t
                        };
                        translations.push(t);
                        rotations.push((inv * world_rot[j]).normalize());
                    }
                }
            }
        }
        Ok(Clip::from_poses(
            s.clone(),
            clip.frame_time(),
            frames,
            translations,
            rotations,
        )?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn side_words_swap_and_keep_case() {
        assert_eq!(mirror_name("LeftFoot").as_deref(), Some("RightFoot"));
        assert_eq!(mirror_name("Foot_L").as_deref(), Some("Foot_R"));
        assert_eq!(mirror_name("right_ankle").as_deref(), Some("left_ankle"));
        assert_eq!(mirror_name("LHipJoint").as_deref(), Some("RHipJoint"));
        assert_eq!(
            mirror_name("mixamorig:RightToeBase").as_deref(),
            Some("mixamorig:LeftToeBase")
        );
        assert_eq!(
            mirror_name("RightFingerBase").as_deref(),
            Some("LeftFingerBase")
        );
        assert_eq!(mirror_name("Hips"), None);
        assert_eq!(mirror_name("LowerBack"), None);
    }
}
