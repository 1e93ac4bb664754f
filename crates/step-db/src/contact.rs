//! Foot contacts: when each foot is planted.
//!
//! The default [`VelocityHeightDetector`] follows the velocity-and-height
//! detector the paper cites (\[11\]), with every threshold in physical units so
//! that it does not depend on the frame rate. A foot is a set of *sole
//! points* (ankle, toe joint and the End Sites below the ankle), so heel
//! strike (ankle low, toe up) and toe-off (toe low, heel up) both count as
//! contact. A point supports the body at a frame when it is
//!
//! - **slow**: horizontal speed below `max_speed` and vertical speed below
//!   `max_vertical_speed` (centred differences over ±`velocity_half_window_s`), and
//! - **at the bottom of its own path**: less than `own_min_margin` above its own
//!   minimum within ±`own_min_window_s`, and
//! - **near the local ground**: less than `max_height` (`+ ankle_extra_height`
//!   for the ankle) above the *local ground*, the lowest sole point of either
//!   foot within ±`ground_window_s`.
//!
//! or when it is right on the local ground (within `slide_height`) and slower
//! than `max_slide_speed` (braking and pivoting feet). Height alone never
//! decides: the local ground follows the feet, so a foot resting on a
//! platform or stair tread far above the floor is in contact, and a foot
//! that is low but moving is not.
//!
//! Hysteresis: a contact starts where the strict test holds for
//! `velocity_half_window_s` in a row (so one borderline sample at a high
//! frame rate cannot start it), and lasts while the looser thresholds
//! (`release_factor` × the speed limits, `+ release_height`) hold.
//! Then gaps up to `max_gap_s` are filled and contacts shorter than
//! `min_contact_s` are dropped.

use glam::DVec3;
use mocap_io::fk::ClipPositions;
use mocap_io::{Clip, FootJoints, Side, ToePoint};
use serde::{Deserialize, Serialize};

/// A closed range of frames, `start..=end`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct Interval {
    /// First frame (inclusive).
    pub start: usize,
    /// Last frame (inclusive, ≥ `start`).
    pub end: usize,
}

impl Interval {
    /// Number of frames.
    pub fn len(&self) -> usize {
        self.end + 1 - self.start
    }

    /// Never true: an interval holds at least one frame.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// True when `frame` is inside.
    pub fn contains(&self, frame: usize) -> bool {
        (self.start..=self.end).contains(&frame)
    }

    /// The maximal runs of `true` in `on`, in order.
    pub fn runs(on: &[bool]) -> Vec<Interval> {
        let mut out = Vec::new();
        let mut start = None;
        for (f, &v) in on.iter().enumerate() {
            match (v, start) {
                (true, None) => start = Some(f),
                (false, Some(s)) => {
                    out.push(Interval {
                        start: s,
                        end: f - 1,
                    });
                    start = None;
                }
                _ => {}
            }
        }
        if let Some(s) = start {
            out.push(Interval {
                start: s,
                end: on.len() - 1,
            });
        }
        out
    }

    /// Shifts both ends by `-by`.
    pub fn shifted_back(&self, by: usize) -> Interval {
        Interval {
            start: self.start - by,
            end: self.end - by,
        }
    }
}

/// What kind of sole point a track is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum SolePoint {
    /// The ankle joint.
    Ankle,
    /// The toe joint.
    Toe,
    /// An End Site below the ankle.
    EndSite,
}

/// World positions (metres, Y up) of a foot's sole points over a clip.
#[derive(Debug, Clone, PartialEq)]
pub struct FootTrack {
    /// Each sole point with its world position at every frame.
    pub points: Vec<(SolePoint, Vec<DVec3>)>,
}

/// The sole tracks of both feet.
#[derive(Debug, Clone, PartialEq)]
pub struct SoleTracks {
    /// Seconds per frame.
    pub frame_time: f64,
    /// Number of frames of every track.
    pub frames: usize,
    /// The left foot's sole points.
    pub left: FootTrack,
    /// The right foot's sole points.
    pub right: FootTrack,
}

