//! The f64 reference evaluation of the lighting equation (`lighting-model.md`, section 2),
//! written for clarity, including every hard case of section 5.
//!
//! Inputs are the single-precision parameters of [`Lighting`], promoted to `f64`; the
//! fast [`crate::batch`] evaluator is measured against this. The equation itself is in
//! [`crate::equation`], shared with the f32 [`crate::scalar`] evaluator.

crate::equation::lighting_equation!(
    f64,
    DVec3,
    DVec4,
    glam::Vec3::as_dvec3,
    glam::Vec4::as_dvec4
);
