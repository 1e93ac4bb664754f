//! Blending each planned step (Sections 3.2–3.3), in path order.
//!
//! For each step, [`StepBlender::step`]:
//!
//! 1. decides whether it is a stairs adaptation ([`StepBlender::adapt`]);
//! 2. blends it ([`StepBlender::choose`]): its behaviour, then the
//!    behaviour's [`substitutes`], each from the candidate sets
//!    [`StepBlender::candidate_sets`] gives, until a blend stands where it
//!    must (its support foot down before the touch-down; a foot that has
//!    just landed still down at the start) — for a substitute, also landing
//!    within `substitute_miss_m`. A blend that does not stand is a last
//!    resort;
//! 3. raises its swing to its examples' clearance and warps the body by a
//!    share of the landing miss ([`StepBlender::refine`]);
//! 4. places it in the world by its support footprint, raising the pelvis
//!    over an adapted step's height change ([`StepBlender::place`]);
//! 5. time-scales it towards its planned speed ([`SpeedPlan::time_scale`])
//!    and, where its action foot must travel farther than the blend
//!    carries it, by that reach ([`reach_scale`]).
//!
//! Why the last resorts: docs/decisions/compose-stance-last-resort.md.

use super::checks::step_problem;
use super::composer::Composer;
use super::error::ComposeError;
use super::options::{BlendingOptions, SpeedOptions};
use super::plan::PlannedStep;
use super::report::{SourceStep, StepReport};
use super::rules::has_flight;
use super::speeds::{SpeedPlan, reach_scale};
use super::stitch::{Timed, retime, side_index};
use super::{clearance, warp};
use blend::{BlendError, BlendJob, BlendResult, BlendSolver, CandidateSet, TargetStep};
use mocap_io::Side;
use mocap_io::geometry::smoothstep;
use std::cell::OnceCell;
use step_db::footprint::Footprint;
use step_db::steps::{Family, StepLabel};

/// Every step blended, placed in the world and time-scaled.
pub(crate) struct BlendedSteps {
    /// Per planned step, its clip in the world with its contacts.
    pub timed: Vec<Timed>,
    /// Per planned step, the behaviour it was blended as.
    pub labels: Vec<StepLabel>,
    /// Per planned step, its report (`first_frame` and `frames` are the
    /// stitching's to fill).
    pub reports: Vec<StepReport>,
    /// Report notes (a swing clearance skipped).
    pub notes: Vec<String>,
}

/// Blends the steps of one path, in order (each step's candidate sets
/// depend on what the previous one was blended as and where it landed).
pub(crate) struct StepBlender<'a> {
    composer: &'a Composer,
    /// The corrected footprints.
    f: &'a [Footprint],
    solver: &'a dyn BlendSolver,
    options: &'a BlendingOptions,
    speeds: &'a SpeedPlan,
    speed_options: &'a SpeedOptions,
    /// `PlantOptions::landing_stance_s`.
    landing_stance: f64,
    /// The lead-out's inserted footprint (the output ends before a foot
    /// lands on it): its step is never slowed for its reach.
    unplayed: Option<usize>,
    /// The database has stair steps.
    stair_data: bool,
    /// Height change from which a walking or running step is adapted.
    stair_min: f64,
    /// Examples that start standing on their action foot, for steps that
    /// leave a footprint the previous step landed on (a two-feet landing,
    /// a hop) and for runs that set off from a standing foot (built on
    /// first use).
    landed_candidates: OnceCell<CandidateSet>,
    /// The footprints the previous step landed on.
    landed_on: [Option<usize>; 2],
    /// The previous step left its foot standing: a run that sets off from
    /// it (after a walking, stair or standing step) begins with that foot's
    /// push-off, which running steps (they start in the flight) do not
    /// have.
    stood: bool,
    out: BlendedSteps,
}

/// A blend, and the behaviour it was blended as.
type Blended = (StepLabel, BlendResult);

