//! The checks of what a swapped-in stage returns, before the pipeline
//! uses it: a [`ComposeError::Stage`](super::ComposeError::Stage) names
//! the stage, never a panic.

use mocap_io::Clip;

/// The frame times a clip from a stage may have (seconds): 10 kHz to 1 Hz.
pub(crate) const STAGE_FRAME_TIME_S: std::ops::RangeInclusive<f64> = 1e-4..=1.0;

/// What is wrong with `clip` for the pipeline (`None`: nothing): another
/// skeleton than `skeleton`, fewer than two frames, or other frames than
/// `frames` (count and frame time, when given), a frame time outside
/// [`STAGE_FRAME_TIME_S`], a non-finite value.
pub(crate) fn clip_problem(
    clip: &Clip,
    skeleton: &mocap_io::Skeleton,
    frames: Option<(usize, f64)>,
) -> Option<String> {
    let n = clip.frame_count();
    if clip.skeleton() != skeleton {
        return Some(format!(
            "a clip on another skeleton ({} joints; the database's has {})",
            clip.skeleton().joint_count(),
            skeleton.joint_count()
        ));
    }
    let dt = clip.frame_time();
    match frames {
        Some((want, _)) if n != want => return Some(format!("{n} frames for {want}")),
        Some((_, want)) if (dt - want).abs() > 1e-9 * want => {
            return Some(format!("a frame time of {dt} s for {want} s"));
        }
        None if n < 2 => return Some(format!("a clip of {n} frames (at least 2 needed)")),
        None if !STAGE_FRAME_TIME_S.contains(&dt) => {
            return Some(format!(
                "a frame time of {dt} s (expected {} to {} s)",
                STAGE_FRAME_TIME_S.start(),
                STAGE_FRAME_TIME_S.end()
            ));
        }
        _ => {}
    }
    (0..n)
        .find(|&f| {
            !(clip.frame_translations(f).iter().all(|t| t.is_finite())
                && clip.frame_rotations(f).iter().all(|q| q.is_finite()))
        })
        .map(|f| format!("a non-finite joint translation or rotation at frame {f}"))
}

/// What is wrong with a blended step for the pipeline (`None`: nothing):
/// its clip ([`clip_problem`]), a lift-off after its touch-down or a
/// touch-down after its last frame, per-frame sole heights of another
/// length, contacts counted over other frames, a carrier joint it does not
/// have.
pub(crate) fn step_problem(
    step: &blend::BlendedStep,
    skeleton: &mocap_io::Skeleton,
) -> Option<String> {
    if let Some(p) = clip_problem(&step.clip, skeleton, None) {
        return Some(p);
    }
    let n = step.clip.frame_count();
    if step.liftoff > step.touchdown || step.touchdown >= n {
        return Some(format!(
            "lift-off at frame {} and touch-down at {} in {n} frames",
            step.liftoff, step.touchdown
        ));
    }
    if step.action_sole_height.len() != n || step.support_sole_height.len() != n {
        return Some(format!(
            "sole heights for {} and {} frames of {n}",
            step.action_sole_height.len(),
            step.support_sole_height.len()
        ));
    }
    if step.contacts.frames != n {
        return Some(format!(
            "contacts over {} frames of {n}",
            step.contacts.frames
        ));
    }
    if step.carrier.0 >= skeleton.joint_count() || !step.carrier.1.is_finite() {
        return Some(format!(
            "carrier joint {} of {}",
            step.carrier.0,
            skeleton.joint_count()
        ));
    }
    None
}
