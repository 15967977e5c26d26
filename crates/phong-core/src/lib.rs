//! # phong-core
//!
//! The OpenGL 2.1 fixed-function lighting model and planar projected shadows, as
//! specified in `docs/lighting-model.md`:
//!
//! - [`params`]: materials, lights and the light model with OpenGL's defaults and legal
//!   ranges ([`Light::gl_default`] differs for light 0), validated into
//!   [`ValidationError`]s that name the parameter.
//! - [`reference`]: the f64 reference evaluation, written for clarity, including every
//!   hard case of the model (0^0, cone edge, d = 0, undefined halfway vector, ...).
//! - [`scalar`]: the same equation in f32, one vertex at a time (for comparison).
//! - [`batch`]: the fast f32 evaluator over many vertices (structure of arrays,
//!   vectorised, multi-threaded), specialised to what each light uses.
//! - [`plane`]: a checked, normalised plane (the shadow plane).
//! - [`shadow`]: the shadow matrix and a numerically careful point projection.
//! - [`accuracy`]: error against the reference.
//! - `exact` (feature `exact`): the shadow of f64 inputs in exact rational arithmetic,
//!   the oracle the projection is measured against.
//!
//! Nothing here touches a GPU, a window or a file.

pub mod accuracy;
pub mod batch;
pub mod equation;
pub mod error;
#[cfg(feature = "exact")]
pub mod exact;
pub mod fastmath;
pub mod params;
pub mod plane;
pub mod reference;
pub mod scalar;
pub mod shadow;

pub use batch::{
    BatchEvaluator, BatchOptions, BatchOutput, LightVariant, VertexArrays, VertexBatch,
};
pub use error::{LegalRange, ValidationError};
pub use params::{Falloff, Light, LightKind, LightModel, Lighting, Material, Materials};
pub use plane::{Plane, PlaneError};
pub use reference::{SideColor, VertexColor, evaluate_vertex};
pub use shadow::{PlanarShadow, ShadowError, ShadowLight, shadow_matrix};
