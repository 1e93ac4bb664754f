//! Forward kinematics: world positions and rotations of every joint and end site.
//!
//! World transform of joint j: `W_j = W_parent · T(t_j) · R(q_j)` with `t_j`
//! and `q_j` the clip's local translation and rotation, so a joint's world
//! position is `p_parent + r_parent · t_j` and its world rotation
//! `r_parent · q_j`. An end site sits at `p_joint + r_joint · offset`. The
//! root's parent is the identity (world space of the file: its units, its axes).

use crate::clip::Clip;
use crate::skeleton::Skeleton;
use glam::{DQuat, DVec3};

/// World-space pose of one frame. Reuse one value across frames: [`Pose::compute`]
/// does not allocate once the buffers have the skeleton's size.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Pose {
    /// World position of each joint.
    pub positions: Vec<DVec3>,
    /// World rotation of each joint.
    pub rotations: Vec<DQuat>,
    /// World position of each end site.
    pub end_sites: Vec<DVec3>,
}

impl Pose {
    /// An empty pose sized for `skeleton`.
    pub fn for_skeleton(skeleton: &Skeleton) -> Pose {
        Pose {
            positions: vec![DVec3::ZERO; skeleton.joint_count()],
            rotations: vec![DQuat::IDENTITY; skeleton.joint_count()],
            end_sites: vec![DVec3::ZERO; skeleton.end_sites().len()],
        }
    }

    /// Computes the world pose of `frame` of `clip` into `self`.
    /// Panics if `frame >= clip.frame_count()`.
    pub fn compute(&mut self, clip: &Clip, frame: usize) {
        compute_local(
            clip.skeleton(),
            clip.frame_translations(frame),
            clip.frame_rotations(frame),
            self,
        );
    }
}

/// Forward kinematics of explicit local transforms (one per joint).
pub fn compute_local(
    skeleton: &Skeleton,
    translations: &[DVec3],
    rotations: &[DQuat],
    out: &mut Pose,
) {
    let n = skeleton.joint_count();
    out.positions.resize(n, DVec3::ZERO);
    out.rotations.resize(n, DQuat::IDENTITY);
    out.end_sites
        .resize(skeleton.end_sites().len(), DVec3::ZERO);
    for (j, joint) in skeleton.joints().iter().enumerate() {
        let (t, q) = (translations[j], rotations[j]);
        match joint.parent {
            None => {
                out.positions[j] = t;
                out.rotations[j] = q;
            }
            Some(p) => {
                let (pp, pr) = (out.positions[p], out.rotations[p]);
                out.positions[j] = pp + pr * t;
                out.rotations[j] = (pr * q).normalize();
            }
        }
    }
    for (e, site) in skeleton.end_sites().iter().enumerate() {
        let p = site.parent;
        out.end_sites[e] = out.positions[p] + out.rotations[p] * site.offset;
    }
}

/// World positions of every joint (frame-major: `frame * joints + joint`) and
/// every end site (`frame * end_sites + site`) for a whole clip.
#[derive(Debug, Clone, PartialEq)]
pub struct ClipPositions {
    /// Joints per frame.
    pub joints: usize,
    /// End sites per frame.
    pub end_site_count: usize,
    /// World joint positions, `frame * joints + joint`.
    pub positions: Vec<DVec3>,
    /// World end-site positions, `frame * end_site_count + site`.
    pub end_sites: Vec<DVec3>,
}

impl ClipPositions {
    /// Runs forward kinematics on every frame of `clip`.
    pub fn compute(clip: &Clip) -> ClipPositions {
        let s = clip.skeleton();
        let mut pose = Pose::for_skeleton(s);
        let frames = clip.frame_count();
        let mut positions = Vec::with_capacity(frames * s.joint_count());
        let mut end_sites = Vec::with_capacity(frames * s.end_sites().len());
        for f in 0..frames {
            pose.compute(clip, f);
            positions.extend_from_slice(&pose.positions);
            end_sites.extend_from_slice(&pose.end_sites);
        }
        ClipPositions {
            joints: s.joint_count(),
            end_site_count: s.end_sites().len(),
            positions,
            end_sites,
        }
    }

    /// World position of `joint` at `frame`.
    pub fn joint(&self, frame: usize, joint: usize) -> DVec3 {
        self.positions[frame * self.joints + joint]
    }

    /// World position of end site `site` at `frame`.
    pub fn end_site(&self, frame: usize, site: usize) -> DVec3 {
        self.end_sites[frame * self.end_site_count + site]
    }

    /// Number of frames.
    pub fn frames(&self) -> usize {
        self.positions.len().checked_div(self.joints).unwrap_or(0)
    }

