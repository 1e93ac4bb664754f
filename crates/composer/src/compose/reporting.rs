//! The report stage: each footprint's plants measured by forward
//! kinematics of the output, and the placement check (with the cleanup
//! on): a footprint whose foot is not put on it within
//! `placement_tolerance_m` is a report note, or in strict mode
//! [`ComposeError::Unreached`].

use super::error::{ComposeError, unreached_message};
use super::options::CleanupOptions;
use super::plants::Plants;
use super::report::{self, FootprintReport, StepReport};
use footskate_ik::metrics::{FootTracks, plant_metrics};
use mocap_io::{Clip, FootJoints};
use patterns::Classification;
use patterns::correct::{Corrected, CorrectionMode};
use step_db::footprint::Footprint;

/// The footprints' part of the report.
pub(crate) struct Placement {
    /// One per footprint of the corrected sequence.
    pub footprints: Vec<FootprintReport>,
    /// A note per footprint not reached.
    pub notes: Vec<String>,
}

/// What the report stage reads.
pub(crate) struct Reporter<'a> {
    /// The input footprints.
    pub input: &'a [Footprint],
    pub corrected: &'a Corrected,
    /// One per corrected footprint.
    pub labels: &'a [Classification],
    pub steps: &'a [StepReport],
    /// The path begins standing.
    pub stands_start: bool,
    /// The path ends standing.
    pub stands_end: bool,
    pub correction: CorrectionMode,
    pub cleanup: &'a CleanupOptions,
}

impl Reporter<'_> {
    /// Measures the plants on footprints of `plants` in `clip` and checks
    /// the placements (see the module docs).
    pub fn place(
        &self,
        clip: &Clip,
        feet: &FootJoints,
        plants: &Plants,
    ) -> Result<Placement, ComposeError> {
        let tracks = FootTracks::from_clip(clip, feet).map_err(|e| ComposeError::Stage {
            stage: "report",
            message: e.to_string(),
        })?;
        let f = &self.corrected.footprints;
        let mut footprints: Vec<FootprintReport> = f
            .iter()
            .enumerate()
            .map(|(i, fp)| FootprintReport::new(i, fp, &self.labels[i], self.corrected, self.input))
            .collect();
        for (idx, c) in &plants.on_footprints {
            let m = plant_metrics(&tracks, c).map_err(|e| ComposeError::Stage {
                stage: "report",
                message: e.to_string(),
            })?;
            footprints[*idx].add_plant(c.first_frame, c.last_frame, c.ankle_last(), &m);
        }
        for r in &mut footprints {
            r.finish();
        }
        for s in self.steps {
            if s.adapted {
                footprints[s.footprint].adapted = true;
            }
        }
        let notes = if self.cleanup.enabled {
            self.unreached(&footprints)?
        } else {
            Vec::new()
        };
        Ok(Placement { footprints, notes })
    }

    /// A note per footprint that is not reached, or in strict mode the
    /// first as an error.
    fn unreached(&self, footprints: &[FootprintReport]) -> Result<Vec<String>, ComposeError> {
        let mut notes = Vec::new();
        let tolerance_m = self.cleanup.placement_tolerance_m;
        for fp in footprints {
            let distance_m = match fp.max_placement_error_m {
                Some(d) if d > tolerance_m => Some(d),
                Some(_) => continue,
                None if report::may_be_unplanted(
                    footprints,
                    fp.index,
                    self.stands_start,
                    self.stands_end,
                ) =>
                {
                    continue;
                }
                None => None,
            };
            let blend_miss_m = self
                .steps
                .iter()
                .find(|s| s.footprint == fp.index)
                .map(|s| s.blend_ankle_error_m)
                .filter(|&m| m > tolerance_m);
            if self.correction == CorrectionMode::Strict {
                return Err(ComposeError::Unreached {
                    index: fp.index,
                    foot: fp.foot,
                    distance_m,
                    blend_miss_m,
                    tolerance_m,
                });
            }
            let origin = match fp.original_index {
                Some(o) if o == fp.index => String::new(),
                Some(o) => format!(", input {o}"),
                None => ", inserted by correction".to_owned(),
            };
            notes.push(unreached_message(
                fp.index,
                &origin,
                fp.foot,
                distance_m,
                blend_miss_m,
                tolerance_m,
            ));
        }
        Ok(notes)
    }
}
