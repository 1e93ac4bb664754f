//! The legs of a skeleton: hip–knee–ankle chains, their sole points and
//! knee hinge axes, and the world poses of a clip.

use glam::{DQuat, DVec3};
use mocap_io::fk::compute_local;
use mocap_io::{Clip, FootJoints, Pose, Side, Skeleton, ToePoint};

/// Why a skeleton's legs cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LegError {
    /// An ankle or toe joint index beyond the skeleton's joints.
    #[error("{what} is joint {index}, but the skeleton has {joints} joints")]
    UnknownJoint {
        /// Which point, e.g. `"the left ankle"`.
        what: String,
        /// The index given.
        index: usize,
        /// The skeleton's joint count.
        joints: usize,
    },
    /// A toe End Site index beyond the skeleton's End Sites.
    #[error("{what} is End Site {index}, but the skeleton has {sites} End Sites")]
    UnknownEndSite {
        /// Which point, e.g. `"the left toe"`.
        what: String,
        /// The index given.
        index: usize,
        /// The skeleton's End Site count.
        sites: usize,
    },
    /// The ankle has no parent (knee) or the knee has no parent (hip).
    #[error("ankle `{ankle}` needs a knee (its parent) and a hip (the knee's parent)")]
    NoLeg {
        /// The ankle's name.
        ankle: String,
    },
    /// The toe point is the ankle itself or not below it.
    #[error("the toe point of ankle `{ankle}` is not below it")]
    ToeNotBelowAnkle {
        /// The ankle's name.
        ankle: String,
    },
    /// A hip, knee or ankle of one leg is the other ankle or above it.
    #[error("the left and right legs share joint `{joint}`")]
    SharedJoint {
        /// The shared joint's name.
        joint: String,
    },
    /// A knee that never bends in the clip, with no hip line to give the
    /// body's facing.
    #[error(
        "cannot tell which way the {side:?} knee bends: it never bends in the clip and the hips give no facing"
    )]
    UnknownKneeDirection {
        /// The leg.
        side: Side,
    },
}

/// One leg: a direct hip → knee → ankle chain and the points of its foot.
#[derive(Debug, Clone, PartialEq)]
pub struct LegChain {
    /// Which leg.
    pub side: Side,
    /// The thigh's root joint (start of the IK chain).
    pub hip: usize,
    /// The knee (the ankle's parent).
    pub knee: usize,
    /// The ankle.
    pub ankle: usize,
    /// The toe point that gives the foot's heading.
    pub toe: ToePoint,
    /// Joints below the ankle that count as sole points (the toe joint).
    pub sole_joints: Vec<usize>,
    /// End Sites below the ankle (sole points).
    pub sole_sites: Vec<usize>,
    /// The knee's hinge axis in the knee's local space (unit): the direction
    /// of (hip → knee) × (knee → ankle) when the knee bends.
    pub hinge_axis: DVec3,
    /// The heel, a sole point in the ankle's local space: straight below
    /// the ankle, at the height of the foot's other sole points, where the
    /// foot stands flat ([`Legs::estimate_heels`], what the cleanup does
    /// when it settles feet onto the ground). Without it, a foot with no
    /// heel joint, pitched up at its heel strike, has its ankle as its
    /// lowest sole point. `None` until estimated, or when the ankle is not
    /// above the other sole points.
    pub heel: Option<DVec3>,
}

/// Both legs.
#[derive(Debug, Clone, PartialEq)]
pub struct Legs {
    /// The left leg.
    pub left: LegChain,
    /// The right leg.
    pub right: LegChain,
}

/// World positions and rotations of joints and End Sites of every frame
/// (frame-major): all of them ([`WorldPoses::compute`]) or a chosen few
/// ([`WorldPoses::compute_for`], what the cleanup uses: it needs the legs
/// only, and the whole skeleton's poses of a long clip are megabytes).
#[derive(Debug, Clone, PartialEq)]
pub struct WorldPoses {
    frames: usize,
    /// Slot of each joint in a frame's block, `usize::MAX` when not kept.
    joint_slot: Vec<usize>,
    site_slot: Vec<usize>,
    joints_kept: usize,
    sites_kept: usize,
    positions: Vec<DVec3>,
    rotations: Vec<DQuat>,
    end_sites: Vec<DVec3>,
}

impl WorldPoses {
    /// Forward kinematics of every frame, every joint and End Site.
    pub fn compute(clip: &Clip) -> WorldPoses {
        let s = clip.skeleton();
        let joints: Vec<usize> = (0..s.joint_count()).collect();
        let sites: Vec<usize> = (0..s.end_sites().len()).collect();
        WorldPoses::compute_for(clip, &joints, &sites)
    }

