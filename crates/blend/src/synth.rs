//! The blended step: time normalisation by contact events, weighted blending
//! of the root trajectory and joint rotations, contacts of the result.
//!
//! **Time normalisation.** Every example's timeline is cut at its contact
//! events ([`crate::candidates::Keys`]): start, action-foot lift-off,
//! support-foot touch-down (for an example that starts with its support
//! foot in the air, as running steps do; its lift-off time for one whose
//! support is already down, which then holds its lift-off pose while the
//! others' support lands), support-foot lift-off (only when every blended
//! example has a flight that it starts, in the same order), action-foot
//! touch-down, last frame, so the examples' support landings line up and
//! the blended support foot lands once. The output's key times are the
//! weighted mean of the examples' (seconds, then rounded to whole output
//! frames); an output frame maps linearly into each example's matching
//! segment, so plants and flights line up, and the output's touch-down
//! frame samples every example exactly at its own touch-down. An example
//! those mean times would play through most of a segment in one output
//! frame ([`skipped_example`]) is left out of the selection before it is
//! blended (`BlendOptions::drop_skipped`).
//!
//! Why these keys: `docs/decisions/blend-time-keys.md`.
//!
//! **Blending.** Examples are blended in canonical form ([`Rig`]: the
//! support-frame motion carried by one joint, mirrored twins in the
//! originals' rotation convention), sampled between frames (linear for
//! positions, normalised linear interpolation for rotations, shortest arc).
//! Positions (the carrier, in the support frame, and animated joint
//! translations) are the weighted sums; rotations are the weighted sums of the quaternions made
//! sign-consistent with the heaviest example's, normalised (if the sum
//! vanishes, the heaviest example's rotation is used). Weights sum to 1 and
//! may be negative for extrapolating solvers.
//!
//! **Contacts.** A foot is in contact in an output frame when examples
//! holding at least half of the (absolute) weight have it in contact at the
//! matching time; the action foot is forced airborne from its lift-off key
//! and planted from its touch-down key to the end.

use crate::candidates::{Candidate, Keys, Landing, Rig};
use crate::error::BlendError;
use crate::target::Footprint;
use glam::{DQuat, DVec3};
use mocap_io::fk::{Pose, compute_local};
use mocap_io::{Clip, Side};
use step_db::contact::{FootContacts, Interval};

/// The output of blending: a short clip plus its contacts.
#[derive(Debug, Clone, PartialEq)]
pub struct BlendedStep {
    /// The database skeleton, metres, Y up, in the **support frame** of the
    /// target (origin at the support footprint, +Z along its heading);
    /// [`BlendedStep::to_world`] places it. The motion is carried by the
    /// rig's carrier joint ([`Rig::carrier`]): the root for most skeletons;
    /// for one whose root is a static reference joint (Bandai Namco), the
    /// root stays at rest at the origin and the pelvis carries it.
    pub clip: Clip,
    /// The foot that moves.
    pub action: Side,
    /// The foot it stands on (the action foot for a hop).
    pub support: Side,
    /// Contact intervals of both feet, in the clip's frames.
    pub contacts: FootContacts,
    /// Frames with neither foot on the ground (not touching the clip's ends).
    pub flights: Vec<Interval>,
    /// First frame with the action foot in the air.
    pub liftoff: usize,
    /// First frame of the action foot's landing contact (it lasts to the
    /// last frame).
    pub touchdown: usize,
    /// The joint carrying the support-frame motion and its parent's
    /// position ([`Rig::carrier`], [`Rig::carrier_base`]).
    pub carrier: (usize, DVec3),
    /// Per frame, the weighted mean over the examples (same weights, same
    /// time normalisation) of the height of the action foot's lowest point
    /// (ankle or toe, support frame): the clearance a blend of *positions*
    /// would give. Blending joint rotations lowers the swing foot where the
    /// examples' knee and hip bends are out of phase; comparing the
    /// blended foot with this shows by how much.
    pub action_sole_height: Vec<f64>,
    /// The same for the support foot: before its touch-down, in a step that
    /// starts with it in the air (running steps start in the flight), its
    /// clearance.
    pub support_sole_height: Vec<f64>,
}

