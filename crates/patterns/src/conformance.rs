//! The properties every [`BehaviourClassifier`] must have, as plain
//! functions that return `Err(message)` on a violation (the shape of
//! `blend::conformance`). `tests/classifier_properties.rs` runs them
//! through one macro against every classifier configuration of this crate
//! on the real footprints of the shared captures; a new classifier gets the
//! same checks by adding one line there, or by calling these from its own
//! tests.
//!
//! - [`labels_every_footprint`]: one classification per footprint, with a
//!   confidence in 0..=1.
//! - [`is_deterministic`]: the same footprints give the same labels.
//! - [`invariant_under_rigid_motion`]: moving, turning (about the vertical)
//!   and mirroring the whole sequence changes no label, confidence (1e-9)
//!   or reachability (mirroring swaps the take-off and landing feet). The
//!   tests move sequences by up to 5 km, and real footprints sit exactly on
//!   the limits learned from them: a classifier should compare with its
//!   limits with a tolerance, as `PaperClassifier` does
//!   (`LIMIT_TOLERANCE_M`), or the rounding of a far-moved footprint can
//!   flip a label.
//! - [`follows_hints`]: a footprint with a `behaviour` hint gets that
//!   label, with confidence 1; an unknown hint is an error naming the
//!   footprint.
//!
//! Footprints a user places also reach the classifier after correction
//! ([`crate::correct`]), so these are checked on sequences as given; the
//! composer corrects first.

use crate::classify::{BehaviourClassifier, Classification, ClassifyError};
use crate::learn::Patterns;
use step_db::footprint::Footprint;
use step_db::steps::{Feet, StepLabel};

fn classify(
    c: &dyn BehaviourClassifier,
    f: &[Footprint],
    p: &Patterns,
) -> Result<Vec<Classification>, String> {
    c.classify(f, p).map_err(|e| e.to_string())
}

/// One classification per footprint; every confidence finite and in 0..=1.
pub fn labels_every_footprint(
    c: &dyn BehaviourClassifier,
    f: &[Footprint],
    p: &Patterns,
) -> Result<Vec<Classification>, String> {
    let labels = classify(c, f, p)?;
    if labels.len() != f.len() {
        return Err(format!(
            "{} labels for {} footprints",
            labels.len(),
            f.len()
        ));
    }
    if let Some((i, l)) = labels
        .iter()
        .enumerate()
        .find(|(_, l)| !(0.0..=1.0).contains(&l.confidence))
    {
        return Err(format!("footprint {i}: confidence {}", l.confidence));
    }
    Ok(labels)
}

/// Two runs on the same footprints give equal classifications.
pub fn is_deterministic(
    c: &dyn BehaviourClassifier,
    f: &[Footprint],
    p: &Patterns,
) -> Result<(), String> {
    let (a, b) = (classify(c, f, p)?, classify(c, f, p)?);
    match a.iter().zip(&b).position(|(x, y)| x != y) {
        Some(i) => Err(format!("footprint {i}: {} then {}", a[i].label, b[i].label)),
        None if a.len() != b.len() => Err(format!("{} labels then {}", a.len(), b.len())),
        None => Ok(()),
    }
}

/// A motion of the whole sequence: mirrored in x (left and right swapped)
/// if `mirror`, then turned by `angle_deg` about +Y and moved by
/// `translation` (metres).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigidMotion {
    /// Mirror in x first (negating headings and swapping the feet).
    pub mirror: bool,
    /// Turn about +Y, degrees (a heading `h` becomes `h + angle_deg`).
    pub angle_deg: f64,
    /// Then move by this, metres.
    pub translation: [f64; 3],
}

