//! Skeleton: joints in file order, their rest offsets, channel layouts and end sites.

use glam::DVec3;
use serde::{Deserialize, Serialize};
use std::fmt;

/// One BVH channel. Position channels are in the file's length unit, rotation
/// channels in degrees.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Channel {
    /// Translation along X.
    Xposition,
    /// Translation along Y.
    Yposition,
    /// Translation along Z.
    Zposition,
    /// Rotation about X.
    Xrotation,
    /// Rotation about Y.
    Yrotation,
    /// Rotation about Z.
    Zrotation,
}

/// A coordinate axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Axis {
    /// The X axis.
    X,
    /// The Y axis.
    Y,
    /// The Z axis.
    Z,
}

impl Axis {
    /// Index of the axis in a vector (X = 0, Y = 1, Z = 2).
    pub fn index(self) -> usize {
        match self {
            Axis::X => 0,
            Axis::Y => 1,
            Axis::Z => 2,
        }
    }

    /// The unit vector of the axis.
    pub(crate) fn unit(self) -> DVec3 {
        match self {
            Axis::X => DVec3::X,
            Axis::Y => DVec3::Y,
            Axis::Z => DVec3::Z,
        }
    }

    /// All three axes in X, Y, Z order.
    pub(crate) const ALL: [Axis; 3] = [Axis::X, Axis::Y, Axis::Z];
}

impl fmt::Display for Axis {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Axis::X => "X",
            Axis::Y => "Y",
            Axis::Z => "Z",
        })
    }
}

impl Channel {
    /// Parses a channel name case-insensitively (`Xposition`, `zrotation`, …).
    pub(crate) fn parse(word: &str) -> Option<Channel> {
        const NAMES: [(&str, Channel); 6] = [
            ("xposition", Channel::Xposition),
            ("yposition", Channel::Yposition),
            ("zposition", Channel::Zposition),
            ("xrotation", Channel::Xrotation),
            ("yrotation", Channel::Yrotation),
            ("zrotation", Channel::Zrotation),
        ];
        NAMES
            .iter()
            .find(|(name, _)| name.eq_ignore_ascii_case(word))
            .map(|&(_, c)| c)
    }

    /// The channel's name as written in BVH files.
    pub(crate) fn name(self) -> &'static str {
        match self {
            Channel::Xposition => "Xposition",
            Channel::Yposition => "Yposition",
            Channel::Zposition => "Zposition",
            Channel::Xrotation => "Xrotation",
            Channel::Yrotation => "Yrotation",
            Channel::Zrotation => "Zrotation",
        }
    }

    /// True for the three rotation channels.
    pub fn is_rotation(self) -> bool {
        matches!(
            self,
            Channel::Xrotation | Channel::Yrotation | Channel::Zrotation
        )
    }

    /// The axis the channel acts along.
    pub fn axis(self) -> Axis {
        match self {
            Channel::Xposition | Channel::Xrotation => Axis::X,
            Channel::Yposition | Channel::Yrotation => Axis::Y,
            Channel::Zposition | Channel::Zrotation => Axis::Z,
        }
    }

    /// The rotation channel about `axis`.
    pub(crate) fn rotation(axis: Axis) -> Channel {
        match axis {
            Axis::X => Channel::Xrotation,
            Axis::Y => Channel::Yrotation,
            Axis::Z => Channel::Zrotation,
        }
    }
}

impl fmt::Display for Channel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// One joint of a skeleton.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Joint {
    /// The name exactly as in the file (every character up to the end of the line).
    pub name: String,
    /// Index of the parent joint; `None` only for the root (joint 0).
    pub parent: Option<usize>,
    /// Rest offset from the parent joint, in the file's length unit.
    pub offset: DVec3,
    /// The channel layout in file order.
    pub channels: Vec<Channel>,
}

impl Joint {
    /// True when the joint has at least one position channel.
    pub fn has_position_channels(&self) -> bool {
        self.channels.iter().any(|c| !c.is_rotation())
    }

