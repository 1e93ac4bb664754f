//! Validation and correction of footprints the database cannot reach
//! (Section 6.1).
//!
//! - **Height (Eq. 4).** When a footprint is higher above the footprint
//!   before it than the database's up limit `l` (or lower than the down
//!   limit), that earlier footprint is raised (lowered) to `f_i.y − l`; if
//!   that makes it too high above its own predecessor, the rule repeats
//!   backwards. The first footprint is where the character starts and is
//!   never moved; when the chain reaches it, the gap is *saturated* and new
//!   footprints are inserted (a pair, so the feet keep alternating) that
//!   climb the rest in steps within the limit.
//! - **Distance (Eq. 5).** When a stride is longer than the jump limit, the
//!   excess `e` is spread over the earlier footprints: the k-th footprint
//!   (counted from the first, which stays) moves `e · k / m` along the
//!   direction of travel, where `m` is the index of the step's start, so the
//!   start moves by the whole excess and every earlier stride grows by a
//!   share. (The paper writes `|l − f(p_end)| / n_prev` per footprint; a
//!   uniform shift would move the start by only `e / n_prev`, so we read it
//!   as the cumulative distribution that makes the last stride fit.) When an
//!   earlier stride would then exceed the limit itself, or there is nothing
//!   to move, a pair of footprints is inserted in the gap instead.
//!
//! Every change is a [`Correction`]. [`CorrectionMode::Strict`] changes
//! nothing and names the first unreachable footprint. At most
//! [`MAX_INSERTED`] footprints are inserted; beyond that the sequence is
//! refused.

use crate::classify::{plane_distance, stride};
use crate::learn::Patterns;
use serde::{Deserialize, Serialize};
use step_db::footprint::Footprint;

/// The most footprints a correction may insert.
pub const MAX_INSERTED: usize = 1000;

/// Two footprints closer than this (metres, in the plane) are "at the same place".
pub const SAME_PLACE_M: f64 = 0.02;

/// Correct or refuse.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CorrectionMode {
    Correct,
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
    pub rule: Rule,
    /// Position before (for inserted footprints: `None`).
    pub from: Option<[f64; 3]>,
    pub to: [f64; 3],
}

/// The corrected sequence and what changed.
#[derive(Debug, Clone, PartialEq)]
pub struct Corrected {
    pub footprints: Vec<Footprint>,
    /// For each output footprint, its input index (`None` when inserted).
    pub origin: Vec<Option<usize>>,
    pub corrections: Vec<Correction>,
}

/// Why a sequence cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CorrectionError {
    #[error("at least two footprints are needed, got {0}")]
    TooFew(usize),
    #[error("footprint {index}: {what} is not a finite number")]
    NotFinite { index: usize, what: &'static str },
    #[error("footprints {a} and {b} are at the same place ({distance:.3} m apart)")]
    SamePlace { a: usize, b: usize, distance: f64 },
    #[error("footprint {index} is unreachable: {why} (strict mode: no correction)")]
    Unreachable { index: usize, why: String },
    #[error("correcting would insert more than {MAX_INSERTED} footprints (at footprint {index})")]
    TooManyInsertions { index: usize },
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
        let distance = plane_distance(&f[i - 1], &f[i]);
        if distance < SAME_PLACE_M && (f[i].position[1] - f[i - 1].position[1]).abs() < SAME_PLACE_M
        {
            return Err(CorrectionError::SamePlace {
                a: i - 1,
                b: i,
                distance,
            });
        }
    }
    Ok(())
}

fn height_problem(p: &Patterns, below: &Footprint, above: &Footprint) -> Option<f64> {
    let h = above.position[1] - below.position[1];
    if h > p.height.up_limit + 1e-9 {
        Some(h - p.height.up_limit)
    } else if -h > p.height.down_limit + 1e-9 {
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
        heading_deg: a.heading_deg + crate::classify::wrap(b.heading_deg - a.heading_deg) * t,
        behaviour: None,
        time: None,
    }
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
                && d > jump_max + 1e-9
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
                // Insert a pair between the first footprint and the next one
                // still too far away, climbing within the limit.
                let at = k;
                let (a, b) = (f[at - 1].clone(), f[at].clone());
                let pair = [
                    lerp(&a, &b, 1.0 / 3.0, b.foot),
                    lerp(&a, &b, 2.0 / 3.0, a.foot),
                ];
                inserted += 2;
                if inserted > MAX_INSERTED {
                    return Err(CorrectionError::TooManyInsertions {
                        index: origin[i].unwrap_or(i),
                    });
                }
                for (n, fp) in pair.into_iter().enumerate() {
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
                renumber(&mut corrections, at, 2);
                // Re-check from the insertion.
                i = at.max(1);
                continue;
            }
            continue;
        }
        // Eq. (5): distance.
        if let Some(d) = stride(&f, i)
            && d > jump_max + 1e-9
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
                && (1..i).all(|k| stride(&moved, k).is_none_or(|s| s <= jump_max + 1e-9))
                && (1..=i).all(|k| plane_distance(&moved[k - 1], &moved[k]) >= SAME_PLACE_M);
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
                // Saturated: insert a pair in the gap before footprint i.
                let (a, b) = (f[i - 1].clone(), f[i].clone());
                let pair = [
                    lerp(&a, &b, 1.0 / 3.0, b.foot),
                    lerp(&a, &b, 2.0 / 3.0, a.foot),
                ];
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
