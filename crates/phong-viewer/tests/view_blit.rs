//! The shader that copies the 3D view into egui's pass parses and validates with naga.

use naga::valid::{Capabilities, ValidationFlags, Validator};
use phong_viewer::view_blit::VIEW_BLIT_WGSL;

#[test]
fn view_blit_shader_validates_with_both_entry_points() {
    let module = naga::front::wgsl::parse_str(VIEW_BLIT_WGSL)
        .unwrap_or_else(|e| panic!("view_blit.wgsl:\n{}", e.emit_to_string(VIEW_BLIT_WGSL)));
    Validator::new(ValidationFlags::all(), Capabilities::empty())
        .validate(&module)
        .unwrap_or_else(|e| panic!("view_blit.wgsl:\n{}", e.emit_to_string(VIEW_BLIT_WGSL)));
    let entry_points: Vec<&str> = module
        .entry_points
        .iter()
        .map(|e| e.name.as_str())
        .collect();
    assert_eq!(entry_points, ["vs_main", "fs_main"]);
}
