//! Planar projected shadows (`lighting-model.md`, section 4): the 4x4 shadow matrix
//! `M = dot(P, L) I - L P^T` and a numerically careful projection of points.
//!
//! # Formulation and error bound
//!
//! [`shadow_matrix`] is the textbook matrix, built in f64 from the values as given.
//! [`PlanarShadow`] is what phong projects with:
//!
//! 1. the plane is normalised (`|(A, B, C)| = 1`) and oriented so the light is on its
//!    positive side; the light is made Cartesian (`xyz / w`) or, for `w = 0`, a unit
//!    direction towards the light;
//! 2. a point `X` at height `h_X = n.X + D` casts a shadow only when
//!    `0 <= h_X < h_L` (point light at height `h_L`) or `h_X >= 0` (directional light);
//! 3. the shadow is `S = X + h_X / (n.(L - X)) (X - L)` for a point light, where the
//!    denominator is the dot product of the difference vector (no cancellation of two
//!    large heights), and `S = X - h_X / (n.l) l` for a directional light;
//! 4. the light is reported in the plane when `|h_L|` is within the rounding error of
//!    computing it (`8 eps (|n||L| + |D|)`), and a directional light as grazing when
//!    `n.l <= 8 eps`: both cast no shadow, with [`ShadowError`] saying so.
//!
//! Measured against exact rational line-plane intersection of the same f64 inputs
//! (tests in `tests/shadow.rs`), the projected point satisfies
//! `|S - S_exact| <= 16 eps kappa (|X| + |L| + |D| + |S|)` with `eps = 2^-53` and the
//! condition number `kappa = 1 + |X - L| / n.(L - X)` (point light) or `1 + 1 / n.l`
//! (directional): the reciprocal cosine between the ray and the plane normal, which
//! grows as the point approaches the light's height or the ray grazes the plane (the
//! shadow itself moves off to infinity there).
//!
//! For the GPU, [`PlanarShadow::matrix_about`] builds the matrix for coordinates taken
//! relative to a local origin (the scene centre), so that single-precision vertex
//! coordinates near 1e6 keep their precision.

use glam::{DMat4, DVec3, DVec4};

use crate::plane::Plane;

/// Why a light casts no planar shadow, or the inputs are unusable.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum ShadowError {
    /// A plane or light component is NaN or infinite.
    #[error("shadow input is not finite: plane {plane}, light {light}")]
    NotFinite {
        /// The plane as given.
        plane: DVec4,
        /// The light as given.
        light: DVec4,
    },
    /// The plane's normal `(A, B, C)` is zero.
    #[error("the shadow plane {plane} has a zero normal (A, B, C)")]
    ZeroPlaneNormal {
        /// The plane as given.
        plane: DVec4,
    },
    /// The light is `(0, 0, 0, 0)`: neither a point nor a direction.
    #[error("the light position {light} is zero: neither a point nor a direction")]
    ZeroLight {
        /// The light as given.
        light: DVec4,
    },
    /// `dot(P, L) = 0` within rounding: the light lies in the plane, the matrix is
    /// degenerate and no shadow is drawn.
    #[error(
        "the light lies in the shadow plane (height {height:e} is within rounding of 0): no shadow"
    )]
    LightInPlane {
        /// The light's signed distance from the normalised plane.
        height: f64,
    },
    /// A directional light parallel to the plane (within rounding): every shadow is at
    /// infinity and none is drawn.
    #[error(
        "the directional light grazes the shadow plane (cosine {cosine:e} to the plane normal): no shadow"
    )]
    GrazingLight {
        /// Cosine between the light direction and the plane normal.
        cosine: f64,
    },
}

/// The shadow matrix `M = dot(P, L) I - L P^T` exactly as the formula reads, for the plane
/// `P = (A, B, C, D)` and the homogeneous light `L`; apply it to homogeneous points
/// (never as an affine transform). Degenerate (rank < 3) when `dot(P, L) = 0`.
#[must_use]
pub fn shadow_matrix(plane: DVec4, light: DVec4) -> DMat4 {
    let d = plane.dot(light);
    // Column j of L P^T is L * P[j].
    DMat4::from_diagonal(DVec4::splat(d))
        - DMat4::from_cols(
            light * plane.x,
            light * plane.y,
            light * plane.z,
            light * plane.w,
        )
}

/// Where the light is, after normalisation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ShadowLight {
    /// A point light at this Cartesian position.
    Point(DVec3),
    /// A directional light; the unit vector points towards the light.
    Directional(DVec3),
}

/// A light and a shadow plane prepared for projecting points; see the module docs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlanarShadow {
    /// Unit plane normal, oriented towards the light.
    normal: DVec3,
    /// Plane offset for the unit normal.
    offset: f64,
    light: ShadowLight,
    /// Height of a point light over the plane, or `n.l` of a directional light (> 0).
    light_height: f64,
}

const EPS: f64 = f64::EPSILON / 2.0;

