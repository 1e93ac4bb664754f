//! The paper's solver (Mousas et al. 2014, Sections 3.2–3.3).
//!
//! **Extraction.** Candidates come with their landing in the support frame,
//! so aligning every candidate's support foot to the target support
//! footprint is the identity: the target is moved into the support frame
//! instead. For the ankle, the nearest candidates by landing ankle position
//! (a k-d tree query, `neighbours` first, doubling up to `max_neighbours`)
//! are sorted by cost: the distance of the vertex from the target (the
//! paper's "minimum sum of distances"), plus `heading_weight_m_per_deg` per
//! degree of heading difference (the paper sorts candidates by orientation
//! first) and optionally `start_weight` per metre between start footprints.
//! Among them the solver picks the four examples — two with end heading ≤
//! the target heading (θ_l) and two with heading ≥ it (θ_k) — whose landing
//! positions enclose the target, with the minimum sum of costs (branch and
//! bound over the enclosing triangles of the sorted list, each completed by
//! its cheapest fourth vertex, cutting branches that cannot beat the best
//! polygon or that break the heading criterion). Then the same, separately,
//! for the toe: its target is the footprint plus the foot length (the ankle
//! polygon's weighted examples') along the target heading. When no polygon
//! meets both criteria, one that only encloses the position is taken
//! (`encloses_heading: false`); when none encloses the position, the
//! closest point of the hull of the searched candidates (an edge or a
//! vertex) is blended and the selection is not `enclosed`.
//!
//! **Blending weights.** Within a polygon: mean value coordinates on the
//! vertices in angular order around the target (star-shaped, so all weights
//! are positive, sum to 1, reproduce the target exactly, and vary smoothly
//! as the target moves, unlike barycentric coordinates on one triangle of a
//! triangulation, which drop the fourth example and jump across the
//! diagonal). Then Eq. (1)–(3): the ankle blend puts the ankle on the
//! footprint, the toe blend the toe on its point; `v_1, v_2` mix the two
//! blends so that ankle and toe together fit both (position and heading) in
//! the least-squares sense, solved with the pseudo-inverse (nalgebra SVD)
//! of the stacked system with its rows centred on the targets (so the
//! result does not depend on where the problem sits) and `Σ v = 1` enforced
//! exactly by eliminating `v_2 = 1 − v_1` (stacking the constraint as a
//! weighted row, as Eq. (3) is printed, meets it only approximately and is
//! worse conditioned); `v_1` is clamped to [0, 1], so the result is an
//! interpolation of two interpolations, never an extrapolation. The weights
//! on the (up to eight) examples are `v_1 w_i` and `v_2 w'_j`.
//!
//! **Completion (`exact_heading`, default).** One mixing parameter cannot
//! meet the four coordinates of ankle and toe: the ankle blend's heading is
//! whatever its position-chosen weights give, and so is the toe blend's.
//! So the eight weights are then changed as little as possible (in the
//! metric `Σ δ_i² / u_i`) to put ankle and toe on their targets, no weight
//! below `min_weight` ([`crate::idw`]'s bounded least squares).
//! `exact_heading: false, heading_weight_m_per_deg: 0` is the paper as
//! printed.
//!
//! Why these defaults: `docs/decisions/blend-solver-settings.md`.

use crate::candidates::{Candidate, Pool};
use crate::error::BlendError;
use crate::geometry::{closest_on_hull, encloses, in_triangle, mean_value_weights};
use crate::solver::{BlendSolver, ExampleWeight, Polygon, PolygonJoint, Selection, Tolerance};
use crate::target::LocalTarget;
use glam::{DVec2, DVec3};
use mocap_io::geometry::wrap_deg;
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

/// Settings of the paper's solver.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MousasSolver {
    /// Candidates searched first for a polygon (nearest by landing position).
    pub neighbours: usize,
    /// The search doubles up to this many.
    pub max_neighbours: usize,
    /// Cost of a vertex per metre between its start footprint and the
    /// target's (0 = the paper: end positions only).
    pub start_weight: f64,
    /// Cost of a vertex in metres per degree of heading difference (0 =
    /// the paper).
    pub heading_weight_m_per_deg: f64,
    /// At most this many vertex subsets are examined per polygon search:
    /// triangles, for polygons of four (the cheapest polygon is an
    /// enclosing triangle plus the cheapest fourth vertex, see
    /// `Search::quads`), so with the default 48 neighbours (17,296
    /// triangles) the search is exact.
    ///
    /// Why: `docs/decisions/blend-polygon-search.md`.
    pub max_subsets: usize,
    /// After Eq. (1)–(3), move the weights of the (up to eight) examples by
    /// the smallest change that puts ankle *and* toe on their targets, no
    /// weight below `min_weight` (see the module docs). Not in the paper.
    pub exact_heading: bool,
    /// Smallest weight `exact_heading` may produce.
    pub min_weight: f64,
}