impl BlendedStep {
    /// The clip moved from the support frame to the world, with the
    /// support footprint of the target (the carrier joint gets the
    /// footprint's transform; joints above it stay at rest).
    pub fn to_world(&self, support: &Footprint) -> Clip {
        let frame = support.frame();
        let yaw = DQuat::from_rotation_y(support.heading_deg.to_radians());
        let (carrier, base) = self.carrier;
        let mut clip = self.clip.clone();
        for f in 0..clip.frame_count() {
            let (t, r) = clip.frame_mut(f);
            // The joints above the carrier are at rest (canonical form), so
            // the carrier's parent sits at `base` in the support frame.
            t[carrier] = frame.to_world(t[carrier] + base) - base;
            r[carrier] = (yaw * r[carrier]).normalize();
        }
        clip
    }

    /// The frames of the landing contact, `touchdown..=last`.
    pub fn landing_frames(&self) -> std::ops::RangeInclusive<usize> {
        self.touchdown..=self.clip.frame_count().saturating_sub(1)
    }
}

struct Scratch {
    times: Vec<f64>,
    refs: Vec<DQuat>,
    ta: Vec<DVec3>,
    ra: Vec<DQuat>,
}

/// A weighted set of examples, time-normalised.
pub(crate) struct Plan<'a> {
    rig: &'a Rig,
    examples: Vec<(&'a Candidate, f64)>,
    /// Index of the heaviest example (sign reference).
    reference: usize,
    frame_time: f64,
    /// Output key frames.
    out_keys: Vec<usize>,
    /// Per example, its key frames (same count as `out_keys`).
    ex_keys: Vec<Vec<f64>>,
    frames: usize,
    liftoff: usize,
    touchdown: usize,
    action: Side,
    support: Side,
}

/// The frames around fractional frame `x` of a `frames`-frame motion and
/// the fraction between them (both the last frame at or past the end).
fn bracket(x: f64, frames: usize) -> (usize, usize, f64) {
    let f0 = (x.floor().max(0.0) as usize).min(frames - 1);
    let f1 = (f0 + 1).min(frames - 1);
    (f0, f1, (x - f0 as f64).clamp(0.0, 1.0))
}

fn nlerp(a: DQuat, b: DQuat, t: f64) -> DQuat {
    let b = if a.dot(b) < 0.0 { -b } else { b };
    let q = a * (1.0 - t) + b * t;
    let l = q.length();
    if l > 1e-12 { q / l } else { a }
}

/// Index of the heaviest example (largest absolute weight).
fn heaviest<T>(examples: &[(T, f64)]) -> usize {
    (0..examples.len())
        .max_by(|&a, &b| examples[a].1.abs().total_cmp(&examples[b].1.abs()))
        .unwrap_or(0)
}

/// Per example its key frames, and the output's (the weighted mean times
/// in frames of `frame_time`, rounded, non-decreasing, the last at least 1).
fn key_frames(examples: &[(&Keys, f64)], frame_time: f64) -> (Vec<Vec<f64>>, Vec<usize>) {
    let use_support = examples.iter().all(|(k, _)| k.support_liftoff.is_some());
    let keys_of = |k: &Keys| -> Vec<f64> {
        let mut v = vec![
            0.0,
            k.liftoff as f64,
            k.support_touchdown.unwrap_or(k.liftoff) as f64,
        ];
        if use_support {
            v.push(k.support_liftoff.unwrap_or(k.liftoff) as f64);
        }
        v.push(k.touchdown as f64);
        v.push((k.frames - 1) as f64);
        v
    };
    let ex_keys: Vec<Vec<f64>> = examples.iter().map(|(k, _)| keys_of(k)).collect();
    let nk = ex_keys.first().map_or(0, Vec::len);
    let mut out_keys = Vec::with_capacity(nk);
    let mut prev = 0usize;
    for s in 0..nk {
        let secs: f64 = examples
            .iter()
            .zip(&ex_keys)
            .map(|((c, w), k)| w * k[s] * c.frame_time)
            .sum();
        let f = if s == 0 {
            0
        } else {
            let f = (secs / frame_time).round();
            if f.is_finite() && f > 0.0 {
                (f as usize).min(100_000)
            } else {
                0
            }
        };
        let f = f.max(prev);
        out_keys.push(f);
        prev = f;
    }
    // At least two frames: with negative weights the mean times can
    // collapse, and a one-frame step has no frame to join the next from.
    if let Some(last) = out_keys.last_mut() {
        *last = (*last).max(1);
    }
    (ex_keys, out_keys)
}

