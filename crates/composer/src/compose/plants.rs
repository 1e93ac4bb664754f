//! Plant constraints (Kovar et al. 2002) for the footskate stage: every
//! run of output frames in which a foot stands on one footprint is a plant
//! at that footprint; with `hold_free_contacts`, every run of two frames or
//! more in which a step puts a foot down where no footprint asks it to
//! stand, and the stitched foot is on the ground, is a plant where it lands
//! ([`free_plants`]). Each plant is then
//! trimmed to the frames in which the stitched ankle is slow
//! ([`trim`]).

use super::error::ComposeError;
use super::options::PlantOptions;
use super::rules::horizontal;
use super::segments::StitchedPath;
use super::stitch::{self, Segment, Timed, side_index};
use footskate_ik::PlantConstraint;
use footskate_ik::metrics::{FootTrack, FootTracks, nearest_plant};
use glam::DVec3;
use mocap_io::fk::ClipPositions;
use mocap_io::geometry::horizontal_yaw_deg;
use mocap_io::{FootJoints, Side};
use step_db::footprint::Footprint;

/// The plant constraints of a stitched path.
pub(crate) struct Plants {
    /// Plants on footprints, with the footprint's index: per foot (left,
    /// then right), in frame order.
    pub on_footprints: Vec<(usize, PlantConstraint)>,
    /// Plants where a foot is down on no footprint (empty without
    /// `hold_free_contacts`).
    pub free: Vec<PlantConstraint>,
}

impl Plants {
    /// Every constraint's position times `scale` (about the origin).
    pub fn scale(&mut self, scale: f64) {
        for c in (self.on_footprints.iter_mut().map(|(_, c)| c)).chain(&mut self.free) {
            c.position *= scale;
        }
    }

    /// The constraints of `path` (stitched from `timed`, the steps, on the
    /// corrected footprints `f`), trimmed.
    pub fn new(
        path: &StitchedPath,
        timed: &[Timed],
        f: &[Footprint],
        feet: &FootJoints,
        options: &PlantOptions,
    ) -> Result<Plants, ComposeError> {
        let stitched = &path.stitched;
        // Plant constraints: runs of frames with a foot on one footprint.
        let mut constraints = on_footprints(&stitched.planted, f);
        // Frames in which a step's foot is on the ground where no footprint
        // asks it to stand (see `free_plants`).
        let contacts: Vec<&[[bool; 2]]> = timed.iter().map(|t| t.contact.as_slice()).collect();
        let free = free_contacts(
            stitched,
            &path.segments,
            usize::from(path.stands_start),
            &contacts,
        );
        let raw_positions = ClipPositions::compute(&stitched.clip);
        let tracks = FootTracks::from_positions(&raw_positions, feet, stitched.clip.frame_time())
            .map_err(|e| ComposeError::Stage {
            stage: "footskate cleanup",
            message: e.to_string(),
        })?;
        let mut free_constraints =
            if options.hold_free_contacts && free.iter().any(|r| r[0] || r[1]) {
                free_plants(
                    &free,
                    &stitched.planted,
                    &tracks,
                    f,
                    options.free_contact_height_m,
                )
            } else {
                Vec::new()
            };
        trim(
            constraints
                .iter_mut()
                .map(|(_, c)| c)
                .chain(free_constraints.iter_mut()),
            &tracks,
            options,
        );
        if let Some(loss) = options.toe_pivot_m {
            for c in constraints
                .iter_mut()
                .map(|(_, c)| c)
                .chain(free_constraints.iter_mut())
            {
                c.toe_from = toe_off(c, &tracks, loss);
            }
        }
        Ok(Plants {
            on_footprints: constraints,
            free: free_constraints,
        })
    }

    /// Every constraint, those on footprints first.
    pub fn all(&self) -> Vec<PlantConstraint> {
        self.on_footprints
            .iter()
            .map(|(_, c)| *c)
            .chain(self.free.iter().copied())
            .collect()
    }
}