impl MousasSolver {
    /// The default with `min_weight` 0: the completion moves the weights
    /// only within the examples' convex hull, so the blend interpolates its
    /// examples and never extrapolates them (as Eq. (1)–(3) themselves
    /// do). Its landings before IK are less exact; the composer's cleanup
    /// puts the feet on their footprints, and its motion is smoother.
    /// Why: `docs/decisions/compose-convex-blends.md`.
    pub fn convex() -> Self {
        MousasSolver {
            min_weight: 0.0,
            ..MousasSolver::default()
        }
    }
}

impl Default for MousasSolver {
    fn default() -> Self {
        MousasSolver {
            neighbours: 12,
            max_neighbours: 48,
            start_weight: 0.0,
            heading_weight_m_per_deg: 0.01,
            max_subsets: 20_000,
            exact_heading: true,
            min_weight: -0.25,
        }
    }
}

#[derive(Debug, Clone, Copy)]
struct Item {
    idx: usize,
    p: DVec2,
    cost: f64,
    low: bool,
    high: bool,
}

struct Search<'a> {
    items: &'a [Item],
    prefix: Vec<f64>,
    x: DVec2,
    size: usize,
    need: usize,
    heading: bool,
    best: Option<(f64, Vec<usize>)>,
    visited: usize,
    max: usize,
}

