//! A second solver: k nearest neighbours in step space with inverse-distance
//! weights, in the spirit of van Basten et al.'s step space (2010).
//!
//! A step is a point of the step space: its landing ankle (x, z), its
//! landing heading (scaled to metres by `heading_scale_m` per radian) and
//! its start footprint (x, z, scaled by `start_weight`). The `k` nearest
//! examples (prefetched from the landing-ankle k-d tree, `prefetch × k`,
//! then ranked by the full step-space distance) get Shepard weights
//! `ŵ_i ∝ d_i^−p`. Shepard weights reproduce an example exactly but pull
//! interior targets towards the data, so by default (`linear_precision`)
//! they are corrected by the smallest change that makes the weighted
//! landing ankle and toe hit the target (`project`: a bounded, strictly
//! convex least-squares problem, weights ≥ `min_weight`). When the target
//! cannot be met within the bound the result is the closest reachable
//! landing and the selection is not `enclosed`. The same projection
//! completes the paper's solver ([`crate::MousasSolver::exact_heading`]).
//!
//! Why these defaults: `docs/decisions/blend-idw-settings.md`.

use crate::candidates::Pool;
use crate::error::BlendError;
use crate::solver::{BlendSolver, ExampleWeight, Selection, Tolerance};
use crate::target::LocalTarget;
use glam::{DVec2, DVec3};
use mocap_io::geometry::wrap_deg;
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

/// Settings of the step-space solver.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StepSpaceIdw {
    /// Examples blended.
    pub k: usize,
    /// Candidates fetched from the index per example (`prefetch × k`).
    pub prefetch: usize,
    /// Exponent of the inverse distance.
    pub power: f64,
    /// Metres of step-space distance per radian of heading difference.
    pub heading_scale_m: f64,
    /// Weight of the start footprint's distance.
    pub start_weight: f64,
    /// Correct the weights so the blend reproduces the target (see the module docs).
    pub linear_precision: bool,
    /// Smallest weight the correction may produce.
    pub min_weight: f64,
}

impl Default for StepSpaceIdw {
    fn default() -> Self {
        StepSpaceIdw {
            k: 8,
            prefetch: 4,
            power: 2.0,
            heading_scale_m: 0.3,
            start_weight: 0.0,
            linear_precision: true,
            min_weight: -0.25,
        }
    }
}

impl StepSpaceIdw {
    fn check(&self) -> Result<(), BlendError> {
        let ok = self.k >= 1
            && self.prefetch >= 1
            && self.power.is_finite()
            && self.power > 0.0
            && self.heading_scale_m.is_finite()
            && self.heading_scale_m >= 0.0
            && self.start_weight.is_finite()
            && self.start_weight >= 0.0
            && self.min_weight.is_finite()
            && self.min_weight <= 0.0;
        if ok {
            Ok(())
        } else {
            Err(BlendError::BadSettings(format!("{self:?}")))
        }
    }
}

impl BlendSolver for StepSpaceIdw {
    fn name(&self) -> &str {
        if self.linear_precision {
            "step-space-idw"
        } else {
            "step-space-shepard"
        }
    }

    /// 5.5 cm and 8° (9 cm and 14° for plain Shepard weights,
    /// `linear_precision: false`) for targets inside the examples
    /// ([`crate::conformance::inside_target`]): declared, not derived:
    /// about 30% above the largest errors seen.
    ///
    /// Why: `docs/decisions/blend-solver-tolerance.md`.
    fn tolerance(&self) -> Tolerance {
        if self.linear_precision {
            Tolerance {
                position_m: 0.055,
                heading_deg: 8.0,
            }
        } else {
            Tolerance {
                position_m: 0.09,
                heading_deg: 14.0,
            }
        }
    }

