//! The lighting equation (`lighting-model.md`, section 2) written once and instantiated
//! at two precisions: [`crate::reference`] (f64, the reference everything is measured
//! against) and [`crate::scalar`] (f32, one vertex at a time: what a straightforward
//! single-precision implementation gives, for the speed-against-error report).
//!
//! Inputs are the single-precision parameters of [`crate::Lighting`], promoted to the
//! module's precision.

/// Defines the evaluation of the lighting equation in the invoking module for one
/// floating-point type: `$real` the scalar, `$V3`/`$V4` glam's vectors of it, `$to_v3`
/// and `$to_v4` the conversions from glam's f32 `Vec3`/`Vec4`.
macro_rules! lighting_equation {
    ($real:ident, $V3:ident, $V4:ident, $to_v3:expr, $to_v4:expr) => {
        use glam::{$V3, $V4};

        use $crate::params::{Falloff, Light, Lighting, Material};

        /// The lit colour of one face side.
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct SideColor {
            /// Primary colour: emission, ambient, diffuse (and specular unless separate).
            /// Its alpha is the material's diffuse alpha.
            pub primary: $V4,
            /// Secondary colour: the specular sum when separate specular is on, else zero.
            /// Its alpha is always 0.
            pub secondary: $V4,
        }

        impl SideColor {
            /// Both colours clamped to `[0, 1]`, as OpenGL clamps before rasterisation.
            #[must_use]
            pub fn clamped(self) -> Self {
                Self {
                    primary: self.primary.clamp($V4::ZERO, $V4::ONE),
                    secondary: self.secondary.clamp($V4::ZERO, $V4::ONE),
                }
            }
        }

        /// The lit colours of one vertex.
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct VertexColor {
            /// Front side: front material, the normal as given.
            pub front: SideColor,
            /// Back side (only with two-sided lighting): back material, negated normal.
            pub back: Option<SideColor>,
        }

        impl VertexColor {
            /// Both sides clamped to `[0, 1]`.
            #[must_use]
            pub fn clamped(self) -> Self {
                Self {
                    front: self.front.clamped(),
                    back: self.back.map(SideColor::clamped),
                }
            }
        }

        /// Cosine of a spot cutoff in degrees, exact at 0 and 90 degrees so that the cone
        /// edge test `c < cos(cutoff)` is decided as the model says on the boundaries.
        #[must_use]
        pub fn cos_cutoff(cutoff_deg: $real) -> $real {
            if cutoff_deg == 90.0 {
                0.0
            } else if cutoff_deg == 0.0 {
                1.0
            } else {
                cutoff_deg.to_radians().cos()
            }
        }

        /// `sin^2` of a spot cutoff in degrees, exact at 90 degrees: the cone test of
        /// narrow cones, well conditioned near the axis (see `batch::NARROW_CONE_DEG`).
        #[must_use]
        pub fn sin2_cutoff(cutoff_deg: $real) -> $real {
            if cutoff_deg == 90.0 {
                1.0
            } else {
                cutoff_deg.to_radians().sin().powi(2)
            }
        }

        /// `base^exponent` with the limit `0^0 = 1` (and `x^0 = 1` for every `x`).
        #[must_use]
        pub fn pow_limit(base: $real, exponent: $real) -> $real {
            if exponent == 0.0 {
                1.0
            } else {
                base.powf(exponent)
            }
        }

        /// Evaluates the lighting equation at one eye-space vertex; the result is unclamped.
        ///
        /// The normal is used as given unless `lighting.normalize` is set.
        #[must_use]
        pub fn evaluate_vertex(lighting: &Lighting, position: $V3, normal: $V3) -> VertexColor {
            let normal = if lighting.normalize {
                normal.normalize_or_zero()
            } else {
                normal
            };
            let front = evaluate_side(lighting, &lighting.materials.front, position, normal);
            let back = lighting
                .model
                .two_side
                .then(|| evaluate_side(lighting, &lighting.materials.back, position, -normal));
            VertexColor { front, back }
        }

        fn rgb(v: glam::Vec4) -> $V3 {
            $to_v3(v.truncate())
        }

        /// One side: `emission + ambient_model * ambient_material + sum over lights`.
        fn evaluate_side(lighting: &Lighting, material: &Material, v: $V3, n: $V3) -> SideColor {
            let mut color =
                rgb(material.emission) + rgb(lighting.model.ambient) * rgb(material.ambient);
            let mut specular_sum = $V3::ZERO;
            for light in &lighting.lights {
                let c = light_contribution(light, material, lighting.model.local_viewer, v, n);
                color += c.ambient_and_diffuse;
                specular_sum += c.specular;
            }
            let (primary, secondary) = if lighting.model.separate_specular {
                (color, specular_sum)
            } else {
                (color + specular_sum, $V3::ZERO)
            };
            SideColor {
                primary: without_nan(primary).extend(<$real>::from(material.diffuse.w)),
                secondary: without_nan(secondary).extend(0.0),
            }
        }

        /// Opposite saturated contributions (`+inf + -inf`, only possible with `a0 = 0` at
        /// `d = 0`) cancel to 0 rather than producing NaN.
        fn without_nan(v: $V3) -> $V3 {
            $V3::from_array(v.to_array().map(|x| if x.is_nan() { 0.0 } else { x }))
        }

        struct Contribution {
            ambient_and_diffuse: $V3,
            specular: $V3,
        }

        /// The direction towards the light and the distance to it (`None` for directional lights).
        /// The direction is zero when it is undefined (vertex exactly at the light).
        fn direction_to_light(light: &Light, v: $V3) -> ($V3, Option<$real>) {
            let p = $to_v4(light.position);
            if p.w == 0.0 {
                (p.truncate().normalize_or_zero(), None)
            } else {
                let to_light = p.truncate() / p.w - v;
                let d = to_light.length();
                let l = if d > 0.0 { to_light / d } else { $V3::ZERO };
                (l, Some(d))
            }
        }

        /// The distance term of `light` at `distance` (`None`: a directional light):
        /// `1 / (a0 + a1 d + a2 d^2)` for positional lights (may be `+inf` when the
        /// denominator is 0), 1 for directional lights; with glTF falloff KHR's windowed
        /// inverse square (`+inf` at `d = 0`). The one place this formula is written: the
        /// renderer's light culling and the viewer's plot call it.
        #[must_use]
        pub fn attenuation(light: &Light, distance: Option<$real>) -> $real {
            match (distance, light.falloff) {
                (None, _) => 1.0,
                (Some(d), Falloff::Gl) => {
                    let a0 = <$real>::from(light.constant_attenuation);
                    let a1 = <$real>::from(light.linear_attenuation);
                    let a2 = <$real>::from(light.quadratic_attenuation);
                    1.0 / (a0 + a1 * d + a2 * d * d)
                }
                (Some(d), Falloff::Gltf { range, .. }) => {
                    let window = range.map_or(1.0, |r| khr_range_window(d, <$real>::from(r)));
                    if window == 0.0 { 0.0 } else { window / (d * d) }
                }
            }
        }

        /// `cos(x) - cos(y)` computed as `2 sin((x+y)/2) sin((y-x)/2)`, without cancellation
        /// for close angles (radians).
        #[must_use]
        pub fn cos_difference(x: $real, y: $real) -> $real {
            2.0 * ((x + y) / 2.0).sin() * ((y - x) / 2.0).sin()
        }

        /// KHR_lights_punctual's recommended range window `clamp(1 - (d / range)^4, 0, 1)`.
        #[must_use]
        pub fn khr_range_window(d: $real, range: $real) -> $real {
            (1.0 - (d / range).powi(4)).clamp(0.0, 1.0)
        }

        /// KHR_lights_punctual's smooth cone factor `t^2` at angle `theta` from the axis
        /// (radians): `t = clamp((cos theta - cos outer) / (cos inner - cos outer), 0, 1)`,
        /// 0 from the outer angle on, a hard edge when `inner >= outer`.
        #[must_use]
        pub fn khr_cone(theta: $real, inner: $real, outer: $real) -> $real {
            if theta >= outer {
                return 0.0;
            }
            if inner >= outer {
                return 1.0;
            }
            let t = (cos_difference(theta, outer) / cos_difference(inner, outer)).clamp(0.0, 1.0);
            t * t
        }

        /// The spot factor: 1 without a cone; 0 outside it; `max(c, 0)^exponent` inside,
        /// the boundary `c = cos(cutoff)` included (glTF falloff: KHR's smooth `t^2`). At the
        /// apex (`d = 0`, direction undefined) the vertex counts as inside with factor 1.
        fn spot_factor(light: &Light, l: $V3, distance: Option<$real>) -> $real {
            if !light.is_spot() || distance == Some(0.0) {
                return 1.0;
            }
            let axis = $to_v3(light.spot_direction).normalize();
            cone_factor(light, (-l).dot(axis))
        }

        /// The spot factor of a spot light at `c`, the cosine of the angle between its
        /// axis and the direction from the light: 0 outside the cutoff, `max(c,
        /// 0)^exponent` inside (glTF falloff: KHR's smooth `t^2`). The viewer's plot of
        /// the cone calls it.
        #[must_use]
        pub fn cone_factor(light: &Light, c: $real) -> $real {
            if c < cos_cutoff(<$real>::from(light.spot_cutoff)) {
                return 0.0;
            }
            match light.falloff {
                Falloff::Gl => pow_limit(c.max(0.0), <$real>::from(light.spot_exponent)),
                Falloff::Gltf { inner_cone, .. } => {
                    let outer = <$real>::from(light.spot_cutoff).to_radians();
                    let inner = <$real>::from(inner_cone).to_radians();
                    khr_cone(c.clamp(-1.0, 1.0).acos(), inner, outer)
                }
            }
        }

        /// Multiplies a colour by a factor that may be `+inf`, keeping zero components zero
        /// (so an infinite attenuation saturates positive terms and never makes NaN).
        fn scale_saturating(color: $V3, factor: $real) -> $V3 {
            $V3::from_array(
                color
                    .to_array()
                    .map(|c| if c == 0.0 { 0.0 } else { c * factor }),
            )
        }

        fn light_contribution(
            light: &Light,
            material: &Material,
            local_viewer: bool,
            v: $V3,
            n: $V3,
        ) -> Contribution {
            let (l, distance) = direction_to_light(light, v);
            let factor = attenuation(light, distance) * spot_factor(light, l, distance);
            if factor == 0.0 {
                return Contribution {
                    ambient_and_diffuse: $V3::ZERO,
                    specular: $V3::ZERO,
                };
            }
            let ambient = rgb(light.ambient) * rgb(material.ambient);
            let n_dot_l = n.dot(l);
            let diffuse = n_dot_l.max(0.0) * rgb(light.diffuse) * rgb(material.diffuse);
            let to_eye = if local_viewer {
                (-v).normalize_or_zero()
            } else {
                $V3::Z
            };
            let specular = if n_dot_l > 0.0 && to_eye != $V3::ZERO {
                let half = (l + to_eye).normalize_or_zero();
                if half == $V3::ZERO {
                    // Halfway vector undefined (L + Obs = 0).
                    $V3::ZERO
                } else {
                    let n_dot_h = n.dot(half).max(0.0);
                    pow_limit(n_dot_h, <$real>::from(material.shininess))
                        * rgb(light.specular)
                        * rgb(material.specular)
                }
            } else {
                $V3::ZERO
            };
            Contribution {
                ambient_and_diffuse: scale_saturating(ambient + diffuse, factor),
                specular: scale_saturating(specular, factor),
            }
        }
    };
}

pub(crate) use lighting_equation;
