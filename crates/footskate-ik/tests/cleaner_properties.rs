//! One set of property tests, run against every cleaner through one macro
//! (`cleaner_properties!`): the checks are `footskate_ik::conformance`'s,
//! the problems random synthetic walking clips (`common`) with random
//! plants near the feet, and, for `adds_no_acceleration`, plants where the
//! clip's feet are grounded and nearly still (`still_feet_problem`), as a
//! blend's stance feet are.
//!
//! To check a new cleaner, add one line to the `cleaner_properties!` call.

#![allow(clippy::unwrap_used, clippy::expect_used)] // test code

mod common;

use common::{Motion, motion, problem};
use footskate_ik::conformance::{self, Tolerance};
use footskate_ik::{CleanupOptions, FootskateCleaner, KovarCleaner, PlantConstraint, PlantHeight};
use mocap_io::{Clip, FootJoints};
use proptest::prelude::*;

/// What a cleaner is held to.
#[derive(Debug, Clone, Copy)]
struct Expect {
    tolerance: Tolerance,
    /// `conformance::is_idempotent`'s bound (m): 1 µm, or 10 cm for a
    /// cleaner that settles onto the ground (`PlantHeight::OnGround`),
    /// which corrects its own output again (over 1500 of these problems,
    /// `print_measured_bounds`: 3.9 cm settling at once, 6.3 cm over
    /// `settle_s` and `unsettle_s`, 8.0 cm with the composer's 0.5 s fades
    /// and 0.1 s settling).
    idempotent_m: f64,
    /// `conformance::keeps_a_clip_whose_constraints_hold`: not for a
    /// cleaner that also keeps a swinging foot above the ground of the
    /// plants around it (`PlantHeight::OnGround`): one-frame plants in
    /// mid-swing make the swing's own lower frames "below the ground".
    keeps_holding: bool,
    /// `conformance::adds_no_acceleration`'s tolerance (m/s²) on plants
    /// where the clip's feet are grounded and nearly still
    /// (`still_feet_problem`), set about 15 % above the most each
    /// configuration added over 1500 random problems
    /// (`print_measured_bounds`): 24.6 m/s² keeping the source's vertical
    /// motion (the clips' own largest are 6–14 m/s²); 41 settling onto the
    /// ground over `settle_s` (up to 2 cm in its 0.07 s), 33 with the
    /// composer's settings; 55 at once. Those were measured while a
    /// one-frame flicker of the stillness split a stance into two plants a
    /// few centimetres apart; random seeds later found such a split adding
    /// 33 to the default (a 6 cm jump in two frames that holding both
    /// plants forces). With the stance kept whole the same 1500 give 11.1,
    /// 40.5, 32.5 and 54.9; the tolerances are kept. A
    /// cleaner that lets go of each plant at once (no fades) added a median
    /// 24 and up to 58 with the source's vertical motion (over 300), 47 and
    /// 85 on the ground.
    added_accel_m_s2: f64,
}

/// Runs every `conformance` check on `cleaner` for one problem.
fn check_all(
    cleaner: &dyn FootskateCleaner,
    expect: Expect,
    (clip, feet, constraints): (Clip, FootJoints, Vec<PlantConstraint>),
    every: usize,
) -> Result<(), String> {
    let cleaned = conformance::holds_plants(cleaner, &clip, &feet, &constraints, expect.tolerance)?;
    conformance::keeps_bone_lengths(&clip, &cleaned.clip, 1e-6)?;
    conformance::is_idempotent(
        cleaner,
        &cleaned.clip,
        &feet,
        &constraints,
        expect.idempotent_m,
    )?;
    if expect.keeps_holding {
        conformance::keeps_a_clip_whose_constraints_hold(cleaner, &clip, &feet, every, 1e-6)?;
    }
    conformance::rejects_invalid_constraints(cleaner, &clip, &feet, &constraints)
}

