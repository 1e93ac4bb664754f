//! Properties of alignment, graphs, reversal, fitting and speed profiles on
//! random transitions: alignment puts every characteristic step in one
//! column, the graph of identical transitions is that transition, reversing
//! twice is the identity, a fitted graph starts and ends at the given
//! speeds, and a speed profile is the behaviours' own speed outside the
//! transition windows.

#![allow(clippy::unwrap_used, clippy::expect_used)] // test code

use proptest::prelude::*;
use step_db::contact::Interval;
use step_db::steps::StepLabel;
use transitions::graph::{TransitionGraph, align, characteristic_index};
use transitions::identify::{RecordedStep, Recording};
use transitions::model::fit;
use transitions::{
    Behaviour, Extreme, LinearRamp, TransitionError, TransitionModel, speed_profile,
};

fn extreme() -> impl Strategy<Value = Extreme> {
    prop_oneof![Just(Extreme::Max), Just(Extreme::Min)]
}

/// Speeds with few distinct values, so ties happen.
fn speeds(max_len: usize) -> impl Strategy<Value = Vec<f64>> {
    prop::collection::vec((0u32..24).prop_map(|v| f64::from(v) * 0.25), 1..=max_len)
}

/// A walk → run recording with the given speeds and onset.
fn recording(speeds: &[f64], onset: usize) -> Recording {
    let onset = onset.min(speeds.len());
    Recording {
        from: Behaviour::Walk,
        to: Behaviour::Run,
        clip: "synthetic.bvh".into(),
        steps: speeds
            .iter()
            .enumerate()
            .map(|(i, &speed)| {
                let label = if i < onset {
                    StepLabel::Walk
                } else {
                    StepLabel::Run
                };
                RecordedStep {
                    id: i,
                    frames: Interval {
                        start: 15 * i,
                        end: 15 * i + 15,
                    },
                    label,
                    behaviour: Behaviour::of_label(label),
                    speed,
                    open: i == 0,
                }
            })
            .collect(),
        onset,
    }
}

