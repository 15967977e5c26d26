//! Typed validation errors that name the offending parameter and value.

use std::fmt;

/// The legal range a parameter was checked against, for error messages.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LegalRange {
    /// `[0, 128]`: shininess and spot exponent.
    ZeroTo128,
    /// `[0, 90]` or exactly `180`: spot cutoff in degrees.
    SpotCutoff,
    /// `>= 0`: attenuation coefficients.
    NonNegative,
    /// `> 0`: a glTF range.
    Positive,
    /// `[0, spot_cutoff]`: a glTF inner cone angle.
    ZeroToCutoff,
}

impl fmt::Display for LegalRange {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            LegalRange::ZeroTo128 => "[0, 128]",
            LegalRange::SpotCutoff => "[0, 90] and is not 180",
            LegalRange::NonNegative => "[0, infinity)",
            LegalRange::Positive => "(0, infinity)",
            LegalRange::ZeroToCutoff => "[0, spot_cutoff]",
        })
    }
}

/// A lighting parameter that OpenGL would reject with `GL_INVALID_VALUE`.
///
/// `path` names the parameter in the field names of `phong eval`
/// (`lights[2].spot_cutoff`, `material.front.diffuse[1]`).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ValidationError {
    /// NaN or an infinity.
    #[error("{path}: {value} is not a finite number")]
    NotFinite {
        /// Field path of the parameter.
        path: String,
        /// The rejected value.
        value: f32,
    },
    /// A finite value outside the parameter's legal range.
    #[error("{path}: {value} is outside {range}")]
    OutOfRange {
        /// Field path of the parameter.
        path: String,
        /// The rejected value.
        value: f32,
        /// The range it must lie in.
        range: LegalRange,
    },
    /// A spot light (cutoff other than 180) whose direction has zero length.
    #[error("{path}: the spot direction is (0, 0, 0) but spot_cutoff is {cutoff}, not 180")]
    ZeroSpotDirection {
        /// Field path of the spot direction.
        path: String,
        /// The light's cutoff in degrees.
        cutoff: f32,
    },
}

impl ValidationError {
    /// The field path of the rejected parameter.
    #[must_use]
    pub fn path(&self) -> &str {
        match self {
            ValidationError::NotFinite { path, .. }
            | ValidationError::OutOfRange { path, .. }
            | ValidationError::ZeroSpotDirection { path, .. } => path,
        }
    }

    /// The same error with `prefix.` put in front of its path.
    #[must_use]
    pub fn within(mut self, prefix: &str) -> Self {
        let path = match &mut self {
            ValidationError::NotFinite { path, .. }
            | ValidationError::OutOfRange { path, .. }
            | ValidationError::ZeroSpotDirection { path, .. } => path,
        };
        *path = format!("{prefix}.{path}");
        self
    }
}

/// Checks that `value` is finite.
pub(crate) fn check_finite(path: &str, value: f32) -> Result<(), ValidationError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(ValidationError::NotFinite {
            path: path.to_owned(),
            value,
        })
    }
}

/// Checks every component of a vector is finite, naming the component by index.
pub(crate) fn check_finite_components(path: &str, values: &[f32]) -> Result<(), ValidationError> {
    for (i, &v) in values.iter().enumerate() {
        check_finite(&format!("{path}[{i}]"), v)?;
    }
    Ok(())
}

/// Checks that `value` is finite and lies in `range`.
pub(crate) fn check_range(
    path: &str,
    value: f32,
    range: LegalRange,
) -> Result<(), ValidationError> {
    check_finite(path, value)?;
    let legal = match range {
        LegalRange::ZeroTo128 => (0.0..=128.0).contains(&value),
        LegalRange::SpotCutoff => (0.0..=90.0).contains(&value) || value == 180.0,
        LegalRange::NonNegative => value >= 0.0,
        LegalRange::Positive => value > 0.0,
        LegalRange::ZeroToCutoff => value >= 0.0,
    };
    if legal {
        Ok(())
    } else {
        Err(ValidationError::OutOfRange {
            path: path.to_owned(),
            value,
            range,
        })
    }
}
