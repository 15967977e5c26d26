//! A light made ready for the loops: eye-space geometry in f32, the products of its
//! colours with the material's, the cone's cosine or sine squared, and the variant of
//! the loop that evaluates it (what the light does not use is not computed).

use glam::DVec3;

use super::{AttenuationKind, LightVariant, PowerPlan};
use crate::params::{Light, Material};
use crate::reference::{self, cos_cutoff, sin2_cutoff};

/// Light and material products of one side, as the loops use them.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct SideProducts {
    pub(super) ambient: [f32; 3],
    pub(super) diffuse: [f32; 3],
    pub(super) specular: [f32; 3],
}

/// A light prepared for the loops: eye-space geometry in f32 and colour products.
#[derive(Clone, Copy, Debug)]
pub(super) struct PreparedLight {
    pub(super) variant: LightVariant,
    pub(super) directional: bool,
    /// Position `xyz / w`, or the unit direction towards a directional light.
    pub(super) position: [f32; 3],
    /// Unit halfway vector of a directional light for the viewer at infinity (or zero
    /// when undefined).
    pub(super) half: [f32; 3],
    pub(super) attenuation: [f32; 3],
    /// Negated unit spot axis: `c = dot(L, neg_axis)`.
    pub(super) neg_axis: [f32; 3],
    pub(super) cos_cutoff: f32,
    /// `sin^2(cutoff)`, for the cone test of narrow cones.
    pub(super) sin2_cutoff: f32,
    /// Cutoff below [`NARROW_CONE_DEG`]: the cone test compares `sin^2` of the angle
    /// (`|L x axis|^2`, no cancellation) instead of its cosine, which rounds to 1 in f32
    /// for cones narrower than about 0.014 degrees.
    pub(super) narrow_cone: bool,
    /// How the spot exponent is applied.
    pub(super) spot_power: PowerPlan,
    pub(super) sides: [SideProducts; 2],
}

/// The RGB product of two colours.
fn mul3(a: glam::Vec4, b: glam::Vec4) -> [f32; 3] {
    (a.truncate() * b.truncate()).to_array()
}

/// Prepares `light` for `materials` (two-sided or not); `specialize` false keeps it on
/// the general loop.
pub(super) fn prepare_light(
    light: &Light,
    materials: &[Material; 2],
    two_side: bool,
    specialize: bool,
) -> PreparedLight {
    let directional = light.is_directional();
    let p = light.position.as_dvec4();
    let (position, half) = if directional {
        let l = p.truncate().normalize_or_zero();
        (l, (l + DVec3::Z).normalize_or_zero())
    } else {
        (p.truncate() / p.w, DVec3::ZERO)
    };
    let spot = light.is_spot();
    let neg_axis = if spot {
        -light.spot_direction.as_dvec3().normalize()
    } else {
        DVec3::ZERO
    };
    // A directional light's spot factor is the same at every vertex: fold it into its
    // colours (the general loop evaluates it per vertex instead).
    let colour_scale = if directional && spot && specialize {
        let c = position.dot(neg_axis);
        if c < cos_cutoff(f64::from(light.spot_cutoff)) {
            0.0
        } else {
            reference::pow_limit(c.max(0.0), f64::from(light.spot_exponent))
        }
    } else {
        1.0
    };
    let sides = [0, 1].map(|s| {
        let m = materials[s];
        let scale = |v: [f32; 3]| v.map(|c| (f64::from(c) * colour_scale) as f32);
        SideProducts {
            ambient: scale(mul3(light.ambient, m.ambient)),
            diffuse: scale(mul3(light.diffuse, m.diffuse)),
            specular: scale(mul3(light.specular, m.specular)),
        }
    });
    let used_sides = if two_side { 2 } else { 1 };
    let specular = sides[..used_sides].iter().any(|s| s.specular != [0.0; 3]);
    let attenuation = if !light.is_attenuated() {
        AttenuationKind::None
    } else if light.constant_attenuation > 0.0 {
        AttenuationKind::Finite
    } else {
        AttenuationKind::Saturating
    };
    let dark = sides[..used_sides]
        .iter()
        .all(|s| s.ambient == [0.0; 3] && s.diffuse == [0.0; 3] && s.specular == [0.0; 3]);
    let variant = if !specialize {
        LightVariant::General
    } else if dark {
        LightVariant::Dark
    } else if directional {
        LightVariant::Directional { specular }
    } else {
        LightVariant::Positional {
            attenuation,
            spot,
            specular,
        }
    };
    PreparedLight {
        variant,
        directional,
        position: position.as_vec3().to_array(),
        half: half.as_vec3().to_array(),
        attenuation: [
            light.constant_attenuation,
            light.linear_attenuation,
            light.quadratic_attenuation,
        ],
        neg_axis: neg_axis.as_vec3().to_array(),
        // No cone: everything is inside, and the exponent is ignored.
        cos_cutoff: if spot {
            cos_cutoff(f64::from(light.spot_cutoff)) as f32
        } else {
            -2.0
        },
        sin2_cutoff: sin2_cutoff(f64::from(light.spot_cutoff)) as f32,
        narrow_cone: spot && light.spot_cutoff < NARROW_CONE_DEG,
        spot_power: PowerPlan::new(if spot { light.spot_exponent } else { 0.0 }),
        sides,
    }
}

/// Spot cutoffs below this many degrees are tested by `sin^2` (well conditioned near the
/// axis), the others by the cosine (well conditioned near 90 degrees).
pub const NARROW_CONE_DEG: f32 = 60.0;