    fn select(&self, target: &LocalTarget, pool: &Pool<'_>) -> Result<Selection, BlendError> {
        self.check()?;
        let a = DVec2::new(target.end.x, target.end.z);
        let s = DVec2::new(target.start.x, target.start.z);
        let theta = target.end_heading_deg;
        let near = pool.nearest_ankle(a, self.k.saturating_mul(self.prefetch).max(self.k));
        let mut ranked: Vec<(usize, f64)> = near
            .iter()
            .map(|&(i, d)| {
                let c = pool.candidate(i);
                let dh = wrap_deg(c.params.heading_deg - theta).to_radians() * self.heading_scale_m;
                let ds = (c.start_xz() - s).length() * self.start_weight;
                (i, (d * d + dh * dh + ds * ds).sqrt())
            })
            .collect();
        ranked.sort_by(|x, y| x.1.total_cmp(&y.1).then(x.0.cmp(&y.0)));
        ranked.truncate(self.k);

        let h = theta.to_radians();
        let dir = DVec2::new(h.sin(), h.cos());
        let single = |i: usize| {
            let c = pool.candidate(i);
            let t = a + dir * c.params.foot_length();
            Selection {
                examples: vec![ExampleWeight {
                    candidate: i,
                    step: c.step.id,
                    weight: 1.0,
                }],
                enclosed: (c.params.ankle_xz() - a).length() < 1e-9
                    && (c.params.toe_xz() - t).length() < 1e-9,
                target_toe: DVec3::new(t.x, 0.0, t.y),
                polygons: Vec::new(),
                mix: None,
            }
        };
        let Some(&(first, d0)) = ranked.first() else {
            return Err(BlendError::BadSelection("empty pool".into()));
        };
        if d0 < 1e-9 || ranked.len() == 1 {
            return Ok(single(first));
        }
        let mut w: Vec<f64> = ranked.iter().map(|&(_, d)| d.powf(-self.power)).collect();
        let sum: f64 = w.iter().sum();
        if !(sum.is_finite() && sum > 0.0) {
            return Ok(single(first));
        }
        for x in &mut w {
            *x /= sum;
        }
        let length: f64 = ranked
            .iter()
            .zip(&w)
            .map(|(&(i, _), &wi)| wi * pool.candidate(i).params.foot_length())
            .sum();
        let t = a + dir * length;
        let points: Vec<(DVec2, DVec2)> = ranked
            .iter()
            .map(|&(i, _)| {
                let c = pool.candidate(i);
                (c.params.ankle_xz(), c.params.toe_xz())
            })
            .collect();
        let (w, enclosed) = if self.linear_precision {
            project(&w, &points, a, t, self.min_weight)
        } else {
            let exact = residual(&w, &points, a, t) < 1e-9;
            (w, exact)
        };
        Ok(Selection {
            examples: ranked
                .iter()
                .zip(&w)
                .map(|(&(i, _), &weight)| ExampleWeight {
                    candidate: i,
                    step: pool.candidate(i).step.id,
                    weight,
                })
                .collect(),
            enclosed,
            target_toe: DVec3::new(t.x, 0.0, t.y),
            polygons: Vec::new(),
            mix: None,
        })
    }
}

/// Residual of weights: |Σ w (ankle, toe) − (a, t)| and |Σ w − 1|.
pub(crate) fn residual(w: &[f64], points: &[(DVec2, DVec2)], a: DVec2, t: DVec2) -> f64 {
    let (mut pa, mut pt, mut s) = (DVec2::ZERO, DVec2::ZERO, 0.0);
    for (wi, (ai, ti)) in w.iter().zip(points) {
        pa += *ai * *wi;
        pt += *ti * *wi;
        s += wi;
    }
    ((pa - a).length_squared() + (pt - t).length_squared() + (s - 1.0).powi(2)).sqrt()
}

/// Weight of the `Σ w = 1` row in [`project`] (the position rows are in
/// metres, so this keeps the sum within about 1e-7 before normalising).
const SUM_ROW: f64 = 10.0;
/// Regulariser of [`project`]: small against the squared position
/// residuals of interest (1 mm² = 1e-6), so a reachable target is met to
/// well under 0.1 mm.
const MU: f64 = 1e-10;