    /// The rotation axes in the order listed (the intrinsic rotation order).
    pub fn rotation_order(&self) -> impl Iterator<Item = Axis> + '_ {
        self.channels
            .iter()
            .filter(|c| c.is_rotation())
            .map(|c| c.axis())
    }
}

/// An `End Site`: a leaf point attached to a joint, with no channels.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EndSite {
    /// The joint the end site hangs from.
    pub parent: usize,
    /// Offset from that joint, in the file's length unit.
    pub offset: DVec3,
}

/// A skeleton as stored in a BVH hierarchy.
///
/// Invariants (checked by [`Skeleton::new`]): joint 0 is the only root; every
/// other joint's parent comes before it, so a single forward sweep visits
/// parents before children; joints are in depth-first pre-order (the order a
/// BVH file lists them, so index order is file order); end sites name an existing joint; no joint lists a
/// channel twice; names are writable (non-empty, one line, no surrounding
/// whitespace, neither `{` nor ending in whitespace and `{`); end sites are
/// sorted by parent.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Skeleton {
    joints: Vec<Joint>,
    end_sites: Vec<EndSite>,
    /// `channel_start[j]` is the index of joint j's first value in a frame.
    #[serde(skip)]
    channel_start: Vec<usize>,
    #[serde(skip)]
    channel_count: usize,
}

/// Why a list of joints is not a valid skeleton.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SkeletonError {
    /// The joint list is empty.
    #[error("the skeleton has no joints")]
    Empty,
    /// Joint 0 (named here) has a parent.
    #[error("joint 0 (`{0}`) must be the root and have no parent")]
    RootHasParent(String),
    /// A joint after joint 0 has no parent.
    #[error("joint {index} (`{name}`) has no parent: only joint 0 may be a root")]
    SecondRoot {
        /// The joint's index.
        index: usize,
        /// The joint's name.
        name: String,
    },
    /// A joint's parent index is not smaller than its own.
    #[error("joint {index} (`{name}`) names parent {parent}, which does not come before it")]
    BadParent {
        /// The joint's index.
        index: usize,
        /// The joint's name.
        name: String,
        /// The parent index it names.
        parent: usize,
    },
    /// An end site's parent index is not a joint.
    #[error("end site {index} hangs from joint {parent}, which does not exist")]
    BadEndSite {
        /// The end site's index.
        index: usize,
        /// The parent index it names.
        parent: usize,
    },
    /// A joint lists a channel twice.
    #[error("joint `{name}` lists channel {channel} twice")]
    DuplicateChannel {
        /// The joint's name.
        name: String,
        /// The repeated channel.
        channel: Channel,
    },
    /// A joint's or end site's offset has a NaN or infinite component.
    #[error("joint `{name}` has a non-finite offset")]
    NonFiniteOffset {
        /// The joint's name, or `End Site of <joint>`.
        name: String,
    },
    /// A joint name (given here) that a BVH file cannot hold unchanged.
    #[error(
        "joint name `{0}` cannot be written to a BVH file (empty, a line break, surrounding spaces, or ending in ` {{`)"
    )]
    BadName(String),
    /// A joint whose parent is neither the previous joint nor one of its
    /// ancestors, so the list is not depth-first pre-order.
    #[error(
        "joint {index} (`{name}`) is out of depth-first order: its parent must be the joint before it or one of that joint's ancestors"
    )]
    NotDepthFirst {
        /// The joint's index.
        index: usize,
        /// The joint's name.
        name: String,
    },
}

/// True when a BVH reader gives back exactly this name: non-empty, one line,
/// no surrounding whitespace, and not ending in a `{` that a reader would
/// take for the block's opening brace.
pub(crate) fn is_writable_name(name: &str) -> bool {
    let brace_at_end = name == "{"
        || name
            .strip_suffix('{')
            .is_some_and(|rest| rest.ends_with(char::is_whitespace));
    !name.is_empty() && name.trim() == name && !name.contains(['\n', '\r']) && !brace_at_end
}

