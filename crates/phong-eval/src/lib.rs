//! # phong-eval
//!
//! The `phong eval` lighting calculator (the contract is `docs/eval-format.md` of the
//! project's shared documents): one JSON document in, one out.
//!
//! - [`parse`] reads the input with OpenGL's defaults for every missing field
//!   (`lights[k]` takes `GL_LIGHTk`'s), rejecting unknown fields, wrong types, values
//!   outside the legal ranges and numbers beyond single precision, each with its field
//!   path ([`EvalError`]).
//! - [`evaluate`] runs the f64 reference of `phong-core` at every vertex and the shadow
//!   block, and [`EvalOutput::to_json`] writes the answer.
//!
//! Extensions to the contract: with both `two_side` and `separate_specular` on, the
//! output also has `back_secondary`, the back side's specular colour; a light may carry
//! `"falloff": {"model": "gltf", "range": R, "inner_cone": DEGREES}` to be evaluated
//! with KHR_lights_punctual's exact distance window and smooth cone instead of GL's terms
//! (without it, or with `{"model": "gl"}`, strict GL semantics). This is the form
//! `phong inspect` writes for such lights.

use glam::{DVec3, DVec4, Vec3, Vec4};
use phong_core::{
    Falloff, Light, LightModel, Lighting, Material, Materials, PlanarShadow, ShadowError,
    ValidationError, evaluate_vertex, shadow_matrix,
};
use serde::{Deserialize, Deserializer, Serialize};

/// Inputs larger than this are refused before parsing.
pub const MAX_INPUT_BYTES: usize = 256 << 20;

/// Why an input was rejected; the message names the field path.
#[derive(Debug, thiserror::Error)]
pub enum EvalError {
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
    /// The `shadow` block cannot be evaluated.
    #[error("{path}")]
    Shadow {
        /// `shadow.plane` or `shadow.light`.
        path: &'static str,
        /// The reason.
        #[source]
        source: ShadowError,
    },
    /// The input is larger than [`MAX_INPUT_BYTES`].
    #[error("input is larger than {limit} bytes")]
    TooLarge {
        /// The limit.
        limit: usize,
    },
}

/// A JSON object deserialised as `T`; unlike a plain derived struct, an array is
/// refused ("expected a JSON object") instead of being read field by field.
struct Object<T>(T);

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

/// A number that must fit in single precision (OpenGL stores lighting state as float).
#[derive(Clone, Copy, Debug)]
struct F32(f32);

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
struct Colour(Vec4);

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

fn vec3(v: [F32; 3]) -> Vec3 {
    Vec3::new(v[0].0, v[1].0, v[2].0)
}