impl PlanarShadow {
    /// Normalises `plane` and `light` and checks the degenerate cases.
    pub fn new(plane: DVec4, light: DVec4) -> Result<Self, ShadowError> {
        if !plane.is_finite() || !light.is_finite() {
            return Err(ShadowError::NotFinite { plane, light });
        }
        let unit = Plane::new(plane).map_err(|_| ShadowError::ZeroPlaneNormal { plane })?;
        let (mut normal, mut offset) = (unit.normal(), unit.offset());
        let (shadow_light, height, rounding) = if light.w == 0.0 {
            let dir = light.truncate().normalize_or_zero();
            if dir == DVec3::ZERO {
                return Err(ShadowError::ZeroLight { light });
            }
            (ShadowLight::Directional(dir), normal.dot(dir), 8.0 * EPS)
        } else {
            let p = light.truncate() / light.w;
            let rounding = 8.0 * EPS * (p.abs().dot(normal.abs()) + offset.abs());
            (ShadowLight::Point(p), normal.dot(p) + offset, rounding)
        };
        if height.abs() <= rounding {
            return Err(match shadow_light {
                ShadowLight::Point(_) => ShadowError::LightInPlane { height },
                ShadowLight::Directional(_) => ShadowError::GrazingLight { cosine: height },
            });
        }
        if height < 0.0 {
            normal = -normal;
            offset = -offset;
        }
        Ok(Self {
            normal,
            offset,
            light: shadow_light,
            light_height: height.abs(),
        })
    }

    /// The normalised plane `(n, D)`, oriented towards the light.
    #[must_use]
    pub fn plane(&self) -> DVec4 {
        self.normal.extend(self.offset)
    }

    /// The normalised light.
    #[must_use]
    pub fn light(&self) -> ShadowLight {
        self.light
    }

    /// Height of the point light above the plane, or the cosine between a directional
    /// light and the plane normal; always positive.
    #[must_use]
    pub fn light_height(&self) -> f64 {
        self.light_height
    }

    fn light_homogeneous(&self) -> DVec4 {
        match self.light {
            ShadowLight::Point(p) => p.extend(1.0),
            ShadowLight::Directional(d) => d.extend(0.0),
        }
    }

    /// The shadow matrix of the normalised plane and light (same projection as
    /// [`shadow_matrix`] of the inputs, up to scale).
    #[must_use]
    pub fn matrix(&self) -> DMat4 {
        shadow_matrix(self.plane(), self.light_homogeneous())
    }

    /// The shadow matrix for coordinates relative to `origin`: it maps `X - origin` to
    /// the shadow of `X` minus `origin`. Built in f64, so that casting it to f32 for the
    /// GPU keeps the precision of coordinates near `origin`.
    #[must_use]
    pub fn matrix_about(&self, origin: DVec3) -> DMat4 {
        let plane = self.normal.extend(self.offset + self.normal.dot(origin));
        let light = match self.light {
            ShadowLight::Point(p) => (p - origin).extend(1.0),
            ShadowLight::Directional(d) => d.extend(0.0),
        };
        shadow_matrix(plane, light)
    }

    /// Signed height of `x` over the oriented plane.
    #[must_use]
    pub fn height(&self, x: DVec3) -> f64 {
        self.normal.dot(x) + self.offset
    }

    /// Whether `x` casts a shadow: on the light's side of the plane (or on it) and, for a
    /// point light, strictly below the light's height.
    #[must_use]
    pub fn casts(&self, x: DVec3) -> bool {
        let h = self.height(x);
        match self.light {
            ShadowLight::Point(_) => (0.0..self.light_height).contains(&h),
            ShadowLight::Directional(_) => h >= 0.0,
        }
    }

    /// The shadow of `x` on the plane, or `None` where `x` casts none.
    #[must_use]
    pub fn project(&self, x: DVec3) -> Option<DVec3> {
        let h = self.height(x);
        let shadow = match self.light {
            ShadowLight::Point(l) => {
                if !(0.0..self.light_height).contains(&h) {
                    return None;
                }
                // Height difference from the difference vector: no cancellation.
                let rise = self.normal.dot(l - x);
                if rise.is_nan() || rise <= 0.0 {
                    return None;
                }
                x + (h / rise) * (x - l)
            }
            ShadowLight::Directional(d) => {
                if h.is_nan() || h < 0.0 {
                    return None;
                }
                x - (h / self.light_height) * d
            }
        };
        shadow.is_finite().then_some(shadow)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matrix_of_the_eval_example() {
        let m = shadow_matrix(
            DVec4::new(0.0, 0.0, 1.0, 0.0),
            DVec4::new(2.0, 4.0, 7.0, 1.0),
        );
        let rows: Vec<[f64; 4]> = (0..4).map(|r| m.row(r).to_array()).collect();
        assert_eq!(
            rows,
            vec![
                [7., 0., -2., 0.],
                [0., 7., -4., 0.],
                [0., 0., 0., 0.],
                [0., 0., -1., 7.]
            ]
        );
    }
}
