//! The footskate stage (`footskate_ik::KovarCleaner`, Kovar et al. 2002,
//! or a cleaner swapped in) and the output's portable form.
//!
//! Why its settings: docs/decisions/compose-footskate-settings.md; what
//! was tried at landings and lift-offs and not kept:
//! docs/decisions/compose-landing-ease.md,
//! docs/decisions/compose-liftoff-toe-hold.md.

use super::checks::clip_problem;
use super::error::ComposeError;
use super::options::CleanupOptions;
use super::plants::Plants;
use super::portable;
use footskate_ik::{FootskateCleaner, KovarCleaner, PlantConstraint};
use mocap_io::{Clip, FootJoints};

/// The stitched clip with its feet held on `plants` (when
/// `options.enabled`; by `cleaner`, else by `KovarCleaner` with
/// `options.footskate`), then with its motion on the root
/// ([`portable`](mod@portable)). A cleaner's result that is not a clip of
/// the stitched clip's skeleton and frames, with finite values, is a
/// [`ComposeError::Stage`].
pub(crate) fn clean(
    stitched: Clip,
    plants: &Plants,
    feet: &FootJoints,
    carrier: usize,
    options: &CleanupOptions,
    cleaner: Option<&(dyn FootskateCleaner + Sync)>,
) -> Result<Clip, ComposeError> {
    let clip = if options.enabled {
        let list: Vec<PlantConstraint> = plants.all();
        let kovar = KovarCleaner::new(options.footskate);
        let cleaner: &dyn FootskateCleaner = cleaner.unwrap_or(&kovar);
        let cleaned = cleaner
            .clean(&stitched, feet, &list)
            .map_err(|e| ComposeError::Stage {
                stage: "footskate cleanup",
                message: e.to_string(),
            })?
            .clip;
        let frames = (stitched.frame_count(), stitched.frame_time());
        if let Some(p) = clip_problem(&cleaned, stitched.skeleton(), Some(frames)) {
            return Err(ComposeError::Stage {
                stage: "footskate cleanup",
                message: format!("the cleaner returned {p}"),
            });
        }
        cleaned
    } else {
        stitched
    };
    // The motion on the root, for readers that disagree about position
    // channels on other joints (see `portable`).
    portable::portable(&clip, carrier).map_err(|m| ComposeError::Stage {
        stage: "output",
        message: m,
    })
}
