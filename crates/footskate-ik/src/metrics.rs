//! How much feet slide: per-plant drift, distance to target, heading error,
//! the foot-skating ratio, and the joint jumps a cleanup introduces.
//!
//! All inputs are in metres, Y up. Horizontal means the `x, z` plane.
//!
//! - **Drift** of a plant: the horizontal displacement of the ankle between
//!   consecutive planted frames, mean and max, in mm per frame.
//! - **Distance to target**: horizontal distance of the ankle from the
//!   constraint's position at each planted frame (the position is the ground
//!   point under the ankle, so height is not part of it), mean and max, mm.
//! - **Heading error**: |heading − yaw(ankle → toe)| at each planted frame,
//!   mean and max, degrees.
//! - **Foot-skating ratio** (as in recent motion-synthesis papers, e.g.
//!   Karunratanakul et al. 2023): the share of consecutive frame pairs in
//!   which some foot point (ankle or toe of either foot) is within 5 cm of
//!   its ground height in both frames and moves horizontally more than
//!   2.5 cm per frame at 20 fps, i.e. 0.5 m/s: `0.025 · 20 / fps` m per
//!   frame at the clip's rate. A point's ground height is the 10th
//!   percentile of its height over the clip (the clip summary's rule for
//!   the ground), so ankles, which stand several centimetres above the
//!   floor, are measured against their own planted height.
//!   [`skating_pairs`] gives the pairs in which each foot skates.
//!   [`floor_skating`] is the same against a given floor height (the
//!   standard ratio of those papers), where an ankle standing higher than
//!   5 cm never counts.
//! - **Introduced jump**: the change between consecutive frames of the
//!   correction `p_cleaned − p_raw` of a joint, compared with the raw clip's
//!   own per-frame joint motion `|p(f+1) − p(f)|` ([`motion_percentile`]).
//!   [`boundary_jump`] takes it where a plant's correction fades in and out
//!   (its blend windows, its leg's joints and the root);
//!   [`max_introduced_jump`] over any set of frame pairs.
//! - **Nearest plant** of each frame of a foot ([`nearest_plant`]): whose
//!   ground a swinging foot is kept above by the cleanup, and measured
//!   against.

use crate::constraint::PlantConstraint;
use glam::DVec3;
use mocap_io::fk::ClipPositions;
use mocap_io::geometry::{horizontal_yaw_deg, wrap_deg};
use mocap_io::{Clip, FootJoints, Side, ToePoint};
use serde::{Deserialize, Serialize};

/// Why a metric cannot be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MetricsError {
    /// A joint or End Site index beyond the positions given.
    #[error("{what} index {index} is not in the skeleton ({count} of them)")]
    UnknownJoint {
        /// Which point, e.g. `"ankle joint"` or `"toe End Site"`.
        what: &'static str,
        /// The index given.
        index: usize,
        /// How many joints (or End Sites) there are.
        count: usize,
    },
    /// A frame range that is reversed or ends past the clip.
    #[error("frames {first}..={last} are outside the clip's {frames} frames")]
    FramesOutOfRange {
        /// First frame.
        first: usize,
        /// Last frame (inclusive).
        last: usize,
        /// The clip's frame count.
        frames: usize,
    },
    /// Raw and cleaned positions differ in joint or frame count (as given
    /// here).
    #[error("the two clips differ: {0}")]
    Mismatch(String),
}

/// World positions of one foot's ankle and toe point over a clip.
#[derive(Debug, Clone, PartialEq)]
pub struct FootTrack {
    /// Ankle world position per frame (m).
    pub ankle: Vec<DVec3>,
    /// Toe point world position per frame (m).
    pub toe: Vec<DVec3>,
}

/// Both feet over a clip.
#[derive(Debug, Clone, PartialEq)]
pub struct FootTracks {
    /// Seconds between frames.
    pub frame_time: f64,
    /// The left foot.
    pub left: FootTrack,
    /// The right foot.
    pub right: FootTrack,
}

/// Mean and maximum of a quantity.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Stat {
    /// Mean (0 over no values).
    pub mean: f64,
    /// Maximum (0 over no values).
    pub max: f64,
}

