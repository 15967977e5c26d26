//! Exposure: how many GL light-colour units one candela (point and spot lights) or one
//! lux (directional lights) of a KHR_lights_punctual light becomes.
//!
//! glTF light intensities are photometric, and real exports span six orders of
//! magnitude (a Blender sun of 10,000 lux, a Khronos sample's point light of 1 cd): one
//! fixed scale leaves most scenes black or white. [`auto_exposure`] picks the scale from
//! the scene's own lights; the rule and why are in `docs/MAPPING.md`. The exposure only
//! ever multiplies the GL colours of the imported (photometric) lights, so the GL model
//! stays exact for the exposed values; lights added in phong are in GL units already and
//! are left alone.

use glam::{Vec3, Vec4};
use phong_core::reference::{khr_cone, khr_range_window};

use crate::{PunctualKind, Scene, SceneLight};

/// The linear display level the key light's illuminance at the scene's centre is
/// mapped to. A white Lambertian surface facing the key light then shows 0.5, and with
/// OpenGL's default global ambient (0.2) 0.7 (sRGB 218 of 255): below saturation, with
/// room for highlights, fill lights and surfaces lit at normal incidence.
pub const KEY_DISPLAY_LEVEL: f64 = 0.5;

/// The least distance (as a fraction of the scene's bounding radius) at which a point or
/// spot light's inverse square is taken, so that a light at the very centre does not
/// set the exposure through an infinitesimal distance.
pub const MIN_KEY_DISTANCE_FRACTION: f64 = 0.25;

/// The exposures [`auto_exposure`] may choose: 2^-40 to 2^40 GL units per cd or lux,
/// wide enough for any real light and narrow enough that the GL colours stay normal
/// `f32` numbers.
pub const EXPOSURE_RANGE: (f32, f32) = (1.0 / 1_099_511_627_776.0, 1_099_511_627_776.0);

/// What [`auto_exposure`] found: the light it keyed on and its illuminance.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct KeyLight {
    /// Index into [`Scene::lights`].
    pub light: usize,
    /// The light's illuminance at the centre of the scene's bounds (lux, in its
    /// brightest channel), before exposure.
    pub illuminance_lux: f64,
}

/// The photometric illuminance (lux, brightest channel) an imported light gives at
/// `point`, by KHR_lights_punctual's own falloff (inverse square with its range window,
/// its smooth cone), from where the GL light now is. `None` for a light without source
/// values (added in phong) or one that is off.
#[must_use]
pub fn illuminance_lux(light: &SceneLight, point: Vec3, min_distance: f64) -> Option<f64> {
    let source = light.source.filter(|_| light.enabled)?;
    let brightest = f64::from(Vec3::from(source.color).max_element().max(0.0));
    let intensity = f64::from(source.intensity.max(0.0)) * brightest;
    let position = light.gl.position.as_dvec4();
    if position.w == 0.0 {
        return Some(intensity);
    }
    let to_point = point.as_dvec3() - position.truncate() / position.w;
    let distance = to_point.length();
    let window = source
        .range
        .filter(|r| *r > 0.0)
        .map_or(1.0, |r| khr_range_window(distance, f64::from(r)));
    let cone = match source.kind {
        PunctualKind::Spot {
            inner_cone_angle,
            outer_cone_angle,
        } => {
            let axis = light.gl.spot_direction.as_dvec3().normalize_or_zero();
            let direction = to_point.normalize_or(axis);
            let angle = direction.dot(axis).clamp(-1.0, 1.0).acos();
            khr_cone(
                angle,
                f64::from(inner_cone_angle),
                f64::from(outer_cone_angle),
            )
        }
        _ => 1.0,
    };
    let d = distance.max(min_distance);
    Some(intensity * window * cone / (d * d))
}

/// The exposure that maps the key light (the imported light giving the most
/// illuminance at the centre of the scene's bounds) to [`KEY_DISPLAY_LEVEL`], and that
/// light; `None` when no imported light that is on reaches the centre.
#[must_use]
pub fn auto_exposure(scene: &Scene) -> Option<(f32, KeyLight)> {
    let centre = scene.bounds.center();
    let radius = if scene.bounds.is_empty() {
        1.0
    } else {
        f64::from((scene.bounds.max - scene.bounds.min).length()) / 2.0
    };
    let min_distance = (radius * MIN_KEY_DISTANCE_FRACTION).max(f64::MIN_POSITIVE);
    let key = scene
        .lights
        .iter()
        .enumerate()
        .filter_map(|(light, l)| {
            let illuminance_lux = illuminance_lux(l, centre, min_distance)?;
            (illuminance_lux.is_finite() && illuminance_lux > 0.0).then_some(KeyLight {
                light,
                illuminance_lux,
            })
        })
        .max_by(|a, b| a.illuminance_lux.total_cmp(&b.illuminance_lux))?;
    let exposure = (KEY_DISPLAY_LEVEL / key.illuminance_lux) as f32;
    Some((exposure.clamp(EXPOSURE_RANGE.0, EXPOSURE_RANGE.1), key))
}

