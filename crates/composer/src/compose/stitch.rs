//! Joining clips without seams: inertialization, and time scaling.
//!
//! **Joins.** Consecutive steps meet at a touch-down: step `e` ends when
//! its action foot lands, the moment at which step `e + 1` has that foot's
//! first contact ([`Segment::first`]: frame 0 in walking; later in running,
//! where a step starts with the flight before it). The output plays step
//! `e` up to the frame before its touch-down and continues with step
//! `e + 1` from that moment. The two clips come from different blends, so at the join their
//! poses and velocities differ a little. We use **inertialization**
//! (Bollo 2016, *Inertialization: high-performance animation transitions
//! in Gears of War*; the critically damped form of Holden's
//! *Dead Blending* notes): the difference between the pose the previous
//! step would have had at the join and the new step's first pose — in
//! every joint's local rotation (as a rotation vector) and translation —
//! and the difference of their velocities are added to the new step and
//! decay with a critically damped spring,
//! `x(t) = e^{−y t} (x₀ + (v₀ + y x₀) t)`, `y = 2 ln 2 / half-life`. The
//! output's pose and velocity are continuous at the join, and the new
//! step's own motion takes over smoothly, with no frame of the old step
//! mixed in (unlike a cross-fade, which also doubles the blend cost and
//! lets the feet of both clips slide against each other).
//!
//! **Half-lives.** The segment's own ([`Segment::half_life_s`]: 0.1 s
//! between steps, 0.15 s into and out of the standing pose, see
//! `StitchOptions`). A join whose translation offset is large gets a
//! longer half-life, 2 s per metre of offset beyond 0.1 m (at most 0.4 s),
//! at most half of the time from the join to the segment's own join (its
//! touch-down), and never below the segment's half-life.
//! Why: docs/decisions/compose-join-half-lives.md.
//!
//! **Time scaling.** [`retime`] resamples a step by a factor (positions
//! linearly, rotations by normalised linear interpolation between
//! neighbouring frames) and moves its contact events with it.

use glam::{DQuat, DVec3};
use mocap_io::{Clip, Side};
use step_db::contact::Interval;

/// A step (or standing segment) in the world, ready to be joined.
#[derive(Debug, Clone)]
pub struct Segment {
    pub clip: Clip,
    /// The first frame played: the moment of the previous segment's join.
    /// For a running step it is its support foot's touch-down, which comes
    /// after the step's first frame (step-db starts a step at its action
    /// foot's lift-off when that comes first, so consecutive running steps
    /// overlap by their flight).
    pub first: usize,
    /// Frames `0..emit` are played; frame `emit` is the join, replaced by
    /// the next segment's first frame. The last segment plays every frame.
    pub emit: usize,
    /// Half-life of the inertialization into this segment (seconds).
    pub half_life_s: f64,
    /// Per frame, the footprint each foot (left, right) stands on, if any.
    pub planted: Vec<[Option<usize>; 2]>,
}

/// The joined motion.
#[derive(Debug, Clone)]
pub struct Stitched {
    pub clip: Clip,
    /// Per output frame, the footprint each foot (left, right) stands on.
    pub planted: Vec<[Option<usize>; 2]>,
    /// First output frame of each segment.
    pub starts: Vec<usize>,
    /// Per segment, the rate `y` of the critically damped decay of the
    /// join into it (`x(t) = e^{−y t} (x₀ + (v₀ + y x₀) t)`; 0 for the
    /// first segment, which has no join).
    pub decay_rates: Vec<f64>,
}

impl Stitched {
    /// The output frames segment `si` plays (empty past the last segment).
    pub fn frames_of(&self, si: usize) -> std::ops::Range<usize> {
        let n = self.planted.len();
        let start = self.starts.get(si).copied().unwrap_or(n).min(n);
        let end = self.starts.get(si + 1).copied().unwrap_or(n).min(n);
        start..end.max(start)
    }
}

/// Index of a side in `[left, right]` arrays.
pub fn side_index(side: Side) -> usize {
    match side {
        Side::Left => 0,
        Side::Right => 1,
    }
}

fn rotvec(q: DQuat) -> DVec3 {
    let q = if q.w < 0.0 { -q } else { q };
    q.to_scaled_axis()
}

