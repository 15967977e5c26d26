//! The parameters of the OpenGL 2.1 fixed-function lighting model, with their defaults
//! and legal ranges (`lighting-model.md`, section 1).
//!
//! Values are stored in single precision, as OpenGL stores them; the reference
//! evaluator promotes them to `f64`.

use glam::{Vec3, Vec4};

use crate::error::{
    LegalRange, ValidationError, check_finite, check_finite_components, check_range,
};

/// The material of one face side.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Material {
    /// Emitted colour (RGBA).
    pub emission: Vec4,
    /// Ambient reflectance (RGBA).
    pub ambient: Vec4,
    /// Diffuse reflectance (RGBA); its alpha is the lit colour's alpha.
    pub diffuse: Vec4,
    /// Specular reflectance (RGBA).
    pub specular: Vec4,
    /// Specular exponent, in `[0, 128]`.
    pub shininess: f32,
}

impl Material {
    /// OpenGL's default material.
    pub const GL_DEFAULT: Self = Self {
        emission: Vec4::new(0.0, 0.0, 0.0, 1.0),
        ambient: Vec4::new(0.2, 0.2, 0.2, 1.0),
        diffuse: Vec4::new(0.8, 0.8, 0.8, 1.0),
        specular: Vec4::new(0.0, 0.0, 0.0, 1.0),
        shininess: 0.0,
    };

    /// Checks every parameter against its legal range; paths are relative (`shininess`).
    pub fn validate(&self) -> Result<(), ValidationError> {
        check_finite_components("emission", &self.emission.to_array())?;
        check_finite_components("ambient", &self.ambient.to_array())?;
        check_finite_components("diffuse", &self.diffuse.to_array())?;
        check_finite_components("specular", &self.specular.to_array())?;
        check_range("shininess", self.shininess, LegalRange::ZeroTo128)
    }
}

impl Default for Material {
    fn default() -> Self {
        Self::GL_DEFAULT
    }
}

/// Front and back materials.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Materials {
    /// Material of front faces (and of every face without two-sided lighting).
    pub front: Material,
    /// Material of back faces under two-sided lighting.
    pub back: Material,
}

impl Materials {
    /// The same material on both sides.
    #[must_use]
    pub const fn both(material: Material) -> Self {
        Self {
            front: material,
            back: material,
        }
    }

    /// Checks both sides; paths are `front.*` and `back.*`.
    pub fn validate(&self) -> Result<(), ValidationError> {
        self.front.validate().map_err(|e| e.within("front"))?;
        self.back.validate().map_err(|e| e.within("back"))
    }
}

/// One light source, `GL_LIGHTi`, in eye space.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Light {
    /// Homogeneous position: `w = 0` is a directional light shining from `xyz`
    /// towards the origin, otherwise the light sits at `xyz / w`.
    pub position: Vec4,
    /// Ambient intensity (RGBA).
    pub ambient: Vec4,
    /// Diffuse intensity (RGBA).
    pub diffuse: Vec4,
    /// Specular intensity (RGBA).
    pub specular: Vec4,
    /// Constant attenuation `a0 >= 0`.
    pub constant_attenuation: f32,
    /// Linear attenuation `a1 >= 0`.
    pub linear_attenuation: f32,
    /// Quadratic attenuation `a2 >= 0`.
    pub quadratic_attenuation: f32,
    /// Spot axis (normalised before use; must be non-zero for a spot light).
    pub spot_direction: Vec3,
    /// Spot exponent, in `[0, 128]`.
    pub spot_exponent: f32,
    /// Spot cutoff half-angle in degrees: `[0, 90]`, or exactly 180 for no spot.
    pub spot_cutoff: f32,
    /// Distance and cone falloff: OpenGL's (the default, left out of the serde form) or
    /// glTF's exact terms.
    #[cfg_attr(
        feature = "serde",
        serde(default, skip_serializing_if = "Falloff::is_gl")
    )]
    pub falloff: Falloff,
}

