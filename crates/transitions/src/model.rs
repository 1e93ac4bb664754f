//! What the composer asks: how many steps a change of behaviour takes and
//! the root speed to aim for at each of them.
//!
//! - [`TransitionModel`]: origin and target behaviour and the speed of
//!   each → a [`TransitionPlan`] (speeds per step, and the step where the
//!   target behaviour starts).
//! - The default model is [`crate::TransitionGraphs`] (the learned graphs,
//!   their reversals, then the fallbacks); [`LinearRamp`] is the baseline.
//! - [`speed_profile`]: per-step behaviour labels of a footprint sequence →
//!   per-step target root speed.
//!
//! **Fitting a graph to the given speeds.** A graph's mean speeds are the
//! data's; the composer's character may walk or run at other speeds. The
//! graph's shape is kept and its ends are moved onto the given speeds: with
//! `m_0 … m_{n-1}` the graph and `w_i = i / (n-1)`,
//! `v_i = m_i + (1 − w_i)(u_from − m_0) + w_i (u_to − m_{n-1})`, so the
//! first step is at the origin speed, the last at the target speed, and the
//! deviation of the graph from the straight line between its ends is kept.
//! Speeds are clamped at 0. (A one-step graph gives its single step the
//! target speed, or the origin speed if its onset is after it.)
//!
//! **Ramps.** `n ≥ 2` steps from `u_from` to `u_to` in equal increments,
//! `v_i = u_from + (u_to − u_from) · i / (n − 1)`; the target behaviour
//! starts at step `n / 2` (rounded down): half of the change is made before
//! the behaviour changes, half after.

use crate::TransitionError;
use crate::behaviour::Behaviour;
use crate::graph::TransitionGraph;
use serde::{Deserialize, Serialize};

/// Guard against degenerate data or speeds: a ramp (a fallback or a
/// [`LinearRamp`]) longer than this is an error, not an allocation.
pub const MAX_RAMP_STEPS: usize = 1000;

/// How a plan was made.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PlanKind {
    /// Origin and target are the same: no transition.
    Same,
    /// A graph learned from recordings of this transition.
    Learned,
    /// The learned graph of the inverse transition, reversed.
    Reversed,
    /// No data: the speeds are similar, the behaviour changes in one step.
    Direct,
    /// No data: a linear ramp (see [`crate::TransitionGraphs`]).
    Ramp,
    /// The baseline model's fixed ramp.
    Baseline,
}

impl PlanKind {
    /// A short description, in words (e.g. `reversed inverse`).
    pub fn name(self) -> &'static str {
        match self {
            PlanKind::Same => "same behaviour",
            PlanKind::Learned => "learned",
            PlanKind::Reversed => "reversed inverse",
            PlanKind::Direct => "direct",
            PlanKind::Ramp => "ramp",
            PlanKind::Baseline => "baseline ramp",
        }
    }
}

/// The speed profile of one transition.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TransitionPlan {
    /// The origin behaviour.
    pub from: Behaviour,
    /// The target behaviour.
    pub to: Behaviour,
    /// Target root speed at each step of the transition, m/s.
    pub speeds: Vec<f64>,
    /// Index in `speeds` of the first step of the target behaviour
    /// (`0..=speeds.len()`); the steps before it are the origin's last.
    pub onset: usize,
    /// How the plan was made.
    pub kind: PlanKind,
}

impl TransitionPlan {
    /// Number of steps the transition takes.
    pub fn steps(&self) -> usize {
        self.speeds.len()
    }
}

/// A model of behaviour transitions.
pub trait TransitionModel {
    /// The transition from `from` at `from_speed` to `to` at `to_speed`
    /// (m/s, finite and non-negative; others are errors). Between different
    /// behaviours the plan has at least one step, its first step at
    /// `from_speed` and its last at `to_speed` (a one-step plan: at
    /// `to_speed` when its onset is 0, else at `from_speed`), so that
    /// [`speed_profile`] joins it to the steps around it without a jump;
    /// [`crate::conformance`] checks this.
    fn plan(
        &self,
        from: Behaviour,
        from_speed: f64,
        to: Behaviour,
        to_speed: f64,
    ) -> Result<TransitionPlan, TransitionError>;
}