    /// Forward kinematics of every frame, keeping only `joints` and End
    /// Sites `sites` (indices out of range are ignored).
    pub fn compute_for(clip: &Clip, joints: &[usize], sites: &[usize]) -> WorldPoses {
        let s = clip.skeleton();
        let frames = clip.frame_count();
        let mut joint_slot = vec![usize::MAX; s.joint_count()];
        let mut kept = Vec::new();
        for &j in joints {
            if j < joint_slot.len() && joint_slot[j] == usize::MAX {
                joint_slot[j] = kept.len();
                kept.push(j);
            }
        }
        let mut site_slot = vec![usize::MAX; s.end_sites().len()];
        let mut kept_sites = Vec::new();
        for &e in sites {
            if e < site_slot.len() && site_slot[e] == usize::MAX {
                site_slot[e] = kept_sites.len();
                kept_sites.push(e);
            }
        }
        let mut pose = Pose::for_skeleton(s);
        let mut out = WorldPoses {
            frames,
            joint_slot,
            site_slot,
            joints_kept: kept.len(),
            sites_kept: kept_sites.len(),
            positions: Vec::with_capacity(frames * kept.len()),
            rotations: Vec::with_capacity(frames * kept.len()),
            end_sites: Vec::with_capacity(frames * kept_sites.len()),
        };
        for f in 0..frames {
            compute_local(
                s,
                clip.frame_translations(f),
                clip.frame_rotations(f),
                &mut pose,
            );
            out.positions
                .extend(kept.iter().map(|&j| pose.positions[j]));
            out.rotations
                .extend(kept.iter().map(|&j| pose.rotations[j]));
            out.end_sites
                .extend(kept_sites.iter().map(|&e| pose.end_sites[e]));
        }
        out
    }

    /// Number of frames.
    pub(crate) fn frames(&self) -> usize {
        self.frames
    }

    /// World position of `joint` at `frame`. Panics when the frame is out of
    /// range or the joint was not kept (like indexing).
    pub fn position(&self, frame: usize, joint: usize) -> DVec3 {
        self.positions[frame * self.joints_kept + self.joint_slot[joint]]
    }

    /// World rotation of `joint` at `frame` (panics like [`WorldPoses::position`]).
    pub fn rotation(&self, frame: usize, joint: usize) -> DQuat {
        self.rotations[frame * self.joints_kept + self.joint_slot[joint]]
    }

    /// World position of End Site `site` at `frame` (panics like
    /// [`WorldPoses::position`]).
    pub(crate) fn end_site(&self, frame: usize, site: usize) -> DVec3 {
        self.end_sites[frame * self.sites_kept + self.site_slot[site]]
    }
}

impl LegChain {
    /// World position of the toe point at `frame`.
    pub fn toe_position(&self, poses: &WorldPoses, frame: usize) -> DVec3 {
        match self.toe {
            ToePoint::Joint(j) => poses.position(frame, j),
            ToePoint::EndSite(e) => poses.end_site(frame, e),
        }
    }

    /// The hip and every joint below it.
    pub fn joints(&self, skeleton: &Skeleton) -> Vec<usize> {
        (0..skeleton.joint_count())
            .filter(|&j| skeleton.is_ancestor(self.hip, j))
            .collect()
    }

    /// Height of the lowest sole point (ankle, heel, toe, joints and End
    /// Sites below the ankle) at `frame`.
    pub fn sole_height(&self, poses: &WorldPoses, frame: usize) -> f64 {
        let ankle = poses.position(frame, self.ankle);
        let mut h = ankle.y.min(self.toe_height(poses, frame));
        if let Some(heel) = self.heel {
            h = h.min((ankle + poses.rotation(frame, self.ankle) * heel).y);
        }
        h
    }

    /// Height of the lowest sole point below the ankle other than the
    /// heel: the toe, joints and End Sites below the ankle.
    fn toe_height(&self, poses: &WorldPoses, frame: usize) -> f64 {
        let mut h = self.toe_position(poses, frame).y;
        for &j in &self.sole_joints {
            h = h.min(poses.position(frame, j).y);
        }
        for &e in &self.sole_sites {
            h = h.min(poses.end_site(frame, e).y);
        }
        h
    }
}

fn joint_name(s: &Skeleton, j: usize) -> String {
    s.joint(j).map(|x| x.name.clone()).unwrap_or_default()
}