/// Whether `value` is an exposure phong accepts: within [`EXPOSURE_RANGE`] (so not NaN).
#[must_use]
pub fn is_exposure(value: f32) -> bool {
    (EXPOSURE_RANGE.0..=EXPOSURE_RANGE.1).contains(&value)
}

/// Exposure in EV stops (`log2`), as the viewer shows it.
#[must_use]
pub fn exposure_ev(exposure: f32) -> f32 {
    exposure.log2()
}

/// The exposure of `ev` stops, within [`EXPOSURE_RANGE`].
#[must_use]
pub fn exposure_from_ev(ev: f32) -> f32 {
    ev.exp2().clamp(EXPOSURE_RANGE.0, EXPOSURE_RANGE.1)
}

/// The exposure asked for: chosen from the scene's lights, or a given value.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum Exposure {
    /// [`auto_exposure`], unless the scene file records the exposure it was saved at.
    #[default]
    Auto,
    /// This many GL units per cd or lux (finite, > 0).
    Fixed(f32),
}

impl std::str::FromStr for Exposure {
    type Err = String;

    /// `auto`, or a number within [`EXPOSURE_RANGE`].
    fn from_str(text: &str) -> Result<Self, String> {
        if text.eq_ignore_ascii_case("auto") {
            return Ok(Self::Auto);
        }
        match text.parse::<f32>() {
            Ok(value) if is_exposure(value) => Ok(Self::Fixed(value)),
            _ => Err(format!(
                "'{text}' is not an exposure: give 'auto' or a number from {:e} to {:e} (GL units per cd or lux)",
                EXPOSURE_RANGE.0, EXPOSURE_RANGE.1
            )),
        }
    }
}

/// Why a scene has the exposure it has.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
#[serde(tag = "rule", rename_all = "snake_case")]
pub enum ExposureRule {
    /// [`auto_exposure`] keyed on this light.
    Auto {
        /// Its index and illuminance at the centre.
        #[serde(flatten)]
        key: KeyLight,
    },
    /// The scene file records it (saved by phong).
    Saved,
    /// Given (`--exposure VALUE`).
    Requested,
    /// No imported light that is on reaches the scene's centre: the scene's exposure is
    /// kept (1 for a glTF file).
    NoPhotometricLight,
}

/// The exposure a scene was given, and why.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct ExposureUsed {
    /// GL units per cd or lux.
    pub value: f32,
    /// The same in EV stops.
    pub ev: f32,
    /// Why.
    #[serde(flatten)]
    pub rule: ExposureRule,
}

impl Default for ExposureUsed {
    /// A scene at exposure 1 without photometric lights.
    fn default() -> Self {
        Self {
            value: 1.0,
            ev: 0.0,
            rule: ExposureRule::NoPhotometricLight,
        }
    }
}

impl ExposureUsed {
    /// One line for people: the value, its stops and why.
    #[must_use]
    pub fn describe(&self) -> String {
        let why = match self.rule {
            ExposureRule::Auto { key } => format!(
                "auto: light {} gives {} lux at the scene's centre, shown at {KEY_DISPLAY_LEVEL}",
                key.light,
                significant(key.illuminance_lux)
            ),
            ExposureRule::Saved => "as saved in the scene file".to_owned(),
            ExposureRule::Requested => "as given".to_owned(),
            ExposureRule::NoPhotometricLight => "no glTF light reaches the scene".to_owned(),
        };
        format!(
            "{} GL units per cd or lux ({:+.2} EV; {why})",
            significant(f64::from(self.value)),
            self.ev
        )
    }
}

/// `x` with four significant digits, without an exponent in the usual range.
fn significant(x: f64) -> String {
    if x != 0.0 && (x.abs() < 1e-3 || x.abs() >= 1e6) {
        format!("{x:.3e}")
    } else {
        let decimals = (3 - x.abs().log10().floor() as i32).clamp(0, 6) as usize;
        format!("{x:.decimals$}")
    }
}

