//! Behaviour recognition from footprints (Sections 4.1 and 5).
//!
//! The step that ends at footprint `i` has the action foot `f_i.foot`; its
//! start `p_start` is the previous footprint of the same foot and its
//! support `p_sup` the footprint before it. A foot's first footprint is where
//! the motion begins, not a touch-down: its time never times anything.
//! [`PaperClassifier`] applies, in order:
//!
//! 1. a `behaviour` hint on the footprint;
//! 2. the first footprint of each foot: the initial stance (`stand`);
//! 3. with times, a **two-feet landing**: `f_i` and `f_{i+1}` (the other foot)
//!    touch down within `simultaneous_s` — the step database's own rule for
//!    one two-feet event, whatever the feet's spacing (the spatial pattern
//!    of step 5 is learned from a handful of jumps and misses wide landings).
//!    Take-off with both feet when the two footprints before are a two-feet
//!    stance (side by side, or touched down together), else from the foot
//!    down last: a two-feet or one-foot jump at any distance;
//! 4. the same foot twice in a row: a hop — unless, with times, the gap is
//!    longer than any hop of the database (`hop_max_s`): then the other
//!    foot's footprint is missing and the step goes to the global patterns;
//! 5. the local two-feet pattern (θ against the support's lateral axis
//!    within `θ_thres`, feet closer than `d_max`): take-off with both feet
//!    when `p_start` stands beside `p_sup`, landing with both feet when the
//!    next footprint stands beside `f_i`. Both and both: a two-feet jump at
//!    any distance; one of them with a stride beyond walking: the one-foot
//!    jump patterns; the second foot of a two-feet landing (side by side, or
//!    touched down together) gets its jump's label (a landing has two feet:
//!    the footprint after the second is never a third); a step that lands
//!    farther from its support footprint than any running step of the
//!    database (`GlobalPatterns::run_reach`) is a leap, when the database
//!    has jumps;
//! 6. the global patterns: the stride's area. In `A_walk ∩ A_run` the step is
//!    a long walking step if the next `lookahead` steps all stay in the
//!    overlap (or below), and running if any of them is in the running-only
//!    area or beyond, or — with footprint times — is faster than the learned
//!    walk/run split. A timed step is decided by its own speed wherever both
//!    families have examples (from the shortest running stride to the
//!    longest walking one; the overlap starts at running's 5th percentile
//!    only for the look-ahead, which has no speed to tell a short run from a
//!    walk); the same look-ahead between running and jumping. Beyond every
//!    limit the step is unreachable: a leap when the database has jumps,
//!    else a run (no leap from a database without jumps). A step that
//!    would be walked but lands farther from its support footprint than
//!    any walking step of the database (`GlobalPatterns::walk_reach`: a
//!    walk's double support spans no more than the legs) is running,
//!    whatever its stride;
//! 7. modifiers of walking and running: a height change of at least the
//!    stair threshold makes a walking step a stair step (a running step
//!    keeps its label, and the composer adapts it to the height as it
//!    adapts walks without stair data, instead of blending a stride that
//!    no walking example reaches); travel 60–120° from the foot's
//!    heading a side step (beyond 120°, walking backward); a heading change of
//!    at least `turn_deg` a turn.
//!
//! The reaches (5, 6), walking-only stair steps (7) and the two-feet rule of
//! 5 are ours, not the paper's. Why: `docs/decisions/patterns-reach-rules.md`.
//!
//! Everything is measured in the support footprint's frame, so recognition
//! does not change when the whole sequence is moved, turned or mirrored.

use crate::learn::{Area, Patterns, pair_measure};
use glam::{DQuat, DVec3};
use mocap_io::Side;
use mocap_io::geometry::wrap_deg;
use serde::{Deserialize, Serialize};
use step_db::footprint::Footprint;
use step_db::steps::{Feet, StepLabel};

