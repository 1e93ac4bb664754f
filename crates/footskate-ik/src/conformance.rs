//! The properties every [`FootskateCleaner`] must have, as plain functions
//! that return `Err(message)` on a violation (the shape of
//! `blend::conformance`). `tests/cleaner_properties.rs` runs them through
//! one macro against every cleaner configuration of this crate on random
//! synthetic clips; a new cleaner gets the same checks by adding one line
//! there, or by calling these from its own tests.
//!
//! - [`holds_plants`]: the cleaned clip has the input's skeleton, frames and
//!   frame time, only finite values and one residual per constraint, and
//!   at every planted frame the ankle is on its target horizontally, the
//!   foot on its heading, and the ankle does not drift (within a
//!   [`Tolerance`]); each residual's horizontal error is what the result
//!   has (1 µm).
//! - [`keeps_bone_lengths`]: no bone changes length (for cleaners that do
//!   not stretch legs).
//! - [`keeps_a_clip_whose_constraints_hold`]: constraints that already hold
//!   (each foot where the clip has it) change nothing. Optional: a cleaner
//!   that also keeps a swinging foot above the ground of the plants around
//!   it ([`crate::PlantHeight::OnGround`]) lifts a swing that one-frame
//!   plants in mid-swing put "below the ground".
//! - [`is_idempotent`]: cleaning the cleaned clip again with the same
//!   constraints changes nothing (within a bound the caller gives). A
//!   cleaner that settles onto the ground ([`crate::PlantHeight::OnGround`]:
//!   landings from the source's own height, heels estimated from the
//!   source's stance) corrects its own output again, so its tests hold it
//!   to 10 cm (no blow-up) instead of 1 µm. Why: `docs/decisions/footskate-ik-idempotence-bound.md`.
//! - [`adds_no_acceleration`]: the cleaned clip's largest per-frame joint
//!   acceleration ([`largest_acceleration`]) is at most the input's own
//!   largest plus a tolerance the caller gives: a correction that lets go
//!   of a plant all at once (a pop at lift-off) fails it. Meaningful on
//!   plants where the input's feet are grounded and nearly still.
//! - [`rejects_invalid_constraints`]: a constraint beyond the clip's
//!   frames, with its frames reversed, or with a non-finite position or
//!   heading is an error, not a panic and not a clip.

use crate::cleanup::{Cleaned, FootskateCleaner};
use crate::constraint::PlantConstraint;
use crate::leg::{Legs, WorldPoses};
use crate::metrics::{FootTracks, plant_metrics};
use glam::DVec3;
use mocap_io::fk::ClipPositions;
use mocap_io::{Clip, FootJoints, Side};

/// How closely a cleaner must hold its plants.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerance {
    /// Horizontal distance of the planted ankle from its target (m).
    pub position_m: f64,
    /// |heading − yaw(ankle → toe)| at a planted frame (degrees).
    pub heading_deg: f64,
    /// Horizontal ankle motion between planted frames (mm per frame).
    pub drift_mm_per_frame: f64,
}

impl Default for Tolerance {
    /// 0.1 mm, 0.001°, 1 µm per frame: what an exact cleaner (IK solved in
    /// closed form, as `KovarCleaner`'s) meets on reachable plants; an
    /// iterative one may need a looser tolerance.
    fn default() -> Self {
        Tolerance {
            position_m: 1e-4,
            heading_deg: 1e-3,
            drift_mm_per_frame: 1e-3,
        }
    }
}

fn clean(
    cleaner: &dyn FootskateCleaner,
    clip: &Clip,
    feet: &FootJoints,
    constraints: &[PlantConstraint],
) -> Result<Cleaned, String> {
    cleaner
        .clean(clip, feet, constraints)
        .map_err(|e| e.to_string())
}

/// The cleaned clip's shape: `clip`'s skeleton, frame count and frame
/// time, finite values, one residual per constraint.
pub fn keeps_the_clip_shape(
    cleaned: &Cleaned,
    clip: &Clip,
    constraints: &[PlantConstraint],
) -> Result<(), String> {
    let out = &cleaned.clip;
    if out.skeleton() != clip.skeleton() {
        return Err("the cleaned clip has another skeleton".into());
    }
    if out.frame_count() != clip.frame_count() || out.frame_time() != clip.frame_time() {
        return Err(format!(
            "{} frames of {} s for {} of {} s",
            out.frame_count(),
            out.frame_time(),
            clip.frame_count(),
            clip.frame_time()
        ));
    }
    if let Some(f) = (0..out.frame_count()).find(|&f| {
        !(out.frame_translations(f).iter().all(|t| t.is_finite())
            && out.frame_rotations(f).iter().all(|q| q.is_finite()))
    }) {
        return Err(format!("a non-finite value at frame {f}"));
    }
    if cleaned.residuals.len() != constraints.len() {
        return Err(format!(
            "{} residuals for {} constraints",
            cleaned.residuals.len(),
            constraints.len()
        ));
    }
    Ok(())
}

