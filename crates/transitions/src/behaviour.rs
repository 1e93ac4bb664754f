//! The coarse behaviours of the paper's Table 1 and the characteristic
//! speed extreme of each transition between them.
//!
//! The step database labels steps finely ([`StepLabel`]); transitions are
//! about gaits, so they use the paper's behaviours (walking, running,
//! jumping, stair stepping) plus standing and leaping:
//!
//! | [`Behaviour`] | step labels |
//! |---|---|
//! | `stand` | `stand` |
//! | `walk` | `walk`, `walk-turn`, `walk-back`, `side-step` |
//! | `run` | `run`, `run-turn` |
//! | `jump` | `jump-two-feet`, `jump-one-foot`, `jump-land-one-foot`, `hop` |
//! | `leap` | `leap` |
//! | `stairs` | `stair-up`, `stair-down` |
//!
//! Side steps and backward walks are walking gaits in another direction;
//! only the root speed matters here. A leap (one foot takes off, the other
//! lands after a long flight) is kept apart from the other jumps because the
//! shared data has separate run → jump and run → leap clips; it takes the
//! jumping column of Table 1.

use serde::{Deserialize, Serialize};
use step_db::steps::{Family, StepLabel};

/// A behaviour as the transition stage sees it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Behaviour {
    /// Standing: steps in place.
    Stand,
    /// Walking, sideways and backward walking included.
    Walk,
    /// Running.
    Run,
    /// The jumps and the hop.
    Jump,
    /// The leap.
    Leap,
    /// Stair steps, up or down.
    Stairs,
}

impl Behaviour {
    /// Every behaviour, in display order.
    pub const ALL: [Behaviour; 6] = [
        Behaviour::Stand,
        Behaviour::Walk,
        Behaviour::Run,
        Behaviour::Jump,
        Behaviour::Leap,
        Behaviour::Stairs,
    ];

    /// The coarse behaviour of a step label (the table above).
    /// Its label's [`Family`], except that the leap is a behaviour of its
    /// own (its speed is a run's, not a jump's).
    pub fn of_label(label: StepLabel) -> Behaviour {
        match label.family() {
            Family::Standing => Behaviour::Stand,
            Family::Walking => Behaviour::Walk,
            Family::Running => Behaviour::Run,
            Family::Jumping if label == StepLabel::Leap => Behaviour::Leap,
            Family::Jumping => Behaviour::Jump,
            Family::Stairs => Behaviour::Stairs,
        }
    }

    /// The lower-case name (as in files and on the command line).
    pub fn name(self) -> &'static str {
        match self {
            Behaviour::Stand => "stand",
            Behaviour::Walk => "walk",
            Behaviour::Run => "run",
            Behaviour::Jump => "jump",
            Behaviour::Leap => "leap",
            Behaviour::Stairs => "stairs",
        }
    }

    /// True for the airborne behaviours.
    pub fn is_jump(self) -> bool {
        matches!(self, Behaviour::Jump | Behaviour::Leap)
    }
}

impl std::fmt::Display for Behaviour {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Behaviour {
    type Err = crate::TransitionError;

    /// A behaviour name, or any step label name (`walk-turn` → walk).
    fn from_str(s: &str) -> Result<Behaviour, Self::Err> {
        let t = s.trim().to_ascii_lowercase();
        if let Some(b) = Behaviour::ALL.into_iter().find(|b| b.name() == t) {
            return Ok(b);
        }
        if let Some(l) = StepLabel::ALL.into_iter().find(|l| l.name() == t) {
            return Ok(Behaviour::of_label(l));
        }
        Err(crate::TransitionError::UnknownBehaviour(s.to_owned()))
    }
}

/// Which extreme of the root speed marks the characteristic step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Extreme {
    /// The step of the highest root speed.
    Max,
    /// The step of the lowest root speed.
    Min,
}

impl Extreme {
    /// The other extreme.
    pub(crate) fn opposite(self) -> Extreme {
        match self {
            Extreme::Max => Extreme::Min,
            Extreme::Min => Extreme::Max,
        }
    }

