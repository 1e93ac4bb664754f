//! Which joint of a skeleton plays which part of a human body.
//!
//! [`Roles::guess`] finds them from the skeleton's shape and a few name
//! words, which covers the CMU, Mixamo (`mixamorig:`), Bandai (`_L`/`_R`)
//! and DeepMimic humanoid3d conventions:
//!
//! - the legs from `mocap_io::FootJoints::detect` (ankle and toe; the knee
//!   is the ankle's parent, the upper leg the knee's);
//! - the pelvis: the deepest joint above both upper legs;
//! - per side, the lower arm: a joint named `forearm` (or `fore arm`), `lower arm` or
//!   `elbow`; the upper arm is its parent, the shoulder (clavicle) the upper
//!   arm's parent when that is named `shoulder`, `clavicle` or `collar` for
//!   that side; the hand is a child named `hand` or `wrist`, else the lower
//!   arm's first child, else its End Site (DeepMimic has no wrist);
//! - the chest: the deepest joint above both arms; the neck: the chest's
//!   child that leads to neither arm; the head: a joint named `head` below
//!   the neck, else the neck's End Site.
//!
//! A RON map ([`Roles::with_overrides`]) names joints for roles the guess
//! gets wrong or misses: `{"Chest": "Spine2", "LeftHand": "L_Wrist"}`.

use mocap_io::feet::{name_side, name_words};
use mocap_io::{FootJoints, Side, Skeleton, ToePoint};
use std::collections::BTreeMap;

/// A point of a skeleton: a joint, or an End Site (a leaf's tip).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Point {
    /// A joint, by index.
    Joint(usize),
    /// An End Site, by index.
    EndSite(usize),
}

impl Point {
    /// The joint, if the point is one.
    pub fn joint(self) -> Option<usize> {
        match self {
            Point::Joint(j) => Some(j),
            Point::EndSite(_) => None,
        }
    }
}

/// A part of a human body that a retargeter matches between skeletons.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// The pelvis (hips): the body's root.
    Pelvis,
    /// The upper spine, where the arms and the neck branch.
    Chest,
    /// The neck's base.
    Neck,
    /// The head (its top where there is no head joint).
    Head,
    /// The clavicle of a side.
    Shoulder(Side),
    /// The shoulder joint (upper arm) of a side.
    UpperArm(Side),
    /// The elbow (lower arm) of a side.
    LowerArm(Side),
    /// The wrist (hand) of a side.
    Hand(Side),
    /// The hip joint (upper leg) of a side.
    UpperLeg(Side),
    /// The knee (lower leg) of a side.
    LowerLeg(Side),
    /// The ankle (foot) of a side.
    Foot(Side),
    /// The toe of a side.
    Toe(Side),
}

impl Role {
    /// Every role.
    pub const ALL: [Role; 20] = {
        use Side::{Left as L, Right as R};
        [
            Role::Pelvis,
            Role::Chest,
            Role::Neck,
            Role::Head,
            Role::Shoulder(L),
            Role::UpperArm(L),
            Role::LowerArm(L),
            Role::Hand(L),
            Role::Shoulder(R),
            Role::UpperArm(R),
            Role::LowerArm(R),
            Role::Hand(R),
            Role::UpperLeg(L),
            Role::LowerLeg(L),
            Role::Foot(L),
            Role::Toe(L),
            Role::UpperLeg(R),
            Role::LowerLeg(R),
            Role::Foot(R),
            Role::Toe(R),
        ]
    };

    /// The role's name in a RON map: `Pelvis`, `Chest`, `Neck`, `Head`, and
    /// `Left…`/`Right…` `Shoulder`, `UpperArm`, `LowerArm`, `Hand`,
    /// `UpperLeg`, `LowerLeg`, `Foot`, `Toe`.
    pub fn name(self) -> String {
        let sided = |side: Side, what: &str| {
            format!(
                "{}{what}",
                if side == Side::Left { "Left" } else { "Right" }
            )
        };
        match self {
            Role::Pelvis => "Pelvis".into(),
            Role::Chest => "Chest".into(),
            Role::Neck => "Neck".into(),
            Role::Head => "Head".into(),
            Role::Shoulder(s) => sided(s, "Shoulder"),
            Role::UpperArm(s) => sided(s, "UpperArm"),
            Role::LowerArm(s) => sided(s, "LowerArm"),
            Role::Hand(s) => sided(s, "Hand"),
            Role::UpperLeg(s) => sided(s, "UpperLeg"),
            Role::LowerLeg(s) => sided(s, "LowerLeg"),
            Role::Foot(s) => sided(s, "Foot"),
            Role::Toe(s) => sided(s, "Toe"),
        }
    }

    /// The role named `name` ([`Role::name`]).
    pub fn from_name(name: &str) -> Option<Role> {
        Role::ALL.into_iter().find(|r| r.name() == name)
    }

