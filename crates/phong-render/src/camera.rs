//! Where the scene is seen from: a glTF camera, or an orbit camera that frames the bounds.
//! The aspect ratio always comes from the output size.

use glam::{Mat4, Vec3};
use phong_core::{Light, LightModel, Lighting, Materials};
use phong_scene::{Bounds, Projection, Scene};

use crate::error::RenderError;

/// Vertical field of view of the orbit camera, degrees.
pub const ORBIT_FOV_DEG: f32 = 45.0;

/// An orbit camera around the scene's centre; angles in degrees.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Orbit {
    /// Rotation about the up axis (+y), degrees; 0 looks along -z.
    pub yaw_deg: f32,
    /// Elevation above the horizontal, degrees, within (-90, 90).
    pub pitch_deg: f32,
    /// Distance from the centre as a multiple of the distance that frames the bounds
    /// (1 fits the bounding sphere in the view).
    pub distance: f32,
}

impl Default for Orbit {
    fn default() -> Self {
        Self {
            yaw_deg: 30.0,
            pitch_deg: 25.0,
            distance: 1.0,
        }
    }
}

impl Orbit {
    /// Checks the angles and distance.
    pub fn validate(&self) -> Result<(), RenderError> {
        let bad = |what: &str, value: f32, range: &str| RenderError::Camera {
            reason: format!("orbit {what} {value} is not {range}"),
        };
        if !self.yaw_deg.is_finite() {
            return Err(bad("yaw", self.yaw_deg, "a finite number"));
        }
        if !(self.pitch_deg > -90.0 && self.pitch_deg < 90.0) {
            return Err(bad("pitch", self.pitch_deg, "strictly between -90 and 90"));
        }
        if !(self.distance.is_finite() && self.distance > 0.0) {
            return Err(bad("distance", self.distance, "a finite number > 0"));
        }
        Ok(())
    }
}

/// How to choose the view.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CameraChoice {
    /// The scene's camera with this index.
    Scene(usize),
    /// An orbit camera around the bounds.
    Orbit(Orbit),
}

/// A resolved view: matrices and the eye.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct View {
    /// World to camera (right-handed, looking down -z).
    pub view_from_world: Mat4,
    /// Camera to clip (wgpu's depth range [0, 1]).
    pub clip_from_view: Mat4,
    /// Eye position in world space.
    pub eye: Vec3,
    /// Whether the projection is orthographic (the eye is then at infinity).
    pub orthographic: bool,
}

impl View {
    /// `clip_from_view * view_from_world`.
    #[must_use]
    pub fn clip_from_world(&self) -> Mat4 {
        self.clip_from_view * self.view_from_world
    }

    /// Unit vector towards the viewer: the eye-space +z axis in world space (what a
    /// non-local viewer uses).
    #[must_use]
    pub fn towards_viewer(&self) -> Vec3 {
        self.view_from_world
            .inverse()
            .transform_vector3(Vec3::Z)
            .normalize_or(Vec3::Z)
    }

    /// `lights` moved into eye space (positions and spot directions through the view
    /// transform, as OpenGL's modelview puts them), with `materials` and `model`: the
    /// [`Lighting`] whose f64 reference evaluation at eye-space points is what this view's
    /// pixels should show.
    #[must_use]
    pub fn eye_lighting(
        &self,
        lights: &[Light],
        materials: Materials,
        model: LightModel,
    ) -> Lighting {
        let m = self.view_from_world;
        let lights = lights
            .iter()
            .map(|l| Light {
                position: m * l.position,
                spot_direction: m.transform_vector3(l.spot_direction),
                ..*l
            })
            .collect();
        Lighting {
            model,
            materials,
            lights,
            normalize: true,
        }
    }

    /// Resolves `choice` for `scene` at an output of `width` x `height` pixels.
    pub fn new(
        scene: &Scene,
        choice: CameraChoice,
        width: u32,
        height: u32,
    ) -> Result<Self, RenderError> {
        let aspect = width.max(1) as f32 / height.max(1) as f32;
        match choice {
            CameraChoice::Orbit(orbit) => Ok(orbit_view(&scene_bounds(scene), orbit, aspect)),
            CameraChoice::Scene(index) => {
                let camera = scene.cameras.get(index).ok_or(RenderError::Camera {
                    reason: format!(
                        "camera {index} does not exist (the scene has {})",
                        scene.cameras.len()
                    ),
                })?;
                Self::of_camera(camera, index, aspect)
            }
        }
    }