impl Stat {
    fn of(values: impl Iterator<Item = f64>) -> Stat {
        let (mut sum, mut max, mut count) = (0.0, 0.0_f64, 0usize);
        for v in values {
            sum += v;
            max = max.max(v);
            count += 1;
        }
        Stat {
            mean: if count > 0 { sum / count as f64 } else { 0.0 },
            max,
        }
    }
}

/// The metrics of one plant.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PlantMetrics {
    /// Horizontal ankle displacement between consecutive frames while the
    /// ankle is held (to [`PlantConstraint::ankle_last`]), mm per frame.
    pub drift_mm_per_frame: Stat,
    /// Horizontal distance of the ankle from the constraint's position while
    /// it is held, mm.
    pub target_distance_mm: Stat,
    /// |heading − foot yaw| while the ankle is held, degrees.
    pub heading_error_deg: Stat,
    /// Horizontal toe displacement between consecutive frames of the toe-off
    /// pivot (from the ankle's last held frame to the plant's last), mm per
    /// frame; zero without a pivot.
    pub toe_drift_mm_per_frame: Stat,
}

/// Thresholds of the foot-skating ratio.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SkatingSettings {
    /// A point is on the ground when within this height of its ground (m).
    pub height_m: f64,
    /// It skates when it moves more than this per frame at `reference_fps` (m).
    pub distance_m: f64,
    /// The frame rate `distance_m` is given at.
    pub reference_fps: f64,
    /// Percentile of a point's heights taken as its ground height.
    pub ground_percentile: f64,
}

impl Default for SkatingSettings {
    fn default() -> Self {
        SkatingSettings {
            height_m: 0.05,
            distance_m: 0.025,
            reference_fps: 20.0,
            ground_percentile: 0.10,
        }
    }
}

/// The foot-skating ratio of a clip.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Skating {
    /// Share of frame pairs in which either foot skates.
    pub ratio: f64,
    /// Frame pairs in which either foot skates.
    pub skating_pairs: usize,
    /// Frame pairs in the clip.
    pub pairs: usize,
    /// Share of frame pairs in which the left foot skates.
    pub left: f64,
    /// Share of frame pairs in which the right foot skates.
    pub right: f64,
}

fn horizontal(v: DVec3) -> f64 {
    v.x.hypot(v.z)
}

/// Per frame, the planted frame nearest in time — its distance in frames
/// (0 at a planted frame) and its value — from one foot's per-frame plants
/// (`Some(value)` where planted, e.g. the plant's ground height); the
/// earlier one on a tie; `None` for every frame when nothing is planted.
/// The swing's "nearer plant" of the cleanup ([`crate::KovarCleaner`]
/// keeps a swinging foot above its ground) and of measures of it.
pub fn nearest_plant<T: Copy>(planted: &[Option<T>]) -> Vec<Option<(usize, T)>> {
    let mut last = None;
    let mut nearest: Vec<Option<(usize, T)>> = planted
        .iter()
        .enumerate()
        .map(|(f, p)| {
            if let Some(v) = *p {
                last = Some((f, v));
            }
            last.map(|(q, v)| (f - q, v))
        })
        .collect();
    let mut next = None;
    for (f, near) in nearest.iter_mut().enumerate().rev() {
        if let Some(v) = planted[f] {
            next = Some((f, v));
        }
        if let Some((q, v)) = next
            && near.is_none_or(|(d, _)| q - f < d)
        {
            *near = Some((q - f, v));
        }
    }
    nearest
}

/// The `p` quantile (0..=1) of `values`: the sorted value at index
/// `round((n − 1) · p)`, no interpolation (0 for no values).
pub use mocap_io::summary::percentile;

impl FootTracks {
    /// Ankle and toe tracks of `clip` (forward kinematics of every frame).
    pub fn from_clip(clip: &Clip, feet: &FootJoints) -> Result<FootTracks, MetricsError> {
        FootTracks::from_positions(&ClipPositions::compute(clip), feet, clip.frame_time())
    }