/// Moves the (positive) weights `hat` so that the weighted ankle and toe
/// points hit `a` and `t`, with weights summing to 1 and none below
/// `min_weight`, changing them as little as possible:
///
/// `minimise |A w − b|² + μ Σ (w_i − hat_i)² / hat_i  subject to  w_i ≥ min_weight`
///
/// (rows of `A`: the examples' ankle and toe coordinates centred on the
/// targets, and `Σ w` weighted by 10; `μ = 1e-10`). For a reachable target
/// this is the smallest change, in the metric `Σ δ_i² / hat_i`, that
/// reproduces it (to well under 0.1 mm); for an unreachable one the closest
/// reachable landing. The problem is strictly convex, so its solution is
/// unique and depends continuously on the input. Solved exactly by a
/// primal active-set method on the bounds, as a stacked least-squares
/// system (conditioning √(1/μ), not the 1/μ of the normal equations).
/// Returns the weights (normalised to sum 1) and whether they reproduce
/// the targets within 0.1 mm with no negative weight.
///
/// Why: `docs/decisions/blend-weight-projection.md`.
pub(crate) fn project(
    hat: &[f64],
    points: &[(DVec2, DVec2)],
    a: DVec2,
    t: DVec2,
    min_weight: f64,
) -> (Vec<f64>, bool) {
    let k = hat.len();
    let exact = |w: &[f64]| residual(w, points, a, t) < 1e-4 && w.iter().all(|&x| x >= -1e-12);
    if k == 0
        || residual(hat, points, a, t) < 1e-12
        || hat
            .iter()
            .any(|&h| !(h.is_finite() && h > 0.0 && h > min_weight))
    {
        let e = exact(hat);
        return (hat.to_vec(), e);
    }
    let mut m = DMatrix::<f64>::zeros(5, k);
    for (col, (pa, pt)) in points.iter().enumerate() {
        let (da, dt) = (*pa - a, *pt - t);
        m[(0, col)] = da.x;
        m[(1, col)] = da.y;
        m[(2, col)] = dt.x;
        m[(3, col)] = dt.y;
        m[(4, col)] = SUM_ROW;
    }
    let mut b = DVector::<f64>::zeros(5);
    b[4] = SUM_ROW;
    // As one least-squares system |C w − d|², C = [A; √μ D^-½],
    // d = [b; √μ D^-½ hat]: solving it (rather than its normal equations)
    // keeps the conditioning at √(1/μ) instead of 1/μ.
    let sq = MU.sqrt();
    let c = DMatrix::from_fn(5 + k, k, |r, col| {
        if r < 5 {
            m[(r, col)]
        } else if r - 5 == col {
            sq / hat[col].sqrt()
        } else {
            0.0
        }
    });
    let d = DVector::from_fn(
        5 + k,
        |r, _| if r < 5 { b[r] } else { sq * hat[r - 5].sqrt() },
    );
    let Some(w) = bounded_least_squares(&c, &d, hat, min_weight) else {
        return (hat.to_vec(), false);
    };
    let s: f64 = w.iter().sum();
    if !(s.is_finite() && s.abs() > 1e-9) {
        return (hat.to_vec(), false);
    }
    let w: Vec<f64> = w.iter().map(|x| x / s).collect();
    let e = exact(&w);
    (w, e)
}

