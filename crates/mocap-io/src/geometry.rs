//! The small geometry every crate shares, defined once: yaw angles in the
//! project's convention (degrees about +Y, 0° facing +Z, 90° facing +X, so a
//! heading `h` faces `(sin h, 0, cos h)`), angle wrapping, and the
//! smoothstep ease.

use glam::DVec3;

/// Wraps an angle to (−180, 180] degrees.
pub fn wrap_deg(a: f64) -> f64 {
    let mut a = a % 360.0;
    if a > 180.0 {
        a -= 360.0;
    } else if a <= -180.0 {
        a += 360.0;
    }
    a
}

/// Wraps an angle to (−π, π] radians.
pub fn wrap_rad(x: f64) -> f64 {
    let t = std::f64::consts::TAU;
    let y = x.rem_euclid(t);
    if y > std::f64::consts::PI { y - t } else { y }
}

/// Yaw (degrees) of a direction's horizontal part: 0 = +Z, 90 = +X.
pub fn yaw_deg(v: DVec3) -> f64 {
    v.x.atan2(v.z).to_degrees()
}

/// [`yaw_deg`] of a direction that has a horizontal part: `None` for a
/// vertical or zero vector (horizontal length ≤ 1e-9 of its length).
pub fn horizontal_yaw_deg(v: DVec3) -> Option<f64> {
    let horizontal = v.x.hypot(v.z);
    (horizontal > 1e-9 * v.length().max(1e-300)).then(|| v.x.atan2(v.z).to_degrees())
}

/// The smoothstep ease `3x² − 2x³` of `x` clamped to [0, 1]: 0 at 0, 1 at
/// 1, flat at both ends.
pub fn smoothstep(x: f64) -> f64 {
    let x = x.clamp(0.0, 1.0);
    x * x * (3.0 - 2.0 * x)
}

/// The horizontal unit direction of a yaw: `(sin h, 0, cos h)`.
pub fn heading_dir(h_deg: f64) -> DVec3 {
    let h = h_deg.to_radians();
    DVec3::new(h.sin(), 0.0, h.cos())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn conventions() {
        assert_eq!(wrap_deg(190.0), -170.0);
        assert_eq!(wrap_deg(-180.0), 180.0);
        assert_eq!(wrap_deg(540.0), 180.0);
        assert!((yaw_deg(DVec3::X) - 90.0).abs() < 1e-12);
        assert!(yaw_deg(DVec3::Z).abs() < 1e-12);
        assert!((heading_dir(90.0) - DVec3::X).length() < 1e-12);
        for h in [-170.0, -45.0, 0.0, 30.0, 179.0] {
            assert!((yaw_deg(heading_dir(h)) - h).abs() < 1e-9);
        }
    }
}
