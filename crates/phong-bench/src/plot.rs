//! Plots of the report as SVG (log-log axes): time against error, and error against a
//! swept parameter, with an optional horizontal guide line (1/255, a stated bound).

use plotters::prelude::*;

/// A named set of points, drawn as a line or as labelled markers.
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    /// Legend entry.
    pub name: String,
    /// `(x, y)` points; values at or below 0 are drawn at the axis floor.
    pub points: Vec<(f64, f64)>,
    /// A label per point (markers only); empty for none.
    pub labels: Vec<String>,
    /// Join the points with a line (otherwise markers only).
    pub line: bool,
    /// A thin line in the series' colour through these points (its Pareto front).
    pub front: Vec<(f64, f64)>,
}

impl Series {
    /// A line through `points`.
    #[must_use]
    pub fn line(name: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self {
            name: name.into(),
            points,
            labels: Vec::new(),
            line: true,
            front: Vec::new(),
        }
    }

    /// Markers at `points`, each with its label.
    #[must_use]
    pub fn markers(name: impl Into<String>, points: Vec<(f64, f64)>, labels: Vec<String>) -> Self {
        Self {
            name: name.into(),
            points,
            labels,
            line: false,
            front: Vec::new(),
        }
    }
}

/// One plot of the report.
#[derive(Clone, Debug, PartialEq)]
pub struct Plot {
    /// File name without the extension.
    pub file_stem: String,
    /// Caption.
    pub title: String,
    /// x-axis description.
    pub x_label: String,
    /// y-axis description.
    pub y_label: String,
    /// The data.
    pub series: Vec<Series>,
    /// Horizontal guide lines: value and name.
    pub guides: Vec<(f64, String)>,
}

/// Errors of drawing a plot.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The plotting library failed.
    #[error("could not draw the plot {file}: {reason}")]
    Draw {
        /// The plot's file stem.
        file: String,
        /// What plotters said.
        reason: String,
    },
}

const COLOURS: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
];

/// The axis range of the positive finite values, widened to whole decades and one
/// decade below the smallest (where zeros are drawn); `(floor, 10 floor)` without any.
fn log_range(values: impl Iterator<Item = f64>, floor: f64) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
    let mut zeros = false;
    for v in values.filter(|v| v.is_finite()) {
        if v <= 0.0 {
            zeros = true;
            continue;
        }
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() || hi <= 0.0 {
        return (floor, floor * 10.0);
    }
    if zeros {
        lo /= 10.0;
    }
    let lo = 10f64.powf(lo.log10().floor());
    let hi = 10f64.powf(hi.log10().ceil()).max(lo * 10.0);
    (lo, hi)
}

impl Plot {
    /// Draws the plot as an SVG document.
    pub fn svg(&self) -> Result<String, PlotError> {
        let mut out = String::new();
        self.draw(&mut out).map_err(|reason| PlotError::Draw {
            file: self.file_stem.clone(),
            reason,
        })?;
        Ok(out)
    }

    fn draw(&self, out: &mut String) -> Result<(), String> {
        let err = |e: &dyn std::fmt::Display| e.to_string();
        let xs = self
            .series
            .iter()
            .flat_map(|s| s.points.iter().map(|p| p.0));
        let (x0, x1) = log_range(xs, 1e-12);
        let ys = self
            .series
            .iter()
            .flat_map(|s| s.points.iter().map(|p| p.1))
            .chain(self.guides.iter().map(|g| g.0));
        let (y0, y1) = log_range(ys, 1e-12);
        let root = SVGBackend::with_string(out, (900, 560)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let mut chart = ChartBuilder::on(&root)
            .caption(&self.title, ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(46)
            .y_label_area_size(76)
            .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())
            .map_err(|e| err(&e))?;
        chart
            .configure_mesh()
            .x_desc(self.x_label.as_str())
            .y_desc(self.y_label.as_str())
            .x_label_formatter(&|v| format!("{v:.0e}"))
            .y_label_formatter(&|v| format!("{v:.0e}"))
            .draw()
            .map_err(|e| err(&e))?;
        let clamp = |(x, y): (f64, f64)| (x.max(x0), y.max(y0));
        for (k, (value, name)) in self.guides.iter().enumerate() {
            let style = ShapeStyle::from(&BLACK.mix(0.6)).stroke_width(1);
            chart
                .draw_series(DashedLineSeries::new(
                    [(x0, *value), (x1, *value)],
                    6,
                    4,
                    style,
                ))
                .map_err(|e| err(&e))?
                .label(name.as_str())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], BLACK.mix(0.6 - 0.1 * k as f64))
                });
        }
        for (k, series) in self.series.iter().enumerate() {
            let colour = COLOURS[k % COLOURS.len()];
            let points: Vec<(f64, f64)> = series
                .points
                .iter()
                .copied()
                .filter(|p| p.0.is_finite() && p.1.is_finite())
                .map(clamp)
                .collect();
            if series.front.len() > 1 {
                chart
                    .draw_series(LineSeries::new(
                        series.front.iter().copied().map(clamp),
                        if series.points.is_empty() {
                            BLACK.mix(0.35)
                        } else {
                            colour.mix(0.6)
                        }
                        .stroke_width(1),
                    ))
                    .map_err(|e| err(&e))?;
            }
            if series.line {
                chart
                    .draw_series(LineSeries::new(points.clone(), colour.stroke_width(2)))
                    .map_err(|e| err(&e))?
                    .label(series.name.as_str())
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour));
                chart
                    .draw_series(points.iter().map(|&p| Circle::new(p, 3, colour.filled())))
                    .map_err(|e| err(&e))?;
            } else if !points.is_empty() {
                chart
                    .draw_series(points.iter().enumerate().map(|(i, &p)| {
                        let label = series.labels.get(i).cloned().unwrap_or_default();
                        EmptyElement::at(p)
                            + Circle::new((0, 0), 4, colour.filled())
                            + Text::new(label, (6, -12), ("sans-serif", 12))
                    }))
                    .map_err(|e| err(&e))?
                    .label(series.name.as_str())
                    .legend(move |(x, y)| Circle::new((x + 10, y), 4, colour.filled()));
            }
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(|e| err(&e))?;
        root.present().map_err(|e| err(&e))?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn draws_lines_markers_guides_and_zeros() {
        let plot = Plot {
            file_stem: "t".to_owned(),
            title: "error".to_owned(),
            x_label: "triangles".to_owned(),
            y_label: "max error".to_owned(),
            series: vec![
                Series::line("vertex", vec![(100.0, 0.1), (1e6, 1e-3)]),
                Series::markers("f", vec![(1e-3, 0.0)], vec!["zero".to_owned()]),
            ],
            guides: vec![(1.0 / 255.0, "1/255".to_owned())],
        };
        let svg = plot.svg().expect("drawn");
        assert!(svg.starts_with("<svg"), "{}", &svg[..svg.len().min(200)]);
        assert!(svg.contains("1/255") && svg.contains("zero"));
        assert_eq!(log_range([0.5, 30.0].into_iter(), 1e-9), (0.1, 100.0));
        assert_eq!(log_range([0.0, 0.5].into_iter(), 1e-9), (0.01, 1.0));
        assert_eq!(log_range([0.0].into_iter(), 1e-9), (1e-9, 1e-8));
    }
}