/// Minimises `|C w − d|²` subject to `w ≥ lower` (C of full column rank)
/// by the primal active-set method from the feasible `start`; each face is
/// a least-squares solve of the free columns ([`least_squares`]).
fn bounded_least_squares(
    c: &DMatrix<f64>,
    d: &DVector<f64>,
    start: &[f64],
    lower: f64,
) -> Option<Vec<f64>> {
    let k = start.len();
    let mut w: Vec<f64> = start.iter().map(|&x| x.max(lower)).collect();
    let mut bound = vec![false; k];
    for _ in 0..(8 * k + 16) {
        let free: Vec<usize> = (0..k).filter(|&i| !bound[i]).collect();
        // The best free values with the bound ones held at the bound.
        let target: Vec<f64> = if free.is_empty() {
            Vec::new()
        } else {
            let cf = DMatrix::from_fn(c.nrows(), free.len(), |r, col| c[(r, free[col])]);
            let rhs = DVector::from_fn(c.nrows(), |r, _| {
                d[r] - (0..k)
                    .filter(|&j| bound[j])
                    .map(|j| c[(r, j)] * lower)
                    .sum::<f64>()
            });
            let x = least_squares(cf, &rhs)?;
            x.iter().copied().collect()
        };
        // Step towards them; stop at the first bound crossed.
        let mut alpha = 1.0f64;
        let mut blocking = None;
        for (r, &i) in free.iter().enumerate() {
            if target[r] < lower {
                let a = (w[i] - lower) / (w[i] - target[r]);
                if a < alpha {
                    alpha = a.max(0.0);
                    blocking = Some(i);
                }
            }
        }
        for (r, &i) in free.iter().enumerate() {
            w[i] += alpha * (target[r] - w[i]);
        }
        if let Some(i) = blocking {
            w[i] = lower;
            bound[i] = true;
            continue;
        }
        // At the optimum of this face: release the bound whose multiplier
        // (the gradient Cᵀ(Cw − d)) is most negative, if any.
        let wv = DVector::from_column_slice(&w);
        let grad = c.transpose() * (c * &wv - d);
        let mut release = None;
        let mut most = -1e-14;
        for i in (0..k).filter(|&i| bound[i]) {
            if grad[i] < most {
                most = grad[i];
                release = Some(i);
            }
        }
        match release {
            Some(i) => bound[i] = false,
            None => return Some(w),
        }
    }
    Some(w)
}

/// Least squares `min |C x − d|` for a tall `C` of full column rank, by
/// Householder QR (`R x = Qᵀ d`), not nalgebra's SVD `solve`, which made
/// the active-set method cycle (dimforge/nalgebra#1313).
///
/// Why: `docs/decisions/blend-weight-projection.md`.
fn least_squares(c: DMatrix<f64>, d: &DVector<f64>) -> Option<DVector<f64>> {
    if c.nrows() < c.ncols() || c.ncols() == 0 {
        return None;
    }
    let n = c.ncols();
    let qr = c.qr();
    let qtd = qr.q().transpose() * d;
    let r = qr.r();
    if (0..n).any(|i| r[(i, i)].abs() <= 1e-300) {
        return None;
    }
    let x = r.solve_upper_triangular(&qtd.rows(0, n).into_owned())?;
    x.iter().all(|v| v.is_finite()).then_some(x)
}

