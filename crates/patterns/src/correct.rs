//! Validation and correction of footprints the database cannot reach
//! (Section 6.1).
//!
//! - **Height (Eq. 4).** When a footprint is higher above the footprint
//!   before it than the database's up limit `l` (or lower than the down
//!   limit), that earlier footprint is raised (lowered) to `f_i.y − l`; if
//!   that makes it too high above its own predecessor, the rule repeats
//!   backwards. The first footprint is where the character starts and is
//!   never moved; when the chain reaches it, the gap is *saturated* and new
//!   footprints are inserted, evenly spaced between the first two, as many as
//!   climbing the rest in steps within the limit takes (an even number, so
//!   the feet keep alternating). When those would stand on each other (a
//!   climb far steeper than any stair), the sequence cannot be corrected.
//! - **Distance (Eq. 5).** When a stride is longer than the jump limit, the
//!   excess `e` is spread over the earlier footprints: the k-th footprint
//!   (counted from the first, which stays) moves `e · k / m` along the
//!   direction of travel, where `m` is the index of the step's start, so the
//!   start moves by the whole excess and every earlier stride grows by a
//!   share. (The paper writes `|l − f(p_end)| / n_prev` per footprint; a
//!   uniform shift would move the start by only `e / n_prev`, so we read it
//!   as the cumulative distribution that makes the last stride fit.) When an
//!   earlier stride would then exceed the limit itself, or there is nothing
//!   to move, a pair of footprints is inserted before the footprint instead:
//!   the action foot halfway along its stride (on its own track), then the
//!   support foot moved on by a quarter of the stride, so the stride is
//!   halved (split 40/60 where halving would put two feet on one spot) and
//!   the feet keep alternating. After a hop (the same foot twice) the pair
//!   hops on, at a third and two thirds of the gap. Inserted footprints have
//!   no time and no hint.
//! - **Limits** are inclusive up to [`LIMIT_TOLERANCE_M`], in correction as
//!   in recognition, so a stride corrected to the limit is reachable.
//! - **Validity.** At least two footprints, finite numbers, and no two
//!   consecutive footprints of *different* feet within [`SAME_PLACE_M`] of
//!   each other in the plane (one foot cannot stand on the other); the same
//!   foot twice at one place is a hop in place, as in the captures. A
//!   corrected sequence is valid and needs no further correction.
//!
//! Every change is a [`Correction`]. [`CorrectionMode::Strict`] changes
//! nothing and names the first unreachable footprint. At most
//! [`MAX_INSERTED`] footprints are inserted; beyond that the sequence is
//! refused.

use crate::classify::{plane_distance, stride};
use crate::learn::{LIMIT_TOLERANCE_M, Patterns};
use mocap_io::geometry::wrap_deg;
use serde::{Deserialize, Serialize};
use step_db::footprint::Footprint;

/// The most footprints a correction may insert.
pub const MAX_INSERTED: usize = 1000;

/// Two footprints of different feet closer than this in the plane (metres)
/// are "at the same place".
pub const SAME_PLACE_M: f64 = 0.02;

/// Correct or refuse.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CorrectionMode {
    /// Move and insert footprints until every step is reachable.
    Correct,
    /// Change nothing; an unreachable footprint is an error.
    Strict,
}

/// Which rule made a change.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Rule {
    /// Eq. (4): an earlier footprint raised or lowered.
    Height,
    /// Eq. (5): an earlier footprint moved along the path.
    Distance,
    /// A footprint inserted because the earlier ones were saturated.
    Inserted,
}

/// One change.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Correction {
    /// Index in the corrected sequence.
    pub index: usize,
    /// Index in the input, for footprints that were there.
    pub original_index: Option<usize>,
    /// The rule that made it.
    pub rule: Rule,
    /// Position before (for inserted footprints: `None`).
    pub from: Option<[f64; 3]>,
    /// Position after, metres.
    pub to: [f64; 3],
}

/// The corrected sequence and what changed.
#[derive(Debug, Clone, PartialEq)]
pub struct Corrected {
    /// The corrected sequence (the input itself in strict mode).
    pub footprints: Vec<Footprint>,
    /// For each output footprint, its input index (`None` when inserted).
    pub origin: Vec<Option<usize>>,
    /// Every change, in the order made (empty in strict mode).
    pub corrections: Vec<Correction>,
}