impl<'a> Search<'a> {
    /// A search for polygons of `size` vertices around `x`, at least `need`
    /// on each side of the target heading if `heading`, over `items`
    /// sorted by cost, examining at most `max` vertex subsets.
    fn new(
        items: &'a [Item],
        x: DVec2,
        (size, need): (usize, usize),
        heading: bool,
        max: usize,
    ) -> Search<'a> {
        let mut prefix = vec![0.0; items.len() + 1];
        for (i, it) in items.iter().enumerate() {
            prefix[i + 1] = prefix[i] + it.cost;
        }
        Search {
            items,
            prefix,
            x,
            size,
            need,
            heading,
            best: None,
            visited: 0,
            max,
        }
    }

    /// The cheapest polygon of four (`size == 4`), exactly the one the
    /// depth-first search [`Search::run`] finds without its bound on
    /// subsets, from triangles: four points enclose the target exactly when
    /// one of their four triangles does (`geometry::encloses`), so the
    /// cheapest polygon is, over the triangles that enclose it, the
    /// triangle plus the cheapest other item that keeps the heading
    /// criterion. There are `C(n, 3)` triangles against `C(n, 4)` polygons
    /// (17,296 against 194,580 for 48 items), and branches whose cost bound
    /// cannot beat the best polygon so far are cut. Ties of cost go to the
    /// lexicographically first indices, as in the depth-first search.
    /// `visited` counts triangles.
    fn quads(&mut self) {
        let items = self.items;
        let n = items.len();
        let cost = |i: usize| items[i].cost;
        // (low only, high only) of an item.
        let side = |i: usize| {
            (
                usize::from(items[i].low && !items[i].high),
                usize::from(items[i].high && !items[i].low),
            )
        };
        let cap = self.size - self.need;
        // The cheapest item other than `a` and `b`: a lower bound on the
        // fourth point's cost.
        let cheapest_but = |a: usize, b: usize| {
            (0..n)
                .find(|&m| m != a && m != b)
                .map_or(f64::INFINITY, cost)
        };
        // (With a margin for the rounding of sums taken in another order.)
        let beaten = |best: &Option<(f64, Vec<usize>)>, bound: f64| {
            best.as_ref()
                .is_some_and(|b| bound > b.0 + 1e-12 * (1.0 + b.0.abs()))
        };
        // `i` stops at n − 4: the triangles of a polygon that contain its
        // first (cheapest) vertex cover the polygon (a fan from it when it
        // is on the hull, the triangles to the hull's edges when inside),
        // so every enclosing polygon has an enclosing triangle that starts
        // at an index with three larger ones after it.
        for i in 0..n.saturating_sub(3) {
            if beaten(
                &self.best,
                cost(i) + cost(i + 1) + cost(i + 2) + cheapest_but(i, i + 1),
            ) {
                break;
            }
            for j in i + 1..n - 1 {
                let fourth = cheapest_but(i, j);
                if beaten(&self.best, cost(i) + cost(j) + cost(j + 1) + fourth) {
                    break;
                }
                for k in j + 1..n {
                    let three = cost(i) + cost(j) + cost(k);
                    if beaten(&self.best, three + fourth) {
                        break;
                    }
                    if self.visited >= self.max {
                        return;
                    }
                    self.visited += 1;
                    let (lo, hi) = [i, j, k].iter().fold((0, 0), |(l, h), &t| {
                        let (a, b) = side(t);
                        (l + a, h + b)
                    });
                    if self.heading && (lo > cap || hi > cap) {
                        continue;
                    }
                    if !in_triangle(self.x, items[i].p, items[j].p, items[k].p) {
                        continue;
                    }
                    let Some(m) = (0..n).find(|&m| {
                        let (a, b) = side(m);
                        m != i
                            && m != j
                            && m != k
                            && !(self.heading && (lo + a > cap || hi + b > cap))
                    }) else {
                        continue;
                    };
                    let mut q = vec![i, j, k, m];
                    q.sort_unstable();
                    // Summed in index order, as the depth-first search does.
                    let total = q.iter().fold(0.0, |acc, &t| acc + cost(t));
                    let better = match &self.best {
                        None => true,
                        Some((c, b)) => total < *c || (total == *c && q < *b),
                    };
                    if better {
                        self.best = Some((total, q));
                    }
                }
            }
        }
    }

    /// Depth-first over subsets of the cost-sorted items, cheapest first:
    /// a branch is cut when its cost bound (the cheapest completion) cannot
    /// beat the best polygon so far, or when it already holds more vertices
    /// on one side of the target heading than the criterion allows. Used
    /// for polygons of fewer than four (pools that small), and by the tests
    /// as the reference [`Search::quads`] must agree with.
    fn run(&mut self, start: usize, chosen: &mut Vec<usize>, cost: f64, only: (usize, usize)) {
        if self.visited >= self.max {
            return;
        }
        let left = self.size - chosen.len();
        if left == 0 {
            self.visited += 1;
            let mut pts = [DVec2::ZERO; 4];
            for (k, &i) in chosen.iter().enumerate() {
                pts[k] = self.items[i].p;
            }
            let enclosed = encloses(&pts[..chosen.len()], self.x);
            if enclosed {
                self.best = Some((cost, chosen.clone()));
            }
            return;
        }
        let n = self.items.len();
        let cap = self.size - self.need;
        for i in start..n {
            if n - i < left {
                break;
            }
            let bound = cost + self.prefix[i + left] - self.prefix[i];
            if self.best.as_ref().is_some_and(|b| bound >= b.0) {
                break;
            }
            let it = self.items[i];
            let only = (
                only.0 + usize::from(it.low && !it.high),
                only.1 + usize::from(it.high && !it.low),
            );
            if self.heading && (only.0 > cap || only.1 > cap) {
                continue;
            }
            chosen.push(i);
            self.run(i + 1, chosen, cost + it.cost, only);
            chosen.pop();
        }
    }
}

fn blend_point(poly: &Polygon, pool: &Pool<'_>, f: impl Fn(&Candidate) -> DVec2) -> DVec2 {
    poly.examples
        .iter()
        .zip(&poly.weights)
        .fold(DVec2::ZERO, |acc, (&i, &w)| acc + f(pool.candidate(i)) * w)
}

impl MousasSolver {
    fn check(&self) -> Result<(), BlendError> {
        let ok = self.neighbours >= 1
            && self.max_neighbours >= self.neighbours
            && self.start_weight.is_finite()
            && self.start_weight >= 0.0
            && self.heading_weight_m_per_deg.is_finite()
            && self.heading_weight_m_per_deg >= 0.0
            && self.max_subsets >= 1
            && self.min_weight.is_finite()
            && self.min_weight <= 0.0;
        if ok {
            Ok(())
        } else {
            Err(BlendError::BadSettings(format!("{self:?}")))
        }
    }

