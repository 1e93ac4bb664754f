//! The transition graphs of the shared cmu-deepmimic captures: which clips
//! they are learned from, the numbers the crate documentation states, what
//! falls back, the per-step target speeds the composer will follow, and
//! clear errors for bad input.

#![allow(clippy::unwrap_used, clippy::expect_used)] // test code

use std::sync::OnceLock;
use step_db::build::{BuildOptions, build_database};
use step_db::db::StepDatabase;
use transitions::graph::Provenance;
use transitions::learned::{FORMAT_VERSION, PairStatus};
use transitions::model::PlanKind;
use transitions::{
    Behaviour, LinearRamp, TransitionError, TransitionGraphs, TransitionModel, speed_profile,
};

fn db() -> &'static StepDatabase {
    static DB: OnceLock<StepDatabase> = OnceLock::new();
    DB.get_or_init(|| {
        let dir = mocap_io::data::mocap_dir(None).expect("the shared captures (../shared/mocap)");
        let opts = BuildOptions::new(dir, "cmu-deepmimic").unwrap();
        build_database(&opts).unwrap().0
    })
}

fn graphs() -> &'static TransitionGraphs {
    static G: OnceLock<TransitionGraphs> = OnceLock::new();
    G.get_or_init(|| TransitionGraphs::learn(db()).unwrap())
}

fn clips_of(from: Behaviour, to: Behaviour) -> Vec<String> {
    let g = graphs().learned(from, to).expect("learned");
    let mut c: Vec<String> = g.members.iter().map(|m| m.clip.clone()).collect();
    c.sort();
    c
}

fn close(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() < 0.005)
}

#[test]
fn walk_to_run_is_learned_from_the_walk_to_run_clips() {
    let g = graphs()
        .learned(Behaviour::Walk, Behaviour::Run)
        .expect("walk → run is learned");
    assert_eq!(g.provenance, Provenance::Learned);
    let clips = clips_of(Behaviour::Walk, Behaviour::Run);
    assert!(
        clips.contains(&"cmu-deepmimic/127_04.bvh".to_owned()),
        "{clips:?}"
    );
    // Every member walks, then runs, and peaks at its characteristic step.
    for m in &g.members {
        let (walk, run) = m.steps.split_at(m.onset);
        assert!(!walk.is_empty() && !run.is_empty(), "{}", m.clip);
        assert!(walk.iter().all(|s| s.behaviour == Behaviour::Walk));
        assert!(run.iter().all(|s| s.behaviour == Behaviour::Run));
        let peak = m.steps[m.characteristic].speed;
        assert!(m.steps.iter().all(|s| s.speed <= peak), "{}", m.clip);
    }
    // The speed rises over the transition.
    let means = g.means();
    assert!(means.windows(2).all(|w| w[1] > w[0]), "{means:?}");
}

#[test]
fn run_to_jump_is_learned_from_the_run_jump_clips() {
    let g = graphs()
        .learned(Behaviour::Run, Behaviour::Jump)
        .expect("run → jump is learned");
    assert_eq!(
        clips_of(Behaviour::Run, Behaviour::Jump),
        [
            "cmu-deepmimic/127_25.bvh",
            "cmu-deepmimic/127_27.bvh",
            "cmu-deepmimic/127_28.bvh"
        ]
    );
    for m in &g.members {
        assert_eq!(
            m.steps[m.onset].label,
            step_db::steps::StepLabel::JumpOneFoot
        );
    }
}

