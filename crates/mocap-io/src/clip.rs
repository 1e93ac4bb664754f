//! Clip: a skeleton plus per-frame local joint transforms.

use crate::euler;
use crate::skeleton::{Axis, Channel, Skeleton};
use glam::{DQuat, DVec3};
use std::sync::OnceLock;

/// Why a clip could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ClipError {
    /// The frame time (seconds) given is not positive and finite.
    #[error("frame time must be a positive finite number of seconds, got {0}")]
    BadFrameTime(f64),
    /// The channel values are not `frames × channels per frame` long.
    #[error("expected {expected} values ({frames} frames × {per_frame} channels), got {found}")]
    ValueCount {
        /// `frames × per_frame`.
        expected: usize,
        /// The frame count given.
        frames: usize,
        /// The skeleton's channel count.
        per_frame: usize,
        /// How many values were given.
        found: usize,
    },
    /// The translations or rotations are not `frames × joints` long.
    #[error("expected {expected} poses ({frames} frames × {joints} joints), got {found}")]
    PoseCount {
        /// `frames × joints`.
        expected: usize,
        /// The frame count given.
        frames: usize,
        /// The skeleton's joint count.
        joints: usize,
        /// The length of the list that does not match.
        found: usize,
    },
    /// A NaN or infinite value (or, for poses, a rotation of near-zero
    /// length).
    #[error("frame {frame}, joint `{joint}`: non-finite value")]
    NonFinite {
        /// The first frame with one.
        frame: usize,
        /// The joint it belongs to.
        joint: String,
    },
    /// The resampling rate (frames per second) is not positive and finite.
    #[error("target frame rate must be positive and finite, got {0}")]
    BadFrameRate(f64),
    /// The length scale factor is not positive and finite.
    #[error("scale factor must be positive and finite, got {0}")]
    BadScale(f64),
}

/// A motion clip.
///
/// Each frame holds, for every joint, the local translation (the rest offset,
/// with the components named by the joint's position channels replaced by
/// their values) and the local rotation as a unit quaternion. The clip also
/// keeps the channel values it was read from until it is edited, so that
/// read → write → read reproduces every value bit for bit.
///
/// A clip built from channel values computes its poses on first use (raw
/// data → runtime data): reading a file costs only tokenising and number
/// parsing, and a clip that is only rewritten never builds quaternions.
#[derive(Debug, Clone)]
pub struct Clip {
    skeleton: Skeleton,
    frame_time: f64,
    frame_count: usize,
    poses: OnceLock<Poses>,
    source: Option<Vec<f64>>,
}

#[derive(Debug, Clone, PartialEq)]
struct Poses {
    translations: Vec<DVec3>,
    rotations: Vec<DQuat>,
}

impl PartialEq for Clip {
    /// Same skeleton, timing, poses and source values.
    fn eq(&self, other: &Clip) -> bool {
        self.skeleton == other.skeleton
            && self.frame_time == other.frame_time
            && self.frame_count == other.frame_count
            && self.source == other.source
            && self.poses() == other.poses()
    }
}

impl Clip {
    /// Builds a clip from raw channel values, `frames × skeleton.channel_count()`
    /// values in file order.
    pub fn from_channels(
        skeleton: Skeleton,
        frame_time: f64,
        frame_count: usize,
        values: Vec<f64>,
    ) -> Result<Clip, ClipError> {
        check_frame_time(frame_time)?;
        let per_frame = skeleton.channel_count();
        let expected = frame_count.saturating_mul(per_frame);
        if values.len() != expected {
            return Err(ClipError::ValueCount {
                expected,
                frames: frame_count,
                per_frame,
                found: values.len(),
            });
        }
        if let Some(i) = values.iter().position(|v| !v.is_finite()) {
            let frame = i / per_frame.max(1);
            let offset = i % per_frame.max(1);
            let joint = (0..skeleton.joint_count())
                .rev()
                .find(|&j| skeleton.channel_start(j) <= offset)
                .and_then(|j| skeleton.joint(j))
                .map(|j| j.name.clone())
                .unwrap_or_default();
            return Err(ClipError::NonFinite { frame, joint });
        }
        Ok(Clip {
            skeleton,
            frame_time,
            frame_count,
            poses: OnceLock::new(),
            source: Some(values),
        })
    }