impl RigidMotion {
    /// `f` moved.
    pub fn apply(&self, f: &Footprint) -> Footprint {
        let mut out = f.clone();
        let [mut x, y, z] = f.position;
        let mut h = f.heading_deg;
        if self.mirror {
            x = -x;
            h = -h;
            out.foot = f.foot.other();
        }
        // A heading h turned by a about +Y: forward (sin h, 0, cos h)
        // becomes (sin(h + a), 0, cos(h + a)).
        let (s, c) = self.angle_deg.to_radians().sin_cos();
        let (rx, rz) = (c * x + s * z, -s * x + c * z);
        out.position = [
            rx + self.translation[0],
            y + self.translation[1],
            rz + self.translation[2],
        ];
        out.heading_deg = h + self.angle_deg;
        out
    }
}

fn mirrored(f: Option<Feet>, mirror: bool) -> Option<Feet> {
    if mirror { f.map(Feet::mirrored) } else { f }
}

/// The sequence moved by `t` gets the same labels, confidences (within
/// 1e-9) and reachability, with the take-off and landing feet swapped when
/// `t` mirrors.
pub fn invariant_under_rigid_motion(
    c: &dyn BehaviourClassifier,
    f: &[Footprint],
    p: &Patterns,
    t: RigidMotion,
) -> Result<(), String> {
    let base = classify(c, f, p)?;
    let moved: Vec<Footprint> = f.iter().map(|x| t.apply(x)).collect();
    let got = classify(c, &moved, p)?;
    same_after(t, &base, &got, 1e-9)
}

/// `got` (the classification of a sequence moved by `t`) equals `base`
/// (the sequence's own) as [`invariant_under_rigid_motion`] requires, with
/// confidences within `confidence_tol`.
pub fn same_after(
    t: RigidMotion,
    base: &[Classification],
    got: &[Classification],
    confidence_tol: f64,
) -> Result<(), String> {
    if got.len() != base.len() {
        return Err(format!("{} labels, {} after {t:?}", base.len(), got.len()));
    }
    for (i, (a, b)) in base.iter().zip(got).enumerate() {
        let same = a.label == b.label
            && mirrored(a.takeoff, t.mirror) == b.takeoff
            && mirrored(a.landing, t.mirror) == b.landing
            && a.unreachable == b.unreachable
            && (a.confidence - b.confidence).abs() <= confidence_tol;
        if !same {
            return Err(format!(
                "footprint {i}: {} ({}) became {} ({}) after {t:?}",
                a.label, a.reason, b.label, b.reason
            ));
        }
    }
    Ok(())
}

/// With `label`'s name as a hint on every `every`-th footprint (from the
/// third, the first that ends a step), those footprints are labelled
/// `label` with confidence 1; a hint no label has is an error that names
/// its footprint.
pub fn follows_hints(
    c: &dyn BehaviourClassifier,
    f: &[Footprint],
    p: &Patterns,
    label: StepLabel,
    every: usize,
) -> Result<(), String> {
    let every = every.max(1);
    let hinted = |i: usize| i >= 2 && (i - 2).is_multiple_of(every);
    let with: Vec<Footprint> = f
        .iter()
        .enumerate()
        .map(|(i, x)| {
            let mut y = x.clone();
            if hinted(i) {
                y.behaviour = Some(label.name().to_owned());
            }
            y
        })
        .collect();
    let got = labels_every_footprint(c, &with, p)?;
    for (i, g) in got.iter().enumerate() {
        if hinted(i) && (g.label != label || g.confidence != 1.0) {
            return Err(format!(
                "footprint {i}: hint `{}` gave {} with confidence {}",
                label.name(),
                g.label,
                g.confidence
            ));
        }
    }
    if f.len() > 2 {
        let i = 2;
        let mut bad = f.to_vec();
        bad[i].behaviour = Some("moonwalk".into());
        match c.classify(&bad, p) {
            Ok(_) => return Err(format!("footprint {i}: the hint `moonwalk` was accepted")),
            Err(ClassifyError::UnknownHint { index, .. }) if index == i => {}
            Err(e) => {
                return Err(format!(
                    "the unknown hint on footprint {i} gave another error: {e}"
                ));
            }
        }
    }
    Ok(())
}