/// Checks a speed given to a model.
pub fn check_speed(what: &'static str, value: f64) -> Result<f64, TransitionError> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(TransitionError::BadSpeed { what, value })
    }
}

/// `n` speeds in equal increments from `a` to `b` (`n ≥ 2`).
pub(crate) fn ramp(a: f64, b: f64, n: usize) -> Vec<f64> {
    match n {
        0 => Vec::new(),
        1 => vec![b],
        // The last step is exactly `b`.
        _ => (0..n)
            .map(|i| {
                if i + 1 == n {
                    b
                } else {
                    a + (b - a) * i as f64 / (n - 1) as f64
                }
            })
            .collect(),
    }
}

/// The graph's speeds with its ends moved onto the given speeds (see the
/// module documentation).
pub fn fit(graph: &TransitionGraph, from_speed: f64, to_speed: f64) -> Vec<f64> {
    let m = graph.means();
    let n = m.len();
    match n {
        0 => Vec::new(),
        1 => vec![if graph.onset == 0 {
            to_speed
        } else {
            from_speed
        }],
        _ => {
            let (first, last) = (m[0], m[n - 1]);
            m.iter()
                .enumerate()
                .map(|(i, &v)| {
                    let w = i as f64 / (n - 1) as f64;
                    (v + (1.0 - w) * (from_speed - first) + w * (to_speed - last)).max(0.0)
                })
                .collect()
        }
    }
}

/// The baseline: a linear speed ramp over a fixed number of steps, for
/// every pair of behaviours.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct LinearRamp {
    steps: usize,
}

impl LinearRamp {
    /// A ramp of `steps` steps (at least 2, at most
    /// [`MAX_RAMP_STEPS`]).
    pub fn new(steps: usize) -> Result<LinearRamp, TransitionError> {
        if !(2..=MAX_RAMP_STEPS).contains(&steps) {
            return Err(TransitionError::RampSteps(steps));
        }
        Ok(LinearRamp { steps })
    }

    /// The number of steps of every plan between different behaviours.
    pub fn steps(&self) -> usize {
        self.steps
    }
}

impl TransitionModel for LinearRamp {
    fn plan(
        &self,
        from: Behaviour,
        from_speed: f64,
        to: Behaviour,
        to_speed: f64,
    ) -> Result<TransitionPlan, TransitionError> {
        let (a, b) = (
            check_speed("origin", from_speed)?,
            check_speed("target", to_speed)?,
        );
        // A deserialised ramp has not been through `new`.
        let checked = LinearRamp::new(self.steps)?;
        if from == to {
            return Ok(TransitionPlan {
                from,
                to,
                speeds: Vec::new(),
                onset: 0,
                kind: PlanKind::Same,
            });
        }
        Ok(TransitionPlan {
            from,
            to,
            speeds: ramp(a, b, checked.steps),
            onset: checked.steps / 2,
            kind: PlanKind::Baseline,
        })
    }
}

