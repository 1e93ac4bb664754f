//! Plane geometry on the ground (x, z): enclosure tests, mean value
//! coordinates, closest points on a convex hull.

use glam::DVec2;

/// Lengths below this (metres) are zero.
pub const EPS: f64 = 1e-9;

/// Twice the signed area of `a b c` (> 0 counter-clockwise in (x, z)).
pub fn orient(a: DVec2, b: DVec2, c: DVec2) -> f64 {
    (b - a).perp_dot(c - a)
}

/// True when `p` is in the closed triangle `a b c` (any orientation,
/// degenerate triangles included as segments).
pub fn in_triangle(p: DVec2, a: DVec2, b: DVec2, c: DVec2) -> bool {
    // Orientation tolerance relative to the squared size (no square roots
    // on the fast path: this is the inner test of the polygon search).
    let sizes = [(b - a).length_squared(), (c - a).length_squared()];
    let sides = [orient(a, b, p), orient(b, c, p), orient(c, a, p)];
    in_triangle_from(p, [a, b, c], sides, sizes)
}

/// [`in_triangle`] from its parts: `sides` = `orient(a, b, p)`,
/// `orient(b, c, p)`, `orient(c, a, p)`; `sizes` = `|b − a|²`, `|c − a|²`.
pub(crate) fn in_triangle_from(
    p: DVec2,
    [a, b, c]: [DVec2; 3],
    [d1, d2, d3]: [f64; 3],
    sizes: [f64; 2],
) -> bool {
    let tol = EPS * (sizes[0] + sizes[1] + 1.0);
    let neg = d1 < -tol || d2 < -tol || d3 < -tol;
    let pos = d1 > tol || d2 > tol || d3 > tol;
    if neg && pos {
        return false;
    }
    if orient(a, b, c).abs() > tol {
        return true;
    }
    // Degenerate (collinear) triangle: on one of its segments.
    on_segment(p, a, b) || on_segment(p, b, c) || on_segment(p, c, a)
}

/// True when `p` lies on the closed segment `a b`.
pub fn on_segment(p: DVec2, a: DVec2, b: DVec2) -> bool {
    let (q, _) = closest_on_segment(p, a, b);
    (q - p).length() <= EPS * (b - a).length().max(1.0)
}

/// The point of segment `a b` closest to `p`, and its parameter `t`
/// (`a + t (b − a)`, `t ∈ [0, 1]`).
pub fn closest_on_segment(p: DVec2, a: DVec2, b: DVec2) -> (DVec2, f64) {
    let ab = b - a;
    let l2 = ab.length_squared();
    if l2 <= EPS * EPS {
        return (a, 0.0);
    }
    let t = ((p - a).dot(ab) / l2).clamp(0.0, 1.0);
    (a + ab * t, t)
}

/// True when `p` is inside the convex hull of `points` (closed). For up to
/// four points (a blend polygon) by Carathéodory's theorem in the plane:
/// when some three of them (or fewer) contain it; beyond that against the
/// hull's edges.
pub fn encloses(points: &[DVec2], p: DVec2) -> bool {
    let n = points.len();
    match n {
        0 => false,
        1 => (points[0] - p).length() <= EPS,
        2 => on_segment(p, points[0], points[1]),
        3 | 4 => {
            for i in 0..n {
                for j in i + 1..n {
                    for k in j + 1..n {
                        if in_triangle(p, points[i], points[j], points[k]) {
                            return true;
                        }
                    }
                }
            }
            false
        }
        _ => {
            let hull = convex_hull(points);
            if hull.len() < 3 {
                return hull.len() == 2 && on_segment(p, points[hull[0]], points[hull[1]]);
            }
            let m = hull.len();
            (0..m).all(|e| {
                let (a, b) = (points[hull[e]], points[hull[(e + 1) % m]]);
                orient(a, b, p) >= -EPS * (b - a).length().max(1.0)
            })
        }
    }
}

