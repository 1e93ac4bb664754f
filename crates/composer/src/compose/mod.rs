//! Locomotion composition: footprints in, one continuous clip out (the
//! paper's Sections 3–6 end to end).
//!
//! [`Composer`] is built once per database (the candidate set of the blend
//! stage, without the steps whose own capture is abrupt where steps are
//! joined, [`crate::joins`]; the standing pose; the look-ahead
//! length); [`ComposeJob`] is one composition (ozz-style: fill it,
//! [`ComposeJob::validate`], then [`ComposeJob::run`]). `run` is the
//! pipeline below, one stage after the other, each with its settings in a
//! group of [`ComposeOptions`]:
//!
//! 1. **Correction** (`patterns::correct`, Section 6.1;
//!    [`ComposeOptions::correction`]): footprints the database cannot reach
//!    are moved or footprints inserted (or, strict, the first unreachable
//!    one is named).
//! 2. **Recognition** (`patterns::PaperClassifier`, Sections 4.1 and 5):
//!    one behaviour per footprint, with the look-ahead of [`lookahead`];
//!    then `plan_steps`: one step per footprint after the standing pair
//!    (a two-feet landing is one step), with its support, start and end
//!    footprints.
//! 3. **Speeds** (`speeds`, `transitions::speed_profile`, Section 4.2;
//!    [`SpeedOptions`]): a target root speed per step.
//! 4. **Blending** (`blending`, Sections 3.2–3.3; [`BlendingOptions`]):
//!    each step blended from its examples so the foot lands on its
//!    footprint (else from a substitute behaviour), its swing raised to
//!    its examples' clearance ([`clearance`]), the body carried by a share
//!    of the landing miss (`compose::warp`), adapted to a height change when it is
//!    a stair step without stair data or a walking or running step that
//!    changes height by the stair threshold (the report marks it
//!    `adapted`), placed in the world by its support footprint, and
//!    time-scaled towards its target speed inside a transition window.
//! 5. **Stitching** (`segments`, `stitch`; [`StitchOptions`]):
//!    the standing pose from the data ([`standing`]) on the first two
//!    footprints, the steps, and the standing pose on the last footprint
//!    of each foot, joined by inertialization at every touch-down, with
//!    the footprint each foot stands on in each output frame; the swings
//!    kept at their steps' heights (`clearance::keep_swing_heights`).
//! 6. **Plants** (`plants`; [`PlantOptions`]): a plant constraint for
//!    every run of frames in which a foot stands on a footprint (and where
//!    a step puts it down on none), trimmed to where the ankle is slow.
//! 7. **Cleanup** (`cleanup`, `footskate_ik::KovarCleaner`, Kovar et al.
//!    2002; [`CleanupOptions`]): the feet held on the plants, then the
//!    motion carried by the root (`portable`), so three.js
//!    reads the same skeleton as Blender and bvhio.
//! 8. **Report** (`reporting`, [`Report`]): every footprint with the output
//!    frames it is planted in and the placement error measured by forward
//!    kinematics of the output; a footprint the cleanup cannot put its foot
//!    on is a note, or in strict mode [`ComposeError::Unreached`].
//!
//! Four of these stages are traits of their crates, and [`Stages`] puts a
//! caller's own in place of the composer's — recognition
//! (`patterns::BehaviourClassifier`), transition planning
//! (`transitions::TransitionModel`), blending (`blend::BlendSolver`) and
//! footskate cleanup (`footskate_ik::FootskateCleaner`) — so a researcher
//! runs their stage through the whole pipeline without touching the
//! others. What such a stage returns is checked before it is used (one
//! label per footprint; blended steps and the cleaned clip on the database
//! skeleton, finite, with the frames the pipeline expects), and a stage
//! that breaks that is a [`ComposeError::Stage`] naming it and the
//! footprint, not a panic.
//!
//! What was measured for each choice, and what was tried and not kept, is
//! in `docs/decisions/compose-*.md`.

mod blending;
mod checks;
mod cleanup;
pub mod clearance;
mod options;
mod plan;
mod plants;
mod portable;
pub mod report;
mod reporting;
mod segments;
mod speeds;
pub mod standing;
mod stitch;
mod warp;