impl SoleTracks {
    /// Sole points of both feet of `clip`, which must be in metres, Y up.
    pub fn from_clip(clip: &Clip, feet: &FootJoints) -> SoleTracks {
        let positions = ClipPositions::compute(clip);
        SoleTracks::from_positions(clip, feet, &positions)
    }

    /// Like [`SoleTracks::from_clip`], from precomputed positions.
    pub fn from_positions(clip: &Clip, feet: &FootJoints, positions: &ClipPositions) -> SoleTracks {
        let s = clip.skeleton();
        let frames = clip.frame_count();
        let track = |side: Side| {
            let foot = feet.side(side);
            let joint = |j: usize| {
                (0..frames)
                    .map(|f| positions.joint(f, j))
                    .collect::<Vec<_>>()
            };
            let mut points = vec![(SolePoint::Ankle, joint(foot.ankle))];
            if let ToePoint::Joint(t) = foot.toe {
                points.push((SolePoint::Toe, joint(t)));
            }
            for (e, site) in s.end_sites().iter().enumerate() {
                if s.is_ancestor(foot.ankle, site.parent) {
                    points.push((
                        SolePoint::EndSite,
                        (0..frames).map(|f| positions.end_site(f, e)).collect(),
                    ));
                }
            }
            FootTrack { points }
        };
        SoleTracks {
            frame_time: clip.frame_time(),
            frames,
            left: track(Side::Left),
            right: track(Side::Right),
        }
    }

    /// The track of one foot.
    pub fn foot(&self, side: Side) -> &FootTrack {
        match side {
            Side::Left => &self.left,
            Side::Right => &self.right,
        }
    }
}

/// Contact intervals of both feet, in frames, sorted and disjoint per foot.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct FootContacts {
    /// Number of frames the contacts cover (`0..frames`).
    pub frames: usize,
    /// Contacts of the left foot.
    pub left: Vec<Interval>,
    /// Contacts of the right foot.
    pub right: Vec<Interval>,
}

impl FootContacts {
    /// The contacts of one foot.
    pub fn foot(&self, side: Side) -> &[Interval] {
        match side {
            Side::Left => &self.left,
            Side::Right => &self.right,
        }
    }

    /// True when `side` is in contact at `frame`.
    pub fn in_contact(&self, side: Side, frame: usize) -> bool {
        self.foot(side).iter().any(|i| i.contains(frame))
    }

    /// Touch-downs after frame 0, of either foot, in time order.
    pub fn onsets(&self) -> Vec<(usize, Side)> {
        let mut v: Vec<(usize, Side)> = [Side::Left, Side::Right]
            .into_iter()
            .flat_map(|side| {
                self.foot(side)
                    .iter()
                    .filter(|i| i.start > 0)
                    .map(move |i| (i.start, side))
            })
            .collect();
        v.sort_by_key(|&(f, s)| (f, s == Side::Right));
        v
    }

    /// Airborne phases: maximal frame ranges in which neither foot is in
    /// contact, excluding ranges that touch the clip's ends.
    pub fn flights(&self) -> Vec<Interval> {
        let air: Vec<bool> = (0..self.frames)
            .map(|f| !self.in_contact(Side::Left, f) && !self.in_contact(Side::Right, f))
            .collect();
        Interval::runs(&air)
            .into_iter()
            .filter(|i| i.start > 0 && i.end + 1 < self.frames)
            .collect()
    }

    /// The same contacts with left and right exchanged (for mirrored clips).
    pub(crate) fn swapped(&self) -> FootContacts {
        FootContacts {
            frames: self.frames,
            left: self.right.clone(),
            right: self.left.clone(),
        }
    }
}

/// Decides when each foot is planted. Implement this to replace the default.
pub trait ContactDetector {
    /// Contacts of both feet from their sole tracks (metres, Y up).
    fn detect(&self, soles: &SoleTracks) -> FootContacts;
}

