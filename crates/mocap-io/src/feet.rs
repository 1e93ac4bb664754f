//! Which joints are the left and right ankle and toe.
//!
//! Names are split into lower-case words at separators (`_`, `:`, `.`, `-`,
//! spaces) and at camel-case boundaries, so `mixamorig:LeftToeBase` gives
//! `mixamorig left toe base`, `Foot_L` gives `foot l`, `LFoot` gives `l foot`.
//! A joint is on the left when a word is `left`/`l`/`lt`/`lft`, on the right
//! for `right`/`r`/`rt`/`rgt`. The ankle is the shallowest joint of that side
//! with a word `foot` or `ankle` (and no toe word); the toe is the shallowest
//! joint below the ankle with a word starting with `toe` or `ball`, or else the
//! ankle's End Site (the DeepMimic skeleton has no toe joint), or else its only
//! child. A [`FootMapping`] overrides the search.

use crate::skeleton::Skeleton;
use serde::{Deserialize, Serialize};

/// A point at the front of the foot.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum ToePoint {
    /// A toe joint (index into the skeleton's joints).
    Joint(usize),
    /// An End Site (index into the skeleton's end sites).
    EndSite(usize),
}

/// The joints of one foot.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Foot {
    /// The ankle joint.
    pub ankle: usize,
    /// The toe joint, or the ankle's End Site.
    pub toe: ToePoint,
}

/// Left and right foot.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct FootJoints {
    /// The left foot.
    pub left: Foot,
    /// The right foot.
    pub right: Foot,
}

/// Which side of the body.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Side {
    /// The left side (`"left"` in JSON).
    Left,
    /// The right side (`"right"` in JSON).
    Right,
}

impl Side {
    /// The other side.
    pub fn other(self) -> Side {
        match self {
            Side::Left => Side::Right,
            Side::Right => Side::Left,
        }
    }

    /// `"left"` or `"right"`, as serialized.
    pub fn name(self) -> &'static str {
        match self {
            Side::Left => "left",
            Side::Right => "right",
        }
    }
}

/// An explicit mapping by joint name. A missing toe name means "the ankle's
/// End Site or only child".
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct FootMapping {
    /// Name of the left ankle joint.
    pub left_ankle: String,
    /// Name of the left toe joint (below the ankle), if given.
    pub left_toe: Option<String>,
    /// Name of the right ankle joint.
    pub right_ankle: String,
    /// Name of the right toe joint (below the ankle), if given.
    pub right_toe: Option<String>,
}

/// Why the feet could not be identified.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum FootError {
    /// No joint name reads as this side's ankle.
    #[error(
        "no {side:?} ankle joint found (looked for a name with left/right and foot/ankle, e.g. LeftFoot, Foot_L, left_ankle); joints are: {joints}; pass an explicit foot mapping"
    )]
    NoAnkle {
        /// The side without an ankle.
        side: Side,
        /// Every joint name, comma-separated.
        joints: String,
    },
    /// The ankle has no toe joint, no End Site and not exactly one child.
    #[error(
        "no toe for ankle `{ankle}`: it has no toe joint, no End Site and not exactly one child"
    )]
    NoToe {
        /// The ankle's name.
        ankle: String,
    },
    /// A [`FootMapping`] names a joint (given here) the skeleton lacks.
    #[error("the mapping names joint `{0}`, which is not in the skeleton")]
    UnknownJoint(String),
    /// A [`FootMapping`]'s toe is the ankle itself or not one of its
    /// descendants.
    #[error("toe `{toe}` is not below ankle `{ankle}`")]
    ToeNotBelowAnkle {
        /// The toe's name.
        toe: String,
        /// The ankle's name.
        ankle: String,
    },
}

/// Splits a joint name into lower-case words.
pub fn name_words(name: &str) -> Vec<String> {
    let mut words = Vec::new();
    let mut cur = String::new();
    let chars: Vec<char> = name.chars().collect();
    for (i, &c) in chars.iter().enumerate() {
        if !c.is_alphanumeric() {
            if !cur.is_empty() {
                words.push(std::mem::take(&mut cur));
            }
            continue;
        }
        if let Some(&prev) = i.checked_sub(1).and_then(|k| chars.get(k)) {
            let next_lower = chars.get(i + 1).is_some_and(|n| n.is_lowercase());
            let boundary = (prev.is_lowercase() && c.is_uppercase())
                || (prev.is_uppercase() && c.is_uppercase() && next_lower)
                || (prev.is_alphabetic() && c.is_numeric())
                || (prev.is_numeric() && c.is_alphabetic());
            if boundary && !cur.is_empty() {
                words.push(std::mem::take(&mut cur));
            }
        }
        cur.extend(c.to_lowercase());
    }
    if !cur.is_empty() {
        words.push(cur);
    }
    words
}

/// The side a joint name indicates, if any.
pub fn name_side(name: &str) -> Option<Side> {
    let words = name_words(name);
    let left = words
        .iter()
        .any(|w| matches!(w.as_str(), "left" | "l" | "lt" | "lft"));
    let right = words
        .iter()
        .any(|w| matches!(w.as_str(), "right" | "r" | "rt" | "rgt"));
    match (left, right) {
        (true, false) => Some(Side::Left),
        (false, true) => Some(Side::Right),
        _ => None,
    }
}