/// The numbers the crate documentation (lib.rs, "What the shared data
/// gives") and ARCHITECTURE.md state. If the step database changes, update
/// them there.
#[test]
fn the_documented_graphs_are_what_the_data_gives() {
    let g = graphs();
    let check = |from, to, steps: usize, means: &[f64], counts: &[usize], onset: usize| {
        let x = g
            .learned(from, to)
            .unwrap_or_else(|| panic!("{from} → {to}"));
        assert_eq!(x.steps(), steps, "{from} → {to}");
        assert!(close(&x.means(), means), "{from} → {to}: {:?}", x.means());
        let c: Vec<usize> = x.points.iter().map(|p| p.count).collect();
        assert_eq!(c, counts, "{from} → {to}");
        assert_eq!(x.onset, onset, "{from} → {to}");
    };
    use Behaviour::*;
    check(Walk, Run, 3, &[1.26, 1.76, 2.99], &[2, 4, 4], 1);
    check(Run, Jump, 2, &[2.86, 2.66], &[3, 2], 1);
    check(Run, Walk, 3, &[2.89, 2.52, 1.07], &[2, 4, 4], 2);
    let reversed = g.learned(Walk, Run).unwrap().reversed();
    assert!(close(&reversed.means(), &[2.99, 1.76, 1.26]));
    assert!((g.typical_speed(Walk).unwrap() - 1.15).abs() < 0.005);
    assert!((g.typical_speed(Run).unwrap() - 3.19).abs() < 0.005);
    // 127_04 alone: four steps, like the paper's Figure 8(c).
    let only: Vec<_> = g
        .recordings
        .iter()
        .filter(|r| r.from == Walk && r.to == Run && r.clip.ends_with("127_04.bvh"))
        .cloned()
        .collect();
    let one =
        transitions::TransitionGraph::learn(Walk, Run, transitions::Extreme::Max, &only).unwrap();
    assert!(
        close(&one.means(), &[0.27, 1.02, 2.28, 3.43]),
        "{:?}",
        one.means()
    );
    let mut learned: Vec<(Behaviour, Behaviour)> =
        g.graphs.iter().map(|x| (x.from, x.to)).collect();
    learned.sort();
    assert_eq!(
        learned,
        [
            (Walk, Run),
            (Run, Walk),
            (Run, Jump),
            (Run, Leap),
            (Jump, Walk),
            (Jump, Run),
            (Leap, Run)
        ]
    );
}

#[test]
fn pairs_without_data_fall_back_and_the_summary_says_so() {
    let g = graphs();
    use Behaviour::*;
    assert_eq!(
        g.status(Walk, Jump).unwrap(),
        PairStatus::Reversed { steps: 2 }
    );
    assert!(matches!(
        g.status(Walk, Stairs).unwrap(),
        PairStatus::NeedsSpeeds { .. }
    ));
    assert!(matches!(
        g.status(Walk, Leap).unwrap(),
        PairStatus::Ramp { .. }
    ));
    let rate = g.step_rate.as_ref().expect("a step rate").per_step;
    // Similar speeds transit directly, others ramp one step per `rate`.
    let p = g.plan(Walk, 1.0, Stairs, 1.0 + 0.9 * rate).unwrap();
    assert_eq!((p.kind, p.steps(), p.onset), (PlanKind::Direct, 2, 1));
    let p = g.plan(Run, 3.0, Stairs, 3.0 - 0.5 * rate).unwrap();
    assert_eq!(p.kind, PlanKind::Direct);
    let p = g.plan(Stand, 0.0, Walk, 2.5 * rate).unwrap();
    assert_eq!((p.kind, p.steps()), (PlanKind::Ramp, 4));
    assert!(p.speeds.windows(2).all(|w| w[1] - w[0] <= rate + 1e-12));
    let s = g.summary();
    for line in [
        "walk → run: 3 steps",
        "run → jump: 2 steps",
        "walk → jump: 2 steps (learned jump → walk, reversed)",
        "walk → stairs: direct or ramp, from the speeds given (no stairs steps in the data)",
        "walk → leap: linear ramp over",
        "fall back (no example in the data):",
        "the reversed walk → run graph",
    ] {
        assert!(s.contains(line), "summary lacks `{line}`:\n{s}");
    }
}

