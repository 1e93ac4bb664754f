//! [`TransitionGraphs`]: everything learned from one step database, the
//! default [`TransitionModel`], and its summary.
//!
//! **Which graph answers a pair** (`from → to`, in this order):
//!
//! 1. the graph learned from recordings of `from → to`;
//! 2. the learned graph of `to → from`, reversed (the paper's rule for
//!    inverse transitions);
//! 3. no data: with `Δ` the **step rate**, the largest change of mean
//!    speed between two consecutive steps of any learned graph (the most
//!    the data says one step changes the speed), and `k = ⌈|u_to −
//!    u_from| / Δ⌉`: if `k ≤ 1` the speeds are similar and the behaviour
//!    changes directly (the paper: behaviours with related speeds transit
//!    correctly without a graph), a 2-step plan `[u_from | u_to]`;
//!    otherwise a linear ramp of `k + 1` steps (one per change of at most
//!    `Δ`, plus the origin's last step), the behaviour changing half way.
//!    When no graph is learned, `Δ` is the largest speed change between
//!    consecutive steps of a bout in the data.
//!
//! The summary decides 3. with the behaviours' typical speeds; the model
//! decides it with the speeds it is given. When both directions of a pair
//! are learned, the summary shows the learned inverse beside the reversed
//! graph. Why 1. before 2.: `docs/decisions/transitions-learned-graphs.md`.
//!
//! **Typical speed** of a behaviour: the median root speed of its original
//! steps (enclosing steps left out), with the mean, sample standard
//! deviation and count beside it.

use crate::TransitionError;
use crate::behaviour::{Behaviour, characteristic};
use crate::graph::{Provenance, TransitionGraph};
use crate::identify::{self, ExcludedStep, Recording};
use crate::model::{
    MAX_RAMP_STEPS, PlanKind, TransitionModel, TransitionPlan, check_speed, fit, ramp,
};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use step_db::db::StepDatabase;

/// Version of the [`TransitionGraphs`] layout; bump on any change to it.
pub const FORMAT_VERSION: u32 = 1;

/// Root speeds of one behaviour's steps.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpeedStats {
    /// Number of steps (≥ 1).
    pub count: usize,
    /// Median root speed, m/s.
    pub median: f64,
    /// Mean root speed, m/s.
    pub mean: f64,
    /// Sample standard deviation, m/s (`None` for one step).
    pub sd: Option<f64>,
    /// Lowest root speed, m/s.
    pub min: f64,
    /// Highest root speed, m/s.
    pub max: f64,
}

impl SpeedStats {
    /// Statistics of finite speeds; `None` when there are none.
    pub(crate) fn of(values: &[f64]) -> Option<SpeedStats> {
        if values.is_empty() || values.iter().any(|v| !v.is_finite()) {
            return None;
        }
        let mut v = values.to_vec();
        v.sort_by(f64::total_cmp);
        let n = v.len();
        let median = if n % 2 == 1 {
            v[n / 2]
        } else {
            (v[n / 2 - 1] + v[n / 2]) / 2.0
        };
        let mean = v.iter().sum::<f64>() / n as f64;
        let sd = (n > 1)
            .then(|| (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt());
        Some(SpeedStats {
            count: n,
            median,
            mean,
            sd,
            min: v[0],
            max: v[n - 1],
        })
    }
}

/// The largest per-step speed change the data shows, and where.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StepRate {
    /// m/s per step.
    pub per_step: f64,
    /// Where it was measured (human-readable).
    pub source: String,
}

/// How a pair of behaviours is answered (the summary's view).
#[derive(Debug, Clone, PartialEq)]
pub enum PairStatus {
    /// A graph learned from recordings of the pair.
    Learned {
        /// Number of recordings in the graph.
        recordings: usize,
        /// Number of steps of the graph.
        steps: usize,
    },
    /// The learned graph of the inverse pair, reversed.
    Reversed {
        /// Number of steps of the graph.
        steps: usize,
    },
    /// Typical speeds similar: changes in one step.
    Direct,
    /// No data: a linear ramp between the typical speeds.
    Ramp {
        /// Number of steps of the ramp.
        steps: usize,
    },
    /// One of the behaviours has no steps in the data, so the fallback
    /// is decided from the speeds the composer gives.
    NeedsSpeeds {
        /// The behaviours without steps.
        missing: Vec<Behaviour>,
    },
}