    /// Like [`FootTracks::from_clip`], from precomputed positions.
    pub fn from_positions(
        positions: &ClipPositions,
        feet: &FootJoints,
        frame_time: f64,
    ) -> Result<FootTracks, MetricsError> {
        let frames = positions.frames();
        let track = |side: Side| -> Result<FootTrack, MetricsError> {
            let foot = feet.side(side);
            if foot.ankle >= positions.joints {
                return Err(MetricsError::UnknownJoint {
                    what: "ankle joint",
                    index: foot.ankle,
                    count: positions.joints,
                });
            }
            let toe: Vec<DVec3> = match foot.toe {
                ToePoint::Joint(j) if j < positions.joints => {
                    (0..frames).map(|f| positions.joint(f, j)).collect()
                }
                ToePoint::EndSite(e) if e < positions.end_site_count => {
                    (0..frames).map(|f| positions.end_site(f, e)).collect()
                }
                ToePoint::Joint(j) => {
                    return Err(MetricsError::UnknownJoint {
                        what: "toe joint",
                        index: j,
                        count: positions.joints,
                    });
                }
                ToePoint::EndSite(e) => {
                    return Err(MetricsError::UnknownJoint {
                        what: "toe End Site",
                        index: e,
                        count: positions.end_site_count,
                    });
                }
            };
            Ok(FootTrack {
                ankle: (0..frames)
                    .map(|f| positions.joint(f, foot.ankle))
                    .collect(),
                toe,
            })
        };
        Ok(FootTracks {
            frame_time,
            left: track(Side::Left)?,
            right: track(Side::Right)?,
        })
    }

    /// The track of one foot.
    pub fn foot(&self, side: Side) -> &FootTrack {
        match side {
            Side::Left => &self.left,
            Side::Right => &self.right,
        }
    }

    /// Number of frames.
    pub(crate) fn frames(&self) -> usize {
        self.left.ankle.len()
    }
}

/// Horizontal drift of the ankle over `first..=last`, mm per frame.
pub fn plant_drift(track: &FootTrack, first: usize, last: usize) -> Result<Stat, MetricsError> {
    check_frames(track.ankle.len(), first, last)?;
    Ok(drift(&track.ankle, first, last))
}

/// Horizontal displacement of `points` between consecutive frames of
/// `first..=last` (in range), mm per frame.
fn drift(points: &[DVec3], first: usize, last: usize) -> Stat {
    Stat::of((first..last).map(|f| horizontal(points[f + 1] - points[f]) * 1000.0))
}

fn check_frames(frames: usize, first: usize, last: usize) -> Result<(), MetricsError> {
    if first > last || last >= frames {
        return Err(MetricsError::FramesOutOfRange {
            first,
            last,
            frames,
        });
    }
    Ok(())
}

/// Drift, distance to target and heading error of one plant's ankle while
/// it is held, and its toe's drift in the toe-off pivot.
pub fn plant_metrics(
    tracks: &FootTracks,
    c: &PlantConstraint,
) -> Result<PlantMetrics, MetricsError> {
    let track = tracks.foot(c.foot);
    check_frames(tracks.frames(), c.first_frame, c.last_frame)?;
    // (`ankle_last` is within the plant's frames.)
    let (first, last) = (c.first_frame, c.ankle_last());
    Ok(PlantMetrics {
        toe_drift_mm_per_frame: drift(&track.toe, last, c.last_frame),
        drift_mm_per_frame: drift(&track.ankle, first, last),
        target_distance_mm: Stat::of(
            (first..=last).map(|f| horizontal(track.ankle[f] - c.position) * 1000.0),
        ),
        heading_error_deg: Stat::of((first..=last).map(|f| {
            horizontal_yaw_deg(track.toe[f] - track.ankle[f])
                .map_or(0.0, |y| wrap_deg(c.heading_deg - y).abs())
        })),
    })
}

/// The foot-skating ratio (see the module documentation).
pub fn foot_skating(tracks: &FootTracks, settings: &SkatingSettings) -> Skating {
    Skating::of_pairs(&skating_pairs(tracks, settings))
}