/// Mean value coordinates (Floater 2003) of `p` with respect to `points`,
/// taken as the polygon that visits them in angular order around `p`.
///
/// When `p` is inside their convex hull that polygon is star-shaped with
/// respect to `p`, so every weight is positive, the weights sum to 1 and
/// reproduce `p` exactly (linear precision), and they vary smoothly with
/// `p`. A `p` on a vertex gets that vertex alone, a `p` on an edge between
/// angular neighbours the linear weights of that edge. Returns `None` when
/// `p` is not enclosed or the input is not finite.
pub fn mean_value_weights(points: &[DVec2], p: DVec2) -> Option<Vec<f64>> {
    let n = points.len();
    if n == 0 || !p.is_finite() || points.iter().any(|q| !q.is_finite()) {
        return None;
    }
    let mut w = vec![0.0; n];
    let d: Vec<DVec2> = points.iter().map(|q| *q - p).collect();
    let r: Vec<f64> = d.iter().map(|v| v.length()).collect();
    // On a vertex.
    if let Some(i) = (0..n).min_by(|&a, &b| r[a].total_cmp(&r[b]))
        && r[i] <= EPS
    {
        w[i] = 1.0;
        return Some(w);
    }
    if !encloses(points, p) {
        return None;
    }
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| {
        let aa = d[a].y.atan2(d[a].x);
        let ab = d[b].y.atan2(d[b].x);
        aa.total_cmp(&ab).then(a.cmp(&b))
    });
    // tan(α_i / 2) for the angle between consecutive vertices (in angular
    // order), = sin α / (1 + cos α).
    let mut t = vec![0.0; n];
    for k in 0..n {
        let (i, j) = (order[k], order[(k + 1) % n]);
        let cross = d[i].perp_dot(d[j]);
        let denom = r[i] * r[j] + d[i].dot(d[j]);
        if denom <= EPS * r[i] * r[j] {
            // α = π: p is on the segment between i and j.
            if cross.abs() <= EPS * r[i] * r[j] {
                let s = r[i] + r[j];
                w[i] = r[j] / s;
                w[j] = r[i] / s;
                return Some(w);
            }
            if cross < 0.0 {
                return None;
            }
            // α just below π (p inside, very near that edge, as in a thin
            // triangle): 1 + cos α cancels, so take the same tangent as
            // (1 − cos α) / sin α, which is well conditioned there.
            t[k] = (r[i] * r[j] - d[i].dot(d[j])) / cross;
        } else {
            t[k] = cross / denom;
        }
        if i == j {
            t[k] = 0.0;
        }
    }
    let mut sum = 0.0;
    for k in 0..n {
        let i = order[k];
        let prev = t[(k + n - 1) % n];
        w[i] = (prev + t[k]) / r[i];
        sum += w[i];
    }
    if !(sum.is_finite() && sum > 0.0) {
        return None;
    }
    for x in &mut w {
        *x /= sum;
    }
    Some(w)
}

/// Indices of the convex hull of `points` in counter-clockwise order
/// (Andrew's monotone chain); collinear points are left out.
pub fn convex_hull(points: &[DVec2]) -> Vec<usize> {
    let mut idx: Vec<usize> = (0..points.len())
        .filter(|&i| points[i].is_finite())
        .collect();
    idx.sort_by(|&a, &b| {
        points[a]
            .x
            .total_cmp(&points[b].x)
            .then(points[a].y.total_cmp(&points[b].y))
            .then(a.cmp(&b))
    });
    idx.dedup_by(|a, b| (points[*a] - points[*b]).length() <= EPS);
    if idx.len() < 3 {
        return idx;
    }
    let mut hull: Vec<usize> = Vec::with_capacity(2 * idx.len());
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &usize>> = if pass == 0 {
            Box::new(idx.iter())
        } else {
            Box::new(idx.iter().rev())
        };
        for &i in iter {
            while hull.len() >= start + 2
                && orient(
                    points[hull[hull.len() - 2]],
                    points[hull[hull.len() - 1]],
                    points[i],
                ) <= 0.0
            {
                hull.pop();
            }
            hull.push(i);
        }
        hull.pop();
    }
    hull
}

/// Sparse weights: `(index, weight)`.
pub type Weights = Vec<(usize, f64)>;