/// Moore–Penrose pseudo-inverse by nalgebra's SVD, singular values below
/// `1e-10 ×` the largest treated as zero (so rounding noise in
/// near-dependent rows is not amplified). nalgebra's SVD returns wrong
/// pseudo-inverses for some wide matrices (a 5 × 8 system here flipped by
/// 1e-3 under a 1e-15 perturbation; dimforge/nalgebra#1313), so a wide
/// matrix goes through its tall transpose, and the result is checked
/// against `A A⁺ A = A` (an error when it fails).
pub(crate) fn pinv(m: DMatrix<f64>) -> Result<DMatrix<f64>, &'static str> {
    let wide = m.nrows() < m.ncols();
    let a = if wide { m.transpose() } else { m.clone() };
    let svd = a.svd(true, true);
    let largest = svd.singular_values.iter().copied().fold(0.0, f64::max);
    let p = svd.pseudo_inverse(1e-10 * largest.max(f64::MIN_POSITIVE))?;
    let p = if wide { p.transpose() } else { p };
    let scale = m.norm();
    if (&m * &p * &m - &m).norm() > 1e-9 * scale.max(f64::MIN_POSITIVE) {
        return Err("the pseudo-inverse does not satisfy A A⁺ A = A");
    }
    Ok(p)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used)] // test code
    use super::*;
    use proptest::prelude::*;

    fn problem() -> impl Strategy<Value = (Vec<(DVec2, DVec2)>, Vec<f64>, Vec<f64>)> {
        (2usize..9).prop_flat_map(|k| {
            (
                proptest::collection::vec(
                    (-0.2f64..0.2, 0.4f64..0.8, -0.3f64..0.3).prop_map(|(x, z, h)| {
                        let a = DVec2::new(x, z);
                        (a, a + DVec2::new(h.sin(), h.cos()) * 0.13)
                    }),
                    k,
                ),
                proptest::collection::vec(0.05f64..1.0, k),
                proptest::collection::vec(0.05f64..1.0, k),
            )
        })
    }

    fn combine(points: &[(DVec2, DVec2)], c: &[f64]) -> (DVec2, DVec2) {
        let s: f64 = c.iter().sum();
        points
            .iter()
            .zip(c)
            .fold((DVec2::ZERO, DVec2::ZERO), |acc, (p, w)| {
                (acc.0 + p.0 * (w / s), acc.1 + p.1 * (w / s))
            })
    }

    proptest! {
        #[test]
        fn reachable_targets_are_met_and_bounds_kept((points, hat, c) in problem()) {
            let s: f64 = hat.iter().sum();
            let hat: Vec<f64> = hat.iter().map(|x| x / s).collect();
            let (a, t) = combine(&points, &c);
            let (w, _) = project(&hat, &points, a, t, -0.25);
            let sum: f64 = w.iter().sum();
            prop_assert!((sum - 1.0).abs() < 1e-12);
            prop_assert!(w.iter().all(|&x| x >= -0.25 - 1e-9), "{w:?}");
            // A convex combination exists, so the target is reachable.
            prop_assert!(residual(&w, &points, a, t) < 1e-4, "{}", residual(&w, &points, a, t));
        }

        #[test]
        fn the_projection_is_continuous(
            (points, hat, c) in problem(),
            far in 0.0f64..0.3,
            eps in -1e-12f64..1e-12,
        ) {
            let s: f64 = hat.iter().sum();
            let hat: Vec<f64> = hat.iter().map(|x| x / s).collect();
            let (a, t) = combine(&points, &c);
            // Also unreachable targets (pushed out), where bounds are active.
            let a = a + DVec2::new(far, 0.0);
            let (w1, _) = project(&hat, &points, a, t, -0.25);
            let (w2, _) = project(&hat, &points, a + DVec2::new(eps, -eps), t, -0.25);
            for (x, y) in w1.iter().zip(&w2) {
                prop_assert!((x - y).abs() < 1e-6, "{w1:?} vs {w2:?}");
            }
        }

        #[test]
        fn least_squares_and_pinv_are_right(
            rows in 1usize..10,
            cols in 1usize..10,
            v in proptest::collection::vec(-1.0f64..1.0, 100),
        ) {
            let m = DMatrix::from_fn(rows, cols, |r, c| v[(r * 10 + c) % 100] * (1.0 + r as f64));
            let p = pinv(m.clone()).unwrap();
            // Moore–Penrose: A A⁺ A = A and A⁺ A A⁺ = A⁺.
            prop_assert!((&m * &p * &m - &m).norm() < 1e-8 * (1.0 + m.norm()));
            prop_assert!((&p * &m * &p - &p).norm() < 1e-6 * (1.0 + p.norm()));
            if rows >= cols {
                let d = DVector::from_fn(rows, |r, _| v[(r * 7) % 100]);
                if let Some(x) = least_squares(m.clone(), &d) {
                    // Normal equations: Aᵀ (A x − d) = 0.
                    let g = m.transpose() * (&m * &x - &d);
                    prop_assert!(g.norm() < 1e-8 * (1.0 + m.norm() * d.norm()), "{g}");
                }
            }
        }
    }
}