/// The example (never the heaviest) that the output's key times would
/// skip through: one with a segment between two keys that spans more than
/// [`MAX_WARP_SPEED`] times the output's frames there plus
/// [`WARP_SLACK_FRAMES`] (its own frames), so that its pose would jump
/// across most of the segment between two output frames (with zero output
/// frames, any segment longer than the slack). With several, the one with
/// the longest such segment (seconds). `examples` are key sets and weights
/// summing to 1.
///
/// Why: `docs/decisions/blend-skipped-examples.md`.
pub fn skipped_example(examples: &[(&Keys, f64)]) -> Option<usize> {
    let reference = heaviest(examples);
    let frame_time = examples.get(reference)?.0.frame_time;
    let (ex_keys, out_keys) = key_frames(examples, frame_time);
    let mut worst: Option<(usize, f64)> = None;
    for (i, ((k, _), ex)) in examples.iter().zip(&ex_keys).enumerate() {
        if i == reference {
            continue;
        }
        for s in 0..out_keys.len().saturating_sub(1) {
            let span = ex[s + 1] - ex[s];
            // The output's frames of the segment, in the example's frames.
            let out = (out_keys[s + 1] - out_keys[s]) as f64 * frame_time / k.frame_time;
            if span > MAX_WARP_SPEED * out + WARP_SLACK_FRAMES {
                let secs = span * k.frame_time;
                if worst.is_none_or(|(_, w)| secs > w) {
                    worst = Some((i, secs));
                }
            }
        }
    }
    worst.map(|(i, _)| i)
}

/// How many times faster than its own timing the output may play an
/// example over a segment ([`skipped_example`]).
pub const MAX_WARP_SPEED: f64 = 12.0;
/// An example's frames of a segment allowed beyond [`MAX_WARP_SPEED`].
pub const WARP_SLACK_FRAMES: f64 = 2.0;

