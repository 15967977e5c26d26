//! The panels driven through real egui widgets with egui_kittest: dragging the spot
//! cutoff slider, typing an attenuation, toggling two-sided lighting, moving the shadow
//! plane, refusing illegal values; what each does to the state the renderer reads, and
//! (on a GPU adapter, lavapipe in CI) to the rendered image.

use egui::accesskit::Role;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use phong_render::snapshot::differing_pixels;
use phong_viewer::ViewerState;
use phong_viewer::panels::{light_model_panel, lights_panel, shadow_panel};

fn default_state() -> ViewerState {
    phong_viewer::app::bundled_state().expect("the bundled scene loads")
}

fn harness(
    state: ViewerState,
    panel: fn(&mut egui::Ui, &mut ViewerState),
) -> Harness<'static, ViewerState> {
    Harness::builder()
        .with_size(egui::vec2(520.0, 1000.0))
        .build_ui_state(
            move |ui, state: &mut ViewerState| {
                egui::ScrollArea::vertical().show(ui, |ui| panel(ui, state));
            },
            state,
        )
}

/// Drags the slider labelled `label` from `from` to `to`, each a fraction of its track.
fn drag_slider(h: &mut Harness<'static, ViewerState>, label: &str, from: f32, to: f32) {
    let rect = h.get_by_role_and_label(Role::Slider, label).rect();
    let at = |fraction: f32| egui::pos2(rect.left() + rect.width() * fraction, rect.center().y);
    h.hover_at(at(from));
    h.drag_at(at(from));
    h.run();
    h.hover_at(at(to));
    h.run();
    h.drop_at(at(to));
    h.run();
}

/// Selects the bundled scene's spot light and drags its cutoff slider to the left end.
fn drag_spot_cutoff_to_zero(h: &mut Harness<'static, ViewerState>) {
    h.get_by_label("2: spot (spot)").click();
    h.run();
    // From the handle's place (24 of 90 degrees) to 2 pixels from the track's left end.
    let width = h
        .get_by_role_and_label(Role::Slider, "spot cutoff (degrees)")
        .rect()
        .width();
    drag_slider(h, "spot cutoff (degrees)", 24.0 / 90.0, 2.0 / width);
}

#[test]
fn dragging_the_spot_cutoff_slider_narrows_the_cone() {
    let mut h = harness(default_state(), lights_panel);
    let before = h.state().edits.lights[2].gl.spot_cutoff;
    assert!(
        (before - 24.0).abs() < 1e-3,
        "imported outer cone 24 degrees, got {before}"
    );
    drag_spot_cutoff_to_zero(&mut h);
    let after = h.state().edits.lights[2].gl.spot_cutoff;
    assert!(after < 5.0, "cutoff after the drag: {after}");
    assert!(after >= 0.0);
    // One drag gesture is one undo step.
    let state = h.state_mut();
    assert!(state.undo());
    assert!((state.edits.lights[2].gl.spot_cutoff - before).abs() < 1e-6);
    assert!(!state.can_undo());
}

/// The state drawn by phong-render as the viewer draws it (edited scene, render
/// settings, camera), small.
fn render(ctx: &phong_render::GpuContext, state: &ViewerState) -> image::RgbaImage {
    let (w, h) = (96, 64);
    let scene = state.edited_scene();
    let mut off = phong_render::Offscreen::with_context(ctx.clone(), &scene).expect("upload");
    let view = state.view((w, h)).expect("view");
    off.render_view(&scene, &view, &state.render_settings(), w, h)
        .expect("render")
        .0
}

