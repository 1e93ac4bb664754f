//! Which captured steps are rough where steps are joined: a step whose own
//! capture is abrupt next to its joins brings that into every blend it
//! dominates, so the composer leaves it out of blending
//! ([`smooth_join_candidates`]) and `stepwise db-info` counts them
//! ([`crate::database::Database::summary`]).

use blend::CandidateSet;
use mocap_io::Side;
use step_db::steps::StepLabel;

/// Steps whose own capture is abrupt where steps are joined are left out of
/// blending ([`smooth_join_candidates`]): those whose
/// `join_accel` exceeds this many times the database's `frame_accel_p99`.
/// It is the composition's own bar (a join's largest joint acceleration at
/// most 1.2× the real clips' 99th percentile): a step over it at its own
/// joins brings that into every blend it dominates.
/// Why: docs/decisions/compose-rough-joins.md.
pub const ROUGH_JOIN_RATIO: f64 = 1.2;

/// A behaviour keeps its rough-join steps for an action foot when fewer
/// than this many of its candidates for that foot would be left (a blend
/// needs a polygon of up to four examples).
pub(crate) const MIN_SMOOTH_STEPS: usize = 4;

/// True when `step` is rough at its joins: its `join_accel` is above
/// `ratio` × `db`'s `frame_accel_p99` (never when the database has no p99).
pub(crate) fn rough_at_joins(
    step: &step_db::steps::StepRecord,
    db: &step_db::db::StepDatabase,
    ratio: f64,
) -> bool {
    let limit = ratio * db.frame_accel_p99;
    limit > 0.0 && step.join_accel > limit
}

/// The candidates of `candidates` whose steps are not rough at their joins
/// (`rough_at_joins`), unless their behaviour label would keep fewer than
/// `MIN_SMOOTH_STEPS` candidates for their action foot (then that group
/// keeps all of its own).
pub fn smooth_join_candidates(
    candidates: &CandidateSet,
    db: &step_db::db::StepDatabase,
    ratio: f64,
) -> CandidateSet {
    let rough = |st: &step_db::steps::StepRecord| rough_at_joins(st, db, ratio);
    let mut smooth: std::collections::HashMap<(StepLabel, Side), usize> = Default::default();
    for c in candidates.candidates().iter().filter(|c| !rough(&c.step)) {
        *smooth.entry((c.step.label, c.step.action)).or_default() += 1;
    }
    candidates.filtered(|st| {
        !rough(st) || smooth.get(&(st.label, st.action)).copied().unwrap_or(0) < MIN_SMOOTH_STEPS
    })
}
