//! A caller's own stages in place of the composer's ([`Stages`]).

use blend::BlendSolver;
use footskate_ik::FootskateCleaner;
use patterns::BehaviourClassifier;
use transitions::TransitionModel;

/// Stages a caller puts in place of the composer's own, to run one of
/// their own through the whole pipeline without touching the others (each
/// `None`: the composer's). The composer checks what a swapped-in stage
/// returns before using it — one label per footprint, blended steps and a
/// cleaned clip on the database skeleton with finite values and the frames
/// the pipeline expects — and reports a stage that breaks that as a
/// [`ComposeError::Stage`](super::ComposeError::Stage) naming it (and the footprint), never a panic.
/// Stages are `Sync`, so a job can be shared by threads.
///
/// ```no_run
/// use blend::{BlendError, BlendSolver, LocalTarget, MousasSolver, Pool, Selection, Tolerance};
/// use composer::compose::{ComposeJob, Composer, Stages};
/// use composer::database::Database;
/// use step_db::footprint::FootprintFile;
///
/// /// The paper's solver under another name (a researcher's own would
/// /// choose its examples and weights here).
/// struct Mine(MousasSolver);
///
/// impl BlendSolver for Mine {
///     fn name(&self) -> &str {
///         "mine"
///     }
///     fn tolerance(&self) -> Tolerance {
///         self.0.tolerance()
///     }
///     fn select(&self, target: &LocalTarget, pool: &Pool<'_>) -> Result<Selection, BlendError> {
///         self.0.select(target, pool)
///     }
/// }
///
/// # fn main() -> Result<(), Box<dyn std::error::Error>> {
/// let composer = Composer::new(Database::load("out/cmu-deepmimic.stepdb".as_ref())?)?;
/// let path = FootprintFile::read("examples/walk-run-walk.json".as_ref())?;
/// let mine = Mine(MousasSolver::default());
/// let mut job = ComposeJob::new(&path.footprints, &composer);
/// job.stages = Stages {
///     solver: Some(&mine),
///     ..Stages::default()
/// };
/// let composition = job.run()?;
/// assert_eq!(composition.report.solver, "mine");
/// # Ok(())
/// # }
/// ```
#[derive(Clone, Copy, Default)]
pub struct Stages<'a> {
    /// Recognition: one behaviour per footprint of the corrected sequence.
    /// Default: `patterns::PaperClassifier` with the composer's look-ahead.
    pub classifier: Option<&'a (dyn BehaviourClassifier + Sync)>,
    /// Transition planning between behaviours. Default: the database's
    /// transition graphs. Each behaviour's typical speed, which the plan
    /// starts from, is the database's either way.
    pub transitions: Option<&'a (dyn TransitionModel + Sync)>,
    /// Extraction and blending of each step. Default: the solver that
    /// [`BlendingOptions::solver`](super::BlendingOptions::solver) names (which is then not used). The
    /// report's `solver` is this one's [`BlendSolver::name`].
    pub solver: Option<&'a (dyn BlendSolver + Sync)>,
    /// Footskate cleanup. Default: `footskate_ik::KovarCleaner` with
    /// [`CleanupOptions::footskate`](super::CleanupOptions::footskate) (which is then not used). The
    /// placement check after it measures what the stage did, as for the
    /// default.
    pub cleaner: Option<&'a (dyn FootskateCleaner + Sync)>,
}

impl std::fmt::Debug for Stages<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let own = |set: bool| if set { "swapped in" } else { "default" };
        f.debug_struct("Stages")
            .field("classifier", &own(self.classifier.is_some()))
            .field("transitions", &own(self.transitions.is_some()))
            .field("solver", &self.solver.map_or("default", |s| s.name()))
            .field("cleaner", &own(self.cleaner.is_some()))
            .finish()
    }
}