impl<'a> StepBlender<'a> {
    /// A blender for the corrected footprints `f`, with `solver`.
    pub fn new(
        composer: &'a Composer,
        f: &'a [Footprint],
        solver: &'a dyn BlendSolver,
        options: &'a BlendingOptions,
        speeds: &'a SpeedPlan,
        speed_options: &'a SpeedOptions,
        landing_stance: f64,
    ) -> StepBlender<'a> {
        let db = &composer.database;
        let stair_data = composer
            .candidates
            .counts()
            .iter()
            .any(|(l, _, n)| l.is_stair() && *n > 0);
        let stair_min = options
            .stair_min_m
            .unwrap_or(db.patterns.height.stair_threshold);
        StepBlender {
            composer,
            f,
            solver,
            options,
            speeds,
            speed_options,
            landing_stance,
            unplayed: None,
            stair_data,
            stair_min,
            landed_candidates: OnceCell::new(),
            landed_on: [None, None],
            stood: false,
            out: BlendedSteps {
                timed: Vec::new(),
                labels: Vec::new(),
                reports: Vec::new(),
                notes: Vec::new(),
            },
        }
    }

    /// The same blender, for a path whose footprint `unplayed` is the
    /// lead-out's inserted one (the output ends before a foot lands on it).
    pub fn with_unplayed(self, unplayed: Option<usize>) -> StepBlender<'a> {
        StepBlender { unplayed, ..self }
    }

    /// Blends every step of `steps`, in order.
    pub fn run(mut self, steps: &[PlannedStep]) -> Result<BlendedSteps, ComposeError> {
        self.out.timed.reserve(steps.len());
        self.out.labels.reserve(steps.len());
        self.out.reports.reserve(steps.len());
        for s in steps {
            self.step(s)?;
        }
        Ok(self.out)
    }

    /// Blends, refines, places and time-scales step `s` (see the module
    /// docs), and adds it to the output.
    fn step(&mut self, s: &PlannedStep) -> Result<(), ComposeError> {
        let f = self.f;
        let support = &f[s.support];
        let just_landed = self.landed_on.contains(&Some(s.start));
        self.landed_on = [Some(s.end), s.also];
        let rise = f[s.end].position[1] - support.position[1];
        let (label, adapted) = self.adapt(s.label, rise);
        let target = TargetStep {
            action: s.action,
            support: support.into(),
            start: (&f[s.start]).into(),
            end: (&f[s.end]).into(),
            behaviour: label,
        };
        let (label, mut result) = self.choose(s, &target, just_landed)?;
        let sources = sources_of(&result.selection, &self.composer.database.steps);
        // What was blended, not what was planned, leaves the foot
        // standing or not.
        self.stood = matches!(
            label.family(),
            Family::Walking | Family::Stairs | Family::Standing
        );
        let carried = self.refine(&mut result, s);
        let step = self.place(&result, &target, adapted, rise);
        let carrier = self.composer.candidates.rig().carrier();
        let speed = self
            .speeds
            .time_scale(&step, s, label, carrier, self.speed_options);
        // A foot that must travel farther than its blend carries it gets
        // the time to: not when it was already up as the previous step
        // touched down (its swing began there), nor on the lead-out's
        // unplayed step. The speed plan's slowing counts towards that time;
        // together at most `reach_time_scale` (or the speed plan's own).
        let action_down_before = self.out.timed.last().is_none_or(|prev| {
            prev.contact
                .get(prev.touchdown.min(prev.contact.len().saturating_sub(1)))
                .is_none_or(|row| row[side_index(s.action)])
        });
        let needed = if action_down_before && self.unplayed != Some(s.end) {
            let ankle = self.composer.candidates.rig().feet.side(s.action).ankle;
            reach_scale(
                &step,
                (f[s.start].position(), f[s.end].position()),
                (ankle, s.action),
                label,
                self.speed_options,
            )
        } else {
            None
        };
        let cap = self.speed_options.reach_time_scale.max(speed);
        let total = needed.map_or(speed, |n| speed.max(n).min(cap));
        let step = if (total - 1.0).abs() > 1e-12 {
            retime(&step, total).map_err(|m| ComposeError::Stage {
                stage: "time scaling",
                message: format!("step to footprint {}: {m}", s.end),
            })?
        } else {
            step
        };
        self.out.reports.push(StepReport {
            footprint: s.end,
            also: s.also,
            support: s.support,
            start: s.start,
            behaviour: s.label.name().to_owned(),
            blended_as: label.name().to_owned(),
            adapted,
            solver: result.solver.clone(),
            enclosed: result.selection.enclosed,
            examples: result.selection.examples.len(),
            sources,
            blend_ankle_error_m: result.residual.ankle_m,
            blend_heading_error_deg: result.residual.heading_deg,
            carried_m: carried,
            target_speed_m_s: self.speeds.target(s.end),
            time_scale: total,
            reach_time_scale: total / speed,
            first_frame: 0,
            frames: step.touchdown,
        });
        self.out.timed.push(step);
        self.out.labels.push(label);
        Ok(())
    }

    /// The behaviour a step planned as `label` with height change `rise`
    /// is blended as first, and whether it is adapted to the height change:
    /// a stair step without stair data is blended as a walking step; a
    /// non-stair step without a flight that rises or sinks by `stair_min`
    /// or more keeps its behaviour. Both are adapted.
    fn adapt(&self, label: StepLabel, rise: f64) -> (StepLabel, bool) {
        if label.is_stair() && !self.stair_data {
            (StepLabel::Walk, true)
        } else if !label.is_stair() && !has_flight(label) && rise.abs() >= self.stair_min {
            (label, true)
        } else {
            (label, false)
        }
    }

    /// The blend of step `s` (towards `target`) that is kept, and the
    /// behaviour it was blended as: the first, over the target's behaviour
    /// and then its [`substitutes`] and over each one's candidate sets,
    /// that stands (its support foot comes down before the touch-down and,
    /// when `just_landed`, its action foot is down at frame 0) and is of
    /// the target's behaviour or lands within `substitute_miss_m`; else the
    /// standing one that lands closest; else the first that does not
    /// stand. A solver's result that is not a valid step is a
    /// [`ComposeError::Stage`]; a blend error other than having no
    /// candidates is a [`ComposeError::Blend`], as is finding no blend.
    fn choose(
        &self,
        s: &PlannedStep,
        target: &TargetStep,
        just_landed: bool,
    ) -> Result<Blended, ComposeError> {
        let label = target.behaviour;
        // A behaviour the database has no example of is blended from
        // the closest one it has that lands near its footprint
        // (`substitute_miss_m`; reported as `blended_as`).
        let mut first_error = None;
        // A blend whose support foot never comes down before the
        // touch-down would leave the support footprint unstood (its
        // examples' timings, extrapolated by negative weights, can
        // collapse the stance to nothing), as would one that lifts a
        // foot that has just landed at once (running examples start in
        // the flight). Such a result is kept only if no other candidate
        // set or substitute behaviour does better.
        let support_side = self.f[s.support].foot;
        let stands = |b: &blend::BlendedStep| {
            (0..b.touchdown.min(b.clip.frame_count()))
                .any(|fr| b.contacts.in_contact(support_side, fr))
                && (!just_landed || b.contacts.in_contact(s.action, 0))
        };
        // (behaviour blended as, result): the first that stands, else the
        // first that does not. A substitute behaviour must also land
        // within `substitute_miss_m` of the footprint; if none does, the
        // one that lands closest is taken.
        let mut chosen: Option<Blended> = None;
        let mut unsupported = None;
        'labels: for &l in std::iter::once(&label).chain(substitutes(label)) {
            for candidates in self
                .candidate_sets(l, s.action, just_landed)
                .into_iter()
                .flatten()
            {
                match self.blend(s, target, l, candidates)? {
                    Ok(r) if stands(&r.step) => {
                        let miss = r.residual.ankle_m;
                        if chosen
                            .as_ref()
                            .is_none_or(|(_, c)| miss < c.residual.ankle_m)
                        {
                            chosen = Some((l, r));
                        }
                        if l == label || miss <= self.options.substitute_miss_m {
                            break 'labels;
                        }
                    }
                    Ok(r) => {
                        unsupported.get_or_insert((l, r));
                    }
                    Err(e @ BlendError::NoCandidates { .. }) => {
                        first_error.get_or_insert(e);
                    }
                    Err(source) => {
                        return Err(ComposeError::Blend {
                            index: s.end,
                            source,
                        });
                    }
                }
            }
        }
        chosen.or(unsupported).ok_or_else(|| ComposeError::Blend {
            index: s.end,
            source: first_error.unwrap_or(BlendError::EmptyCandidates),
        })
    }

    /// The candidate sets step `s`'s action foot `action` is blended from
    /// as behaviour `l`, in the order they are tried. A run that sets off
    /// from a foot on the ground (one that stood, or has just landed) takes
    /// the examples that start standing on their action foot (for
    /// `landing_stance_s`) when there are at least three for `l`; a step
    /// whose action foot has just landed does so when there are at least
    /// eight. Otherwise the whole set, then — after a landing — those
    /// examples however few.
    fn candidate_sets(
        &self,
        l: StepLabel,
        action: Side,
        just_landed: bool,
    ) -> [Option<&CandidateSet>; 2] {
        let comp = self.composer;
        // Decided per behaviour tried: a run substituted by a walk
        // is a walk.
        // A run that sets off from a foot on the ground (one that
        // stood, or has just landed) takes the running examples
        // that start on it when there are three.
        let sets_off_running = (self.stood || just_landed) && l.family() == Family::Running;
        let least = if sets_off_running { 3 } else { 8 };
        let landing_stance = self.landing_stance;
        let landed = if landing_stance > 0.0 && (just_landed || sets_off_running) {
            Some(self.landed_candidates.get_or_init(|| {
                comp.candidates.filtered(|st| {
                    let k = (landing_stance / st.motion.frame_time).round().max(1.0) as usize;
                    st.label != StepLabel::Stand
                        && (0..k).all(|fr| st.contacts.in_contact(st.action, fr))
                })
            }))
        } else {
            None
        };
        let landed_pool = landed.map_or(0, |c| {
            c.pool(l, action, self.options.blend.labels)
                .map_or(0, |p| p.len())
        });
        // The examples that start on the action foot when there are
        // enough of them, else the whole set; then (if the blend
        // has no stance where it needs one) the whole set, and those
        // examples however few.
        if landed_pool >= least {
            [landed, Some(&comp.candidates)]
        } else {
            [
                Some(&comp.candidates),
                landed.filter(|_| just_landed && landed_pool > 0),
            ]
        }
    }

    /// One blend of step `s` towards `target` as behaviour `l` from
    /// `candidates`: the blend's own result, or a [`ComposeError::Stage`]
    /// when the solver returns a step the pipeline cannot use.
    fn blend(
        &self,
        s: &PlannedStep,
        target: &TargetStep,
        l: StepLabel,
        candidates: &CandidateSet,
    ) -> Result<Result<BlendResult, BlendError>, ComposeError> {
        let mut job = BlendJob::new(
            TargetStep {
                behaviour: l,
                ..*target
            },
            candidates,
        );
        job.options = self.options.blend;
        let run = job.run(self.solver);
        if let Ok(r) = &run
            && let Some(p) = step_problem(&r.step, &self.composer.candidates.rig().skeleton)
        {
            return Err(ComposeError::Stage {
                stage: "blend",
                message: format!(
                    "step to footprint {} (corrected sequence): solver `{}` returned {p}",
                    s.end,
                    self.solver.name()
                ),
            });
        }
        Ok(run)
    }

    /// Swing clearance (with `swing_clearance`) and the landing warp of a
    /// chosen blend; returns the horizontal distance the body was carried
    /// (m). A swing the clearance cannot lift keeps the blend's own, with
    /// a note.
    fn refine(&mut self, result: &mut BlendResult, s: &PlannedStep) -> f64 {
        // Swing clearance is a refinement: a step it cannot lift keeps
        // the blend's own swing, with a note.
        if self.options.swing_clearance {
            match clearance::lift_swing(&result.step, &self.composer.candidates.rig().feet) {
                Ok(Some((clip, _))) => result.step.clip = clip,
                Ok(None) => {}
                Err(m) => self.out.notes.push(format!(
                    "step to footprint {}: swing clearance skipped ({m}); the blend's own swing is kept",
                    s.end
                )),
            }
        }
        // The body travels a share of what the blend misses (a target
        // beyond its examples), so the next step finds it there.
        warp::carry_miss(result, self.options.landing_warp).length()
    }

    /// The blended step in the world (placed by its support footprint),
    /// with its per-frame contacts; an `adapted` step's pelvis follows
    /// the height change `rise` during the swing, reaching it at 70 % of
    /// it (smoothstep).
    fn place(&self, result: &BlendResult, target: &TargetStep, adapted: bool, rise: f64) -> Timed {
        let carrier = self.composer.candidates.rig().carrier();
        let b = &result.step;
        let mut clip = b.to_world(&target.support);
        let frames = clip.frame_count();
        let contact: Vec<[bool; 2]> = (0..frames)
            .map(|fr| {
                [
                    b.contacts.in_contact(Side::Left, fr),
                    b.contacts.in_contact(Side::Right, fr),
                ]
            })
            .collect();
        if adapted && rise.abs() > 1e-9 {
            // The pelvis follows the height change during the swing.
            let (a, z) = (b.liftoff as f64, b.touchdown.max(b.liftoff + 1) as f64);
            for fr in 0..frames {
                let u = ((fr as f64 - a) / (0.7 * (z - a))).clamp(0.0, 1.0);
                let (tr, _) = clip.frame_mut(fr);
                tr[carrier].y += rise * smoothstep(u);
            }
        }
        Timed {
            clip,
            contact,
            liftoff: b.liftoff,
            touchdown: b.touchdown,
            flights: b.flights.clone(),
        }
    }
}