/// The target root speed at every step of a footprint sequence.
///
/// `labels[i]` is the behaviour of step `i`; `speed_of` gives each
/// behaviour's own speed (e.g. [`crate::TransitionGraphs::typical_speed`]).
/// Outside transitions a step gets its behaviour's speed. At each change
/// of behaviour (step `b` is the first of the new one) the model's plan is
/// placed so that its onset falls on `b`; its steps are kept only between
/// the previous change and the next one (or the sequence's ends). Where
/// the windows of two neighbouring changes overlap, the step gets the mean
/// of their speeds.
pub fn speed_profile(
    model: &dyn TransitionModel,
    labels: &[Behaviour],
    speed_of: &dyn Fn(Behaviour) -> Result<f64, TransitionError>,
) -> Result<Vec<f64>, TransitionError> {
    let n = labels.len();
    let mut base = Vec::with_capacity(n);
    for &b in labels {
        base.push(check_speed("behaviour", speed_of(b)?)?);
    }
    let changes: Vec<usize> = (1..n).filter(|&i| labels[i] != labels[i - 1]).collect();
    let mut sum = vec![0.0; n];
    let mut count = vec![0usize; n];
    for (k, &b) in changes.iter().enumerate() {
        let lo = if k == 0 { 0 } else { changes[k - 1] };
        let hi = changes.get(k + 1).copied().unwrap_or(n);
        let plan = model.plan(labels[b - 1], base[b - 1], labels[b], base[b])?;
        for (j, &v) in plan.speeds.iter().enumerate() {
            let Some(idx) = (b + j).checked_sub(plan.onset) else {
                continue;
            };
            if (lo..hi).contains(&idx) {
                sum[idx] += check_speed("planned", v)?;
                count[idx] += 1;
            }
        }
    }
    Ok((0..n)
        .map(|i| {
            if count[i] > 0 {
                sum[i] / count[i] as f64
            } else {
                base[i]
            }
        })
        .collect())
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used)] // test code
    use super::*;
    use Behaviour::*;

    fn typical(b: Behaviour) -> Result<f64, TransitionError> {
        match b {
            Walk => Ok(1.0),
            Run => Ok(3.0),
            Jump => Ok(2.0),
            other => Err(TransitionError::NoTypicalSpeed(other)),
        }
    }

    #[test]
    fn the_baseline_ramps_over_its_steps_around_the_change() {
        let m = LinearRamp::new(5).unwrap();
        let p = m.plan(Walk, 1.0, Run, 3.0).unwrap();
        assert_eq!(p.speeds, vec![1.0, 1.5, 2.0, 2.5, 3.0]);
        assert_eq!(p.onset, 2);
        assert_eq!(p.kind, PlanKind::Baseline);
        let labels = [Walk, Walk, Walk, Walk, Run, Run, Run, Run];
        let v = speed_profile(&m, &labels, &typical).unwrap();
        assert_eq!(v, vec![1.0, 1.0, 1.0, 1.5, 2.0, 2.5, 3.0, 3.0]);
        assert!(LinearRamp::new(1).is_err());
        assert_eq!(m.plan(Run, 3.0, Run, 3.0).unwrap().steps(), 0);
    }

    #[test]
    fn windows_stop_at_the_neighbouring_changes_and_overlaps_are_averaged() {
        let m = LinearRamp::new(3).unwrap();
        // run, run, jump, run, run: run → jump puts [3 | 2.5, 2] on steps
        // 1..=3 but may not reach step 3 (the next change); jump → run puts
        // [2 | 2.5, 3] on steps 2..=4; step 2 gets the mean of 2.5 and 2.
        let v = speed_profile(&m, &[Run, Run, Jump, Run, Run], &typical).unwrap();
        assert_eq!(v, vec![3.0, 3.0, 2.25, 2.5, 3.0]);
        // At the sequence's start and end the plan's outer steps are dropped.
        let v = speed_profile(&m, &[Jump, Run], &typical).unwrap();
        assert_eq!(v, vec![2.0, 2.5]);
        let five = LinearRamp::new(5).unwrap();
        let v = speed_profile(&five, &[Walk, Run, Run, Run], &typical).unwrap();
        assert_eq!(v, vec![1.5, 2.0, 2.5, 3.0]);
    }

    #[test]
    fn bad_speeds_and_unknown_behaviours_are_errors() {
        let m = LinearRamp::new(3).unwrap();
        let e = m.plan(Walk, f64::NAN, Run, 3.0).unwrap_err();
        assert!(e.to_string().contains("origin speed NaN"), "{e}");
        assert!(m.plan(Walk, 1.0, Run, -1.0).is_err());
        let e = speed_profile(&m, &[Walk, Stairs], &typical).unwrap_err();
        assert!(e.to_string().contains("stairs"), "{e}");
        assert!(speed_profile(&m, &[], &typical).unwrap().is_empty());
    }
}
