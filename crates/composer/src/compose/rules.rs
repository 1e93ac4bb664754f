//! Small rules about labels and footprints that several stages share.

use super::standing::mean_heading;
use glam::DVec3;
use step_db::footprint::Footprint;
use step_db::steps::{Family, StepLabel};

/// Whether a path that begins in motion with a step blended as `l` begins
/// at that step's lift-off (a run), not at its first frame (why:
/// docs/decisions/compose-start-at-liftoff.md). `eval::held_out` cuts the real clip's span the same way.
pub(crate) fn begins_at_liftoff(l: StepLabel) -> bool {
    l.family() == Family::Running
}

/// Whether a step blended as `l` has a flight of its own (a jump, a hop or
/// a leap: [`Family::Jumping`]): it is never time-scaled, nor adapted to a
/// height change.
pub(crate) fn has_flight(l: StepLabel) -> bool {
    l.is_jump()
}

/// Two footprints of different feet that a person stands on: side by
/// side (at most 0.3 m apart along their mean heading, 0.05–0.6 m across)
/// and at about one height (within 5 cm).
pub(crate) fn is_stance(a: &Footprint, b: &Footprint) -> bool {
    let h = mocap_io::geometry::heading_dir(mean_heading(a.heading_deg, b.heading_deg));
    let d = b.position() - a.position();
    let along = (d.x * h.x + d.z * h.z).abs();
    let across = (d.x * h.z - d.z * h.x).abs();
    a.foot != b.foot && along <= 0.3 && (0.05..=0.6).contains(&across) && d.y.abs() <= 0.05
}

/// Whether a path over footprints `f` begins standing: its first footprint
/// of each foot side by side ([`is_stance`]), or no step at all
/// (`has_steps` false). One that begins mid-stride, like a footprint list
/// taken from a clip of running, begins in motion.
pub(crate) fn starts_standing(f: &[Footprint], has_steps: bool) -> bool {
    let first_of = |side| f.iter().find(|x| x.foot == side);
    match (
        first_of(mocap_io::Side::Left),
        first_of(mocap_io::Side::Right),
    ) {
        (Some(l), Some(r)) => !has_steps || is_stance(l, r),
        _ => !has_steps,
    }
}

/// Whether a path over footprints `f` ends standing: its last footprint of
/// each foot side by side ([`is_stance`]), or no step at all (`has_steps`
/// false). One that ends mid-stride ends in motion.
pub(crate) fn ends_standing(f: &[Footprint], has_steps: bool) -> bool {
    let last_of = |side| f.iter().rev().find(|x| x.foot == side);
    match (
        last_of(mocap_io::Side::Left),
        last_of(mocap_io::Side::Right),
    ) {
        (Some(l), Some(r)) => !has_steps || is_stance(l, r),
        _ => !has_steps,
    }
}

/// Horizontal distance.
pub(crate) fn horizontal(v: DVec3) -> f64 {
    v.x.hypot(v.z)
}