fn vec4(v: [F32; 4]) -> Vec4 {
    Vec4::new(v[0].0, v[1].0, v[2].0, v[3].0)
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct LightModelInput {
    ambient: Option<Colour>,
    local_viewer: Option<bool>,
    two_side: Option<bool>,
    separate_specular: Option<bool>,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct SideInput {
    emission: Option<Colour>,
    ambient: Option<Colour>,
    diffuse: Option<Colour>,
    specular: Option<Colour>,
    shininess: Option<F32>,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct MaterialInput {
    front: Option<Object<SideInput>>,
    back: Option<Object<SideInput>>,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct LightInput {
    /// Light edits only: which scene light the entry changes.
    index: Option<usize>,
    /// Light edits only: switches the light on or off.
    enabled: Option<bool>,
    position: Option<[F32; 4]>,
    ambient: Option<Colour>,
    diffuse: Option<Colour>,
    specular: Option<Colour>,
    constant_attenuation: Option<F32>,
    linear_attenuation: Option<F32>,
    quadratic_attenuation: Option<F32>,
    spot_direction: Option<[F32; 3]>,
    spot_exponent: Option<F32>,
    spot_cutoff: Option<F32>,
    falloff: Option<Object<FalloffInput>>,
}

/// `{"model": "gl"}` (the default) or `{"model": "gltf", "range": R, "inner_cone": DEG}`:
/// KHR_lights_punctual's exact distance and cone terms instead of GL's.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FalloffInput {
    model: FalloffModel,
    range: Option<F32>,
    inner_cone: Option<F32>,
}

#[derive(Deserialize)]
#[serde(rename_all = "snake_case")]
enum FalloffModel {
    Gl,
    Gltf,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct VertexInput {
    #[serde(default = "origin")]
    position: [F32; 3],
    #[serde(default = "plus_z")]
    normal: [F32; 3],
}

fn origin() -> [F32; 3] {
    [F32(0.0); 3]
}

fn plus_z() -> [F32; 3] {
    [F32(0.0), F32(0.0), F32(1.0)]
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ShadowInput {
    plane: Option<[f64; 4]>,
    light: Option<[f64; 4]>,
    #[serde(default)]
    points: Vec<[f64; 3]>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct EvalInputJson {
    light_model: Option<Object<LightModelInput>>,
    material: Option<Object<MaterialInput>>,
    #[serde(default)]
    lights: Vec<Object<LightInput>>,
    normalize: Option<bool>,
    #[serde(default)]
    vertices: Vec<Object<VertexInput>>,
    shadow: Option<Object<ShadowInput>>,
}

/// The `shadow` block of an input, with defaults applied.
#[derive(Clone, Debug, PartialEq)]
pub struct ShadowRequest {
    /// Plane `(A, B, C, D)`; default `(0, 0, 1, 0)`, the plane `z = 0`.
    pub plane: DVec4,
    /// Homogeneous light; default the position of `lights[0]` (its GL default when absent).
    pub light: DVec4,
    /// Points to project.
    pub points: Vec<DVec3>,
}

/// A parsed, validated `phong eval` input.
#[derive(Clone, Debug, PartialEq)]
pub struct EvalInput {
    /// Lighting state.
    pub lighting: Lighting,
    /// Eye-space vertices as `(position, normal)`.
    pub vertices: Vec<(Vec3, Vec3)>,
    /// The shadow block, if the input had one.
    pub shadow: Option<ShadowRequest>,
}

fn material(side: Option<Object<SideInput>>) -> Material {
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

fn light(index: usize, input: Object<LightInput>) -> Light {
    apply_light(Light::gl_default(index), input.0)
}

/// `base` with the fields `input` gives replaced.
fn apply_light(d: Light, input: LightInput) -> Light {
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
fn apply_light_model(base: LightModel, input: LightModelInput) -> LightModel {
    LightModel {
        ambient: input.ambient.map_or(base.ambient, |c| c.0),
        local_viewer: input.local_viewer.unwrap_or(base.local_viewer),
        two_side: input.two_side.unwrap_or(base.two_side),
        separate_specular: input.separate_specular.unwrap_or(base.separate_specular),
    }
}

/// Reads a document with `T`'s schema, errors naming the field path.
fn parse_document<T: for<'de> Deserialize<'de>>(text: &str) -> Result<T, EvalError> {
    if text.len() > MAX_INPUT_BYTES {
        return Err(EvalError::TooLarge {
            limit: MAX_INPUT_BYTES,
        });
    }
    let mut de = serde_json::Deserializer::from_str(text);
    let Object(json): Object<T> = serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let path = e.path().to_string();
        EvalError::Json {
            path: if path == "." || path == "?" {
                "(document)".to_owned()
            } else {
                path
            },
            message: e.into_inner().to_string(),
        }
    })?;
    // Trailing content after the document is an error too.
    de.end().map_err(|e| EvalError::Json {
        path: "(document)".to_owned(),
        message: e.to_string(),
    })?;
    Ok(json)
}

/// Parses and validates an input document.
pub fn parse(text: &str) -> Result<EvalInput, EvalError> {
    let json: EvalInputJson = parse_document(text)?;
    let model = apply_light_model(
        LightModel::GL_DEFAULT,
        json.light_model.map(|o| o.0).unwrap_or_default(),
    );
    let material_in = json.material.map(|o| o.0).unwrap_or_default();
    let materials = Materials {
        front: material(material_in.front),
        back: material(material_in.back),
    };
    for (i, Object(l)) in json.lights.iter().enumerate() {
        let field = match (l.index, l.enabled) {
            (Some(_), _) => "index",
            (_, Some(_)) => "enabled",
            _ => continue,
        };
        return Err(EvalError::Json {
            path: format!("lights[{i}].{field}"),
            message:
                "unknown field: `index` and `enabled` belong to light edits, not to phong eval"
                    .to_owned(),
        });
    }
    let lights: Vec<Light> = json
        .lights
        .into_iter()
        .enumerate()
        .map(|(i, l)| light(i, l))
        .collect();
    let lighting = Lighting {
        model,
        materials,
        lights,
        normalize: json.normalize.unwrap_or(false),
    };
    lighting.validate()?;
    let vertices = json
        .vertices
        .into_iter()
        .map(|Object(v)| (vec3(v.position), vec3(v.normal)))
        .collect();
    let default_light = lighting
        .lights
        .first()
        .map_or(Light::GL_LIGHT0.position, |l| l.position);
    let shadow = json.shadow.map(|Object(s)| ShadowRequest {
        plane: s
            .plane
            .map_or(DVec4::new(0.0, 0.0, 1.0, 0.0), DVec4::from_array),
        light: s.light.map_or(default_light.as_dvec4(), DVec4::from_array),
        points: s.points.into_iter().map(DVec3::from_array).collect(),
    });
    Ok(EvalInput {
        lighting,
        vertices,
        shadow,
    })
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct LightEditsJson {
    light_model: Option<Object<LightModelInput>>,
    #[serde(default)]
    lights: Vec<Object<LightInput>>,
}

/// A light-edit document (`phong snapshot --lights`, the viewer's saved edits): changes
/// to a scene's lights and light model in `phong eval`'s field names.
///
/// ```json
/// {"light_model": {"ambient": [0.1, 0.1, 0.1], "local_viewer": true},
///  "lights": [{"index": 0, "diffuse": [1, 0, 0], "spot_cutoff": 30},
///             {"index": 2, "enabled": false},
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
}

impl LightEdits {
    /// Parses a light-edit document.
    pub fn parse(text: &str) -> Result<Self, EvalError> {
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
    ) -> Result<(), EvalError> {
        let mut new_lights = lights.clone();
        for (entry, edit) in self.lights.into_iter().enumerate() {
            let path = format!("lights[{entry}]");
            let slot = match edit.index {
                Some(index) => new_lights.get_mut(index).ok_or_else(|| EvalError::Json {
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
                    });
                    new_lights.last_mut().ok_or_else(|| EvalError::Json {
                        path: path.clone(),
                        message: "cannot add a light".to_owned(),
                    })?
                }
            };
            if let Some(enabled) = edit.enabled {
                slot.enabled = enabled;
            }
            slot.light = apply_light(slot.light, edit);
            slot.light.validate().map_err(|e| e.within(&path))?;
        }
        let new_model = match self.light_model {
            Some(input) => apply_light_model(*model, input),
            None => *model,
        };
        new_model.validate().map_err(|e| e.within("light_model"))?;
        *lights = new_lights;
        *model = new_model;
        Ok(())
    }
}

/// The shadow block of the output.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ShadowOutput {
    /// `M = dot(P, L) I - L P^T` of the plane and light as given, row-major.
    pub matrix: [[f64; 4]; 4],
    /// Cartesian shadow of each point, `None` where it has none.
    pub points: Vec<Option<[f64; 3]>>,
}

/// The answer of `phong eval`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EvalOutput {
    /// Front colour of each vertex (RGBA).
    pub front: Vec<[f64; 4]>,
    /// Back colour of each vertex (two-sided lighting only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub back: Option<Vec<[f64; 4]>>,
    /// Front secondary (specular) colour, alpha 0 (separate specular only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub secondary: Option<Vec<[f64; 4]>>,
    /// Back secondary colour (two-sided with separate specular only; an extension).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub back_secondary: Option<Vec<[f64; 4]>>,
    /// The shadow block (only when the input had one).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub shadow: Option<ShadowOutput>,
}

/// Significant digits of the output colours: what single precision carries, so that
/// `0.9 * 0.8` computed from single-precision inputs prints as `0.72`; the rounding
/// (at most 5e-8 relative) is far below the 1e-5 conformance tolerance.
pub const OUTPUT_SIGNIFICANT_DIGITS: usize = 7;

/// A colour for output, rounded to [`OUTPUT_SIGNIFICANT_DIGITS`]. Unclamped infinities
/// (an attenuation of `1/0`) are written as `+-f32::MAX`, since JSON has no infinity.
fn output_colour(c: DVec4) -> [f64; 4] {
    c.to_array().map(|x| {
        if x.is_infinite() {
            f64::from(f32::MAX).copysign(x)
        } else {
            let rounded = format!("{:.*e}", OUTPUT_SIGNIFICANT_DIGITS - 1, x);
            rounded.parse().unwrap_or(x)
        }
    })
}

/// Evaluates every vertex (clamped unless `unclamped`) and the shadow block.
pub fn evaluate(input: &EvalInput, unclamped: bool) -> Result<EvalOutput, EvalError> {
    let model = input.lighting.model;
    let mut front = Vec::with_capacity(input.vertices.len());
    let mut back = Vec::new();
    let mut secondary = Vec::new();
    let mut back_secondary = Vec::new();
    for (p, n) in &input.vertices {
        let mut c = evaluate_vertex(&input.lighting, p.as_dvec3(), n.as_dvec3());
        if !unclamped {
            c = c.clamped();
        }
        front.push(output_colour(c.front.primary));
        secondary.push(output_colour(c.front.secondary));
        if let Some(b) = c.back {
            back.push(output_colour(b.primary));
            back_secondary.push(output_colour(b.secondary));
        }
    }
    let shadow = input.shadow.as_ref().map(evaluate_shadow).transpose()?;
    Ok(EvalOutput {
        front,
        back: model.two_side.then_some(back),
        secondary: model.separate_specular.then_some(secondary),
        back_secondary: (model.two_side && model.separate_specular).then_some(back_secondary),
        shadow,
    })
}

fn evaluate_shadow(request: &ShadowRequest) -> Result<ShadowOutput, EvalError> {
    let m = shadow_matrix(request.plane, request.light);
    let matrix = [0, 1, 2, 3].map(|r| m.row(r).to_array());
    let projector = match PlanarShadow::new(request.plane, request.light) {
        Ok(p) => Some(p),
        // No shadow at all: every point is null, the (degenerate) matrix still printed.
        Err(ShadowError::LightInPlane { .. } | ShadowError::GrazingLight { .. }) => None,
        Err(e @ ShadowError::ZeroLight { .. }) => {
            return Err(EvalError::Shadow {
                path: "shadow.light",
                source: e,
            });
        }
        Err(e) => {
            return Err(EvalError::Shadow {
                path: "shadow.plane",
                source: e,
            });
        }
    };
    let points = request
        .points
        .iter()
        .map(|&x| {
            projector
                .as_ref()
                .and_then(|p| p.project(x))
                .map(|s| s.to_array())
        })
        .collect();
    Ok(ShadowOutput { matrix, points })
}

impl EvalOutput {
    /// The output document, keys in the contract's order, one per line, each value compact.
    #[must_use]
    pub fn to_json(&self) -> String {
        fn compact<T: Serialize>(v: &T) -> String {
            serde_json::to_string(v).unwrap_or_else(|_| "null".to_owned())
        }
        let entries: Vec<String> = [
            ("front", Some(compact(&self.front))),
            ("back", self.back.as_ref().map(compact)),
            ("secondary", self.secondary.as_ref().map(compact)),
            ("back_secondary", self.back_secondary.as_ref().map(compact)),
            ("shadow", self.shadow.as_ref().map(compact)),
        ]
        .into_iter()
        .filter_map(|(k, v)| v.map(|v| format!("  \"{k}\": {v}")))
        .collect();
        format!("{{\n{}\n}}\n", entries.join(",\n"))
    }
}

/// Parses, evaluates and writes: the whole of `phong eval` but the I/O.
///
/// ```
/// let input = r#"{"light_model": {"ambient": [0, 0, 0]},
///                 "lights": [{"position": [2, 4, 7, 1], "diffuse": [0.9, 0.4, 0.2]}],
///                 "vertices": [{"position": [2, 4, 3], "normal": [0, 0, 1]}]}"#;
/// let output = phong_eval::run(input, false).unwrap();
/// assert!(output.contains(r#""front": [[0.72,0.32,0.16,1.0]]"#));
///
/// let err = phong_eval::run(r#"{"lights": [{"spot_cutoff": 100}]}"#, false).unwrap_err();
/// assert_eq!(err.to_string(), "lights[0].spot_cutoff: 100 is outside [0, 90] and is not 180");
/// ```
pub fn run(text: &str, unclamped: bool) -> Result<String, EvalError> {
    let input = parse(text)?;
    Ok(evaluate(&input, unclamped)?.to_json())
}

#[cfg(test)]
mod light_edit_tests {
    use super::*;

    fn scene_lights() -> Vec<EditableLight> {
        (0..2)
            .map(|i| EditableLight {
                light: Light::gl_default(i),
                enabled: true,
            })
            .collect()
    }

    #[test]
    fn edits_change_given_fields_disable_and_add() {
        let edits = LightEdits::parse(
            r#"{"light_model": {"local_viewer": true},
                "lights": [{"index": 0, "diffuse": [1, 0, 0], "spot_cutoff": 30},
                           {"index": 1, "enabled": false},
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
        assert_eq!(lights.len(), 3);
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