use crate::database::Database;
use crate::joins::{ROUGH_JOIN_RATIO, smooth_join_candidates};
use blend::{BlendError, BlendSolver, CandidateSet, solver_by_name};
use blending::{BlendedSteps, StepBlender};
use checks::step_problem;
use footskate_ik::FootskateCleaner;
use glam::DVec3;
use mocap_io::{Clip, Side};
pub use options::{
    BlendingOptions, CleanupOptions, ComposeOptions, PlantOptions, SpeedOptions, StitchOptions,
};
use patterns::correct::{CorrectionError, correct};
use patterns::{BehaviourClassifier, Classification, PaperClassifier};
use plan::{PlannedStep, plan_steps};
use plants::Plants;
pub use report::{FootprintReport, Report, SourceStep, StepReport};
use reporting::Reporter;
use segments::Stitcher;
use speeds::SpeedPlan;
use standing::{Standing, mean_heading};
use std::time::Instant;
use step_db::footprint::Footprint;
use step_db::steps::{Family, StepLabel};
use transitions::{Behaviour, TransitionModel};

/// Why a composition failed. Footprint indices are of the input file,
/// except where `corrected` says they are of the corrected sequence.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ComposeError {
    #[error("{}{message}", index.map(|i| format!("footprint {i}: ")).unwrap_or_default())]
    /// The footprint list itself is unusable (fewer than two, or the first
    /// two not one of each foot).
    Footprints {
        /// The footprint it is about (input index), when there is one.
        index: Option<usize>,
        /// What is wrong.
        message: String,
    },
    #[error(transparent)]
    /// The correction stage failed (or, strict, found an unreachable footprint).
    Correction(#[from] CorrectionError),
    #[error("step to footprint {index} (corrected sequence): {source}")]
    /// The blend job of the step onto footprint `index` (corrected sequence) failed.
    Blend {
        /// The footprint the step lands on (corrected sequence).
        index: usize,
        /// Why the job failed.
        source: BlendError,
    },
    /// A footprint its foot is not put on (strict mode; otherwise the
    /// same sentence is a report note).
    #[error("{}", unreached_message(*index, "", *foot, *distance_m, *blend_miss_m, *tolerance_m))]
    Unreached {
        /// The footprint (corrected sequence).
        index: usize,
        /// Its foot.
        foot: Side,
        /// The largest horizontal distance of its planted ankle from it
        /// (m); `None`: the foot never stands on it.
        distance_m: Option<f64>,
        /// How far the blended step onto it lands off it (before the
        /// landing warp and the cleanup), when by more than the tolerance.
        blend_miss_m: Option<f64>,
        /// The placement tolerance it is beyond (m).
        tolerance_m: f64,
    },
    #[error("{stage}: {message}")]
    /// A stage failed or broke its contract (a swapped-in stage's output
    /// that does not fit, a database without a standing pose, …).
    Stage {
        /// Which stage (`"database"`, `"recognition"`, `"blend"`, `"footskate cleanup"`, …).
        stage: &'static str,
        /// What went wrong, naming the footprint where there is one.
        message: String,
    },
}

/// The sentence of [`ComposeError::Unreached`] and of its report note;
/// `origin` says where a footprint of the corrected sequence came from
/// (", input 5", ", inserted by correction"; empty when it is the input's).
fn unreached_message(
    index: usize,
    origin: &str,
    foot: Side,
    distance_m: Option<f64>,
    blend_miss_m: Option<f64>,
    tolerance_m: f64,
) -> String {
    let what = format!(
        "footprint {index} ({} foot{origin}) cannot be reached",
        foot.name()
    );
    let Some(d) = distance_m else {
        return format!("{what}: the foot never stands on it in the composed motion");
    };
    let blend = blend_miss_m
        .map(|m| format!("; the blended step onto it lands {m:.2} m off"))
        .unwrap_or_default();
    format!(
        "{what}: while planted, its ankle stays up to {:.1} cm from it (tolerance {:.1} cm), beyond the leg's reach from where the body is (a stride, jump or height change longer than the database's steps, or both feet planted farther apart than the legs span){blend}",
        d * 100.0,
        tolerance_m * 100.0
    )
}

/// How many following steps recognition's look-ahead examines: the number
/// of steps of the learned walk → run transition graph (Section 5), four
/// (the paper's) without one. `stepwise classify`, `serve` and the
/// composer all use this, so a dry run recognises what composing does.
pub fn lookahead(transitions: &transitions::TransitionGraphs) -> usize {
    transitions
        .learned(Behaviour::Walk, Behaviour::Run)
        .map_or(4, |g| g.points.len().max(1))
}

/// A database made ready for composing (built once, used by many jobs):
/// its candidate set is drawn from its own steps, and its standing pose
/// and look-ahead from that set and its transition graphs.
pub struct Composer {
    database: Database,
    candidates: CandidateSet,
    standing: Standing,
    lookahead: usize,
}

impl Composer {
    /// The database bundle this composer was prepared from.
    pub fn database(&self) -> &Database {
        &self.database
    }

