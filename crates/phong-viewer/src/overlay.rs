//! The lights drawn over the 3D view, and their handles: each point or spot light is a
//! disc at its position, a spot also shows its cone (the cutoff angle on a sphere around
//! the light) and a handle at the end of its axis, a directional light is an arrow from
//! outside the scene towards its centre. Dragging a handle moves the light in the plane
//! through it parallel to the screen (position), turns a directional light (the arrow's
//! tail around the scene centre) or aims a spot (the axis handle); clicking one selects
//! the light in the lights panel. The geometry ([`Projector`], [`handles`]) is plain math
//! so that tests can find and drag the handles.

use egui::{Color32, Pos2, Rect, Stroke, Ui};
use glam::{Mat4, Vec3, Vec4};
use phong_core::LightKind;
use phong_render::camera::View;

use crate::state::ViewerState;

/// Maps world points to the view's rectangle on screen (in points) and back.
#[derive(Clone, Copy, Debug)]
pub struct Projector {
    clip_from_world: Mat4,
    world_from_clip: Mat4,
    rect: Rect,
}

impl Projector {
    /// The projector of `view` drawn into `rect`.
    #[must_use]
    pub fn new(view: &View, rect: Rect) -> Self {
        let clip_from_world = view.clip_from_world();
        Self {
            clip_from_world,
            world_from_clip: clip_from_world.inverse(),
            rect,
        }
    }

    /// Where `p` shows on screen and its depth (normalised device z, 0 near to 1 far);
    /// `None` behind the eye or beyond the far plane.
    #[must_use]
    pub fn project(&self, p: Vec3) -> Option<(Pos2, f32)> {
        let clip = self.clip_from_world * p.extend(1.0);
        if !clip.is_finite() || clip.w <= 1e-6 {
            return None;
        }
        let ndc = clip.truncate() / clip.w;
        if !(0.0..=1.0).contains(&ndc.z) {
            return None;
        }
        let at = Pos2::new(
            self.rect.left() + (ndc.x + 1.0) * 0.5 * self.rect.width(),
            self.rect.top() + (1.0 - ndc.y) * 0.5 * self.rect.height(),
        );
        Some((at, ndc.z))
    }

    /// The world point at screen position `at` and depth `depth` (as [`Self::project`]
    /// gives); `None` where the result is not finite.
    #[must_use]
    pub fn unproject(&self, at: Pos2, depth: f32) -> Option<Vec3> {
        let ndc_x = (at.x - self.rect.left()) / self.rect.width() * 2.0 - 1.0;
        let ndc_y = 1.0 - (at.y - self.rect.top()) / self.rect.height() * 2.0;
        let world = self.world_from_clip * Vec4::new(ndc_x, ndc_y, depth, 1.0);
        let p = world.truncate() / world.w;
        p.is_finite().then_some(p)
    }
}

/// What dragging a handle changes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum HandleKind {
    /// A point or spot light's position.
    Position,
    /// A directional light's direction (the arrow's tail, around the scene centre).
    Direction,
    /// A spot light's axis (the handle at its end).
    Aim,
}

/// One draggable handle of a light.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Handle {
    /// The light's index in the edits.
    pub light: usize,
    /// What dragging it changes.
    pub kind: HandleKind,
    /// Where it is on screen (points).
    pub at: Pos2,
    /// Its depth (normalised device z), kept while it is dragged.
    pub depth: f32,
}

/// Where a directional light's arrow starts, in scene radii from the centre: on the
/// bounding sphere, which the orbit camera keeps in view.
const DIRECTION_TAIL: f32 = 0.95;

/// A spot's unit axis (down -y when its direction is zero).
fn spot_axis(direction: Vec3) -> Vec3 {
    direction.normalize_or(Vec3::NEG_Y)
}

/// Where a light is drawn, in world space.
enum Shape {
    /// A directional light: an arrow from `tail` (its handle) to `head`.
    Arrow { tail: Vec3, head: Vec3 },
    /// A point light at `position`.
    Point { position: Vec3 },
    /// A spot at `apex` with unit `axis`; its aim handle at `apex + axis * length`.
    Spot { apex: Vec3, axis: Vec3, length: f32 },
}