/// Why a sequence cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CorrectionError {
    /// Fewer than two footprints (the number given).
    #[error("at least two footprints are needed, got {0}")]
    TooFew(usize),
    /// A position or heading is NaN or infinite.
    #[error("footprint {index}: {what} is not a finite number")]
    NotFinite {
        /// Index of the footprint in the input.
        index: usize,
        /// `position` or `heading_deg`.
        what: &'static str,
    },
    /// Two consecutive footprints of different feet closer than
    /// [`SAME_PLACE_M`] in the plane.
    #[error("footprints {a} and {b} are at the same place ({distance:.3} m apart)")]
    SamePlace {
        /// Index of the first footprint in the input.
        a: usize,
        /// Index of the second (`a + 1`).
        b: usize,
        /// Their plane distance, metres.
        distance: f64,
    },
    /// Strict mode: a footprint's height change or stride is beyond the
    /// database's limits.
    #[error("footprint {index} is unreachable: {why} (strict mode: no correction)")]
    Unreachable {
        /// Index of the footprint in the input.
        index: usize,
        /// Which limit, by how much, in words.
        why: String,
    },
    /// The inserted footprints would stand on each other (a climb far
    /// steeper than any stair).
    #[error("footprint {index} cannot be corrected: {why}")]
    CannotCorrect {
        /// Index of the footprint in the input.
        index: usize,
        /// Why, in words.
        why: String,
    },
    /// Correcting would insert more than [`MAX_INSERTED`] footprints.
    #[error("correcting would insert more than {MAX_INSERTED} footprints (at footprint {index})")]
    TooManyInsertions {
        /// Index of the footprint being corrected, in the input (its index
        /// in the sequence so far when it was inserted).
        index: usize,
    },
}

/// Checks the basic rules of a footprint sequence.
pub fn validate(f: &[Footprint]) -> Result<(), CorrectionError> {
    if f.len() < 2 {
        return Err(CorrectionError::TooFew(f.len()));
    }
    for (index, fp) in f.iter().enumerate() {
        if fp.position.iter().any(|v| !v.is_finite()) {
            return Err(CorrectionError::NotFinite {
                index,
                what: "position",
            });
        }
        if !fp.heading_deg.is_finite() {
            return Err(CorrectionError::NotFinite {
                index,
                what: "heading_deg",
            });
        }
    }
    for i in 1..f.len() {
        if same_place(&f[i - 1], &f[i]) {
            let distance = plane_distance(&f[i - 1], &f[i]);
            return Err(CorrectionError::SamePlace {
                a: i - 1,
                b: i,
                distance,
            });
        }
    }
    Ok(())
}

/// Two footprints of different feet on one spot (in the plane: one foot
/// cannot stand on the other, and no correction moves a footprint
/// horizontally onto another by changing heights).
fn same_place(a: &Footprint, b: &Footprint) -> bool {
    a.foot != b.foot && plane_distance(a, b) < SAME_PLACE_M
}

fn height_problem(p: &Patterns, below: &Footprint, above: &Footprint) -> Option<f64> {
    let h = above.position[1] - below.position[1];
    if h > p.height.up_limit + LIMIT_TOLERANCE_M {
        Some(h - p.height.up_limit)
    } else if -h > p.height.down_limit + LIMIT_TOLERANCE_M {
        Some(h + p.height.down_limit)
    } else {
        None
    }
}

fn lerp(a: &Footprint, b: &Footprint, t: f64, foot: mocap_io::Side) -> Footprint {
    let pa = a.position();
    let pb = b.position();
    let p = pa + (pb - pa) * t;
    Footprint {
        foot,
        position: p.to_array(),
        heading_deg: a.heading_deg + wrap_deg(b.heading_deg - a.heading_deg) * t,
        behaviour: None,
        time: None,
    }
}

