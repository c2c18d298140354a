//! WGS84 geodetic coordinates to metres in a local east-north-up (ENU) frame, by the exact
//! closed formulas (no projection, no series):
//!
//! ```text
//! a = 6378137 m, f = 1/298.257223563, e² = f(2 − f)
//! N(φ) = a / √(1 − e² sin²φ)                                     (prime vertical radius)
//! X = (N + h) cos φ cos λ,  Y = (N + h) cos φ sin λ,  Z = (N(1 − e²) + h) sin φ   (ECEF)
//! d = (X, Y, Z) − (X₀, Y₀, Z₀)
//! east  = −sin λ₀·d_X + cos λ₀·d_Y
//! north = −sin φ₀ cos λ₀·d_X − sin φ₀ sin λ₀·d_Y + cos φ₀·d_Z
//! up    =  cos φ₀ cos λ₀·d_X + cos φ₀ sin λ₀·d_Y + sin φ₀·d_Z
//! ```
//!
//! with φ the latitude, λ the longitude, h the height above the ellipsoid and (φ₀, λ₀, h₀) the
//! frame's tangent point. `up` includes the Earth's curvature (about −785 m at 100 km). In f64
//! the ECEF differences lose about 1e-9 m.

use glam::DVec3;

/// WGS84 semi-major axis, metres.
pub const A: f64 = 6_378_137.0;
/// WGS84 flattening.
pub const F: f64 = 1.0 / 298.257_223_563;

/// Earth-centred, Earth-fixed coordinates (metres) of latitude `lat`, longitude `lon` (degrees)
/// and height `h` (metres above the ellipsoid).
pub fn ecef(lat: f64, lon: f64, h: f64) -> DVec3 {
    let e2 = F * (2.0 - F);
    let (sp, cp) = lat.to_radians().sin_cos();
    let (sl, cl) = lon.to_radians().sin_cos();
    let n = A / (1.0 - e2 * sp * sp).sqrt();
    DVec3::new(
        (n + h) * cp * cl,
        (n + h) * cp * sl,
        (n * (1.0 - e2) + h) * sp,
    )
}

/// A local east-north-up frame tangent to the ellipsoid at one point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    origin: DVec3,
    east: DVec3,
    north: DVec3,
    up: DVec3,
}

impl Frame {
    /// The frame at latitude `lat`, longitude `lon` (degrees), height `h` (metres).
    pub fn at(lat: f64, lon: f64, h: f64) -> Frame {
        let (sp, cp) = lat.to_radians().sin_cos();
        let (sl, cl) = lon.to_radians().sin_cos();
        Frame {
            origin: ecef(lat, lon, h),
            east: DVec3::new(-sl, cl, 0.0),
            north: DVec3::new(-sp * cl, -sp * sl, cp),
            up: DVec3::new(cp * cl, cp * sl, sp),
        }
    }

    /// `[east, north, up]` in metres of a point.
    pub fn enu(&self, lat: f64, lon: f64, h: f64) -> [f64; 3] {
        let d = ecef(lat, lon, h) - self.origin;
        [self.east.dot(d), self.north.dot(d), self.up.dot(d)]
    }
}

/// A point of the frame as a scene writes it, rounded to micrometres (far below any fix's
/// accuracy; the JSON stays short): `[east, north, up]`, or `[east, north]` unless `three_d`.
pub fn metres(e: f64, n: f64, u: f64, three_d: bool) -> crate::scene::Coords {
    let r = |x: f64| (x * 1e6).round() / 1e6;
    match three_d {
        true => crate::scene::Coords::from(&[r(e), r(n), r(u)][..]),
        false => crate::scene::Coords::from(&[r(e), r(n)][..]),
    }
}

/// `Err((what, value, limit))` unless `lat` is in [−90, 90] and `lon` in [−180, 180] degrees.
pub fn check_degrees(lat: f64, lon: f64) -> Result<(), (&'static str, f64, f64)> {
    if !(-90.0..=90.0).contains(&lat) {
        return Err(("latitude", lat, 90.0));
    }
    if !(-180.0..=180.0).contains(&lon) {
        return Err(("longitude", lon, 180.0));
    }
    Ok(())
}
