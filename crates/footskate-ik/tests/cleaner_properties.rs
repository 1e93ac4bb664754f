//! One set of property tests, run against every cleaner through one macro
//! (`cleaner_properties!`): the checks are `footskate_ik::conformance`'s,
//! the problems random synthetic walking clips (`common`) with random
//! plants near the feet.
//!
//! To check a new cleaner, add one line to the `cleaner_properties!` call
//! at the bottom.

#![allow(clippy::unwrap_used, clippy::expect_used)] // test code

mod common;

use common::{Motion, motion, problem};
use footskate_ik::conformance::{self, Tolerance};
use footskate_ik::{CleanupOptions, FootskateCleaner, KovarCleaner, PlantConstraint, PlantHeight};
use mocap_io::{Clip, FootJoints};
use proptest::prelude::*;

/// Which of the optional checks a cleaner is held to.
#[derive(Debug, Clone, Copy)]
struct Optional {
    /// `conformance::is_idempotent`: not for a cleaner that settles a
    /// landing onto the ground from the source's own height
    /// (`PlantHeight::OnGround` with `settle_s` > 0), which corrects its
    /// own output again.
    idempotent: bool,
    /// `conformance::keeps_a_clip_whose_constraints_hold`: not for a
    /// cleaner that also keeps a swinging foot above the ground of the
    /// plants around it (`PlantHeight::OnGround`): one-frame plants in
    /// mid-swing make the swing's own lower frames "below the ground".
    keeps_holding: bool,
}

/// Runs every `conformance` check on `cleaner` for one problem.
fn check_all(
    cleaner: &dyn FootskateCleaner,
    optional: Optional,
    (clip, feet, constraints): (Clip, FootJoints, Vec<PlantConstraint>),
    every: usize,
) -> Result<(), String> {
    let cleaned =
        conformance::holds_plants(cleaner, &clip, &feet, &constraints, Tolerance::default())?;
    conformance::keeps_bone_lengths(&clip, &cleaned.clip, 1e-6)?;
    if optional.idempotent {
        conformance::is_idempotent(cleaner, &cleaned.clip, &feet, &constraints, 1e-6)?;
    }
    if optional.keeps_holding {
        conformance::keeps_a_clip_whose_constraints_hold(cleaner, &clip, &feet, every, 1e-6)?;
    }
    conformance::rejects_invalid_constraints(cleaner, &clip, &feet, constraints[0])
}

macro_rules! cleaner_properties {
    ($($name:ident => $cleaner:expr, $optional:expr);+ $(;)?) => {$(
        mod $name {
            use super::*;

            fn cleaner() -> impl FootskateCleaner {
                $cleaner
            }

            const OPTIONAL: Optional = $optional;

            proptest! {
                #![proptest_config(ProptestConfig::with_cases(64))]

                #[test]
                fn conforms(
                    m in motion(),
                    starts in (0.0f64..0.4, 0.5f64..0.8),
                    lengths in (0.1f64..0.3, 0.05f64..0.2),
                    shift in (-0.04f64..0.04, -0.04f64..0.04),
                    turn in -10.0f64..10.0,
                    every in 2usize..6,
                ) {
                    let p = problem(&m, starts, lengths, shift, turn);
                    check_all(&cleaner(), OPTIONAL, p, every).map_err(TestCaseError::fail)?;
                }
            }

            #[test]
            fn conforms_on_the_fixed_walk() {
                let p = problem(&Motion::fixed(1.0), (0.1, 0.6), (0.2, 0.15), (0.02, -0.01), 5.0);
                check_all(&cleaner(), OPTIONAL, p, 3).unwrap();
            }
        }
    )+};
}

const ALL: Optional = Optional {
    idempotent: true,
    keeps_holding: true,
};
/// `PlantHeight::OnGround`.
const ON_GROUND: Optional = Optional {
    idempotent: true,
    keeps_holding: false,
};
/// `PlantHeight::OnGround` with landings that settle.
const SETTLING: Optional = Optional {
    idempotent: false,
    keeps_holding: false,
};

cleaner_properties! {
    kovar_default => KovarCleaner::default(), ALL;
    kovar_on_ground_at_once => KovarCleaner::new(CleanupOptions {
        plant_height: PlantHeight::OnGround,
        settle_s: 0.0,
        ..CleanupOptions::default()
    }), ON_GROUND;
    kovar_on_ground => KovarCleaner::new(CleanupOptions {
        plant_height: PlantHeight::OnGround,
        ..CleanupOptions::default()
    }), SETTLING;
    // The composer's settings (`composer::compose::ComposeOptions::footskate`).
    kovar_as_composed => KovarCleaner::new(CleanupOptions {
        blend_s: 0.5,
        plant_height: PlantHeight::OnGround,
        ..CleanupOptions::default()
    }), SETTLING;
}

/// A cleaner that returns its input (and one empty residual per
/// constraint): the checks must catch it.
struct Nothing;

impl FootskateCleaner for Nothing {
    fn clean(
        &self,
        clip: &Clip,
        _feet: &FootJoints,
        constraints: &[PlantConstraint],
    ) -> Result<footskate_ik::Cleaned, footskate_ik::CleanupError> {
        Ok(footskate_ik::Cleaned {
            clip: clip.clone(),
            residuals: vec![footskate_ik::ConstraintResidual::default(); constraints.len()],
        })
    }
}

#[test]
fn a_cleaner_that_cleans_nothing_fails_the_checks() {
    let (clip, feet, constraints) = problem(
        &Motion::fixed(1.0),
        (0.1, 0.6),
        (0.2, 0.15),
        (0.02, -0.01),
        5.0,
    );
    let e = conformance::holds_plants(&Nothing, &clip, &feet, &constraints, Tolerance::default())
        .map(|_| ())
        .unwrap_err();
    assert!(e.starts_with("constraint 0 (Left foot"), "{e}");
    let e = conformance::rejects_invalid_constraints(&Nothing, &clip, &feet, constraints[0])
        .unwrap_err();
    assert!(e.contains("beyond the last frame"), "{e}");
    // It does keep the clip as it is, bones and all.
    conformance::keeps_a_clip_whose_constraints_hold(&Nothing, &clip, &feet, 2, 0.0).unwrap();
    conformance::keeps_bone_lengths(&clip, &clip, 0.0).unwrap();
}