fn chain_of(s: &Skeleton, side: Side, ankle: usize, toe: ToePoint) -> Result<LegChain, LegError> {
    let joints = s.joint_count();
    let what = |name: &str| format!("the {side:?} {name}").to_lowercase();
    if ankle >= joints {
        return Err(LegError::UnknownJoint {
            what: what("ankle"),
            index: ankle,
            joints,
        });
    }
    let ankle_name = joint_name(s, ankle);
    match toe {
        ToePoint::Joint(t) if t >= joints => {
            return Err(LegError::UnknownJoint {
                what: what("toe"),
                index: t,
                joints,
            });
        }
        ToePoint::Joint(t) if t == ankle || !s.is_ancestor(ankle, t) => {
            return Err(LegError::ToeNotBelowAnkle { ankle: ankle_name });
        }
        ToePoint::EndSite(e) => match s.end_sites().get(e) {
            None => {
                return Err(LegError::UnknownEndSite {
                    what: what("toe"),
                    index: e,
                    sites: s.end_sites().len(),
                });
            }
            Some(site) if !s.is_ancestor(ankle, site.parent) => {
                return Err(LegError::ToeNotBelowAnkle { ankle: ankle_name });
            }
            Some(_) => {}
        },
        ToePoint::Joint(_) => {}
    }
    let knee = s.joint(ankle).and_then(|a| a.parent);
    let hip = knee.and_then(|k| s.joint(k)).and_then(|k| k.parent);
    let (Some(knee), Some(hip)) = (knee, hip) else {
        return Err(LegError::NoLeg { ankle: ankle_name });
    };
    let sole_joints = match toe {
        ToePoint::Joint(t) => vec![t],
        ToePoint::EndSite(_) => Vec::new(),
    };
    let sole_sites = (0..s.end_sites().len())
        .filter(|&e| s.is_ancestor(ankle, s.end_sites()[e].parent))
        .collect();
    Ok(LegChain {
        side,
        hip,
        knee,
        ankle,
        toe,
        sole_joints,
        sole_sites,
        hinge_axis: DVec3::ZERO,
        heel: None,
    })
}

/// How close to its lowest in a plant the toe counts as on the ground (m).
const TOE_GROUNDED_M: f64 = 0.005;

/// The heel of `leg` ([`LegChain::heel`]) from its `planted` frames
/// (ascending). In each plant (a run of consecutive frames), the frames
/// whose toe is on the ground (within [`TOE_GROUNDED_M`] of its lowest in
/// that plant) hold the foot flat or its heel up, so the ankle is lowest
/// above the toe where the heel is down too: that depth, the smallest over
/// the plants (a heel set too deep would sink a flat foot), set off
/// straight down at that frame and expressed in the ankle's frame.
fn heel_from_stance(
    leg: &LegChain,
    poses: &WorldPoses,
    planted: impl Iterator<Item = usize>,
) -> Option<DVec3> {
    let mut plants: Vec<Vec<usize>> = Vec::new();
    for f in planted {
        match plants.last_mut() {
            Some(p) if p.last().is_some_and(|&l| l + 1 == f) => p.push(f),
            _ => plants.push(vec![f]),
        }
    }
    let mut best: Option<(f64, usize)> = None;
    for plant in &plants {
        let ground = plant
            .iter()
            .map(|&f| leg.toe_height(poses, f))
            .fold(f64::INFINITY, f64::min);
        for &f in plant {
            let toe = leg.toe_height(poses, f);
            let depth = poses.position(f, leg.ankle).y - toe;
            if toe <= ground + TOE_GROUNDED_M && best.is_none_or(|(d, _)| depth < d) {
                best = Some((depth, f));
            }
        }
    }
    let (depth, f) = best?;
    (depth > 1e-4).then(|| poses.rotation(f, leg.ankle).inverse() * DVec3::new(0.0, -depth, 0.0))
}

/// The knee's hinge axis (knee-local) from the clip: the bend normal
/// (hip → knee) × (knee → ankle) in the knee's frame, summed over frames
/// (so strongly bent frames weigh most) and normalised.
fn hinge_from_bends(leg: &LegChain, poses: &WorldPoses) -> Option<DVec3> {
    let mut sum = DVec3::ZERO;
    let mut scale = 0.0;
    for f in 0..poses.frames() {
        let h = poses.position(f, leg.hip);
        let k = poses.position(f, leg.knee);
        let a = poses.position(f, leg.ankle);
        let (u, v) = (k - h, a - k);
        sum += poses.rotation(f, leg.knee).inverse() * u.cross(v);
        scale += u.length() * v.length();
    }
    // At least a mean bend of about 0.1° for the axis to mean anything.
    (sum.length() > 2e-3 * scale).then(|| sum.normalize())
}