fn is_toe_word(w: &str) -> bool {
    w.starts_with("toe") || w == "ball"
}

fn is_ankle_name(name: &str) -> bool {
    let words = name_words(name);
    words.iter().any(|w| w == "foot" || w == "ankle") && !words.iter().any(|w| is_toe_word(w))
}

fn is_toe_name(name: &str) -> bool {
    name_words(name).iter().any(|w| is_toe_word(w))
}

fn find_toe(s: &Skeleton, ankle: usize) -> Option<ToePoint> {
    let toe = s
        .joints()
        .iter()
        .enumerate()
        .filter(|(i, j)| *i != ankle && s.is_ancestor(ankle, *i) && is_toe_name(&j.name))
        .min_by_key(|(i, _)| s.depth(*i))
        .map(|(i, _)| ToePoint::Joint(i));
    toe.or_else(|| s.end_sites_of(ankle).next().map(ToePoint::EndSite))
        .or_else(|| {
            let children: Vec<usize> = s.children(ankle).collect();
            match children.as_slice() {
                [only] => Some(ToePoint::Joint(*only)),
                _ => None,
            }
        })
}

fn find_ankle(s: &Skeleton, side: Side) -> Result<usize, FootError> {
    s.joints()
        .iter()
        .enumerate()
        .filter(|(_, j)| is_ankle_name(&j.name) && name_side(&j.name) == Some(side))
        .min_by_key(|(i, _)| s.depth(*i))
        .map(|(i, _)| i)
        .ok_or_else(|| FootError::NoAnkle {
            side,
            joints: s
                .joints()
                .iter()
                .map(|j| j.name.as_str())
                .collect::<Vec<_>>()
                .join(", "),
        })
}

impl FootJoints {
    /// Finds the feet from joint names.
    pub fn detect(s: &Skeleton) -> Result<FootJoints, FootError> {
        let foot = |side| -> Result<Foot, FootError> {
            let ankle = find_ankle(s, side)?;
            let toe = find_toe(s, ankle).ok_or_else(|| FootError::NoToe {
                ankle: s.joints()[ankle].name.clone(),
            })?;
            Ok(Foot { ankle, toe })
        };
        Ok(FootJoints {
            left: foot(Side::Left)?,
            right: foot(Side::Right)?,
        })
    }

    /// Uses an explicit mapping.
    pub fn from_mapping(s: &Skeleton, m: &FootMapping) -> Result<FootJoints, FootError> {
        let find = |name: &str| {
            s.find(name)
                .ok_or_else(|| FootError::UnknownJoint(name.into()))
        };
        let foot = |ankle_name: &str, toe_name: &Option<String>| -> Result<Foot, FootError> {
            let ankle = find(ankle_name)?;
            let toe = match toe_name {
                Some(t) => {
                    let toe = find(t)?;
                    if !s.is_ancestor(ankle, toe) || toe == ankle {
                        return Err(FootError::ToeNotBelowAnkle {
                            toe: t.clone(),
                            ankle: ankle_name.into(),
                        });
                    }
                    ToePoint::Joint(toe)
                }
                None => s
                    .end_sites_of(ankle)
                    .next()
                    .map(ToePoint::EndSite)
                    .or_else(|| {
                        let c: Vec<usize> = s.children(ankle).collect();
                        (c.len() == 1).then(|| ToePoint::Joint(c[0]))
                    })
                    .ok_or_else(|| FootError::NoToe {
                        ankle: ankle_name.into(),
                    })?,
            };
            Ok(Foot { ankle, toe })
        };
        Ok(FootJoints {
            left: foot(&m.left_ankle, &m.left_toe)?,
            right: foot(&m.right_ankle, &m.right_toe)?,
        })
    }

    /// The foot of one side.
    pub fn side(&self, side: Side) -> Foot {
        match side {
            Side::Left => self.left,
            Side::Right => self.right,
        }
    }
}

/// A readable name for a toe point.
pub(crate) fn toe_name(s: &Skeleton, toe: ToePoint) -> String {
    match toe {
        ToePoint::Joint(j) => s.joints()[j].name.clone(),
        ToePoint::EndSite(e) => format!("End Site of {}", s.joints()[s.end_sites()[e].parent].name),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn words_and_sides() {
        assert_eq!(
            name_words("mixamorig:LeftToeBase"),
            ["mixamorig", "left", "toe", "base"]
        );
        assert_eq!(name_words("Foot_L"), ["foot", "l"]);
        assert_eq!(name_words("LFoot"), ["l", "foot"]);
        assert_eq!(name_words("left_ankle"), ["left", "ankle"]);
        assert_eq!(name_words("RHipJoint"), ["r", "hip", "joint"]);
        assert_eq!(name_side("Toes_R"), Some(Side::Right));
        assert_eq!(name_side("Hips"), None);
        assert!(is_ankle_name("RightFoot"));
        assert!(is_ankle_name("mixamorig:LeftFoot"));
        assert!(!is_ankle_name("LeftToeBase"));
        assert!(is_toe_name("Toes_L"));
        assert!(!is_ankle_name("LeftUpLeg"));
    }
}
