//! The stitching stage: the standing pose on the first two footprints
//! (when the path begins standing), the blended steps, and the standing
//! pose on the last footprint of each foot (when it ends standing), each a
//! [`Segment`] with the footprint each foot stands on in each of its
//! frames, joined by [`stitch`]; then every swinging foot is raised back
//! to its own step's swing wherever a join lowers it
//! ([`clearance::keep_swing_heights`], with `swing_clearance`).
//!
//! Which footprint a step's feet stand on ([`Stitcher::feet_of`],
//! [`Stitcher::planted`]): the action foot on its start footprint before
//! its lift-off and on its end footprint from its touch-down; the other
//! foot on its last footprint, or after a two-feet landing on the one it
//! lands on. A foot that is not on its footprint at the join and that is
//! up in the air there, or that the blend puts beyond a leg's length from
//! it, stays in the air (why:
//! docs/decisions/compose-plants-beyond-reach.md). A path that begins in
//! motion with a run begins at the run's lift-off (why:
//! docs/decisions/compose-start-at-liftoff.md).

use super::blending::BlendedSteps;
use super::clearance;
use super::composer::Composer;
use super::error::ComposeError;
use super::options::StitchOptions;
use super::plan::PlannedStep;
use super::report::StepReport;
use super::rules::{begins_at_liftoff, horizontal, starts_standing};
use super::standing::mean_heading;
use super::stitch::{Segment, Stitched, Timed, side_index, stitch};
use mocap_io::{Clip, Side};
use step_db::footprint::Footprint;

/// Height (m) of an action foot's lowest point above its start footprint,
/// at the join into its step, from which a foot already off that footprint
/// is not planted back on it before its lift-off.
/// Why: docs/decisions/compose-plants-beyond-reach.md.
pub(crate) const AIRBORNE_AT_JOIN_M: f64 = 0.05;

/// The stitched path.
pub(crate) struct StitchedPath {
    pub stitched: Stitched,
    /// The segments it was stitched from.
    pub segments: Vec<Segment>,
    /// The path begins with the standing pose (else in motion).
    pub stands_start: bool,
    /// The path ends with the standing pose (else in motion).
    pub stands_end: bool,
    /// Per step, the number of frames of it the output plays.
    step_frames: Vec<usize>,
    /// Report notes (swing heights after the joins skipped).
    pub notes: Vec<String>,
}

impl StitchedPath {
    /// Fills each step report's `first_frame` and `frames`.
    pub fn annotate(&self, reports: &mut [StepReport]) {
        for (r, &n) in reports.iter_mut().zip(&self.step_frames) {
            r.frames = n;
        }
        for (i, r) in reports.iter_mut().enumerate() {
            r.first_frame = self.stitched.starts[i + usize::from(self.stands_start)];
        }
    }
}

/// Stitches the blended steps of one path.
pub(crate) struct Stitcher<'a> {
    pub composer: &'a Composer,
    /// The corrected footprints.
    pub f: &'a [Footprint],
    pub steps: &'a [PlannedStep],
    pub blended: &'a BlendedSteps,
    pub options: &'a StitchOptions,
    /// `PlantOptions::landing_stance_s`.
    pub landing_stance_s: f64,
    /// `BlendingOptions::swing_clearance`.
    pub swing_clearance: bool,
    /// The path ends standing ([`super::rules::ends_standing`] of the
    /// footprints without a lead-out's).
    pub stands_end: bool,
}

/// Where the feet of one step are while it plays ([`Stitcher::feet_of`]).
struct StepFeet {
    /// The last frame of the step's own flight (after its lift-off).
    main_flight_end: Option<usize>,
    /// The other foot's footprint before the step (none in a hop).
    other_fp: Option<usize>,
    /// The action foot stands on its start footprint before its lift-off.
    on_start: bool,
    /// The other foot comes down after the flight beyond a leg's length of
    /// `other_fp`.
    other_left: bool,
    /// The frame at which the step joins the previous one.
    join: usize,
    /// After a two-feet landing, the other foot's landing footprint, held
    /// until `hold_until` while the step's blend does not put it down.
    landed_other: Option<usize>,
    hold_until: usize,
}