fn recordings() -> impl Strategy<Value = Vec<Recording>> {
    prop::collection::vec((speeds(8), 0usize..9), 1..6).prop_map(|v| {
        v.into_iter()
            .map(|(s, o)| recording(&s, o))
            .collect::<Vec<_>>()
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn alignment_puts_every_characteristic_step_in_one_column(
        rs in prop::collection::vec(speeds(9), 1..7),
        e in extreme(),
    ) {
        let a = align(&rs, e).unwrap();
        for (r, row) in rs.iter().zip(&a.rows) {
            prop_assert_eq!(row.len(), a.rows[0].len());
            // The row is the recording, shifted.
            let values: Vec<f64> = row.iter().flatten().copied().collect();
            prop_assert_eq!(&values, r);
            let first = row.iter().position(Option::is_some).unwrap();
            prop_assert_eq!(a.characteristic - first, characteristic_index(r, e).unwrap());
            // The value in the shared column is the recording's extreme.
            let at = row[a.characteristic].unwrap();
            let best = match e {
                Extreme::Max => r.iter().copied().fold(f64::NEG_INFINITY, f64::max),
                Extreme::Min => r.iter().copied().fold(f64::INFINITY, f64::min),
            };
            prop_assert_eq!(at, best);
            // And the first step with that value.
            prop_assert!(row[..a.characteristic].iter().flatten().all(|&v| v != best));
        }
    }

    #[test]
    fn the_graph_of_identical_transitions_is_that_transition(
        s in speeds(9),
        onset in 0usize..10,
        copies in 1usize..6,
        e in extreme(),
    ) {
        let r = recording(&s, onset);
        let rs = vec![r.clone(); copies];
        let g = TransitionGraph::learn(Behaviour::Walk, Behaviour::Run, e, &rs).unwrap();
        prop_assert_eq!(g.steps(), s.len());
        for (p, &v) in g.points.iter().zip(&s) {
            prop_assert!((p.mean - v).abs() < 1e-12, "{} vs {}", p.mean, v);
            prop_assert_eq!(p.count, copies);
            match p.sd {
                None => prop_assert_eq!(copies, 1),
                Some(sd) => prop_assert!(copies > 1 && sd < 1e-12, "sd {}", sd),
            }
        }
        prop_assert_eq!(g.characteristic, characteristic_index(&s, e).unwrap());
        prop_assert_eq!(g.onset, r.onset);
        g.validate().unwrap();
    }

    #[test]
    fn reversal_twice_is_the_identity(rs in recordings(), e in extreme()) {
        let g = TransitionGraph::learn(Behaviour::Walk, Behaviour::Run, e, &rs).unwrap();
        let r = g.reversed();
        prop_assert_eq!((r.from, r.to), (Behaviour::Run, Behaviour::Walk));
        let mut back = g.means();
        back.reverse();
        prop_assert_eq!(r.means(), back);
        // The characteristic step and the onset move with the steps.
        prop_assert_eq!(r.characteristic, g.steps() - 1 - g.characteristic);
        prop_assert_eq!(r.onset, g.steps() - g.onset);
        r.validate().unwrap();
        prop_assert_eq!(&r.reversed(), &g);
    }

    #[test]
    fn a_fitted_graph_runs_from_the_origin_speed_to_the_target_speed(
        rs in recordings(),
        e in extreme(),
        a in 0.0f64..5.0,
        b in 0.0f64..5.0,
    ) {
        let g = TransitionGraph::learn(Behaviour::Walk, Behaviour::Run, e, &rs).unwrap();
        let v = fit(&g, a, b);
        prop_assert_eq!(v.len(), g.steps());
        prop_assert!(v.iter().all(|x| x.is_finite() && *x >= 0.0));
        if v.len() >= 2 {
            prop_assert!((v[0] - a).abs() < 1e-12);
            prop_assert!((v[v.len() - 1] - b).abs() < 1e-12);
        }
        // Fitting to the graph's own ends changes nothing.
        let m = g.means();
        let same = fit(&g, m[0], m[m.len() - 1]);
        for (x, y) in same.iter().zip(&m) {
            prop_assert!((x - y).abs() < 1e-12);
        }
    }

    #[test]
    fn outside_the_windows_a_profile_is_the_behaviours_own_speed(
        runs in prop::collection::vec((0usize..3, 1usize..7), 1..6),
        steps in 2usize..6,
    ) {
        let kinds = [Behaviour::Walk, Behaviour::Run, Behaviour::Jump];
        let own = |b: Behaviour| -> Result<f64, TransitionError> {
            Ok(match b {
                Behaviour::Walk => 1.2,
                Behaviour::Run => 3.2,
                _ => 0.4,
            })
        };
        let mut labels = Vec::new();
        for (k, n) in runs {
            labels.extend(std::iter::repeat_n(kinds[k], n));
        }
        let model = LinearRamp::new(steps).unwrap();
        let v = speed_profile(&model, &labels, &own).unwrap();
        prop_assert_eq!(v.len(), labels.len());
        // A step farther than the ramp from every change keeps its speed.
        let changes: Vec<usize> = (1..labels.len()).filter(|&i| labels[i] != labels[i - 1]).collect();
        for (i, (&b, &x)) in labels.iter().zip(&v).enumerate() {
            let far = changes.iter().all(|&c| i + steps / 2 < c || i >= c + steps);
            if far {
                prop_assert_eq!(x, own(b).unwrap());
            }
            let lo = own(Behaviour::Jump).unwrap();
            let hi = own(Behaviour::Run).unwrap();
            prop_assert!(x >= lo && x <= hi);
        }
        // A single change: monotone across the window.
        if changes.len() == 1 {
            let c = changes[0];
            let p = model.plan(labels[c - 1], 0.0, labels[c], 1.0).unwrap();
            let lo = c.saturating_sub(p.onset);
            let hi = (c + steps - p.onset).min(labels.len());
            let w = &v[lo..hi];
            let up = w.windows(2).all(|s| s[1] >= s[0]);
            let down = w.windows(2).all(|s| s[1] <= s[0]);
            prop_assert!(up || down, "{:?}", w);
        }
    }
}