/// The transition graphs of one step database, ready to be saved with it:
/// learn them right after the database is built
/// (`TransitionGraphs::learn(&db)`), store them with any serde format, and
/// call [`TransitionGraphs::validate`] after loading them (it checks
/// [`FORMAT_VERSION`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TransitionGraphs {
    /// [`FORMAT_VERSION`] of the code that learned them.
    pub format_version: u32,
    /// The skeleton set of the database.
    pub set: String,
    /// Typical root speed of every behaviour that has steps.
    pub speeds: BTreeMap<Behaviour, SpeedStats>,
    /// Every recorded transition, clips in path order.
    pub recordings: Vec<Recording>,
    /// One graph per pair with recordings, in pair order.
    pub graphs: Vec<TransitionGraph>,
    /// For the fallback of pairs without data; `None` when the data has no
    /// two consecutive steps.
    pub step_rate: Option<StepRate>,
    /// Steps left out of the step sequences.
    pub excluded: Vec<ExcludedStep>,
}

impl TransitionGraphs {
    /// Learns everything from a database (deterministic: the same database
    /// gives the same graphs).
    pub fn learn(db: &StepDatabase) -> Result<TransitionGraphs, TransitionError> {
        let (clips, excluded) = identify::clip_steps(db)?;
        let mut per_behaviour: BTreeMap<Behaviour, Vec<f64>> = BTreeMap::new();
        for c in &clips {
            for s in c.bouts.iter().flatten() {
                per_behaviour.entry(s.behaviour).or_default().push(s.speed);
            }
        }
        let speeds = per_behaviour
            .iter()
            .filter_map(|(&b, v)| SpeedStats::of(v).map(|s| (b, s)))
            .collect();
        let recordings = identify::recordings(&clips);
        let mut by_pair: BTreeMap<(Behaviour, Behaviour), Vec<Recording>> = BTreeMap::new();
        for r in &recordings {
            by_pair.entry((r.from, r.to)).or_default().push(r.clone());
        }
        let mut graphs = Vec::with_capacity(by_pair.len());
        for ((from, to), rs) in &by_pair {
            graphs.push(TransitionGraph::learn(
                *from,
                *to,
                characteristic(*from, *to),
                rs,
            )?);
        }
        let mut step_rate: Option<StepRate> = None;
        for g in &graphs {
            for (i, w) in g.points.windows(2).enumerate() {
                let d = (w[1].mean - w[0].mean).abs();
                if step_rate.as_ref().is_none_or(|r| d > r.per_step) {
                    step_rate = Some(StepRate {
                        per_step: d,
                        source: format!(
                            "largest change between consecutive mean speeds of a learned graph: {} → {}, steps {} → {}",
                            g.from,
                            g.to,
                            i + 1,
                            i + 2
                        ),
                    });
                }
            }
        }
        if step_rate.is_none() {
            for c in &clips {
                for bout in &c.bouts {
                    for w in bout.windows(2) {
                        let d = (w[1].speed - w[0].speed).abs();
                        if step_rate.as_ref().is_none_or(|r| d > r.per_step) {
                            step_rate = Some(StepRate {
                                per_step: d,
                                source: format!(
                                    "no learned graph; largest speed change between consecutive steps: {}, steps {} → {}",
                                    c.clip, w[0].id, w[1].id
                                ),
                            });
                        }
                    }
                }
            }
        }
        Ok(TransitionGraphs {
            format_version: FORMAT_VERSION,
            set: db.set.clone(),
            speeds,
            recordings,
            graphs,
            step_rate,
            excluded,
        })
    }