/// What the widgets change reaches the rendered image: the bundled scene drawn after
/// dragging the spot cutoff slider to its end loses the spot's pool of light, and drawn
/// after switching shadows off loses the shadows.
#[test]
fn widget_edits_change_the_rendered_image() {
    let Some(ctx) =
        phong_test_support::skip_or_fail(phong_render::GpuContext::headless(), "the view test")
    else {
        return;
    };
    let mut h = harness(default_state(), lights_panel);
    let before = render(&ctx, h.state());
    drag_spot_cutoff_to_zero(&mut h);
    let narrowed = render(&ctx, h.state());
    let changed = differing_pixels(&before, &narrowed, 2);
    println!(
        "spot closed: {changed} of {} pixels changed",
        before.len() / 4
    );
    assert!(
        changed > 100,
        "{changed} pixels changed with the spot closed"
    );
    let mut h = harness(default_state(), shadow_panel);
    h.get_by_label("shadows").click();
    h.run();
    let unshadowed = render(&ctx, h.state());
    let changed = differing_pixels(&before, &unshadowed, 2);
    println!("shadows off: {changed} pixels changed");
    assert!(changed > 20, "{changed} pixels changed with shadows off");
}

/// The selected light's "casts shadows" checkbox is an edit (undoable, saved) of that
/// light alone (the plan's tests show such a light gets no shadow pass).
#[test]
fn a_light_can_stop_casting_shadows() {
    let mut h = harness(default_state(), lights_panel);
    h.get_by_label("1: lamp (point)").click();
    h.run();
    assert!(h.state().edited_scene().lights[1].casts_shadows);
    h.get_by_label("casts shadows").click();
    h.run();
    let state = h.state();
    let casts: Vec<bool> = state
        .edited_scene()
        .lights
        .iter()
        .map(|l| l.casts_shadows)
        .collect();
    assert_eq!(casts, [true, false, true]);
    assert!(state.dirty && state.can_undo());
}

#[test]
fn typing_an_attenuation_changes_the_light_and_illegal_text_is_refused() {
    let mut h = harness(default_state(), lights_panel);
    h.get_by_label("1: lamp (point)").click();
    h.run();
    h.get_by_role_and_label(Role::SpinButton, "a1").click();
    h.run();
    // The clicked field edits its text, all of it selected.
    h.get_by_role_and_label(Role::SpinButton, "a1")
        .type_text("0.25");
    h.run();
    h.key_press(egui::Key::Enter);
    h.run();
    assert!((h.state().edits.lights[1].gl.linear_attenuation - 0.25).abs() < 1e-6);

    // A negative number is outside a1 >= 0: the field clamps it to 0.
    h.get_by_role_and_label(Role::SpinButton, "a1").click();
    h.run();
    h.get_by_role_and_label(Role::SpinButton, "a1")
        .type_text("-3");
    h.run();
    h.key_press(egui::Key::Enter);
    h.run();
    assert_eq!(h.state().edits.lights[1].gl.linear_attenuation, 0.0);

    // Text that is no number leaves the value as it was.
    h.get_by_role_and_label(Role::SpinButton, "a1").click();
    h.run();
    h.get_by_role_and_label(Role::SpinButton, "a1")
        .type_text("NaN");
    h.run();
    h.key_press(egui::Key::Enter);
    h.run();
    let a = h.state().edits.lights[1].gl.linear_attenuation;
    assert!(a.is_finite() && a == 0.0, "a1 after typing NaN: {a}");
    for light in &h.state().edits.lights {
        light.gl.validate().expect("every light stays legal");
    }
}

#[test]
fn toggling_two_sided_lighting_reaches_the_render_settings() {
    let mut h = harness(default_state(), light_model_panel);
    assert!(!h.state().render_settings().light_model.two_side);
    h.get_by_label("two-sided lighting").click();
    h.run();
    assert!(h.state().render_settings().light_model.two_side);
    h.get_by_label("per vertex").click();
    h.run();
    assert_eq!(
        h.state().render_settings().shading,
        phong_render::Shading::Vertex
    );
    let state = h.state_mut();
    assert!(state.undo());
    assert!(state.undo());
    assert!(!state.render_settings().light_model.two_side);
}