/// Settings of [`VelocityHeightDetector`]; lengths in metres, times in seconds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DetectorSettings {
    /// Largest horizontal speed of a supporting sole point, m/s.
    pub max_speed: f64,
    /// Largest vertical speed of a supporting sole point, m/s.
    pub max_vertical_speed: f64,
    /// Half-width of the centred difference that measures speeds, seconds;
    /// also how long the strict test must hold to start a contact.
    pub velocity_half_window_s: f64,
    /// Largest height above the local ground, metres.
    pub max_height: f64,
    /// Extra height allowed for the ankle, metres.
    pub ankle_extra_height: f64,
    /// Half-width of the window whose lowest sole point is the local
    /// ground, seconds.
    pub ground_window_s: f64,
    /// Largest height above the point's own minimum, metres.
    pub own_min_margin: f64,
    /// Half-width of the window of the point's own minimum, seconds.
    pub own_min_window_s: f64,
    /// Height above the local ground within which a slow sliding point
    /// counts as contact, metres.
    pub slide_height: f64,
    /// Largest horizontal speed of a sliding point, m/s.
    pub max_slide_speed: f64,
    /// Factor on the speed limits while a contact lasts (hysteresis).
    pub release_factor: f64,
    /// Extra height allowed while a contact lasts, metres.
    pub release_height: f64,
    /// Longest gap between two contacts that is filled, seconds.
    pub max_gap_s: f64,
    /// Shortest contact kept (contacts cut by the clip's ends excepted),
    /// seconds.
    pub min_contact_s: f64,
}

impl Default for DetectorSettings {
    /// Tuned on the shared captures (30 and 120 fps, flat ground); they
    /// reproduce the contact counts of the verified labels.
    fn default() -> Self {
        DetectorSettings {
            max_speed: 0.8,
            max_vertical_speed: 0.5,
            velocity_half_window_s: 1.0 / 30.0,
            max_height: 0.10,
            ankle_extra_height: 0.08,
            ground_window_s: 0.75,
            own_min_margin: 0.03,
            own_min_window_s: 0.15,
            slide_height: 0.02,
            max_slide_speed: 1.5,
            release_factor: 1.25,
            release_height: 0.01,
            max_gap_s: 0.04,
            min_contact_s: 0.06,
        }
    }
}

/// The default detector: velocity, height relative to the local ground,
/// hysteresis and a minimum duration.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct VelocityHeightDetector {
    /// The thresholds.
    pub settings: DetectorSettings,
}

fn frames_for(seconds: f64, frame_time: f64) -> usize {
    (seconds / frame_time).round().max(0.0) as usize
}

/// Minimum of `v` over a centred window of ±`k` samples (monotone deque, O(n)).
fn running_min(v: &[f64], k: usize) -> Vec<f64> {
    let n = v.len();
    let mut out = vec![0.0; n];
    let mut dq: std::collections::VecDeque<usize> = std::collections::VecDeque::new();
    let mut next = 0;
    for (i, slot) in out.iter_mut().enumerate() {
        let hi = (i + k).min(n.saturating_sub(1));
        while next <= hi && next < n {
            while dq.back().is_some_and(|&b| v[b] >= v[next]) {
                dq.pop_back();
            }
            dq.push_back(next);
            next += 1;
        }
        while dq.front().is_some_and(|&f| f + k < i) {
            dq.pop_front();
        }
        *slot = dq.front().map_or(f64::INFINITY, |&f| v[f]);
    }
    out
}

