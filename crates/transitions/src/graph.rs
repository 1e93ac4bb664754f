//! Transition alignment (Section 4.2.2, Figure 9) and transition graphs
//! (Section 4.2.3, Figure 8).
//!
//! **Alignment.** In every recording of one kind of transition the
//! characteristic step is the step whose root speed is the maximum (or
//! minimum, [`Extreme`]) of the recording; on ties, the first such step.
//! Recordings are shifted so that their characteristic steps share one
//! column ([`align`]).
//!
//! **Window.** With `b_i` steps before and `a_i` after the characteristic
//! step in recording `i`, the graph keeps `round(mean b_i)` steps before and
//! `round(mean a_i)` after (rounded half away from zero); the other steps
//! take no part in the transition. Every kept column has at least one
//! recording, since a mean never exceeds the largest count.
//!
//! **Graph.** At each kept step: the mean root speed over the recordings
//! that have that step, their sample standard deviation (none for a single
//! value) and their number: `m_action = {(s_1, v_1^mean), …}`.
//!
//! **Onset.** The graph also keeps where the target behaviour starts: the
//! first target step's offset from the characteristic step, averaged and
//! rounded like the window, as an index in the window (`0..=len`).
//!
//! **Reversal.** The inverse transition of a graph (the paper's "mirrored"
//! graphs) is the same steps in reverse order ([`TransitionGraph::reversed`]);
//! reversing twice gives the graph back.

use crate::TransitionError;
use crate::behaviour::{Behaviour, Extreme};
use crate::identify::{RecordedStep, Recording};
use serde::{Deserialize, Serialize};

/// The characteristic step of a speed sequence: the first index of its
/// maximum or minimum. `None` for an empty sequence or a non-finite speed.
pub fn characteristic_index(speeds: &[f64], extreme: Extreme) -> Option<usize> {
    if speeds.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let mut best: Option<(usize, f64)> = None;
    for (i, &v) in speeds.iter().enumerate() {
        let better = match (best, extreme) {
            (None, _) => true,
            (Some((_, b)), Extreme::Max) => v > b,
            (Some((_, b)), Extreme::Min) => v < b,
        };
        if better {
            best = Some((i, v));
        }
    }
    best.map(|(i, _)| i)
}

/// Recordings on a common step axis (Figure 9, lower plate).
#[derive(Debug, Clone, PartialEq)]
pub struct Alignment {
    /// The column of every recording's characteristic step.
    pub characteristic: usize,
    /// One row per recording, all of the same length; `None` where the
    /// recording has no step.
    pub rows: Vec<Vec<Option<f64>>>,
    /// Each recording's own characteristic index.
    pub indices: Vec<usize>,
}

/// Aligns speed sequences at their characteristic steps.
pub fn align(recordings: &[Vec<f64>], extreme: Extreme) -> Result<Alignment, TransitionError> {
    if recordings.is_empty() {
        return Err(TransitionError::Invalid(
            "nothing to align: no recordings".into(),
        ));
    }
    let mut indices = Vec::with_capacity(recordings.len());
    for (i, r) in recordings.iter().enumerate() {
        let c = characteristic_index(r, extreme).ok_or_else(|| {
            TransitionError::Invalid(format!(
                "recording {i} is empty or has a non-finite speed: {r:?}"
            ))
        })?;
        indices.push(c);
    }
    let characteristic = indices.iter().copied().max().unwrap_or(0);
    let width = recordings
        .iter()
        .zip(&indices)
        .map(|(r, &c)| characteristic - c + r.len())
        .max()
        .unwrap_or(0);
    let rows = recordings
        .iter()
        .zip(&indices)
        .map(|(r, &c)| {
            let shift = characteristic - c;
            (0..width)
                .map(|col| col.checked_sub(shift).and_then(|j| r.get(j).copied()))
                .collect()
        })
        .collect();
    Ok(Alignment {
        characteristic,
        rows,
        indices,
    })
}

/// `round(mean)` of counts, half away from zero.
fn rounded_mean(values: impl Iterator<Item = f64>) -> f64 {
    let (mut sum, mut n) = (0.0, 0usize);
    for v in values {
        sum += v;
        n += 1;
    }
    if n == 0 {
        0.0
    } else {
        (sum / n as f64).round()
    }
}

/// The mean root speed at one step of a graph, with its spread.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GraphPoint {
    /// Mean root speed, m/s.
    pub mean: f64,
    /// Sample standard deviation, m/s (`None` when one recording has the step).
    pub sd: Option<f64>,
    /// Number of recordings that have the step.
    pub count: usize,
}

/// Where a graph comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Provenance {
    /// Measured from recordings of this transition.
    Learned,
    /// The learned graph of the inverse transition, reversed.
    Reversed,
}

/// A recording as it enters a graph: its steps and where its
/// characteristic step and target onset are.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AlignedRecording {
    /// Source clip, relative to the capture folder.
    pub clip: String,
    /// Every step of the recording, in step order.
    pub steps: Vec<RecordedStep>,
    /// Index in `steps` of the characteristic step.
    pub characteristic: usize,
    /// Index in `steps` of the first target step.
    pub onset: usize,
}

