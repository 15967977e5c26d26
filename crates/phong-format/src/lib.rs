//! # phong-format
//!
//! The JSON form of phong's lighting parameters in `phong eval`'s field names (the
//! `light_model`, `material` and `lights` objects), read with OpenGL's defaults for every
//! missing field and errors that name the field path ([`FormatError`]); and the
//! light-edit document ([`LightEdits`]: `--lights EDITS.json`, the viewer's edits) built
//! on it. `phong-eval` reads its input with these types, `phong-scene` applies light
//! edits to a scene.

use glam::{Vec3, Vec4};
use phong_core::{Falloff, Light, LightModel, Material, ValidationError};
use serde::{Deserialize, Deserializer};

/// Inputs larger than this are refused before parsing.
pub const MAX_INPUT_BYTES: usize = 256 << 20;

/// Why a document was rejected; the message names the field path.
#[derive(Debug, thiserror::Error)]
pub enum FormatError {
    /// Not JSON, a wrong type, an unknown field, or a number out of range for its field.
    #[error("{path}: {message}")]
    Json {
        /// Field path (`lights[2].spot_cutoff`), or `(document)` at the top level.
        path: String,
        /// What was wrong, with line and column.
        message: String,
    },
    /// A lighting parameter outside its legal range.
    #[error(transparent)]
    Invalid(#[from] ValidationError),
    /// The input is larger than [`MAX_INPUT_BYTES`].
    #[error("input is larger than {limit} bytes")]
    TooLarge {
        /// The limit.
        limit: usize,
    },
}

/// A JSON object deserialised as `T`; unlike a plain derived struct, an array is
/// refused ("expected a JSON object") instead of being read field by field.
pub struct Object<T>(pub T);

impl<'de, T: Deserialize<'de>> Deserialize<'de> for Object<T> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct ObjectVisitor<T>(std::marker::PhantomData<T>);
        impl<'de, T: Deserialize<'de>> serde::de::Visitor<'de> for ObjectVisitor<T> {
            type Value = T;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("a JSON object")
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(self, map: A) -> Result<T, A::Error> {
                T::deserialize(serde::de::value::MapAccessDeserializer::new(map))
            }
        }
        d.deserialize_map(ObjectVisitor(std::marker::PhantomData))
            .map(Object)
    }
}

/// Most elements of one array of a document (`vertices`, `lights`, `shadow.points`):
/// an element as short as `{}` would otherwise cost tens of bytes of memory and
/// microseconds of work per byte of input.
pub const MAX_ARRAY_ELEMENTS: usize = 1 << 20;

/// Deserialises an array of at most [`MAX_ARRAY_ELEMENTS`] elements, refusing the rest
/// as soon as the limit is passed (nothing more is read or kept). For
/// `#[serde(deserialize_with = "bounded")]`.
pub fn bounded<'de, D, T>(d: D) -> Result<Vec<T>, D::Error>
where
    D: Deserializer<'de>,
    T: Deserialize<'de>,
{
    struct BoundedVisitor<T>(std::marker::PhantomData<T>);
    impl<'de, T: Deserialize<'de>> serde::de::Visitor<'de> for BoundedVisitor<T> {
        type Value = Vec<T>;
        fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
            write!(f, "an array of at most {MAX_ARRAY_ELEMENTS} elements")
        }
        fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut seq: A) -> Result<Vec<T>, A::Error> {
            let mut elements = Vec::new();
            while let Some(element) = seq.next_element()? {
                if elements.len() == MAX_ARRAY_ELEMENTS {
                    return Err(serde::de::Error::custom(format!(
                        "more than {MAX_ARRAY_ELEMENTS} elements, the limit of one array"
                    )));
                }
                elements.push(element);
            }
            Ok(elements)
        }
    }
    d.deserialize_seq(BoundedVisitor(std::marker::PhantomData))
}

/// A number that must fit in single precision (OpenGL stores lighting state as float).
#[derive(Clone, Copy, Debug)]
pub struct F32(pub f32);

impl<'de> Deserialize<'de> for F32 {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = f64::deserialize(d)?;
        let f = v as f32;
        if f.is_finite() {
            Ok(F32(f))
        } else {
            Err(serde::de::Error::custom(format!(
                "{v:e} is outside the single-precision range (magnitude at most {:e})",
                f32::MAX
            )))
        }
    }
}

/// An RGBA colour given as 3 (alpha 1) or 4 numbers.
#[derive(Clone, Copy, Debug)]
pub struct Colour(pub Vec4);