    fn compute_poses(&self) -> Poses {
        let skeleton = &self.skeleton;
        let joints = skeleton.joint_count();
        let per_frame = skeleton.channel_count();
        let values = self.source.as_deref().unwrap_or(&[]);
        let mut translations = Vec::with_capacity(self.frame_count * joints);
        let mut rotations = Vec::with_capacity(self.frame_count * joints);
        for frame in 0..self.frame_count {
            let row = &values[frame * per_frame..(frame + 1) * per_frame];
            for (j, joint) in skeleton.joints().iter().enumerate() {
                let start = skeleton.channel_start(j);
                let vals = &row[start..start + joint.channels.len()];
                let (t, r) = local_from_channels(joint.offset, &joint.channels, vals);
                translations.push(t);
                rotations.push(r);
            }
        }
        Poses {
            translations,
            rotations,
        }
    }

    fn poses(&self) -> &Poses {
        self.poses.get_or_init(|| self.compute_poses())
    }

    /// The poses for editing; the clip forgets its source values.
    #[allow(clippy::expect_used)] // initialised on the line before
    fn poses_mut(&mut self) -> &mut Poses {
        self.poses();
        self.source = None;
        self.poses.get_mut().expect("poses initialised above")
    }

    /// Builds a clip from local poses (`frames × joints` translations and
    /// rotations, frame-major). Rotations are normalised.
    pub fn from_poses(
        skeleton: Skeleton,
        frame_time: f64,
        frame_count: usize,
        translations: Vec<DVec3>,
        rotations: Vec<DQuat>,
    ) -> Result<Clip, ClipError> {
        check_frame_time(frame_time)?;
        let joints = skeleton.joint_count();
        let expected = frame_count.saturating_mul(joints);
        for found in [translations.len(), rotations.len()] {
            if found != expected {
                return Err(ClipError::PoseCount {
                    expected,
                    frames: frame_count,
                    joints,
                    found,
                });
            }
        }
        for (i, (t, r)) in translations.iter().zip(&rotations).enumerate() {
            if !t.is_finite() || !r.is_finite() || r.length_squared() < 1e-12 {
                return Err(ClipError::NonFinite {
                    frame: i / joints.max(1),
                    joint: skeleton.joints()[i % joints.max(1)].name.clone(),
                });
            }
        }
        let rotations = rotations.into_iter().map(DQuat::normalize).collect();
        Ok(Clip {
            skeleton,
            frame_time,
            frame_count,
            poses: OnceLock::from(Poses {
                translations,
                rotations,
            }),
            source: None,
        })
    }

    /// The skeleton.
    pub fn skeleton(&self) -> &Skeleton {
        &self.skeleton
    }

    /// Seconds between frames.
    pub fn frame_time(&self) -> f64 {
        self.frame_time
    }

    /// Frames per second.
    pub fn fps(&self) -> f64 {
        1.0 / self.frame_time
    }

    /// Number of frames.
    pub fn frame_count(&self) -> usize {
        self.frame_count
    }

    /// The frame rate the file means: the exact rate rounded to a whole number
    /// when it is within 0.01% of one (`Frame Time: 0.0333333` is 30 fps,
    /// not 30.0000300), else the exact rate. Resampling uses it.
    pub fn nominal_fps(&self) -> f64 {
        let fps = self.fps();
        let round = fps.round();
        if round >= 1.0 && ((fps - round) / round).abs() < 1e-4 {
            round
        } else {
            fps
        }
    }

    /// Time from the first to the last frame, in seconds.
    pub(crate) fn duration(&self) -> f64 {
        self.frame_count.saturating_sub(1) as f64 * self.frame_time
    }

    fn range(&self, frame: usize) -> std::ops::Range<usize> {
        let n = self.skeleton.joint_count();
        frame * n..(frame + 1) * n
    }

    /// Local translations of all joints at `frame` (panics if out of range).
    pub fn frame_translations(&self, frame: usize) -> &[DVec3] {
        &self.poses().translations[self.range(frame)]
    }

    /// Local rotations of all joints at `frame` (panics if out of range).
    pub fn frame_rotations(&self, frame: usize) -> &[DQuat] {
        &self.poses().rotations[self.range(frame)]
    }

    /// The frames `range` of this clip, as a clip of their own (same
    /// skeleton and frame time); `range` is clamped to the clip's frames.
    /// Fails as [`Clip::from_poses`] does for what it builds.
    pub fn frames_in(&self, range: std::ops::Range<usize>) -> Result<Clip, ClipError> {
        let end = range.end.min(self.frame_count());
        let start = range.start.min(end);
        let n = self.skeleton().joint_count();
        let poses = self.poses();
        Clip::from_poses(
            self.skeleton().clone(),
            self.frame_time(),
            end - start,
            poses.translations[start * n..end * n].to_vec(),
            poses.rotations[start * n..end * n].to_vec(),
        )
    }

