//! The swappable stage: [`BlendSolver`], the job it runs on and what it returns.

use crate::candidates::{CandidateSet, LabelMatch, Landing, Pool};
use crate::error::BlendError;
use crate::synth::{BlendedStep, Plan};
use crate::target::{LocalTarget, TargetStep};
use glam::{DVec2, DVec3};
use mocap_io::geometry::{wrap_deg, yaw_deg};
use serde::{Deserialize, Serialize};

/// How closely a solver's [`BlendSolver::run`] promises to land the foot
/// (forward kinematics of the blended step) on a target inside the convex
/// hull of nearby examples ([`crate::conformance::inside_target`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Tolerance {
    /// Horizontal ankle position, metres.
    pub position_m: f64,
    /// Heading of the foot, degrees.
    pub heading_deg: f64,
}

/// One example of a blend and its weight.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ExampleWeight {
    /// Index into [`CandidateSet::candidates`].
    pub candidate: usize,
    /// The step's id in its database.
    pub step: usize,
    /// Its blend weight (the weights of a selection sum to 1).
    pub weight: f64,
}

/// Which joint a blend polygon encloses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum PolygonJoint {
    /// The action foot's ankle.
    Ankle,
    /// The action foot's toe.
    Toe,
}

/// A blend polygon of the paper's extraction (Figure 2).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Polygon {
    /// The joint whose landing positions are its vertices.
    pub joint: PolygonJoint,
    /// Candidate indices of its vertices.
    pub examples: Vec<usize>,
    /// Interpolation weights of the vertices (sum 1).
    pub weights: Vec<f64>,
    /// The target point is inside the polygon.
    pub encloses_position: bool,
    /// The vertices' headings lie on both sides of the target heading.
    pub encloses_heading: bool,
}

/// What a solver decides: examples and weights, and whether the target was
/// reachable.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Selection {
    /// Distinct examples with weights summing to 1.
    pub examples: Vec<ExampleWeight>,
    /// True when the target is reproduced by interpolation (inside the
    /// examples, as the solver defines it); false means the best blend the
    /// solver could find, with the residual in the result.
    pub enclosed: bool,
    /// The toe point the solver aimed at (support frame; y = 0).
    pub target_toe: DVec3,
    /// The paper solver's foot and toe polygons (empty for others).
    pub polygons: Vec<Polygon>,
    /// The paper solver's `v_1, v_2` of Eq. (1)–(3).
    pub mix: Option<[f64; 2]>,
}

/// How far a landing is from the target.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Residual {
    /// Horizontal distance of the ankle from the target footprint, metres.
    pub ankle_m: f64,
    /// Horizontal distance of the toe from the solver's target toe point.
    pub toe_m: f64,
    /// Heading error (landing − target), degrees, in (−180, 180].
    pub heading_deg: f64,
    /// Ground height of the blend (the examples' `p_end` heights, weighted)
    /// minus the target's, metres.
    pub height_m: f64,
}

impl Residual {
    fn between(l: &Landing, ground: f64, t: &LocalTarget, target_toe: DVec3) -> Residual {
        let xz = |v: DVec3| DVec2::new(v.x, v.z);
        Residual {
            ankle_m: (xz(l.ankle) - xz(t.end)).length(),
            toe_m: (xz(l.toe) - xz(target_toe)).length(),
            heading_deg: wrap_deg(l.heading_deg - t.end_heading_deg),
            height_m: ground - t.end.y,
        }
    }

    /// True when every value is finite.
    pub fn is_finite(&self) -> bool {
        self.ankle_m.is_finite()
            && self.toe_m.is_finite()
            && self.heading_deg.is_finite()
            && self.height_m.is_finite()
    }
}

/// Settings of a job that are not the solver's.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BlendOptions {
    /// Which behaviours' candidates the target may use.
    pub labels: LabelMatch,
    /// Rounds of residual feedback: the solver is run again with the target
    /// moved by the difference between the synthesised landing (forward
    /// kinematics) and its linear prediction, which corrects the
    /// nonlinearity of rotation blending; the best round is kept, and the
    /// feedback stops once landing and prediction agree within 0.5 mm.
    /// 0 = the solver's weights as they are.
    pub refine_iterations: usize,
    /// Leave out of each round's selection the examples the blend's key
    /// times would skip through ([`crate::synth::skipped_example`]), the
    /// others' weights scaled to sum to 1 again. Default on.
    /// Why: `docs/decisions/blend-skipped-examples.md`.
    pub drop_skipped: bool,
}