impl Skating {
    /// The ratio of per-foot skating flags as [`skating_pairs`] gives them
    /// (for a caller that also needs the flags themselves).
    pub fn of_pairs([left, right]: &[Vec<bool>; 2]) -> Skating {
        let pairs = left.len();
        let share = |count: usize| {
            if pairs > 0 {
                count as f64 / pairs as f64
            } else {
                0.0
            }
        };
        let either = left.iter().zip(right).filter(|(l, r)| **l || **r).count();
        Skating {
            ratio: share(either),
            skating_pairs: either,
            pairs,
            left: share(left.iter().filter(|x| **x).count()),
            right: share(right.iter().filter(|x| **x).count()),
        }
    }
}

/// Per foot (left, right) and frame pair `(f, f + 1)`: whether that foot
/// skates there (its ankle or its toe), as [`foot_skating`] counts it.
pub fn skating_pairs(tracks: &FootTracks, settings: &SkatingSettings) -> [Vec<bool>; 2] {
    let own_ground = |points: &[DVec3]| {
        let heights: Vec<f64> = points.iter().map(|p| p.y).collect();
        vec![percentile(&heights, settings.ground_percentile); points.len()]
    };
    let foot = |t: &FootTrack| -> Vec<bool> {
        let (a, b) = (
            skating_flags(&t.ankle, &own_ground(&t.ankle), tracks.frame_time, settings),
            skating_flags(&t.toe, &own_ground(&t.toe), tracks.frame_time, settings),
        );
        a.iter().zip(&b).map(|(x, y)| *x || *y).collect()
    };
    [foot(&tracks.left), foot(&tracks.right)]
}

/// The standard foot-skating ratio of motion-generation papers: the share
/// of frame pairs in which a foot joint (ankle or toe of either foot) is
/// within `settings.height_m` of the floor in both frames and moves
/// horizontally faster than `settings.distance_m · settings.reference_fps`
/// (0.5 m/s by default). Unlike [`foot_skating`], the floor is given, not
/// taken from each point's own heights: `floor[0]` and `floor[1]` are the
/// floor's height under the left and right foot at each frame (m), e.g.
/// the height of that foot's nearest footprint; `ground_percentile` is not
/// used. An ankle that stands higher than `height_m` above the floor when
/// planted is never counted.
pub fn floor_skating(
    tracks: &FootTracks,
    floor: &[Vec<f64>; 2],
    settings: &SkatingSettings,
) -> Result<Skating, MetricsError> {
    let frames = tracks.frames();
    if let Some(f) = floor.iter().find(|f| f.len() != frames) {
        return Err(MetricsError::Mismatch(format!(
            "{} floor heights for {frames} frames",
            f.len()
        )));
    }
    let foot = |t: &FootTrack, floor: &[f64]| -> Vec<bool> {
        let (a, b) = (
            skating_flags(&t.ankle, floor, tracks.frame_time, settings),
            skating_flags(&t.toe, floor, tracks.frame_time, settings),
        );
        a.iter().zip(&b).map(|(x, y)| *x || *y).collect()
    };
    Ok(Skating::of_pairs(&[
        foot(&tracks.left, &floor[0]),
        foot(&tracks.right, &floor[1]),
    ]))
}

/// Per frame pair `(f, f + 1)` of one point: within `height_m` of
/// `ground[f]` and `ground[f + 1]` and moving horizontally faster than the
/// settings' speed.
fn skating_flags(
    points: &[DVec3],
    ground: &[f64],
    frame_time: f64,
    settings: &SkatingSettings,
) -> Vec<bool> {
    let limit = settings.distance_m * settings.reference_fps * frame_time;
    let low = |f: usize| points[f].y - ground[f] < settings.height_m;
    (0..points.len().saturating_sub(1))
        .map(|f| low(f) && low(f + 1) && horizontal(points[f + 1] - points[f]) > limit)
        .collect()
}