impl VelocityHeightDetector {
    /// Per frame, per foot: (strict condition, loose condition, height of
    /// the lowest sole point below the ankle above the local ground; the
    /// ankle's less `ankle_extra_height` when the foot has no other).
    fn conditions(&self, soles: &SoleTracks) -> [(Vec<bool>, Vec<bool>, Vec<f64>); 2] {
        let s = &self.settings;
        let n = soles.frames;
        let dt = soles.frame_time;
        let kv = frames_for(s.velocity_half_window_s, dt).max(1);
        let kg = frames_for(s.ground_window_s, dt);
        let ko = frames_for(s.own_min_window_s, dt).max(1);
        // Local ground: lowest sole point of either foot, running min.
        let lowest: Vec<f64> = (0..n)
            .map(|f| {
                soles
                    .left
                    .points
                    .iter()
                    .chain(&soles.right.points)
                    .map(|(_, p)| p[f].y)
                    .fold(f64::INFINITY, f64::min)
            })
            .collect();
        let ground = running_min(&lowest, kg);
        [Side::Left, Side::Right].map(|side| {
            let mut strict = vec![false; n];
            let mut loose = vec![false; n];
            let mut low = vec![f64::INFINITY; n];
            let mut ankle_low = vec![f64::INFINITY; n];
            for (kind, p) in &soles.foot(side).points {
                let heights: Vec<f64> = p.iter().map(|v| v.y).collect();
                let own_min = running_min(&heights, ko);
                let extra = if *kind == SolePoint::Ankle {
                    s.ankle_extra_height
                } else {
                    0.0
                };
                for f in 0..n {
                    let a = f.saturating_sub(kv);
                    let b = (f + kv).min(n - 1);
                    let (vh, vv) = if b > a {
                        let d = (p[b] - p[a]) / ((b - a) as f64 * dt);
                        (d.x.hypot(d.z), d.y.abs())
                    } else {
                        (0.0, 0.0)
                    };
                    let h = heights[f] - ground[f];
                    if *kind == SolePoint::Ankle {
                        ankle_low[f] = h - extra;
                    } else {
                        low[f] = low[f].min(h);
                    }
                    let own = heights[f] - own_min[f];
                    let test =
                        |speed: f64, vspeed: f64, height: f64, own_margin: f64, slide: f64| {
                            let planted =
                                vh < speed && vv < vspeed && h < height + extra && own < own_margin;
                            let sliding =
                                h < slide && vh < s.max_slide_speed * (speed / s.max_speed);
                            planted || sliding
                        };
                    if test(
                        s.max_speed,
                        s.max_vertical_speed,
                        s.max_height,
                        s.own_min_margin,
                        s.slide_height,
                    ) {
                        strict[f] = true;
                    }
                    let r = s.release_factor;
                    if test(
                        s.max_speed * r,
                        s.max_vertical_speed * r,
                        s.max_height + s.release_height,
                        s.own_min_margin + s.release_height,
                        s.slide_height + s.release_height,
                    ) {
                        loose[f] = true;
                    }
                }
            }
            if low.iter().all(|h| h.is_infinite()) {
                low = ankle_low;
            }
            (strict, loose, low)
        })
    }
}