/// Per foot (left, then right), the runs of frames of `planted` in which
/// the foot stands on one footprint, with that footprint's index.
fn on_footprints(planted: &[[Option<usize>; 2]], f: &[Footprint]) -> Vec<(usize, PlantConstraint)> {
    let mut constraints: Vec<(usize, PlantConstraint)> = Vec::new();
    for side in [Side::Left, Side::Right] {
        let si = side_index(side);
        let mut run: Option<(usize, usize, usize)> = None;
        let flush = |run: Option<(usize, usize, usize)>,
                     out: &mut Vec<(usize, PlantConstraint)>| {
            if let Some((idx, a, b)) = run {
                out.push((
                    idx,
                    PlantConstraint {
                        foot: side,
                        first_frame: a,
                        last_frame: b,
                        position: f[idx].position(),
                        heading_deg: f[idx].heading_deg,
                        toe_from: None,
                    },
                ));
            }
        };
        for (fr, row) in planted.iter().enumerate() {
            match (row[si], run) {
                (Some(idx), Some((ri, a, _))) if ri == idx => run = Some((ri, a, fr)),
                (Some(idx), _) => {
                    flush(run.take(), &mut constraints);
                    run = Some((idx, fr, fr));
                }
                (None, _) => flush(run.take(), &mut constraints),
            }
        }
        flush(run, &mut constraints);
    }
    constraints
}

/// The largest share of a plant's frames (as the speed trim leaves them)
/// that `PlantOptions::plant_lift_m` releases.
const LIFT_TRIM_MAX_SHARE: f64 = 0.5;

/// Trims each plant of `constraints` to where the stitched ankle is slow
/// and low.
///
/// A plant holds the ankle; while the foot rolls onto its toe (the contact
/// goes on, the ankle already travels) pinning the ankle would hold it back
/// and release it with a jerk. So each plant ends at the last frame in
/// which the stitched motion's ankle moves horizontally slower than
/// `plant_speed_m_s`, releasing at most `plant_trim_max_share` of it; and
/// then at the last frame in which the foot's lowest point is at most
/// `plant_lift_m` above its lowest in the plant (a blend that lifts the foot
/// early, still slowly), releasing at most half of what is left.
/// Likewise a plant starts once the ankle has slowed below that speed, at
/// most `plant_start_trim_s` late: a join at a touch-down carries the
/// landing foot's speed on for about the join's half-life, and pinning it
/// at once stops it in one frame.
fn trim<'c>(
    constraints: impl Iterator<Item = &'c mut PlantConstraint>,
    tracks: &FootTracks,
    options: &PlantOptions,
) {
    let dt = tracks.frame_time;
    let vmax = options.plant_speed_m_s;
    let start_trim = (options.plant_start_trim_s / dt).round() as usize;
    for c in constraints {
        let track = tracks.foot(c.foot);
        let speed = |f: usize| horizontal(track.ankle[f + 1] - track.ankle[f]) / dt;
        let len = c.last_frame - c.first_frame + 1;
        let trim = (len as f64 * options.plant_trim_max_share).floor() as usize;
        let floor = c.last_frame - trim.min(len - 1);
        while c.last_frame > floor && speed(c.last_frame - 1) > vmax {
            c.last_frame -= 1;
        }
        // A foot its blend lifts before the plant is over (lowest point
        // risen `plant_lift_m` above the plant's lowest).
        if let Some(h) = options.plant_lift_m {
            let sole = |f: usize| lowest_y(track, f);
            let low = (c.first_frame..=c.last_frame)
                .map(sole)
                .fold(f64::INFINITY, f64::min);
            let len = c.last_frame - c.first_frame + 1;
            let floor = c.last_frame - ((len as f64 * LIFT_TRIM_MAX_SHARE) as usize).min(len - 1);
            while c.last_frame > floor && sole(c.last_frame) - low > h {
                c.last_frame -= 1;
            }
        }
        // The landing foot carried on by the join's inertialization.
        let mut late = 0;
        while late < start_trim && c.first_frame < c.last_frame && speed(c.first_frame) > vmax {
            c.first_frame += 1;
            late += 1;
        }
    }
}

/// The height of the foot's lowest point (ankle or toe) at frame `f`.
fn lowest_y(track: &FootTrack, f: usize) -> f64 {
    track.toe[f].y.min(track.ankle[f].y)
}

/// The frame from which `c`'s toe-off pivots about the toe: the first after
/// the plant's flattest frame (the stitched foot's longest horizontal ankle →
/// toe reach) in which that reach is more than `loss` (m) shorter, the heel
/// rising; `None` when it never is.
fn toe_off(c: &PlantConstraint, tracks: &FootTracks, loss: f64) -> Option<usize> {
    let track = tracks.foot(c.foot);
    let reach = |f: usize| horizontal(track.toe[f] - track.ankle[f]);
    let (flattest, longest) = (c.first_frame..=c.last_frame).map(|f| (f, reach(f))).fold(
        (c.first_frame, f64::NEG_INFINITY),
        |m, x| {
            if x.1 > m.1 { x } else { m }
        },
    );
    (flattest + 1..=c.last_frame).find(|&f| reach(f) < longest - loss)
}

