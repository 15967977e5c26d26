//! Error statistics against a reference: largest, RMS, and the fraction over 1/255.

/// One 8-bit step of a colour in [0, 1].
pub const ONE_STEP: f64 = 1.0 / 255.0;

/// Absolute errors of many values against their reference, in colour units (1 = full
/// scale) unless a section says otherwise.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct ErrorSummary {
    /// Largest absolute error.
    pub max: f64,
    /// Root mean square error.
    pub rms: f64,
    /// Fraction of the compared items (pixels, colour components) whose error exceeds 1/255.
    pub over_one_step: f64,
    /// Number of items compared.
    pub count: usize,
}

/// Accumulates errors into an [`ErrorSummary`].
#[derive(Clone, Copy, Debug, Default)]
pub struct ErrorAccumulator {
    max: f64,
    sum_sq: f64,
    over: usize,
    count: usize,
}

impl ErrorAccumulator {
    /// Adds one item's absolute error (NaN counts as an infinite error).
    pub fn add(&mut self, error: f64) {
        let e = if error.is_nan() {
            f64::INFINITY
        } else {
            error.abs()
        };
        self.max = self.max.max(e);
        self.sum_sq += e * e;
        if e > ONE_STEP {
            self.over += 1;
        }
        self.count += 1;
    }

    /// Merges another accumulator's items into this one.
    #[must_use]
    pub fn merge(self, other: Self) -> Self {
        Self {
            max: self.max.max(other.max),
            sum_sq: self.sum_sq + other.sum_sq,
            over: self.over + other.over,
            count: self.count + other.count,
        }
    }

    /// The statistics of the items added so far.
    #[must_use]
    pub fn summary(&self) -> ErrorSummary {
        if self.count == 0 {
            return ErrorSummary::default();
        }
        ErrorSummary {
            max: self.max,
            rms: (self.sum_sq / self.count as f64).sqrt(),
            over_one_step: self.over as f64 / self.count as f64,
            count: self.count,
        }
    }
}

impl FromIterator<f64> for ErrorAccumulator {
    fn from_iter<I: IntoIterator<Item = f64>>(iter: I) -> Self {
        let mut acc = Self::default();
        for e in iter {
            acc.add(e);
        }
        acc
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn summary_of_known_errors() {
        let s = [0.0, 3.0 / 255.0, -4.0 / 255.0, 0.5 / 255.0]
            .into_iter()
            .collect::<ErrorAccumulator>()
            .summary();
        assert!((s.max - 4.0 / 255.0).abs() < 1e-15);
        assert_eq!(s.over_one_step, 0.5);
        assert_eq!(s.count, 4);
        let rms = ((9.0 + 16.0 + 0.25) / 4.0f64).sqrt() / 255.0;
        assert!((s.rms - rms).abs() < 1e-15);
        let nan: ErrorAccumulator = [f64::NAN].into_iter().collect();
        assert_eq!(nan.summary().max, f64::INFINITY);
        assert_eq!(ErrorAccumulator::default().summary().count, 0);
    }
}
