//! Footprints → steps: which footprint each step lands on, where its
//! action foot starts and which footprint supports it.
//!
//! The first footprint of each foot is where the character stands at the
//! start (the first two footprints must be one of each foot). Every later
//! footprint ends one step, except the second footprint of a two-feet
//! landing, which lands in the same step as the first. For the step ending
//! at footprint `k` (foot `a`):
//!
//! - `start` = the previous footprint of foot `a` (where it lifts off);
//! - `support` = the latest earlier footprint of the other foot, except for
//!   a hop (footprint `k − 1` is also of foot `a`, `k` is not the first of
//!   a two-feet landing and recognition labels the step a flight), whose
//!   support is `start` itself: step-db's rule that the support of a
//!   flight is the foot that left the ground last. The same foot twice
//!   recognised as walking or running (a timed gap longer than any hop of
//!   the database) is supported by the other foot's latest footprint.

use crate::compose::ComposeError;
use mocap_io::Side;
use patterns::Classification;
use step_db::footprint::Footprint;
use step_db::steps::{Feet, StepLabel};

/// One step of the composition.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PlannedStep {
    /// Footprint the action foot lands on.
    pub end: usize,
    /// The other footprint of a two-feet landing, landed in the same step.
    pub also: Option<usize>,
    /// Footprint the action foot leaves.
    pub start: usize,
    /// Footprint of the supporting foot.
    pub support: usize,
    pub action: Side,
    /// Behaviour given by recognition (or a hint).
    pub label: StepLabel,
}

impl PlannedStep {
    /// True for a hop (support and action are the same foot).
    pub fn is_hop(&self) -> bool {
        self.support == self.start
    }
}

fn last_of(f: &[Footprint], before: usize, foot: Side) -> Option<usize> {
    (0..before).rev().find(|&j| f[j].foot == foot)
}

/// The steps of a corrected, classified footprint sequence.
pub fn plan_steps(
    f: &[Footprint],
    labels: &[Classification],
) -> Result<Vec<PlannedStep>, ComposeError> {
    if f.len() < 2 {
        return Err(ComposeError::Footprints {
            index: None,
            message: format!("at least two footprints are needed, got {}", f.len()),
        });
    }
    if labels.len() != f.len() {
        return Err(ComposeError::Stage {
            stage: "recognition",
            message: format!(
                "the classifier returned {} labels for {} footprints",
                labels.len(),
                f.len()
            ),
        });
    }
    if f[0].foot == f[1].foot {
        return Err(ComposeError::Footprints {
            index: Some(1),
            message: "the first two footprints must be one of each foot (where the character stands at the start)".into(),
        });
    }
    let mut steps = Vec::with_capacity(f.len().saturating_sub(2));
    let mut k = 2;
    while k < f.len() {
        let action = f[k].foot;
        let label = labels[k].label;
        let (Some(start), Some(other)) = (last_of(f, k, action), last_of(f, k, action.other()))
        else {
            return Err(ComposeError::Footprints {
                index: Some(k),
                message: "no earlier footprint of one of the feet".into(),
            });
        };
        let both = |i: usize| labels.get(i).and_then(|c| c.landing) == Some(Feet::Both);
        let also =
            (both(k) && k + 1 < f.len() && f[k + 1].foot != action && both(k + 1)).then_some(k + 1);
        // The same foot twice is a hop, unless it is the first foot of a
        // two-feet landing (a two-feet take-off lists both feet before it),
        // or recognition says it is no flight (with times, a gap longer than
        // any hop of the database: the other foot stayed where it was and
        // supports the step).
        let support = if f[k - 1].foot == action && also.is_none() && label.is_jump() {
            start
        } else {
            other
        };
        steps.push(PlannedStep {
            end: k,
            also,
            start,
            support,
            action,
            label,
        });
        k += if also.is_some() { 2 } else { 1 };
    }
    Ok(steps)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fp(foot: Side, x: f64, z: f64) -> Footprint {
        Footprint {
            foot,
            position: [x, 0.0, z],
            heading_deg: 0.0,
            behaviour: None,
            time: None,
        }
    }

    fn class(label: StepLabel, landing: Option<Feet>) -> Classification {
        Classification {
            label,
            confidence: 1.0,
            reason: String::new(),
            takeoff: None,
            landing,
            unreachable: false,
        }
    }

    #[test]
    fn walking_alternates_and_two_feet_landings_are_one_step() {
        use Side::{Left as L, Right as R};
        let f = vec![
            fp(L, 0.1, 0.0),
            fp(R, -0.1, 0.0),
            fp(L, 0.1, 0.6),
            fp(R, -0.1, 1.2),
            fp(L, 0.1, 2.0),
            fp(R, -0.1, 2.0),
            fp(R, -0.1, 2.3),
        ];
        let mut c = vec![class(StepLabel::Walk, None); 7];
        c[4] = class(StepLabel::JumpTwoFeet, Some(Feet::Both));
        c[5] = class(StepLabel::JumpTwoFeet, Some(Feet::Both));
        c[6] = class(StepLabel::Hop, None);
        let s = plan_steps(&f, &c).unwrap_or_default();
        assert_eq!(s.len(), 4);
        assert_eq!((s[0].end, s[0].start, s[0].support), (2, 0, 1));
        assert_eq!((s[1].end, s[1].start, s[1].support), (3, 1, 2));
        assert_eq!(
            (s[2].end, s[2].also, s[2].start, s[2].support),
            (4, Some(5), 2, 3)
        );
        assert_eq!((s[3].end, s[3].start, s[3].support), (6, 5, 5));
        assert!(s[3].is_hop());
    }

    #[test]
    fn the_same_foot_twice_without_a_flight_is_supported_by_the_other_foot() {
        use Side::{Left as L, Right as R};
        let f = vec![
            fp(L, 0.1, 0.0),
            fp(R, -0.1, 0.0),
            fp(L, 0.1, 0.6),
            fp(L, 0.1, 1.2),
        ];
        let mut c = vec![class(StepLabel::Walk, None); 4];
        let s = plan_steps(&f, &c).unwrap_or_default();
        assert_eq!((s[1].end, s[1].start, s[1].support), (3, 2, 1));
        assert!(!s[1].is_hop());
        c[3] = class(StepLabel::Hop, None);
        let s = plan_steps(&f, &c).unwrap_or_default();
        assert_eq!((s[1].end, s[1].start, s[1].support), (3, 2, 2));
        assert!(s[1].is_hop());
    }

    #[test]
    fn the_start_needs_both_feet() {
        let f = vec![fp(Side::Left, 0.0, 0.0), fp(Side::Left, 0.0, 0.5)];
        let c = vec![class(StepLabel::Walk, None); 2];
        assert!(matches!(
            plan_steps(&f, &c),
            Err(ComposeError::Footprints { index: Some(1), .. })
        ));
    }
}
