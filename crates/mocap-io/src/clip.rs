//! Clip: a skeleton plus per-frame local joint transforms.

use crate::euler;
use crate::skeleton::{Channel, Skeleton};
use glam::{DQuat, DVec3};

/// Why a clip could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ClipError {
    #[error("frame time must be a positive finite number of seconds, got {0}")]
    BadFrameTime(f64),
    #[error("expected {expected} values ({frames} frames × {per_frame} channels), got {found}")]
    ValueCount {
        expected: usize,
        frames: usize,
        per_frame: usize,
        found: usize,
    },
    #[error("expected {expected} poses ({frames} frames × {joints} joints), got {found}")]
    PoseCount {
        expected: usize,
        frames: usize,
        joints: usize,
        found: usize,
    },
    #[error("frame {frame}, joint `{joint}`: non-finite value")]
    NonFinite { frame: usize, joint: String },
    #[error("target frame rate must be positive and finite, got {0}")]
    BadFrameRate(f64),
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
#[derive(Debug, Clone, PartialEq)]
pub struct Clip {
    skeleton: Skeleton,
    frame_time: f64,
    frame_count: usize,
    translations: Vec<DVec3>,
    rotations: Vec<DQuat>,
    source: Option<Vec<f64>>,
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
        let joints = skeleton.joint_count();
        let mut translations = Vec::with_capacity(frame_count * joints);
        let mut rotations = Vec::with_capacity(frame_count * joints);
        for frame in 0..frame_count {
            let row = &values[frame * per_frame..(frame + 1) * per_frame];
            for (j, joint) in skeleton.joints().iter().enumerate() {
                let start = skeleton.channel_start(j);
                let vals = &row[start..start + joint.channels.len()];
                if vals.iter().any(|v| !v.is_finite()) {
                    return Err(ClipError::NonFinite {
                        frame,
                        joint: joint.name.clone(),
                    });
                }
                let (t, r) = local_from_channels(joint.offset, &joint.channels, vals);
                translations.push(t);
                rotations.push(r);
            }
        }
        Ok(Clip {
            skeleton,
            frame_time,
            frame_count,
            translations,
            rotations,
            source: Some(values),
        })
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
            translations,
            rotations,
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
    pub fn duration(&self) -> f64 {
        self.frame_count.saturating_sub(1) as f64 * self.frame_time
    }

    fn range(&self, frame: usize) -> std::ops::Range<usize> {
        let n = self.skeleton.joint_count();
        frame * n..(frame + 1) * n
    }

    /// Local translations of all joints at `frame` (panics if out of range).
    pub fn frame_translations(&self, frame: usize) -> &[DVec3] {
        &self.translations[self.range(frame)]
    }

    /// Local rotations of all joints at `frame` (panics if out of range).
    pub fn frame_rotations(&self, frame: usize) -> &[DQuat] {
        &self.rotations[self.range(frame)]
    }

    /// Local translation of the root at `frame`.
    pub fn root_translation(&self, frame: usize) -> DVec3 {
        self.translations[self.range(frame).start]
    }

    /// Mutable access to one frame's local translations and rotations. The
    /// clip forgets its source channel values: the writer will derive them
    /// from the poses.
    pub fn frame_mut(&mut self, frame: usize) -> (&mut [DVec3], &mut [DQuat]) {
        self.source = None;
        let r = self.range(frame);
        (&mut self.translations[r.clone()], &mut self.rotations[r])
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
        for t in &mut self.translations {
            *t *= factor;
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

/// Local translation and rotation of one joint from its channel values.
pub fn local_from_channels(offset: DVec3, channels: &[Channel], values: &[f64]) -> (DVec3, DQuat) {
    let mut t = offset;
    let mut q = DQuat::IDENTITY;
    for (c, &v) in channels.iter().zip(values) {
        if c.is_rotation() {
            q *= euler::axis_rotation(c.axis(), v);
        } else {
            t[c.axis().index()] = v;
        }
    }
    (t, q.normalize())
}