/// The behaviour of the step ending at one footprint.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Classification {
    /// The behaviour of the step that ends at this footprint.
    pub label: StepLabel,
    /// 0–1: 1 for a hint, lower in overlaps, 0 beyond every limit.
    pub confidence: f64,
    /// Why, in words.
    pub reason: String,
    /// Take-off feet, for jumps (`None` otherwise).
    pub takeoff: Option<Feet>,
    /// Landing feet, for jumps (`None` otherwise).
    pub landing: Option<Feet>,
    /// True when the step is beyond what the database can do.
    pub unreachable: bool,
}

/// Why a footprint sequence cannot be classified.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ClassifyError {
    /// A footprint's `behaviour` hint is no step label name.
    #[error("footprint {index}: unknown behaviour hint `{hint}` (expected one of {known})")]
    UnknownHint {
        /// Index of the footprint.
        index: usize,
        /// The hint as given.
        hint: String,
        /// The accepted names, comma-separated.
        known: String,
    },
}

/// Footprints + patterns → one behaviour per footprint. Implement this to
/// replace the paper's rules.
pub trait BehaviourClassifier {
    /// One classification per footprint, in order: the behaviour of the
    /// step that ends at it. An error for input it cannot use (such as an
    /// unknown `behaviour` hint); [`crate::conformance`] lists the
    /// properties every implementation must have.
    fn classify(
        &self,
        footprints: &[Footprint],
        patterns: &Patterns,
    ) -> Result<Vec<Classification>, ClassifyError>;
}

/// The paper's rules (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperClassifier {
    /// How many following steps the look-ahead examines (the paper reads
    /// four from its walk → run transition graph; the composer passes the
    /// number of steps of the learned walk → run graph).
    pub lookahead: usize,
}

impl Default for PaperClassifier {
    /// Four following steps: the paper's walk → run graph (Figure 8c),
    /// used when no learned transition graph says otherwise.
    fn default() -> Self {
        PaperClassifier { lookahead: 4 }
    }
}

fn local(frame_of: &Footprint, p: &Footprint) -> DVec3 {
    let yaw = DQuat::from_rotation_y(frame_of.heading_deg.to_radians());
    yaw.inverse() * (p.position() - frame_of.position())
}

/// Plane distance between two footprints.
pub(crate) fn plane_distance(a: &Footprint, b: &Footprint) -> f64 {
    let d = b.position() - a.position();
    d.x.hypot(d.z)
}

/// The previous footprint of the same foot.
fn same_foot_before(f: &[Footprint], i: usize) -> Option<usize> {
    (0..i).rev().find(|&j| f[j].foot == f[i].foot)
}

/// The speed of the step ending at `i` from footprint times (m/s): its
/// stride over the time since its start's touch-down, or else half a cycle
/// from the support's touch-down. A foot's first footprint is where the
/// motion begins, not a touch-down, so it never times a step.
fn step_speed(f: &[Footprint], i: usize) -> Option<f64> {
    let start = same_foot_before(f, i)?;
    if i == 0 || f[i - 1].foot == f[i].foot {
        return None;
    }
    let sup = &f[i - 1];
    let start_is_touchdown = same_foot_before(f, start).is_some();
    let sup_is_touchdown = same_foot_before(f, i - 1).is_some();
    match (f[start].time, sup.time, f[i].time) {
        (Some(a), _, Some(b)) if b > a && start_is_touchdown => {
            Some(plane_distance(&f[start], &f[i]) / (b - a))
        }
        (_, Some(a), Some(b)) if b > a && sup_is_touchdown => {
            Some(plane_distance(sup, &f[i]) / (b - a))
        }
        _ => None,
    }
}

/// True when footprint `i` is a timed touch-down: it has a time and is not
/// its foot's first footprint (where the motion begins).
fn timed_touchdown(f: &[Footprint], i: usize) -> bool {
    f[i].time.is_some() && same_foot_before(f, i).is_some()
}