    /// The lower-case name (as in files): `max` or `min`.
    pub fn name(self) -> &'static str {
        match self {
            Extreme::Max => "max",
            Extreme::Min => "min",
        }
    }
}

/// Rank in the forward direction of Table 1: from the slower gaits
/// (stand < walk < run) to the others.
fn gait_rank(b: Behaviour) -> Option<u8> {
    match b {
        Behaviour::Stand => Some(0),
        Behaviour::Walk => Some(1),
        Behaviour::Run => Some(2),
        Behaviour::Jump | Behaviour::Leap | Behaviour::Stairs => None,
    }
}

/// The extreme of a forward transition: one of Table 1's columns.
fn column(to: Behaviour) -> Extreme {
    match to {
        Behaviour::Stairs => Extreme::Min,
        // Run, jump, leap; and walk when coming from standing.
        _ => Extreme::Max,
    }
}

/// The discrete velocity characteristic of a transition (Table 1, extended).
///
/// - **Forward** transitions start at a gait (stand < walk < run) and go to
///   a faster gait or to a jump, leap or stairs: Table 1's columns, `max`
///   into run, jump, leap (and walk from standing), `min` into stairs. This
///   is exactly Table 1 for walk → run, jump, stairs and run → jump, stairs.
/// - **Inverse** transitions (the reverse of a forward one: run → walk,
///   jump → run, stairs → walk, …) take the *opposite* extreme: the target
///   of run → walk is reached where the speed bottoms out, as the target of
///   walk → run is reached where it peaks. (The paper only uses reversed
///   graphs for them; when the data has them, this aligns them at the step
///   that characterises their own target.)
/// - Between jump, leap and stairs: the target's column (`max` into jump or
///   leap, `min` into stairs).
///
/// `from == to` is no transition; it gets `max` (never used).
pub(crate) fn characteristic(from: Behaviour, to: Behaviour) -> Extreme {
    match (gait_rank(from), gait_rank(to)) {
        // Gait to a faster gait, or to jump/leap/stairs.
        (Some(a), Some(b)) if b > a => column(to),
        (Some(_), None) => column(to),
        // Gait to a slower gait, or jump/leap/stairs to a gait: inverse.
        (Some(a), Some(b)) if b < a => column(from).opposite(),
        (None, Some(_)) => column(from).opposite(),
        // Among jump, leap, stairs (and from == to).
        _ => column(to),
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used)] // test code
    use super::*;
    use Behaviour::*;

    #[test]
    fn table_1_is_reproduced() {
        assert_eq!(characteristic(Walk, Run), Extreme::Max);
        assert_eq!(characteristic(Walk, Jump), Extreme::Max);
        assert_eq!(characteristic(Walk, Stairs), Extreme::Min);
        assert_eq!(characteristic(Run, Jump), Extreme::Max);
        assert_eq!(characteristic(Run, Stairs), Extreme::Min);
    }

    #[test]
    fn inverses_take_the_opposite_extreme() {
        for (a, b) in [
            (Walk, Run),
            (Walk, Jump),
            (Walk, Stairs),
            (Run, Jump),
            (Run, Stairs),
            (Run, Leap),
            (Stand, Walk),
            (Stand, Run),
        ] {
            assert_eq!(
                characteristic(b, a),
                characteristic(a, b).opposite(),
                "{a} → {b}"
            );
        }
    }

    #[test]
    fn labels_map_to_behaviours_and_names_parse() {
        for l in StepLabel::ALL {
            let b = Behaviour::of_label(l);
            assert_eq!(l.name().parse::<Behaviour>().unwrap(), b);
            assert_eq!(l.is_jump(), b.is_jump(), "{l}");
        }
        for b in Behaviour::ALL {
            assert_eq!(b.name().parse::<Behaviour>().unwrap(), b);
        }
        assert_eq!(" Run ".parse::<Behaviour>().unwrap(), Run);
        let e = "skip".parse::<Behaviour>().unwrap_err();
        assert!(e.to_string().contains("unknown behaviour `skip`"), "{e}");
    }
}