    /// The blend polygon for one joint.
    fn polygon(
        &self,
        pool: &Pool<'_>,
        joint: PolygonJoint,
        x: DVec2,
        target: &LocalTarget,
    ) -> Polygon {
        let point = |c: &Candidate| match joint {
            PolygonJoint::Ankle => c.params.ankle_xz(),
            PolygonJoint::Toe => c.params.toe_xz(),
        };
        let start = DVec2::new(target.start.x, target.start.z);
        let theta = target.end_heading_deg;
        let n = pool.len();
        let size = n.min(4);
        let need = size / 2;
        let mut k = self.neighbours.max(4).min(n);
        let mut items: Vec<Item>;
        loop {
            let near = match joint {
                PolygonJoint::Ankle => pool.nearest_ankle(x, k),
                PolygonJoint::Toe => pool.nearest_toe(x, k),
            };
            items = near
                .iter()
                .map(|&(idx, d)| {
                    let c = pool.candidate(idx);
                    let dh = wrap_deg(c.params.heading_deg - theta);
                    Item {
                        idx,
                        p: point(c),
                        cost: d
                            + self.start_weight * (c.start_xz() - start).length()
                            + self.heading_weight_m_per_deg * dh.abs(),
                        low: dh <= 1e-9,
                        high: dh >= -1e-9,
                    }
                })
                .collect();
            items.sort_by(|a, b| a.cost.total_cmp(&b.cost).then(a.idx.cmp(&b.idx)));
            if let Some(p) = self.search(&items, x, size, need, true, joint) {
                return p;
            }
            if k >= n || k >= self.max_neighbours {
                break;
            }
            k = (2 * k).min(n).min(self.max_neighbours);
        }
        if let Some(p) = self.search(&items, x, size, need, false, joint) {
            return p;
        }
        // Not enclosed: the closest point of the searched candidates' hull.
        let pts: Vec<DVec2> = items.iter().map(|i| i.p).collect();
        let (examples, weights): (Vec<usize>, Vec<f64>) = match closest_on_hull(&pts, x) {
            Some((w, _)) => w.into_iter().map(|(i, w)| (items[i].idx, w)).unzip(),
            None => (vec![items.first().map_or(0, |i| i.idx)], vec![1.0]),
        };
        let (low, high) = examples.iter().fold((false, false), |acc, &i| {
            let dh = wrap_deg(pool.candidate(i).params.heading_deg - theta);
            (acc.0 || dh <= 1e-9, acc.1 || dh >= -1e-9)
        });
        Polygon {
            joint,
            examples,
            weights,
            encloses_position: false,
            encloses_heading: low && high,
        }
    }

    fn search(
        &self,
        items: &[Item],
        x: DVec2,
        size: usize,
        need: usize,
        heading: bool,
        joint: PolygonJoint,
    ) -> Option<Polygon> {
        if items.len() < size || size == 0 {
            return None;
        }
        let pts: Vec<DVec2> = items.iter().map(|i| i.p).collect();
        if !encloses(&pts, x) {
            return None;
        }
        if heading {
            let lows = items.iter().filter(|i| i.low).count();
            let highs = items.iter().filter(|i| i.high).count();
            if lows < need || highs < need || (size == 1 && !(items[0].low && items[0].high)) {
                return None;
            }
        }
        let need = if size == 1 { 1 } else { need };
        let mut s = Search::new(items, x, (size, need), heading, self.max_subsets);
        if size == 4 {
            s.quads();
        } else {
            s.run(0, &mut Vec::with_capacity(size), 0.0, (0, 0));
        }

        let (_, chosen) = s.best?;
        let pts: Vec<DVec2> = chosen.iter().map(|&i| items[i].p).collect();
        let weights = match mean_value_weights(&pts, x) {
            Some(w) => w,
            None => {
                // Numerically on the boundary: the closest point of the polygon.
                let (w, _) = closest_on_hull(&pts, x)?;
                let mut full = vec![0.0; pts.len()];
                for (i, v) in w {
                    full[i] = v;
                }
                full
            }
        };
        Some(Polygon {
            joint,
            examples: chosen.iter().map(|&i| items[i].idx).collect(),
            weights,
            encloses_position: true,
            encloses_heading: heading,
        })
    }
}

