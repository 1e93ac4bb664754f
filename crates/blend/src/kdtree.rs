//! A small static k-d tree for k-nearest-neighbour queries over the
//! candidates' end positions (and, for the step-space solver, over a
//! four-dimensional step feature).
//!
//! Built once per candidate group (`O(n log n)`), queried in `O(log n + k)`
//! on average: the balanced tree is stored implicitly in one permuted array
//! (node = a range, split at its median on the axis of largest spread), so a
//! query allocates only its result.

/// A static k-d tree over `D`-dimensional points, each with a payload index.
#[derive(Debug, Clone, Default)]
pub struct KdTree<const D: usize> {
    /// Points in tree order.
    points: Vec<[f64; D]>,
    /// Payload of each point, in tree order.
    ids: Vec<usize>,
    /// Split axis of the node whose median is at this position (ranges of
    /// `LEAF` or fewer points are scanned and have no split).
    axes: Vec<u8>,
}

const LEAF: usize = 8;

fn dist2<const D: usize>(a: &[f64; D], b: &[f64; D]) -> f64 {
    let mut s = 0.0;
    for k in 0..D {
        let d = a[k] - b[k];
        s += d * d;
    }
    s
}

impl<const D: usize> KdTree<D> {
    /// Builds the tree. Points with a non-finite coordinate are left out.
    pub fn new(items: impl IntoIterator<Item = ([f64; D], usize)>) -> KdTree<D> {
        let mut v: Vec<([f64; D], usize)> = items
            .into_iter()
            .filter(|(p, _)| p.iter().all(|c| c.is_finite()))
            .collect();
        let mut axes = vec![0u8; v.len()];
        build(&mut v, &mut axes, 0);
        KdTree {
            points: v.iter().map(|(p, _)| *p).collect(),
            ids: v.iter().map(|(_, i)| *i).collect(),
            axes,
        }
    }

    /// Number of points.
    #[cfg(test)]
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// The `k` nearest points to `q` as `(payload, squared distance)`,
    /// nearest first (ties by payload). A non-finite query gives nothing.
    pub fn nearest(&self, q: &[f64; D], k: usize) -> Vec<(usize, f64)> {
        let mut best: Vec<(f64, usize)> = Vec::with_capacity(k + 1);
        if k == 0 || !q.iter().all(|c| c.is_finite()) {
            return Vec::new();
        }
        self.search(0, self.points.len(), q, k, &mut best);
        best.into_iter().map(|(d, i)| (i, d)).collect()
    }

    fn offer(&self, i: usize, q: &[f64; D], k: usize, best: &mut Vec<(f64, usize)>) {
        let d = dist2(&self.points[i], q);
        let id = self.ids[i];
        if best.len() == k {
            match best.last() {
                Some(&(worst, wid)) if (d, id) < (worst, wid) => {
                    best.pop();
                }
                _ => return,
            }
        }
        let pos = best.partition_point(|&(bd, bid)| (bd, bid) < (d, id));
        best.insert(pos, (d, id));
    }

    fn search(&self, lo: usize, hi: usize, q: &[f64; D], k: usize, best: &mut Vec<(f64, usize)>) {
        if hi - lo <= LEAF {
            for i in lo..hi {
                self.offer(i, q, k, best);
            }
            return;
        }
        let mid = lo + (hi - lo) / 2;
        let axis = self.axes[mid] as usize;
        let delta = q[axis] - self.points[mid][axis];
        let (near, far) = if delta < 0.0 {
            ((lo, mid), (mid + 1, hi))
        } else {
            ((mid + 1, hi), (lo, mid))
        };
        self.search(near.0, near.1, q, k, best);
        self.offer(mid, q, k, best);
        let worst = if best.len() < k {
            f64::INFINITY
        } else {
            best.last().map_or(f64::INFINITY, |b| b.0)
        };
        if delta * delta <= worst {
            self.search(far.0, far.1, q, k, best);
        }
    }
}

fn build<const D: usize>(v: &mut [([f64; D], usize)], axes: &mut [u8], depth: usize) {
    let n = v.len();
    if n <= LEAF {
        return;
    }
    // Axis of largest spread.
    let mut axis = depth % D;
    let mut spread = -1.0;
    for k in 0..D {
        let (mut mn, mut mx) = (f64::INFINITY, f64::NEG_INFINITY);
        for (p, _) in v.iter() {
            mn = mn.min(p[k]);
            mx = mx.max(p[k]);
        }
        if mx - mn > spread {
            spread = mx - mn;
            axis = k;
        }
    }
    let mid = n / 2;
    v.select_nth_unstable_by(mid, |a, b| {
        a.0[axis].total_cmp(&b.0[axis]).then(a.1.cmp(&b.1))
    });
    axes[mid] = axis as u8;
    let (left, rest) = v.split_at_mut(mid);
    let (laxes, raxes) = axes.split_at_mut(mid);
    build(left, laxes, depth + 1);
    build(&mut rest[1..], &mut raxes[1..], depth + 1);
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used)] // test code
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn nearest_equals_brute_force(
            pts in proptest::collection::vec((-5.0f64..5.0, -5.0f64..5.0), 0..300),
            q in (-6.0f64..6.0, -6.0f64..6.0),
            k in 0usize..20,
        ) {
            let tree = KdTree::<2>::new(pts.iter().enumerate().map(|(i, p)| ([p.0, p.1], i)));
            let got = tree.nearest(&[q.0, q.1], k);
            let mut all: Vec<(f64, usize)> = pts.iter().enumerate()
                .map(|(i, p)| (dist2(&[p.0, p.1], &[q.0, q.1]), i)).collect();
            all.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            all.truncate(k);
            let want: Vec<(usize, f64)> = all.into_iter().map(|(d, i)| (i, d)).collect();
            prop_assert_eq!(got, want);
        }
    }

    #[test]
    fn non_finite_points_and_queries_are_ignored() {
        let tree = KdTree::<2>::new([([0.0, 0.0], 0), ([f64::NAN, 1.0], 1), ([1.0, 1.0], 2)]);
        assert_eq!(tree.len(), 2);
        assert!(tree.nearest(&[f64::NAN, 0.0], 3).is_empty());
        let ids: Vec<usize> = tree.nearest(&[0.9, 0.9], 3).iter().map(|x| x.0).collect();
        assert_eq!(ids, [2, 0]);
    }
}
