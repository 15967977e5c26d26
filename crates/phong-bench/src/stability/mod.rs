//! Numerical stability studies: each sweeps one hard parameter and measures phong's
//! formulation (and the naive one it replaces) against f64 or exact rational results.
//! The report plots them; `tests/stability.rs` checks each against its stated bound.

use crate::plot::{Plot, Series};
use crate::report::{ErrorUnit, Row, Section};
use crate::stats::ErrorSummary;

mod cone;
mod fixtures;
mod shadow;
mod terms;

pub use cone::{cone_names, khr_cone_naive_f32, khr_cone_narrow, khr_cone_stable_f32};
pub use shadow::{
    EPS64, names, shadow_far_coordinates, shadow_far_plane, shadow_grazing, shadow_light_height,
};
pub use terms::{
    attenuation_extremes, attenuation_names, shininess_names, shininess_near_one,
    spot_cutoff_near_90,
};

/// f32 unit roundoff.
pub const EPS32: f64 = f32::EPSILON as f64 / 2.0;

/// One study: curves of error against the hard parameter.
#[derive(Clone, Debug, PartialEq)]
pub struct Study {
    /// Identifier (plot file stem).
    pub id: &'static str,
    /// Heading.
    pub title: String,
    /// What is swept, what is measured, what guards the result.
    pub text: String,
    /// The swept parameter.
    pub x_label: String,
    /// The error measured.
    pub y_label: String,
    /// One curve per formulation; bounds are curves too (their names start with "bound").
    pub curves: Vec<Series>,
}

impl Study {
    /// The curve named `name`.
    #[must_use]
    pub fn curve(&self, name: &str) -> Option<&Series> {
        self.curves.iter().find(|c| c.name == name)
    }

    /// The study as a report section: the worst point of each curve, and the plot.
    #[must_use]
    pub fn section(&self) -> Section {
        let rows = self
            .curves
            .iter()
            .filter_map(|c| {
                let worst = c
                    .points
                    .iter()
                    .copied()
                    .max_by(|a, b| a.1.total_cmp(&b.1))?;
                let mut row = Row::new(self.title.clone(), c.name.clone());
                row.parameter = Some(worst.0);
                row.error = Some(ErrorSummary {
                    max: worst.1,
                    rms: (c.points.iter().map(|p| p.1 * p.1).sum::<f64>() / c.points.len() as f64)
                        .sqrt(),
                    over_one_step: 0.0,
                    count: c.points.len(),
                });
                row.note = format!("worst at {} = {:.3e}", self.x_label, worst.0);
                Some(row)
            })
            .collect();
        Section {
            id: self.id,
            title: self.title.clone(),
            text: self.text.clone(),
            error_unit: ErrorUnit::Plain,
            rows,
            plots: vec![Plot {
                file_stem: format!("stability_{}", self.id),
                title: self.title.clone(),
                x_label: self.x_label.clone(),
                y_label: self.y_label.clone(),
                series: self.curves.clone(),
                guides: Vec::new(),
            }],
            ..Section::default()
        }
    }
}

/// `n` values from `10^lo` to `10^hi`, evenly spaced in the exponent.
#[must_use]
pub fn log_sweep(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    let n = n.max(2);
    (0..n)
        .map(|k| 10f64.powf(lo + (hi - lo) * k as f64 / (n - 1) as f64))
        .collect()
}

/// A study's sweep: points per sweep to the study.
type StudyFn = fn(usize) -> Study;

/// Number of studies [`all`] runs.
pub const STUDY_COUNT: usize = 8;

/// Every study with `points` per sweep, each announced to `progress`.
pub fn all(points: usize, progress: &mut dyn crate::Progress) -> Vec<Study> {
    let studies: [(&str, StudyFn); STUDY_COUNT] = [
        ("shadow: light height", shadow_light_height),
        ("shadow: grazing light", shadow_grazing),
        ("shadow: far coordinates", shadow_far_coordinates),
        ("shadow: far plane", shadow_far_plane),
        ("narrow KHR cones", khr_cone_narrow),
        ("spot cutoffs near 90", spot_cutoff_near_90),
        ("attenuation extremes", attenuation_extremes),
        ("shininess near n.h = 1", shininess_near_one),
    ];
    studies
        .into_iter()
        .map(|(name, study)| {
            progress.step(&format!("Stability: {name}"));
            study(points)
        })
        .collect()
}
