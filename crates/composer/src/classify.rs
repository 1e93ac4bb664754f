//! The dry run of recognition as data: correction (or the strict check)
//! then classification of a footprint list, one row per footprint of the
//! corrected sequence (`stepwise classify --json` prints it, `stepwise
//! serve` answers `POST /api/classify` with it).

use mocap_io::Side;
use patterns::classify::ClassifyError;
use patterns::correct::{Corrected, CorrectionError, CorrectionMode, correct};
use patterns::{BehaviourClassifier, Classification, PaperClassifier, Patterns};
use serde::Serialize;
use step_db::footprint::Footprint;

/// One footprint of the corrected sequence.
#[derive(Debug, Clone, Serialize)]
pub struct Row {
    /// Index in the corrected sequence.
    pub index: usize,
    /// Its foot.
    pub foot: Side,
    /// The recognised behaviour's name.
    pub behaviour: &'static str,
    /// The classifier's confidence.
    pub confidence: f64,
    /// Why the classifier chose it.
    pub reason: String,
    /// The input position of a footprint the correction moved.
    pub corrected_from: Option<[f64; 3]>,
    /// Its position (metres).
    pub position: [f64; 3],
}

/// A footprint the correction inserted.
#[derive(Debug, Clone, Serialize)]
pub struct Inserted {
    /// Index in the corrected sequence.
    pub index: usize,
    /// Its foot.
    pub foot: Side,
    /// Its position (metres).
    pub position: [f64; 3],
}

/// Rows of the corrected sequence and the inserted footprints.
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    /// One row per footprint of the corrected sequence, in order.
    pub footprints: Vec<Row>,
    /// The footprints the correction inserted, in order.
    pub inserted: Vec<Inserted>,
}

/// Why a list cannot be classified.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Error {
    #[error(transparent)]
    /// Correction failed (or, strict, found an unreachable footprint).
    Correction(#[from] CorrectionError),
    #[error(transparent)]
    /// Classification failed (e.g. an unknown behaviour hint).
    Classify(#[from] ClassifyError),
}

impl Error {
    /// The input footprint the error is about, when there is one.
    pub fn footprint(&self, corrected: Option<&Corrected>) -> Option<usize> {
        match self {
            Error::Correction(e) => match e {
                CorrectionError::TooFew(_) => None,
                CorrectionError::NotFinite { index, .. }
                | CorrectionError::Unreachable { index, .. }
                | CorrectionError::CannotCorrect { index, .. }
                | CorrectionError::TooManyInsertions { index } => Some(*index),
                CorrectionError::SamePlace { b, .. } => Some(*b),
            },
            // Indices of the corrected sequence.
            Error::Classify(ClassifyError::UnknownHint { index, .. }) => {
                corrected.and_then(|c| c.origin.get(*index).copied().flatten())
            }
        }
    }
}

/// A corrected, classified sequence.
#[derive(Debug, Clone)]
pub struct Classified {
    /// The corrected sequence and where each footprint came from.
    pub corrected: Corrected,
    /// One classification per corrected footprint.
    pub labels: Vec<Classification>,
    /// The same as rows.
    pub report: Report,
}

/// Why a list cannot be classified, and the input footprint it is about.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{error}")]
pub struct Failure {
    /// The error.
    pub error: Error,
    /// The input footprint it is about ([`Error::footprint`]), when there is one.
    pub footprint: Option<usize>,
}

/// Corrects (or checks, in `Strict` mode) and classifies `footprints`
/// with the paper's rules looking `lookahead` steps ahead
/// ([`crate::compose::lookahead`] of the database's transition graphs).
pub fn classify(
    footprints: &[Footprint],
    patterns: &Patterns,
    mode: CorrectionMode,
    lookahead: usize,
) -> Result<Classified, Failure> {
    let fail = |error: Error, corrected: Option<&Corrected>| Failure {
        footprint: error.footprint(corrected),
        error,
    };
    let corrected = correct(footprints, patterns, mode).map_err(|e| fail(e.into(), None))?;
    let labels = PaperClassifier { lookahead }
        .classify(&corrected.footprints, patterns)
        .map_err(|e| fail(e.into(), Some(&corrected)))?;
    let report = report(footprints, &corrected, &labels);
    Ok(Classified {
        corrected,
        labels,
        report,
    })
}

/// [`classify`] of the footprints of a character whose legs are `scale`
/// times the database's ([`crate::character::Character::scale_for`]): the
/// footprints are classified at the database's proportions (divided by
/// `scale`), as `ComposeJob::character` composes them, and every position
/// of the answer is the character's again.
pub fn classify_scaled(
    footprints: &[Footprint],
    patterns: &Patterns,
    mode: CorrectionMode,
    lookahead: usize,
    scale: f64,
) -> Result<Classified, Failure> {
    let scaled: Vec<Footprint> = footprints
        .iter()
        .map(|f| Footprint {
            position: f.position.map(|x| x / scale),
            ..f.clone()
        })
        .collect();
    let mut c = classify(&scaled, patterns, mode, lookahead)?;
    for (f, origin) in c.corrected.footprints.iter_mut().zip(&c.corrected.origin) {
        // A footprint the correction left where it was gets its input
        // position back exactly (× scale ÷ scale may differ in the last bit).
        f.position = match origin {
            Some(o) if scaled.get(*o).is_some_and(|s| s.position == f.position) => {
                footprints[*o].position
            }
            _ => f.position.map(|x| x * scale),
        };
    }
    c.corrected.corrections = crate::character::scale_corrections(&c.corrected.corrections, scale);
    c.report = report(footprints, &c.corrected, &c.labels);
    Ok(c)
}

/// The rows of a corrected, classified sequence.
pub(crate) fn report(
    input: &[Footprint],
    corrected: &Corrected,
    labels: &[Classification],
) -> Report {
    let mut footprints = Vec::with_capacity(labels.len());
    let mut inserted = Vec::new();
    for (index, (fp, c)) in corrected.footprints.iter().zip(labels).enumerate() {
        let origin = corrected.origin.get(index).copied().flatten();
        let corrected_from = origin
            .and_then(|o| input.get(o))
            .map(|orig| orig.position)
            .filter(|&p| p != fp.position);
        if origin.is_none() {
            inserted.push(Inserted {
                index,
                foot: fp.foot,
                position: fp.position,
            });
        }
        footprints.push(Row {
            index,
            foot: fp.foot,
            behaviour: c.label.name(),
            confidence: c.confidence,
            reason: c.reason.clone(),
            corrected_from,
            position: fp.position,
        });
    }
    Report {
        footprints,
        inserted,
    }
}
