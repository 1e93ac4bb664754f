//! One set of property tests, run against every transition model through
//! one macro (`model_properties!`): the checks are
//! `transitions::conformance`'s, the problems random pairs of behaviours at
//! random speeds (0–12 m/s, zero included).
//!
//! To check a new model, add one line to the `model_properties!` call.

#![allow(clippy::unwrap_used, clippy::expect_used)] // test code

use proptest::prelude::*;
use std::sync::OnceLock;
use step_db::build::{BuildOptions, build_database};
use transitions::conformance::{self, Request};
use transitions::{Behaviour, LinearRamp, TransitionGraphs, TransitionModel};

/// The graphs learned from the shared cmu-deepmimic captures.
fn learned() -> &'static TransitionGraphs {
    static G: OnceLock<TransitionGraphs> = OnceLock::new();
    G.get_or_init(|| {
        let dir = mocap_io::data::mocap_dir(None).expect("the shared captures (../shared/mocap)");
        let db = build_database(&BuildOptions::new(dir, "cmu-deepmimic").unwrap())
            .unwrap()
            .0;
        TransitionGraphs::learn(&db).unwrap()
    })
}

fn behaviour() -> impl Strategy<Value = Behaviour> {
    prop::sample::select(Behaviour::ALL.to_vec())
}

fn speed() -> impl Strategy<Value = f64> {
    prop_oneof![Just(0.0), 0.0f64..12.0]
}

fn check_all(m: &dyn TransitionModel, r: Request) -> Result<(), String> {
    conformance::runs_between_the_given_speeds(m, r)?;
    conformance::rejects_bad_speeds(m, r)
}

fn request(from: Behaviour, from_speed: f64, to: Behaviour, to_speed: f64) -> Request {
    Request {
        from,
        from_speed,
        to,
        to_speed,
    }
}

macro_rules! model_properties {
    ($($name:ident => $model:expr),+ $(,)?) => {$(
        mod $name {
            use super::*;

            proptest! {
                #![proptest_config(ProptestConfig::with_cases(256))]

                #[test]
                fn conforms(from in behaviour(), a in speed(), to in behaviour(), b in speed()) {
                    check_all($model, request(from, a, to, b)).map_err(TestCaseError::fail)?;
                }
            }

            /// Every pair of behaviours at their own typical speeds (or 1
            /// m/s), both ways.
            #[test]
            fn conforms_on_every_pair() {
                let speed = |b: Behaviour| learned().typical_speed(b).unwrap_or(1.0);
                for from in Behaviour::ALL {
                    for to in Behaviour::ALL {
                        check_all($model, request(from, speed(from), to, speed(to))).unwrap();
                    }
                }
            }
        }
    )+};
}

model_properties! {
    learned_graphs => learned(),
    ramp_2 => &LinearRamp::new(2).unwrap(),
    ramp_5 => &LinearRamp::new(5).unwrap(),
    ramp_12 => &LinearRamp::new(12).unwrap(),
}

/// A model whose plans jump to the target speed at once: the checks must
/// catch it.
struct Jump;

impl TransitionModel for Jump {
    fn plan(
        &self,
        from: Behaviour,
        from_speed: f64,
        to: Behaviour,
        to_speed: f64,
    ) -> Result<transitions::TransitionPlan, transitions::TransitionError> {
        let from_speed = transitions::model::check_speed("origin", from_speed)?;
        let to_speed = transitions::model::check_speed("target", to_speed)?;
        Ok(transitions::TransitionPlan {
            from,
            to,
            speeds: vec![to_speed, to_speed, to_speed.max(from_speed)],
            onset: 1,
            kind: transitions::model::PlanKind::Baseline,
        })
    }
}

#[test]
fn a_model_that_jumps_fails_the_checks() {
    let r = request(Behaviour::Walk, 1.0, Behaviour::Run, 3.0);
    let e = conformance::runs_between_the_given_speeds(&Jump, r).unwrap_err();
    assert!(e.contains("runs from 3 to 3 m/s"), "{e}");
    conformance::plans_are_well_formed(&Jump, r).unwrap();
    conformance::rejects_bad_speeds(&Jump, r).unwrap();
}