macro_rules! cleaner_properties {
    ($($name:ident => $cleaner:expr, $expect:expr);+ $(;)?) => {$(
        mod $name {
            use super::*;

            fn cleaner() -> impl FootskateCleaner {
                $cleaner
            }

            const EXPECT: Expect = $expect;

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
                    check_all(&cleaner(), EXPECT, p, every).map_err(TestCaseError::fail)?;
                }
            }

            proptest! {
                #![proptest_config(ProptestConfig::with_cases(64))]

                #[test]
                fn adds_no_acceleration(
                    m in motion().prop_map(|m| Motion { frames: 90, ..m }),
                    shift in (-0.01f64..0.01, -0.01f64..0.01),
                ) {
                    let (clip, feet, constraints) = still_feet_problem(&m, 0.4, shift);
                    prop_assume!(!constraints.is_empty());
                    let cleaned = cleaner().clean(&clip, &feet, &constraints).map_err(|e| TestCaseError::fail(e.to_string()))?;
                    conformance::adds_no_acceleration(&clip, &cleaned.clip, EXPECT.added_accel_m_s2)
                        .map_err(TestCaseError::fail)?;
                }
            }

            #[test]
            fn conforms_on_the_fixed_walk() {
                let p = problem(&Motion::fixed(1.0), (0.1, 0.6), (0.2, 0.15), (0.02, -0.01), 5.0);
                check_all(&cleaner(), EXPECT, p, 3).unwrap();
            }

            /// The same plants, each holding the toe over its second half
            /// (`PlantConstraint::toe_from`): the ankle is held to the
            /// middle, the toe after it (`holds_plants` checks both).
            #[test]
            fn conforms_with_toe_off_pivots_on_the_fixed_walk() {
                let (clip, feet, mut constraints) =
                    problem(&Motion::fixed(1.0), (0.1, 0.6), (0.2, 0.15), (0.02, -0.01), 5.0);
                for c in &mut constraints {
                    if c.len() >= 3 {
                        c.toe_from = Some((c.first_frame + c.last_frame).div_ceil(2));
                    }
                }
                assert!(constraints.iter().any(|c| c.toe_from.is_some()));
                check_all(&cleaner(), EXPECT, (clip, feet, constraints), 3).unwrap();
            }
        }
    )+};
}

const EXACT: Tolerance = Tolerance {
    position_m: 1e-4,
    heading_deg: 1e-3,
    drift_mm_per_frame: 1e-3,
};
const ALL: Expect = Expect {
    tolerance: EXACT,
    idempotent_m: 1e-6,
    keeps_holding: true,
    added_accel_m_s2: 28.0,
};
/// `PlantHeight::OnGround`. Its heels are estimated from the input's
/// stance, which the cleaning changes (which frames have the toe on the
/// ground), so it corrects its own output again: up to 4.0 cm over 1500 of
/// these problems.
const ON_GROUND: Expect = Expect {
    idempotent_m: 0.1,
    keeps_holding: false,
    added_accel_m_s2: 65.0,
    ..ALL
};
/// `PlantHeight::OnGround` with landings that settle.
const SETTLING: Expect = Expect {
    idempotent_m: 0.1,
    added_accel_m_s2: 45.0,
    ..ON_GROUND
};

cleaner_properties! {
    kovar_default => KovarCleaner::default(), ALL;
    kovar_on_ground_at_once => KovarCleaner::new(CleanupOptions {
        plant_height: PlantHeight::OnGround,
        settle_s: 0.0,
        unsettle_s: 0.0,
        ..CleanupOptions::default()
    }), ON_GROUND;
    kovar_on_ground => KovarCleaner::new(CleanupOptions {
        plant_height: PlantHeight::OnGround,
        ..CleanupOptions::default()
    }), SETTLING;
    // The composer's settings (`composer::compose::CleanupOptions::footskate`, `options.cleanup.footskate`).
    kovar_as_composed => KovarCleaner::new(CleanupOptions {
        blend_s: 0.5,
        plant_height: PlantHeight::OnGround,
        settle_s: 0.1,
        settle_speed_m_s: Some(0.3),
        extension_slack: Some(0.0),
        root_for_landing: true,
        ..CleanupOptions::default()
    }), SETTLING;
}

/// Cleaners that break the contract, which the checks must catch: one that
/// returns its input (and one empty residual per constraint), one that
/// moves the root 1 cm along x each time, one that makes the left thigh
/// 10 % longer.
#[derive(Clone, Copy)]
enum Broken {
    Nothing,
    MovesTheRoot,
    LongerThigh,
}

impl FootskateCleaner for Broken {
    fn clean(
        &self,
        clip: &Clip,
        _feet: &FootJoints,
        constraints: &[PlantConstraint],
    ) -> Result<footskate_ik::Cleaned, footskate_ik::CleanupError> {
        let mut clip = clip.clone();
        for f in 0..clip.frame_count() {
            let (t, _) = clip.frame_mut(f);
            match self {
                Broken::Nothing => {}
                Broken::MovesTheRoot => t[0].x += 0.01,
                Broken::LongerThigh => t[3] *= 1.1,
            }
        }
        Ok(footskate_ik::Cleaned {
            clip,
            residuals: vec![footskate_ik::ConstraintResidual::default(); constraints.len()],
        })
    }
}

/// `KovarCleaner` whose first residual says its ankle is 5 cm off.
struct Misreports;