/// The report's list of what a blend used, heaviest first: the database's
/// records of the step ids the solver names (independent of which
/// candidate set, full or filtered, it chose them from).
fn sources_of(selection: &blend::Selection, db: &step_db::db::StepDatabase) -> Vec<SourceStep> {
    let mut out: Vec<SourceStep> = selection
        .examples
        .iter()
        .filter_map(|e| {
            let st = db.steps.get(e.step).filter(|st| st.id == e.step)?;
            Some(SourceStep {
                step: st.id,
                clip: st.clip.clone(),
                frames: [st.frames.start, st.frames.end],
                mirrored: st.mirrored,
                weight: e.weight,
            })
        })
        .collect();
    out.sort_by(|a, b| b.weight.total_cmp(&a.weight));
    out
}

/// What a behaviour without examples (or whose blends lack a stance they
/// need, [`StepBlender::choose`]) is blended from, in order: other jumps
/// for a jump, running for a leap, the other gait family for walking and
/// running (stairs are adapted walking steps).
fn substitutes(l: StepLabel) -> &'static [StepLabel] {
    use StepLabel::*;
    match l {
        Hop => &[JumpOneFoot, JumpLandOneFoot, JumpTwoFeet, Run],
        JumpOneFoot => &[JumpLandOneFoot, JumpTwoFeet, Leap, Run],
        JumpLandOneFoot => &[JumpOneFoot, JumpTwoFeet, Leap, Run],
        JumpTwoFeet => &[JumpOneFoot, JumpLandOneFoot, Hop, Walk],
        Leap => &[Run, RunTurn],
        Run | RunTurn => &[Walk],
        Walk | WalkTurn | WalkBack | SideStep | Stand | StairUp | StairDown => &[Run],
    }
}
