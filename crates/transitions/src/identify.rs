//! Transition identification (Section 4.2.1): the per-step root speed of
//! every clip and the behaviour changes in it.
//!
//! For each clip of the database, its original (non-mirrored) steps are
//! taken in frame order (by touch-down frame, then start frame), open steps
//! included. One kind of step is set aside (and listed, with the reason):
//! an **enclosing step**, whose frames contain another step's frames
//! entirely. Its action foot stayed planted through several steps of the
//! other foot (hopping on one foot), so it is not one step of a sequence and
//! its mean root speed says nothing about a gait. Every other step counts.
//!
//! The sequence is cut into **bouts** where no step covers a frame: the
//! action foot stayed on the ground longer than the database's
//! `max_preroll_s` after the previous touch-down, i.e. the character stood
//! still, and there is no step to carry that pause. A change of behaviour
//! across a pause is a stop and a start, not a transition, so transitions
//! are looked for within bouts only.
//!
//! Within a bout, maximal runs of steps with the same [`Behaviour`] are
//! segments; each boundary between two segments is one recorded transition
//! `m_i = {(s_1, v_1), …, (s_n, v_n)}`: the steps of the origin segment
//! followed by those of the target segment, with `v` the horizontal
//! magnitude of the step's mean root velocity. Neighbouring transitions
//! share a segment (run → jump → run gives run → jump and jump → run).

use crate::TransitionError;
use crate::behaviour::Behaviour;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use step_db::contact::Interval;
use step_db::db::StepDatabase;
use step_db::steps::{StepLabel, StepRecord};

/// One step of a recorded transition.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RecordedStep {
    /// Index of the step in the database.
    pub id: usize,
    /// Frames of the source clip (inclusive).
    pub frames: Interval,
    /// The step's label in the database.
    pub label: StepLabel,
    /// The label's behaviour ([`Behaviour::of_label`]).
    pub behaviour: Behaviour,
    /// Horizontal root speed over the step, m/s.
    pub speed: f64,
    /// True for an open step (the action foot was airborne at the clip's start).
    pub open: bool,
}

/// A recorded transition: the origin segment's steps, then the target's.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Recording {
    /// The origin segment's behaviour.
    pub from: Behaviour,
    /// The target segment's behaviour (≠ `from`).
    pub to: Behaviour,
    /// Source clip, relative to the capture folder.
    pub clip: String,
    /// The origin segment's steps, then the target segment's, in frame order.
    pub steps: Vec<RecordedStep>,
    /// Index in `steps` of the first step of the target behaviour.
    pub onset: usize,
}

impl Recording {
    /// The root speed at each step.
    pub fn speeds(&self) -> Vec<f64> {
        self.steps.iter().map(|s| s.speed).collect()
    }
}

/// A step that was left out of the sequences, and why.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExcludedStep {
    /// Index of the step in the database.
    pub id: usize,
    /// Source clip, relative to the capture folder.
    pub clip: String,
    /// Frames of the source clip (inclusive).
    pub frames: Interval,
    /// The step's label in the database.
    pub label: StepLabel,
    /// Why it was left out, in words.
    pub reason: String,
}

/// The steps of one clip, cut into bouts.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct ClipSteps {
    pub(crate) clip: String,
    pub(crate) bouts: Vec<Vec<RecordedStep>>,
}

/// The horizontal root speed of a step; an error for a non-finite velocity.
pub(crate) fn step_speed(s: &StepRecord) -> Result<f64, TransitionError> {
    let v = s.root_velocity;
    let speed = v.x.hypot(v.z);
    if speed.is_finite() {
        Ok(speed)
    } else {
        Err(TransitionError::BadStepSpeed {
            id: s.id,
            clip: s.clip.clone(),
            start: s.frames.start,
            end: s.frames.end,
        })
    }
}