    /// The candidate set of the blend stage (steps of [`Composer::database`]).
    pub fn candidates(&self) -> &CandidateSet {
        &self.candidates
    }

    /// The standing pose that paths start and end with, found in
    /// [`Composer::candidates`].
    pub fn standing(&self) -> &Standing {
        &self.standing
    }

    /// Steps recognition's look-ahead examines ([`lookahead`] of the
    /// database's transition graphs).
    pub fn lookahead(&self) -> usize {
        self.lookahead
    }

    /// Prepares `database`: candidate set (without the steps that are
    /// rough at their joins, [`smooth_join_candidates`] at
    /// [`ROUGH_JOIN_RATIO`]), standing pose, look-ahead.
    pub fn new(database: Database) -> Result<Composer, ComposeError> {
        let all =
            CandidateSet::from_database(&database.steps).map_err(|e| ComposeError::Stage {
                stage: "database",
                message: format!("`{}`: {e}", database.steps.set),
            })?;
        let candidates = smooth_join_candidates(&all, &database.steps, ROUGH_JOIN_RATIO);
        Composer::with_candidates(database, candidates)
    }

    /// Prepares `database` with a candidate set of the caller's, which must
    /// be drawn from its steps (e.g. filtered; not checked).
    pub fn with_candidates(
        database: Database,
        candidates: CandidateSet,
    ) -> Result<Composer, ComposeError> {
        let standing = standing::find(&candidates).ok_or_else(|| ComposeError::Stage {
            stage: "database",
            message: format!(
                "`{}` has no step in which the character stands on both feet for 0.2 s; a standing pose is needed to start and end",
                database.steps.set
            ),
        })?;
        let lookahead = lookahead(&database.transitions);
        Ok(Composer {
            database,
            candidates,
            standing,
            lookahead,
        })
    }
}

/// One composition (fill, `validate()`, `run()`).
pub struct ComposeJob<'a> {
    /// The path: footprints in walking order, the first two where the character stands.
    pub footprints: &'a [Footprint],
    /// The prepared database.
    pub composer: &'a Composer,
    /// Settings of every stage.
    pub options: ComposeOptions,
    /// Stages of the caller's own in place of the composer's.
    pub stages: Stages<'a>,
}

/// Stages a caller puts in place of the composer's own, to run one of
/// their own through the whole pipeline without touching the others (each
/// `None`: the composer's). The composer checks what a swapped-in stage
/// returns before using it — one label per footprint, blended steps and a
/// cleaned clip on the database skeleton with finite values and the frames
/// the pipeline expects — and reports a stage that breaks that as a
/// [`ComposeError::Stage`] naming it (and the footprint), never a panic.
/// Stages are `Sync`, so a job can be shared by threads.
///
/// ```no_run
/// use blend::{BlendError, BlendSolver, LocalTarget, MousasSolver, Pool, Selection, Tolerance};
/// use composer::compose::{ComposeJob, Composer, Stages};
/// use composer::database::Database;
/// use step_db::footprint::FootprintFile;
///
/// /// The paper's solver under another name (a researcher's own would
/// /// choose its examples and weights here).
/// struct Mine(MousasSolver);
///
/// impl BlendSolver for Mine {
///     fn name(&self) -> &str {
///         "mine"
///     }
///     fn tolerance(&self) -> Tolerance {
///         self.0.tolerance()
///     }
///     fn select(&self, target: &LocalTarget, pool: &Pool<'_>) -> Result<Selection, BlendError> {
///         self.0.select(target, pool)
///     }
/// }
///
/// # fn main() -> Result<(), Box<dyn std::error::Error>> {
/// let composer = Composer::new(Database::load("out/cmu-deepmimic.stepdb".as_ref())?)?;
/// let path = FootprintFile::read("examples/walk-run-walk.json".as_ref())?;
/// let mine = Mine(MousasSolver::default());
/// let mut job = ComposeJob::new(&path.footprints, &composer);
/// job.stages = Stages {
///     solver: Some(&mine),
///     ..Stages::default()
/// };
/// let composition = job.run()?;
/// assert_eq!(composition.report.solver, "mine");
/// # Ok(())
/// # }
/// ```
#[derive(Clone, Copy, Default)]
pub struct Stages<'a> {
    /// Recognition: one behaviour per footprint of the corrected sequence.
    /// Default: `patterns::PaperClassifier` with the composer's look-ahead.
    pub classifier: Option<&'a (dyn BehaviourClassifier + Sync)>,
    /// Transition planning between behaviours. Default: the database's
    /// transition graphs. Each behaviour's typical speed, which the plan
    /// starts from, is the database's either way.
    pub transitions: Option<&'a (dyn TransitionModel + Sync)>,
    /// Extraction and blending of each step. Default: the solver that
    /// [`BlendingOptions::solver`] names (which is then not used). The
    /// report's `solver` is this one's [`BlendSolver::name`].
    pub solver: Option<&'a (dyn BlendSolver + Sync)>,
    /// Footskate cleanup. Default: `footskate_ik::KovarCleaner` with
    /// [`CleanupOptions::footskate`] (which is then not used). The
    /// placement check after it measures what the stage did, as for the
    /// default.
    pub cleaner: Option<&'a (dyn FootskateCleaner + Sync)>,
}