impl Default for BlendOptions {
    fn default() -> Self {
        BlendOptions {
            labels: LabelMatch::default(),
            refine_iterations: 2,
            drop_skipped: true,
        }
    }
}

/// One target step and the candidates it may use (ozz-style job: fill it,
/// [`BlendJob::validate`], then [`BlendJob::run`]).
#[derive(Debug, Clone, Copy)]
pub struct BlendJob<'a> {
    /// The step to synthesise (world).
    pub target: TargetStep,
    /// The examples it may blend.
    pub candidates: &'a CandidateSet,
    /// Settings that are not the solver's.
    pub options: BlendOptions,
}

/// The result of a job.
#[derive(Debug, Clone, PartialEq)]
pub struct BlendResult {
    /// The solver's [`BlendSolver::name`].
    pub solver: String,
    /// The target in the support frame.
    pub target: LocalTarget,
    /// The target's toe point: the end footprint plus the examples' foot
    /// length along its heading (support frame, y = 0).
    pub target_toe: DVec3,
    /// The target the kept round asked the solver for (the target moved by
    /// the feedback; equal to `target` in round 0).
    pub aim: LocalTarget,
    /// The kept round's examples and weights.
    pub selection: Selection,
    /// The weighted examples' landing parameters: what the weights promise.
    pub predicted: Landing,
    /// Forward kinematics of the blended step over its landing frames.
    pub landing: Landing,
    /// `predicted` against `aim`: the solver's own accuracy in its
    /// parameter space (before synthesis).
    pub predicted_residual: Residual,
    /// `landing` against the target: what the IK stage must close.
    pub residual: Residual,
    /// Feedback rounds run (see [`BlendOptions::refine_iterations`]).
    pub refinements: usize,
    /// The blended clip and its contacts (support frame).
    pub step: BlendedStep,
}

impl<'a> BlendJob<'a> {
    /// A job with default options.
    pub fn new(target: TargetStep, candidates: &'a CandidateSet) -> BlendJob<'a> {
        BlendJob {
            target,
            candidates,
            options: BlendOptions::default(),
        }
    }

    /// Checks the target (finite, within ±10 km) and that the candidates
    /// hold steps of its behaviour with its action foot.
    pub fn validate(&self) -> Result<(), BlendError> {
        self.target.validate()?;
        if self.options.refine_iterations > 16 {
            return Err(BlendError::BadSettings(format!(
                "refine_iterations = {} (at most 16)",
                self.options.refine_iterations
            )));
        }
        self.pool().map(|_| ())
    }

    /// The candidates of the target's behaviour and action foot.
    pub fn pool(&self) -> Result<Pool<'a>, BlendError> {
        self.candidates.pool(
            self.target.behaviour,
            self.target.action,
            self.options.labels,
        )
    }

    /// Validates, then runs `solver`.
    pub fn run(&self, solver: &dyn BlendSolver) -> Result<BlendResult, BlendError> {
        solver.run(self)
    }
}

/// A blending stage: extraction (which examples) and blending weights.
///
/// Implement [`BlendSolver::select`]; the provided [`BlendSolver::run`]
/// validates the job, calls `select`, synthesises the step (time
/// normalisation, rotation blending, contacts; [`crate::synth`]), runs the
/// residual feedback and measures the landing. Override `run` to replace
/// the synthesis too.
pub trait BlendSolver {
    /// A short name for reports.
    fn name(&self) -> &str;

    /// What the solver promises for targets inside its examples.
    fn tolerance(&self) -> Tolerance;