/// The critically damped decay of an offset `x0` with velocity `v0`
/// (per second) at rate `y`, `t` seconds after the join.
pub(crate) fn decay<T>(x0: T, v0: T, y: f64, t: f64) -> T
where
    T: Copy + std::ops::Add<Output = T> + std::ops::Mul<f64, Output = T>,
{
    (x0 + (v0 + x0 * y) * t) * (-y * t).exp()
}

/// Translation offsets up to this (m) decay at the segment's half-life.
const SMALL_OFFSET_M: f64 = 0.1;
/// Half-life per metre of translation offset beyond that (s/m).
const SLOW_S_PER_M: f64 = 2.0;
/// The longest half-life a large offset gets (s).
const MAX_HALF_LIFE_S: f64 = 0.4;
/// ... and at most this share of the time to the segment's own join.
const MAX_SHARE_OF_STEP: f64 = 0.5;

struct Offsets {
    rot: Vec<(DVec3, DVec3)>,
    pos: Vec<(DVec3, DVec3)>,
    y: f64,
}

/// Joins `segments` (same skeleton and frame time) by inertialization.
pub fn stitch(segments: &[Segment]) -> Result<Stitched, String> {
    let Some(first) = segments.first() else {
        return Err("nothing to join".into());
    };
    let skeleton = first.clip.skeleton().clone();
    let dt = first.clip.frame_time();
    let n = skeleton.joint_count();
    let total: usize = segments.iter().map(|s| s.emit).sum();
    let mut out_t: Vec<DVec3> = Vec::with_capacity(total * n);
    let mut out_r: Vec<DQuat> = Vec::with_capacity(total * n);
    let mut planted = Vec::with_capacity(total);
    let mut starts = Vec::with_capacity(segments.len());
    let mut decay_rates = Vec::with_capacity(segments.len());
    // The pose the previous segment would have had at the join, and the
    // frame before it (both with that segment's offsets applied).
    let mut prev: Option<[(Vec<DVec3>, Vec<DQuat>); 2]> = None;
    let mut frame_t = vec![DVec3::ZERO; n];
    let mut frame_r = vec![DQuat::IDENTITY; n];
    for (si, seg) in segments.iter().enumerate() {
        let c = &seg.clip;
        if c.skeleton().joint_count() != n || (c.frame_time() - dt).abs() > 1e-9 {
            return Err(format!(
                "segment {si}: skeleton or frame time differs from the first segment's"
            ));
        }
        let frames = c.frame_count();
        if frames == 0
            || seg.emit > frames
            || seg.planted.len() != frames
            || seg.first >= frames.max(1)
            || (seg.first >= seg.emit && si + 1 != segments.len())
        {
            return Err(format!(
                "segment {si}: {frames} frames, {} contact rows, plays {}",
                seg.planted.len(),
                seg.emit
            ));
        }
        let last = si + 1 == segments.len();
        if !last && seg.emit == 0 {
            return Err(format!("segment {si}: plays no frame before its join"));
        }
        if !last && seg.emit >= frames {
            return Err(format!(
                "segment {si}: its join frame {} is past its end",
                seg.emit
            ));
        }
        let (d0t, d0r) = (
            c.frame_translations(seg.first),
            c.frame_rotations(seg.first),
        );
        let f1 = (seg.first + 1).min(frames - 1);
        let (d1t, d1r) = (c.frame_translations(f1), c.frame_rotations(f1));
        let offsets = prev.take().map(|[(st, sr), (pt, pr)]| {
            let rot = (0..n)
                .map(|j| {
                    let x0 = rotvec(sr[j] * d0r[j].inverse());
                    let ws = rotvec(sr[j] * pr[j].inverse()) / dt;
                    let wd = if f1 > seg.first {
                        rotvec(d1r[j] * d0r[j].inverse()) / dt
                    } else {
                        DVec3::ZERO
                    };
                    (x0, ws - wd)
                })
                .collect();
            let pos: Vec<(DVec3, DVec3)> = (0..n)
                .map(|j| {
                    let x0 = st[j] - d0t[j];
                    let vs = (st[j] - pt[j]) / dt;
                    let vd = if f1 > seg.first {
                        (d1t[j] - d0t[j]) / dt
                    } else {
                        DVec3::ZERO
                    };
                    (x0, vs - vd)
                })
                .collect();
            // A large offset (consecutive steps that disagree on where the
            // body is, e.g. a walking step followed by a running one) decays
            // more slowly, so that the speed it adds stays below about
            // 0.5 m/s: the offset's peak rate is ≈ 0.74 · x₀ / half-life.
            let largest = pos.iter().map(|(x0, _)| x0.length()).fold(0.0, f64::max);
            let mut slow =
                ((largest - SMALL_OFFSET_M).max(0.0) * SLOW_S_PER_M).min(MAX_HALF_LIFE_S);
            if si + 1 != segments.len() {
                // Mostly gone before the step lands (see the module docs).
                slow = slow.min(MAX_SHARE_OF_STEP * (seg.emit - seg.first) as f64 * dt);
            }
            let half_life = seg.half_life_s.max(slow);
            let y = 2.0 * std::f64::consts::LN_2 / half_life.max(1e-3);
            Offsets { rot, pos, y }
        });
        starts.push(planted.len());
        decay_rates.push(offsets.as_ref().map_or(0.0, |o| o.y));
        let upto = if last { frames } else { seg.emit + 1 };
        let mut before_join: Option<(Vec<DVec3>, Vec<DQuat>)> = None;
        for f in seg.first..upto {
            frame_t.copy_from_slice(c.frame_translations(f));
            frame_r.copy_from_slice(c.frame_rotations(f));
            if let Some(o) = &offsets {
                let t = (f - seg.first) as f64 * dt;
                for j in 0..n {
                    let (x0, v0) = o.rot[j];
                    let dr = decay(x0, v0, o.y, t);
                    frame_r[j] = (DQuat::from_scaled_axis(dr) * frame_r[j]).normalize();
                    let (x0, v0) = o.pos[j];
                    frame_t[j] += decay(x0, v0, o.y, t);
                }
            }
            if last || f < seg.emit {
                out_t.extend_from_slice(&frame_t);
                out_r.extend_from_slice(&frame_r);
                planted.push(seg.planted[f]);
            }
            if !last && f + 1 == seg.emit {
                before_join = Some((frame_t.clone(), frame_r.clone()));
            }
            if !last && f == seg.emit {
                let b = before_join
                    .take()
                    .unwrap_or_else(|| (frame_t.clone(), frame_r.clone()));
                prev = Some([(frame_t.clone(), frame_r.clone()), b]);
            }
        }
    }
    let frames = planted.len();
    let clip = Clip::from_poses(skeleton, dt, frames, out_t, out_r).map_err(|e| e.to_string())?;
    Ok(Stitched {
        clip,
        planted,
        starts,
        decay_rates,
    })
}

