//! The report's data model and its Markdown and CSV forms.

use std::fmt::Write as _;

use crate::plot::Plot;
use crate::stats::ErrorSummary;
use crate::timing::Timing;

/// One measured configuration: a variant of a case, with its time and its error.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Row {
    /// The workload or scene.
    pub case: String,
    /// The choice measured (implementation, shading mode, threshold, ...).
    pub variant: String,
    /// Repeated run times, where the variant is timed.
    pub time: Option<Timing>,
    /// Work per second (of [`Section::rate_unit`]), where it means something.
    pub rate: Option<f64>,
    /// Error against the section's reference, where measured.
    pub error: Option<ErrorSummary>,
    /// A number the case is swept over (triangles, threshold, angle), for plots.
    pub parameter: Option<f64>,
    /// Anything else worth saying about this row.
    pub note: String,
}

impl Row {
    /// A row with only its names filled in.
    #[must_use]
    pub fn new(case: impl Into<String>, variant: impl Into<String>) -> Self {
        Self {
            case: case.into(),
            variant: variant.into(),
            time: None,
            rate: None,
            error: None,
            parameter: None,
            note: String::new(),
        }
    }
}

/// A part of the report: what was measured, against what, and the results.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Section {
    /// Short identifier, used in the CSV and the plot file names.
    pub id: &'static str,
    /// Heading.
    pub title: String,
    /// Markdown paragraphs before the table: the workload, what the error is against.
    pub text: String,
    /// Unit of [`Row::rate`] (e.g. "vertex-lights/s"); empty when no row has a rate.
    pub rate_unit: &'static str,
    /// What the errors are in (e.g. "8-bit steps" or "colour units").
    pub error_unit: ErrorUnit,
    /// The measurements.
    pub rows: Vec<Row>,
    /// Plots of this section.
    pub plots: Vec<Plot>,
    /// Markdown after the table: the conclusion drawn from the numbers.
    pub findings: String,
}

/// How a section's errors are shown.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ErrorUnit {
    /// Colour units (1 = full scale), shown as multiples of 1/255.
    #[default]
    Colour,
    /// Plain numbers (lengths, factors), shown in scientific notation.
    Plain,
}

/// The whole report.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Report {
    /// Where and when it was measured, and with which command.
    pub provenance: Provenance,
    /// The speed-against-error sections.
    pub sections: Vec<Section>,
    /// The numerical stability studies.
    pub stability: Vec<Section>,
}

/// Machine, date and command of a report.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Provenance {
    /// CPU model and core count.
    pub cpu: String,
    /// The wgpu adapter the GPU sections used.
    pub adapter: String,
    /// UTC date and time of the run.
    pub date: String,
    /// The command that made the report.
    pub command: String,
    /// Whether `--quick` sizes were used.
    pub quick: bool,
    /// Total run time, seconds.
    pub seconds: f64,
}

/// Seconds with a unit that keeps three significant digits.
#[must_use]
pub fn format_time(seconds: f64) -> String {
    if seconds >= 1.0 {
        format!("{seconds:.3} s")
    } else if seconds >= 1e-3 {
        format!("{:.3} ms", seconds * 1e3)
    } else if seconds >= 1e-6 {
        format!("{:.3} µs", seconds * 1e6)
    } else {
        format!("{:.1} ns", seconds * 1e9)
    }
}

fn format_rate(rate: f64) -> String {
    if rate >= 1e9 {
        format!("{:.2} G", rate / 1e9)
    } else if rate >= 1e6 {
        format!("{:.2} M", rate / 1e6)
    } else if rate >= 1e3 {
        format!("{:.2} k", rate / 1e3)
    } else {
        format!("{rate:.2}")
    }
}

fn format_error(value: f64, unit: ErrorUnit) -> String {
    match unit {
        ErrorUnit::Colour => {
            let steps = value * 255.0;
            if steps == 0.0 {
                "0".to_owned()
            } else if steps >= 0.01 {
                format!("{steps:.3}/255")
            } else {
                format!("{steps:.2e}/255")
            }
        }
        ErrorUnit::Plain => {
            if value == 0.0 {
                "0".to_owned()
            } else {
                format!("{value:.3e}")
            }
        }
    }
}