/// True when footprints `i` and `j` are the two feet touching down together:
/// both timed touch-downs within `simultaneous_s` — the step database's own
/// definition of a two-feet landing (one event), whatever the feet's layout.
fn simultaneous_pair(f: &[Footprint], i: usize, j: usize, patterns: &Patterns) -> bool {
    j < f.len()
        && f[i].foot != f[j].foot
        && timed_touchdown(f, i)
        && timed_touchdown(f, j)
        && f[i]
            .time
            .zip(f[j].time)
            .is_some_and(|(a, b)| (a - b).abs() <= patterns.simultaneous_s + 1e-9)
}

/// The stride of the step ending at `i`, if it has a start.
pub fn stride(f: &[Footprint], i: usize) -> Option<f64> {
    let j = same_foot_before(f, i)?;
    Some(plane_distance(&f[j], &f[i]))
}

impl PaperClassifier {
    fn beside(patterns: &Patterns, support: &Footprint, other: &Footprint) -> bool {
        if support.foot == other.foot {
            return false;
        }
        let l = local(support, other);
        let (theta, d) = pair_measure(DVec3::new(l.x, 0.0, l.z));
        theta.abs() <= patterns.local.theta_thres_deg && d <= patterns.local.d_max && d > 0.0
    }

    fn area_at(f: &[Footprint], i: usize, patterns: &Patterns) -> Option<Area> {
        stride(f, i).map(|d| patterns.global.area(d))
    }
}

fn parse_hint(index: usize, hint: &str) -> Result<StepLabel, ClassifyError> {
    StepLabel::ALL
        .into_iter()
        .find(|l| l.name() == hint)
        .ok_or_else(|| ClassifyError::UnknownHint {
            index,
            hint: hint.to_owned(),
            known: StepLabel::ALL.map(StepLabel::name).join(", "),
        })
}