    /// The role a bone from this role points at, when the body has one:
    /// along the limbs and up the neck.
    pub fn aim(self) -> Option<Role> {
        Some(match self {
            Role::Neck => Role::Head,
            Role::Shoulder(s) => Role::UpperArm(s),
            Role::UpperArm(s) => Role::LowerArm(s),
            Role::LowerArm(s) => Role::Hand(s),
            Role::UpperLeg(s) => Role::LowerLeg(s),
            Role::LowerLeg(s) => Role::Foot(s),
            Role::Foot(s) => Role::Toe(s),
            _ => return None,
        })
    }
}

/// Why a skeleton's roles cannot be found.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RolesError {
    /// The feet (and so the legs) were not found.
    #[error("no legs: {0}")]
    Feet(String),
    /// A role the retargeter needs has no joint.
    #[error("no joint for the {role} (name one in a map file: {{\"{role}\": \"JointName\"}})")]
    Missing {
        /// The role's name.
        role: String,
    },
    /// A map file that does not parse.
    #[error("map file: {0}")]
    Map(String),
    /// A map file names a role or a joint that does not exist.
    #[error("map file: {0}")]
    Unknown(String),
}

/// The roles of one skeleton's joints.
#[derive(Debug, Clone, PartialEq)]
pub struct Roles {
    points: Vec<(Role, Point)>,
}

impl Roles {
    /// The point of `role`, if the skeleton has one.
    pub fn get(&self, role: Role) -> Option<Point> {
        self.points
            .iter()
            .find(|(r, _)| *r == role)
            .map(|(_, p)| *p)
    }

    /// Sets the point of `role`.
    pub fn set(&mut self, role: Role, point: Point) {
        self.points.retain(|(r, _)| *r != role);
        self.points.push((role, point));
    }

    /// The role of joint `j`, if it has one.
    pub fn role_of(&self, j: usize) -> Option<Role> {
        self.points
            .iter()
            .find(|(_, p)| *p == Point::Joint(j))
            .map(|(r, _)| *r)
    }

