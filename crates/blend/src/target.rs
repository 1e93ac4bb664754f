//! What one blend job asks for: a target step, in world and support frame.

use crate::error::{BlendError, MAX_COORDINATE_M};
use glam::DVec3;
use mocap_io::Side;
use mocap_io::geometry::wrap_deg;
use serde::{Deserialize, Serialize};
use step_db::steps::{Family, StepLabel, StepRecord, SupportFrame};

/// A foot on the ground: the point under the ankle (metres, Y up) and the
/// yaw of the foot (ankle → toe), degrees, forward = `(sin h, 0, cos h)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Footprint {
    /// The ground point under the ankle (metres, Y up).
    pub position: DVec3,
    /// Yaw of the foot (ankle → toe), degrees.
    pub heading_deg: f64,
}

impl Footprint {
    /// A footprint at `position` (metres) with heading `heading_deg` (degrees).
    pub fn new(position: DVec3, heading_deg: f64) -> Footprint {
        Footprint {
            position,
            heading_deg,
        }
    }

    /// The unit forward direction `(sin h, 0, cos h)`.
    pub fn forward(&self) -> DVec3 {
        let h = self.heading_deg.to_radians();
        DVec3::new(h.sin(), 0.0, h.cos())
    }

    /// The frame this footprint defines when it supports a step: origin at
    /// the footprint, +Z along its heading.
    pub fn frame(&self) -> SupportFrame {
        SupportFrame {
            origin: self.position,
            heading_deg: self.heading_deg,
        }
    }
}

impl From<&step_db::footprint::Footprint> for Footprint {
    fn from(f: &step_db::footprint::Footprint) -> Footprint {
        Footprint::new(f.position(), f.heading_deg)
    }
}

/// One step to synthesise: the support footprint, the action foot's start
/// and end footprints (all in the world) and the behaviour ξ.
///
/// For a hop (support foot = action foot) `start` is the support footprint.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TargetStep {
    /// The foot that moves.
    pub action: Side,
    /// The support foot's footprint: the frame of the step.
    pub support: Footprint,
    /// Where the action foot starts.
    pub start: Footprint,
    /// Where the action foot must land.
    pub end: Footprint,
    /// The behaviour ξ the examples are drawn from.
    pub behaviour: StepLabel,
}

/// The target in the support foot's frame (origin at the support
/// footprint, +Z along its heading): what solvers see.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LocalTarget {
    /// The foot that moves.
    pub action: Side,
    /// The behaviour ξ the examples are drawn from.
    pub behaviour: StepLabel,
    /// Ground point under the ankle where the action foot must land.
    pub end: DVec3,
    /// Heading of the landed foot relative to the support heading, degrees.
    pub end_heading_deg: f64,
    /// Where the action foot starts.
    pub start: DVec3,
    /// Heading of the action foot's start relative to the support heading, degrees.
    pub start_heading_deg: f64,
}

impl LocalTarget {
    /// Unit forward direction of the end heading (support frame).
    pub fn end_forward(&self) -> DVec3 {
        let h = self.end_heading_deg.to_radians();
        DVec3::new(h.sin(), 0.0, h.cos())
    }
}

fn check(field: &'static str, v: DVec3) -> Result<(), BlendError> {
    if !v.is_finite() {
        return Err(BlendError::NonFinite { field });
    }
    let m = v.abs().max_element();
    if m > MAX_COORDINATE_M {
        return Err(BlendError::OutOfRange { field, value: m });
    }
    Ok(())
}

fn check_heading(field: &'static str, h: f64) -> Result<(), BlendError> {
    if h.is_finite() {
        Ok(())
    } else {
        Err(BlendError::NonFinite { field })
    }
}

