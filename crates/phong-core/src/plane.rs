//! A plane `Ax + By + Cz + D = 0`, checked and normalised once: the shadow plane as the
//! scene, the viewer, the renderer and the shadow code all use it.

use glam::{DVec3, DVec4};

/// Why `(A, B, C, D)` is not a plane.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum PlaneError {
    /// A component is NaN or infinite.
    #[error("the plane {0} has a component that is not finite")]
    NotFinite(DVec4),
    /// The normal `(A, B, C)` is zero (or so short that its length is not a normal f64,
    /// which dividing by it would overflow).
    #[error("the plane {0} has a zero normal (A, B, C)")]
    ZeroNormal(DVec4),
}

/// A plane with a unit normal: `dot(normal, x) + offset = 0`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plane {
    normal: DVec3,
    offset: f64,
}

impl Plane {
    /// The plane `(A, B, C, D)` scaled to a unit normal (its side is kept). The
    /// components are first divided by the largest of `|A|, |B|, |C|`, so that a plane
    /// of 1e300 (whose length would overflow) or of 1e-300 is the same plane as `(A, B,
    /// C, D) / 1e300`; a `D` that this takes past f64's range is refused as a zero
    /// normal (the plane is at infinity).
    pub fn new(abcd: DVec4) -> Result<Self, PlaneError> {
        if !abcd.is_finite() {
            return Err(PlaneError::NotFinite(abcd));
        }
        let largest = abcd.truncate().abs().max_element();
        if largest == 0.0 {
            return Err(PlaneError::ZeroNormal(abcd));
        }
        let scaled = abcd / largest;
        let length = scaled.truncate().length();
        let offset = scaled.w / length;
        if !offset.is_finite() {
            return Err(PlaneError::ZeroNormal(abcd));
        }
        Ok(Self {
            normal: scaled.truncate() / length,
            offset,
        })
    }

    /// `(A, B, C, D)` with `(A, B, C)` of unit length.
    #[must_use]
    pub fn abcd(&self) -> DVec4 {
        self.normal.extend(self.offset)
    }

    /// The unit normal `(A, B, C)`.
    #[must_use]
    pub fn normal(&self) -> DVec3 {
        self.normal
    }

    /// `D` for the unit normal.
    #[must_use]
    pub fn offset(&self) -> f64 {
        self.offset
    }

    /// The signed distance of `x` from the plane (positive on the normal's side).
    #[must_use]
    pub fn distance(&self, x: DVec3) -> f64 {
        self.normal.dot(x) + self.offset
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn planes_are_normalised_and_bad_ones_refused() {
        let plane = Plane::new(DVec4::new(0.0, 2.0, 0.0, -4.0)).expect("a plane");
        assert_eq!(plane.abcd(), DVec4::new(0.0, 1.0, 0.0, -2.0));
        assert_eq!(plane.distance(DVec3::new(5.0, 3.0, 1.0)), 1.0);
        // The same as dividing the four components by the normal's length.
        let tilted = DVec4::new(1.0, 2.0, 3.0, 4.0);
        let length = tilted.truncate().length();
        let normalised = Plane::new(tilted).expect("a plane").abcd();
        assert!((normalised - tilted / length).abs().max_element() <= 4.0 * f64::EPSILON);
        // Huge and tiny planes are the same plane, though their length over- or
        // underflows.
        for scale in [1e300, 1e-300] {
            let scaled = Plane::new(tilted * scale).expect("a plane").abcd();
            assert!((scaled - normalised).abs().max_element() <= 4.0 * f64::EPSILON);
        }
        for bad in [
            DVec4::new(0.0, 0.0, 0.0, 1.0),
            DVec4::new(1e-320, 0.0, 0.0, 1.0),
        ] {
            assert_eq!(Plane::new(bad), Err(PlaneError::ZeroNormal(bad)));
        }
        let nan = DVec4::new(f64::NAN, 1.0, 0.0, 0.0);
        assert!(matches!(Plane::new(nan), Err(PlaneError::NotFinite(_))));
        assert!(Plane::new(DVec4::new(0.0, f64::INFINITY, 0.0, 0.0)).is_err());
    }
}