impl ContactDetector for VelocityHeightDetector {
    fn detect(&self, soles: &SoleTracks) -> FootContacts {
        let s = &self.settings;
        let dt = soles.frame_time;
        let max_gap = frames_for(s.max_gap_s, dt);
        let enter = frames_for(s.velocity_half_window_s, dt).max(1);
        let min_len = frames_for(s.min_contact_s, dt).max(1);
        let [left, right] = self.conditions(soles).map(|(strict, loose, low)| {
            // Hysteresis. A contact starts where the strict test holds for
            // `enter` frames in a row (one frame at 30 fps: a single
            // borderline sample at a high rate must not decide), and lasts
            // while the loose test holds.
            let n = soles.frames;
            let mut run = vec![0usize; n + 1];
            for f in (0..n).rev() {
                run[f] = if strict[f] { run[f + 1] + 1 } else { 0 };
            }
            let mut on = vec![false; n];
            let mut state = false;
            for f in 0..n {
                state = if state {
                    loose[f]
                } else {
                    // Runs cut by the clip's ends count whatever their length.
                    run[f] >= enter || (run[f] > 0 && (f == 0 || f + run[f] == n))
                };
                on[f] = state;
            }
            let mut intervals = Interval::runs(&on);
            // Fill short gaps.
            let mut merged: Vec<Interval> = Vec::new();
            for i in intervals.drain(..) {
                match merged.last_mut() {
                    Some(last) if i.start - last.end - 1 <= max_gap => last.end = i.end,
                    _ => merged.push(i),
                }
            }
            // A contact cut by the clip's first or last frame may be longer
            // than it looks: the minimum duration applies to whole contacts.
            // One cut by the last frame and shorter than twice that must
            // also come down to within half `max_height` of the foot's other
            // contacts (the median of their lowest heights): a clip may end
            // on a foot still coming down, slowing 10 cm up
            // (sie_run_forward08).
            let last = soles.frames.saturating_sub(1);
            let lowest = |i: &Interval| {
                (i.start..=i.end)
                    .map(|f| low[f])
                    .fold(f64::INFINITY, f64::min)
            };
            let mut others: Vec<f64> = merged
                .iter()
                .filter(|i| i.end != last)
                .map(lowest)
                .filter(|h| h.is_finite())
                .collect();
            others.sort_by(f64::total_cmp);
            let typical = others.get(others.len() / 2).copied();
            merged.retain(|i| {
                let cut_end = i.end == last && i.start != 0 && i.len() < 2 * min_len;
                (i.len() >= min_len || i.start == 0 || i.end == last)
                    && !(cut_end && typical.is_some_and(|t| lowest(i) > t + 0.5 * s.max_height))
            });
            merged
        });
        FootContacts {
            frames: soles.frames,
            left,
            right,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn running_min_is_a_centred_window() {
        let v = [5.0, 3.0, 4.0, 1.0, 6.0, 7.0, 2.0];
        assert_eq!(running_min(&v, 1), vec![3.0, 3.0, 1.0, 1.0, 1.0, 2.0, 2.0]);
        assert_eq!(running_min(&v, 0), v.to_vec());
        assert_eq!(running_min(&v, 10), vec![1.0; 7]);
    }

    fn track(heights: impl Fn(f64) -> (f64, f64), frames: usize, dt: f64) -> FootTrack {
        // (height, forward position) over time for a single toe point.
        let pts = (0..frames)
            .map(|f| {
                let (h, x) = heights(f as f64 * dt);
                DVec3::new(x, h, 0.0)
            })
            .collect();
        FootTrack {
            points: vec![(SolePoint::Toe, pts)],
        }
    }

    #[test]
    fn a_foot_resting_high_above_the_floor_is_in_contact() {
        // Both feet stand still on a platform 0.5 m up: height alone must not
        // decide.
        let dt = 1.0 / 30.0;
        let soles = SoleTracks {
            frame_time: dt,
            frames: 60,
            left: track(|_| (0.5, 0.0), 60, dt),
            right: track(|_| (0.5, 0.3), 60, dt),
        };
        let c = VelocityHeightDetector::default().detect(&soles);
        assert_eq!(c.left, vec![Interval { start: 0, end: 59 }]);
        assert_eq!(c.right, vec![Interval { start: 0, end: 59 }]);
    }

    #[test]
    fn a_low_but_moving_foot_is_not_in_contact() {
        let dt = 1.0 / 30.0;
        let soles = SoleTracks {
            frame_time: dt,
            frames: 60,
            left: track(|_| (0.0, 0.0), 60, dt),
            // Skims the ground at 2 m/s.
            right: track(|t| (0.0, 2.0 * t), 60, dt),
        };
        let c = VelocityHeightDetector::default().detect(&soles);
        assert_eq!(c.left.len(), 1);
        assert!(c.right.is_empty(), "{:?}", c.right);
    }

    #[test]
    fn a_foot_held_still_in_the_air_is_not_in_contact() {
        let dt = 1.0 / 30.0;
        let soles = SoleTracks {
            frame_time: dt,
            frames: 60,
            left: track(|_| (0.0, 0.0), 60, dt),
            right: track(|_| (0.3, 0.2), 60, dt),
        };
        let c = VelocityHeightDetector::default().detect(&soles);
        assert!(c.right.is_empty());
    }

    #[test]
    fn flights_and_onsets() {
        let c = FootContacts {
            frames: 20,
            left: vec![
                Interval { start: 0, end: 4 },
                Interval { start: 12, end: 19 },
            ],
            right: vec![Interval { start: 7, end: 9 }],
        };
        assert_eq!(
            c.flights(),
            vec![
                Interval { start: 5, end: 6 },
                Interval { start: 10, end: 11 }
            ]
        );
        assert_eq!(c.onsets(), vec![(7, Side::Right), (12, Side::Left)]);
    }
}
