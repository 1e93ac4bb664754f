//! Length units and the up axis.
//!
//! The unit is detected from the leg: the length of the two bones above each
//! ankle (thigh + shank, from the rest offsets, so the pose does not matter),
//! averaged over both legs. An adult leg is about 0.85 m; the candidate unit
//! that brings the measured length closest to that (in ratio) wins. The
//! candidates' plausible leg ranges (0.55–1.2 m) do not overlap, so the
//! choice is unambiguous for human skeletons. An explicit unit overrides it.

use crate::clip::Clip;
use crate::feet::FootJoints;
use crate::fk::Pose;
use crate::skeleton::{Axis, Skeleton};
use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// A length unit of a BVH file.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LengthUnit {
    /// 1 unit = 1 m.
    Metres,
    /// 1 unit = 0.01 m.
    Centimetres,
    /// 1 unit = 0.001 m.
    Millimetres,
    /// 1 unit = 0.0254 m.
    Inches,
    /// The CMU motion-capture unit: 1 unit = 1/0.45 inch = 5.6444 cm.
    CmuUnits,
    /// Any other unit, given as metres per unit.
    Custom(f64),
}

/// Metres per CMU unit (1/0.45 inch).
pub(crate) const CMU_UNIT_METRES: f64 = 0.0254 / 0.45;

/// Typical adult leg length (hip to ankle) used to guess the unit.
const TYPICAL_LEG_M: f64 = 0.85;

impl LengthUnit {
    /// How many metres one unit is.
    pub fn metres_per_unit(self) -> f64 {
        match self {
            LengthUnit::Metres => 1.0,
            LengthUnit::Centimetres => 0.01,
            LengthUnit::Millimetres => 0.001,
            LengthUnit::Inches => 0.0254,
            LengthUnit::CmuUnits => CMU_UNIT_METRES,
            LengthUnit::Custom(m) => m,
        }
    }

    const CANDIDATES: [LengthUnit; 5] = [
        LengthUnit::Metres,
        LengthUnit::Centimetres,
        LengthUnit::Millimetres,
        LengthUnit::Inches,
        LengthUnit::CmuUnits,
    ];

    /// The unit that makes a leg of `leg_length` file units closest to a
    /// typical adult leg.
    pub fn from_leg_length(leg_length: f64) -> Option<LengthUnit> {
        if !(leg_length.is_finite() && leg_length > 0.0) {
            return None;
        }
        Self::CANDIDATES.into_iter().min_by(|a, b| {
            let da = (leg_length * a.metres_per_unit() / TYPICAL_LEG_M)
                .ln()
                .abs();
            let db = (leg_length * b.metres_per_unit() / TYPICAL_LEG_M)
                .ln()
                .abs();
            da.total_cmp(&db)
        })
    }
}

impl fmt::Display for LengthUnit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            LengthUnit::Metres => f.write_str("metres"),
            LengthUnit::Centimetres => f.write_str("centimetres"),
            LengthUnit::Millimetres => f.write_str("millimetres"),
            LengthUnit::Inches => f.write_str("inches"),
            LengthUnit::CmuUnits => f.write_str("cmu-units"),
            LengthUnit::Custom(m) => write!(f, "{m}"),
        }
    }
}

impl FromStr for LengthUnit {
    type Err = String;

    /// `m`, `cm`, `mm`, `in`, `cmu` (and the long names), or a number of
    /// metres per unit.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Ok(match s.to_ascii_lowercase().as_str() {
            "m" | "metre" | "metres" | "meter" | "meters" => LengthUnit::Metres,
            "cm" | "centimetre" | "centimetres" | "centimeter" | "centimeters" => {
                LengthUnit::Centimetres
            }
            "mm" | "millimetre" | "millimetres" | "millimeter" | "millimeters" => {
                LengthUnit::Millimetres
            }
            "in" | "inch" | "inches" => LengthUnit::Inches,
            "cmu" | "cmu-units" | "cmu-unit" => LengthUnit::CmuUnits,
            other => match other.parse::<f64>() {
                Ok(m) if m.is_finite() && m > 0.0 => LengthUnit::Custom(m),
                _ => {
                    return Err(format!(
                        "unknown length unit `{s}` (use m, cm, mm, in, cmu or metres per unit)"
                    ));
                }
            },
        })
    }
}