impl FootskateCleaner for Misreports {
    fn clean(
        &self,
        clip: &Clip,
        feet: &FootJoints,
        constraints: &[PlantConstraint],
    ) -> Result<footskate_ik::Cleaned, footskate_ik::CleanupError> {
        let mut c = KovarCleaner::default().clean(clip, feet, constraints)?;
        c.residuals[0].max_horizontal_error_m = 0.05;
        Ok(c)
    }
}

#[test]
fn cleaners_that_break_the_contract_fail_the_checks() {
    let (clip, feet, constraints) = problem(
        &Motion::fixed(1.0),
        (0.1, 0.6),
        (0.2, 0.15),
        (0.02, -0.01),
        5.0,
    );
    let e = conformance::holds_plants(&Broken::Nothing, &clip, &feet, &constraints, EXACT)
        .map(|_| ())
        .unwrap_err();
    assert!(e.starts_with("constraint 0 (Left foot"), "{e}");
    let e = conformance::rejects_invalid_constraints(&Broken::Nothing, &clip, &feet, &constraints)
        .unwrap_err();
    assert!(e.contains("beyond the last frame"), "{e}");
    // It does keep a clip whose constraints hold.
    conformance::keeps_a_clip_whose_constraints_hold(&Broken::Nothing, &clip, &feet, 2, 0.0)
        .unwrap();
    // A residual that is not what the result has is caught.
    let e = conformance::holds_plants(&Misreports, &clip, &feet, &constraints, EXACT)
        .map(|_| ())
        .unwrap_err();
    assert!(
        e.starts_with("constraint 0: its residual says the ankle is 0.05 m off"),
        "{e}"
    );
    let kovar = KovarCleaner::default()
        .clean(&clip, &feet, &constraints)
        .unwrap();
    let e = conformance::is_idempotent(
        &Broken::MovesTheRoot,
        &kovar.clip,
        &feet,
        &constraints,
        1e-6,
    )
    .unwrap_err();
    assert!(e.contains("0.01"), "{e}");
    let longer = Broken::LongerThigh.clean(&clip, &feet, &[]).unwrap();
    let e = conformance::keeps_bone_lengths(&clip, &longer.clip, 1e-6).unwrap_err();
    assert!(e.starts_with("a bone changed length"), "{e}");
}

/// A foot is grounded within this height (m) of its lowest sole point over
/// the clip.
const GROUNDED_M: f64 = 0.02;

/// The plants of `m`'s feet where they are grounded (`GROUNDED_M`) and
/// nearly still (horizontal ankle speed below `still_m_s`) for at least
/// three frames (a single frame that is not, between two that are,
/// counts as still), each moved by `shift` (x, z): the problem of a
/// cleanup after a blend that slides its stance feet a little.
fn still_feet_problem(
    m: &Motion,
    still_m_s: f64,
    shift: (f64, f64),
) -> (Clip, FootJoints, Vec<PlantConstraint>) {
    let (clip, feet) = common::clip_of(m, false);
    let poses = footskate_ik::leg::WorldPoses::compute(&clip);
    let legs = footskate_ik::leg::Legs::with_poses(clip.skeleton(), &feet, &poses).unwrap();
    let n = clip.frame_count();
    let mut constraints = Vec::new();
    for side in [mocap_io::Side::Left, mocap_io::Side::Right] {
        let ankle = feet.side(side).ankle;
        let leg = legs.side(side);
        let lowest = (0..n)
            .map(|f| leg.sole_height(&poses, f))
            .fold(f64::INFINITY, f64::min);
        let still: Vec<bool> = (0..n)
            .map(|f| {
                let (a, b) = (f.saturating_sub(1), (f + 1).min(n - 1));
                let d = poses.position(b, ankle) - poses.position(a, ankle);
                d.x.hypot(d.z) / ((b - a) as f64 * clip.frame_time()) < still_m_s
                    && leg.sole_height(&poses, f) - lowest < GROUNDED_M
            })
            .collect();
        // One frame that is not still between two that are is the same
        // stance: split there, its two halves would be held a few
        // centimetres apart one frame apart, a jump no cleaner that holds
        // both can make smooth.
        let still: Vec<bool> = (0..n)
            .map(|f| still[f] || (f > 0 && f + 1 < n && still[f - 1] && still[f + 1]))
            .collect();
        let mut f = 0;
        while f < n {
            if !still[f] {
                f += 1;
                continue;
            }
            let start = f;
            while f < n && still[f] {
                f += 1;
            }
            if f - start >= 3 {
                constraints.push(common::constraint_near(
                    &poses,
                    &legs,
                    side,
                    start,
                    f - 1,
                    shift,
                    0.0,
                ));
            }
        }
    }
    constraints.sort_by_key(|c| c.first_frame);
    (clip, feet, constraints)
}