/// The shape of `light` for a scene centred at `centre` of radius `radius`.
fn shape(light: &phong_core::Light, centre: Vec3, radius: f32) -> Shape {
    match light.kind() {
        LightKind::Directional => {
            let towards = light.position.truncate().normalize_or(Vec3::Y);
            Shape::Arrow {
                tail: centre + towards * radius * DIRECTION_TAIL,
                head: centre + towards * radius * (DIRECTION_TAIL - 0.4),
            }
        }
        LightKind::Point => Shape::Point {
            position: light.position.truncate() / light.position.w,
        },
        LightKind::Spot => Shape::Spot {
            apex: light.position.truncate() / light.position.w,
            axis: spot_axis(light.spot_direction),
            length: radius * 0.6,
        },
    }
}

/// The handles of `lights` (the lights as the view shows them,
/// [`ViewerState::shown_lights`]), in the edits' order.
#[must_use]
pub fn handles(
    state: &ViewerState,
    lights: &[phong_scene::SceneLight],
    projector: &Projector,
) -> Vec<Handle> {
    let (centre, radius) = state.scene_centre_and_radius();
    let mut out = Vec::new();
    let mut push = |light: usize, kind: HandleKind, world: Vec3| {
        if let Some((at, depth)) = projector.project(world) {
            out.push(Handle {
                light,
                kind,
                at,
                depth,
            });
        }
    };
    for (i, light) in lights.iter().enumerate() {
        match shape(&light.gl, centre, radius) {
            Shape::Arrow { tail, .. } => push(i, HandleKind::Direction, tail),
            Shape::Point { position } => push(i, HandleKind::Position, position),
            Shape::Spot { apex, axis, length } => {
                push(i, HandleKind::Position, apex);
                push(i, HandleKind::Aim, apex + axis * length);
            }
        }
    }
    out
}

/// Largest coordinate a dragged light may reach (the numeric fields' range).
const MAX_COORDINATE: f32 = 1.0e7;

/// The edits after dragging `handle` to screen position `to`; `None` when the drag
/// gives no usable light (off to infinity, or an axis of zero length).
#[must_use]
pub fn dragged(
    state: &ViewerState,
    projector: &Projector,
    handle: &Handle,
    to: Pos2,
) -> Option<crate::state::Edits> {
    let (centre, _) = state.scene_centre_and_radius();
    let world = projector.unproject(to, handle.depth)?;
    if world.abs().max_element() > MAX_COORDINATE {
        return None;
    }
    let mut edits = state.edits.clone();
    let gl = &mut edits.lights.get_mut(handle.light)?.gl;
    match handle.kind {
        HandleKind::Position => gl.position = world.extend(1.0),
        HandleKind::Direction => {
            let towards = (world - centre).try_normalize()?;
            gl.position = towards.extend(0.0);
        }
        HandleKind::Aim => {
            let position = gl.position.truncate() / gl.position.w;
            gl.spot_direction = (world - position).try_normalize()?;
        }
    }
    Some(edits)
}

/// The colour a light is drawn in: its diffuse hue at full brightness (grey when it is
/// black or off).
fn light_colour(light: &phong_scene::SceneLight) -> Color32 {
    let rgb = light.gl.diffuse.truncate();
    let m = rgb.max_element();
    if !light.enabled || m.is_nan() || m <= 0.0 {
        return Color32::from_gray(140);
    }
    let c = (rgb / m * 255.0).clamp(Vec3::ZERO, Vec3::splat(255.0));
    Color32::from_rgb(c.x as u8, c.y as u8, c.z as u8)
}