impl Stitcher<'_> {
    /// Builds the segments, stitches them and keeps the swings' heights.
    /// Fails when a foot has no footprint, the standing pose cannot be
    /// placed, or the stitching fails.
    pub fn run(&self) -> Result<StitchedPath, ComposeError> {
        let f = self.f;
        let steps = self.steps;
        let first_of = |side: Side| f.iter().position(|x| x.foot == side);
        let last_of = |side: Side| f.iter().rposition(|x| x.foot == side);
        let (Some(l0), Some(r0), Some(l1), Some(r1)) = (
            first_of(Side::Left),
            first_of(Side::Right),
            last_of(Side::Left),
            last_of(Side::Right),
        ) else {
            return Err(ComposeError::Footprints {
                index: None,
                message: "both feet need a footprint".into(),
            });
        };
        // A path that begins (ends) with the feet side by side begins
        // (ends) standing; one that begins mid-stride, like a footprint
        // list taken from a clip of running, begins in motion with its
        // first step (a run: from its lift-off) and ends with its last
        // step's landing.
        let stands_start = starts_standing(f, !steps.is_empty());
        let stands_end = self.stands_end;
        let mut segments = Vec::with_capacity(self.blended.timed.len() + 2);
        if stands_start {
            let start = self.stand_at(l0, r0)?;
            let sf = start.frame_count();
            segments.push(Segment {
                first: 0,
                emit: if steps.is_empty() {
                    sf
                } else {
                    sf.saturating_sub(1).max(1).min(sf)
                },
                clip: start,
                half_life_s: self.options.stand_half_life_s,
                planted: vec![[Some(l0), Some(r0)]; sf],
            });
        }
        let mut step_frames = Vec::with_capacity(steps.len());
        for i in 0..steps.len() {
            let segment = self.step_segment(i, segments.last(), stands_end);
            step_frames.push(segment.emit.saturating_sub(segment.first));
            segments.push(segment);
        }
        if stands_end && !steps.is_empty() {
            let end = self.stand_at(l1, r1)?;
            let ef = end.frame_count();
            segments.push(Segment {
                first: 0,
                emit: ef,
                clip: end,
                half_life_s: self.options.stand_half_life_s,
                planted: vec![[Some(l1), Some(r1)]; ef],
            });
        }
        let mut stitched = stitch(&segments).map_err(|m| ComposeError::Stage {
            stage: "stitching",
            message: m,
        })?;
        let mut notes = Vec::new();
        // The joins' offsets must not lower a swinging foot below where its
        // own step swings it. A refinement, like the steps' swing
        // clearance: if it cannot be done, the joined swings are kept.
        if self.swing_clearance {
            let feet = &self.composer.database.steps.feet;
            match clearance::keep_swing_heights(&stitched, &segments, feet) {
                Ok(Some((clip, _))) => stitched.clip = clip,
                Ok(None) => {}
                Err(m) => notes.push(format!(
                    "swing heights after the joins skipped ({m}); the joined swings are kept"
                )),
            }
        }
        Ok(StitchedPath {
            stitched,
            segments,
            stands_start,
            stands_end,
            step_frames,
            notes,
        })
    }

    /// The standing pose between footprints `l` and `r`, facing their mean
    /// heading.
    fn stand_at(&self, l: usize, r: usize) -> Result<Clip, ComposeError> {
        let f = self.f;
        let comp = self.composer;
        let centre = (f[l].position() + f[r].position()) / 2.0;
        let heading = mean_heading(f[l].heading_deg, f[r].heading_deg);
        comp.standing
            .placed(comp.candidates.rig(), centre, heading)
            .map_err(|m| ComposeError::Stage {
                stage: "standing pose",
                message: m,
            })
    }

    /// Thigh plus shank (the rest offsets of ankle and knee, as the IK
    /// chains take them), the longer leg.
    fn leg_length(&self) -> f64 {
        let rig = self.composer.candidates.rig();
        [rig.feet.left.ankle, rig.feet.right.ankle]
            .map(|ankle| {
                let joints = rig.skeleton.joints();
                let knee = joints[ankle].parent;
                joints[ankle].offset.length() + knee.map_or(0.0, |k| joints[k].offset.length())
            })
            .into_iter()
            .fold(0.0, f64::max)
    }

    /// The segment of step `i`, after segment `prev` (`None`: the path
    /// begins with it); the path's last step plays to its end unless the
    /// path `stands_end`.
    fn step_segment(&self, i: usize, prev: Option<&Segment>, stands_end: bool) -> Segment {
        let step = &self.blended.timed[i];
        let frames = step.clip.frame_count();
        let feet = self.feet_of(i, prev);
        let planted = self.planted(i, &feet);
        let first = if prev.is_none() {
            // A path that begins in motion with a run begins at the run's
            // lift-off (docs/decisions/compose-start-at-liftoff.md). Walks
            // keep their double support.
            if begins_at_liftoff(self.blended.labels[i]) {
                step.liftoff.min(step.touchdown.saturating_sub(1))
            } else {
                0
            }
        } else {
            feet.join
        };
        let last = i + 1 == self.steps.len() && !stands_end;
        let emit = if last {
            frames
        } else {
            // Never `clamp` with lo > hi (it panics).
            let hi = frames.saturating_sub(1).max(1);
            step.touchdown.clamp((first + 1).min(hi), hi)
        };
        Segment {
            first,
            clip: step.clip.clone(),
            emit,
            half_life_s: if i == 0 {
                self.options.stand_half_life_s
            } else {
                self.options.step_half_life_s
            },
            planted,
        }
    }

    /// Whether, at frame `fr` of `step`, the ankle of `side` is farther
    /// than `leg_length` horizontally from footprint `footprint`.
    fn beyond_reach(
        &self,
        step: &Timed,
        leg_length: f64,
        (side, fr, footprint): (Side, usize, usize),
    ) -> bool {
        let (ankle, _) = self.foot_at(&step.clip, fr, side);
        horizontal(ankle - self.f[footprint].position()) > leg_length
    }

    /// The ankle and toe point of `side` at frame `fr` of `clip` (the last
    /// frame past its end), by forward kinematics.
    fn foot_at(&self, clip: &Clip, fr: usize, side: Side) -> (glam::DVec3, glam::DVec3) {
        let mut pose = mocap_io::fk::Pose::for_skeleton(clip.skeleton());
        pose.compute(clip, fr.min(clip.frame_count() - 1));
        self.composer.candidates.rig().foot_points(&pose, side)
    }

    /// Where step `i`'s feet are (see [`StepFeet`]), after segment `prev`.
    fn feet_of(&self, i: usize, prev: Option<&Segment>) -> StepFeet {
        let (f, steps) = (self.f, self.steps);
        let s = &steps[i];
        let step = &self.blended.timed[i];
        let frames = step.clip.frame_count();
        let other = s.action.other();
        let leg_length = self.leg_length();
        let main_flight_end = step
            .flights
            .iter()
            .filter(|fl| fl.start >= step.liftoff)
            .map(|fl| fl.end)
            .max();
        let last_before = |k: usize, side: Side| (0..k).rev().find(|&j| f[j].foot == side);
        let other_fp = if s.is_hop() {
            None
        } else {
            last_before(s.end, other)
        };
        // Before lift-off the action foot stands on its start footprint,
        // unless it is not on it at the join (it left it in an earlier
        // flight, or was held up while the other foot hopped) and either
        // the segment before holds it up in the air at the join or the
        // blend, whose examples start in double support, puts it more
        // than a leg's length away: a plant there would pull it back down
        // or pin it out of reach, so it stays in the air. Should this
        // leave a footprint never stood on, the placement check names it.
        // On it at the join or the frame before (a hop lands on its
        // start at the join itself).
        let airborne = prev.is_some_and(|p| {
            let at = |fr: usize| p.planted[fr.min(p.planted.len() - 1)][side_index(s.action)];
            at(p.emit.saturating_sub(1)) != Some(s.start) && at(p.emit) != Some(s.start)
        });
        // Off it at the join and up in the air there (its lowest point
        // more than `AIRBORNE_AT_JOIN_M` above it, in the segment before):
        // a plant on it would pull the foot back down.
        let up_at_join = || {
            prev.is_some_and(|p| {
                let (ankle, toe) = self.foot_at(&p.clip, p.emit, s.action);
                ankle.y.min(toe.y) - f[s.start].position[1] > AIRBORNE_AT_JOIN_M
            })
        };
        let on_start = !(airborne
            && step.liftoff > 0
            && (up_at_join()
                || self.beyond_reach(step, leg_length, (s.action, step.liftoff - 1, s.start))));
        // Likewise the other foot, when it first comes down after the
        // step's flight farther than a leg's length from its last
        // footprint (a long one-foot jump's trailing foot): it lands
        // somewhere new, where no footprint asks it to stand.
        let other_left = match (main_flight_end, other_fp) {
            (Some(e), Some(o)) => ((e + 1)..frames)
                .find(|&fr| step.contact[fr][side_index(other)])
                .is_some_and(|fr| self.beyond_reach(step, leg_length, (other, fr, o))),
            _ => false,
        };
        // The join: the moment the previous step's action foot touches
        // down, i.e. its first contact in this step (frame 0 when the
        // step starts in double support; later for a running step,
        // which starts in the flight). That foot is this step's support,
        // except after a two-feet landing, where it may be this step's
        // action foot (then the join is at frame 0).
        let landed = match i.checked_sub(1).map(|j| steps[j].action) {
            Some(side) => side,
            None => {
                if s.is_hop() {
                    s.action
                } else {
                    other
                }
            }
        };
        let join = (0..step.touchdown.min(frames))
            .find(|&fr| step.contact[fr][side_index(landed)])
            .unwrap_or(0);
        // After a two-feet landing the other foot has just come down on
        // its footprint. A step whose blend never puts it down (a hop on
        // the other foot: hop examples hold the free foot up) would
        // leave that footprint unstood, so it stands there for
        // `landing_stance_s` from the join.
        let never_down =
            !(0..step.touchdown.min(frames)).any(|fr| step.contact[fr][side_index(other)]);
        let landed_other = i.checked_sub(1).filter(|_| never_down).and_then(|j| {
            let p = &steps[j];
            p.also?;
            [Some(p.end), p.also]
                .into_iter()
                .flatten()
                .find(|&k| f[k].foot == other)
        });
        let hold_until = join + (self.landing_stance_s / step.clip.frame_time()).round() as usize;
        StepFeet {
            main_flight_end,
            other_fp,
            on_start,
            other_left,
            join,
            landed_other,
            hold_until,
        }
    }

    /// Per frame of step `i`, the footprint each foot (left, right) stands
    /// on.
    fn planted(&self, i: usize, feet: &StepFeet) -> Vec<[Option<usize>; 2]> {
        let s = &self.steps[i];
        let step = &self.blended.timed[i];
        let frames = step.clip.frame_count();
        let other = s.action.other();
        (0..frames)
            .map(|fr| {
                let mut row = [None, None];
                if let Some(k) = feet.landed_other
                    && fr < feet.hold_until
                    && !step.contact[fr][side_index(other)]
                {
                    row[side_index(other)] = Some(k);
                }
                if step.contact[fr][side_index(s.action)] {
                    row[side_index(s.action)] = if fr < step.liftoff {
                        feet.on_start.then_some(s.start)
                    } else if fr >= step.touchdown {
                        Some(s.end)
                    } else {
                        None
                    };
                }
                if step.contact[fr][side_index(other)] {
                    // The other foot of a two-feet landing has landed
                    // once the step's own flight (after the action
                    // foot's lift-off) is over.
                    let landed = feet.main_flight_end.is_some_and(|e| fr > e);
                    row[side_index(other)] = match (s.also, landed) {
                        (Some(a), true) => Some(a),
                        (None, true) if feet.other_left => None,
                        _ => feet.other_fp,
                    };
                }
                row
            })
            .collect()
    }
}