/// The `p` quantile (0..=1) of the per-frame motion `|p(f+1) − p(f)|` of
/// every joint over every frame pair (m per frame).
pub fn motion_percentile(positions: &ClipPositions, p: f64) -> f64 {
    let frames = positions.frames();
    let mut motion = Vec::with_capacity(frames.saturating_sub(1) * positions.joints);
    for f in 0..frames.saturating_sub(1) {
        for j in 0..positions.joints {
            motion.push((positions.joint(f + 1, j) - positions.joint(f, j)).length());
        }
    }
    percentile(&motion, p)
}

/// The largest change between consecutive frames of the correction
/// `cleaned − raw` of any joint (m per frame), over the frame pairs
/// `(f, f + 1)` for which `pairs(f)` is true.
pub fn max_introduced_jump(
    raw: &ClipPositions,
    cleaned: &ClipPositions,
    pairs: impl Fn(usize) -> bool,
) -> Result<f64, MetricsError> {
    if raw.joints != cleaned.joints || raw.frames() != cleaned.frames() {
        return Err(MetricsError::Mismatch(format!(
            "{} joints × {} frames against {} joints × {} frames",
            raw.joints,
            raw.frames(),
            cleaned.joints,
            cleaned.frames()
        )));
    }
    let mut worst: f64 = 0.0;
    for f in 0..raw.frames().saturating_sub(1) {
        if !pairs(f) {
            continue;
        }
        for j in 0..raw.joints {
            let before = cleaned.joint(f, j) - raw.joint(f, j);
            let after = cleaned.joint(f + 1, j) - raw.joint(f + 1, j);
            worst = worst.max((after - before).length());
        }
    }
    Ok(worst)
}

/// The largest introduced jump at plant boundaries and where it is.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct BoundaryJump {
    /// Largest per-frame change of a correction (m per frame).
    pub max_m_per_frame: f64,
    /// The frame pair `(frame, frame + 1)` where it is.
    pub frame: usize,
    /// The joint.
    pub joint: usize,
}

