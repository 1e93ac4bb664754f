//! Speed planning (Section 4.2): a target root speed per step, and the time
//! scaling of a blended step towards it inside a transition window (a
//! walking or running step only: jumps and leaps are never scaled, a
//! ballistic flight has one duration).
//!
//! Why the first two footprints plan as standing and footprint times are not
//! used: docs/decisions/compose-speed-plan.md.

use super::options::SpeedOptions;
use super::plan::PlannedStep;
use super::rules::has_flight;
use super::stitch::{Timed, side_index};
use glam::DVec3;
use mocap_io::Side;
use patterns::Classification;
use step_db::steps::{Family, StepLabel};
use transitions::{Behaviour, TransitionGraphs, TransitionModel, speed_profile};

/// The speed plan of a path.
pub(crate) struct SpeedPlan {
    /// Per footprint, the target root speed (m/s); `None` when the model
    /// gave no plan (then no step is time-scaled).
    pub profile: Option<Vec<f64>>,
    /// Per footprint, the typical speed of its behaviour in the database
    /// (empty without a profile): a step is inside a transition window
    /// where its target differs from this.
    pub base: Vec<f64>,
    /// The report note when there is no plan.
    pub note: Option<String>,
}

impl SpeedPlan {
    /// Plans the speeds of `labels` with `model`, from the behaviours'
    /// typical speeds in `graphs` (standing 0; stairs as walking and a leap
    /// as running when the data has none of them). A model that fails
    /// gives no plan and a note, not an error.
    pub fn new(
        labels: &[Classification],
        model: &dyn TransitionModel,
        graphs: &TransitionGraphs,
    ) -> SpeedPlan {
        let behaviours: Vec<Behaviour> = labels
            .iter()
            .map(|c| Behaviour::of_label(c.label))
            .collect();
        // Behaviours the data has no steps of: standing has speed 0,
        // adapted stairs walk, a leap without examples is a long running step.
        let speed_of = |b: Behaviour| match graphs.typical_speed(b) {
            Err(_) if b == Behaviour::Stand => Ok(0.0),
            Err(_) if b == Behaviour::Stairs => graphs.typical_speed(Behaviour::Walk),
            Err(_) if b == Behaviour::Leap => graphs.typical_speed(Behaviour::Run),
            other => other,
        };
        let (profile, base, note) = match speed_profile(model, &behaviours, &speed_of) {
            Ok(p) => {
                let base: Vec<f64> = behaviours
                    .iter()
                    .map(|&b| speed_of(b).unwrap_or(0.0))
                    .collect();
                (Some(p), base, None)
            }
            Err(e) => (
                None,
                Vec::new(),
                Some(format!(
                    "no speed plan, steps keep their blended timing: {e}"
                )),
            ),
        };
        SpeedPlan {
            profile,
            base,
            note,
        }
    }

    /// The target speed of the step onto footprint `end` (`None`: no plan).
    pub fn target(&self, end: usize) -> Option<f64> {
        self.profile.as_ref().map(|p| p[end])
    }

    /// The time scale (1: unchanged) that plays `step` (blended as
    /// `label`) towards its target speed when it is inside a transition
    /// window. Only steps without a flight, with a target above 0.05 m/s
    /// and a touch-down after their first frame are scaled: by the blended
    /// root speed over the target, clamped to `options.run_time_scale` for
    /// running steps and `options.time_scale` for the others.
    pub fn time_scale(
        &self,
        step: &Timed,
        s: &PlannedStep,
        label: StepLabel,
        carrier: usize,
        options: &SpeedOptions,
    ) -> f64 {
        let Some(p) = &self.profile else { return 1.0 };
        let (target_v, own_v) = (p[s.end], self.base[s.end]);
        let in_window = (target_v - own_v).abs() > 1e-6;
        if !(in_window && !has_flight(label) && target_v > 0.05 && step.touchdown > 0) {
            return 1.0;
        }
        let c0 = step.clip.frame_translations(0)[carrier];
        let c1 = step.clip.frame_translations(step.touchdown)[carrier];
        let d = (c1 - c0).with_y(0.0).length();
        let blended_v = d / (step.touchdown as f64 * step.clip.frame_time());
        let (lo, hi) = if label.family() == Family::Running {
            options.run_time_scale
        } else {
            options.time_scale
        };
        (blended_v / target_v).clamp(lo, hi)
    }
}

/// The least distance (m) by which the footprints must ask an action foot
/// to travel farther than `reach_slack` × its blend's travel before its
/// step is slowed for it: a foot the blend barely moves (a turn on the
/// spot) is not slowed for a few centimetres.
pub(crate) const REACH_MIN_EXCESS_M: f64 = 0.05;

