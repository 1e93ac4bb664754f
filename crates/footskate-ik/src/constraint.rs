//! Plant constraints: which foot is planted over which frames, where and
//! facing which way.

use crate::leg::{Legs, WorldPoses};
use glam::DVec3;
use mocap_io::Side;
use mocap_io::geometry::horizontal_yaw_deg;
use serde::{Deserialize, Serialize};

/// One foot plant. Metres, Y up, frames of the clip being cleaned.
///
/// `position` is the footprint convention: the point on the ground directly
/// under the ankle, its `y` the ground height there. `heading_deg` is the yaw
/// of the foot (ankle → toe), forward = `(sin h, 0, cos h)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PlantConstraint {
    /// The planted foot.
    pub foot: Side,
    /// First planted frame.
    pub first_frame: usize,
    /// Last planted frame (inclusive).
    pub last_frame: usize,
    /// Ground point under the ankle (m); `y` is the ground height.
    pub position: DVec3,
    /// Yaw of the foot, degrees (0 = +Z, 90 = +X).
    pub heading_deg: f64,
    /// The toe-off pivot: from this frame to `last_frame` the toe, not the
    /// ankle, is held (where it is at the frame before, with the foot at
    /// `position` and `heading_deg`), and the ankle turns about it as the
    /// clip's heel rises. In `first_frame + 1..=last_frame`. `None`: the
    /// ankle is held for the whole plant.
    #[serde(default)]
    pub toe_from: Option<usize>,
}

/// Why a list of constraints is not usable.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ConstraintError {
    /// A constraint's last frame is not a frame of the clip.
    #[error("constraint {index}: frames {first}..={last} are outside the clip's {frames} frames")]
    FramesOutOfRange {
        /// Index of the constraint in the list.
        index: usize,
        /// Its first frame.
        first: usize,
        /// Its last frame.
        last: usize,
        /// The clip's frame count.
        frames: usize,
    },
    /// A constraint whose first frame is after its last.
    #[error("constraint {index}: first frame {first} is after last frame {last}")]
    EmptyInterval {
        /// Index of the constraint in the list.
        index: usize,
        /// Its first frame.
        first: usize,
        /// Its last frame.
        last: usize,
    },
    /// A constraint's position or heading is NaN or infinite.
    #[error("constraint {index}: {what} is not finite")]
    NonFinite {
        /// Index of the constraint in the list.
        index: usize,
        /// `"position"` or `"heading_deg"`.
        what: &'static str,
    },
    /// A constraint's toe-off pivot frame is not inside its frames (after
    /// the first).
    #[error("constraint {index}: toe_from {toe_from} is not in {first}+1..={last}")]
    PivotOutside {
        /// Index of the constraint in the list.
        index: usize,
        /// Its toe-off pivot frame.
        toe_from: usize,
        /// Its first frame.
        first: usize,
        /// Its last frame.
        last: usize,
    },
    /// Two constraints of one foot share a frame.
    #[error("constraints {first} and {second} plant the {foot:?} foot in overlapping frames")]
    Overlap {
        /// The smaller of the two indices.
        first: usize,
        /// The larger of the two indices.
        second: usize,
        /// The foot.
        foot: Side,
    },
}

impl PlantConstraint {
    /// Number of planted frames.
    pub fn len(&self) -> usize {
        self.last_frame.saturating_sub(self.first_frame) + 1
    }

    /// Never true: a constraint holds at least one frame.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// True when `frame` is planted.
    pub fn contains(&self, frame: usize) -> bool {
        (self.first_frame..=self.last_frame).contains(&frame)
    }

    /// The last frame at which the ankle is held: the frame before the
    /// toe-off pivot ([`toe_from`](Self::toe_from)), else `last_frame` (also
    /// for a pivot outside `first_frame + 1..=last_frame`, which validation
    /// refuses).
    pub fn ankle_last(&self) -> usize {
        self.pivot().map_or(self.last_frame, |t| t - 1)
    }