#[test]
fn moving_the_plane_keeps_it_normalised() {
    let mut h = harness(default_state(), shadow_panel);
    h.get_by_label("Wall behind it").click();
    h.run();
    let plane = h.state().edits.plane;
    assert_eq!(plane.truncate(), glam::DVec3::Z);
    h.get_by_label("Floor under the scene").click();
    h.run();
    assert_eq!(h.state().edits.plane, glam::DVec4::new(0.0, 1.0, 0.0, 0.0));
    // Type D = -0.5: the plane y = 0.5 (kept normalised, offset shown as 0.5).
    h.get_by_role_and_label(Role::SpinButton, "D").click();
    h.run();
    h.get_by_role_and_label(Role::SpinButton, "D")
        .type_text("-0.5");
    h.run();
    h.key_press(egui::Key::Enter);
    h.run();
    let plane = h.state().edits.plane;
    assert!(
        (plane - glam::DVec4::new(0.0, 1.0, 0.0, -0.5)).length() < 1e-9,
        "{plane}"
    );
    assert_eq!(h.state().edited_scene().shadow_plane, plane);
    // Switching shadows off.
    h.get_by_label("shadows").click();
    h.run();
    assert!(!h.state().render_settings().shadows);
}

/// Typing an exposure about one stop up (the field keeps two decimals) scales the
/// imported lights' GL colours by the exposure's ratio, leaves the lights added in
/// phong and the global ambient alone; the rendered scene carries the new exposure.
#[test]
fn typing_an_exposure_rescales_the_imported_lights() {
    let mut h = harness(default_state(), light_model_panel);
    let before = h.state().edits.clone();
    let ev = phong_scene::exposure::exposure_ev(before.exposure);
    h.get_by_role_and_label(Role::SpinButton, "EV").click();
    h.run();
    h.get_by_role_and_label(Role::SpinButton, "EV")
        .type_text(&format!("{:.2}", ev + 1.0));
    h.run();
    h.key_press(egui::Key::Enter);
    h.run();
    let after = &h.state().edits;
    let typed: f32 = format!("{:.2}", ev + 1.0).parse().expect("a number");
    let ratio = after.exposure / before.exposure;
    assert!(
        (ratio - (typed - ev).exp2()).abs() < 1e-4,
        "exposure ratio {ratio} for EV {ev} to {typed}"
    );
    for (a, b) in after.lights.iter().zip(&before.lights) {
        let want = if b.source.is_some() { ratio } else { 1.0 };
        let got = a.gl.diffuse.truncate();
        assert!(
            (got - b.gl.diffuse.truncate() * want).abs().max_element() <= 1e-6 * got.max_element(),
            "{got} against {} times {want}",
            b.gl.diffuse
        );
    }
    assert_eq!(after.light_model, before.light_model);
    assert_eq!(h.state().edited_scene().exposure, after.exposure);
}

/// The materials panel shows tables, not debug output: the glTF values, every mapping's
/// errors with three significant digits and the one in use marked.
#[test]
fn the_materials_panel_tabulates_source_values_and_mapping_errors() {
    let state = default_state();
    let material = state.scene.materials[0].clone();
    let errors = material
        .mapping_error
        .expect("a metallic-roughness material");
    let mut h = harness(state, phong_viewer::panels::materials_panel);
    h.run();
    let name = material.name.unwrap_or_else(|| "material 0".to_owned());
    h.get_by_label(&format!("0: {name}")).click();
    h.run();
    h.get_by_label("metallic-roughness");
    h.get_by_label("fit to the displayed colour (used)");
    h.get_by_label("assimp's mapping");
    use phong_viewer::panels::significant;
    let rms = significant(errors.displayed.rms);
    assert!(
        h.query_all_by_label(&rms).count() >= 1,
        "no cell reads {rms}"
    );
    let debug = h.query_all_by_label_contains("BrdfError").count()
        + h.query_all_by_label_contains("MappingErrors").count();
    assert_eq!(debug, 0, "no Rust debug output");
}