impl<'a> Plan<'a> {
    /// `examples` must be non-empty with finite weights summing to 1.
    pub(crate) fn new(rig: &'a Rig, examples: Vec<(&'a Candidate, f64)>) -> Option<Plan<'a>> {
        let first = examples.first()?.0;
        let reference = heaviest(&examples);
        let frame_time = examples[reference].0.keys.frame_time;
        let keys: Vec<(&Keys, f64)> = examples.iter().map(|(c, w)| (&c.keys, *w)).collect();
        let (ex_keys, out_keys) = key_frames(&keys, frame_time);
        let nk = out_keys.len();
        let touchdown_key = nk - 2;
        let frames = out_keys[nk - 1] + 1;
        Some(Plan {
            rig,
            reference,
            frame_time,
            liftoff: out_keys[1],
            touchdown: out_keys[touchdown_key],
            out_keys,
            ex_keys,
            frames,
            action: first.step.action,
            support: first.step.support,
            examples,
        })
    }

    /// Example times (fractional frames) for output frame `f`.
    fn times(&self, f: usize, out: &mut [f64]) {
        let nk = self.out_keys.len();
        // Largest segment start at or before f (the last segment ends at the last frame).
        let mut s = 0;
        for k in 0..nk - 1 {
            if self.out_keys[k] <= f {
                s = k;
            }
        }
        let (a, b) = (self.out_keys[s], self.out_keys[s + 1]);
        let alpha = if b > a {
            ((f - a.min(f)) as f64 / (b - a) as f64).clamp(0.0, 1.0)
        } else {
            0.0
        };
        for (i, k) in self.ex_keys.iter().enumerate() {
            let last = (self.examples[i].0.keys.frames - 1) as f64;
            out[i] = (k[s] + alpha * (k[s + 1] - k[s])).clamp(0.0, last);
        }
    }

    /// Example `i` sampled at (fractional) frame `x`, canonical form, into
    /// the scratch pose `ta`, `ra`.
    fn sample(&self, i: usize, x: f64, sc: &mut Scratch) {
        let m = self.rig.canonical_motion(self.examples[i].0);
        let (f0, f1, b) = bracket(x, self.examples[i].0.keys.frames);
        let (t0, r0) = (m.translations(f0), m.rotations(f0));
        if f1 != f0 && b > 0.0 {
            let (t1, r1) = (m.translations(f1), m.rotations(f1));
            for j in 0..sc.ta.len() {
                sc.ta[j] = t0[j].lerp(t1[j], b);
                sc.ra[j] = nlerp(r0[j], r1[j], b);
            }
        } else {
            sc.ta.copy_from_slice(t0);
            sc.ra.copy_from_slice(r0);
        }
    }

    /// The blended local pose of output frame `f` into `t`, `r`.
    fn pose(&self, f: usize, sc: &mut Scratch, t: &mut [DVec3], r: &mut [DQuat]) {
        let mut times = std::mem::take(&mut sc.times);
        self.times(f, &mut times);
        let n = self.rig.skeleton.joint_count();
        for (j, joint) in self.rig.skeleton.joints().iter().enumerate() {
            t[j] = joint.offset;
        }
        t[0] = DVec3::ZERO;
        for &j in &self.rig.translated_joints {
            t[j] = DVec3::ZERO;
        }
        for rj in r.iter_mut().take(n) {
            *rj = DQuat::from_xyzw(0.0, 0.0, 0.0, 0.0);
        }
        // The heaviest example first: its rotations are the sign reference.
        let order = std::iter::once(self.reference)
            .chain((0..self.examples.len()).filter(|&i| i != self.reference));
        for i in order {
            let w = self.examples[i].1;
            self.sample(i, times[i], sc);
            if i == self.reference {
                sc.refs.clear();
                sc.refs.extend_from_slice(&sc.ra);
            }
            t[0] += w * sc.ta[0];
            for &j in &self.rig.translated_joints {
                t[j] += w * sc.ta[j];
            }
            for ((rj, &q), &reference) in r.iter_mut().zip(&sc.ra).zip(&sc.refs).take(n) {
                let s = if q.dot(reference) < 0.0 { -w } else { w };
                *rj += q * s;
            }
        }
        for (j, rj) in r.iter_mut().enumerate().take(n) {
            let l = rj.length();
            *rj = if l > 1e-9 && l.is_finite() {
                *rj / l
            } else {
                sc.refs[j]
            };
        }
        sc.times = times;
    }

    fn scratch(&self) -> Scratch {
        let n = self.rig.skeleton.joint_count();
        Scratch {
            times: vec![0.0; self.examples.len()],
            refs: Vec::with_capacity(n),
            ta: vec![DVec3::ZERO; n],
            ra: vec![DQuat::IDENTITY; n],
        }
    }

    /// Forward kinematics of the landing frames: mean ankle and toe.
    pub(crate) fn landing(&self) -> Landing {
        let n = self.rig.skeleton.joint_count();
        let mut t = vec![DVec3::ZERO; n];
        let mut r = vec![DQuat::IDENTITY; n];
        let mut scratch = self.scratch();
        let mut pose = Pose::for_skeleton(&self.rig.skeleton);
        let (mut ankle, mut toe) = (DVec3::ZERO, DVec3::ZERO);
        for f in self.touchdown..self.frames {
            self.pose(f, &mut scratch, &mut t, &mut r);
            compute_local(&self.rig.skeleton, &t, &r, &mut pose);
            let (a, o) = self.rig.foot_points(&pose, self.action);
            ankle += a;
            toe += o;
        }
        let c = (self.frames - self.touchdown) as f64;
        Landing::new(ankle / c, toe / c)
    }

    /// The whole blended step.
    pub(crate) fn step(&self) -> Result<BlendedStep, BlendError> {
        let n = self.rig.skeleton.joint_count();
        let mut translations = vec![DVec3::ZERO; self.frames * n];
        let mut rotations = vec![DQuat::IDENTITY; self.frames * n];
        let mut scratch = self.scratch();
        let mut left = vec![false; self.frames];
        let mut right = vec![false; self.frames];
        let total: f64 = self.examples.iter().map(|e| e.1.abs()).sum();
        let mut action_sole = vec![0.0; self.frames];
        let mut support_sole = vec![0.0; self.frames];
        for f in 0..self.frames {
            let (t, r) = (
                &mut translations[f * n..(f + 1) * n],
                &mut rotations[f * n..(f + 1) * n],
            );
            self.pose(f, &mut scratch, t, r);
            // The examples' action-foot clearance at the same times.
            for (i, (c, w)) in self.examples.iter().enumerate() {
                let m = self.rig.canonical_motion(c);
                let (f0, f1, b) = bracket(scratch.times[i], m.action_sole.len());
                let at = |sole: &[f64]| sole[f0] + b * (sole[f1] - sole[f0]);
                action_sole[f] += w * at(&m.action_sole);
                support_sole[f] += w * at(&m.support_sole);
            }
            // Contacts by weighted vote at the matching example frames.
            let (mut vl, mut vr) = (0.0, 0.0);
            for (i, (c, w)) in self.examples.iter().enumerate() {
                let sf = (scratch.times[i].round().max(0.0) as usize).min(c.keys.frames - 1);
                if c.step.contacts.in_contact(Side::Left, sf) {
                    vl += w.abs();
                }
                if c.step.contacts.in_contact(Side::Right, sf) {
                    vr += w.abs();
                }
            }
            left[f] = vl >= 0.5 * total;
            right[f] = vr >= 0.5 * total;
        }
        let act = match self.action {
            Side::Left => &mut left,
            Side::Right => &mut right,
        };
        for (f, c) in act.iter_mut().enumerate() {
            if f >= self.touchdown {
                *c = true;
            } else if f >= self.liftoff {
                *c = false;
            }
        }
        let contacts = FootContacts {
            frames: self.frames,
            left: Interval::runs(&left),
            right: Interval::runs(&right),
        };
        let flights = contacts.flights();
        let clip = Clip::from_poses(
            self.rig.skeleton.clone(),
            self.frame_time,
            self.frames,
            translations,
            rotations,
        )?;
        Ok(BlendedStep {
            clip,
            action: self.action,
            support: self.support,
            contacts,
            flights,
            liftoff: self.liftoff,
            touchdown: self.touchdown,
            carrier: (self.rig.carrier(), self.rig.carrier_base()),
            action_sole_height: action_sole,
            support_sole_height: support_sole,
        })
    }
}