/// The pair inserted before `target` when its stride from `start` (the
/// previous footprint of its foot) is too long; `support` is the footprint
/// just before `target` (see the module docs).
fn stride_pair(start: &Footprint, support: &Footprint, target: &Footprint) -> [Footprint; 2] {
    if support.foot == target.foot {
        // After a hop (start = support): hop on, in thirds.
        return [
            lerp(support, target, 1.0 / 3.0, target.foot),
            lerp(support, target, 2.0 / 3.0, support.foot),
        ];
    }
    let along = target.position() - start.position();
    let other_at = |t: f64| {
        let mut y = support.clone();
        y.position = (support.position() + along * t).to_array();
        y.heading_deg = support.heading_deg
            + wrap_deg(target.heading_deg - support.heading_deg) * (2.0 * t).min(1.0);
        y.behaviour = None;
        y.time = None;
        y
    };
    // The first candidates that put no two feet on one spot; candidates are
    // a tenth of the stride or more apart, so one of them always does.
    let action = [0.5, 0.4, 0.6]
        .into_iter()
        .map(|t| lerp(start, target, t, target.foot))
        .find(|x| !same_place(support, x))
        .unwrap_or_else(|| lerp(start, target, 0.5, target.foot));
    let other = [0.25, 0.125, 0.375]
        .into_iter()
        .map(other_at)
        .find(|y| !same_place(&action, y) && !same_place(y, target))
        .unwrap_or_else(|| other_at(0.25));
    [action, other]
}

