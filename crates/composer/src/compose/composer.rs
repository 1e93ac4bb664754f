//! A database made ready for composing ([`Composer`]) and recognition's
//! look-ahead length ([`lookahead`]).

use super::error::ComposeError;
use super::standing::{self, Standing};
use crate::database::Database;
use crate::joins::{ROUGH_JOIN_RATIO, smooth_join_candidates};
use blend::CandidateSet;
use transitions::Behaviour;

/// How many following steps recognition's look-ahead examines: the number
/// of steps of the learned walk → run transition graph (Section 5), four
/// (the paper's) without one. `stepwise classify`, `serve` and the
/// composer all use this, so a dry run recognises what composing does.
pub fn lookahead(transitions: &transitions::TransitionGraphs) -> usize {
    transitions
        .learned(Behaviour::Walk, Behaviour::Run)
        .map_or(4, |g| g.points.len().max(1))
}

/// A database made ready for composing (built once, used by many jobs):
/// its candidate set is drawn from its own steps, and its standing pose
/// and look-ahead from that set and its transition graphs.
pub struct Composer {
    pub(super) database: Database,
    pub(super) candidates: CandidateSet,
    pub(super) standing: Standing,
    pub(super) lookahead: usize,
}

impl Composer {
    /// The database bundle this composer was prepared from.
    pub fn database(&self) -> &Database {
        &self.database
    }

    /// The candidate set of the blend stage (steps of [`Composer::database`]).
    pub fn candidates(&self) -> &CandidateSet {
        &self.candidates
    }

    /// The standing pose that paths start and end with, found in
    /// [`Composer::candidates`].
    pub fn standing(&self) -> &Standing {
        &self.standing
    }

    /// Steps recognition's look-ahead examines ([`lookahead`] of the
    /// database's transition graphs).
    pub fn lookahead(&self) -> usize {
        self.lookahead
    }

    /// Prepares `database`: candidate set (without the steps that are
    /// rough at their joins, [`smooth_join_candidates`] at
    /// [`ROUGH_JOIN_RATIO`]), standing pose, look-ahead.
    pub fn new(database: Database) -> Result<Composer, ComposeError> {
        let all =
            CandidateSet::from_database(&database.steps).map_err(|e| ComposeError::Stage {
                stage: "database",
                message: format!("`{}`: {e}", database.steps.set),
            })?;
        let candidates = smooth_join_candidates(&all, &database.steps, ROUGH_JOIN_RATIO);
        Composer::with_candidates(database, candidates)
    }

    /// Prepares `database` with a candidate set of the caller's, which must
    /// be drawn from its steps (e.g. filtered; not checked).
    pub fn with_candidates(
        database: Database,
        candidates: CandidateSet,
    ) -> Result<Composer, ComposeError> {
        let standing = standing::find(&candidates).ok_or_else(|| ComposeError::Stage {
            stage: "database",
            message: format!(
                "`{}` has no step in which the character stands on both feet for 0.2 s; a standing pose is needed to start and end",
                database.steps.set
            ),
        })?;
        let lookahead = lookahead(&database.transitions);
        Ok(Composer {
            database,
            candidates,
            standing,
            lookahead,
        })
    }
}
