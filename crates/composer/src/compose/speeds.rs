//! Speed planning (Section 4.2): a target root speed per step, and the time
//! scaling of a blended step towards it inside a transition window (a
//! walking or running step only: jumps and leaps are never scaled, a
//! ballistic flight has one duration).
//!
//! Why the first two footprints plan as standing and footprint times are not
//! used: docs/decisions/compose-speed-plan.md.

use super::error::ComposeError;
use super::options::SpeedOptions;
use super::plan::PlannedStep;
use super::rules::has_flight;
use super::stitch::{Timed, retime};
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

    /// `step` (blended as `label`) time-scaled towards its target speed
    /// when it is inside a transition window, and the scale (1: unchanged).
    /// Only steps without a flight, with a target above 0.05 m/s and a
    /// touch-down after their first frame are scaled: by the blended root
    /// speed over the target, clamped to `options.run_time_scale` for
    /// running steps and `options.time_scale` for the others.
    pub fn time_scale(
        &self,
        step: Timed,
        s: &PlannedStep,
        label: StepLabel,
        carrier: usize,
        options: &SpeedOptions,
    ) -> Result<(Timed, f64), ComposeError> {
        let mut step = step;
        let mut scale = 1.0;
        if let Some(p) = &self.profile {
            let (target_v, own_v) = (p[s.end], self.base[s.end]);
            let in_window = (target_v - own_v).abs() > 1e-6;
            if in_window && !has_flight(label) && target_v > 0.05 && step.touchdown > 0 {
                let c0 = step.clip.frame_translations(0)[carrier];
                let c1 = step.clip.frame_translations(step.touchdown)[carrier];
                let d = (c1 - c0).with_y(0.0).length();
                let blended_v = d / (step.touchdown as f64 * step.clip.frame_time());
                let (lo, hi) = if label.family() == Family::Running {
                    options.run_time_scale
                } else {
                    options.time_scale
                };
                scale = (blended_v / target_v).clamp(lo, hi);
                step = retime(&step, scale).map_err(|m| ComposeError::Stage {
                    stage: "time scaling",
                    message: format!("step to footprint {}: {m}", s.end),
                })?;
            }
        }
        Ok((step, scale))
    }
}