/// Draws the lights over the view in `rect` and handles dragging and clicking them.
pub fn light_overlay(ui: &mut Ui, rect: Rect, state: &mut ViewerState) {
    if !rect.is_positive() {
        return;
    }
    let Ok(view) = state.view((rect.width().round() as u32, rect.height().round() as u32)) else {
        return;
    };
    let projector = Projector::new(&view, rect);
    let (centre, radius) = state.scene_centre_and_radius();
    let painter = ui.painter_at(rect);
    let lights = state.shown_lights();
    let handles = handles(state, &lights, &projector);
    // Lines first, handles on top.
    let plane = state.edits.plane.as_vec4();
    if state.edits.shadows && (!state.edits.show_ground || !is_floor(state)) {
        plane_outline(&painter, &projector, plane, centre, radius);
    }
    for light in &lights {
        let colour = light_colour(light);
        let stroke = Stroke::new(1.5, colour.gamma_multiply(0.8));
        let line = |a: Vec3, b: Vec3| {
            if let (Some((pa, _)), Some((pb, _))) = (projector.project(a), projector.project(b)) {
                painter.line_segment([pa, pb], stroke);
            }
        };
        match shape(&light.gl, centre, radius) {
            Shape::Arrow { tail, head } => {
                if let (Some((t, _)), Some((h, _))) =
                    (projector.project(tail), projector.project(head))
                {
                    painter.arrow(t, h - t, stroke);
                }
            }
            Shape::Spot { apex, axis, length } => {
                let cutoff = light.gl.spot_cutoff.clamp(0.0, 90.0).to_radians();
                let (u, v) = axis.any_orthonormal_pair();
                let ring_centre = apex + axis * length * cutoff.cos();
                let ring_radius = length * cutoff.sin();
                let ring: Vec<Vec3> = (0..=32)
                    .map(|k| {
                        let a = k as f32 / 32.0 * std::f32::consts::TAU;
                        ring_centre + (u * a.cos() + v * a.sin()) * ring_radius
                    })
                    .collect();
                for pair in ring.windows(2) {
                    line(pair[0], pair[1]);
                }
                for k in [0, 8, 16, 24] {
                    line(apex, ring[k]);
                }
                line(apex, apex + axis * length);
            }
            Shape::Point { .. } => {}
        }
        if light.gl.position.w != 0.0 {
            depth_cue(
                &painter,
                &projector,
                light.gl.position.truncate() / light.gl.position.w,
                plane,
                colour,
            );
        }
    }
    let mut selected = None;
    let mut new_edits = None;
    for handle in &handles {
        let light = &lights[handle.light];
        let colour = light_colour(light);
        let is_selected = state.selected_light == Some(handle.light);
        let size = if handle.kind == HandleKind::Aim {
            6.0
        } else {
            8.0
        };
        let id = ui
            .scope_id()
            .with(("light handle", handle.light, handle.kind));
        let response = ui.interact(
            Rect::from_center_size(handle.at, egui::vec2(20.0, 20.0)),
            id,
            egui::Sense::click_and_drag(),
        );
        let outline = if is_selected || response.hovered() || response.dragged() {
            Stroke::new(2.5, Color32::YELLOW)
        } else {
            Stroke::new(1.5, Color32::BLACK)
        };
        painter.circle(handle.at, size, colour, outline);
        if handle.kind != HandleKind::Aim {
            label(
                &painter,
                handle.at + egui::vec2(size + 3.0, size + 1.0),
                &handle.light.to_string(),
            );
        }
        let name = light
            .name
            .clone()
            .unwrap_or_else(|| format!("light {}", handle.light));
        let response = response.on_hover_text(format!(
            "{}: {name}; drag to {}",
            handle.light,
            match handle.kind {
                HandleKind::Position => "move it",
                HandleKind::Direction => "turn it",
                HandleKind::Aim => "aim it",
            }
        ));
        if response.clicked() || response.drag_started() {
            selected = Some(handle.light);
        }
        if response.dragged() && response.drag_delta() != egui::Vec2::ZERO {
            new_edits = dragged(state, &projector, handle, handle.at + response.drag_delta());
        }
    }
    if let Some(i) = state.selected_light
        && i < state.edits.lights.len()
        && !handles
            .iter()
            .any(|h| h.light == i && rect.shrink(4.0).contains(h.at))
    {
        off_screen_marker(&painter, &projector, rect, i, &lights[i]);
    }
    if let Some(i) = selected {
        state.selected_light = Some(i);
    }
    if let Some(edits) = new_edits {
        state.apply(edits, true);
    }
}