impl<'de> Deserialize<'de> for Colour {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v: Vec<F32> = Vec::deserialize(d)?;
        match v.as_slice() {
            [r, g, b] => Ok(Colour(Vec4::new(r.0, g.0, b.0, 1.0))),
            [r, g, b, a] => Ok(Colour(Vec4::new(r.0, g.0, b.0, a.0))),
            _ => Err(serde::de::Error::custom(format!(
                "a colour has 3 (RGB) or 4 (RGBA) numbers, not {}",
                v.len()
            ))),
        }
    }
}

/// Three numbers as a vector.
#[must_use]
pub fn vec3(v: [F32; 3]) -> Vec3 {
    Vec3::new(v[0].0, v[1].0, v[2].0)
}

/// Four numbers as a vector.
#[must_use]
pub fn vec4(v: [F32; 4]) -> Vec4 {
    Vec4::new(v[0].0, v[1].0, v[2].0, v[3].0)
}

/// The `light_model` object: each field given replaces the base's.
#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct LightModelInput {
    /// `ambient`.
    pub ambient: Option<Colour>,
    /// `local_viewer`.
    pub local_viewer: Option<bool>,
    /// `two_side`.
    pub two_side: Option<bool>,
    /// `separate_specular`.
    pub separate_specular: Option<bool>,
}

/// One side (`front`, `back`) of the `material` object.
#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct SideInput {
    /// `emission`.
    pub emission: Option<Colour>,
    /// `ambient`.
    pub ambient: Option<Colour>,
    /// `diffuse`.
    pub diffuse: Option<Colour>,
    /// `specular`.
    pub specular: Option<Colour>,
    /// `shininess`.
    pub shininess: Option<F32>,
}

/// The `material` object: its two sides.
#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct MaterialInput {
    /// `front`.
    pub front: Option<Object<SideInput>>,
    /// `back`.
    pub back: Option<Object<SideInput>>,
}

/// An entry of `lights`: each field given replaces the base light's (`GL_LIGHTk`'s in
/// `phong eval`, the scene light's in a light edit).
#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct LightInput {
    /// Light edits only: which scene light the entry changes.
    pub index: Option<usize>,
    /// Light edits only: switches the light on or off.
    pub enabled: Option<bool>,
    /// Light edits only: whether the light casts a shadow on the shadow plane.
    pub casts_shadows: Option<bool>,
    /// `position`.
    pub position: Option<[F32; 4]>,
    /// `ambient`.
    pub ambient: Option<Colour>,
    /// `diffuse`.
    pub diffuse: Option<Colour>,
    /// `specular`.
    pub specular: Option<Colour>,
    /// `constant_attenuation`.
    pub constant_attenuation: Option<F32>,
    /// `linear_attenuation`.
    pub linear_attenuation: Option<F32>,
    /// `quadratic_attenuation`.
    pub quadratic_attenuation: Option<F32>,
    /// `spot_direction`.
    pub spot_direction: Option<[F32; 3]>,
    /// `spot_exponent`.
    pub spot_exponent: Option<F32>,
    /// `spot_cutoff`.
    pub spot_cutoff: Option<F32>,
    /// `falloff`.
    pub falloff: Option<Object<FalloffInput>>,
}

/// `{"model": "gl"}` (the default) or `{"model": "gltf", "range": R, "inner_cone": DEG}`:
/// KHR_lights_punctual's exact distance and cone terms instead of GL's.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FalloffInput {
    /// `model`.
    pub model: FalloffModel,
    /// `range`.
    pub range: Option<F32>,
    /// `inner_cone`.
    pub inner_cone: Option<F32>,
}

/// The falloff models a light may name.
#[derive(Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FalloffModel {
    /// OpenGL's terms.
    Gl,
    /// KHR_lights_punctual's exact terms.
    Gltf,
}

/// A material side: OpenGL's defaults with the fields `side` gives replaced.
#[must_use]
pub fn material(side: Option<Object<SideInput>>) -> Material {
    let side = side.map(|o| o.0).unwrap_or_default();
    let d = Material::GL_DEFAULT;
    Material {
        emission: side.emission.map_or(d.emission, |c| c.0),
        ambient: side.ambient.map_or(d.ambient, |c| c.0),
        diffuse: side.diffuse.map_or(d.diffuse, |c| c.0),
        specular: side.specular.map_or(d.specular, |c| c.0),
        shininess: side.shininess.map_or(d.shininess, |v| v.0),
    }
}

/// Light `index`: `GL_LIGHTindex`'s defaults with the fields `input` gives replaced.
#[must_use]
pub fn light(index: usize, input: Object<LightInput>) -> Light {
    apply_light(Light::gl_default(index), input.0)
}

