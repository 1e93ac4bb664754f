//! Yaw angles in the project's convention: degrees about +Y, 0° facing +Z,
//! 90° facing +X, so a heading `h` faces `(sin h, 0, cos h)`.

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

/// Yaw (degrees) of a direction's horizontal part: 0 = +Z, 90 = +X.
pub fn yaw_deg(v: DVec3) -> f64 {
    v.x.atan2(v.z).to_degrees()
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
