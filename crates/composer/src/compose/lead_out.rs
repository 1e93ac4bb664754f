//! The lead-out of a path that ends in motion: so that the last footprint
//! is stood on for as long as a real stride would stand on it.
//!
//! A step's clip ends at its touch-down, so a path that ends mid-stride
//! would end on the last footprint's first planted frame. The composer
//! therefore composes one step more past the end: to an inserted footprint
//! a stride past the second-to-last one, in which the other foot swings
//! there while the last footprint's foot stands; the output then ends
//! halfway through the last footprint's plant, as the lead-in
//! ([`super::lead_in`]) begins halfway through the first's. The inserted
//! footprint stays in the report (no `original_index`, never stood on).
//! Why: docs/decisions/compose-lead-out.md.

use super::plants::Plants;
use super::report::StepReport;
use super::rules::ends_standing;
use mocap_io::Clip;
use patterns::Classification;
use step_db::footprint::Footprint;

/// The footprint to append to `f` (corrected, in walking order) when the
/// path ends in motion: the second-to-last footprint's foot, a stride past
/// it (that foot's previous stride, else the last foot's), with its
/// heading, height and, when both are timed, a time one stride later.
/// `None` for a path that ends standing, has fewer than three footprints
/// or ends on a hop (its last two footprints of one foot: not a stride).
pub(crate) fn footprint(f: &[Footprint]) -> Option<Footprint> {
    let n = f.len();
    if n < 3 || ends_standing(f, true) || f[n - 2].foot == f[n - 1].foot {
        return None;
    }
    let (a, b) = (&f[n - 2], &f[n - 1]);
    let before = f[..n - 2].iter().rev().find(|x| x.foot == a.foot);
    let (from, to) = before.map_or((&f[n - 3], b), |p| (p, a));
    let stride = to.position() - from.position();
    let position = a.position() + glam::DVec3::new(stride.x, 0.0, stride.z);
    let time = match (a.time, before.and_then(|p| p.time)) {
        (Some(t), Some(t0)) => Some(t + (t - t0)),
        _ => None,
    };
    Some(Footprint {
        foot: a.foot,
        position: position.to_array(),
        heading_deg: a.heading_deg,
        behaviour: None,
        time,
    })
}

/// The behaviours of the path with the lead-out (`labels` are the path's
/// without it): the lead-out step is what the last step is, so the
/// lead-out changes no step's behaviour.
pub(crate) fn labels(labels: &[Classification]) -> Vec<Classification> {
    labels
        .iter()
        .cloned()
        .chain(labels.last().cloned())
        .collect()
}

/// The last frame of the output: halfway through the plant on footprint
/// `last` (the input's last), or `None` when it has none.
pub(crate) fn end_frame(plants: &Plants, last: usize) -> Option<usize> {
    plants
        .on_footprints
        .iter()
        .find(|(i, _)| *i == last)
        .map(|(_, c)| (c.first_frame + c.last_frame) / 2)
}

/// `clip` up to frame `t1` (included), with `plants` and the step reports'
/// frames cut to match: plants that begin after it are dropped, one that
/// spans it ends there.
pub(crate) fn trim(
    clip: &Clip,
    t1: usize,
    plants: &mut Plants,
    steps: &mut [StepReport],
) -> Result<Clip, String> {
    let n = clip.frame_count();
    if t1 + 1 >= n {
        return Ok(clip.clone());
    }
    let out = clip.frames_in(0..t1 + 1).map_err(|e| e.to_string())?;
    let cut = |c: &mut footskate_ik::PlantConstraint| -> bool {
        if c.first_frame > t1 {
            return false;
        }
        c.last_frame = c.last_frame.min(t1);
        c.toe_from = c.toe_from.filter(|&t| t <= c.last_frame);
        true
    };
    plants.on_footprints.retain_mut(|(_, c)| cut(c));
    plants.free.retain_mut(cut);
    for s in steps {
        let end = (s.first_frame + s.frames).min(t1 + 1);
        s.first_frame = s.first_frame.min(t1 + 1);
        s.frames = end - s.first_frame;
    }
    Ok(out)
}