fn is_ancestor_in(joints: &[Joint], ancestor: usize, joint: usize) -> bool {
    let mut cur = Some(joint);
    while let Some(j) = cur {
        if j == ancestor {
            return true;
        }
        cur = joints.get(j).and_then(|x| x.parent);
    }
    false
}

impl Skeleton {
    /// Builds a skeleton, checking its invariants.
    pub fn new(joints: Vec<Joint>, end_sites: Vec<EndSite>) -> Result<Skeleton, SkeletonError> {
        let first = joints.first().ok_or(SkeletonError::Empty)?;
        if first.parent.is_some() {
            return Err(SkeletonError::RootHasParent(first.name.clone()));
        }
        for (index, joint) in joints.iter().enumerate() {
            if !is_writable_name(&joint.name) {
                return Err(SkeletonError::BadName(joint.name.clone()));
            }
            if !joint.offset.is_finite() {
                return Err(SkeletonError::NonFiniteOffset {
                    name: joint.name.clone(),
                });
            }
            if index > 0 {
                match joint.parent {
                    None => {
                        return Err(SkeletonError::SecondRoot {
                            index,
                            name: joint.name.clone(),
                        });
                    }
                    Some(parent) if parent >= index => {
                        return Err(SkeletonError::BadParent {
                            index,
                            name: joint.name.clone(),
                            parent,
                        });
                    }
                    Some(parent) => {
                        if !is_ancestor_in(&joints, parent, index - 1) {
                            return Err(SkeletonError::NotDepthFirst {
                                index,
                                name: joint.name.clone(),
                            });
                        }
                    }
                }
            }
            for (k, c) in joint.channels.iter().enumerate() {
                if joint.channels[..k].contains(c) {
                    return Err(SkeletonError::DuplicateChannel {
                        name: joint.name.clone(),
                        channel: *c,
                    });
                }
            }
        }
        for (index, site) in end_sites.iter().enumerate() {
            if site.parent >= joints.len() {
                return Err(SkeletonError::BadEndSite {
                    index,
                    parent: site.parent,
                });
            }
            if !site.offset.is_finite() {
                return Err(SkeletonError::NonFiniteOffset {
                    name: format!("End Site of {}", joints[site.parent].name),
                });
            }
        }
        // Canonical order: by parent joint (stable), which is the order the
        // writer emits them in (each joint's End Sites right after its CHANNELS).
        let mut end_sites = end_sites;
        end_sites.sort_by_key(|s| s.parent);
        let mut skeleton = Skeleton {
            joints,
            end_sites,
            channel_start: Vec::new(),
            channel_count: 0,
        };
        skeleton.index_channels();
        Ok(skeleton)
    }

    fn index_channels(&mut self) {
        self.channel_start.clear();
        let mut next = 0;
        for joint in &self.joints {
            self.channel_start.push(next);
            next += joint.channels.len();
        }
        self.channel_count = next;
    }

    /// Rebuilds the derived channel index after deserialisation.
    pub fn revalidate(self) -> Result<Skeleton, SkeletonError> {
        Skeleton::new(self.joints, self.end_sites)
    }