impl AlignedRecording {
    /// The root speed at each step.
    pub fn speeds(&self) -> Vec<f64> {
        self.steps.iter().map(|s| s.speed).collect()
    }

    /// The speed at window step `k` of a graph whose characteristic step
    /// is at window index `c`, if the recording has that step.
    pub fn speed_at(&self, k: usize, c: usize) -> Option<f64> {
        (k + self.characteristic)
            .checked_sub(c)
            .and_then(|j| self.steps.get(j))
            .map(|s| s.speed)
    }

    fn reversed(&self) -> AlignedRecording {
        let n = self.steps.len();
        AlignedRecording {
            clip: self.clip.clone(),
            steps: self.steps.iter().rev().cloned().collect(),
            characteristic: n.saturating_sub(1).saturating_sub(self.characteristic),
            onset: n.saturating_sub(self.onset),
        }
    }
}

/// A transition graph: the mean root speed at each step of one kind of
/// transition.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TransitionGraph {
    /// The origin behaviour.
    pub from: Behaviour,
    /// The target behaviour (≠ `from`).
    pub to: Behaviour,
    /// The extreme the recordings were aligned at.
    pub extreme: Extreme,
    /// Learned from recordings of this transition, or reversed from its inverse.
    pub provenance: Provenance,
    /// One point per step of the transition, in step order.
    pub points: Vec<GraphPoint>,
    /// Index in `points` of the characteristic step.
    pub characteristic: usize,
    /// Index in `points` of the first step of the target behaviour
    /// (`points.len()` when the window ends before it).
    pub onset: usize,
    /// The recordings, aligned (whole, including the steps outside the window).
    pub members: Vec<AlignedRecording>,
}

impl TransitionGraph {
    /// The graph of a set of recordings of one transition.
    pub fn learn(
        from: Behaviour,
        to: Behaviour,
        extreme: Extreme,
        recordings: &[Recording],
    ) -> Result<TransitionGraph, TransitionError> {
        for r in recordings {
            if r.from != from || r.to != to || r.onset > r.steps.len() {
                return Err(TransitionError::Invalid(format!(
                    "a {} → {} recording of {} in the {from} → {to} graph",
                    r.from, r.to, r.clip
                )));
            }
        }
        let speeds: Vec<Vec<f64>> = recordings.iter().map(Recording::speeds).collect();
        let alignment = align(&speeds, extreme)?;
        let before = rounded_mean(alignment.indices.iter().map(|&c| c as f64)) as usize;
        let after = rounded_mean(
            speeds
                .iter()
                .zip(&alignment.indices)
                .map(|(s, &c)| (s.len() - 1 - c) as f64),
        ) as usize;
        let onset_offset = rounded_mean(
            recordings
                .iter()
                .zip(&alignment.indices)
                .map(|(r, &c)| r.onset as f64 - c as f64),
        );
        let first = alignment.characteristic - before;
        let mut points = Vec::with_capacity(before + after + 1);
        for col in first..=alignment.characteristic + after {
            let values: Vec<f64> = alignment
                .rows
                .iter()
                .filter_map(|row| row.get(col).copied().flatten())
                .collect();
            let count = values.len();
            if count == 0 {
                return Err(TransitionError::Invalid(format!(
                    "{from} → {to}: no recording has window step {}",
                    col - first
                )));
            }
            let mean = values.iter().sum::<f64>() / count as f64;
            let sd = (count > 1).then(|| {
                (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (count - 1) as f64).sqrt()
            });
            points.push(GraphPoint { mean, sd, count });
        }
        let n = points.len() as f64;
        let onset = (before as f64 + onset_offset).clamp(0.0, n) as usize;
        Ok(TransitionGraph {
            from,
            to,
            extreme,
            provenance: Provenance::Learned,
            points,
            characteristic: before,
            onset,
            members: recordings
                .iter()
                .zip(&alignment.indices)
                .map(|(r, &c)| AlignedRecording {
                    clip: r.clip.clone(),
                    steps: r.steps.clone(),
                    characteristic: c,
                    onset: r.onset,
                })
                .collect(),
        })
    }

    /// Number of steps the transition takes.
    pub fn steps(&self) -> usize {
        self.points.len()
    }

    /// The mean root speed at each step.
    pub fn means(&self) -> Vec<f64> {
        self.points.iter().map(|p| p.mean).collect()
    }

    /// The inverse transition: the same steps in reverse order.
    pub fn reversed(&self) -> TransitionGraph {
        let n = self.points.len();
        TransitionGraph {
            from: self.to,
            to: self.from,
            extreme: self.extreme,
            provenance: match self.provenance {
                Provenance::Learned => Provenance::Reversed,
                Provenance::Reversed => Provenance::Learned,
            },
            points: self.points.iter().rev().copied().collect(),
            characteristic: n.saturating_sub(1).saturating_sub(self.characteristic),
            onset: n.saturating_sub(self.onset),
            members: self
                .members
                .iter()
                .map(AlignedRecording::reversed)
                .collect(),
        }
    }