/// The time (as a factor of the blended step's, above 1) that a step's
/// action foot needs for its footprints (`SpeedOptions::reach_time_scale`):
/// the horizontal distance from footprint `start` to `end` over the blended
/// foot's travel (ankle joint `ankle`, foot `side`) from frame 0 to the
/// touch-down, divided by `options.reach_slack`, at most
/// `options.reach_time_scale`. `None` (no need) when the footprints ask
/// less than [`REACH_MIN_EXCESS_M`] more than `reach_slack` × that travel,
/// for a step with a flight (its label's or its blend's: a ballistic
/// flight has one duration), one whose action foot is not down at frame
/// 0, and one whose travel is not a number.
pub(crate) fn reach_scale(
    step: &Timed,
    (start, end): (DVec3, DVec3),
    (ankle, side): (usize, Side),
    label: StepLabel,
    options: &SpeedOptions,
) -> Option<f64> {
    let frames = step.clip.frame_count();
    if has_flight(label)
        || !step.flights.is_empty()
        || options.reach_time_scale <= 1.0
        || step.touchdown == 0
        || frames == 0
        || !step.contact.first().is_some_and(|c| c[side_index(side)])
    {
        return None;
    }
    let mut pose = mocap_io::fk::Pose::for_skeleton(step.clip.skeleton());
    let mut at = |f: usize| {
        pose.compute(&step.clip, f.min(frames - 1));
        pose.positions[ankle].with_y(0.0)
    };
    let blended = (at(step.touchdown) - at(0)).length();
    let required = (end - start).with_y(0.0).length();
    let allowed = options.reach_slack * blended;
    if !(required.is_finite() && allowed.is_finite()) || required - allowed < REACH_MIN_EXCESS_M {
        return None;
    }
    Some((required / allowed.max(1e-3)).clamp(1.0, options.reach_time_scale))
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used)]
    use super::*;
    use mocap_io::Clip;
    use step_db::contact::Interval;

    /// A hip with one leg whose foot (joint 1, 0.9 m below) travels `d`
    /// metres forward from frame 0 to frame 10 (the touch-down), the left
    /// foot down at frame 0 when `down`.
    fn step(d: f64, down: bool) -> Timed {
        let bvh = "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n  JOINT LeftFoot\n  {\n    OFFSET 0 -0.9 0\n    CHANNELS 3 Zrotation Xrotation Yrotation\n    End Site\n    {\n      OFFSET 0 0 0.1\n    }\n  }\n}\nMOTION\nFrames: 1\nFrame Time: 0.0333333\n0 0.9 0 0 0 0 0 0 0\n";
        let skeleton = mocap_io::bvh::read_str(bvh)
            .unwrap()
            .clip
            .skeleton()
            .clone();
        let frames = 11;
        let mut t = Vec::new();
        let mut r = Vec::new();
        for f in 0..frames {
            t.push(DVec3::new(0.0, 0.9, d * f as f64 / 10.0));
            t.push(DVec3::new(0.0, -0.9, 0.0));
            r.extend([glam::DQuat::IDENTITY; 2]);
        }
        let clip = Clip::from_poses(skeleton, 1.0 / 30.0, frames, t, r).unwrap();
        let mut contact = vec![[false, true]; frames];
        contact[0][0] = down;
        Timed {
            clip,
            contact,
            liftoff: 1,
            touchdown: 10,
            flights: Vec::new(),
        }
    }

    fn need(step: &Timed, required: f64, label: StepLabel) -> Option<f64> {
        reach_scale(
            step,
            (DVec3::ZERO, DVec3::new(0.0, 0.0, required)),
            (1, Side::Left),
            label,
            &SpeedOptions::default(),
        )
    }

    #[test]
    fn the_reach_scale_is_the_travel_asked_over_the_blends() {
        let s = step(0.5, true);
        // 0.7 m asked, 0.5 × 1.2 = 0.6 allowed: 0.7 / 0.6.
        let n = need(&s, 0.7, StepLabel::Walk).expect("slowed");
        assert!((n - 0.7 / 0.6).abs() < 1e-9, "{n}");
        // Capped at `reach_time_scale`.
        assert_eq!(need(&s, 2.0, StepLabel::SideStep), Some(1.5));
        // Within the slack, or under `REACH_MIN_EXCESS_M` beyond it: none.
        assert_eq!(need(&s, 0.6, StepLabel::Walk), None);
        assert_eq!(need(&s, 0.64, StepLabel::Walk), None);
        // A foot the blend barely moves is not slowed for a few centimetres.
        assert_eq!(need(&step(0.005, true), 0.05, StepLabel::WalkTurn), None);
    }

    #[test]
    fn steps_with_a_flight_or_a_foot_already_up_are_not_slowed() {
        let s = step(0.5, true);
        assert_eq!(need(&s, 1.0, StepLabel::JumpOneFoot), None, "a jump");
        let mut flying = s.clone();
        flying.flights = vec![Interval { start: 4, end: 6 }];
        assert_eq!(need(&flying, 1.0, StepLabel::Run), None, "a run's flight");
        assert_eq!(
            need(&step(0.5, false), 1.0, StepLabel::Walk),
            None,
            "foot up"
        );
        let mut none = s.clone();
        none.touchdown = 0;
        assert_eq!(need(&none, 1.0, StepLabel::Walk), None, "touch-down at 0");
        let mut empty = s.clone();
        empty.contact.clear();
        assert_eq!(need(&empty, 1.0, StepLabel::Walk), None, "no contacts");
        assert_eq!(need(&s, f64::NAN, StepLabel::Walk), None, "NaN");
        let off = SpeedOptions {
            reach_time_scale: 1.0,
            ..SpeedOptions::default()
        };
        let r = reach_scale(
            &s,
            (DVec3::ZERO, DVec3::new(0.0, 0.0, 1.0)),
            (1, Side::Left),
            StepLabel::Walk,
            &off,
        );
        assert_eq!(r, None, "turned off");
    }
}
