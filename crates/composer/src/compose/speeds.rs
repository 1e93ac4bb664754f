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
use super::stitch::Timed;
use glam::DVec3;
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

/// The time scale (1: unchanged) that gives a step's action foot the time
/// its footprints ask for (`SpeedOptions::reach_time_scale`): the
/// horizontal distance from footprint `start` to `end` over the blended
/// foot's (ankle joint `ankle`, on `side`: 0 left, 1 right) travel from
/// frame 0 to the touch-down, divided by `options.reach_slack` and clamped
/// to 1..=`options.reach_time_scale`, so that the cleanup's correction
/// rides on a swing of the blend's own speed. A step with a flight (its
/// label's or its blend's: a ballistic flight has one duration), or whose
/// action foot is not down at frame 0, is never scaled.
pub(crate) fn reach_scale(
    step: &Timed,
    (start, end): (DVec3, DVec3),
    (ankle, side): (usize, usize),
    label: StepLabel,
    options: &SpeedOptions,
) -> f64 {
    let frames = step.clip.frame_count();
    if has_flight(label)
        || !step.flights.is_empty()
        || options.reach_time_scale <= 1.0
        || step.touchdown == 0
        || frames == 0
        || !step.contact.first().is_some_and(|c| c[side])
    {
        return 1.0;
    }
    let mut pose = mocap_io::fk::Pose::for_skeleton(step.clip.skeleton());
    let mut at = |f: usize| {
        pose.compute(&step.clip, f.min(frames - 1));
        pose.positions[ankle].with_y(0.0)
    };
    let blended = (at(step.touchdown) - at(0)).length();
    let required = (end - start).with_y(0.0).length();
    (required / blended.max(1e-3) / options.reach_slack).clamp(1.0, options.reach_time_scale)
}