/// The panel warns where the attenuation is set to divide by zero.
#[test]
fn zero_attenuation_is_warned_about_where_it_is_entered() {
    let mut state = default_state();
    let point = state
        .edits
        .lights
        .iter()
        .position(|l| l.gl.kind() == phong_core::LightKind::Point)
        .expect("the bundled scene has a point light");
    state.selected_light = Some(point);
    state.edits.lights[point].gl.constant_attenuation = 0.0;
    state.edits.lights[point].gl.linear_attenuation = 0.0;
    state.edits.lights[point].gl.quadratic_attenuation = 1.0;
    let mut h = harness(state, lights_panel);
    h.run();
    assert!(h.query_by_label_contains("divides by zero").is_none());
    h.state_mut().edits.lights[point].gl.quadratic_attenuation = 0.0;
    h.run();
    h.get_by_label_contains("a0 = a1 = a2 = 0 divides by zero");
}

/// Solo lights the view with one light: not an edit (nothing to undo or save), and a
/// second click brings every light back.
#[test]
fn solo_lights_the_view_with_one_light_without_editing() {
    let mut h = harness(default_state(), lights_panel);
    h.run();
    let on_boxes = h.query_all_by_label("on").count();
    assert_eq!(on_boxes, 3, "each light's checkbox is labelled");
    h.query_all_by_label("solo")
        .nth(1)
        .expect("a solo button per light")
        .click();
    h.run();
    let state = h.state();
    assert_eq!(state.solo, Some(1));
    assert!(!state.dirty && !state.can_undo());
    let mut shown = state.edited_scene();
    assert!(
        shown.lights.iter().all(|l| l.enabled),
        "the saved scene keeps all"
    );
    state.apply_solo(&mut shown);
    let on: Vec<bool> = shown.lights.iter().map(|l| l.enabled).collect();
    assert_eq!(on, [false, true, false]);
    h.query_all_by_label("solo")
        .nth(1)
        .expect("a solo button per light")
        .click();
    h.run();
    assert_eq!(h.state().solo, None);
}

/// The bundled animated scene in the viewer's state.
fn animated_state() -> ViewerState {
    let path = phong_test_support::repo_root().join("assets/scenes/animated.gltf");
    let import = phong_gltf::import_file(&path, &phong_gltf::ImportOptions::default())
        .expect("the bundled animated scene loads");
    ViewerState::new(import.scene, Some(path))
}

/// The timeline: Play starts the clock, dragging the time slider scrubs (and pauses),
/// the animation can be chosen; the light handles follow the pose the view draws.
#[test]
fn the_timeline_plays_scrubs_and_chooses_the_animation() {
    let mut h = harness(animated_state(), phong_viewer::panels::timeline);
    h.get_by_label("Play").click();
    h.run();
    assert!(h.state().playback.playing);
    h.get_by_label("Pause").click();
    h.run();
    assert!(!h.state().playback.playing);

    // Drag the slider's handle to the middle: half of "all animations" (4 s).
    h.get_by_label("Play").click();
    h.run();
    let slider = h.get_by_role_and_label(Role::Slider, "of 4.00 s");
    let rect = slider.rect();
    let start = egui::pos2(rect.left() + 4.0, rect.center().y);
    h.hover_at(start);
    h.drag_at(start);
    h.run();
    let middle = egui::pos2(rect.center().x, rect.center().y);
    h.hover_at(middle);
    h.run();
    h.drop_at(middle);
    h.run();
    let state = h.state();
    assert!(!state.playback.playing, "scrubbing pauses");
    let t = state.playback.time_s;
    assert!((1.0..3.0).contains(&t), "{t}");

    // The circling spot's handle is where the pose puts it (its rig has turned about
    // half way round), not at its rest place.
    let rest = state.edits.lights[1].gl.position;
    let shown = state.shown_lights()[1].gl.position;
    assert!(
        (shown - rest).length() > 0.5,
        "{shown} against the rest {rest}"
    );

    h.get_by_label("plays").click();
    h.run();
    h.get_by_label("bounce").click();
    h.run();
    let state = h.state();
    assert_eq!(state.playback.animation, Some(1));
    assert_eq!(state.playback.duration_s(&state.scene), 1.0);
    assert!(
        state.playback.time_s <= 1.0,
        "the time stays within the choice"
    );
}