impl BehaviourClassifier for PaperClassifier {
    fn classify(
        &self,
        f: &[Footprint],
        patterns: &Patterns,
    ) -> Result<Vec<Classification>, ClassifyError> {
        let mut out: Vec<Classification> = Vec::with_capacity(f.len());
        // Footprints that are the second foot of a two-feet landing: a
        // landing has two feet, so the next footprint is not a third.
        let mut partner = vec![false; f.len()];
        let n = f.len();
        // Areas of every step, for the look-ahead (linear overall: each step
        // looks at a bounded number of following ones).
        let areas: Vec<Option<Area>> = (0..n).map(|i| Self::area_at(f, i, patterns)).collect();
        let speeds: Vec<Option<f64>> = (0..n).map(|i| step_speed(f, i)).collect();
        let split = patterns.speed.walk_run_split;
        // A timed step is decided by its speed wherever both families have
        // examples: from the shortest running stride up to the longest
        // walking one (the look-ahead's overlap starts at running's 5th
        // percentile only because, without speed, a few short decelerating
        // runs would swallow walking).
        let run_min = patterns.global.run.as_ref().map(|r| r.min);
        let speed_decides = |k: usize| {
            matches!(areas[k], Some(Area::WalkRun))
                || (matches!(areas[k], Some(Area::WalkOnly))
                    && run_min
                        .zip(stride(f, k))
                        .is_some_and(|(lo, d)| d >= lo - crate::learn::LIMIT_TOLERANCE_M))
        };
        // A following step needs running: its stride is past walking, or its
        // speed (when timed and decisive) is above the walk/run split.
        let runs_at = |k: usize| {
            areas[k].is_some_and(|a| !matches!(a, Area::WalkOnly | Area::WalkRun))
                || (speed_decides(k) && matches!((speeds[k], split), (Some(v), Some(t)) if v > t))
        };
        for i in 0..n {
            let c = |label, confidence, reason: String| Classification {
                label,
                confidence,
                reason,
                takeoff: None,
                landing: None,
                unreachable: false,
            };
            if let Some(hint) = &f[i].behaviour {
                let label = parse_hint(i, hint)?;
                out.push(c(label, 1.0, format!("hint `{hint}` on the footprint")));
                continue;
            }
            let Some(start) = same_foot_before(f, i) else {
                out.push(c(
                    StepLabel::Stand,
                    1.0,
                    "initial stance (first footprint of this foot)".into(),
                ));
                continue;
            };
            let sup = &f[i - 1];
            // A timed two-feet landing: this footprint and the next touch
            // down together. The take-off is with both feet when the last
            // footprints before the landing are a two-feet stance (side by
            // side, or touched down together), else from the foot that was
            // down last; the partner gets the same label below.
            if i + 1 < n && simultaneous_pair(f, i, i + 1, patterns) {
                let both_before = i >= 2
                    && f[i - 2].foot != sup.foot
                    && (Self::beside(patterns, sup, &f[i - 2])
                        || simultaneous_pair(f, i - 2, i - 1, patterns));
                let takeoff = if both_before {
                    Feet::Both
                } else {
                    Feet::One(sup.foot)
                };
                let label = if both_before {
                    StepLabel::JumpTwoFeet
                } else {
                    StepLabel::JumpOneFoot
                };
                let unreachable = areas[i] == Some(Area::Beyond);
                let mut r = c(
                    label,
                    if unreachable { 0.0 } else { 0.9 },
                    format!(
                        "both feet touch down within {:.3} s (a two-feet landing), {} take-off",
                        patterns.simultaneous_s,
                        if both_before { "two-feet" } else { "one-foot" }
                    ),
                );
                r.takeoff = Some(takeoff);
                r.landing = Some(Feet::Both);
                r.unreachable = unreachable;
                out.push(r);
                continue;
            }
            // The same foot twice in a row, timed, with a longer gap than any
            // hop of the database: not a hop but a step whose other-foot
            // footprint is missing (an ordinary step by the global patterns).
            let missing_other = sup.foot == f[i].foot
                && timed_touchdown(f, i - 1)
                && match (patterns.speed.hop_max_s, sup.time, f[i].time) {
                    (Some(max), Some(a), Some(b)) => b - a > max + 1e-9,
                    _ => false,
                };
            // The same foot twice in a row: a hop, unless both pairs around it
            // stand side by side (a two-feet jump whose feet land in the other
            // order than they left).
            if sup.foot == f[i].foot
                && i >= 2
                && f[i - 2].foot != f[i].foot
                && Self::beside(patterns, &f[i - 1], &f[i - 2])
                && f.get(i + 1).is_some_and(|next| {
                    next.foot != f[i].foot
                        && Self::beside(patterns, next, &f[i])
                        && next
                            .time
                            .zip(f[i].time)
                            .is_none_or(|(a, b)| (a - b).abs() <= patterns.simultaneous_s + 1e-9)
                })
            {
                let mut r = c(
                    StepLabel::JumpTwoFeet,
                    0.9,
                    "both feet side by side at take-off and landing (landing in the other order)"
                        .into(),
                );
                r.takeoff = Some(Feet::Both);
                r.landing = Some(Feet::Both);
                out.push(r);
                continue;
            }
            if sup.foot == f[i].foot && !missing_other {
                let mut r = c(
                    StepLabel::Hop,
                    0.9,
                    format!("{:?} foot twice in a row: a hop", f[i].foot).to_lowercase(),
                );
                r.takeoff = Some(Feet::One(f[i].foot));
                r.landing = Some(Feet::One(f[i].foot));
                out.push(r);
                continue;
            }
            // Second foot of a two-feet landing: the previous step landed
            // with both feet and this footprint is its partner.
            if let Some(prev) = out.last()
                && !partner[i - 1]
                && prev.landing == Some(Feet::Both)
                && prev.label.is_jump()
                && (Self::beside(patterns, &f[i], &f[i - 1])
                    || simultaneous_pair(f, i - 1, i, patterns))
                && f[i]
                    .time
                    .zip(f[i - 1].time)
                    .is_none_or(|(a, b)| (a - b).abs() <= patterns.simultaneous_s + 1e-9)
            {
                let mut r = c(
                    prev.label,
                    prev.confidence,
                    format!("second foot of the two-feet landing of footprint {}", i - 1),
                );
                r.takeoff = prev.takeoff;
                r.landing = prev.landing;
                partner[i] = true;
                out.push(r);
                continue;
            }
            let d = plane_distance(&f[start], &f[i]);
            let area = areas[i].unwrap_or(Area::WalkOnly);
            let takeoff_both = Self::beside(patterns, sup, &f[start]);
            // With times, a two-feet landing must also be simultaneous.
            let simultaneous = |a: &Footprint, b: &Footprint| match (a.time, b.time) {
                (Some(x), Some(y)) => (y - x).abs() <= patterns.simultaneous_s + 1e-9,
                _ => true,
            };
            let landing_both = f.get(i + 1).is_some_and(|next| {
                next.foot == sup.foot
                    && Self::beside(patterns, next, &f[i])
                    && simultaneous(&f[i], next)
            });
            let beyond_walk = matches!(
                area,
                Area::RunOnly | Area::RunJump | Area::JumpOnly | Area::Beyond
            );
            // Without jump examples nothing is a leap: a stride beyond every
            // limit is an unreachable run (the correction shortens it).
            let jumpish =
                patterns.global.has_jumps() && matches!(area, Area::JumpOnly | Area::Beyond);
            // How far from its support footprint the foot lands: beyond
            // every running step's landing only a leap's flight carries the
            // body (with jump examples), beyond every walking step's at
            // least a run's.
            let reach = plane_distance(sup, &f[i]);
            let past_reach = |m: Option<f64>| {
                sup.foot != f[i].foot
                    && m.is_some_and(|m| reach > m + crate::learn::LIMIT_TOLERANCE_M)
            };
            let past_run_reach =
                patterns.global.has_jumps() && past_reach(patterns.global.run_reach_max());
            let side = |s: Side| Feet::One(s);
            let jump = match (takeoff_both, landing_both) {
                _ if missing_other => None,
                (true, true) => Some((
                    StepLabel::JumpTwoFeet,
                    Feet::Both,
                    Feet::Both,
                    format!("both feet side by side at take-off and landing (stride {d:.2} m)"),
                )),
                (false, true) if beyond_walk => Some((
                    StepLabel::JumpOneFoot,
                    side(sup.foot),
                    Feet::Both,
                    format!(
                        "one-foot take-off, both feet side by side at landing, stride {d:.2} m"
                    ),
                )),
                (true, false) if beyond_walk => Some((
                    StepLabel::JumpLandOneFoot,
                    Feet::Both,
                    side(f[i].foot),
                    format!(
                        "both feet side by side at take-off, one-foot landing, stride {d:.2} m"
                    ),
                )),
                (false, false) if jumpish || past_run_reach => Some((
                    StepLabel::Leap,
                    side(sup.foot),
                    side(f[i].foot),
                    if jumpish {
                        format!(
                            "stride {d:.2} m beyond the running limit {:.2} m",
                            patterns.global.run_max()
                        )
                    } else {
                        format!(
                            "stride {d:.2} m, landing {reach:.2} m from the support footprint, farther than any running step ({:.2} m)",
                            patterns.global.run_reach_max().unwrap_or(0.0)
                        )
                    },
                )),
                _ => None,
            };
            let unreachable = area == Area::Beyond;
            if let Some((label, takeoff, landing, reason)) = jump {
                let mut r = c(label, if unreachable { 0.0 } else { 0.9 }, reason);
                if unreachable {
                    r.reason.push_str(&format!(
                        "; beyond the jump limit {:.2} m",
                        patterns.global.jump_max()
                    ));
                }
                r.takeoff = Some(takeoff);
                r.landing = Some(landing);
                r.unreachable = unreachable;
                out.push(r);
                continue;
            }
            // Global patterns with look-ahead; with footprint times, the
            // learned speed split decides between walking and running.
            let ahead = || areas.iter().skip(i + 1).take(self.lookahead).flatten();
            let speed = speeds[i];
            let by_speed = match (speed, patterns.speed.walk_run_split) {
                (Some(v), Some(split)) if speed_decides(i) => Some((v, split)),
                _ => None,
            };
            let (mut running, mut confidence, mut why) = if let Some((v, split)) = by_speed {
                (
                    v > split,
                    0.85,
                    format!(
                        "stride {d:.2} m at {v:.2} m/s, {} the walk/run split {split:.2} m/s",
                        if v > split { "above" } else { "below" }
                    ),
                )
            } else {
                match area {
                    Area::WalkOnly => (false, 0.9, format!("stride {d:.2} m in the walking area")),
                    Area::WalkRun => {
                        if (i + 1..n.min(i + 1 + self.lookahead)).any(runs_at) {
                            (
                                true,
                                0.75,
                                format!(
                                    "stride {d:.2} m in A_walk ∩ A_run, and a following step is in the running area"
                                ),
                            )
                        } else {
                            (
                                false,
                                0.6,
                                format!(
                                    "stride {d:.2} m in A_walk ∩ A_run, and the next {} steps stay there: a long step",
                                    self.lookahead
                                ),
                            )
                        }
                    }
                    Area::RunOnly => (true, 0.9, format!("stride {d:.2} m in the running area")),
                    Area::RunJump => {
                        // No jump pattern fitted: a long running step, unless a
                        // following step needs jumping.
                        if ahead().any(|a| matches!(a, Area::JumpOnly | Area::Beyond)) {
                            (
                                true,
                                0.6,
                                format!(
                                    "stride {d:.2} m in A_run ∩ A_jump before a jump: a long running step"
                                ),
                            )
                        } else {
                            (
                                true,
                                0.7,
                                format!("stride {d:.2} m in A_run ∩ A_jump: a long running step"),
                            )
                        }
                    }
                    Area::JumpOnly | Area::Beyond => (true, 0.0, format!("stride {d:.2} m")),
                }
            };
            // A footprint farther from its support than any walking step
            // lands cannot be walked to, whatever the stride: both feet
            // stand in a walk's double support.
            if let Some(m) = patterns.global.walk_reach_max()
                && !running
                && past_reach(Some(m))
            {
                running = true;
                confidence = 0.8;
                why.push_str(&format!(
                    "; it lands {reach:.2} m from the support footprint, farther than any walking step ({m:.2} m): running"
                ));
            }
            // Modifiers.
            let h = f[i].position[1] - f[start].position[1];
            let travel = local(&f[i], &f[start]) * -1.0;
            let travel_deg = travel.x.atan2(travel.z).to_degrees().abs();
            let turn = wrap_deg(f[i].heading_deg - f[start].heading_deg);
            let (lo, hi) = patterns.side_step_deg;
            let label = if !running && h >= patterns.height.stair_threshold {
                StepLabel::StairUp
            } else if !running && -h >= patterns.height.stair_threshold {
                StepLabel::StairDown
            } else if d > 0.05 && travel_deg >= lo && travel_deg <= hi {
                StepLabel::SideStep
            } else if !running && d > 0.05 && travel_deg > hi {
                StepLabel::WalkBack
            } else if turn.abs() >= patterns.turn_deg {
                if running {
                    StepLabel::RunTurn
                } else {
                    StepLabel::WalkTurn
                }
            } else if running {
                StepLabel::Run
            } else {
                StepLabel::Walk
            };
            match label {
                StepLabel::StairUp | StepLabel::StairDown => {
                    why.push_str(&format!("; height change {h:+.2} m"))
                }
                StepLabel::SideStep | StepLabel::WalkBack => why.push_str(&format!(
                    "; travel {travel_deg:.0}° from the foot's heading"
                )),
                StepLabel::WalkTurn | StepLabel::RunTurn => {
                    why.push_str(&format!("; heading change {turn:+.0}°"))
                }
                _ => {}
            }
            let mut r = c(label, confidence, why);
            if area == Area::Beyond {
                r.unreachable = true;
                r.reason.push_str(&format!(
                    "; beyond the longest stride {:.2} m",
                    patterns.global.jump_max()
                ));
            }
            out.push(r);
        }
        Ok(out)
    }
}
