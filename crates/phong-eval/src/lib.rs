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

use glam::{DVec3, DVec4, Vec3};
use phong_core::{
    Light, LightModel, Lighting, Materials, PlanarShadow, ShadowError, ValidationError,
    evaluate_vertex, shadow_matrix,
};
use phong_format::{
    F32, LightInput, LightModelInput, MaterialInput, Object, apply_light_model, bounded, light,
    material, parse_document, vec3,
};
pub use phong_format::{FormatError, MAX_INPUT_BYTES};
use serde::{Deserialize, Serialize};

/// Why an input was rejected; the message names the field path.
#[derive(Debug, thiserror::Error)]
pub enum EvalError {
    /// Not JSON, a wrong type, an unknown field, a number out of range for its field, a
    /// parameter outside its legal range, or too large an input.
    #[error(transparent)]
    Format(#[from] FormatError),
    /// The `shadow` block cannot be evaluated.
    #[error("{path}")]
    Shadow {
        /// `shadow.plane` or `shadow.light`.
        path: &'static str,
        /// The reason.
        #[source]
        source: ShadowError,
    },
    /// A result that f64 cannot hold (finite inputs near f64's range, such as a plane
    /// and a light of 1e200, whose products overflow); JSON has no infinity or NaN.
    #[error(
        "{path}: the result overflows f64 (inputs near 1e154 or beyond multiply past 1.8e308); \
         scale the input down (a plane and a light are homogeneous: any scale is the same)"
    )]
    Overflow {
        /// The output field (`shadow.matrix`, `shadow.points[3]`, `front[2]`).
        path: String,
    },
}

impl From<ValidationError> for EvalError {
    fn from(e: ValidationError) -> Self {
        Self::Format(FormatError::Invalid(e))
    }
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
    #[serde(default, deserialize_with = "bounded")]
    points: Vec<[f64; 3]>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct EvalInputJson {
    light_model: Option<Object<LightModelInput>>,
    material: Option<Object<MaterialInput>>,
    #[serde(default, deserialize_with = "bounded")]
    lights: Vec<Object<LightInput>>,
    normalize: Option<bool>,
    #[serde(default, deserialize_with = "bounded")]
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
        let field = match (l.index, l.enabled, l.casts_shadows) {
            (Some(_), _, _) => "index",
            (_, Some(_), _) => "enabled",
            (_, _, Some(_)) => "casts_shadows",
            _ => continue,
        };
        return Err(FormatError::Json {
            path: format!("lights[{i}].{field}"),
            message: "unknown field: `index`, `enabled` and `casts_shadows` belong to light \
                      edits, not to phong eval"
                .to_owned(),
        }
        .into());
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
    if !m.is_finite() {
        return Err(EvalError::Overflow {
            path: "shadow.matrix".to_owned(),
        });
    }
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
        .enumerate()
        .map(
            |(j, &x)| match projector.as_ref().and_then(|p| p.project(x)) {
                Some(s) if !s.is_finite() => Err(EvalError::Overflow {
                    path: format!("shadow.points[{j}]"),
                }),
                shadow => Ok(shadow.map(|s| s.to_array())),
            },
        )
        .collect::<Result<_, _>>()?;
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
mod tests {
    use super::*;

    /// A plane and a light of 1e200 are legal input, but their shadow matrix overflows:
    /// refused by name, never printed as `null`.
    #[test]
    fn an_overflowing_shadow_matrix_is_refused() {
        let text = r#"{"shadow": {"plane": [0, 0, 1e200, 0], "light": [0, 0, 1e200, 1]}}"#;
        let error = run(text, false).expect_err("overflows").to_string();
        assert!(
            error.starts_with("shadow.matrix: the result overflows"),
            "{error}"
        );
        // The same plane and light scaled down are fine and cast the same shadows.
        let small = r#"{"shadow": {"plane": [0, 0, 1, 0], "light": [0, 0, 1, 1e-200],
                        "points": [[1, 1, 1e199]]}}"#;
        let output = run(small, false).expect("evaluates");
        assert!(!output.contains("null"), "{output}");
    }

    /// The light-edit-only fields of a light entry are refused by `phong eval`, named.
    #[test]
    fn light_edit_fields_are_refused() {
        for field in [
            "\"index\": 0",
            "\"enabled\": true",
            "\"casts_shadows\": false",
        ] {
            let text = format!(r#"{{"lights": [{{{field}}}]}}"#);
            let error = run(&text, false).expect_err(field).to_string();
            let name = field.split('"').nth(1).unwrap_or_default();
            assert!(
                error.starts_with(&format!("lights[0].{name}: unknown field")),
                "{error}"
            );
        }
    }

    /// An array past the limit is refused while it is read, naming the field.
    #[test]
    fn arrays_past_the_limit_are_refused() {
        let vertices = vec!["{}"; phong_format::MAX_ARRAY_ELEMENTS + 1].join(",");
        let error = run(&format!(r#"{{"vertices": [{vertices}]}}"#), false)
            .expect_err("too many")
            .to_string();
        assert!(
            error.starts_with("vertices") && error.contains("the limit of one array"),
            "{error}"
        );
        let at_limit = vec!["{}"; 1000].join(",");
        run(&format!(r#"{{"vertices": [{at_limit}]}}"#), false).expect("1000 vertices");
    }
}