/// Whether the shadow plane is the floor under the scene (then the ground shows it).
fn is_floor(state: &ViewerState) -> bool {
    let floor = crate::state::floor_plane(&state.scene.bounds);
    (state.edits.plane - floor).abs().max_element() < 1e-6 * (1.0 + floor.w.abs())
}

/// A label on a dark plate, readable on light and dark floors alike.
fn label(painter: &egui::Painter, at: Pos2, text: &str) {
    let galley = painter.layout_no_wrap(
        text.to_owned(),
        egui::FontId::proportional(13.0),
        Color32::WHITE,
    );
    let plate = Rect::from_min_size(at, galley.size()).expand(2.0);
    painter.rect_filled(plate, 3.0, Color32::from_black_alpha(170));
    painter.galley(at, galley, Color32::WHITE);
}

/// The depth cue of a positional light: a dashed line down to the shadow plane (along
/// its normal) and a cross where it meets it.
fn depth_cue(
    painter: &egui::Painter,
    projector: &Projector,
    p: Vec3,
    plane: Vec4,
    colour: Color32,
) {
    let n = plane.truncate();
    let foot = p - n * (n.dot(p) + plane.w);
    let (Some((top, _)), Some((bottom, _))) = (projector.project(p), projector.project(foot))
    else {
        return;
    };
    let stroke = Stroke::new(1.0, colour.gamma_multiply(0.7));
    painter.add(egui::Shape::dashed_line(&[top, bottom], stroke, 4.0, 3.0));
    let d = 4.0;
    painter.line_segment(
        [bottom - egui::vec2(d, d), bottom + egui::vec2(d, d)],
        stroke,
    );
    painter.line_segment(
        [bottom - egui::vec2(d, -d), bottom + egui::vec2(d, -d)],
        stroke,
    );
}

/// The shadow plane's outline (a square of the scene's size around the scene centre's
/// foot on it), drawn when the ground does not show the plane.
fn plane_outline(
    painter: &egui::Painter,
    projector: &Projector,
    plane: Vec4,
    centre: Vec3,
    radius: f32,
) {
    let n = plane.truncate();
    let foot = centre - n * (n.dot(centre) + plane.w);
    let (u, v) = n.normalize_or(Vec3::Y).any_orthonormal_pair();
    let corners = [
        (-1.0, -1.0),
        (1.0, -1.0),
        (1.0, 1.0),
        (-1.0, 1.0),
        (-1.0, -1.0),
    ]
    .map(|(a, b)| foot + (u * a + v * b) * radius * 1.2);
    let stroke = Stroke::new(1.5, Color32::from_rgb(120, 200, 255).gamma_multiply(0.8));
    let points: Option<Vec<Pos2>> = corners
        .iter()
        .map(|&c| projector.project(c).map(|(p, _)| p))
        .collect();
    if let Some(points) = points {
        painter.add(egui::Shape::dashed_line(&points, stroke, 8.0, 4.0));
        label(painter, points[2] + egui::vec2(4.0, 2.0), "shadow plane");
    }
}