    /// Local translation of the root at `frame`.
    pub fn root_translation(&self, frame: usize) -> DVec3 {
        self.poses().translations[self.range(frame).start]
    }

    /// Mutable access to one frame's local translations and rotations. The
    /// clip forgets its source channel values: the writer will derive them
    /// from the poses.
    pub fn frame_mut(&mut self, frame: usize) -> (&mut [DVec3], &mut [DQuat]) {
        let r = self.range(frame);
        let poses = self.poses_mut();
        (&mut poses.translations[r.clone()], &mut poses.rotations[r])
    }

    /// The channel values the clip was read from, if it has not been edited
    /// since (frame-major, in the skeleton's channel layout).
    pub fn source_channels(&self) -> Option<&[f64]> {
        self.source.as_deref()
    }

    /// The values of one frame in the layout of `layout` (which must be the
    /// clip's skeleton or its [`Skeleton::writer_layout`]). Source values are
    /// used where they exist; rotation channels that the source did not have
    /// are written as 0, which leaves the rotation unchanged.
    pub fn frame_channels(&self, frame: usize, layout: &Skeleton, out: &mut Vec<f64>) {
        out.clear();
        let per_frame = self.skeleton.channel_count();
        let translations = self.frame_translations(frame);
        let rotations = self.frame_rotations(frame);
        for (j, joint) in layout.joints().iter().enumerate() {
            let original = &self.skeleton.joints()[j];
            match &self.source {
                Some(values) => {
                    let row = &values[frame * per_frame..(frame + 1) * per_frame];
                    let start = self.skeleton.channel_start(j);
                    for c in &joint.channels {
                        let value = original
                            .channels
                            .iter()
                            .position(|o| o == c)
                            .map(|p| row[start + p])
                            .unwrap_or(0.0);
                        out.push(value);
                    }
                }
                None => {
                    let axes: Vec<_> = joint.rotation_order().collect();
                    let angles = euler::to_euler_partial(rotations[j], &axes);
                    let mut next_angle = angles.into_iter();
                    for c in &joint.channels {
                        if c.is_rotation() {
                            out.push(next_angle.next().unwrap_or(0.0));
                        } else {
                            out.push(translations[j][c.axis().index()]);
                        }
                    }
                }
            }
        }
    }

    /// Multiplies every length (offsets, end sites, translations and position
    /// channel values) by `factor`. Rotation values are untouched, so an
    /// unedited clip keeps its source rotation values exactly.
    pub fn scale_lengths(&mut self, factor: f64) -> Result<(), ClipError> {
        if !(factor.is_finite() && factor > 0.0) {
            return Err(ClipError::BadScale(factor));
        }
        self.skeleton.scale_offsets(factor);
        if let Some(poses) = self.poses.get_mut() {
            for t in &mut poses.translations {
                *t *= factor;
            }
        }
        if let Some(values) = &mut self.source {
            let per_frame = self.skeleton.channel_count();
            if per_frame > 0 {
                for row in values.chunks_mut(per_frame) {
                    let mut k = 0;
                    for joint in self.skeleton.joints() {
                        for c in &joint.channels {
                            if !c.is_rotation() {
                                row[k] *= factor;
                            }
                            k += 1;
                        }
                    }
                }
            }
        }
        Ok(())
    }