impl Legs {
    /// The legs of `feet`, with hinge axes estimated from `clip`.
    pub fn from_clip(clip: &Clip, feet: &FootJoints) -> Result<Legs, LegError> {
        Ok(Legs::with_leg_poses(clip, feet)?.0)
    }

    /// Like [`Legs::from_clip`], and the clip's world poses of the joints
    /// and End Sites the legs read ([`Legs::joints_used`],
    /// [`Legs::sites_used`]), for callers that go on to use them.
    pub fn with_leg_poses(clip: &Clip, feet: &FootJoints) -> Result<(Legs, WorldPoses), LegError> {
        let mut legs = Legs::topology(clip.skeleton(), feet)?;
        let poses = WorldPoses::compute_for(clip, &legs.joints_used(), &legs.sites_used());
        legs.estimate_hinges(&poses)?;
        Ok((legs, poses))
    }

    /// Like [`Legs::from_clip`], with the clip's world poses already computed
    /// (at least [`Legs::joints_used`]).
    pub fn with_poses(
        s: &Skeleton,
        feet: &FootJoints,
        poses: &WorldPoses,
    ) -> Result<Legs, LegError> {
        let mut legs = Legs::topology(s, feet)?;
        legs.estimate_hinges(poses)?;
        Ok(legs)
    }

    /// The chains, sole points and toes of `feet` (hinge axes still zero).
    pub(crate) fn topology(s: &Skeleton, feet: &FootJoints) -> Result<Legs, LegError> {
        let left = chain_of(s, Side::Left, feet.left.ankle, feet.left.toe)?;
        let right = chain_of(s, Side::Right, feet.right.ankle, feet.right.toe)?;
        for (a, b) in [(&left, &right), (&right, &left)] {
            for j in [a.hip, a.knee, a.ankle] {
                if s.is_ancestor(j, b.ankle) {
                    return Err(LegError::SharedJoint {
                        joint: joint_name(s, j),
                    });
                }
            }
        }
        Ok(Legs { left, right })
    }

    /// Every joint the legs read: the root, hips, knees, ankles, toe and
    /// sole joints.
    pub fn joints_used(&self) -> Vec<usize> {
        let mut out = vec![0];
        for leg in [&self.left, &self.right] {
            out.extend([leg.hip, leg.knee, leg.ankle]);
            out.extend(&leg.sole_joints);
            if let ToePoint::Joint(j) = leg.toe {
                out.push(j);
            }
        }
        out
    }

    /// Every End Site the legs read (toe and sole points).
    pub fn sites_used(&self) -> Vec<usize> {
        let mut out = Vec::new();
        for leg in [&self.left, &self.right] {
            out.extend(&leg.sole_sites);
            if let ToePoint::EndSite(e) = leg.toe {
                out.push(e);
            }
        }
        out
    }

    /// Estimates both hinge axes from the clip's poses. Fallback when a knee
    /// never bends: the knee points along the body's facing (from the hip
    /// line, left hip − right hip, as step-db), so the bend normal is
    /// facing × down.
    pub(crate) fn estimate_hinges(&mut self, poses: &WorldPoses) -> Result<(), LegError> {
        let (left_hip, right_hip) = (self.left.hip, self.right.hip);
        let facing = |f: usize| {
            let mut lateral = poses.position(f, left_hip) - poses.position(f, right_hip);
            lateral.y = 0.0;
            lateral.cross(DVec3::Y).try_normalize()
        };
        for leg in [&mut self.left, &mut self.right] {
            leg.hinge_axis = match hinge_from_bends(leg, poses) {
                Some(axis) => axis,
                None => {
                    let forward = (poses.frames() > 0)
                        .then(|| facing(0))
                        .flatten()
                        .ok_or(LegError::UnknownKneeDirection { side: leg.side })?;
                    let world = forward.cross(DVec3::NEG_Y);
                    (poses.rotation(0, leg.knee).inverse() * world).normalize()
                }
            };
        }
        Ok(())
    }

    /// Estimates both heels ([`LegChain::heel`]) from the frames
    /// `planted(side, frame)` holds a foot planted (the cleanup, with
    /// [`crate::PlantHeight::OnGround`]: its constraints' frames).
    pub fn estimate_heels(&mut self, poses: &WorldPoses, planted: impl Fn(Side, usize) -> bool) {
        for leg in [&mut self.left, &mut self.right] {
            let side = leg.side;
            let frames = (0..poses.frames()).filter(|&f| planted(side, f));
            leg.heel = heel_from_stance(leg, poses, frames);
        }
    }

    /// The leg of one side.
    pub fn side(&self, side: Side) -> &LegChain {
        match side {
            Side::Left => &self.left,
            Side::Right => &self.right,
        }
    }
}