/// Solves Eq. (3) for `v`: least squares over the rows of the ankle and
/// toe errors of the two blends (centred on the targets) with `Σ v = 1`
/// enforced exactly by eliminating `v_2 = 1 − v_1`:
/// `(e_foot − e_toe) v_1 = −e_toe`, through the SVD pseudo-inverse.
fn mix(e_foot: [f64; 4], e_toe: [f64; 4]) -> [f64; 2] {
    let a = DMatrix::<f64>::from_fn(4, 1, |r, _| e_foot[r] - e_toe[r]);
    let b = DVector::<f64>::from_fn(4, |r, _| -e_toe[r]);
    if a.norm() < 1e-12 {
        // Both blends land the same way: mix them equally.
        return [0.5, 0.5];
    }
    let v1 = match crate::idw::pinv(a) {
        Ok(p) => (p * b)[0],
        Err(_) => 0.5,
    };
    let v1 = if v1.is_finite() {
        v1.clamp(0.0, 1.0)
    } else {
        0.5
    };
    [v1, 1.0 - v1]
}

impl BlendSolver for MousasSolver {
    fn name(&self) -> &str {
        "mousas2014"
    }

    /// 5 cm and 16° (45° without `exact_heading`) for targets inside the
    /// examples ([`crate::conformance::inside_target`]): declared, not
    /// derived: about 30% above the largest errors seen.
    ///
    /// Why: `docs/decisions/blend-solver-tolerance.md`.
    fn tolerance(&self) -> Tolerance {
        if self.exact_heading {
            Tolerance {
                position_m: 0.05,
                heading_deg: 16.0,
            }
        } else {
            Tolerance {
                position_m: 0.05,
                heading_deg: 45.0,
            }
        }
    }