    /// All joints in file order (parents before children).
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }

    /// One joint.
    pub fn joint(&self, index: usize) -> Option<&Joint> {
        self.joints.get(index)
    }

    /// Number of joints (end sites not counted).
    pub fn joint_count(&self) -> usize {
        self.joints.len()
    }

    /// All end sites in file order.
    pub fn end_sites(&self) -> &[EndSite] {
        &self.end_sites
    }

    /// Number of values in one frame of motion.
    pub fn channel_count(&self) -> usize {
        self.channel_count
    }

    /// Index of joint `joint`'s first value within a frame.
    pub fn channel_start(&self, joint: usize) -> usize {
        self.channel_start.get(joint).copied().unwrap_or(0)
    }

    /// Index of the first joint with exactly this name.
    pub fn find(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }

    /// Indices of the children of `joint`.
    pub fn children(&self, joint: usize) -> impl Iterator<Item = usize> + '_ {
        self.joints
            .iter()
            .enumerate()
            .filter(move |(_, j)| j.parent == Some(joint))
            .map(|(i, _)| i)
    }

    /// Indices of the end sites hanging from `joint`.
    pub fn end_sites_of(&self, joint: usize) -> impl Iterator<Item = usize> + '_ {
        self.end_sites
            .iter()
            .enumerate()
            .filter(move |(_, s)| s.parent == joint)
            .map(|(i, _)| i)
    }

    /// Depth of a joint (the root has depth 0).
    pub(crate) fn depth(&self, joint: usize) -> usize {
        let mut depth = 0;
        let mut cur = self.joints.get(joint).and_then(|j| j.parent);
        while let Some(p) = cur {
            depth += 1;
            cur = self.joints[p].parent;
        }
        depth
    }

    /// True when `ancestor` is `joint` or one of its ancestors.
    pub fn is_ancestor(&self, ancestor: usize, joint: usize) -> bool {
        is_ancestor_in(&self.joints, ancestor, joint)
    }

    /// Multiplies every offset by `factor` (used for unit conversion).
    pub(crate) fn scale_offsets(&mut self, factor: f64) {
        for j in &mut self.joints {
            j.offset *= factor;
        }
        for s in &mut self.end_sites {
            s.offset *= factor;
        }
    }

    /// The layout the writer emits: every joint that rotates gets all three
    /// rotation channels (the ones listed keep their order; missing axes are
    /// appended), as Blender's importer requires. Joints without rotation
    /// channels keep their layout.
    pub fn writer_layout(&self) -> Skeleton {
        let mut joints = self.joints.clone();
        for j in &mut joints {
            let rotations: Vec<Axis> = j.rotation_order().collect();
            if !rotations.is_empty() && rotations.len() < 3 {
                for axis in Axis::ALL {
                    if !rotations.contains(&axis) {
                        j.channels.push(Channel::rotation(axis));
                    }
                }
            }
        }
        let mut s = Skeleton {
            joints,
            end_sites: self.end_sites.clone(),
            channel_start: Vec::new(),
            channel_count: 0,
        };
        s.index_channels();
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn joint(name: &str, parent: Option<usize>, channels: Vec<Channel>) -> Joint {
        Joint {
            name: name.into(),
            parent,
            offset: DVec3::ONE,
            channels,
        }
    }

    #[test]
    fn rejects_bad_parents_and_duplicate_channels() {
        let e = Skeleton::new(
            vec![joint("a", None, vec![]), joint("b", Some(1), vec![])],
            vec![],
        );
        assert!(matches!(e, Err(SkeletonError::BadParent { .. })));
        let e = Skeleton::new(
            vec![joint(
                "a",
                None,
                vec![Channel::Xrotation, Channel::Xrotation],
            )],
            vec![],
        );
        assert!(matches!(e, Err(SkeletonError::DuplicateChannel { .. })));
        assert!(matches!(
            Skeleton::new(vec![], vec![]),
            Err(SkeletonError::Empty)
        ));
    }

    #[test]
    fn channel_index_and_writer_layout() {
        let s = Skeleton::new(
            vec![
                joint("root", None, vec![]),
                joint("a", Some(0), vec![Channel::Zrotation]),
                joint("b", Some(1), vec![Channel::Yposition, Channel::Xrotation]),
            ],
            vec![EndSite {
                parent: 2,
                offset: DVec3::X,
            }],
        )
        .unwrap();
        assert_eq!(s.channel_count(), 3);
        assert_eq!(s.channel_start(2), 1);
        let w = s.writer_layout();
        assert_eq!(
            w.joints()[1].channels,
            vec![Channel::Zrotation, Channel::Xrotation, Channel::Yrotation]
        );
        assert_eq!(w.joints()[0].channels, vec![]);
        assert_eq!(w.channel_count(), 7);
        assert_eq!(s.depth(2), 2);
        assert!(s.is_ancestor(0, 2));
        assert!(!s.is_ancestor(2, 1));
    }
}