    /// The view through a glTF camera (`index` names it in errors) at an output aspect
    /// ratio (which wins over the camera's own, as viewers do).
    pub fn of_camera(
        camera: &phong_scene::Camera,
        index: usize,
        aspect: f32,
    ) -> Result<Self, RenderError> {
        let view_from_world = camera.world_from_camera.inverse();
        if !view_from_world.is_finite() {
            return Err(RenderError::Camera {
                reason: format!("camera {index}'s node transform is not invertible"),
            });
        }
        let eye = camera.world_from_camera.transform_point3(Vec3::ZERO);
        let (clip_from_view, orthographic) = match camera.projection {
            Projection::Perspective {
                yfov, znear, zfar, ..
            } => {
                let proj = match zfar {
                    Some(far) => {
                        glam::camera::rh::proj::directx::perspective(yfov, aspect, znear, far)
                    }
                    None => {
                        glam::camera::rh::proj::directx::perspective_infinite(yfov, aspect, znear)
                    }
                };
                (proj, false)
            }
            Projection::Orthographic {
                ymag, znear, zfar, ..
            } => {
                // The output's aspect wins over xmag, as for perspective cameras.
                let xmag = ymag * aspect;
                (
                    glam::camera::rh::proj::directx::orthographic(
                        -xmag, xmag, -ymag, ymag, znear, zfar,
                    ),
                    true,
                )
            }
        };
        if !clip_from_view.is_finite() {
            return Err(RenderError::Camera {
                reason: format!("camera {index}'s projection is degenerate"),
            });
        }
        Ok(Self {
            view_from_world,
            clip_from_view,
            eye,
            orthographic,
        })
    }
}

/// The scene's bounds, or a unit box around the origin for an empty scene (what the orbit
/// camera frames).
#[must_use]
pub fn scene_bounds(scene: &Scene) -> Bounds {
    if scene.bounds.is_empty() {
        Bounds {
            min: Vec3::splat(-1.0),
            max: Vec3::splat(1.0),
        }
    } else {
        scene.bounds
    }
}

/// Radius of the sphere around the bounds' centre (never 0).
#[must_use]
pub fn bounding_radius(bounds: &Bounds) -> f32 {
    let r = 0.5 * (bounds.max - bounds.min).length();
    if r.is_finite() && r > 0.0 { r } else { 1.0 }
}

/// The orbit camera's view of `bounds`.
#[must_use]
pub fn orbit_view(bounds: &Bounds, orbit: Orbit, aspect: f32) -> View {
    let center = bounds.center();
    let radius = bounding_radius(bounds);
    let half_fov = (ORBIT_FOV_DEG.to_radians() * 0.5).min(
        // A tall narrow output: fit horizontally.
        (aspect * (ORBIT_FOV_DEG.to_radians() * 0.5).tan()).atan(),
    );
    let framing = radius / half_fov.sin();
    let distance = framing * orbit.distance;
    let (yaw, pitch) = (orbit.yaw_deg.to_radians(), orbit.pitch_deg.to_radians());
    let offset = Vec3::new(
        pitch.cos() * yaw.sin(),
        pitch.sin(),
        pitch.cos() * yaw.cos(),
    );
    let eye = center + offset * distance;
    let view_from_world = glam::camera::rh::view::look_at_mat4(eye, center, Vec3::Y);
    let near = (distance - radius * 4.0).max(distance * 1e-3);
    let far = distance + radius * 4.0;
    let clip_from_view =
        glam::camera::rh::proj::directx::perspective(ORBIT_FOV_DEG.to_radians(), aspect, near, far);
    View {
        view_from_world,
        clip_from_view,
        eye,
        orthographic: false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn orbit_frames_the_bounding_sphere() {
        let bounds = Bounds {
            min: Vec3::splat(-1.0),
            max: Vec3::splat(1.0),
        };
        let view = orbit_view(&bounds, Orbit::default(), 1.0);
        let clip = view.clip_from_world();
        // The 8 corners project inside the unit square of NDC.
        for i in 0..8 {
            let corner = Vec3::new(
                if i & 1 == 0 { -1.0 } else { 1.0 },
                if i & 2 == 0 { -1.0 } else { 1.0 },
                if i & 4 == 0 { -1.0 } else { 1.0 },
            );
            let ndc = clip.project_point3(corner);
            assert!(
                ndc.x.abs() <= 1.0 && ndc.y.abs() <= 1.0,
                "{corner} -> {ndc}"
            );
            assert!((0.0..=1.0).contains(&ndc.z), "{corner} depth {}", ndc.z);
        }
    }

    #[test]
    fn orbit_rejects_poles_and_bad_distances() {
        for orbit in [
            Orbit {
                pitch_deg: 90.0,
                ..Orbit::default()
            },
            Orbit {
                distance: 0.0,
                ..Orbit::default()
            },
            Orbit {
                yaw_deg: f32::NAN,
                ..Orbit::default()
            },
        ] {
            assert!(orbit.validate().is_err(), "{orbit:?}");
        }
    }
}