/// Per output frame and foot (left, right): the foot is on the ground in
/// its step's blend but stands on no footprint there (a hop's free foot put
/// down by a substitute's examples, a foot that lands beyond reach of its
/// footprint). `step_offset` is the number of segments before the first
/// step (the standing start); `contacts` are the steps' contacts.
fn free_contacts(
    stitched: &stitch::Stitched,
    segments: &[Segment],
    step_offset: usize,
    contacts: &[&[[bool; 2]]],
) -> Vec<[bool; 2]> {
    let n = stitched.planted.len();
    let mut free = vec![[false; 2]; n];
    for (i, contact) in contacts.iter().enumerate() {
        let si = i + step_offset;
        let Some(seg) = segments.get(si) else {
            continue;
        };
        for (out, fr) in stitched.frames_of(si).zip(seg.first..) {
            let (Some(c), Some(p)) = (contact.get(fr), seg.planted.get(fr)) else {
                break;
            };
            for k in 0..2 {
                free[out][k] = c[k] && p[k].is_none();
            }
        }
    }
    free
}

/// Plant constraints for the runs of free contacts ([`free_contacts`]) of
/// at least two frames in which the stitched foot's lowest point is at most
/// `max_height_m` above the ground of its nearest plant — Kovar et al.'s
/// plants, for contacts no footprint covers. A run right after (or before)
/// a plant of that foot on a footprint stays on (is already on) that
/// footprint; any other is held
/// where the stitched motion puts it (the mean ankle position and heading
/// over the run), at the height of the foot's nearest plant in time (the
/// highest such over the run; the other foot's when it has none).
fn free_plants(
    free: &[[bool; 2]],
    planted: &[[Option<usize>; 2]],
    tracks: &FootTracks,
    f: &[Footprint],
    max_height_m: f64,
) -> Vec<PlantConstraint> {
    let n = free.len();
    // Per foot and frame, the ground of that foot's plant nearest in time
    // (the cleanup's rule for a swinging foot's ground).
    let nearest = [0, 1].map(|k| {
        let grounds: Vec<Option<f64>> = planted
            .iter()
            .map(|r| r[k].map(|idx| f[idx].position[1]))
            .collect();
        nearest_plant(&grounds)
    });
    // ... else of the other foot's.
    let ground_at = |fr: usize, k: usize| {
        nearest[k][fr]
            .or(nearest[1 - k][fr])
            .map_or(0.0, |(_, y)| y)
    };
    let mut out = Vec::new();
    for side in [Side::Left, Side::Right] {
        let k = side_index(side);
        let track = tracks.foot(side);
        // (A contact the blend's vote keeps while the stitched foot is up
        // in the air is no contact: held, it would pull the foot down.)
        let down =
            |fr: usize| free[fr][k] && lowest_y(track, fr) - ground_at(fr, k) <= max_height_m;
        let mut fr = 0;
        while fr < n {
            if !down(fr) {
                fr += 1;
                continue;
            }
            let a = fr;
            while fr < n && down(fr) {
                fr += 1;
            }
            let b = fr - 1;
            if b == a {
                continue;
            }
            let len = (b - a + 1) as f64;
            let (mut ankle, mut dir) = (DVec3::ZERO, DVec3::ZERO);
            for x in a..=b {
                ankle += track.ankle[x] / len;
                dir += (track.toe[x] - track.ankle[x])
                    .with_y(0.0)
                    .normalize_or_zero();
            }
            // Right after (or before) a plant on a footprint, the foot is
            // still (already) on that footprint.
            let next_to = a
                .checked_sub(1)
                .and_then(|x| planted[x][k])
                .or_else(|| planted.get(b + 1).and_then(|r| r[k]));
            let (position, heading_deg) = match next_to {
                Some(idx) => (f[idx].position(), f[idx].heading_deg),
                None => (
                    // (The highest over the run, so that no frame of it is
                    // below the ground its swing is measured against.)
                    DVec3::new(
                        ankle.x,
                        (a..=b)
                            .map(|x| ground_at(x, k))
                            .fold(f64::NEG_INFINITY, f64::max),
                        ankle.z,
                    ),
                    horizontal_yaw_deg(dir).unwrap_or(0.0),
                ),
            };
            out.push(PlantConstraint {
                foot: side,
                first_frame: a,
                last_frame: b,
                position,
                heading_deg,
                toe_from: None,
            });
        }
    }
    out
}