/// An animated light (the bundled scene's circling spot: its node turns, and pointer
/// channels set its colour and cone): the panel shows its playing values; an edit
/// pauses playback and overrides the animation for that light, with the playing
/// values it started from; Reset gives it back to the animation.
#[test]
fn editing_an_animated_light_pauses_and_overrides_until_reset() {
    let mut state = animated_state();
    // 4/3 s into "show": the spot's colour key is the cool (0.6, 0.8, 1.0).
    state.playback.time_s = 4.0 / 3.0;
    state.playback.playing = true;
    let rest = state.edits.lights[1].clone();
    let playing = state.shown_lights()[1].clone();
    assert!(
        playing.gl.diffuse.z > playing.gl.diffuse.x,
        "cool at 4/3 s: {}",
        playing.gl.diffuse
    );
    assert!(rest.gl.diffuse.x > rest.gl.diffuse.z, "warm at rest");
    assert!(
        (playing.gl.spot_cutoff - 20.0).abs() < 1e-3,
        "{}",
        playing.gl.spot_cutoff
    );

    let mut h = harness(state, lights_panel);
    h.get_by_label("1: circling spot (spot)").click();
    h.run();
    h.get_by_label_contains("animated: the values shown play with the timeline");
    drag_slider(&mut h, "spot cutoff (degrees)", 20.0 / 90.0, 10.0 / 90.0);

    let state = h.state();
    assert!(
        !state.playback.playing,
        "an edit of an animated light pauses"
    );
    assert!(state.edits.overrides.lights.contains(&1));
    let edited = &state.edits.lights[1];
    assert!(edited.gl.spot_cutoff < 15.0, "{}", edited.gl.spot_cutoff);
    assert_eq!(
        edited.gl.diffuse, playing.gl.diffuse,
        "the edit started from the playing values"
    );
    // Posed later, the view keeps the edited light.
    let mut later = h.state().playback.clone();
    later.time_s = 8.0 / 3.0;
    let mut scene = state.edited_scene();
    later.pose(&mut scene);
    state.apply_overrides(&mut scene);
    assert_eq!(&scene.lights[1], edited);
    h.get_by_label_contains("override the animation");

    h.get_by_label("Reset").click();
    h.run();
    let state = h.state_mut();
    assert!(state.edits.overrides.lights.is_empty());
    state.playback.time_s = 8.0 / 3.0;
    // 8/3 s: the rose (1.0, 0.6, 0.7) and a 36 degree cone again.
    let shown = &state.shown_lights()[1];
    assert!(
        shown.gl.diffuse.x > shown.gl.diffuse.z && shown.gl.diffuse.z > shown.gl.diffuse.y,
        "{}",
        shown.gl.diffuse
    );
    assert!(
        (shown.gl.spot_cutoff - 36.0).abs() < 1e-3,
        "{}",
        shown.gl.spot_cutoff
    );
}

/// An animated material (the bundled sphere's glow): the materials panel shows the
/// playing emission; an edit overrides it.
#[test]
fn editing_an_animated_material_overrides_its_glow() {
    let mut state = animated_state();
    // 0.5 s: the sphere's first bounce, glowing (0.35, 0.12, 0).
    state.playback.time_s = 0.5;
    let shown = state.shown_materials()[0];
    assert!(
        (shown.front.emission.x - 0.35).abs() < 1e-6,
        "{}",
        shown.front.emission
    );
    assert_eq!(
        state.edits.materials[0].front.emission.x, 0.0,
        "dark at rest"
    );
    let mut edits = state.edits.clone();
    edits.materials[0].front.emission = glam::Vec4::new(0.0, 0.0, 0.9, 1.0);
    edits.materials[0].back = edits.materials[0].front;
    state.playback.playing = true;
    assert!(state.apply(edits, false));
    assert!(!state.playback.playing);
    assert!(state.edits.overrides.materials.contains(&0));
    assert_eq!(state.shown_materials()[0].front.emission.z, 0.9);
    // Undo takes the edit and its override back together.
    assert!(state.undo());
    assert!(state.edits.overrides.materials.is_empty());
}