/// Forward kinematics of a blended step over its landing frames (support
/// frame): where the action foot actually lands.
pub fn measure_landing(rig: &Rig, step: &BlendedStep) -> Landing {
    let mut pose = Pose::for_skeleton(&rig.skeleton);
    let (mut ankle, mut toe) = (DVec3::ZERO, DVec3::ZERO);
    let mut count = 0.0;
    for f in step.landing_frames() {
        pose.compute(&step.clip, f);
        let (a, o) = rig.foot_points(&pose, step.action);
        ankle += a;
        toe += o;
        count += 1.0;
    }
    let c = f64::max(count, 1.0);
    Landing::new(ankle / c, toe / c)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn keys(
        frames: usize,
        liftoff: usize,
        support_touchdown: Option<usize>,
        touchdown: usize,
    ) -> Keys {
        Keys {
            frames,
            frame_time: 1.0 / 30.0,
            liftoff,
            support_touchdown,
            support_liftoff: None,
            touchdown,
        }
    }

    #[test]
    fn an_example_the_output_would_skip_through_is_found() {
        // A step whose support already stands, and a running step whose
        // support lands 15 frames after the action foot lifts: with these
        // weights the output's lift-off and support touch-down coincide.
        let standing = keys(11, 4, None, 10);
        let flying = keys(20, 1, Some(16), 19);
        let mixed = [(&standing, 1.25), (&flying, -0.25)];
        let (ex, out) = key_frames(&mixed, 1.0 / 30.0);
        assert_eq!(out[1], out[2], "{out:?}");
        assert_eq!(ex[1][2] - ex[1][1], 15.0);
        assert_eq!(skipped_example(&mixed), Some(1));
        // The heaviest example is never the one left out: here the output
        // lifts off at frame 0 and skips the standing step's first 4.
        let heavy = [(&flying, 1.25), (&standing, -0.25)];
        assert_eq!(key_frames(&heavy, 1.0 / 30.0).1[1], 0);
        assert_eq!(skipped_example(&heavy), Some(1));
        // An example lifting off 18 frames in, weighted −0.23, pulls the
        // output's lift-off to frame 1 (cmu long_walk1's step to footprint
        // 22, held out): it would be played 18 frames in one.
        let a = keys(19, 5, None, 18);
        let b = keys(19, 1, Some(3), 18);
        let late = keys(26, 18, None, 25);
        let c = keys(17, 3, None, 16);
        let pulled = [(&a, 0.888), (&b, 0.396), (&late, -0.228), (&c, -0.056)];
        assert_eq!(key_frames(&pulled, 1.0 / 30.0).1[1], 1);
        assert_eq!(skipped_example(&pulled), Some(2));
        // Without it the lift-off is at frame 4, the heaviest's at 5.
        let rest = [
            (&a, 0.888 / 1.228),
            (&b, 0.396 / 1.228),
            (&c, -0.056 / 1.228),
        ];
        assert_eq!(key_frames(&rest, 1.0 / 30.0).1[1], 4);
        assert_eq!(skipped_example(&rest), None);
        // Two steps of one kind keep all their segments.
        let other = keys(13, 5, None, 12);
        assert_eq!(skipped_example(&[(&standing, 0.6), (&other, 0.4)]), None);
        assert_eq!(skipped_example(&[(&standing, 1.5), (&other, -0.5)]), None);
    }
}