    /// Examples and weights for a target in the support frame. Weights must
    /// be finite and sum to 1, examples must be members of `pool`. A target
    /// the examples cannot reach is not an error: return the best blend with
    /// `enclosed: false`.
    fn select(&self, target: &LocalTarget, pool: &Pool<'_>) -> Result<Selection, BlendError>;

    /// Checks the job before running it.
    fn validate(&self, job: &BlendJob<'_>) -> Result<(), BlendError> {
        job.validate()
    }

    /// Validates the job and blends the step.
    fn run(&self, job: &BlendJob<'_>) -> Result<BlendResult, BlendError> {
        self.validate(job)?;
        run_selection(job, self.name(), &|t, p| self.select(t, p))
    }
}

/// Names accepted by [`solver_by_name`], the default first.
pub const SOLVER_NAMES: [&str; 5] = [
    "mousas2014",
    "mousas2014-convex",
    "mousas2014-as-printed",
    "step-space-idw",
    "step-space-shepard",
];

/// A solver with default settings by name (for a command-line option):
/// `mousas2014` ([`crate::MousasSolver`], the default),
/// `mousas2014-convex` ([`crate::MousasSolver::convex`]: its completion
/// never extrapolates), `mousas2014-as-printed` (Eq. (1)–(3) without the
/// heading term and the
/// exact fit), `step-space-idw` ([`crate::StepSpaceIdw`]) and
/// `step-space-shepard` (its plain Shepard weights).
pub fn solver_by_name(name: &str) -> Result<Box<dyn BlendSolver + Send + Sync>, BlendError> {
    use crate::{MousasSolver, StepSpaceIdw};
    Ok(match name {
        "mousas2014" => Box::new(MousasSolver::default()),
        "mousas2014-convex" => Box::new(MousasSolver::convex()),
        "mousas2014-as-printed" => Box::new(MousasSolver {
            heading_weight_m_per_deg: 0.0,
            exact_heading: false,
            ..MousasSolver::default()
        }),
        "step-space-idw" => Box::new(StepSpaceIdw::default()),
        "step-space-shepard" => Box::new(StepSpaceIdw {
            linear_precision: false,
            ..StepSpaceIdw::default()
        }),
        _ => {
            return Err(BlendError::UnknownSolver {
                name: name.to_owned(),
                known: SOLVER_NAMES.join(", "),
            });
        }
    })
}

/// Checks a selection: finite weights summing to 1, distinct members of the pool.
pub(crate) fn check_selection(sel: &Selection, pool: &Pool<'_>) -> Result<(), BlendError> {
    if sel.examples.is_empty() {
        return Err(BlendError::BadSelection("no example".into()));
    }
    let mut seen = std::collections::BTreeSet::new();
    let mut sum = 0.0;
    for e in &sel.examples {
        if !e.weight.is_finite() {
            return Err(BlendError::BadSelection(format!(
                "weight of candidate {} is {}",
                e.candidate, e.weight
            )));
        }
        if !pool.contains(e.candidate) {
            return Err(BlendError::BadSelection(format!(
                "candidate {} is not in the pool",
                e.candidate
            )));
        }
        if !seen.insert(e.candidate) {
            return Err(BlendError::BadSelection(format!(
                "candidate {} appears twice",
                e.candidate
            )));
        }
        sum += e.weight;
    }
    if (sum - 1.0).abs() > 1e-6 {
        return Err(BlendError::BadSelection(format!(
            "weights sum to {sum}, not 1"
        )));
    }
    if !sel.target_toe.is_finite() {
        return Err(BlendError::BadSelection("non-finite target toe".into()));
    }
    Ok(())
}

/// The weighted examples' landing parameters and ground height.
pub(crate) fn predict(sel: &Selection, pool: &Pool<'_>) -> (Landing, f64) {
    let (mut ankle, mut toe, mut ground) = (DVec3::ZERO, DVec3::ZERO, 0.0);
    for e in &sel.examples {
        let c = pool.candidate(e.candidate);
        ankle += e.weight * c.params.ankle;
        toe += e.weight * c.params.toe;
        ground += e.weight * c.ground;
    }
    (Landing::new(ankle, toe), ground)
}

/// Leaves out of `sel`, one at a time, the examples the blend's key times
/// would skip through ([`crate::synth::skipped_example`]), the others'
/// weights scaled to sum to 1 again (not when that would scale them by
/// more than 5).
fn drop_skipped(sel: &mut Selection, pool: &Pool<'_>) {
    loop {
        let keys: Vec<_> = sel
            .examples
            .iter()
            .map(|e| (&pool.candidate(e.candidate).keys, e.weight))
            .collect();
        let Some(i) = crate::synth::skipped_example(&keys) else {
            return;
        };
        let rest = 1.0 - sel.examples[i].weight;
        if rest < 0.2 {
            return;
        }
        sel.examples.remove(i);
        for e in &mut sel.examples {
            e.weight /= rest;
        }
    }
}

/// Score of a landing (smaller is better): ankle plus toe distance.
fn score(r: &Residual) -> f64 {
    r.ankle_m + r.toe_m
}

type SelectFn<'s> = dyn Fn(&LocalTarget, &Pool<'_>) -> Result<Selection, BlendError> + 's;

