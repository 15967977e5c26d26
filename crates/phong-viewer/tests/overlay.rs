//! The lights drawn over the view, dragged through the real UI with egui_kittest (no
//! GPU): a point light's disc moves the light in the plane parallel to the screen, a
//! spot's axis handle aims it, a directional light's arrow turns it; each drag is one
//! undo step, selects the light, and keeps the light legal.

use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use phong_viewer::ViewerState;
use phong_viewer::layout::{Action, FrameInfo, UiState};
use phong_viewer::overlay::{Handle, HandleKind, Projector, handles};

type World = (ViewerState, UiState, Vec<Action>, egui::Rect);

fn harness() -> Harness<'static, World> {
    let state = phong_viewer::app::bundled_state().expect("the bundled scene loads");
    let mut h = Harness::builder()
        .with_size(egui::vec2(1280.0, 720.0))
        .build_ui_state(
            |ui, (state, ui_state, actions, rect): &mut World| {
                let info = FrameInfo::default();
                let (a, r) = phong_viewer::layout::ui(ui, state, ui_state, &info);
                actions.extend(a);
                *rect = r;
            },
            (state, UiState::default(), Vec::new(), egui::Rect::NOTHING),
        );
    h.run();
    h
}

/// The projector of the view as the UI last laid it out.
fn projector(h: &Harness<'static, World>) -> Projector {
    let (state, _, _, rect) = h.state();
    let view = state
        .view((rect.width().round() as u32, rect.height().round() as u32))
        .expect("view");
    Projector::new(&view, *rect)
}

fn handle(h: &Harness<'static, World>, light: usize, kind: HandleKind) -> Handle {
    let all = handles(&h.state().0, &h.state().0.shown_lights(), &projector(h));
    let found = all
        .into_iter()
        .find(|x| x.light == light && x.kind == kind)
        .unwrap_or_else(|| panic!("light {light} has no {kind:?} handle in the view"));
    assert!(
        h.state().3.contains(found.at),
        "the handle {found:?} is outside the view {:?}",
        h.state().3
    );
    found
}

fn drag(h: &mut Harness<'static, World>, from: egui::Pos2, to: egui::Pos2) {
    h.hover_at(from);
    h.run();
    h.drag_at(from);
    h.run();
    // Two steps, as a hand would move.
    h.hover_at(from + (to - from) * 0.5);
    h.run();
    h.hover_at(to);
    h.run();
    h.drop_at(to);
    h.run();
}

#[test]
fn dragging_a_point_lights_disc_moves_it_across_the_screen_at_its_depth() {
    let mut h = harness();
    let before = h.state().0.edits.lights[1].gl;
    let start = handle(&h, 1, HandleKind::Position);
    let target = start.at + egui::vec2(60.0, -40.0);
    drag(&mut h, start.at, target);
    let after = h.state().0.edits.lights[1].gl;
    assert_ne!(after.position, before.position, "the light did not move");
    assert_eq!(after.position.w, 1.0);
    // It sits under the pointer, at the depth it had.
    let moved = handle(&h, 1, HandleKind::Position);
    assert!(
        (moved.at - target).length() < 1.0,
        "{moved:?} vs {target:?}"
    );
    assert!((moved.depth - start.depth).abs() < 1e-4);
    assert_eq!(h.state().0.selected_light, Some(1));
    // Nothing else about the light changed, and the drag is one undo step.
    assert_eq!(after.diffuse, before.diffuse);
    let state = &mut h.state_mut().0;
    assert!(state.undo());
    assert_eq!(state.edits.lights[1].gl.position, before.position);
    assert!(!state.can_undo());
}

#[test]
fn dragging_a_spots_axis_handle_aims_it_and_leaves_it_in_place() {
    let mut h = harness();
    let before = h.state().0.edits.lights[2].gl;
    let start = handle(&h, 2, HandleKind::Aim);
    drag(&mut h, start.at, start.at + egui::vec2(-50.0, 30.0));
    let after = h.state().0.edits.lights[2].gl;
    assert_eq!(after.position, before.position);
    assert_eq!(after.spot_cutoff, before.spot_cutoff);
    let (a, b) = (
        after.spot_direction.normalize(),
        before.spot_direction.normalize(),
    );
    assert!(a.dot(b) < 0.9999, "the spot was not aimed: {a} vs {b}");
    assert!((after.spot_direction.length() - 1.0).abs() < 1e-5);
    assert!(after.validate().is_ok());
}

