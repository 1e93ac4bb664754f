//! The properties every [`TransitionModel`] must have, as plain functions
//! that return `Err(message)` on a violation (the shape of
//! `blend::conformance`). `tests/model_properties.rs` runs them through one
//! macro against every model of this crate with random behaviours and
//! speeds; a new model gets the same checks by adding one line there, or by
//! calling these from its own tests.
//!
//! - [`plans_are_well_formed`]: a plan between two behaviours at valid
//!   speeds names them, and its speeds are finite and non-negative, with
//!   its onset at most its length.
//! - [`runs_between_the_given_speeds`]: a plan between two different
//!   behaviours has at least one step; a plan of two or more steps starts
//!   at the origin speed and ends at the target speed; a plan of one step is
//!   at the target speed when its onset is 0, else at the origin speed.
//!   This is the convention of [`TransitionModel`] (its docs): the plan
//!   includes both end speeds, so `speed_profile` joins it to the steps
//!   around it without a jump. (A model that lists only the steps in
//!   between fails it; state that in its docs if it is deliberate.)
//! - [`rejects_bad_speeds`]: a NaN, infinite or negative origin or target
//!   speed is an error.

use crate::Behaviour;
use crate::model::{TransitionModel, TransitionPlan};

/// Speeds closer than this (relative, plus as much absolute) are equal.
const SPEED_EPS: f64 = 1e-9;

/// What a model is asked: the transition from `from` at `from_speed` to
/// `to` at `to_speed` (m/s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Request {
    /// The origin behaviour.
    pub from: Behaviour,
    /// The origin's root speed, m/s.
    pub from_speed: f64,
    /// The target behaviour.
    pub to: Behaviour,
    /// The target's root speed, m/s.
    pub to_speed: f64,
}

impl std::fmt::Display for Request {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} at {} m/s → {} at {} m/s",
            self.from, self.from_speed, self.to, self.to_speed
        )
    }
}

impl Request {
    fn plan(&self, m: &dyn TransitionModel) -> Result<TransitionPlan, crate::TransitionError> {
        m.plan(self.from, self.from_speed, self.to, self.to_speed)
    }
}

/// The plan for `r` (valid speeds) names both behaviours, has only finite,
/// non-negative speeds and an onset within `0..=len`.
pub fn plans_are_well_formed(
    m: &dyn TransitionModel,
    r: Request,
) -> Result<TransitionPlan, String> {
    let p = r.plan(m).map_err(|e| format!("{r}: {e}"))?;
    if p.from != r.from || p.to != r.to {
        return Err(format!("{r}: the plan is of {} → {}", p.from, p.to));
    }
    if let Some(v) = p.speeds.iter().find(|v| !(v.is_finite() && **v >= 0.0)) {
        return Err(format!("{r}: a planned speed of {v} m/s"));
    }
    if p.onset > p.speeds.len() {
        return Err(format!(
            "{r}: onset {} of a plan of {} steps",
            p.onset,
            p.speeds.len()
        ));
    }
    Ok(p)
}

/// [`plans_are_well_formed`], and the plan starts at the origin speed and
/// ends at the target speed (see the module docs for one-step plans).
pub fn runs_between_the_given_speeds(m: &dyn TransitionModel, r: Request) -> Result<(), String> {
    let p = plans_are_well_formed(m, r)?;
    let near = |a: f64, b: f64| (a - b).abs() <= SPEED_EPS * (1.0 + b.abs());
    match p.speeds.as_slice() {
        [] if r.from != r.to => Err(format!("{r}: a plan of no steps")),
        [] => Ok(()),
        [only] => {
            let want = if p.onset == 0 {
                r.to_speed
            } else {
                r.from_speed
            };
            if near(*only, want) {
                Ok(())
            } else {
                Err(format!(
                    "{r}: its one step (onset {}) is at {only} m/s, not {want}",
                    p.onset
                ))
            }
        }
        [first, .., last] => {
            if near(*first, r.from_speed) && near(*last, r.to_speed) {
                Ok(())
            } else {
                Err(format!(
                    "{r}: the plan runs from {first} to {last} m/s ({:?})",
                    p.speeds
                ))
            }
        }
    }
}

/// `r` with a NaN, infinite or negative origin or target speed in place of
/// its own is an error.
pub fn rejects_bad_speeds(m: &dyn TransitionModel, r: Request) -> Result<(), String> {
    for bad in [f64::NAN, f64::INFINITY, -1.0] {
        for broken in [
            Request {
                from_speed: bad,
                ..r
            },
            Request { to_speed: bad, ..r },
        ] {
            if let Ok(p) = broken.plan(m) {
                return Err(format!("{broken} was planned: {:?}", p.speeds));
            }
        }
    }
    Ok(())
}