/// Gives `scene` the exposure `requested` asks for, and says which and why; `saved`:
/// the scene file recorded the exposure its lights are at (`Scene::exposure`), which
/// `Auto` keeps, so that a saved scene looks as it did.
pub fn expose(scene: &mut Scene, requested: Exposure, saved: bool) -> ExposureUsed {
    let rule = match requested {
        Exposure::Fixed(value) => {
            scene.set_exposure(value);
            ExposureRule::Requested
        }
        Exposure::Auto if saved => ExposureRule::Saved,
        Exposure::Auto => match auto_exposure(scene) {
            Some((value, key)) => {
                scene.set_exposure(value);
                ExposureRule::Auto { key }
            }
            None => ExposureRule::NoPhotometricLight,
        },
    };
    ExposureUsed {
        value: scene.exposure,
        ev: exposure_ev(scene.exposure),
        rule,
    }
}

/// Rescales the imported lights among `lights` from exposure `from` to `to` (both
/// finite, > 0; otherwise nothing changes): their GL colours (ambient, diffuse, specular)
/// are multiplied by `to / from`, saturating at `f32::MAX` (an edited colour of 1e30
/// taken up many stops stays finite). Lights added in phong are in GL units and stay as
/// they are. Returns whether it rescaled.
pub fn rescale_lights(lights: &mut [SceneLight], from: f32, to: f32) -> bool {
    let legal = |e: f32| e.is_finite() && e > 0.0;
    if !(legal(from) && legal(to)) || from == to {
        return false;
    }
    let scale = f64::from(to) / f64::from(from);
    let times = |c: Vec4| {
        let scaled = c.truncate().as_dvec3() * scale;
        scaled
            .clamp(
                glam::DVec3::splat(-f64::from(f32::MAX)),
                glam::DVec3::splat(f64::from(f32::MAX)),
            )
            .as_vec3()
            .extend(c.w)
    };
    for light in lights.iter_mut().filter(|l| l.source.is_some()) {
        light.gl.ambient = times(light.gl.ambient);
        light.gl.diffuse = times(light.gl.diffuse);
        light.gl.specular = times(light.gl.specular);
    }
    true
}