impl TargetStep {
    /// Finite numbers, coordinates within ±10 km.
    pub fn validate(&self) -> Result<(), BlendError> {
        check("support position", self.support.position)?;
        check("start position", self.start.position)?;
        check("end position", self.end.position)?;
        check_heading("support heading", self.support.heading_deg)?;
        check_heading("start heading", self.start.heading_deg)?;
        check_heading("end heading", self.end.heading_deg)?;
        Ok(())
    }

    /// The target in the support foot's frame.
    pub fn local(&self) -> LocalTarget {
        let f = self.support.frame();
        LocalTarget {
            action: self.action,
            behaviour: self.behaviour,
            end: f.to_local(self.end.position),
            end_heading_deg: wrap_deg(self.end.heading_deg - self.support.heading_deg),
            start: f.to_local(self.start.position),
            start_heading_deg: wrap_deg(self.start.heading_deg - self.support.heading_deg),
        }
    }

    /// The target a recorded step meets: its support plant, its start and
    /// end plants (moved from the support frame to the world) and its label.
    /// `None` for open steps (no `p_start`).
    pub fn from_record(step: &StepRecord) -> Option<TargetStep> {
        let p_start = step.p_start?;
        let f = step.support_frame;
        let world = |position: DVec3, heading: f64| {
            Footprint::new(f.to_world(position), wrap_deg(heading + f.heading_deg))
        };
        Some(TargetStep {
            action: step.action,
            support: Footprint::new(f.origin, f.heading_deg),
            start: world(p_start.position, p_start.heading_deg),
            end: world(step.p_end.position, step.p_end.heading_deg),
            behaviour: step.label,
        })
    }
}

/// Parses a behaviour name (`walk`, `run-turn`, …, as in footprint files;
/// also the manifest's `sidestep` and `hop-one-foot`).
pub fn parse_behaviour(name: &str) -> Result<StepLabel, BlendError> {
    let n = name.trim().to_ascii_lowercase();
    let alias = match n.as_str() {
        "sidestep" => Some(StepLabel::SideStep),
        "hop-one-foot" => Some(StepLabel::Hop),
        _ => None,
    };
    alias
        .or_else(|| StepLabel::ALL.into_iter().find(|l| l.name() == n))
        .ok_or_else(|| BlendError::UnknownBehaviour {
            name: name.to_owned(),
            known: StepLabel::ALL
                .iter()
                .map(|l| l.name())
                .collect::<Vec<_>>()
                .join(", "),
        })
}

/// Behaviours whose steps may stand in for each other when a behaviour has
/// no example of its own (`LabelMatch::Family`): the walking family with
/// standing (walk, walk-turn, walk-back, side-step, stand) and the running
/// family (run, run-turn), in `StepLabel::ALL` order
/// ([`step_db::steps::Family`]). Jumps, hops, leaps and stairs only match
/// themselves.
pub fn family(label: StepLabel) -> &'static [StepLabel] {
    use StepLabel::*;
    const WALKING_OR_STANDING: &[StepLabel] = &[Walk, WalkTurn, WalkBack, SideStep, Stand];
    static LABELS: [StepLabel; StepLabel::ALL.len()] = StepLabel::ALL;
    match label.family() {
        Family::Walking | Family::Standing => WALKING_OR_STANDING,
        Family::Running => Family::Running.labels(),
        Family::Jumping | Family::Stairs => LABELS
            .iter()
            .find(|l| **l == label)
            .map_or(&[], std::slice::from_ref),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn families_that_stand_in_for_each_other() {
        let walking: Vec<StepLabel> = [Family::Walking, Family::Standing]
            .into_iter()
            .flat_map(|f| f.labels().iter().copied())
            .collect();
        for l in StepLabel::ALL {
            let expected: Vec<StepLabel> = match l.family() {
                Family::Walking | Family::Standing => walking.clone(),
                Family::Running => vec![StepLabel::Run, StepLabel::RunTurn],
                Family::Jumping | Family::Stairs => vec![l],
            };
            assert_eq!(family(l), expected.as_slice(), "{l}");
        }
    }
}