    /// The acceleration `|p(f+1) − 2p(f) + p(f−1)|` of `joint` at `frame`
    /// (length units per frame²); `None` unless `1 ≤ frame < frames − 1`.
    pub fn acceleration(&self, frame: usize, joint: usize) -> Option<f64> {
        if frame == 0 || frame + 1 >= self.frames() || joint >= self.joints {
            return None;
        }
        Some(
            (self.joint(frame + 1, joint) - 2.0 * self.joint(frame, joint)
                + self.joint(frame - 1, joint))
            .length(),
        )
    }

    /// The largest joint acceleration at `frame` (per frame², as
    /// [`ClipPositions::acceleration`]) with its joint (the first of equal
    /// ones); `None` where a frame has no neighbour on either side.
    pub fn peak_acceleration(&self, frame: usize) -> Option<(f64, usize)> {
        let mut best: Option<(f64, usize)> = None;
        for j in 0..self.joints {
            let a = self.acceleration(frame, j)?;
            if best.is_none_or(|(b, _)| a > b) {
                best = Some((a, j));
            }
        }
        best
    }

    /// [`ClipPositions::peak_acceleration`] of every frame that has both
    /// neighbours (frames 1 to `frames − 2`), in order.
    pub fn peak_accelerations(&self) -> Vec<f64> {
        (1..self.frames().saturating_sub(1))
            .filter_map(|f| self.peak_acceleration(f))
            .map(|(a, _)| a)
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::skeleton::{Channel, EndSite, Joint};
    use glam::{DMat4, DVec4};
    use proptest::prelude::*;

    fn chain(offsets: &[DVec3]) -> Skeleton {
        let joints = offsets
            .iter()
            .enumerate()
            .map(|(i, &o)| Joint {
                name: format!("j{i}"),
                parent: i.checked_sub(1),
                offset: o,
                channels: vec![Channel::Zrotation, Channel::Xrotation, Channel::Yrotation],
            })
            .collect();
        Skeleton::new(
            joints,
            vec![EndSite {
                parent: offsets.len() - 1,
                offset: DVec3::new(0.0, 1.0, 0.0),
            }],
        )
        .unwrap()
    }

    #[test]
    fn accelerations_are_second_differences_and_need_both_neighbours() {
        // Two joints over four frames: joint 0 at rest, joint 1 along x².
        let positions = (0..4)
            .flat_map(|f| [DVec3::ZERO, DVec3::new((f * f) as f64, 0.0, 0.0)])
            .collect();
        let p = ClipPositions {
            joints: 2,
            end_site_count: 0,
            positions,
            end_sites: vec![],
        };
        assert_eq!(p.acceleration(1, 0), Some(0.0));
        assert_eq!(p.acceleration(2, 1), Some(2.0));
        assert_eq!(p.peak_acceleration(1), Some((2.0, 1)));
        assert_eq!(p.peak_accelerations(), [2.0, 2.0]);
        for f in [0, 3, 4] {
            assert_eq!(p.acceleration(f, 1), None, "frame {f}");
            assert_eq!(p.peak_acceleration(f), None, "frame {f}");
        }
        assert_eq!(p.acceleration(1, 2), None, "joint out of range");
    }

    proptest! {
        #[test]
        fn fk_of_random_chain_equals_matrix_product(
            raw in proptest::collection::vec(
                ((-50.0f64..50.0, -50.0f64..50.0, -50.0f64..50.0),
                 (-1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0, 0.1f64..1.0)),
                1..12),
            root in (-100.0f64..100.0, -100.0f64..100.0, -100.0f64..100.0),
        ) {
            let offsets: Vec<DVec3> = raw.iter().map(|((x, y, z), _)| DVec3::new(*x, *y, *z)).collect();
            let rotations: Vec<DQuat> = raw.iter().map(|(_, (x, y, z, w))| DQuat::from_xyzw(*x, *y, *z, *w).normalize()).collect();
            let s = chain(&offsets);
            let mut translations = offsets.clone();
            translations[0] = DVec3::new(root.0, root.1, root.2);
            let mut pose = Pose::default();
            compute_local(&s, &translations, &rotations, &mut pose);
            let mut m = DMat4::IDENTITY;
            for j in 0..offsets.len() {
                m = m * DMat4::from_translation(translations[j]) * DMat4::from_quat(rotations[j]);
                let expected = m * DVec4::new(0.0, 0.0, 0.0, 1.0);
                prop_assert!((pose.positions[j] - expected.truncate()).length() < 1e-9);
            }
            let tip = m * DVec4::new(0.0, 1.0, 0.0, 1.0);
            prop_assert!((pose.end_sites[0] - tip.truncate()).length() < 1e-9);
        }
    }
}