/// The largest per-frame change of the correction `cleaned − raw` that a
/// plant's own blending introduces: over the frame pairs of its blend
/// windows (from `window` frames before its first frame up to that frame,
/// and from its last frame to `window` frames after), for the joints of
/// its leg (`leg_joints`, left then right: the hip and everything below) and
/// the root. Changes inside a plant, where the cleanup removes the sliding
/// the source has there, are not boundary jumps.
pub fn boundary_jump(
    raw: &ClipPositions,
    cleaned: &ClipPositions,
    constraints: &[PlantConstraint],
    window: usize,
    leg_joints: [&[usize]; 2],
) -> Result<BoundaryJump, MetricsError> {
    if raw.joints != cleaned.joints || raw.frames() != cleaned.frames() {
        return Err(MetricsError::Mismatch(format!(
            "{} joints × {} frames against {} joints × {} frames",
            raw.joints,
            raw.frames(),
            cleaned.joints,
            cleaned.frames()
        )));
    }
    let pairs = raw.frames().saturating_sub(1);
    let mut worst = BoundaryJump::default();
    for c in constraints {
        let joints = leg_joints[usize::from(c.foot == Side::Right)];
        if let Some(&j) = joints.iter().find(|&&j| j >= raw.joints) {
            return Err(MetricsError::UnknownJoint {
                what: "leg joint",
                index: j,
                count: raw.joints,
            });
        }
        let before = c.first_frame.saturating_sub(window + 1)..c.first_frame;
        let after = c.last_frame..(c.last_frame + window + 1).min(pairs);
        for f in before.chain(after) {
            for &j in joints.iter().chain(std::iter::once(&0)) {
                let now = cleaned.joint(f, j) - raw.joint(f, j);
                let next = cleaned.joint(f + 1, j) - raw.joint(f + 1, j);
                let jump = (next - now).length();
                if jump > worst.max_m_per_frame {
                    worst = BoundaryJump {
                        max_m_per_frame: jump,
                        frame: f,
                        joint: j,
                    };
                }
            }
        }
    }
    Ok(worst)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used)] // test code

    use super::*;

    #[test]
    fn nearest_plant_is_the_closer_in_time_and_the_earlier_on_a_tie() {
        let planted = [
            None,
            Some('a'),
            None,
            None,
            Some('b'),
            None,
            Some('c'),
            None,
        ];
        let got: Vec<Option<(usize, char)>> = nearest_plant(&planted);
        assert_eq!(
            got,
            [
                Some((1, 'a')),
                Some((0, 'a')),
                Some((1, 'a')),
                Some((1, 'b')),
                Some((0, 'b')),
                Some((1, 'b')),
                Some((0, 'c')),
                Some((1, 'c')),
            ]
        );
        assert_eq!(nearest_plant::<char>(&[None, None]), [None, None]);
    }

    fn track(points: Vec<DVec3>) -> FootTrack {
        FootTrack {
            toe: points
                .iter()
                .map(|p| *p + DVec3::new(0.0, 0.0, 0.15))
                .collect(),
            ankle: points,
        }
    }

    #[test]
    fn drift_and_target_distance() {
        let t = track(
            (0..5)
                .map(|f| DVec3::new(0.002 * f as f64, 0.08, 0.0))
                .collect(),
        );
        let d = plant_drift(&t, 0, 4).unwrap();
        assert!((d.mean - 2.0).abs() < 1e-9 && (d.max - 2.0).abs() < 1e-9);
        assert!(plant_drift(&t, 2, 5).is_err());
        let tracks = FootTracks {
            frame_time: 1.0 / 30.0,
            left: t.clone(),
            right: t,
        };
        let c = PlantConstraint {
            foot: Side::Left,
            first_frame: 0,
            last_frame: 4,
            position: DVec3::ZERO,
            heading_deg: 10.0,
            toe_from: None,
        };
        let m = plant_metrics(&tracks, &c).unwrap();
        assert!((m.target_distance_mm.max - 8.0).abs() < 1e-9);
        assert!((m.heading_error_deg.max - 10.0).abs() < 1e-9);
    }

    #[test]
    fn skating_needs_both_low_frames_and_speed() {
        // 30 fps: the limit is 0.025 · 20 / 30 = 1.67 cm per frame.
        let dt = 1.0 / 30.0;
        let mut points = Vec::new();
        for f in 0..40 {
            let x = if f < 20 { 0.0 } else { 0.02 * (f - 19) as f64 };
            // Lifted high for frames 30.. so that they do not count.
            let y = if f >= 30 { 0.3 } else { 0.0 };
            points.push(DVec3::new(x, y, 0.0));
        }
        let still = track(vec![DVec3::ZERO; 40]);
        let tracks = FootTracks {
            frame_time: dt,
            left: track(points),
            right: still,
        };
        let s = foot_skating(&tracks, &SkatingSettings::default());
        // Pairs 19→20 … 28→29 slide 2 cm on the ground: 10 of 39.
        assert_eq!(s.skating_pairs, 10);
        assert_eq!(s.pairs, 39);
        assert_eq!(s.right, 0.0);
        let [left, right] = skating_pairs(&tracks, &SkatingSettings::default());
        let at: Vec<usize> = (0..39).filter(|&f| left[f]).collect();
        assert_eq!(at, (19..29).collect::<Vec<_>>());
        assert!(right.iter().all(|x| !x) && right.len() == 39);
        // At 10 fps the limit is 5 cm per frame: 2 cm per frame is slow.
        let slow = FootTracks {
            frame_time: 0.1,
            ..tracks.clone()
        };
        assert_eq!(
            foot_skating(&slow, &SkatingSettings::default()).skating_pairs,
            0
        );
    }

    #[test]
    fn floor_skating_measures_against_the_given_floor() {
        // The left ankle slides 2 cm per frame (30 fps: faster than
        // 0.5 m/s) over frames 10..20 at 4 cm above y = 0, then at 8 cm.
        let dt = 1.0 / 30.0;
        let points: Vec<DVec3> = (0..30)
            .map(|f| {
                let y = if f < 20 { 0.04 } else { 0.08 };
                DVec3::new(0.02 * f.max(10) as f64, y, 0.0)
            })
            .collect();
        let tracks = FootTracks {
            frame_time: dt,
            left: FootTrack {
                toe: points.iter().map(|p| *p + DVec3::Y).collect(),
                ankle: points,
            },
            right: track(vec![DVec3::ZERO; 30]),
        };
        let flat = [vec![0.0; 30], vec![0.0; 30]];
        let s = floor_skating(&tracks, &flat, &SkatingSettings::default()).unwrap();
        // Pairs 10→11 … 18→19 (frame 19→20 ends 8 cm up): 9 of 29.
        assert_eq!((s.skating_pairs, s.pairs), (9, 29));
        // A floor 5 cm higher under the left foot puts every frame within.
        let raised = [vec![0.05; 30], vec![0.0; 30]];
        let s = floor_skating(&tracks, &raised, &SkatingSettings::default()).unwrap();
        assert_eq!(s.skating_pairs, 19);
        // The own-ground ratio counts the 8 cm stretch too (its 10th
        // percentile is 4 cm).
        assert_eq!(
            foot_skating(&tracks, &SkatingSettings::default()).skating_pairs,
            19
        );
        assert!(
            floor_skating(
                &tracks,
                &[vec![0.0; 29], vec![0.0; 30]],
                &SkatingSettings::default()
            )
            .is_err()
        );
    }

    fn positions(
        joints: usize,
        frames: usize,
        at: impl Fn(usize, usize) -> DVec3,
    ) -> ClipPositions {
        ClipPositions {
            joints,
            end_site_count: 0,
            positions: (0..frames)
                .flat_map(|f| (0..joints).map(move |j| (f, j)))
                .map(|(f, j)| at(f, j))
                .collect(),
            end_sites: Vec::new(),
        }
    }

    #[test]
    fn boundary_jumps_count_only_the_blend_windows_of_the_plants_leg() {
        // Joint 0 root, 1 left leg, 2 right leg. The cleanup moves the left
        // leg by 1 cm per frame inside its plant (frames 10..=20) and by 3 cm
        // once right after it, the right leg by 5 cm at frame 5 (no plant).
        let raw = positions(3, 40, |f, j| DVec3::new(f as f64, j as f64, 0.0));
        let cleaned = positions(3, 40, |f, j| {
            let base = DVec3::new(f as f64, j as f64, 0.0);
            match j {
                1 if (10..=20).contains(&f) => base + DVec3::X * 0.01 * f as f64,
                1 if f == 21 => base + DVec3::X * (0.2 + 0.03),
                1 if f > 21 => base + DVec3::X * 0.23,
                2 if f >= 5 => base + DVec3::Y * 0.05,
                _ => base,
            }
        });
        let c = PlantConstraint {
            foot: Side::Left,
            first_frame: 10,
            last_frame: 20,
            position: DVec3::ZERO,
            heading_deg: 0.0,
            toe_from: None,
        };
        let j = boundary_jump(&raw, &cleaned, &[c], 3, [&[1], &[2]]).unwrap();
        assert_eq!((j.frame, j.joint), (9, 1));
        assert!((j.max_m_per_frame - 0.1).abs() < 1e-12, "{j:?}");
        let all = max_introduced_jump(&raw, &cleaned, |_| true).unwrap();
        assert!((all - 0.1).abs() < 1e-12);
        // Without the jump into the plant (frame 9 → 10), the largest
        // boundary jump is the 3 cm right after it.
        let cleaned = positions(3, 40, |f, j| {
            let base = DVec3::new(f as f64, j as f64, 0.0);
            match j {
                1 if (10..=20).contains(&f) => base + DVec3::X * 0.01 * (f - 10) as f64,
                1 if f > 20 => base + DVec3::X * 0.13,
                2 if f >= 5 => base + DVec3::Y * 0.05,
                _ => base,
            }
        });
        let j = boundary_jump(&raw, &cleaned, &[c], 3, [&[1], &[2]]).unwrap();
        assert_eq!((j.frame, j.joint), (20, 1));
        assert!((j.max_m_per_frame - 0.03).abs() < 1e-12, "{j:?}");
        assert!(boundary_jump(&raw, &cleaned, &[c], 3, [&[7], &[2]]).is_err());
    }
}