/// Cleans `clip` and checks [`keeps_the_clip_shape`] and that every
/// constraint holds within `tol` (forward kinematics of the result:
/// horizontal ankle distance, foot heading, drift while the ankle is held;
/// the toe's drift in a toe-off pivot). The constraints must be
/// reachable. Returns the cleaned clip for further checks.
pub fn holds_plants(
    cleaner: &dyn FootskateCleaner,
    clip: &Clip,
    feet: &FootJoints,
    constraints: &[PlantConstraint],
    tol: Tolerance,
) -> Result<Cleaned, String> {
    let cleaned = clean(cleaner, clip, feet, constraints)?;
    keeps_the_clip_shape(&cleaned, clip, constraints)?;
    let tracks = FootTracks::from_clip(&cleaned.clip, feet).map_err(|e| e.to_string())?;
    for (i, c) in constraints.iter().enumerate() {
        let m = plant_metrics(&tracks, c).map_err(|e| e.to_string())?;
        let (distance, heading, drift) = (
            m.target_distance_mm.max / 1000.0,
            m.heading_error_deg.max,
            m.drift_mm_per_frame.max.max(m.toe_drift_mm_per_frame.max),
        );
        if distance > tol.position_m || heading > tol.heading_deg || drift > tol.drift_mm_per_frame
        {
            return Err(format!(
                "constraint {i} ({:?} foot, frames {}..={}): ankle {distance} m off, heading {heading}° off, drift (ankle or pivoting toe) {drift} mm/frame",
                c.foot, c.first_frame, c.last_frame
            ));
        }
        // The residual tells the truth about the result.
        let said = cleaned.residuals[i].max_horizontal_error_m;
        if (said - distance).abs() > 1e-6 || !said.is_finite() {
            return Err(format!(
                "constraint {i}: its residual says the ankle is {said} m off, the result has it {distance} m off"
            ));
        }
    }
    Ok(cleaned)
}

/// Distances between every joint and its parent at every frame.
fn bone_lengths(clip: &Clip) -> Vec<f64> {
    let p = ClipPositions::compute(clip);
    let joints = clip.skeleton().joints();
    let mut out = Vec::with_capacity(clip.frame_count() * joints.len());
    for f in 0..clip.frame_count() {
        for (j, joint) in joints.iter().enumerate() {
            if let Some(parent) = joint.parent {
                out.push((p.joint(f, j) - p.joint(f, parent)).length());
            }
        }
    }
    out
}

/// Largest distance any joint or end site moves from `a` to `b` (m).
pub fn max_position_difference(a: &Clip, b: &Clip) -> f64 {
    let (pa, pb) = (ClipPositions::compute(a), ClipPositions::compute(b));
    pa.positions
        .iter()
        .zip(&pb.positions)
        .chain(pa.end_sites.iter().zip(&pb.end_sites))
        .map(|(x, y)| (*x - *y).length())
        .fold(0.0, f64::max)
}

/// No bone of `cleaned` differs in length from `clip`'s by more than
/// `tol_m` at any frame.
pub fn keeps_bone_lengths(clip: &Clip, cleaned: &Clip, tol_m: f64) -> Result<(), String> {
    let worst = bone_lengths(clip)
        .iter()
        .zip(&bone_lengths(cleaned))
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    if worst > tol_m {
        return Err(format!("a bone changed length by {worst} m"));
    }
    Ok(())
}

/// Both feet held where `clip` has them, every `every` frames (one-frame
/// plants): no joint moves by more than `tol_m`.
pub fn keeps_a_clip_whose_constraints_hold(
    cleaner: &dyn FootskateCleaner,
    clip: &Clip,
    feet: &FootJoints,
    every: usize,
    tol_m: f64,
) -> Result<(), String> {
    let poses = WorldPoses::compute(clip);
    let legs = Legs::with_poses(clip.skeleton(), feet, &poses).map_err(|e| e.to_string())?;
    let mut constraints = Vec::new();
    for f in (0..clip.frame_count()).step_by(every.max(1)) {
        for side in [Side::Left, Side::Right] {
            constraints.push(
                PlantConstraint::holding(&poses, &legs, side, f, f).map_err(|e| e.to_string())?,
            );
        }
    }
    let cleaned = clean(cleaner, clip, feet, &constraints)?;
    keeps_the_clip_shape(&cleaned, clip, &constraints)?;
    let moved = max_position_difference(clip, &cleaned.clip);
    if moved > tol_m {
        return Err(format!(
            "constraints that already hold moved a joint by {moved} m"
        ));
    }
    Ok(())
}

