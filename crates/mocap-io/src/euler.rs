//! Euler angles ↔ quaternions for any BVH channel order.
//!
//! BVH rotation channels are intrinsic rotations applied in the order they are
//! listed: for `Zrotation Xrotation Yrotation` the local rotation is
//! `R = Rz(z) · Rx(x) · Ry(y)` (a vector is rotated by `Ry` first). Angles are
//! in degrees. A joint may list one, two or three rotation axes.

use crate::skeleton::Axis;
use glam::{DMat3, DQuat};

/// The quaternion of a rotation of `degrees` about `axis`.
pub fn axis_rotation(axis: Axis, degrees: f64) -> DQuat {
    DQuat::from_axis_angle(axis.unit(), degrees.to_radians())
}

/// Composes intrinsic rotations listed in order (`R = R_1 · R_2 · …`).
pub fn from_euler(rotations: impl IntoIterator<Item = (Axis, f64)>) -> DQuat {
    rotations
        .into_iter()
        .fold(DQuat::IDENTITY, |q, (axis, deg)| {
            q * axis_rotation(axis, deg)
        })
}

/// Decomposes `q` into three intrinsic angles (degrees) about `order[0]`,
/// `order[1]`, `order[2]`, so that `from_euler(order ⨯ angles) == q` (up to
/// quaternion sign). The axes must be distinct. In gimbal lock (middle angle
/// at ±90°) the third angle is set to 0 and the first absorbs the rest.
pub(crate) fn to_euler(q: DQuat, order: [Axis; 3]) -> [f64; 3] {
    let [i, j, k] = order.map(Axis::index);
    let m = DMat3::from_quat(q.normalize());
    // m(row, col); glam matrices are column-major.
    let at = |r: usize, c: usize| m.col(c)[r];
    // +1 for the cyclic orders XYZ, YZX, ZXY; −1 for the others.
    let s = if (j + 3 - i) % 3 == 1 { 1.0 } else { -1.0 };
    let sin_b = (s * at(i, k)).clamp(-1.0, 1.0);
    let b = sin_b.asin();
    let cos_b = (at(j, k).powi(2) + at(k, k).powi(2)).sqrt();
    let (a, c) = if cos_b > 1e-9 {
        (
            (-s * at(j, k)).atan2(at(k, k)),
            (-s * at(i, j)).atan2(at(i, i)),
        )
    } else {
        ((s * at(k, j)).atan2(at(j, j)), 0.0)
    };
    [a.to_degrees(), b.to_degrees(), c.to_degrees()]
}

/// Decomposes `q` into angles for an arbitrary list of rotation axes. With
/// three distinct axes this is exact; with fewer it keeps only the listed
/// components of the three-axis decomposition in that order (exact when the
/// rotation only turns about the listed axes).
pub(crate) fn to_euler_partial(q: DQuat, axes: &[Axis]) -> Vec<f64> {
    let mut order = [Axis::X, Axis::Y, Axis::Z];
    let mut n = 0;
    for &a in axes {
        if n < 3 && !order[..n].contains(&a) {
            order[n] = a;
            n += 1;
        }
    }
    for a in Axis::ALL {
        if n < 3 && !order[..n].contains(&a) {
            order[n] = a;
            n += 1;
        }
    }
    let angles = to_euler(q, order);
    axes.iter()
        .map(|a| {
            order
                .iter()
                .position(|o| o == a)
                .map(|p| angles[p])
                .unwrap_or(0.0)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    const ORDERS: [[Axis; 3]; 6] = [
        [Axis::X, Axis::Y, Axis::Z],
        [Axis::X, Axis::Z, Axis::Y],
        [Axis::Y, Axis::X, Axis::Z],
        [Axis::Y, Axis::Z, Axis::X],
        [Axis::Z, Axis::X, Axis::Y],
        [Axis::Z, Axis::Y, Axis::X],
    ];

    fn same_rotation(a: DQuat, b: DQuat) -> bool {
        a.dot(b).abs() > 1.0 - 1e-10
    }

    #[test]
    fn single_axis_matches_glam() {
        let q = from_euler([(Axis::Z, 90.0)]);
        let v = q * glam::DVec3::X;
        assert!((v - glam::DVec3::Y).length() < 1e-12);
    }

    #[test]
    fn intrinsic_order_is_listed_order() {
        // R = Rz(90) · Rx(90): a vector is rotated about X first.
        let q = from_euler([(Axis::Z, 90.0), (Axis::X, 90.0)]);
        let v = q * glam::DVec3::Y; // Rx(90)·Y = Z; Rz(90)·Z = Z
        assert!((v - glam::DVec3::Z).length() < 1e-12);
        let v = q * glam::DVec3::Z; // Rx(90)·Z = −Y; Rz(90)·(−Y) = X
        assert!((v - glam::DVec3::X).length() < 1e-12);
    }

    #[test]
    fn gimbal_lock_round_trips() {
        for order in ORDERS {
            for b in [90.0, -90.0] {
                let q = from_euler([(order[0], 30.0), (order[1], b), (order[2], 20.0)]);
                let e = to_euler(q, order);
                let back = from_euler([(order[0], e[0]), (order[1], e[1]), (order[2], e[2])]);
                assert!(same_rotation(q, back), "{order:?} {e:?}");
            }
        }
    }

    proptest! {
        #[test]
        fn euler_round_trip_every_order(
            o in 0usize..6,
            a in -180.0f64..180.0,
            b in -89.9f64..89.9,
            c in -180.0f64..180.0,
        ) {
            let order = ORDERS[o];
            let q = from_euler([(order[0], a), (order[1], b), (order[2], c)]);
            let e = to_euler(q, order);
            // With the middle angle inside (−90°, 90°) the decomposition is unique.
            prop_assert!((e[0] - a).abs() < 1e-6 || (e[0] - a).abs() > 359.99, "{e:?} vs {a} {b} {c}");
            prop_assert!((e[1] - b).abs() < 1e-6);
            prop_assert!((e[2] - c).abs() < 1e-6 || (e[2] - c).abs() > 359.99);
            let back = from_euler([(order[0], e[0]), (order[1], e[1]), (order[2], e[2])]);
            prop_assert!(same_rotation(q, back));
        }

        #[test]
        fn quat_round_trip_every_order(
            o in 0usize..6,
            x in -1.0f64..1.0, y in -1.0f64..1.0, z in -1.0f64..1.0, w in -1.0f64..1.0,
        ) {
            let q = DQuat::from_xyzw(x, y, z, w);
            prop_assume!(q.length() > 1e-3);
            let q = q.normalize();
            let order = ORDERS[o];
            let e = to_euler(q, order);
            let back = from_euler([(order[0], e[0]), (order[1], e[1]), (order[2], e[2])]);
            prop_assert!(same_rotation(q, back), "{q:?} {e:?} {back:?}");
        }
    }
}