    /// Checks the version and the invariants a decoder cannot (call after
    /// deserialising).
    pub fn validate(&self) -> Result<(), TransitionError> {
        if self.format_version != FORMAT_VERSION {
            return Err(TransitionError::Version {
                found: self.format_version,
                expected: FORMAT_VERSION,
            });
        }
        let mut seen = std::collections::BTreeSet::new();
        for g in &self.graphs {
            g.validate()?;
            if g.provenance != Provenance::Learned || !seen.insert((g.from, g.to)) {
                return Err(TransitionError::Invalid(format!(
                    "{} → {}: stored graphs must be learned, one per pair",
                    g.from, g.to
                )));
            }
        }
        for (b, s) in &self.speeds {
            if s.count == 0 || !s.median.is_finite() || s.median < 0.0 {
                return Err(TransitionError::Invalid(format!("speeds of {b}: {s:?}")));
            }
        }
        if let Some(r) = &self.step_rate
            && (!r.per_step.is_finite() || r.per_step < 0.0)
        {
            return Err(TransitionError::Invalid(format!(
                "step rate {}",
                r.per_step
            )));
        }
        Ok(())
    }

    /// RON text.
    pub fn to_ron(&self) -> Result<String, TransitionError> {
        let config = ron::ser::PrettyConfig::new()
            .depth_limit(5)
            .struct_names(false)
            .separate_tuple_members(false);
        ron::ser::to_string_pretty(self, config).map_err(|e| TransitionError::Encode(e.to_string()))
    }

    /// Parses RON text and validates it.
    pub fn from_ron(text: &str) -> Result<TransitionGraphs, TransitionError> {
        #[derive(Deserialize)]
        struct VersionOnly {
            format_version: u32,
        }
        let v: VersionOnly =
            ron::from_str(text).map_err(|e| TransitionError::Decode(e.to_string()))?;
        if v.format_version != FORMAT_VERSION {
            return Err(TransitionError::Version {
                found: v.format_version,
                expected: FORMAT_VERSION,
            });
        }
        let g: TransitionGraphs =
            ron::from_str(text).map_err(|e| TransitionError::Decode(e.to_string()))?;
        g.validate()?;
        Ok(g)
    }

    /// The learned graph of a pair.
    pub fn learned(&self, from: Behaviour, to: Behaviour) -> Option<&TransitionGraph> {
        self.graphs.iter().find(|g| g.from == from && g.to == to)
    }

    /// The graph that answers a pair: learned, else the reversed inverse.
    pub(crate) fn graph(&self, from: Behaviour, to: Behaviour) -> Option<TransitionGraph> {
        self.learned(from, to)
            .cloned()
            .or_else(|| self.learned(to, from).map(TransitionGraph::reversed))
    }

    /// The typical (median) root speed of a behaviour's steps.
    pub fn typical_speed(&self, b: Behaviour) -> Result<f64, TransitionError> {
        self.speeds
            .get(&b)
            .map(|s| s.median)
            .ok_or(TransitionError::NoTypicalSpeed(b))
    }

    /// The plan for two speeds when the data has no graph for the pair.
    fn fallback(
        &self,
        from: Behaviour,
        a: f64,
        to: Behaviour,
        b: f64,
    ) -> Result<TransitionPlan, TransitionError> {
        let d = (b - a).abs();
        let changes = match &self.step_rate {
            _ if d == 0.0 => 1.0,
            Some(r) if r.per_step > 0.0 => (d / r.per_step).ceil(),
            _ => return Err(TransitionError::NoStepRate { from, to }),
        };
        if changes > MAX_RAMP_STEPS as f64 {
            return Err(TransitionError::RampTooLong {
                from,
                to,
                steps: changes,
            });
        }
        let changes = changes as usize;
        if changes <= 1 {
            return Ok(TransitionPlan {
                from,
                to,
                speeds: vec![a, b],
                onset: 1,
                kind: PlanKind::Direct,
            });
        }
        let n = changes + 1;
        Ok(TransitionPlan {
            from,
            to,
            speeds: ramp(a, b, n),
            onset: n / 2,
            kind: PlanKind::Ramp,
        })
    }