/// `d` with the fields `input` gives replaced.
#[must_use]
pub fn apply_light(d: Light, input: LightInput) -> Light {
    Light {
        position: input.position.map_or(d.position, vec4),
        ambient: input.ambient.map_or(d.ambient, |c| c.0),
        diffuse: input.diffuse.map_or(d.diffuse, |c| c.0),
        specular: input.specular.map_or(d.specular, |c| c.0),
        constant_attenuation: input
            .constant_attenuation
            .map_or(d.constant_attenuation, |v| v.0),
        linear_attenuation: input
            .linear_attenuation
            .map_or(d.linear_attenuation, |v| v.0),
        quadratic_attenuation: input
            .quadratic_attenuation
            .map_or(d.quadratic_attenuation, |v| v.0),
        spot_direction: input.spot_direction.map_or(d.spot_direction, vec3),
        spot_exponent: input.spot_exponent.map_or(d.spot_exponent, |v| v.0),
        spot_cutoff: input.spot_cutoff.map_or(d.spot_cutoff, |v| v.0),
        falloff: match input.falloff {
            Some(Object(FalloffInput {
                model: FalloffModel::Gltf,
                range,
                inner_cone,
            })) => Falloff::Gltf {
                range: range.map(|v| v.0),
                inner_cone: inner_cone.map_or(0.0, |v| v.0),
            },
            Some(Object(FalloffInput {
                model: FalloffModel::Gl,
                ..
            })) => Falloff::Gl,
            None => d.falloff,
        },
    }
}

/// `base` with the fields `input` gives replaced.
#[must_use]
pub fn apply_light_model(base: LightModel, input: LightModelInput) -> LightModel {
    LightModel {
        ambient: input.ambient.map_or(base.ambient, |c| c.0),
        local_viewer: input.local_viewer.unwrap_or(base.local_viewer),
        two_side: input.two_side.unwrap_or(base.two_side),
        separate_specular: input.separate_specular.unwrap_or(base.separate_specular),
    }
}

/// Reads a document with `T`'s schema, errors naming the field path.
pub fn parse_document<T: for<'de> Deserialize<'de>>(text: &str) -> Result<T, FormatError> {
    if text.len() > MAX_INPUT_BYTES {
        return Err(FormatError::TooLarge {
            limit: MAX_INPUT_BYTES,
        });
    }
    let mut de = serde_json::Deserializer::from_str(text);
    let Object(json): Object<T> = serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let path = e.path().to_string();
        FormatError::Json {
            path: if path == "." || path == "?" {
                "(document)".to_owned()
            } else {
                path
            },
            message: e.into_inner().to_string(),
        }
    })?;
    // Trailing content after the document is an error too.
    de.end().map_err(|e| FormatError::Json {
        path: "(document)".to_owned(),
        message: e.to_string(),
    })?;
    Ok(json)
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct LightEditsJson {
    light_model: Option<Object<LightModelInput>>,
    #[serde(default, deserialize_with = "bounded")]
    lights: Vec<Object<LightInput>>,
}

/// A light-edit document (`phong snapshot --lights`, the viewer's saved edits): changes
/// to a scene's lights and light model in `phong eval`'s field names.
///
/// ```json
/// {"light_model": {"ambient": [0.1, 0.1, 0.1], "local_viewer": true},
///  "lights": [{"index": 0, "diffuse": [1, 0, 0], "spot_cutoff": 30},
///             {"index": 2, "enabled": false, "casts_shadows": false},
///             {"position": [0, 5, 0, 1], "diffuse": [0, 0, 1]}]}
/// ```
/// An entry with `index` changes the fields it gives of that scene light; an entry
/// without adds a light (`GL_LIGHTk`'s defaults, k its new index). Positions and
/// directions are in world space.
pub struct LightEdits {
    light_model: Option<LightModelInput>,
    lights: Vec<LightInput>,
}

/// A scene's lights as [`LightEdits::apply`] changes them.
#[derive(Clone, Debug, PartialEq)]
pub struct EditableLight {
    /// The GL light.
    pub light: Light,
    /// Whether it is on.
    pub enabled: bool,
    /// Whether it casts a shadow.
    pub casts_shadows: bool,
}

impl LightEdits {
    /// Parses a light-edit document.
    pub fn parse(text: &str) -> Result<Self, FormatError> {
        let json: LightEditsJson = parse_document(text)?;
        Ok(Self {
            light_model: json.light_model.map(|o| o.0),
            lights: json.lights.into_iter().map(|o| o.0).collect(),
        })
    }