/// The three kinds of GL light.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum LightKind {
    /// `w = 0`: parallel light from a direction, no distance terms.
    Directional,
    /// A positional light without a cone (cutoff 180).
    Point,
    /// A positional light with a cone.
    Spot,
}

/// Which distance and cone terms a light uses.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(tag = "model", rename_all = "snake_case"))]
pub enum Falloff {
    /// OpenGL: `1 / (a0 + a1 d + a2 d^2)` and `max(c, 0)^exponent` inside the cutoff.
    #[default]
    Gl,
    /// KHR_lights_punctual exactly, for glTF fidelity over GL fidelity: the attenuation
    /// coefficients and spot exponent are ignored; the distance term is
    /// `clamp(1 - (d / range)^4, 0, 1) / d^2` (`1 / d^2` without a range) and the cone
    /// term `t^2`, `t = clamp((c - cos(cutoff)) / (cos(inner) - cos(cutoff)), 0, 1)`
    /// (a hard edge when inner = cutoff).
    Gltf {
        /// Range beyond which the light has no effect; `None` is infinite.
        range: Option<f32>,
        /// Inner cone angle in degrees, in `[0, spot_cutoff]` (spot lights only).
        inner_cone: f32,
    },
}

impl Falloff {
    /// Whether this is OpenGL's falloff.
    #[must_use]
    pub fn is_gl(&self) -> bool {
        *self == Falloff::Gl
    }
}

impl Light {
    /// The defaults of `GL_LIGHT0`: white diffuse and specular.
    pub const GL_LIGHT0: Self = Self {
        position: Vec4::new(0.0, 0.0, 1.0, 0.0),
        ambient: Vec4::new(0.0, 0.0, 0.0, 1.0),
        diffuse: Vec4::ONE,
        specular: Vec4::ONE,
        constant_attenuation: 1.0,
        linear_attenuation: 0.0,
        quadratic_attenuation: 0.0,
        spot_direction: Vec3::new(0.0, 0.0, -1.0),
        spot_exponent: 0.0,
        spot_cutoff: 180.0,
        falloff: Falloff::Gl,
    };

    /// The defaults of `GL_LIGHT1` and every later light: black diffuse and specular.
    pub const GL_LIGHT_OTHER: Self = Self {
        diffuse: Vec4::new(0.0, 0.0, 0.0, 1.0),
        specular: Vec4::new(0.0, 0.0, 0.0, 1.0),
        ..Self::GL_LIGHT0
    };

    /// The OpenGL defaults of light number `index` (`GL_LIGHT0` differs from the others).
    #[must_use]
    pub const fn gl_default(index: usize) -> Self {
        if index == 0 {
            Self::GL_LIGHT0
        } else {
            Self::GL_LIGHT_OTHER
        }
    }

    /// A directional light (`w = 0`): no distance, no attenuation.
    #[must_use]
    pub fn is_directional(&self) -> bool {
        self.position.w == 0.0
    }

    /// Directional, point or spot.
    #[must_use]
    pub fn kind(&self) -> LightKind {
        if self.is_directional() {
            LightKind::Directional
        } else if self.is_spot() {
            LightKind::Spot
        } else {
            LightKind::Point
        }
    }

    /// A spot light: cutoff other than 180 degrees.
    #[must_use]
    pub fn is_spot(&self) -> bool {
        self.spot_cutoff != 180.0
    }

    /// A positional light whose attenuation is not the constant 1 of `(1, 0, 0)`.
    #[must_use]
    pub fn is_attenuated(&self) -> bool {
        !self.is_directional()
            && (self.constant_attenuation != 1.0
                || self.linear_attenuation != 0.0
                || self.quadratic_attenuation != 0.0)
    }