    /// Every role with its point.
    pub fn iter(&self) -> impl Iterator<Item = (Role, Point)> + '_ {
        self.points.iter().copied()
    }

    /// Guesses the roles of `s` (see the module docs). Fails when the legs,
    /// the pelvis or the chest cannot be found.
    pub fn guess(s: &Skeleton) -> Result<Roles, RolesError> {
        let feet = FootJoints::detect(s).map_err(|e| RolesError::Feet(e.to_string()))?;
        Roles::guess_from_feet(s, &feet)
    }

    /// [`Roles::guess`] with a RON map (`{"Role": "JointName"}`) put in
    /// ([`Roles::with_overrides`]). A map that names both `LeftFoot` and
    /// `RightFoot` (and, if it likes, the toes) gives the feet the legs are
    /// found from, so a skeleton whose foot joints no name search finds
    /// is guessed from its map.
    pub fn guess_with(s: &Skeleton, ron_text: Option<&str>) -> Result<Roles, RolesError> {
        let Some(text) = ron_text else {
            return Roles::guess(s);
        };
        let map: BTreeMap<String, String> =
            ron::from_str(text).map_err(|e| RolesError::Map(e.to_string()))?;
        let named = |r: Role| map.get(&r.name()).cloned();
        let roles = match (
            named(Role::Foot(Side::Left)),
            named(Role::Foot(Side::Right)),
        ) {
            (Some(left_ankle), Some(right_ankle)) => {
                let mapping = mocap_io::feet::FootMapping {
                    left_ankle,
                    left_toe: named(Role::Toe(Side::Left)),
                    right_ankle,
                    right_toe: named(Role::Toe(Side::Right)),
                };
                let feet = FootJoints::from_mapping(s, &mapping)
                    .map_err(|e| RolesError::Feet(e.to_string()))?;
                Roles::guess_from_feet(s, &feet)?
            }
            _ => Roles::guess(s)?,
        };
        roles.with_overrides(s, text)
    }

    /// The roles of `s` found from its `feet` (the legs above them, then
    /// the pelvis, arms, chest, neck and head).
    fn guess_from_feet(s: &Skeleton, feet: &FootJoints) -> Result<Roles, RolesError> {
        let mut roles = Roles { points: Vec::new() };
        let mut upper_legs = Vec::new();
        for side in [Side::Left, Side::Right] {
            let foot = feet.side(side);
            roles.set(Role::Foot(side), Point::Joint(foot.ankle));
            roles.set(
                Role::Toe(side),
                match foot.toe {
                    ToePoint::Joint(t) => Point::Joint(t),
                    ToePoint::EndSite(e) => Point::EndSite(e),
                },
            );
            let knee = s.joint(foot.ankle).and_then(|j| j.parent);
            let hip = knee.and_then(|k| s.joint(k)).and_then(|k| k.parent);
            let (Some(knee), Some(hip)) = (knee, hip) else {
                return Err(RolesError::Missing {
                    role: Role::UpperLeg(side).name(),
                });
            };
            roles.set(Role::LowerLeg(side), Point::Joint(knee));
            roles.set(Role::UpperLeg(side), Point::Joint(hip));
            upper_legs.push(hip);
        }
        let pelvis = deepest_common_ancestor(s, &upper_legs).ok_or(RolesError::Missing {
            role: Role::Pelvis.name(),
        })?;
        roles.set(Role::Pelvis, Point::Joint(pelvis));
        let words = |j: usize| s.joint(j).map_or_else(Vec::new, |x| name_words(&x.name));
        let side_of = |j: usize| s.joint(j).and_then(|x| name_side(&x.name));
        let has = |j: usize, any: &[&str]| words(j).iter().any(|w| any.contains(&w.as_str()));
        let mut arm_tops = Vec::new();
        for side in [Side::Left, Side::Right] {
            let lower = (0..s.joint_count()).find(|&j| {
                side_of(j) == Some(side)
                    && (has(j, &["forearm", "elbow"])
                        || (has(j, &["lower", "fore"]) && has(j, &["arm"])))
            });
            let Some(lower) = lower else { continue };
            let Some(upper) = s.joint(lower).and_then(|j| j.parent) else {
                continue;
            };
            roles.set(Role::LowerArm(side), Point::Joint(lower));
            roles.set(Role::UpperArm(side), Point::Joint(upper));
            let mut top = upper;
            if let Some(clavicle) = s.joint(upper).and_then(|j| j.parent)
                && side_of(clavicle) == Some(side)
                && has(clavicle, &["shoulder", "clavicle", "collar"])
            {
                roles.set(Role::Shoulder(side), Point::Joint(clavicle));
                top = clavicle;
            }
            arm_tops.push(top);
            let hand = s
                .children(lower)
                .find(|&c| has(c, &["hand", "wrist"]))
                .or_else(|| s.children(lower).next())
                .map(Point::Joint)
                .or_else(|| s.end_sites_of(lower).next().map(Point::EndSite));
            if let Some(hand) = hand {
                roles.set(Role::Hand(side), hand);
            }
        }
        if arm_tops.len() == 2
            && let Some(chest) = deepest_common_ancestor(s, &arm_tops)
        {
            roles.set(Role::Chest, Point::Joint(chest));
            let neck = s
                .children(chest)
                .find(|&c| !arm_tops.iter().any(|&t| s.is_ancestor(c, t) || c == t));
            if let Some(neck) = neck {
                roles.set(Role::Neck, Point::Joint(neck));
                let head = (0..s.joint_count())
                    .find(|&j| s.is_ancestor(neck, j) && has(j, &["head"]))
                    .map(Point::Joint)
                    .or_else(|| {
                        // The last End Site below the neck (a head top).
                        (0..s.end_sites().len())
                            .rev()
                            .find(|&e| s.is_ancestor(neck, s.end_sites()[e].parent))
                            .map(Point::EndSite)
                    });
                if let Some(head) = head {
                    roles.set(Role::Head, head);
                }
            }
        }
        roles.require(&[Role::Chest])?;
        Ok(roles)
    }

    /// These roles with the joints a RON map (`{"Role": "JointName"}`,
    /// [`Role::name`]) names for some of them put in.
    pub fn with_overrides(mut self, s: &Skeleton, ron_text: &str) -> Result<Roles, RolesError> {
        let map: BTreeMap<String, String> =
            ron::from_str(ron_text).map_err(|e| RolesError::Map(e.to_string()))?;
        for (role, joint) in map {
            let r = Role::from_name(&role)
                .ok_or_else(|| RolesError::Unknown(format!("no role named `{role}`")))?;
            let j = s
                .find(&joint)
                .ok_or_else(|| RolesError::Unknown(format!("no joint named `{joint}`")))?;
            self.set(r, Point::Joint(j));
        }
        Ok(self)
    }

    /// Fails naming the first role whose point is not a joint or End Site
    /// of `s` (roles of another skeleton).
    pub fn fit(&self, s: &Skeleton) -> Result<(), RolesError> {
        for (role, p) in self.iter() {
            let ok = match p {
                Point::Joint(j) => j < s.joint_count(),
                Point::EndSite(e) => e < s.end_sites().len(),
            };
            if !ok {
                return Err(RolesError::Unknown(format!(
                    "the {}'s {p:?} is not in this skeleton ({} joints, {} End Sites)",
                    role.name(),
                    s.joint_count(),
                    s.end_sites().len()
                )));
            }
        }
        Ok(())
    }

    /// Fails naming the first of `roles` that has no point.
    pub fn require(&self, roles: &[Role]) -> Result<(), RolesError> {
        match roles.iter().find(|r| self.get(**r).is_none()) {
            Some(r) => Err(RolesError::Missing { role: r.name() }),
            None => Ok(()),
        }
    }
}

/// The deepest joint that is `joints` or an ancestor of each of them.
fn deepest_common_ancestor(s: &Skeleton, joints: &[usize]) -> Option<usize> {
    let first = *joints.first()?;
    let mut a = Some(first);
    while let Some(c) = a {
        if joints.iter().all(|&j| j == c || s.is_ancestor(c, j)) {
            return Some(c);
        }
        a = s.joint(c).and_then(|x| x.parent);
    }
    None
}