impl std::fmt::Debug for Stages<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let own = |set: bool| if set { "swapped in" } else { "default" };
        f.debug_struct("Stages")
            .field("classifier", &own(self.classifier.is_some()))
            .field("transitions", &own(self.transitions.is_some()))
            .field("solver", &self.solver.map_or("default", |s| s.name()))
            .field("cleaner", &own(self.cleaner.is_some()))
            .finish()
    }
}

/// The result: the clip and its report.
pub struct Composition {
    /// The composed motion on the database skeleton (world, metres, Y up).
    pub clip: Clip,
    /// What was done to each footprint and step, and how well it landed.
    pub report: Report,
}

fn ms(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1000.0
}

/// Whether a path that begins in motion with a step blended as `l` begins
/// at that step's lift-off (a run), not at its first frame (why:
/// docs/decisions/compose-start-at-liftoff.md). `eval::held_out` cuts the real clip's span the same way.
pub(crate) fn begins_at_liftoff(l: StepLabel) -> bool {
    l.family() == Family::Running
}

/// Whether a step blended as `l` has a flight of its own (a jump, a hop or
/// a leap: [`Family::Jumping`]): it is never time-scaled, nor adapted to a
/// height change.
pub(crate) fn has_flight(l: StepLabel) -> bool {
    l.is_jump()
}

/// Two footprints of different feet that a person stands on: side by
/// side (at most 0.3 m apart along their mean heading, 0.05–0.6 m across)
/// and at about one height (within 5 cm).
pub(crate) fn is_stance(a: &Footprint, b: &Footprint) -> bool {
    let h = mocap_io::geometry::heading_dir(mean_heading(a.heading_deg, b.heading_deg));
    let d = b.position() - a.position();
    let along = (d.x * h.x + d.z * h.z).abs();
    let across = (d.x * h.z - d.z * h.x).abs();
    a.foot != b.foot && along <= 0.3 && (0.05..=0.6).contains(&across) && d.y.abs() <= 0.05
}