struct Round {
    score: f64,
    selection: Selection,
    aim: LocalTarget,
    predicted: Landing,
    ground: f64,
    landing: Landing,
    residual: Residual,
    round: usize,
}

/// The shared pipeline behind [`BlendSolver::run`]: select, synthesise,
/// feed the landing residual back, keep the best round.
pub(crate) fn run_selection(
    job: &BlendJob<'_>,
    name: &str,
    select: &SelectFn<'_>,
) -> Result<BlendResult, BlendError> {
    let pool = job.pool()?;
    let rig = job.candidates.rig();
    let target = job.target.local();
    let mut aim = target;
    let mut target_toe = None;
    let mut best: Option<Round> = None;
    let rounds = job.options.refine_iterations;
    for round in 0..=rounds {
        let mut selection = select(&aim, &pool)?;
        check_selection(&selection, &pool)?;
        if job.options.drop_skipped {
            drop_skipped(&mut selection, &pool);
        }
        let (predicted, ground) = predict(&selection, &pool);
        let examples = selection
            .examples
            .iter()
            .map(|e| (pool.candidate(e.candidate), e.weight))
            .collect();
        let plan = Plan::new(rig, examples)
            .ok_or_else(|| BlendError::BadSelection("no example".into()))?;
        let landing = plan.landing();
        // The target's toe point is where the first round aimed.
        let toe = *target_toe.get_or_insert(selection.target_toe);
        let residual = Residual::between(&landing, ground, &target, toe);
        let score = score(&residual);
        if !score.is_finite() {
            return Err(BlendError::BadSelection("non-finite landing".into()));
        }
        // The synthesis error (landing − prediction) moves the next aim.
        let ankle_err = landing.ankle - predicted.ankle;
        let toe_err = landing.toe - predicted.toe;
        if best.as_ref().is_none_or(|b| score < b.score) {
            best = Some(Round {
                score,
                selection,
                aim,
                predicted,
                ground,
                landing,
                residual,
                round,
            });
        }
        // Stop when the synthesis already follows the prediction (0.5 mm).
        if round == rounds
            || (ankle_err.x.hypot(ankle_err.z) < 5e-4 && toe_err.x.hypot(toe_err.z) < 5e-4)
        {
            break;
        }
        let a = DVec3::new(
            target.end.x - ankle_err.x,
            target.end.y,
            target.end.z - ankle_err.z,
        );
        let t = toe - DVec3::new(toe_err.x, 0.0, toe_err.z);
        let mut d = t - a;
        d.y = 0.0;
        aim.end = a;
        if d.length() > 1e-6 {
            aim.end_heading_deg = yaw_deg(d);
        }
    }
    let Some(best) = best else {
        return Err(BlendError::BadSelection("no round ran".into()));
    };
    let examples = best
        .selection
        .examples
        .iter()
        .map(|e| (pool.candidate(e.candidate), e.weight))
        .collect();
    let plan =
        Plan::new(rig, examples).ok_or_else(|| BlendError::BadSelection("no example".into()))?;
    let step = plan.step()?;
    let predicted_residual = Residual::between(
        &best.predicted,
        best.ground,
        &best.aim,
        best.selection.target_toe,
    );
    Ok(BlendResult {
        solver: name.to_owned(),
        target,
        target_toe: target_toe.unwrap_or(best.selection.target_toe),
        aim: best.aim,
        selection: best.selection,
        predicted: best.predicted,
        landing: best.landing,
        predicted_residual,
        residual: best.residual,
        refinements: best.round,
        step,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_listed_solver_exists_and_unknown_names_are_errors() {
        for name in SOLVER_NAMES {
            assert!(solver_by_name(name).is_ok(), "{name}");
        }
        let e = solver_by_name("magic").err().map(|e| e.to_string());
        assert!(e.is_some_and(|e| e.contains("magic") && e.contains("step-space-idw")));
    }
}