    /// Checks every parameter against its legal range; paths are relative (`spot_cutoff`).
    pub fn validate(&self) -> Result<(), ValidationError> {
        check_finite_components("position", &self.position.to_array())?;
        check_finite_components("ambient", &self.ambient.to_array())?;
        check_finite_components("diffuse", &self.diffuse.to_array())?;
        check_finite_components("specular", &self.specular.to_array())?;
        check_range(
            "constant_attenuation",
            self.constant_attenuation,
            LegalRange::NonNegative,
        )?;
        check_range(
            "linear_attenuation",
            self.linear_attenuation,
            LegalRange::NonNegative,
        )?;
        check_range(
            "quadratic_attenuation",
            self.quadratic_attenuation,
            LegalRange::NonNegative,
        )?;
        check_finite_components("spot_direction", &self.spot_direction.to_array())?;
        check_range("spot_exponent", self.spot_exponent, LegalRange::ZeroTo128)?;
        check_range("spot_cutoff", self.spot_cutoff, LegalRange::SpotCutoff)?;
        if let Falloff::Gltf { range, inner_cone } = self.falloff {
            if let Some(r) = range {
                check_finite("falloff.range", r)?;
                if r <= 0.0 {
                    return Err(ValidationError::OutOfRange {
                        path: "falloff.range".to_owned(),
                        value: r,
                        range: LegalRange::Positive,
                    });
                }
            }
            check_finite("falloff.inner_cone", inner_cone)?;
            if self.is_spot() && !(0.0..=self.spot_cutoff).contains(&inner_cone) {
                return Err(ValidationError::OutOfRange {
                    path: "falloff.inner_cone".to_owned(),
                    value: inner_cone,
                    range: LegalRange::ZeroToCutoff,
                });
            }
        }
        if self.is_spot() && self.spot_direction == Vec3::ZERO {
            return Err(ValidationError::ZeroSpotDirection {
                path: "spot_direction".to_owned(),
                cutoff: self.spot_cutoff,
            });
        }
        Ok(())
    }
}

/// The light-model state (`glLightModel`).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct LightModel {
    /// Global ambient light (RGBA).
    pub ambient: Vec4,
    /// Local viewer: the eye sits at the eye-space origin instead of at infinity along +z.
    pub local_viewer: bool,
    /// Two-sided lighting: back faces use the back material and the negated normal.
    pub two_side: bool,
    /// Separate specular colour: specular terms go to the secondary colour.
    pub separate_specular: bool,
}

impl LightModel {
    /// OpenGL's default light model.
    pub const GL_DEFAULT: Self = Self {
        ambient: Vec4::new(0.2, 0.2, 0.2, 1.0),
        local_viewer: false,
        two_side: false,
        separate_specular: false,
    };

    /// Checks the global ambient colour; paths are relative (`ambient[0]`).
    pub fn validate(&self) -> Result<(), ValidationError> {
        check_finite_components("ambient", &self.ambient.to_array())
    }
}

impl Default for LightModel {
    fn default() -> Self {
        Self::GL_DEFAULT
    }
}

/// Everything the lighting equation reads besides the vertex: light model, materials,
/// the enabled lights (in order, `lights[k]` is `GL_LIGHTk`) and `GL_NORMALIZE`.
#[derive(Clone, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Lighting {
    /// Light-model state.
    pub model: LightModel,
    /// Front and back materials.
    pub materials: Materials,
    /// Enabled lights; any number (OpenGL stops at 8, phong does not).
    pub lights: Vec<Light>,
    /// `GL_NORMALIZE`: scale normals to unit length before use.
    pub normalize: bool,
}

impl Lighting {
    /// Checks every parameter, with paths in `phong eval`'s field names
    /// (`light_model.ambient[0]`, `material.back.shininess`, `lights[2].spot_cutoff`).
    pub fn validate(&self) -> Result<(), ValidationError> {
        self.model.validate().map_err(|e| e.within("light_model"))?;
        self.materials
            .validate()
            .map_err(|e| e.within("material"))?;
        for (i, light) in self.lights.iter().enumerate() {
            light
                .validate()
                .map_err(|e| e.within(&format!("lights[{i}]")))?;
        }
        Ok(())
    }
}