    fn select(&self, target: &LocalTarget, pool: &Pool<'_>) -> Result<Selection, BlendError> {
        self.check()?;
        let a = DVec2::new(target.end.x, target.end.z);
        let foot = self.polygon(pool, PolygonJoint::Ankle, a, target);
        let length: f64 = foot
            .examples
            .iter()
            .zip(&foot.weights)
            .map(|(&i, &w)| w * pool.candidate(i).params.foot_length())
            .sum();
        let h = target.end_heading_deg.to_radians();
        let t = a + DVec2::new(h.sin(), h.cos()) * length;
        let toe = self.polygon(pool, PolygonJoint::Toe, t, target);
        let ankle_of = |c: &Candidate| c.params.ankle_xz();
        let toe_of = |c: &Candidate| c.params.toe_xz();
        let (fa, ft) = (
            blend_point(&foot, pool, ankle_of),
            blend_point(&foot, pool, toe_of),
        );
        let (ta, tt) = (
            blend_point(&toe, pool, ankle_of),
            blend_point(&toe, pool, toe_of),
        );
        let e_foot = [fa.x - a.x, fa.y - a.y, ft.x - t.x, ft.y - t.y];
        let e_toe = [ta.x - a.x, ta.y - a.y, tt.x - t.x, tt.y - t.y];
        let v = mix(e_foot, e_toe);
        let mut examples: Vec<ExampleWeight> = Vec::with_capacity(8);
        for (poly, vk) in [(&foot, v[0]), (&toe, v[1])] {
            for (&i, &w) in poly.examples.iter().zip(&poly.weights) {
                let u = vk * w;
                if u == 0.0 {
                    continue;
                }
                match examples.iter_mut().find(|e| e.candidate == i) {
                    Some(e) => e.weight += u,
                    None => examples.push(ExampleWeight {
                        candidate: i,
                        step: pool.candidate(i).step.id,
                        weight: u,
                    }),
                }
            }
        }
        let sum: f64 = examples.iter().map(|e| e.weight).sum();
        if !(sum.is_finite() && sum > 0.0) {
            return Err(BlendError::BadSelection(format!("weights sum to {sum}")));
        }
        for e in &mut examples {
            e.weight /= sum;
        }
        let mut enclosed = foot.encloses_position && toe.encloses_position;
        if self.exact_heading && examples.len() > 1 {
            let hat: Vec<f64> = examples.iter().map(|e| e.weight).collect();
            let points: Vec<(DVec2, DVec2)> = examples
                .iter()
                .map(|e| {
                    let c = pool.candidate(e.candidate);
                    (c.params.ankle_xz(), c.params.toe_xz())
                })
                .collect();
            let (w, exact) = crate::idw::project(&hat, &points, a, t, self.min_weight);
            for (e, w) in examples.iter_mut().zip(w) {
                e.weight = w;
            }
            enclosed = enclosed && exact;
        }
        Ok(Selection {
            examples,
            enclosed,
            target_toe: DVec3::new(t.x, 0.0, t.y),
            polygons: vec![foot, toe],
            mix: Some(v),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Items sorted by cost, as `polygon` gives them to the search.
    fn items(points: &[(f64, f64, f64, i8)]) -> Vec<Item> {
        let mut v: Vec<Item> = points
            .iter()
            .enumerate()
            .map(|(idx, &(x, z, cost, side))| Item {
                idx,
                p: DVec2::new(x, z),
                cost,
                low: side <= 0,
                high: side >= 0,
            })
            .collect();
        v.sort_by(|a, b| a.cost.total_cmp(&b.cost).then(a.idx.cmp(&b.idx)));
        v
    }

    fn best(items: &[Item], heading: bool, triangles: bool) -> Option<(f64, Vec<usize>)> {
        let mut s = Search::new(items, DVec2::ZERO, (4, 2), heading, usize::MAX);
        if triangles {
            s.quads();
        } else {
            s.run(0, &mut Vec::with_capacity(4), 0.0, (0, 0));
        }
        s.best
    }

    proptest! {
        /// The search over triangles finds the polygon the exhaustive
        /// depth-first search over every subset of four finds: the same
        /// vertices, the same cost, with and without the heading criterion.
        #[test]
        fn the_triangle_search_finds_the_cheapest_polygon(
            points in prop::collection::vec(
                (-1.0..1.0f64, -1.0..1.0f64, 0.0..2.0f64, -1i8..=1),
                4..24,
            ),
            heading in any::<bool>(),
        ) {
            let items = items(&points);
            prop_assert_eq!(best(&items, heading, true), best(&items, heading, false));
        }
    }

    #[test]
    fn the_triangle_search_keeps_the_heading_criterion() {
        // The target at the origin; the cheapest enclosing four are all on
        // the low side, so the criterion has to take the dearer high ones.
        let pts = [
            (1.0, 0.0, 0.1, -1),
            (-1.0, 1.0, 0.2, -1),
            (-1.0, -1.0, 0.3, -1),
            (0.0, 1.0, 0.4, -1),
            (2.0, 0.1, 1.0, 1),
            (-2.0, 2.0, 1.1, 1),
            (-2.0, -2.0, 1.2, 1),
        ];
        let items = items(&pts);
        let (cost, q) = best(&items, false, true).unwrap();
        assert_eq!((q.clone(), (cost * 10.0).round()), (vec![0, 1, 2, 3], 10.0));
        let (cost, q) = best(&items, true, true).unwrap();
        let low_only = q.iter().filter(|&&i| !items[i].high).count();
        let high_only = q.iter().filter(|&&i| !items[i].low).count();
        assert_eq!((low_only, high_only), (2, 2), "{q:?}");
        assert_eq!(best(&items, true, false), Some((cost, q)));
    }

    #[test]
    fn mix_prefers_the_blend_with_the_smaller_error() {
        // The foot blend is exact for the ankle and 2 cm off at the toe; the
        // toe blend is exact at the toe and 2 cm off at the ankle, in the
        // same direction: the optimum is half-way.
        let v = mix([0.0, 0.0, 0.02, 0.0], [0.02, 0.0, 0.0, 0.0]);
        assert!((v[0] - 0.5).abs() < 1e-9, "{v:?}");
        // A toe blend that is also exact for the ankle wins outright.
        let v = mix([0.0, 0.0, 0.02, 0.0], [0.0, 0.0, 0.0, 0.0]);
        assert!(v[1] > 1.0 - 1e-6, "{v:?}");
        // Both exact: any mix, sums to 1, no NaN.
        let v = mix([0.0; 4], [0.0; 4]);
        assert!((v[0] + v[1] - 1.0).abs() < 1e-12 && v.iter().all(|x| x.is_finite()));
    }
}
