//! The light editor's plots: the distance term over the scene's extent and the spot
//! factor over a range fitted to the cutoff, with units, ticks and values under the
//! pointer.

use egui::Ui;
use egui_plot::{AxisHints, HLine, HoverPosition, Line, Plot, PlotPoints, VLine};
use phong_core::Light;

use super::significant;

/// Where the attenuation plot clips the factor (infinite at d = 0 without a0).
const ATTENUATION_PLOT_MAX: f64 = 10.0;

/// A small plot that keeps its ranges (no drag, zoom or scroll) and shows the curve's
/// values under the pointer as `x_name = .., y_name = ..`.
fn fixed_plot<'a>(id: &'a str, x_name: &'a str, y_name: &'a str, x_label: String) -> Plot<'a> {
    // Tick labels 28 points apart at least (egui_plot's default of 60 left a narrow
    // panel's distance axis with only its "0").
    let x_axis = AxisHints::new_x().label(x_label).label_spacing(28.0..=40.0);
    Plot::new(id)
        .custom_x_axes(vec![x_axis])
        .height(120.0)
        .allow_scroll(false)
        .allow_drag(false)
        .allow_zoom(false)
        .allow_boxed_zoom(false)
        .label_formatter(move |hover| {
            let (HoverPosition::NearDataPoint { position, .. }
            | HoverPosition::Elsewhere { position }) = *hover;
            Some(format!(
                "{x_name} = {}\n{y_name} = {}",
                significant(position.x),
                significant(position.y)
            ))
        })
}

/// The light's distance term ([`phong_core::reference::attenuation`]) over
/// `[0, max_distance]` (scene units), cut at [`ATTENUATION_PLOT_MAX`] (the axis says
/// so when it is), with the line of no attenuation.
pub(super) fn attenuation_plot(ui: &mut Ui, light: &Light, max_distance: f64) {
    let (points, clipped) = attenuation_curve(light, max_distance);
    let peak = points.iter().map(|p| p[1]).fold(1.0, f64::max);
    let points: PlotPoints = points.into_iter().collect();
    let x_label = if clipped {
        format!("distance (scene units); factor cut at {ATTENUATION_PLOT_MAX}")
    } else {
        "distance (scene units)".to_owned()
    };
    fixed_plot("attenuation plot", "d", "factor", x_label)
        .y_axis_label("factor")
        .default_x_bounds(0.0, max_distance.max(1e-6))
        .default_y_bounds(0.0, peak * 1.1)
        .show(ui, |plot| {
            plot.line(Line::new("distance term", points));
            plot.hline(HLine::new("1: no attenuation", 1.0));
        });
}

/// The attenuation plot's points over `[0, max_distance]`, the factor clipped at
/// [`ATTENUATION_PLOT_MAX`], and whether it was.
fn attenuation_curve(light: &Light, max_distance: f64) -> (Vec<[f64; 2]>, bool) {
    let mut clipped = false;
    let points = (0..=200)
        .map(|k| {
            let d = max_distance * f64::from(k) / 200.0;
            let factor = phong_core::reference::attenuation(light, Some(d));
            if factor > ATTENUATION_PLOT_MAX || factor.is_nan() {
                clipped = true;
            }
            [d, factor.min(ATTENUATION_PLOT_MAX)]
        })
        .collect();
    (points, clipped)
}

/// The widest angle the spot plot shows: a margin past the cutoff, at most 90 degrees.
fn spot_plot_range_deg(cutoff_deg: f64) -> f64 {
    if cutoff_deg >= 90.0 {
        90.0
    } else {
        (cutoff_deg * 1.5).max(cutoff_deg + 2.0).min(90.0)
    }
}

/// The spot factor ([`phong_core::reference::cone_factor`]) against the angle from the
/// axis, over a range fitted to the cutoff (marked).
pub(super) fn spot_plot(ui: &mut Ui, light: &Light) {
    let cutoff = f64::from(light.spot_cutoff);
    let range = spot_plot_range_deg(cutoff);
    let points: PlotPoints = (0..=240)
        .map(|k| {
            let angle_deg = range * f64::from(k) / 240.0;
            let c = angle_deg.to_radians().cos();
            [angle_deg, phong_core::reference::cone_factor(light, c)]
        })
        .collect();
    fixed_plot(
        "spot plot",
        "angle",
        "factor",
        "degrees from the axis".to_owned(),
    )
    .y_axis_label("spot factor")
    .default_x_bounds(0.0, range)
    .default_y_bounds(0.0, 1.1)
    .show(ui, |plot| {
        plot.line(Line::new("spot factor", points));
        plot.vline(VLine::new("cutoff", cutoff));
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_attenuation_curve_says_when_it_clips() {
        let mut light = Light::GL_LIGHT0;
        let (points, clipped) = attenuation_curve(&light, 5.0);
        assert!(!clipped);
        assert!(points.iter().all(|p| p[1] == 1.0));
        assert_eq!(points.last().map(|p| p[0]), Some(5.0));
        light.constant_attenuation = 0.0;
        light.quadratic_attenuation = 1.0;
        let (points, clipped) = attenuation_curve(&light, 5.0);
        assert!(clipped, "1/d^2 is infinite at 0");
        assert_eq!(points[0][1], ATTENUATION_PLOT_MAX);
        assert!((points[200][1] - 1.0 / 25.0).abs() < 1e-12);
    }

    #[test]
    fn the_spot_plot_spans_a_margin_past_the_cutoff() {
        assert_eq!(spot_plot_range_deg(8.0), 12.0);
        assert_eq!(spot_plot_range_deg(1.0), 3.0);
        assert_eq!(spot_plot_range_deg(80.0), 90.0);
        assert_eq!(spot_plot_range_deg(180.0), 90.0);
    }
}