    /// How a pair is answered, with the behaviours' typical speeds.
    pub fn status(&self, from: Behaviour, to: Behaviour) -> Result<PairStatus, TransitionError> {
        if let Some(g) = self.learned(from, to) {
            return Ok(PairStatus::Learned {
                recordings: g.members.len(),
                steps: g.steps(),
            });
        }
        if let Some(g) = self.learned(to, from) {
            return Ok(PairStatus::Reversed { steps: g.steps() });
        }
        let missing: Vec<Behaviour> = [from, to]
            .into_iter()
            .filter(|b| !self.speeds.contains_key(b))
            .collect();
        if !missing.is_empty() {
            return Ok(PairStatus::NeedsSpeeds { missing });
        }
        let p = self.fallback(from, self.typical_speed(from)?, to, self.typical_speed(to)?)?;
        Ok(match p.kind {
            PlanKind::Direct => PairStatus::Direct,
            _ => PairStatus::Ramp { steps: p.steps() },
        })
    }

    /// The human-readable summary: typical speeds, the learned graphs,
    /// which pairs are reversed and which fall back.
    pub fn summary(&self) -> String {
        use std::fmt::Write as _;
        let mut o = String::new();
        let clips: std::collections::BTreeSet<&str> =
            self.recordings.iter().map(|r| r.clip.as_str()).collect();
        let _ = writeln!(
            o,
            "transition graphs of set {} (format {}): {} learned pairs from {} recorded transitions in {} clips",
            self.set,
            self.format_version,
            self.graphs.len(),
            self.recordings.len(),
            clips.len()
        );
        let _ = writeln!(
            o,
            "\ntypical root speed (median of the original steps), m/s:"
        );
        for b in Behaviour::ALL {
            match self.speeds.get(&b) {
                Some(s) => {
                    let _ = writeln!(
                        o,
                        "  {:<7} {:>5.2}  (mean {:.2}, sd {}, {} steps, {:.2}–{:.2})",
                        b.name(),
                        s.median,
                        s.mean,
                        s.sd.map_or("–".to_owned(), |v| format!("{v:.2}")),
                        s.count,
                        s.min,
                        s.max
                    );
                }
                None => {
                    let _ = writeln!(o, "  {:<7}    –   (no steps)", b.name());
                }
            }
        }
        let _ = writeln!(o, "\nlearned:");
        if self.graphs.is_empty() {
            let _ = writeln!(o, "  (none: no clip changes behaviour)");
        }
        for g in &self.graphs {
            let means: Vec<String> = g
                .points
                .iter()
                .map(|p| {
                    format!(
                        "{:.2}{}",
                        p.mean,
                        p.sd.map_or(String::new(), |s| format!("±{s:.2}"))
                    )
                })
                .collect();
            let counts: Vec<String> = g.points.iter().map(|p| p.count.to_string()).collect();
            let _ = writeln!(
                o,
                "  {} → {}: {} steps, mean speed {} m/s (recordings per step {}); characteristic step {} ({}), {} from step {}",
                g.from,
                g.to,
                g.steps(),
                means.join(", "),
                counts.join("/"),
                g.characteristic + 1,
                g.extreme.name(),
                g.to,
                g.onset + 1
            );
            for m in &g.members {
                let speeds: Vec<String> = m
                    .steps
                    .iter()
                    .enumerate()
                    .map(|(i, s)| {
                        let sep = if i == m.onset { "| " } else { "" };
                        let mark = if i == m.characteristic { "*" } else { "" };
                        format!("{sep}{:.2}{mark}", s.speed)
                    })
                    .collect();
                let (a, b) = (
                    m.steps.first().map_or(0, |s| s.frames.start),
                    m.steps.last().map_or(0, |s| s.frames.end),
                );
                let _ = writeln!(o, "      {} frames {a}-{b}: {}", m.clip, speeds.join(" "));
            }
        }
        let mut reversed = Vec::new();
        let mut fallback = Vec::new();
        for from in Behaviour::ALL {
            for to in Behaviour::ALL {
                if from == to {
                    continue;
                }
                match self.status(from, to) {
                    Ok(PairStatus::Learned { .. }) => {}
                    Ok(PairStatus::Reversed { steps }) => reversed.push(format!(
                        "  {from} → {to}: {steps} steps (learned {to} → {from}, reversed)"
                    )),
                    Ok(PairStatus::Direct) => fallback.push(format!(
                        "  {from} → {to}: direct (typical speeds {:.2} and {:.2} m/s differ by at most one step's change)",
                        self.speeds.get(&from).map_or(0.0, |s| s.median),
                        self.speeds.get(&to).map_or(0.0, |s| s.median)
                    )),
                    Ok(PairStatus::Ramp { steps }) => fallback.push(format!(
                        "  {from} → {to}: linear ramp over {steps} steps ({:.2} → {:.2} m/s)",
                        self.speeds.get(&from).map_or(0.0, |s| s.median),
                        self.speeds.get(&to).map_or(0.0, |s| s.median)
                    )),
                    Ok(PairStatus::NeedsSpeeds { missing }) => fallback.push(format!(
                        "  {from} → {to}: direct or ramp, from the speeds given (no {} steps in the data)",
                        missing
                            .iter()
                            .map(|b| b.name())
                            .collect::<Vec<_>>()
                            .join(" or ")
                    )),
                    Err(e) => fallback.push(format!("  {from} → {to}: {e}")),
                }
            }
        }
        let both: Vec<&TransitionGraph> = self
            .graphs
            .iter()
            .filter(|g| g.from < g.to && self.learned(g.to, g.from).is_some())
            .collect();
        if !both.is_empty() {
            let _ = writeln!(
                o,
                "\nlearned both ways (the measured inverse is used; the paper's reversed graph beside it):"
            );
            let fmt = |g: &TransitionGraph| {
                g.means()
                    .iter()
                    .map(|v| format!("{v:.2}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            };
            for g in both {
                if let Some(inv) = self.learned(g.to, g.from) {
                    let _ = writeln!(
                        o,
                        "  {} → {}: measured {} steps ({}) m/s; the reversed {} → {} graph: {} steps ({}) m/s",
                        inv.from,
                        inv.to,
                        inv.steps(),
                        fmt(inv),
                        g.from,
                        g.to,
                        g.steps(),
                        fmt(&g.reversed())
                    );
                    let _ = writeln!(
                        o,
                        "  {} → {}: measured {} steps ({}) m/s; the reversed {} → {} graph: {} steps ({}) m/s",
                        g.from,
                        g.to,
                        g.steps(),
                        fmt(g),
                        inv.from,
                        inv.to,
                        inv.steps(),
                        fmt(&inv.reversed())
                    );
                }
            }
        }
        let _ = writeln!(o, "\nreversed (inverse learned, the paper's rule):");
        if reversed.is_empty() {
            let _ = writeln!(o, "  (none)");
        }
        for l in reversed {
            let _ = writeln!(o, "{l}");
        }
        let _ = writeln!(o, "\nfall back (no example in the data):");
        match &self.step_rate {
            Some(r) => {
                let _ = writeln!(
                    o,
                    "  one step changes the speed by at most {:.2} m/s ({})",
                    r.per_step, r.source
                );
            }
            None => {
                let _ = writeln!(o, "  no per-step speed change measured");
            }
        }
        for l in fallback {
            let _ = writeln!(o, "{l}");
        }
        if !self.excluded.is_empty() {
            let _ = writeln!(o, "\nsteps left out of the sequences:");
            for e in &self.excluded {
                let _ = writeln!(
                    o,
                    "  {} step {} ({}, frames {}-{}): {}",
                    e.clip, e.id, e.label, e.frames.start, e.frames.end, e.reason
                );
            }
        }
        o
    }
}

impl TransitionModel for TransitionGraphs {
    fn plan(
        &self,
        from: Behaviour,
        from_speed: f64,
        to: Behaviour,
        to_speed: f64,
    ) -> Result<TransitionPlan, TransitionError> {
        let (a, b) = (
            check_speed("origin", from_speed)?,
            check_speed("target", to_speed)?,
        );
        if from == to {
            return Ok(TransitionPlan {
                from,
                to,
                speeds: Vec::new(),
                onset: 0,
                kind: PlanKind::Same,
            });
        }
        match self.graph(from, to) {
            Some(g) => Ok(TransitionPlan {
                from,
                to,
                speeds: fit(&g, a, b),
                onset: g.onset,
                kind: match g.provenance {
                    Provenance::Learned => PlanKind::Learned,
                    Provenance::Reversed => PlanKind::Reversed,
                },
            }),
            None => self.fallback(from, a, to, b),
        }
    }
}