/// Thigh + shank length in file units, averaged over both legs.
pub fn leg_length(s: &Skeleton, feet: &FootJoints) -> Option<f64> {
    let one = |ankle: usize| -> Option<f64> {
        let knee = s.joint(ankle)?.parent?;
        let shank = s.joint(ankle)?.offset.length();
        let thigh = s.joint(knee)?.offset.length();
        Some(shank + thigh)
    };
    let l = (one(feet.left.ankle)? + one(feet.right.ankle)?) / 2.0;
    (l > 0.0).then_some(l)
}

/// The pelvis: the deepest joint that is an ancestor of both ankles.
pub fn hips_joint(s: &Skeleton, feet: &FootJoints) -> usize {
    let mut cur = Some(feet.left.ankle);
    while let Some(j) = cur {
        if s.is_ancestor(j, feet.right.ankle) {
            return j;
        }
        cur = s.joint(j).and_then(|x| x.parent);
    }
    0
}

/// A signed coordinate axis, e.g. +Y.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct SignedAxis {
    /// The axis.
    pub axis: Axis,
    /// True for the axis's positive direction.
    pub positive: bool,
}

impl fmt::Display for SignedAxis {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}{}", if self.positive { "+" } else { "-" }, self.axis)
    }
}

/// The up axis: the dominant direction from the ankles to the hips, averaged
/// over up to 64 frames spread through the clip. `None` for a clip without
/// frames or with a degenerate pose.
pub fn detect_up_axis(clip: &Clip, feet: &FootJoints) -> Option<SignedAxis> {
    let s = clip.skeleton();
    let hips = hips_joint(s, feet);
    let frames = clip.frame_count();
    if frames == 0 {
        return None;
    }
    let step = frames.div_ceil(64).max(1);
    let mut pose = Pose::for_skeleton(s);
    let mut sum = glam::DVec3::ZERO;
    for f in (0..frames).step_by(step) {
        pose.compute(clip, f);
        let feet_mid = (pose.positions[feet.left.ankle] + pose.positions[feet.right.ankle]) / 2.0;
        sum += pose.positions[hips] - feet_mid;
    }
    let a = sum.abs();
    let axis = if a.x >= a.y && a.x >= a.z {
        Axis::X
    } else if a.y >= a.z {
        Axis::Y
    } else {
        Axis::Z
    };
    let v = sum[axis.index()];
    (v != 0.0 && v.is_finite()).then_some(SignedAxis {
        axis,
        positive: v > 0.0,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn leg_lengths_pick_the_right_unit() {
        assert_eq!(
            LengthUnit::from_leg_length(80.07),
            Some(LengthUnit::Centimetres)
        );
        assert_eq!(LengthUnit::from_leg_length(0.83), Some(LengthUnit::Metres));
        assert_eq!(
            LengthUnit::from_leg_length(14.65),
            Some(LengthUnit::CmuUnits)
        );
        assert_eq!(LengthUnit::from_leg_length(33.0), Some(LengthUnit::Inches));
        assert_eq!(
            LengthUnit::from_leg_length(870.0),
            Some(LengthUnit::Millimetres)
        );
        assert_eq!(LengthUnit::from_leg_length(0.0), None);
        assert_eq!("cm".parse::<LengthUnit>(), Ok(LengthUnit::Centimetres));
        assert_eq!("0.5".parse::<LengthUnit>(), Ok(LengthUnit::Custom(0.5)));
        assert!("parsec".parse::<LengthUnit>().is_err());
    }
}
