//! Why a composition failed ([`ComposeError`]).

use blend::BlendError;
use mocap_io::Side;
use patterns::correct::CorrectionError;

/// Why a composition failed. Footprint indices are of the input file,
/// except where `corrected` says they are of the corrected sequence.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ComposeError {
    #[error("{}{message}", index.map(|i| format!("footprint {i}: ")).unwrap_or_default())]
    /// The footprint list itself is unusable (fewer than two, or the first
    /// two not one of each foot).
    Footprints {
        /// The footprint it is about (input index), when there is one.
        index: Option<usize>,
        /// What is wrong.
        message: String,
    },
    #[error(transparent)]
    /// The correction stage failed (or, strict, found an unreachable footprint).
    Correction(#[from] CorrectionError),
    #[error("step to footprint {index} (corrected sequence): {source}")]
    /// The blend job of the step onto footprint `index` (corrected sequence) failed.
    Blend {
        /// The footprint the step lands on (corrected sequence).
        index: usize,
        /// Why the job failed.
        source: BlendError,
    },
    /// A footprint its foot is not put on (strict mode; otherwise the
    /// same sentence is a report note).
    #[error("{}", unreached_message(*index, "", *foot, *distance_m, *blend_miss_m, *tolerance_m))]
    Unreached {
        /// The footprint (corrected sequence).
        index: usize,
        /// Its foot.
        foot: Side,
        /// The largest horizontal distance of its planted ankle from it
        /// (m); `None`: the foot never stands on it.
        distance_m: Option<f64>,
        /// How far the blended step onto it lands off it (before the
        /// landing warp and the cleanup), when by more than the tolerance.
        blend_miss_m: Option<f64>,
        /// The placement tolerance it is beyond (m).
        tolerance_m: f64,
    },
    #[error("{stage}: {message}")]
    /// A stage failed or broke its contract (a swapped-in stage's output
    /// that does not fit, a database without a standing pose, …).
    Stage {
        /// Which stage (`"database"`, `"recognition"`, `"blend"`, `"footskate cleanup"`, …).
        stage: &'static str,
        /// What went wrong, naming the footprint where there is one.
        message: String,
    },
}

/// The sentence of [`ComposeError::Unreached`] and of its report note;
/// `origin` says where a footprint of the corrected sequence came from
/// (", input 5", ", inserted by correction"; empty when it is the input's).
pub(crate) fn unreached_message(
    index: usize,
    origin: &str,
    foot: Side,
    distance_m: Option<f64>,
    blend_miss_m: Option<f64>,
    tolerance_m: f64,
) -> String {
    let what = format!(
        "footprint {index} ({} foot{origin}) cannot be reached",
        foot.name()
    );
    let Some(d) = distance_m else {
        return format!("{what}: the foot never stands on it in the composed motion");
    };
    let blend = blend_miss_m
        .map(|m| format!("; the blended step onto it lands {m:.2} m off"))
        .unwrap_or_default();
    format!(
        "{what}: while planted, its ankle stays up to {:.1} cm from it (tolerance {:.1} cm), beyond the leg's reach from where the body is (a stride, jump or height change longer than the database's steps, or both feet planted farther apart than the legs span){blend}",
        d * 100.0,
        tolerance_m * 100.0
    )
}