impl Scene {
    /// Sets the exposure to `exposure` (finite, > 0; otherwise nothing changes),
    /// rescaling the imported lights ([`rescale_lights`]).
    pub fn set_exposure(&mut self, exposure: f32) {
        if rescale_lights(&mut self.lights, self.exposure, exposure) {
            self.exposure = exposure;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Bounds, PunctualSource};
    use phong_core::Light;

    fn imported(kind: PunctualKind, intensity: f32, position: Vec4) -> SceneLight {
        SceneLight {
            name: None,
            gl: Light {
                position,
                diffuse: Vec4::new(intensity, intensity, intensity, 1.0),
                specular: Vec4::new(intensity, intensity, intensity, 1.0),
                spot_direction: Vec3::NEG_Y,
                ..Light::GL_LIGHT_OTHER
            },
            source: Some(PunctualSource {
                kind,
                color: [1.0, 0.5, 0.25],
                intensity,
                range: None,
            }),
            enabled: true,
            casts_shadows: true,
            placement: None,
            file_light: None,
        }
    }

    fn scene_with(lights: Vec<SceneLight>) -> Scene {
        Scene {
            lights,
            bounds: Bounds {
                min: Vec3::splat(-1.0),
                max: Vec3::splat(1.0),
            },
            ..Scene::empty()
        }
    }

    #[test]
    fn a_sun_is_keyed_to_the_display_level() {
        let sun = imported(PunctualKind::Directional, 20_000.0, Vec4::Y.with_w(0.0));
        let scene = scene_with(vec![sun]);
        let (exposure, key) = auto_exposure(&scene).expect("a key light");
        assert_eq!(key.light, 0);
        assert_eq!(key.illuminance_lux, 20_000.0);
        assert!((f64::from(exposure) * 20_000.0 - KEY_DISPLAY_LEVEL).abs() < 1e-6);
    }

    #[test]
    fn the_brightest_light_at_the_centre_is_the_key() {
        // 100 cd at distance 2 gives 25 lux; 10 lux of sun is less.
        let point = imported(PunctualKind::Point, 100.0, Vec4::new(0.0, 2.0, 0.0, 1.0));
        let sun = imported(PunctualKind::Directional, 10.0, Vec4::Y.with_w(0.0));
        let (exposure, key) = auto_exposure(&scene_with(vec![sun, point])).expect("a key");
        assert_eq!(key.light, 1);
        assert!((key.illuminance_lux - 25.0).abs() < 1e-9);
        assert!((f64::from(exposure) - KEY_DISPLAY_LEVEL / 25.0).abs() < 1e-7);
    }

    #[test]
    fn a_light_at_the_centre_is_taken_at_the_least_distance() {
        let point = imported(PunctualKind::Point, 1.0, Vec4::new(0.0, 0.0, 0.0, 1.0));
        let (_, key) = auto_exposure(&scene_with(vec![point])).expect("a key");
        let least = 3f64.sqrt() * MIN_KEY_DISTANCE_FRACTION;
        // The radius is the f32 half-diagonal: within f32 rounding of sqrt 3.
        assert!((key.illuminance_lux * least * least - 1.0).abs() < 1e-6);
    }

    #[test]
    fn a_spot_pointing_away_and_lights_that_are_off_or_added_set_nothing() {
        let mut away = imported(
            PunctualKind::Spot {
                inner_cone_angle: 0.1,
                outer_cone_angle: 0.3,
            },
            1000.0,
            Vec4::new(0.0, -3.0, 0.0, 1.0),
        );
        away.gl.spot_direction = Vec3::NEG_Y;
        let mut off = imported(PunctualKind::Directional, 5.0, Vec4::Y.with_w(0.0));
        off.enabled = false;
        let added = SceneLight::added(None, Light::gl_default(0));
        assert_eq!(auto_exposure(&scene_with(vec![away, off, added])), None);
    }

    #[test]
    fn setting_the_exposure_scales_imported_lights_only_and_is_exact_at_powers_of_two() {
        let sun = imported(PunctualKind::Directional, 3.0, Vec4::Y.with_w(0.0));
        let added = SceneLight::added(None, Light::gl_default(0));
        let mut scene = scene_with(vec![sun, added.clone()]);
        scene.set_exposure(0.25);
        assert_eq!(scene.exposure, 0.25);
        assert_eq!(scene.lights[0].gl.diffuse, Vec4::new(0.75, 0.75, 0.75, 1.0));
        assert_eq!(scene.lights[1], added);
        scene.set_exposure(1.0);
        assert_eq!(scene.lights[0].gl.specular, Vec4::new(3.0, 3.0, 3.0, 1.0));
        // Not an exposure: nothing changes.
        for bad in [0.0, -1.0, f32::NAN, f32::INFINITY] {
            scene.set_exposure(bad);
            assert_eq!(scene.exposure, 1.0);
        }
    }

    #[test]
    fn expose_keeps_a_saved_exposure_and_applies_a_requested_one() {
        let sun = imported(PunctualKind::Directional, 4.0, Vec4::Y.with_w(0.0));
        let mut scene = scene_with(vec![sun]);
        let used = expose(&mut scene, Exposure::Auto, true);
        assert_eq!((used.value, used.rule), (1.0, ExposureRule::Saved));
        let used = expose(&mut scene, Exposure::Auto, false);
        assert_eq!(used.value, 0.125);
        assert!(matches!(used.rule, ExposureRule::Auto { .. }));
        assert_eq!(scene.lights[0].gl.diffuse, Vec4::new(0.5, 0.5, 0.5, 1.0));
        let used = expose(&mut scene, Exposure::Fixed(2.0), true);
        assert_eq!((used.value, used.ev), (2.0, 1.0));
        assert_eq!(scene.lights[0].gl.diffuse, Vec4::new(8.0, 8.0, 8.0, 1.0));
        let mut dark = scene_with(Vec::new());
        let used = expose(&mut dark, Exposure::Auto, false);
        assert_eq!(
            (used.value, used.rule),
            (1.0, ExposureRule::NoPhotometricLight)
        );
    }

    #[test]
    fn exposures_parse_as_auto_or_a_positive_number() {
        assert_eq!("auto".parse::<Exposure>(), Ok(Exposure::Auto));
        assert_eq!("0.5".parse::<Exposure>(), Ok(Exposure::Fixed(0.5)));
        for bad in ["0", "-1", "nan", "inf", "bright"] {
            let e = bad.parse::<Exposure>().expect_err(bad);
            assert!(e.contains(bad) && e.contains("auto"), "{e}");
        }
    }

    #[test]
    fn descriptions_name_the_rule() {
        let used = ExposureUsed {
            value: 5e-5,
            ev: exposure_ev(5e-5),
            rule: ExposureRule::Auto {
                key: KeyLight {
                    light: 2,
                    illuminance_lux: 10_000.0,
                },
            },
        };
        assert_eq!(
            used.describe(),
            "5.000e-5 GL units per cd or lux (-14.29 EV; auto: light 2 gives 10000 lux at the scene's centre, shown at 0.5)"
        );
    }

    #[test]
    fn ev_stops_are_base_two() {
        assert_eq!(exposure_ev(8.0), 3.0);
        assert_eq!(exposure_from_ev(-2.0), 0.25);
        assert_eq!(exposure_from_ev(1000.0), EXPOSURE_RANGE.1);
        assert_eq!(exposure_ev(EXPOSURE_RANGE.0), -40.0);
        assert_eq!(exposure_ev(EXPOSURE_RANGE.1), 40.0);
    }
}