#[test]
fn dragging_a_directional_lights_arrow_turns_it() {
    let mut h = harness();
    let before = h.state().0.edits.lights[0].gl;
    let start = handle(&h, 0, HandleKind::Direction);
    drag(&mut h, start.at, start.at + egui::vec2(80.0, 0.0));
    let after = h.state().0.edits.lights[0].gl;
    assert_eq!(after.position.w, 0.0, "still directional");
    assert!((after.position.truncate().length() - 1.0).abs() < 1e-5);
    assert!(
        after
            .position
            .truncate()
            .dot(before.position.truncate().normalize())
            < 0.999,
        "not turned: {} vs {}",
        after.position,
        before.position
    );
    assert_eq!(h.state().0.selected_light, Some(0));
}

#[test]
fn two_drags_are_two_undo_steps() {
    let mut h = harness();
    let original = h.state().0.edits.lights[1].gl.position;
    let start = handle(&h, 1, HandleKind::Position);
    drag(&mut h, start.at, start.at + egui::vec2(30.0, 0.0));
    let first = h.state().0.edits.lights[1].gl.position;
    let again = handle(&h, 1, HandleKind::Position);
    drag(&mut h, again.at, again.at + egui::vec2(0.0, 30.0));
    let state = &mut h.state_mut().0;
    assert!(state.undo());
    assert_eq!(state.edits.lights[1].gl.position, first);
    assert!(state.undo());
    assert_eq!(state.edits.lights[1].gl.position, original);
}

#[test]
fn hidden_lights_have_no_handles_and_dragging_there_orbits_the_camera() {
    let mut h = harness();
    let lamp = handle(&h, 1, HandleKind::Position);
    h.state_mut().1.hide_lights = true;
    h.run();
    let before = h.state().0.edits.lights[1].gl.position;
    let camera = h.state().0.camera;
    drag(&mut h, lamp.at, lamp.at + egui::vec2(60.0, 0.0));
    assert_eq!(h.state().0.edits.lights[1].gl.position, before);
    assert_ne!(
        h.state().0.camera,
        camera,
        "the drag should orbit the camera"
    );
}

#[test]
fn the_projector_maps_points_back_where_they_came_from() {
    let h = harness();
    let p = projector(&h);
    for world in [
        glam::Vec3::ZERO,
        glam::Vec3::new(1.0, 0.5, -0.25),
        glam::Vec3::new(-2.0, 1.0, 1.5),
    ] {
        let (at, depth) = p.project(world).expect("in front of the eye");
        let back = p.unproject(at, depth).expect("finite");
        assert!(
            (back - world).length() < 1e-3 * (1.0 + world.length()),
            "{world} -> {back}"
        );
    }
}

/// "Add light" puts the new light near the scene and in the view, from any orbit.
#[test]
fn an_added_light_shows_in_the_view() {
    let mut h = harness();
    for yaw_deg in [0.0, 135.0, 250.0] {
        if let phong_viewer::state::ViewCamera::Orbit { orbit, .. } = &mut h.state_mut().0.camera {
            orbit.yaw_deg = yaw_deg;
        }
        h.run();
        h.get_by_label("Add light").click();
        h.run();
        let index = h.state().0.edits.lights.len() - 1;
        assert_eq!(h.state().0.selected_light, Some(index));
        handle(&h, index, HandleKind::Position);
    }
}

#[test]
fn the_grid_is_a_power_of_ten_about_a_fifth_of_the_scene() {
    use phong_viewer::overlay::grid_step;
    assert_eq!(grid_step(5.0), 1.0);
    assert_eq!(grid_step(60.0), 10.0);
    assert!((grid_step(0.4) - 0.1).abs() < 1e-6);
}
