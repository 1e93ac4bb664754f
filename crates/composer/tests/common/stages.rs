//! Pieces of swapped-in stages (`composer::compose::Stages`) that several
//! test binaries build their own from.

use blend::{ExampleWeight, Pool, Selection, Tolerance};
use footskate_ik::{Cleaned, CleanupError, FootskateCleaner, PlantConstraint};
use mocap_io::Clip;
use mocap_io::feet::FootJoints;

/// The tolerance of a solver that promises nothing about where it lands.
pub const NO_PROMISE: Tolerance = Tolerance {
    position_m: f64::INFINITY,
    heading_deg: 180.0,
};

/// A selection of these pool members with these weights (which the caller
/// makes sum to 1), not enclosed, aiming the toe where the first member's
/// own landing has it.
pub fn selection_of(pool: &Pool<'_>, examples: &[(usize, f64)]) -> Selection {
    let first = pool.candidate(examples[0].0);
    Selection {
        examples: examples
            .iter()
            .map(|&(candidate, weight)| ExampleWeight {
                candidate,
                step: pool.candidate(candidate).step.id,
                weight,
            })
            .collect(),
        enclosed: false,
        target_toe: first.params.toe.with_y(0.0),
        polygons: Vec::new(),
        mix: None,
    }
}

/// A cleaner that returns its input edited by `.0` (with no residuals):
/// `|_| {}` cleans nothing.
pub struct EditingCleaner(pub fn(&mut Clip));

impl FootskateCleaner for EditingCleaner {
    fn clean(
        &self,
        clip: &Clip,
        _feet: &FootJoints,
        _constraints: &[PlantConstraint],
    ) -> Result<Cleaned, CleanupError> {
        let mut clip = clip.clone();
        (self.0)(&mut clip);
        Ok(Cleaned {
            clip,
            residuals: Vec::new(),
        })
    }
}