/// Where the selected light is off the view: a marker on the view's edge pointing
/// towards it, with its number (or a note when it is behind the eye).
fn off_screen_marker(
    painter: &egui::Painter,
    projector: &Projector,
    rect: Rect,
    index: usize,
    light: &phong_scene::SceneLight,
) {
    let p = light.gl.position;
    let inner = rect.shrink(18.0);
    let target = if p.w == 0.0 {
        None
    } else {
        projector.project(p.truncate() / p.w)
    };
    match target {
        Some((at, _)) => {
            let centre = rect.center();
            let direction = (at - centre).normalized();
            // From the centre towards the light, stopped at the inner rectangle.
            let tx = if direction.x.abs() > 1e-6 {
                (inner.width() * 0.5) / direction.x.abs()
            } else {
                f32::INFINITY
            };
            let ty = if direction.y.abs() > 1e-6 {
                (inner.height() * 0.5) / direction.y.abs()
            } else {
                f32::INFINITY
            };
            let tip = centre + direction * tx.min(ty);
            painter.arrow(
                tip - direction * 14.0,
                direction * 14.0,
                Stroke::new(2.5, Color32::YELLOW),
            );
            label(
                painter,
                tip - direction * 30.0 - egui::vec2(8.0, 8.0),
                &format!("{index}"),
            );
        }
        None => label(
            painter,
            inner.left_bottom() - egui::vec2(0.0, 16.0),
            &format!("light {index} is out of the view (behind the eye or a directional light)"),
        ),
    }
}

/// The grid on the shadow plane (lines a power of ten apart, about ten across the scene)
/// and the world axes at the origin (x red, y green, z blue), for orientation.
pub fn grid_overlay(ui: &mut Ui, rect: Rect, state: &ViewerState) {
    if !rect.is_positive() {
        return;
    }
    let Ok(view) = state.view((rect.width().round() as u32, rect.height().round() as u32)) else {
        return;
    };
    let projector = Projector::new(&view, rect);
    let painter = ui.painter_at(rect);
    let (centre, radius) = state.scene_centre_and_radius();
    let plane = state.edits.plane.as_vec4();
    let n = plane.truncate();
    // In-plane axes following the world's where they can.
    let u = (Vec3::X - n * n.dot(Vec3::X))
        .try_normalize()
        .unwrap_or_else(|| (Vec3::Z - n * n.dot(Vec3::Z)).normalize());
    let v = n.cross(u);
    let step = grid_step(radius);
    let foot = centre - n * (n.dot(centre) + plane.w);
    // Snap the grid's centre to a multiple of the step along u and v.
    let origin_on_plane = -n * plane.w;
    let snap = |axis: Vec3| ((foot - origin_on_plane).dot(axis) / step).round() * step;
    let base = origin_on_plane + u * snap(u) + v * snap(v);
    let cells = ((radius * 1.5) / step).ceil().clamp(1.0, 50.0) as i32;
    let extent = cells as f32 * step;
    let stroke = Stroke::new(1.0, Color32::from_gray(140).gamma_multiply(0.5));
    let line = |a: Vec3, b: Vec3, stroke: Stroke| {
        if let (Some((pa, _)), Some((pb, _))) = (projector.project(a), projector.project(b)) {
            painter.line_segment([pa, pb], stroke);
        }
    };
    for k in -cells..=cells {
        let t = k as f32 * step;
        line(base + u * t - v * extent, base + u * t + v * extent, stroke);
        line(base + v * t - u * extent, base + v * t + u * extent, stroke);
    }
    let length = radius * 0.5;
    for (axis, colour, name) in [
        (Vec3::X, Color32::from_rgb(230, 70, 70), "x"),
        (Vec3::Y, Color32::from_rgb(80, 200, 80), "y"),
        (Vec3::Z, Color32::from_rgb(80, 130, 240), "z"),
    ] {
        line(Vec3::ZERO, axis * length, Stroke::new(2.0, colour));
        if let Some((at, _)) = projector.project(axis * length) {
            label(&painter, at + egui::vec2(3.0, -8.0), name);
        }
    }
    label(
        &painter,
        rect.left_bottom() + egui::vec2(8.0, -24.0),
        &format!("grid {} apart", crate::panels::significant(f64::from(step))),
    );
}

/// The grid's spacing for a scene of `radius`: the power of ten nearest a fifth of it.
#[must_use]
pub fn grid_step(radius: f32) -> f32 {
    10f32.powf((radius.max(1e-6) / 5.0).log10().round())
}