/// Corrects (or, in strict mode, checks) a sequence.
pub fn correct(
    input: &[Footprint],
    patterns: &Patterns,
    mode: CorrectionMode,
) -> Result<Corrected, CorrectionError> {
    validate(input)?;
    let jump_max = patterns.global.jump_max();
    if mode == CorrectionMode::Strict {
        for i in 1..input.len() {
            if let Some(e) = height_problem(patterns, &input[i - 1], &input[i]) {
                return Err(CorrectionError::Unreachable {
                    index: i,
                    why: format!(
                        "its height differs from footprint {} by {:+.2} m, {:.2} m beyond the database's limit",
                        i - 1,
                        input[i].position[1] - input[i - 1].position[1],
                        e.abs()
                    ),
                });
            }
            if let Some(d) = stride(input, i)
                && d > jump_max + LIMIT_TOLERANCE_M
            {
                return Err(CorrectionError::Unreachable {
                    index: i,
                    why: format!(
                        "its stride is {d:.2} m, beyond the longest step the database can make ({jump_max:.2} m)"
                    ),
                });
            }
        }
        return Ok(Corrected {
            footprints: input.to_vec(),
            origin: (0..input.len()).map(Some).collect(),
            corrections: Vec::new(),
        });
    }
    let mut f: Vec<Footprint> = input.to_vec();
    let mut origin: Vec<Option<usize>> = (0..input.len()).map(Some).collect();
    let mut corrections: Vec<Correction> = Vec::new();
    let mut inserted = 0usize;
    let mut i = 1;
    while i < f.len() {
        // Eq. (4): height, backwards.
        if height_problem(patterns, &f[i - 1], &f[i]).is_some() {
            let mut k = i;
            let mut saturated = false;
            while k >= 1 {
                let Some(_) = height_problem(patterns, &f[k - 1], &f[k]) else {
                    break;
                };
                if k - 1 == 0 {
                    saturated = true;
                    break;
                }
                let h = f[k].position[1] - f[k - 1].position[1];
                let limit = if h > 0.0 {
                    patterns.height.up_limit
                } else {
                    -patterns.height.down_limit
                };
                let from = f[k - 1].position;
                f[k - 1].position[1] = f[k].position[1] - limit;
                corrections.push(Correction {
                    index: k - 1,
                    original_index: origin[k - 1],
                    rule: Rule::Height,
                    from: Some(from),
                    to: f[k - 1].position,
                });
                k -= 1;
            }
            if saturated {
                // Fill the gap between the first footprint and the next one,
                // still too far above or below it, with evenly spaced pairs
                // that climb within the limit.
                let at = k;
                let (a, b) = (f[at - 1].clone(), f[at].clone());
                let h = b.position[1] - a.position[1];
                let limit = if h > 0.0 {
                    patterns.height.up_limit
                } else {
                    patterns.height.down_limit
                };
                // m footprints make m + 1 rises of h / (m + 1) ≤ limit; m even.
                let needed = (h.abs() / limit).ceil().min((MAX_INSERTED + 2) as f64) as usize;
                let m = needed.saturating_sub(1).div_ceil(2).max(1) * 2;
                if inserted + m > MAX_INSERTED {
                    return Err(CorrectionError::TooManyInsertions {
                        index: origin[i].unwrap_or(i),
                    });
                }
                let gap = plane_distance(&a, &b) / (m + 1) as f64;
                if a.foot != b.foot && gap < SAME_PLACE_M {
                    return Err(CorrectionError::CannotCorrect {
                        index: origin[at].unwrap_or(at),
                        why: format!(
                            "it is {h:+.2} m from footprint {} but only {:.2} m away: {m} footprints \
                             climbing within the {limit:.2} m limit would stand on each other",
                            origin[at - 1].unwrap_or(at - 1),
                            plane_distance(&a, &b)
                        ),
                    });
                }
                inserted += m;
                let fill: Vec<Footprint> = (1..=m)
                    .map(|n| {
                        // Alternating from the first: b's foot, then a's, …
                        let foot = if n % 2 == 1 { b.foot } else { a.foot };
                        lerp(&a, &b, n as f64 / (m + 1) as f64, foot)
                    })
                    .collect();
                for (n, fp) in fill.into_iter().enumerate() {
                    corrections.push(Correction {
                        index: at + n,
                        original_index: None,
                        rule: Rule::Inserted,
                        from: None,
                        to: fp.position,
                    });
                    f.insert(at + n, fp);
                    origin.insert(at + n, None);
                }
                renumber(&mut corrections, at, m);
                // Re-check from the insertion.
                i = at.max(1);
                continue;
            }
            continue;
        }
        // Eq. (5): distance.
        if let Some(d) = stride(&f, i)
            && d > jump_max + LIMIT_TOLERANCE_M
        {
            let excess = d - jump_max;
            let start = (0..i).rev().find(|&j| f[j].foot == f[i].foot).unwrap_or(0);
            let dir = {
                let v = f[i].position() - f[start].position();
                let v = glam::DVec3::new(v.x, 0.0, v.z);
                v.try_normalize().unwrap_or(glam::DVec3::Z)
            };
            let mut moved = f.clone();
            if start >= 1 {
                for (k, fp) in moved.iter_mut().enumerate().take(i).skip(1) {
                    let share = (k as f64 / start as f64).min(1.0);
                    let p = fp.position() + dir * excess * share;
                    fp.position = p.to_array();
                }
            }
            let ok = start >= 1
                && (1..i)
                    .all(|k| stride(&moved, k).is_none_or(|s| s <= jump_max + LIMIT_TOLERANCE_M))
                && (1..=i).all(|k| !same_place(&moved[k - 1], &moved[k]));
            if ok {
                for k in 1..i {
                    if moved[k].position != f[k].position {
                        corrections.push(Correction {
                            index: k,
                            original_index: origin[k],
                            rule: Rule::Distance,
                            from: Some(f[k].position),
                            to: moved[k].position,
                        });
                    }
                }
                f = moved;
            } else {
                // Saturated: insert a pair before footprint i.
                let pair = stride_pair(&f[start], &f[i - 1], &f[i]);
                inserted += 2;
                if inserted > MAX_INSERTED {
                    return Err(CorrectionError::TooManyInsertions {
                        index: origin[i].unwrap_or(i),
                    });
                }
                for (n, fp) in pair.into_iter().enumerate() {
                    corrections.push(Correction {
                        index: i + n,
                        original_index: None,
                        rule: Rule::Inserted,
                        from: None,
                        to: fp.position,
                    });
                    f.insert(i + n, fp);
                    origin.insert(i + n, None);
                }
                renumber(&mut corrections, i, 2);
                continue;
            }
        }
        i += 1;
    }
    Ok(Corrected {
        footprints: f,
        origin,
        corrections,
    })
}

/// Shifts the indices of earlier corrections at or after `at` by `by`
/// (the last `by` entries are the new insertions and already right).
fn renumber(corrections: &mut [Correction], at: usize, by: usize) {
    let n = corrections.len();
    for c in corrections.iter_mut().take(n.saturating_sub(by)) {
        if c.index >= at {
            c.index += by;
        }
    }
}