    /// [`toe_from`](Self::toe_from) when it is inside the plant (in
    /// `first_frame + 1..=last_frame`).
    fn pivot(&self) -> Option<usize> {
        self.toe_from
            .filter(|&t| t > self.first_frame && t <= self.last_frame)
    }

    /// The constraint that keeps the foot where the clip has it over
    /// `first..=last`: the rule of step-db's plants (mean ankle position and
    /// mean ankle → toe direction over the middle half of the frames, at the
    /// height of the lowest sole point over all of them). `poses` must hold
    /// the legs' joints and End Sites ([`Legs::joints_used`],
    /// [`Legs::sites_used`]); [`WorldPoses::compute`] holds everything.
    pub fn holding(
        poses: &WorldPoses,
        legs: &Legs,
        foot: Side,
        first: usize,
        last: usize,
    ) -> Result<PlantConstraint, ConstraintError> {
        let frames = poses.frames();
        if first > last {
            return Err(ConstraintError::EmptyInterval {
                index: 0,
                first,
                last,
            });
        }
        if last >= frames {
            return Err(ConstraintError::FramesOutOfRange {
                index: 0,
                first,
                last,
                frames,
            });
        }
        let leg = legs.side(foot);
        let len = last - first + 1;
        let a = first + len / 4;
        let b = (first + (3 * len) / 4).max(a).min(last);
        let mut ankle = DVec3::ZERO;
        let mut dir = DVec3::ZERO;
        for f in a..=b {
            let an = poses.position(f, leg.ankle);
            ankle += an;
            let mut d = leg.toe_position(poses, f) - an;
            d.y = 0.0;
            dir += d.normalize_or_zero();
        }
        ankle /= (b - a + 1) as f64;
        let ground = (first..=last)
            .map(|f| leg.sole_height(poses, f))
            .fold(f64::INFINITY, f64::min);
        Ok(PlantConstraint {
            foot,
            first_frame: first,
            last_frame: last,
            position: DVec3::new(ankle.x, ground, ankle.z),
            heading_deg: horizontal_yaw_deg(dir).unwrap_or(0.0),
            toe_from: None,
        })
    }
}

/// Checks every constraint against a clip of `frames` frames: frames in
/// range, finite values, no two plants of the same foot overlapping.
pub(crate) fn validate(
    constraints: &[PlantConstraint],
    frames: usize,
) -> Result<(), ConstraintError> {
    for (index, c) in constraints.iter().enumerate() {
        if c.first_frame > c.last_frame {
            return Err(ConstraintError::EmptyInterval {
                index,
                first: c.first_frame,
                last: c.last_frame,
            });
        }
        if c.last_frame >= frames {
            return Err(ConstraintError::FramesOutOfRange {
                index,
                first: c.first_frame,
                last: c.last_frame,
                frames,
            });
        }
        if !c.position.is_finite() {
            return Err(ConstraintError::NonFinite {
                index,
                what: "position",
            });
        }
        if !c.heading_deg.is_finite() {
            return Err(ConstraintError::NonFinite {
                index,
                what: "heading_deg",
            });
        }
        if let Some(t) = c.toe_from
            && c.pivot().is_none()
        {
            return Err(ConstraintError::PivotOutside {
                index,
                toe_from: t,
                first: c.first_frame,
                last: c.last_frame,
            });
        }
    }
    for foot in [Side::Left, Side::Right] {
        let mut own: Vec<(usize, &PlantConstraint)> = constraints
            .iter()
            .enumerate()
            .filter(|(_, c)| c.foot == foot)
            .collect();
        own.sort_by_key(|(_, c)| (c.first_frame, c.last_frame));
        for pair in own.windows(2) {
            let ((i, a), (j, b)) = (pair[0], pair[1]);
            if b.first_frame <= a.last_frame {
                return Err(ConstraintError::Overlap {
                    first: i.min(j),
                    second: i.max(j),
                    foot,
                });
            }
        }
    }
    Ok(())
}