#[test]
fn the_composer_gets_a_monotone_ramp_between_the_typical_speeds() {
    let g = graphs();
    use Behaviour::*;
    let labels = [Walk, Walk, Walk, Walk, Walk, Run, Run, Run, Run, Run, Run];
    let own = |b| g.typical_speed(b);
    let v = speed_profile(g, &labels, &own).unwrap();
    let plan = g
        .plan(Walk, own(Walk).unwrap(), Run, own(Run).unwrap())
        .unwrap();
    assert_eq!(plan.kind, PlanKind::Learned);
    let lo = 5 - plan.onset;
    let hi = lo + plan.steps();
    for (i, (&b, &x)) in labels.iter().zip(&v).enumerate() {
        if !(lo..hi).contains(&i) {
            assert_eq!(x, own(b).unwrap(), "step {i}: {v:?}");
        }
    }
    let w = &v[lo..hi];
    assert!(w.windows(2).all(|s| s[1] > s[0]), "{w:?}");
    assert!((w[0] - own(Walk).unwrap()).abs() < 1e-12);
    assert!((w[w.len() - 1] - own(Run).unwrap()).abs() < 1e-12);
    // And back: the measured run → walk, falling monotonically.
    let back: Vec<Behaviour> = labels.iter().rev().copied().collect();
    let v = speed_profile(g, &back, &own).unwrap();
    assert!(v.windows(2).all(|s| s[1] <= s[0]), "{v:?}");
    // The baseline over the same number of steps, for comparison.
    let base = LinearRamp::new(plan.steps()).unwrap();
    let b = speed_profile(&base, &labels, &own).unwrap();
    assert!(b.windows(2).all(|s| s[1] >= s[0]), "{b:?}");
}

#[test]
fn learning_is_deterministic_and_round_trips() {
    let a = TransitionGraphs::learn(db()).unwrap();
    assert_eq!(&a, graphs());
    let text = a.to_ron().unwrap();
    let back = TransitionGraphs::from_ron(&text).unwrap();
    assert_eq!(back, a);
    assert_eq!(back.to_ron().unwrap(), text);
    let other = text.replacen(
        &format!("format_version: {FORMAT_VERSION}"),
        "format_version: 999",
        1,
    );
    let e = TransitionGraphs::from_ron(&other).unwrap_err();
    assert_eq!(
        e,
        TransitionError::Version {
            found: 999,
            expected: FORMAT_VERSION
        }
    );
    assert!(e.to_string().contains("rebuild"), "{e}");
    assert!(TransitionGraphs::from_ron("(nonsense").is_err());
}

#[test]
fn bad_input_is_a_clear_error() {
    let mut empty = db().clone();
    empty.steps.clear();
    let e = TransitionGraphs::learn(&empty).unwrap_err();
    assert!(e.to_string().contains("no original steps"), "{e}");
    let mut nan = db().clone();
    nan.steps[3].root_velocity.x = f64::NAN;
    let e = TransitionGraphs::learn(&nan).unwrap_err();
    assert!(
        matches!(e, TransitionError::BadStepSpeed { id: 3, .. }),
        "{e}"
    );
    assert!(e.to_string().contains("non-finite root velocity"), "{e}");
    let g = graphs();
    let e = g
        .plan(Behaviour::Walk, f64::NAN, Behaviour::Run, 3.0)
        .unwrap_err();
    assert!(e.to_string().contains("origin speed NaN"), "{e}");
    let e = g
        .plan(Behaviour::Walk, 1.0, Behaviour::Stairs, 1e6)
        .unwrap_err();
    assert!(matches!(e, TransitionError::RampTooLong { .. }), "{e}");
    assert!(LinearRamp::new(1_000_000).is_err());
    let e = g.typical_speed(Behaviour::Stairs).unwrap_err();
    assert!(e.to_string().contains("no stairs steps"), "{e}");
    let e = "gallop".parse::<Behaviour>().unwrap_err();
    assert!(e.to_string().contains("unknown behaviour `gallop`"), "{e}");
    // Only mirrored steps: nothing original to learn from.
    let mut mirrored = db().clone();
    mirrored.steps.retain(|s| s.mirrored);
    assert!(matches!(
        TransitionGraphs::learn(&mirrored),
        Err(TransitionError::EmptyDatabase { .. })
    ));
}