/// Cleaning `cleaned` (the result for `constraints`) again moves no joint
/// by more than `tol_m`.
pub fn is_idempotent(
    cleaner: &dyn FootskateCleaner,
    cleaned: &Clip,
    feet: &FootJoints,
    constraints: &[PlantConstraint],
    tol_m: f64,
) -> Result<(), String> {
    let again = clean(cleaner, cleaned, feet, constraints)?;
    let moved = max_position_difference(cleaned, &again.clip);
    if moved > tol_m {
        return Err(format!("cleaning twice moved a joint by {moved} m"));
    }
    Ok(())
}

/// The largest joint acceleration `|p(f+1) − 2p(f) + p(f−1)|` of `clip`
/// over every frame with both neighbours and every joint (m/s²), with its
/// frame and joint.
pub fn largest_acceleration(clip: &Clip) -> (f64, usize, usize) {
    let p = ClipPositions::compute(clip);
    let per_s2 = 1.0 / (clip.frame_time() * clip.frame_time());
    (1..clip.frame_count().saturating_sub(1))
        .filter_map(|f| p.peak_acceleration(f).map(|(a, j)| (a * per_s2, f, j)))
        .fold((0.0, 0, 0), |best, x| if x.0 > best.0 { x } else { best })
}

/// The cleaned clip's largest per-frame joint acceleration
/// ([`largest_acceleration`]) is at most `clip`'s own largest plus
/// `tol_m_s2`: the cleanup's corrections come in and go out no more
/// abruptly than the motion itself moves.
pub fn adds_no_acceleration(clip: &Clip, cleaned: &Clip, tol_m_s2: f64) -> Result<(), String> {
    let (before, _, _) = largest_acceleration(clip);
    let (after, frame, joint) = largest_acceleration(cleaned);
    if after > before + tol_m_s2 {
        return Err(format!(
            "cleaning raised the largest joint acceleration from {before:.1} to {after:.1} m/s² (joint {} at frame {frame}; allowed {tol_m_s2} more)",
            clip.skeleton().joints()[joint].name
        ));
    }
    Ok(())
}

/// `valid` (constraints `cleaner` accepts together on `clip`), with its
/// first constraint broken five ways — beyond the last frame, frames
/// reversed, a non-finite position, a non-finite heading, a toe-off pivot
/// at its first frame — is refused each time, as is that broken constraint
/// alone.
pub fn rejects_invalid_constraints(
    cleaner: &dyn FootskateCleaner,
    clip: &Clip,
    feet: &FootJoints,
    valid: &[PlantConstraint],
) -> Result<(), String> {
    let Some(&first) = valid.first() else {
        return Err("no valid constraint to break".into());
    };
    clean(cleaner, clip, feet, valid).map_err(|e| format!("the valid constraints: {e}"))?;
    let n = clip.frame_count();
    let broken = [
        (
            "beyond the last frame",
            PlantConstraint {
                last_frame: n,
                ..first
            },
        ),
        (
            "with its frames reversed",
            PlantConstraint {
                first_frame: first.last_frame + 1,
                last_frame: first.last_frame,
                ..first
            },
        ),
        (
            "with a NaN position",
            PlantConstraint {
                position: DVec3::new(first.position.x, f64::NAN, first.position.z),
                ..first
            },
        ),
        (
            "with an infinite heading",
            PlantConstraint {
                heading_deg: f64::INFINITY,
                ..first
            },
        ),
        (
            "with its toe-off pivot at its first frame",
            PlantConstraint {
                toe_from: Some(first.first_frame),
                ..first
            },
        ),
    ];
    for (what, bad) in broken {
        let mut list = valid.to_vec();
        list[0] = bad;
        for list in [vec![bad], list] {
            if cleaner.clean(clip, feet, &list).is_ok() {
                return Err(format!(
                    "a constraint {what} (the first of {}) was accepted",
                    list.len()
                ));
            }
        }
    }
    Ok(())
}
