//! Exact rational line-plane intersection: the oracle the shadow projection is measured
//! against (every f64 is a rational, so the shadow of f64 inputs is computed exactly).

use crate::{PlanarShadow, ShadowLight};
use glam::{DVec3, DVec4};
use num_bigint::BigInt;
use num_rational::BigRational;
use num_traits::{Signed, ToPrimitive, Zero};

/// f64 unit roundoff.
const EPS: f64 = f64::EPSILON / 2.0;

/// `x` as an exact rational (0 for NaN or infinities, which the studies never pass).
#[must_use]
pub fn rational(x: f64) -> BigRational {
    BigRational::from_float(x).unwrap_or_default()
}

/// Exact Cartesian shadow of `x` for the plane and homogeneous light as given, or `None`
/// where there is none (the rules of section 5), computed in rational arithmetic.
#[must_use]
pub fn exact_shadow(plane: DVec4, light: DVec4, x: DVec3) -> Option<[BigRational; 3]> {
    let p: Vec<BigRational> = plane.to_array().iter().map(|&v| rational(v)).collect();
    let l: Vec<BigRational> = light.to_array().iter().map(|&v| rational(v)).collect();
    let xs: Vec<BigRational> = x.to_array().iter().map(|&v| rational(v)).collect();
    let dot_px = &p[0] * &xs[0] + &p[1] * &xs[1] + &p[2] * &xs[2] + &p[3];
    let dot_pl = &p[0] * &l[0] + &p[1] * &l[1] + &p[2] * &l[2] + &p[3] * &l[3];
    if dot_pl.is_zero() {
        return None;
    }
    // Heights relative to the light's side: X casts when 0 <= h_X < h_L (point) or h_X >= 0.
    let zero = BigRational::zero();
    let oriented_x = if dot_pl.is_negative() {
        -dot_px.clone()
    } else {
        dot_px.clone()
    };
    if l[3].is_zero() {
        if oriented_x < zero {
            return None;
        }
    } else {
        // Height of the Cartesian light: dot_pl / w.
        let h_l = &dot_pl / &l[3];
        let h_l_oriented = if dot_pl.is_negative() {
            -h_l.clone()
        } else {
            h_l.clone()
        };
        let h_l_oriented = h_l_oriented.abs();
        if oriented_x < zero || oriented_x >= h_l_oriented {
            return None;
        }
    }
    // M X = dot(P, L) X - dot(P, X) L, with X = (x, 1).
    let hom: Vec<BigRational> = (0..4)
        .map(|i| {
            let xi = if i < 3 {
                xs[i].clone()
            } else {
                BigRational::from_integer(BigInt::from(1))
            };
            &dot_pl * xi - &dot_px * &l[i]
        })
        .collect();
    Some([&hom[0] / &hom[3], &hom[1] / &hom[3], &hom[2] / &hom[3]])
}

/// Euclidean distance of `a` from the exact point, rounded to f64.
#[must_use]
pub fn distance(a: DVec3, exact: &[BigRational; 3]) -> f64 {
    let mut sum = 0.0;
    for (k, e) in exact.iter().enumerate() {
        let diff = rational(a[k]) - e;
        let d = diff.to_f64().unwrap_or(f64::INFINITY);
        sum += d * d;
    }
    sum.sqrt()
}

/// The bound stated in the module documentation of [`crate::shadow`]:
/// `16 eps kappa (|X| + |L| + |D| + |S|)` with `kappa = 1 + |X - L| / n.(L - X)` for a
/// point light and `1 + 1 / n.l` for a directional one (`|L|` is 0 for a directional light).
#[must_use]
pub fn stated_bound(shadow: &PlanarShadow, x: DVec3, s: DVec3) -> f64 {
    let plane = shadow.plane();
    let n = plane.truncate();
    let (light_size, kappa) = match shadow.light() {
        ShadowLight::Point(l) => (l.length(), 1.0 + (x - l).length() / n.dot(l - x)),
        ShadowLight::Directional(_) => (0.0, 1.0 + 1.0 / shadow.light_height()),
    };
    16.0 * EPS * kappa * (x.length() + light_size + plane.w.abs() + s.length())
}
