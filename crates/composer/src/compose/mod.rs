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
//!    footprints. A path that begins in motion with a run gets a lead-in
//!    step in front, from a footprint inserted a stride behind the second
//!    one (`lead_in`; [`StitchOptions::lead_in`]), so that its first
//!    footprint is stood on; the output is played from halfway through
//!    that footprint's plant (after the cleanup). A path that ends in
//!    motion gets a lead-out step, to a footprint inserted a stride past
//!    the second-to-last one (`lead_out`; [`StitchOptions::lead_out`]),
//!    played to halfway through the last footprint's plant.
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
//!    time-scaled towards its target speed inside a transition window and,
//!    where its action foot must travel much farther than the blend carries
//!    it, for that reach ([`SpeedOptions::reach_time_scale`]).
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
//! Beside the stage files: `composer` ([`Composer`]), `options`
//! ([`ComposeOptions`]), `stages` ([`Stages`]), `checks` (what a
//! swapped-in stage must return), `error` ([`ComposeError`]) and `rules`
//! (label and footprint rules several stages share); none of them imports
//! this file, which only orchestrates.
//!
//! What was measured for each choice, and what was tried and not kept, is
//! in `docs/decisions/compose-*.md`.

mod blending;
mod checks;
mod cleanup;
pub mod clearance;
mod composer;
mod error;
mod lead_in;
mod lead_out;
mod options;
mod plan;
mod plants;
mod portable;
pub mod report;
mod reporting;
mod rules;
mod segments;
mod speeds;
mod stages;
pub mod standing;
mod stitch;
mod warp;

pub use composer::{Composer, lookahead};
pub use error::ComposeError;
pub use stages::Stages;

use crate::character::{Character, Onto};
use blend::{BlendSolver, solver_by_name};
use blending::{BlendedSteps, StepBlender};
use mocap_io::Clip;
pub use options::{
    BlendingOptions, CleanupOptions, ComposeOptions, PlantOptions, SpeedOptions, StitchOptions,
};
use patterns::correct::{Corrected, correct};
use patterns::{BehaviourClassifier, Classification, PaperClassifier};
use plan::{PlannedStep, plan_steps};
use plants::Plants;
pub use report::{FootprintReport, Report, SourceStep, StepReport};
use reporting::Reporter;
use rules::ends_standing;
use segments::Stitcher;
use speeds::SpeedPlan;
use std::time::Instant;
use step_db::footprint::Footprint;
use transitions::TransitionModel;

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
    /// The character to compose onto (`None`: the database's skeleton):
    /// see [`crate::character`].
    pub character: Option<&'a Character>,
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