/// The point of the convex hull of `points` closest to `p`, as weights
/// `(index, weight)` on at most two points (an edge or a vertex) and the
/// point itself. `p` inside the hull gives `p` with mean value weights on
/// the hull. Empty input gives `None`.
pub fn closest_on_hull(points: &[DVec2], p: DVec2) -> Option<(Weights, DVec2)> {
    let hull = convex_hull(points);
    match hull.len() {
        0 => None,
        1 => Some((vec![(hull[0], 1.0)], points[hull[0]])),
        _ => {
            let hp: Vec<DVec2> = hull.iter().map(|&i| points[i]).collect();
            if hp.len() >= 3
                && let Some(w) = mean_value_weights(&hp, p)
            {
                return Some((hull.iter().copied().zip(w).collect(), p));
            }
            let m = hull.len();
            let mut best: Option<(f64, Weights, DVec2)> = None;
            let edges = if m == 2 { 1 } else { m };
            for e in 0..edges {
                let (i, j) = (hull[e], hull[(e + 1) % m]);
                let (q, t) = closest_on_segment(p, points[i], points[j]);
                let d = (q - p).length();
                if best.as_ref().is_none_or(|b| d < b.0) {
                    let w = if t <= 0.0 {
                        vec![(i, 1.0)]
                    } else if t >= 1.0 {
                        vec![(j, 1.0)]
                    } else {
                        vec![(i, 1.0 - t), (j, t)]
                    };
                    best = Some((d, w, q));
                }
            }
            best.map(|(_, w, q)| (w, q))
        }
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used)] // test code
    use super::*;
    use proptest::prelude::*;

    fn pt() -> impl Strategy<Value = DVec2> {
        (-1.0f64..1.0, -1.0f64..1.0).prop_map(|(x, y)| DVec2::new(x, y))
    }

    proptest! {
        #[test]
        fn mean_value_weights_are_positive_and_reproduce_the_point(
            pts in proptest::collection::vec(pt(), 3..7),
            c in proptest::collection::vec(0.01f64..1.0, 7),
        ) {
            // A point strictly inside the hull: a convex combination.
            let s: f64 = c[..pts.len()].iter().sum();
            let p = pts.iter().zip(&c).fold(DVec2::ZERO, |acc, (q, w)| acc + *q * (*w / s));
            let w = mean_value_weights(&pts, p).unwrap();
            let sum: f64 = w.iter().sum();
            prop_assert!((sum - 1.0).abs() < 1e-9);
            prop_assert!(w.iter().all(|x| *x >= -1e-12));
            let q = pts.iter().zip(&w).fold(DVec2::ZERO, |acc, (v, x)| acc + *v * *x);
            prop_assert!((q - p).length() < 1e-9, "{q} vs {p}");
        }

        #[test]
        fn closest_on_hull_is_on_the_hull_and_no_farther_than_any_point(
            pts in proptest::collection::vec(pt(), 1..12),
            p in (-3.0f64..3.0, -3.0f64..3.0).prop_map(|(x, y)| DVec2::new(x, y)),
        ) {
            let (w, q) = closest_on_hull(&pts, p).unwrap();
            let sum: f64 = w.iter().map(|x| x.1).sum();
            prop_assert!((sum - 1.0).abs() < 1e-9);
            let r = w.iter().fold(DVec2::ZERO, |acc, (i, x)| acc + pts[*i] * *x);
            prop_assert!((r - q).length() < 1e-9);
            for v in &pts {
                prop_assert!((q - p).length() <= (*v - p).length() + 1e-9);
            }
        }
    }

    #[test]
    fn vertex_edge_and_outside_cases() {
        let sq = [
            DVec2::new(0.0, 0.0),
            DVec2::new(1.0, 0.0),
            DVec2::new(1.0, 1.0),
            DVec2::new(0.0, 1.0),
        ];
        assert_eq!(
            mean_value_weights(&sq, DVec2::new(1.0, 1.0)).unwrap(),
            [0.0, 0.0, 1.0, 0.0]
        );
        let e = mean_value_weights(&sq, DVec2::new(0.25, 0.0)).unwrap();
        assert!(
            (e[0] - 0.75).abs() < 1e-12 && (e[1] - 0.25).abs() < 1e-12,
            "{e:?}"
        );
        let c = mean_value_weights(&sq, DVec2::new(0.5, 0.5)).unwrap();
        assert!(c.iter().all(|x| (x - 0.25).abs() < 1e-12), "{c:?}");
        assert!(mean_value_weights(&sq, DVec2::new(1.5, 0.5)).is_none());
        assert!(encloses(&sq, DVec2::new(0.999, 0.001)));
        assert!(!encloses(&sq, DVec2::new(-0.001, 0.5)));
    }
}