    /// Checks the invariants a decoder cannot.
    pub fn validate(&self) -> Result<(), TransitionError> {
        let bad = |m: String| {
            Err(TransitionError::Invalid(format!(
                "{} → {} graph: {m}",
                self.from, self.to
            )))
        };
        if self.from == self.to {
            return bad("origin and target are the same".into());
        }
        if self.points.is_empty() {
            return bad("no steps".into());
        }
        if self.characteristic >= self.points.len() || self.onset > self.points.len() {
            return bad("characteristic step or onset outside the window".into());
        }
        for p in &self.points {
            if !p.mean.is_finite()
                || p.mean < 0.0
                || p.count == 0
                || p.sd.is_some_and(|s| !s.is_finite() || s < 0.0)
            {
                return bad(format!("bad point {p:?}"));
            }
        }
        for m in &self.members {
            if m.steps.is_empty()
                || m.characteristic >= m.steps.len()
                || m.onset > m.steps.len()
                || m.steps
                    .iter()
                    .any(|s| !s.speed.is_finite() || s.speed < 0.0)
            {
                return bad(format!("bad recording of {}", m.clip));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used)] // test code
    use super::*;
    use step_db::contact::Interval;
    use step_db::steps::StepLabel;

    fn recording(speeds: &[f64], onset: usize) -> Recording {
        Recording {
            from: Behaviour::Walk,
            to: Behaviour::Run,
            clip: "x".into(),
            steps: speeds
                .iter()
                .enumerate()
                .map(|(i, &speed)| RecordedStep {
                    id: i,
                    frames: Interval {
                        start: 10 * i,
                        end: 10 * i + 10,
                    },
                    label: if i < onset {
                        StepLabel::Walk
                    } else {
                        StepLabel::Run
                    },
                    behaviour: if i < onset {
                        Behaviour::Walk
                    } else {
                        Behaviour::Run
                    },
                    speed,
                    open: false,
                })
                .collect(),
            onset,
        }
    }

    #[test]
    fn window_means_and_counts_follow_the_paper() {
        // Characteristic (max) at 3, 1 and 2: 2 steps before on average;
        // 1, 0 and 0 after: 0 after (1/3 rounds to 0).
        let rs = [
            recording(&[1.0, 1.2, 2.0, 3.0, 2.9], 2),
            recording(&[1.5, 3.2], 1),
            recording(&[1.1, 2.2, 3.4], 1),
        ];
        let g = TransitionGraph::learn(Behaviour::Walk, Behaviour::Run, Extreme::Max, &rs).unwrap();
        assert_eq!(g.steps(), 3);
        assert_eq!(g.characteristic, 2);
        let counts: Vec<usize> = g.points.iter().map(|p| p.count).collect();
        assert_eq!(counts, vec![2, 3, 3]);
        let means = g.means();
        let expect = [
            (1.2 + 1.1) / 2.0,
            (2.0 + 1.5 + 2.2) / 3.0,
            (3.0 + 3.2 + 3.4) / 3.0,
        ];
        for (m, e) in means.iter().zip(expect) {
            assert!((m - e).abs() < 1e-12, "{means:?}");
        }
        assert!((g.points[0].sd.unwrap() - (0.005f64).sqrt()).abs() < 1e-12);
        // Onsets relative to the characteristic step: -1, 0, -1 → -1 (−2/3).
        assert_eq!(g.onset, 1);
        g.validate().unwrap();
        // One recording: no spread.
        let one = TransitionGraph::learn(Behaviour::Walk, Behaviour::Run, Extreme::Max, &rs[1..2])
            .unwrap();
        assert!(one.points.iter().all(|p| p.sd.is_none() && p.count == 1));
    }

    #[test]
    fn ties_take_the_first_extreme_and_bad_input_is_an_error() {
        assert_eq!(
            characteristic_index(&[1.0, 3.0, 3.0], Extreme::Max),
            Some(1)
        );
        assert_eq!(
            characteristic_index(&[2.0, 1.0, 1.0], Extreme::Min),
            Some(1)
        );
        assert_eq!(characteristic_index(&[], Extreme::Min), None);
        assert_eq!(characteristic_index(&[1.0, f64::NAN], Extreme::Max), None);
        assert!(align(&[], Extreme::Max).is_err());
        let e = align(&[vec![1.0, f64::NAN]], Extreme::Max).unwrap_err();
        assert!(e.to_string().contains("non-finite"), "{e}");
        let mut wrong = recording(&[1.0, 2.0], 1);
        wrong.to = Behaviour::Jump;
        assert!(
            TransitionGraph::learn(Behaviour::Walk, Behaviour::Run, Extreme::Max, &[wrong])
                .is_err()
        );
    }
}