impl ComposeJob<'_> {
    /// A job with default options and the composer's own stages.
    pub fn new<'a>(footprints: &'a [Footprint], composer: &'a Composer) -> ComposeJob<'a> {
        ComposeJob {
            footprints,
            composer,
            options: ComposeOptions::default(),
            stages: Stages::default(),
            character: None,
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
    /// A path that begins in motion and whose first step (not a run) leaves
    /// its first footprint unstood is composed a second time, with a
    /// lead-in step ([`StitchOptions::lead_in`]); the timings are the
    /// second composition's. A path whose lead-out step
    /// ([`StitchOptions::lead_out`]) cannot be composed is composed without
    /// it, with a note.
    pub fn run(&self) -> Result<Composition, ComposeError> {
        let lead_out = self.options.stitch.lead_out;
        let (c, lead_out) = match self.compose(false, lead_out) {
            Ok(c) => (c, lead_out),
            // The inserted lead-out step must not be why a path fails.
            Err(e) if lead_out => match self.compose(false, false) {
                Ok(mut c) => {
                    c.report.notes.push(format!(
                        "the lead-out step could not be composed ({e}); the output ends on the last footprint's touch-down"
                    ));
                    (c, false)
                }
                Err(e) => return Err(e),
            },
            Err(e) => return Err(e),
        };
        // A moving start whose first step left the first footprint at
        // once gets a lead-in step too.
        let first_unstood = c.report.start == "in motion"
            && c.report
                .footprints
                .iter()
                .any(|fp| fp.original_index == Some(0) && fp.planted_frames.is_none());
        let led = c
            .report
            .footprints
            .first()
            .is_some_and(|fp| fp.original_index.is_none());
        if first_unstood && !led && self.options.stitch.lead_in {
            self.compose(true, lead_out)
        } else {
            Ok(c)
        }
    }

    /// [`ComposeJob::run`]'s composition, with a lead-in for every moving
    /// start with `force_lead_in`, and a lead-out for a moving end with
    /// `with_lead_out`.
    fn compose(
        &self,
        force_lead_in: bool,
        with_lead_out: bool,
    ) -> Result<Composition, ComposeError> {
        let total = Instant::now();
        self.validate()?;
        let (comp, options) = (self.composer, &self.options);
        let db = &comp.database;
        let mut timings = Vec::new();
        // Onto a character: the footprints for the database's proportions.
        let onto = self.character.map(|ch| Onto::new(ch, comp)).transpose()?;
        let scaled;
        let input = match &onto {
            Some(o) => {
                scaled = o.to_database(self.footprints);
                &scaled[..]
            }
            None => self.footprints,
        };

        let t = Instant::now();
        let corrected = correct(input, &db.patterns, options.correction)?;
        timings.push(("correct", ms(t)));

        let t = Instant::now();
        let recognition = self.recognise(&corrected.footprints)?;
        // A path that begins in motion with a run gets a lead-in step.
        let first = recognition.steps.first().map(|s| s.label);
        let lead = lead_in::footprint(&corrected.footprints, first, force_lead_in)
            .filter(|_| options.stitch.lead_in);
        let (corrected, recognition) = match &lead {
            Some(lead) => {
                let labels = lead_in::labels(&recognition.labels);
                with_inserted(&corrected, 0, lead.clone(), labels)?
            }
            None => (corrected, recognition),
        };
        // A path that ends in motion gets a lead-out step.
        let stands_end = ends_standing(&corrected.footprints, !recognition.steps.is_empty());
        let lead_out = lead_out::footprint(&corrected.footprints)
            .filter(|_| with_lead_out && !recognition.steps.is_empty());
        let (corrected, recognition) = match &lead_out {
            Some(lead) => {
                let labels = lead_out::labels(&recognition.labels);
                let at = corrected.footprints.len();
                with_inserted(&corrected, at, lead.clone(), labels)?
            }
            None => (corrected, recognition),
        };
        let f = &corrected.footprints;
        timings.push(("recognise", ms(t)));

        let t = Instant::now();
        let model: &dyn TransitionModel = self.stages.transitions.unwrap_or(&db.transitions);
        let speeds = SpeedPlan::new(&recognition.labels, model, &db.transitions);
        timings.push(("plan_speeds", ms(t)));

        let t = Instant::now();
        let unplayed = lead_out.as_ref().map(|_| f.len() - 1);
        let mut blended = self.blend(f, &recognition.steps, &speeds, unplayed)?;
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
            stands_end,
        }
        .run()?;
        path.annotate(&mut blended.reports);
        timings.push(("stitch", ms(t)));

        let feet = db.steps.feet;
        let mut plants = Plants::new(&path, &blended.timed, f, &feet, &options.plants)?;
        // The lead-out's inserted footprint is not played (the output ends
        // halfway through the plant before it): nothing holds a foot on it,
        // so the cleanup does not carry a correction toward a guess across
        // the last visible swing (why: docs/decisions/compose-lead-out.md).
        if lead_out.is_some() {
            let inserted = f.len() - 1;
            plants.on_footprints.retain(|(i, _)| *i != inserted);
        }

        let t = Instant::now();
        let (stitched, feet, carrier) = match &onto {
            Some(o) => {
                plants.scale(o.scale);
                (o.retarget(&path.stitched.clip)?, o.character.feet, 0)
            }
            None => (path.stitched.clip, feet, comp.candidates.rig().carrier()),
        };
        let clip = cleanup::clean(
            stitched,
            &plants,
            &feet,
            carrier,
            &options.cleanup,
            self.stages.cleaner,
        )?;
        // The lead-in is played from halfway through the first footprint's
        // plant.
        let mut lead_note = None;
        let clip = if lead.is_some() {
            let t0 = lead_in::start_frame(&plants);
            lead_note = Some(format!(
                "the path begins in motion: footprint 0 is inserted a stride behind footprint 2 for a lead-in step, and the output begins {} frames into it, halfway through footprint 1's plant",
                t0
            ));
            lead_in::trim(&clip, t0, &mut plants, &mut blended.reports).map_err(|m| {
                ComposeError::Stage {
                    stage: "lead-in",
                    message: m,
                }
            })?
        } else {
            clip
        };
        // The lead-out is played to halfway through the last footprint's
        // plant.
        let clip = match lead_out
            .as_ref()
            .and_then(|_| lead_out::end_frame(&plants, f.len() - 2))
        {
            Some(t1) => {
                lead_note = Some(
                    lead_note.map_or(String::new(), |n| n + "; ")
                        + &format!(
                            "the path ends in motion: footprint {} is inserted a stride past footprint {} for a lead-out step, and the output ends halfway through footprint {}'s plant",
                            f.len() - 1,
                            f.len() - 3,
                            f.len() - 2
                        ),
                );
                lead_out::trim(&clip, t1, &mut plants, &mut blended.reports).map_err(|m| {
                    ComposeError::Stage {
                        stage: "lead-out",
                        message: m,
                    }
                })?
            }
            None => clip,
        };
        timings.push(("cleanup", ms(t)));

        let t = Instant::now();
        let mut placement = Reporter {
            input,
            corrected: &corrected,
            labels: &recognition.labels,
            steps: &blended.reports,
            stands_start: path.stands_start,
            stands_end: path.stands_end,
            correction: options.correction,
            cleanup: &options.cleanup,
        }
        .place(&clip, &feet, &plants)?;
        if let Some(o) = &onto {
            o.to_character(&mut placement.footprints);
            lead_note = Some(lead_note.map_or_else(|| o.note(), |n| n + "; " + &o.note()));
        }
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
            corrections: match &onto {
                Some(o) => o.corrections_to_character(&corrected.corrections),
                None => corrected.corrections.clone(),
            },
            steps: blended.reports,
            notes: (lead_note.into_iter())
                .chain(speeds.note)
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
        unplayed: Option<usize>,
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
        .with_unplayed(unplayed)
        .run(steps)
    }
}

/// What recognition gives: a behaviour per corrected footprint and the
/// steps planned from them.
/// `corrected` with `lead` inserted at `at` (an inserted footprint: no
/// input index), and its steps planned again with `labels` (one per
/// footprint of the result): a lead-in's or a lead-out's path.
fn with_inserted(
    corrected: &Corrected,
    at: usize,
    lead: Footprint,
    labels: Vec<Classification>,
) -> Result<(Corrected, Recognition), ComposeError> {
    let mut with = corrected.clone();
    with.footprints.insert(at, lead);
    with.origin.insert(at, None);
    let steps = plan_steps(&with.footprints, &labels)?;
    Ok((with, Recognition { labels, steps }))
}

struct Recognition {
    labels: Vec<Classification>,
    steps: Vec<PlannedStep>,
}