/// Every clip's original steps in frame order, cut into bouts, and the
/// steps left out. Clips come in path order.
pub(crate) fn clip_steps(
    db: &StepDatabase,
) -> Result<(Vec<ClipSteps>, Vec<ExcludedStep>), TransitionError> {
    let mut by_clip: BTreeMap<&str, Vec<&StepRecord>> = BTreeMap::new();
    for s in db.steps.iter().filter(|s| !s.mirrored) {
        by_clip.entry(s.clip.as_str()).or_default().push(s);
    }
    if by_clip.is_empty() {
        return Err(TransitionError::EmptyDatabase {
            set: db.set.clone(),
        });
    }
    let mut clips = Vec::with_capacity(by_clip.len());
    let mut excluded = Vec::new();
    for (clip, mut steps) in by_clip {
        steps.sort_by_key(|s| (s.frames.end, s.frames.start, s.id));
        let mut kept: Vec<RecordedStep> = Vec::with_capacity(steps.len());
        for s in &steps {
            let speed = step_speed(s)?;
            let encloses = steps.iter().find(|t| {
                t.id != s.id
                    && t.frames != s.frames
                    && s.frames.start <= t.frames.start
                    && t.frames.end <= s.frames.end
            });
            if let Some(t) = encloses {
                excluded.push(ExcludedStep {
                    id: s.id,
                    clip: clip.to_owned(),
                    frames: s.frames,
                    label: s.label,
                    reason: format!(
                        "encloses step {} (frames {}-{}): the foot stayed planted through other steps",
                        t.id, t.frames.start, t.frames.end
                    ),
                });
                continue;
            }
            kept.push(RecordedStep {
                id: s.id,
                frames: s.frames,
                label: s.label,
                behaviour: Behaviour::of_label(s.label),
                speed,
                open: s.p_start.is_none(),
            });
        }
        let mut bouts: Vec<Vec<RecordedStep>> = Vec::new();
        for s in kept {
            match bouts.last_mut() {
                Some(bout)
                    if bout
                        .last()
                        .is_some_and(|prev| s.frames.start <= prev.frames.end) =>
                {
                    bout.push(s)
                }
                _ => bouts.push(vec![s]),
            }
        }
        clips.push(ClipSteps {
            clip: clip.to_owned(),
            bouts,
        });
    }
    Ok((clips, excluded))
}

/// The transitions of one bout: one per boundary between segments.
pub(crate) fn bout_recordings(clip: &str, bout: &[RecordedStep]) -> Vec<Recording> {
    // Segments as index ranges.
    let mut segments: Vec<(usize, usize)> = Vec::new();
    for (i, s) in bout.iter().enumerate() {
        match segments.last_mut() {
            Some((_, end)) if bout[*end - 1].behaviour == s.behaviour => *end = i + 1,
            _ => segments.push((i, i + 1)),
        }
    }
    segments
        .windows(2)
        .map(|w| {
            let ((a, b), (_, d)) = (w[0], w[1]);
            Recording {
                from: bout[a].behaviour,
                to: bout[b].behaviour,
                clip: clip.to_owned(),
                steps: bout[a..d].to_vec(),
                onset: b - a,
            }
        })
        .collect()
}

/// Every recorded transition of the database, clips in path order.
pub(crate) fn recordings(clips: &[ClipSteps]) -> Vec<Recording> {
    clips
        .iter()
        .flat_map(|c| c.bouts.iter().flat_map(|b| bout_recordings(&c.clip, b)))
        .collect()
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used)] // test code
    use super::*;

    fn step(id: usize, start: usize, end: usize, label: StepLabel, speed: f64) -> RecordedStep {
        RecordedStep {
            id,
            frames: Interval { start, end },
            label,
            behaviour: Behaviour::of_label(label),
            speed,
            open: false,
        }
    }

    #[test]
    fn each_boundary_is_one_recording_with_both_segments() {
        use StepLabel::*;
        let bout = vec![
            step(0, 0, 10, Walk, 1.0),
            step(1, 10, 20, WalkTurn, 1.1),
            step(2, 20, 30, Run, 2.5),
            step(3, 30, 40, JumpOneFoot, 2.4),
            step(4, 40, 50, Run, 2.0),
            step(5, 50, 60, RunTurn, 2.2),
        ];
        let r = bout_recordings("c", &bout);
        let kinds: Vec<(Behaviour, Behaviour, usize, usize)> = r
            .iter()
            .map(|r| (r.from, r.to, r.steps.len(), r.onset))
            .collect();
        assert_eq!(
            kinds,
            vec![
                (Behaviour::Walk, Behaviour::Run, 3, 2),
                (Behaviour::Run, Behaviour::Jump, 2, 1),
                (Behaviour::Jump, Behaviour::Run, 3, 1),
            ]
        );
        assert_eq!(r[0].speeds(), vec![1.0, 1.1, 2.5]);
        assert!(bout_recordings("c", &bout[..2]).is_empty());
    }
}