/// A step's clip with its contact events.
#[derive(Debug, Clone)]
pub struct Timed {
    pub clip: Clip,
    /// Per frame, whether each foot (left, right) touches the ground.
    pub contact: Vec<[bool; 2]>,
    pub liftoff: usize,
    pub touchdown: usize,
    pub flights: Vec<Interval>,
}

fn nlerp(a: DQuat, b: DQuat, t: f64) -> DQuat {
    let b = if a.dot(b) < 0.0 { -b } else { b };
    let q = a * (1.0 - t) + b * t;
    let l = q.length();
    if l > 1e-12 { q / l } else { a }
}

/// Plays `step` `factor` times as long (factor > 0; 1 = unchanged).
pub fn retime(step: &Timed, factor: f64) -> Result<Timed, String> {
    let frames = step.clip.frame_count();
    if frames < 2 || (factor - 1.0).abs() < 1e-9 {
        return Ok(step.clone());
    }
    if !factor.is_finite() || factor <= 0.0 {
        return Err(format!("time scale {factor} must be a positive number"));
    }
    let span = (frames - 1) as f64;
    let out_frames = ((span * factor).round() as usize).max(1) + 1;
    let out_span = (out_frames - 1) as f64;
    let n = step.clip.skeleton().joint_count();
    let mut t = Vec::with_capacity(out_frames * n);
    let mut r = Vec::with_capacity(out_frames * n);
    let mut contact = Vec::with_capacity(out_frames);
    for f in 0..out_frames {
        let u = f as f64 * span / out_span;
        let a = (u.floor() as usize).min(frames - 1);
        let b = (a + 1).min(frames - 1);
        let w = u - a as f64;
        let (ta, tb) = (
            step.clip.frame_translations(a),
            step.clip.frame_translations(b),
        );
        let (ra, rb) = (step.clip.frame_rotations(a), step.clip.frame_rotations(b));
        for j in 0..n {
            t.push(ta[j].lerp(tb[j], w));
            r.push(nlerp(ra[j], rb[j], w));
        }
        contact.push(step.contact[(u.round() as usize).min(frames - 1)]);
    }
    let map = |x: usize| ((x as f64 * out_span / span).round() as usize).min(out_frames - 1);
    let clip = Clip::from_poses(
        step.clip.skeleton().clone(),
        step.clip.frame_time(),
        out_frames,
        t,
        r,
    )
    .map_err(|e| e.to_string())?;
    Ok(Timed {
        clip,
        contact,
        liftoff: map(step.liftoff),
        touchdown: map(step.touchdown),
        flights: step
            .flights
            .iter()
            .map(|i| Interval {
                start: map(i.start),
                end: map(i.end),
            })
            .collect(),
    })
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used)]
    use super::*;

    const DT: f64 = 1.0 / 30.0;

    fn skeleton() -> mocap_io::Skeleton {
        let bvh = "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n  End Site\n  {\n    OFFSET 0 1 0\n  }\n}\nMOTION\nFrames: 1\nFrame Time: 0.0333333\n0 0 0 0 0 0\n";
        mocap_io::bvh::read_str(bvh)
            .expect("test BVH")
            .clip
            .skeleton()
            .clone()
    }

    /// A root walking along +Z at 0.1 m per frame from `from`.
    fn segment(from: DVec3, frames: usize, emit: usize, half_life_s: f64) -> Segment {
        let t = (0..frames)
            .map(|f| from + DVec3::Z * (0.1 * f as f64))
            .collect();
        let clip = Clip::from_poses(skeleton(), DT, frames, t, vec![DQuat::IDENTITY; frames])
            .expect("clip");
        Segment {
            clip,
            first: 0,
            emit,
            half_life_s,
            planted: vec![[None, None]; frames],
        }
    }

    fn root(s: &Stitched, f: usize) -> DVec3 {
        s.clip.frame_translations(f)[0]
    }

    #[test]
    fn a_join_keeps_the_pose_and_velocity_of_the_step_before_it() {
        // The second step is 5 cm to the side of where the first one goes.
        let a = segment(DVec3::ZERO, 10, 9, 0.1);
        let b = segment(DVec3::new(0.05, 0.0, 0.9), 10, 9, 0.1);
        let out = stitch(&[a.clone(), b]).unwrap();
        assert_eq!(out.starts, vec![0, 9]);
        // At the join the output is where the first step would have been…
        assert!((root(&out, 9) - a.clip.frame_translations(9)[0]).length() < 1e-12);
        // …and moves on at about its speed: the 5 cm fade out over a few
        // frames instead of in one.
        let v = root(&out, 10) - root(&out, 9);
        assert!((v - DVec3::Z * 0.1).length() < 0.01, "{v:?}");
        // Three half-lives on, under a tenth of the offset is left.
        let left = (root(&out, 18) - DVec3::new(0.05, 0.0, 1.8)).length();
        assert!(left < 0.005, "{left}");
    }

    #[test]
    fn a_large_offset_is_mostly_gone_when_the_step_lands() {
        // A 0.5 m disagreement at the join into an 8-frame step; the step
        // after it continues the second step's own path.
        let a = segment(DVec3::ZERO, 10, 9, 0.1);
        let b = segment(DVec3::new(0.5, 0.0, 0.9), 9, 8, 0.1);
        let c = segment(DVec3::new(0.5, 0.0, 1.7), 5, 5, 0.1);
        let out = stitch(&[a, b, c]).unwrap();
        assert_eq!(out.starts, vec![0, 9, 17]);
        // What is left of the offset where the second step lands (at the
        // 0.4 s half-life a large offset gets otherwise: 76 %).
        let left = (root(&out, 17) - DVec3::new(0.5, 0.0, 1.7)).length();
        assert!(left < 0.3 * 0.5, "{left:.3} m of 0.5 m left at the landing");
        assert!(left > 0.0);
    }
}
