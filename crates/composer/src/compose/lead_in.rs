//! The lead-in of a path that begins in motion with a run: so that the
//! first footprint is stood on.
//!
//! A running step starts in its flight, after its action foot has left the
//! ground, so a path that begins with one would begin with the first
//! footprint's foot already in the air above it, never standing on it. The
//! composer therefore composes one step more in front: from an inserted
//! footprint a stride behind the second footprint, in which the first
//! footprint's foot lands on it and the other foot swings to the second
//! one; the output then begins halfway through the first footprint's
//! plant, late in its stance, as a real run would be at that moment. A
//! path whose first step of another behaviour leaves the first footprint
//! never stood on is composed again with a lead-in. The
//! inserted footprint stays in the report (no `original_index`, never
//! stood on). Why: docs/decisions/compose-lead-in.md.

use super::plants::Plants;
use super::report::StepReport;
use super::rules::{begins_at_liftoff, starts_standing};
use mocap_io::Clip;
use patterns::Classification;
use step_db::footprint::Footprint;
use step_db::steps::StepLabel;

/// The footprint to insert in front of `f` (corrected, in walking order)
/// when the path begins in motion and its first step, planned as `first`,
/// begins at its lift-off, or with `force` (a first step that began with
/// its action foot already off the first footprint): the second
/// footprint's foot, a stride behind it (that foot's next stride, else the
/// first foot's), with its heading, height and, when both are timed, a
/// time one stride earlier (untimed when that is before 0). `None`
/// otherwise.
pub(crate) fn footprint(
    f: &[Footprint],
    first: Option<StepLabel>,
    force: bool,
) -> Option<Footprint> {
    let first = first?;
    if f.len() < 3 || starts_standing(f, true) || !(force || begins_at_liftoff(first)) {
        return None;
    }
    let (a, b) = (&f[0], &f[1]);
    let next = f.iter().skip(2).find(|x| x.foot == b.foot);
    let (from, to) = next.map_or((a, &f[2]), |n| (b, n));
    let stride = to.position() - from.position();
    let position = b.position() - glam::DVec3::new(stride.x, 0.0, stride.z);
    // (Footprint times are ≥ 0: one that would be earlier stays untimed.)
    let time = match (b.time, next.and_then(|n| n.time)) {
        (Some(t1), Some(t3)) => Some(t1 - (t3 - t1)).filter(|t| *t >= 0.0),
        _ => None,
    };
    Some(Footprint {
        foot: b.foot,
        position: position.to_array(),
        heading_deg: b.heading_deg,
        behaviour: None,
        time,
    })
}

/// The behaviours of the path with the lead-in (`labels` are the input
/// path's, recognised without it): the lead-in step, which lands on the
/// second footprint, is what the first step is; every other footprint
/// keeps its own, so the lead-in changes no step's behaviour.
pub(crate) fn labels(labels: &[Classification]) -> Vec<Classification> {
    let mut out = Vec::with_capacity(labels.len() + 1);
    out.extend(labels.first().cloned());
    out.extend(labels.first().cloned());
    out.extend(labels.get(2).cloned());
    out.extend(labels.iter().skip(2).cloned());
    out
}

/// The frame the output begins at: halfway through the frames of the plant
/// on footprint 1 (the first of the input) in which its ankle is held
/// (before its toe-off pivot), or 0 when it has none.
pub(crate) fn start_frame(plants: &Plants) -> usize {
    plants
        .on_footprints
        .iter()
        .find(|(i, _)| *i == 1)
        .map_or(0, |(_, c)| (c.first_frame + c.ankle_last()) / 2)
}

/// `clip` from frame `t0` on, with `plants` and the step reports' frames
/// moved to match: plants that end before it are dropped, one that spans
/// it starts at the new first frame.
pub(crate) fn trim(
    clip: &Clip,
    t0: usize,
    plants: &mut Plants,
    steps: &mut [StepReport],
) -> Result<Clip, String> {
    let n = clip.frame_count();
    if t0 == 0 || t0 >= n {
        return Ok(clip.clone());
    }
    let out = clip.frames_in(t0..n).map_err(|e| e.to_string())?;
    let shift = |c: &mut footskate_ik::PlantConstraint| -> bool {
        if c.last_frame < t0 {
            return false;
        }
        c.first_frame = c.first_frame.max(t0) - t0;
        c.last_frame -= t0;
        // (A pivot that began before the cut leaves no held ankle: such a
        // plant is measured, and reported, as holding it.)
        c.toe_from = c
            .toe_from
            .and_then(|t| t.checked_sub(t0))
            .filter(|&t| t > c.first_frame);
        true
    };
    plants.on_footprints.retain_mut(|(_, c)| shift(c));
    plants.free.retain_mut(shift);
    for s in steps {
        let end = s.first_frame + s.frames;
        s.first_frame = s.first_frame.max(t0) - t0;
        s.frames = end.saturating_sub(t0).saturating_sub(s.first_frame);
    }
    Ok(out)
}