    /// Resamples the clip to `fps` frames per second: linear interpolation
    /// for translations, slerp (shortest path) for rotations. Source time is
    /// measured at [`Clip::nominal_fps`], so 30 → 60 fps puts every source
    /// frame on an output frame. The duration is kept up to one target frame;
    /// the result has no source channel values.
    pub fn resample(&self, fps: f64) -> Result<Clip, ClipError> {
        if !(fps.is_finite() && fps > 0.0) {
            return Err(ClipError::BadFrameRate(fps));
        }
        let frame_time = 1.0 / fps;
        let n = self.skeleton.joint_count();
        // Source frames per target frame, from the nominal rate.
        let ratio = self.nominal_fps() / fps;
        let frames = if self.frame_count == 0 {
            0
        } else {
            // Small epsilon so that 3.0 s at 60 fps gives 181 frames, not 180.
            ((self.frame_count - 1) as f64 / ratio + 1e-9).floor() as usize + 1
        };
        let mut translations = Vec::with_capacity(frames * n);
        let mut rotations = Vec::with_capacity(frames * n);
        for f in 0..frames {
            let mut src = (f as f64 * ratio).min((self.frame_count - 1) as f64);
            if (src - src.round()).abs() < 1e-9 {
                src = src.round();
            }
            let a = src.floor() as usize;
            let b = (a + 1).min(self.frame_count - 1);
            let s = src - a as f64;
            let (ta, tb) = (self.frame_translations(a), self.frame_translations(b));
            let (ra, rb) = (self.frame_rotations(a), self.frame_rotations(b));
            for j in 0..n {
                translations.push(ta[j].lerp(tb[j], s));
                let mut qb = rb[j];
                if ra[j].dot(qb) < 0.0 {
                    qb = -qb;
                }
                rotations.push(ra[j].slerp(qb, s).normalize());
            }
        }
        Clip::from_poses(
            self.skeleton.clone(),
            frame_time,
            frames,
            translations,
            rotations,
        )
    }
}

fn check_frame_time(frame_time: f64) -> Result<(), ClipError> {
    if frame_time.is_finite() && frame_time > 0.0 {
        Ok(())
    } else {
        Err(ClipError::BadFrameTime(frame_time))
    }
}

/// `q · R_axis(degrees)`, written out for a single-axis rotation (6
/// multiplications instead of a general quaternion product).
#[inline]
fn mul_axis(q: DQuat, axis: Axis, degrees: f64) -> DQuat {
    let (s, c) = (degrees.to_radians() * 0.5).sin_cos();
    let (w, x, y, z) = (q.w, q.x, q.y, q.z);
    match axis {
        Axis::X => DQuat::from_xyzw(w * s + c * x, c * y + s * z, c * z - s * y, w * c - x * s),
        Axis::Y => DQuat::from_xyzw(c * x - s * z, w * s + c * y, c * z + s * x, w * c - y * s),
        Axis::Z => DQuat::from_xyzw(c * x + s * y, c * y - s * x, w * s + c * z, w * c - z * s),
    }
}

/// Local translation and rotation of one joint from its channel values.
pub(crate) fn local_from_channels(
    offset: DVec3,
    channels: &[Channel],
    values: &[f64],
) -> (DVec3, DQuat) {
    let mut t = offset;
    let mut q = DQuat::IDENTITY;
    for (c, &v) in channels.iter().zip(values) {
        if c.is_rotation() {
            q = mul_axis(q, c.axis(), v);
        } else {
            t[c.axis().index()] = v;
        }
    }
    (t, q.normalize())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::skeleton::Joint;
    use proptest::prelude::*;

    #[test]
    fn frames_in_keeps_those_frames_and_clamps_the_range() {
        let joint = |name: &str, parent| Joint {
            name: name.into(),
            parent,
            offset: DVec3::X,
            channels: vec![Channel::Xrotation],
        };
        let s = Skeleton::new(vec![joint("a", None), joint("b", Some(0))], vec![]).unwrap();
        let t: Vec<DVec3> = (0..10).map(|i| DVec3::splat(i as f64)).collect();
        let r = vec![DQuat::IDENTITY; 10];
        let clip = Clip::from_poses(s, 0.1, 5, t, r).unwrap();
        let mid = clip.frames_in(1..3).unwrap();
        assert_eq!(mid.frame_count(), 2);
        assert_eq!(mid.frame_translations(0), clip.frame_translations(1));
        assert_eq!(mid.frame_translations(1), clip.frame_translations(2));
        assert_eq!(clip.frames_in(3..99).unwrap().frame_count(), 2);
    }

    proptest! {
        #[test]
        fn single_axis_product_equals_the_general_one(
            axes in proptest::collection::vec(0usize..3, 1..4),
            angles in proptest::collection::vec(-720.0f64..720.0, 3),
        ) {
            let channels: Vec<Channel> = axes.iter().map(|&a| Channel::rotation(Axis::ALL[a])).collect();
            let (_, fast) = local_from_channels(DVec3::ZERO, &channels, &angles);
            let general = euler::from_euler(axes.iter().zip(&angles).map(|(&a, &d)| (Axis::ALL[a], d)));
            prop_assert!(fast.dot(general).abs() > 1.0 - 1e-12);
        }
    }
}