impl ComposeJob<'_> {
    /// A job with default options and the composer's own stages.
    pub fn new<'a>(footprints: &'a [Footprint], composer: &'a Composer) -> ComposeJob<'a> {
        ComposeJob {
            footprints,
            composer,
            options: ComposeOptions::default(),
            stages: Stages::default(),
        }
    }

    /// Checks the options and the footprints' numbers (reachability is the
    /// correction stage's business).
    pub fn validate(&self) -> Result<(), ComposeError> {
        self.options.validate_for(&self.stages)?;
        patterns::correct::validate(self.footprints)?;
        let f = self.footprints;
        if f.len() >= 2 && f[0].foot == f[1].foot {
            return Err(ComposeError::Footprints {
                index: Some(1),
                message: "the first two footprints must be one of each foot (where the character stands at the start)".into(),
            });
        }
        Ok(())
    }

    /// Composes: runs the stages in order (see the module docs). Each
    /// stage's failure is its own [`ComposeError`]; the report's
    /// `timings_ms` has `correct`, `recognise`, `plan_speeds`, `blend`,
    /// `stitch`, `cleanup` (the footskate stage and the portable output),
    /// `report` and `total` (the plant constraints count only in `total`).
    pub fn run(&self) -> Result<Composition, ComposeError> {
        let total = Instant::now();
        self.validate()?;
        let (comp, options) = (self.composer, &self.options);
        let db = &comp.database;
        let mut timings = Vec::new();

        let t = Instant::now();
        let corrected = correct(self.footprints, &db.patterns, options.correction)?;
        let f = &corrected.footprints;
        timings.push(("correct", ms(t)));

        let t = Instant::now();
        let recognition = self.recognise(f)?;
        timings.push(("recognise", ms(t)));

        let t = Instant::now();
        let model: &dyn TransitionModel = self.stages.transitions.unwrap_or(&db.transitions);
        let speeds = SpeedPlan::new(&recognition.labels, model, &db.transitions);
        timings.push(("plan_speeds", ms(t)));

        let t = Instant::now();
        let mut blended = self.blend(f, &recognition.steps, &speeds)?;
        timings.push(("blend", ms(t)));

        let t = Instant::now();
        let path = Stitcher {
            composer: comp,
            f,
            steps: &recognition.steps,
            blended: &blended,
            options: &options.stitch,
            landing_stance_s: options.plants.landing_stance_s,
            swing_clearance: options.blending.swing_clearance,
        }
        .run()?;
        path.annotate(&mut blended.reports);
        timings.push(("stitch", ms(t)));

        let feet = db.steps.feet;
        let plants = Plants::new(&path, &blended.timed, f, &feet, &options.plants)?;

        let t = Instant::now();
        let carrier = comp.candidates.rig().carrier();
        let clip = cleanup::clean(
            path.stitched.clip,
            &plants,
            &feet,
            carrier,
            &options.cleanup,
            self.stages.cleaner,
        )?;
        timings.push(("cleanup", ms(t)));

        let t = Instant::now();
        let placement = Reporter {
            input: self.footprints,
            corrected: &corrected,
            labels: &recognition.labels,
            steps: &blended.reports,
            stands_start: path.stands_start,
            correction: options.correction,
            cleanup: &options.cleanup,
        }
        .place(&clip, &feet, &plants)?;
        timings.push(("report", ms(t)));
        timings.push(("total", ms(total)));

        let standing = |s: bool| if s { "standing" } else { "in motion" }.to_owned();
        let report = Report {
            frame_time: clip.frame_time(),
            frames: clip.frame_count(),
            database: db.steps.set.clone(),
            solver: self
                .stages
                .solver
                .map_or_else(|| options.blending.solver.clone(), |s| s.name().to_owned()),
            cleanup: options.cleanup.enabled,
            standing_pose: comp.standing.source.clone(),
            start: standing(path.stands_start),
            end: standing(path.stands_end),
            footprints: placement.footprints,
            corrections: corrected.corrections.clone(),
            steps: blended.reports,
            notes: (speeds.note.into_iter())
                .chain(blended.notes)
                .chain(path.notes)
                .chain(placement.notes)
                .collect(),
            timings_ms: timings
                .into_iter()
                .map(|(k, v)| (k.to_owned(), v))
                .collect(),
        };
        Ok(Composition { clip, report })
    }

    /// Recognition: one behaviour per corrected footprint `f` (the
    /// classifier of [`Stages::classifier`], else `PaperClassifier` with
    /// the composer's look-ahead), and the steps planned from them.
    fn recognise(&self, f: &[Footprint]) -> Result<Recognition, ComposeError> {
        let comp = self.composer;
        let paper = PaperClassifier {
            lookahead: comp.lookahead,
        };
        let classifier: &dyn BehaviourClassifier = self.stages.classifier.unwrap_or(&paper);
        let labels: Vec<Classification> =
            classifier
                .classify(f, &comp.database.patterns)
                .map_err(|e| ComposeError::Stage {
                    stage: "recognition",
                    message: e.to_string(),
                })?;
        let steps = plan_steps(f, &labels)?;
        Ok(Recognition { labels, steps })
    }

    /// Blending: every planned step of `steps` on the corrected footprints
    /// `f`, by the solver of [`Stages::solver`] (else the one
    /// [`BlendingOptions::solver`] names).
    fn blend(
        &self,
        f: &[Footprint],
        steps: &[PlannedStep],
        speeds: &SpeedPlan,
    ) -> Result<BlendedSteps, ComposeError> {
        let options = &self.options;
        let named: Box<dyn BlendSolver + Send + Sync>;
        let solver: &dyn BlendSolver = match self.stages.solver {
            Some(s) => s,
            None => {
                named =
                    solver_by_name(&options.blending.solver).map_err(|e| ComposeError::Stage {
                        stage: "options",
                        message: e.to_string(),
                    })?;
                named.as_ref()
            }
        };
        StepBlender::new(
            self.composer,
            f,
            solver,
            &options.blending,
            speeds,
            &options.speeds,
            options.plants.landing_stance_s,
        )
        .run(steps)
    }
}

/// What recognition gives: a behaviour per corrected footprint and the
/// steps planned from them.
struct Recognition {
    labels: Vec<Classification>,
    steps: Vec<PlannedStep>,
}

/// Horizontal distance.
pub(crate) fn horizontal(v: DVec3) -> f64 {
    v.x.hypot(v.z)
}