impl Section {
    /// The section as Markdown: heading, text, table, plots (linked from `plot_dir`,
    /// relative to the Markdown file), findings.
    #[must_use]
    pub fn markdown(&self, plot_dir: &str) -> String {
        let mut md = String::new();
        let _ = writeln!(md, "## {}\n", self.title);
        if !self.text.is_empty() {
            let _ = writeln!(md, "{}\n", self.text.trim_end());
        }
        let has_time = self.rows.iter().any(|r| r.time.is_some());
        let has_rate = self.rows.iter().any(|r| r.rate.is_some());
        let has_error = self.rows.iter().any(|r| r.error.is_some());
        let has_note = self.rows.iter().any(|r| !r.note.is_empty());
        let mut header = vec!["Case", "Variant"];
        if has_time {
            header.extend(["Median time", "Spread (±%)"]);
        }
        let rate_header = format!("Rate ({})", self.rate_unit);
        if has_rate {
            header.push(&rate_header);
        }
        let over_column = self.error_unit == ErrorUnit::Colour;
        if has_error {
            header.extend(["Max error", "RMS error"]);
            if over_column {
                header.push("Over 1/255");
            }
        }
        if has_note {
            header.push("Note");
        }
        let _ = writeln!(md, "| {} |", header.join(" | "));
        let _ = writeln!(md, "|{}", header.iter().map(|_| "---|").collect::<String>());
        for row in &self.rows {
            let mut cells = vec![row.case.clone(), row.variant.clone()];
            if has_time {
                match row.time {
                    Some(t) => cells.extend([
                        format_time(t.median_s),
                        format!("{:.1} (n={})", t.spread_percent(), t.runs),
                    ]),
                    None => cells.extend(["".to_owned(), "".to_owned()]),
                }
            }
            if has_rate {
                cells.push(row.rate.map(format_rate).unwrap_or_default());
            }
            if has_error {
                match row.error {
                    Some(e) => {
                        cells.extend([
                            format_error(e.max, self.error_unit),
                            format_error(e.rms, self.error_unit),
                        ]);
                        if over_column {
                            cells.push(format!("{:.4}%", 100.0 * e.over_one_step));
                        }
                    }
                    None => {
                        cells.extend(["".to_owned(), "".to_owned()]);
                        if over_column {
                            cells.push(String::new());
                        }
                    }
                }
            }
            if has_note {
                cells.push(row.note.replace('|', "/"));
            }
            let _ = writeln!(md, "| {} |", cells.join(" | "));
        }
        md.push('\n');
        for plot in &self.plots {
            let _ = writeln!(
                md,
                "![{}]({}/{}.svg)\n",
                plot.title, plot_dir, plot.file_stem
            );
        }
        if !self.findings.is_empty() {
            let _ = writeln!(md, "{}\n", self.findings.trim_end());
        }
        md
    }
}

impl Report {
    /// The whole report as Markdown, plots linked from `plot_dir`.
    #[must_use]
    pub fn markdown(&self, plot_dir: &str) -> String {
        let p = &self.provenance;
        let mut md = String::new();
        let _ = writeln!(md, "# phong: speed against error\n");
        let _ = writeln!(
            md,
            "Generated by `phong bench`; do not edit by hand, run the command again.\n"
        );
        let _ = writeln!(md, "- Command: `{}`", p.command);
        let _ = writeln!(md, "- Date (UTC): {}", p.date);
        let _ = writeln!(md, "- CPU: {}", p.cpu);
        let _ = writeln!(md, "- GPU adapter: {}", p.adapter);
        let _ = writeln!(
            md,
            "- Sizes: {}; the whole run took {:.0} s",
            if p.quick { "--quick" } else { "full" },
            p.seconds
        );
        let _ = writeln!(
            md,
            "- Times are the median of repeated runs after one warm-up run, with half the \
             range of the runs as spread. Errors are absolute, against the reference each \
             section names; colour errors are in 8-bit steps (1/255 of full scale).\n"
        );
        for s in &self.sections {
            md.push_str(&s.markdown(plot_dir));
        }
        if !self.stability.is_empty() {
            let _ = writeln!(md, "# Numerical stability\n");
            for s in &self.stability {
                md.push_str(&s.markdown(plot_dir).replacen("## ", "## Stability: ", 1));
            }
        }
        md
    }

    /// Every row of every section as CSV (one header line).
    pub fn csv(&self) -> Result<String, csv::Error> {
        let mut w = csv::Writer::from_writer(Vec::new());
        w.write_record([
            "section",
            "case",
            "variant",
            "parameter",
            "median_s",
            "min_s",
            "max_s",
            "runs",
            "rate",
            "rate_unit",
            "error_max",
            "error_rms",
            "error_over_one_step",
            "error_count",
            "note",
        ])?;
        let opt = |v: Option<f64>| v.map(|x| format!("{x:e}")).unwrap_or_default();
        for s in self.sections.iter().chain(&self.stability) {
            for r in &s.rows {
                w.write_record([
                    s.id.to_owned(),
                    r.case.clone(),
                    r.variant.clone(),
                    opt(r.parameter),
                    opt(r.time.map(|t| t.median_s)),
                    opt(r.time.map(|t| t.min_s)),
                    opt(r.time.map(|t| t.max_s)),
                    r.time.map(|t| t.runs.to_string()).unwrap_or_default(),
                    opt(r.rate),
                    s.rate_unit.to_owned(),
                    opt(r.error.map(|e| e.max)),
                    opt(r.error.map(|e| e.rms)),
                    opt(r.error.map(|e| e.over_one_step)),
                    r.error.map(|e| e.count.to_string()).unwrap_or_default(),
                    r.note.clone(),
                ])?;
            }
        }
        let bytes = w.into_inner().map_err(|e| e.into_error())?;
        Ok(String::from_utf8_lossy(&bytes).into_owned())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn markdown_table_and_csv_carry_every_row() {
        let mut row = Row::new("sphere", "per fragment");
        row.time = Timing::from_runs(vec![0.010, 0.012, 0.011]);
        row.error = Some(ErrorSummary {
            max: 2.0 / 255.0,
            rms: 0.5 / 255.0,
            over_one_step: 0.25,
            count: 4,
        });
        let section = Section {
            id: "gpu",
            title: "GPU".to_owned(),
            rows: vec![row, Row::new("sphere", "untimed")],
            ..Section::default()
        };
        let md = section.markdown("plots");
        assert!(md.contains("| sphere | per fragment | 11.000 ms | 9.1 (n=3) | 2.000/255 | 0.500/255 | 25.0000% |"), "{md}");
        let report = Report {
            sections: vec![section],
            ..Report::default()
        };
        let csv = report.csv().expect("csv");
        assert_eq!(csv.lines().count(), 3, "{csv}");
        assert!(csv.contains("gpu,sphere,per fragment,,1.1e-2"), "{csv}");
    }
}