    /// Applies the edits; every changed or added light is validated, errors naming the
    /// entry (`lights[1].spot_cutoff: ...`). Nothing changes on error.
    pub fn apply(
        self,
        lights: &mut Vec<EditableLight>,
        model: &mut LightModel,
    ) -> Result<(), FormatError> {
        let mut new_lights = lights.clone();
        for (entry, edit) in self.lights.into_iter().enumerate() {
            let path = format!("lights[{entry}]");
            let slot = match edit.index {
                Some(index) => new_lights.get_mut(index).ok_or_else(|| FormatError::Json {
                    path: format!("{path}.index"),
                    message: format!(
                        "the scene has {} lights, so there is no light {index}",
                        lights.len()
                    ),
                })?,
                None => {
                    let index = new_lights.len();
                    new_lights.push(EditableLight {
                        light: Light::gl_default(index),
                        enabled: true,
                        casts_shadows: true,
                    });
                    new_lights.last_mut().ok_or_else(|| FormatError::Json {
                        path: path.clone(),
                        message: "cannot add a light".to_owned(),
                    })?
                }
            };
            if let Some(enabled) = edit.enabled {
                slot.enabled = enabled;
            }
            if let Some(casts_shadows) = edit.casts_shadows {
                slot.casts_shadows = casts_shadows;
            }
            slot.light = apply_light(slot.light, edit);
            slot.light
                .validate()
                .map_err(|e| FormatError::Invalid(e.within(&path)))?;
        }
        let new_model = match self.light_model {
            Some(input) => apply_light_model(*model, input),
            None => *model,
        };
        new_model
            .validate()
            .map_err(|e| FormatError::Invalid(e.within("light_model")))?;
        *lights = new_lights;
        *model = new_model;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scene_lights() -> Vec<EditableLight> {
        (0..2)
            .map(|i| EditableLight {
                light: Light::gl_default(i),
                enabled: true,
                casts_shadows: true,
            })
            .collect()
    }

    #[test]
    fn edits_change_given_fields_disable_and_add() {
        let edits = LightEdits::parse(
            r#"{"light_model": {"local_viewer": true},
                "lights": [{"index": 0, "diffuse": [1, 0, 0], "spot_cutoff": 30},
                           {"index": 1, "enabled": false, "casts_shadows": false},
                           {"position": [0, 5, 0, 1], "diffuse": [0, 0, 1]}]}"#,
        )
        .expect("valid edits");
        let mut lights = scene_lights();
        let mut model = LightModel::GL_DEFAULT;
        edits.apply(&mut lights, &mut model).expect("applies");
        assert!(model.local_viewer);
        assert_eq!(lights[0].light.diffuse, Vec4::new(1.0, 0.0, 0.0, 1.0));
        assert_eq!(lights[0].light.spot_cutoff, 30.0);
        // Unchanged fields keep the scene's values.
        assert_eq!(lights[0].light.specular, Light::GL_LIGHT0.specular);
        assert!(!lights[1].enabled);
        assert!(!lights[1].casts_shadows && lights[0].casts_shadows);
        assert_eq!(lights.len(), 3);
        assert!(lights[2].casts_shadows, "an added light casts shadows");
        assert_eq!(lights[2].light.position, Vec4::new(0.0, 5.0, 0.0, 1.0));
        assert_eq!(lights[2].light.specular, Light::gl_default(2).specular);
    }

    #[test]
    fn bad_edits_name_the_entry_and_change_nothing() {
        let mut lights = scene_lights();
        let mut model = LightModel::GL_DEFAULT;
        for (text, needle) in [
            (r#"{"lights": [{"index": 5}]}"#, "lights[0].index"),
            (
                r#"{"lights": [{"index": 0, "diffuse": [1,0,0]}, {"index": 1, "spot_cutoff": 100}]}"#,
                "lights[1].spot_cutoff",
            ),
            (r#"{"lights": [{"index": 0, "colour": [1,0,0]}]}"#, "colour"),
            (
                r#"{"lights": [{"index": 0, "spot_exponent": 1e40}]}"#,
                "spot_exponent",
            ),
            (
                r#"{"light_model": {"ambient": [1, 2]}}"#,
                "light_model.ambient",
            ),
        ] {
            let result = LightEdits::parse(text).and_then(|e| e.apply(&mut lights, &mut model));
            let message = result.expect_err(text).to_string();
            assert!(message.contains(needle), "{text}: {message}");
        }
        assert_eq!(lights, scene_lights());
        assert_eq!(model, LightModel::GL_DEFAULT);
    }
}