/// A cleaner that lets go of each plant at once (no fades: the correction
/// snaps off after the plant's last frame) adds a pop that
/// `conformance::adds_no_acceleration` catches at the tolerance the
/// default cleaner meets on the same problem.
#[test]
fn a_cleaner_that_snaps_the_correction_off_adds_acceleration() {
    let m = Motion {
        period: 1.2,
        frames: 90,
        ..Motion::fixed(0.8)
    };
    let (clip, feet, constraints) = still_feet_problem(&m, 0.4, (0.01, -0.01));
    assert_eq!(constraints.len(), 2, "{constraints:?}");
    let tolerance = ALL.added_accel_m_s2;
    let kovar = KovarCleaner::default()
        .clean(&clip, &feet, &constraints)
        .unwrap();
    conformance::adds_no_acceleration(&clip, &kovar.clip, tolerance).unwrap();
    let snaps = KovarCleaner::new(CleanupOptions {
        blend_s: 0.0,
        lift_release_s: 0.0,
        ..CleanupOptions::default()
    })
    .clean(&clip, &feet, &constraints)
    .unwrap();
    // The plants still hold: only the release is wrong.
    conformance::holds_plants(
        &KovarCleaner::new(CleanupOptions {
            blend_s: 0.0,
            lift_release_s: 0.0,
            ..CleanupOptions::default()
        }),
        &clip,
        &feet,
        &constraints,
        EXACT,
    )
    .unwrap();
    let e = conformance::adds_no_acceleration(&clip, &snaps.clip, tolerance).unwrap_err();
    assert!(
        e.starts_with("cleaning raised the largest joint acceleration"),
        "{e}"
    );
}

/// Prints the bounds above: the most each configuration adds to the
/// largest joint acceleration and moves a joint when cleaning twice, over
/// 1500 problems of each kind from a fixed seed.
/// `cargo test --release -p footskate-ik --test cleaner_properties print_measured_bounds -- --ignored --nocapture`
#[test]
#[ignore]
fn print_measured_bounds() {
    use proptest::strategy::ValueTree;
    use proptest::test_runner::TestRunner;
    let configs: Vec<(&str, KovarCleaner)> = vec![
        ("default", KovarCleaner::default()),
        (
            "at_once",
            KovarCleaner::new(CleanupOptions {
                plant_height: PlantHeight::OnGround,
                settle_s: 0.0,
                unsettle_s: 0.0,
                ..CleanupOptions::default()
            }),
        ),
        (
            "on_ground",
            KovarCleaner::new(CleanupOptions {
                plant_height: PlantHeight::OnGround,
                ..CleanupOptions::default()
            }),
        ),
        (
            "composed",
            KovarCleaner::new(CleanupOptions {
                blend_s: 0.5,
                plant_height: PlantHeight::OnGround,
                settle_s: 0.1,
                extension_slack: Some(0.0),
                root_for_landing: true,
                ..CleanupOptions::default()
            }),
        ),
    ];
    let mut runner = TestRunner::deterministic();
    let n = 1500;
    for (name, c) in &configs {
        let (mut acc, mut idem) = (0.0f64, 0.0f64);
        for _ in 0..n {
            let m = motion()
                .prop_map(|m| Motion { frames: 90, ..m })
                .new_tree(&mut runner)
                .unwrap()
                .current();
            let shift = (-0.01f64..0.01, -0.01f64..0.01)
                .new_tree(&mut runner)
                .unwrap()
                .current();
            let (clip, feet, cs) = still_feet_problem(&m, 0.4, shift);
            if !cs.is_empty() {
                let out = c.clean(&clip, &feet, &cs).unwrap();
                acc = acc.max(
                    conformance::largest_acceleration(&out.clip).0
                        - conformance::largest_acceleration(&clip).0,
                );
            }
            let m = motion().new_tree(&mut runner).unwrap().current();
            let v = (
                (0.0f64..0.4, 0.5f64..0.8),
                (0.1f64..0.3, 0.05f64..0.2),
                (-0.04f64..0.04, -0.04f64..0.04),
                -10.0f64..10.0,
            )
                .new_tree(&mut runner)
                .unwrap()
                .current();
            let (clip, feet, cs) = problem(&m, v.0, v.1, v.2, v.3);
            let out = c.clean(&clip, &feet, &cs).unwrap();
            let again = c.clean(&out.clip, &feet, &cs).unwrap();
            idem = idem.max(conformance::max_position_difference(&out.clip, &again.clip));
        }
        println!(
            "{name}: over {n}: added accel max {acc:.1} m/s2, idempotence max {:.2} cm",
            idem * 100.0
        );
    }
}
