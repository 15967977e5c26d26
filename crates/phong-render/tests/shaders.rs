//! Every WGSL module parses and validates on the CPU with naga, and the Rust mirrors of
//! its structs have the sizes naga's layouter computes.

use naga::valid::{Capabilities, ValidationFlags, Validator};
use phong_render::gpu_types::{GpuDraw, GpuFrame, GpuLight, GpuMaterial, GpuShadowPass};

fn module(source: &str, name: &str) -> naga::Module {
    let module = naga::front::wgsl::parse_str(source)
        .unwrap_or_else(|e| panic!("{name} does not parse:\n{}", e.emit_to_string(source)));
    Validator::new(ValidationFlags::all(), Capabilities::empty())
        .validate(&module)
        .unwrap_or_else(|e| panic!("{name} does not validate:\n{}", e.emit_to_string(source)));
    module
}

fn struct_size(module: &naga::Module, name: &str) -> u32 {
    let mut layouter = naga::proc::Layouter::default();
    layouter.update(module.to_ctx()).expect("layouts compute");
    let (handle, _) = module
        .types
        .iter()
        .find(|(_, t)| t.name.as_deref() == Some(name))
        .unwrap_or_else(|| panic!("struct {name} not found"));
    layouter[handle].size
}

/// The mesh shader of every set of light groups validates (each writes its own loops),
/// and its structs are the Rust ones byte for byte.
#[test]
fn mesh_shader_validates_and_matches_the_rust_structs() {
    let all_groups = (1 << phong_render::gpu_types::LIGHT_GROUPS) - 1;
    for groups in 0..all_groups {
        let source = phong_render::renderer::mesh_shader_source(
            phong_render::gpu_types::UniformLightCapacity::DEFAULT,
            groups,
        );
        module(
            &source,
            &format!("mesh.wgsl for light groups {groups:#06b}"),
        );
    }
    let source = phong_render::renderer::mesh_shader_source(
        phong_render::gpu_types::UniformLightCapacity::DEFAULT,
        all_groups,
    );
    let m = module(&source, "lighting.wgsl + mesh.wgsl");
    assert_eq!(struct_size(&m, "Light") as usize, size_of::<GpuLight>());
    assert_eq!(
        struct_size(&m, "Material") as usize,
        size_of::<GpuMaterial>()
    );
    assert_eq!(struct_size(&m, "Frame") as usize, size_of::<GpuFrame>());
    assert_eq!(struct_size(&m, "Draw") as usize, size_of::<GpuDraw>());
}

#[test]
fn shadow_shader_validates_and_matches_the_rust_structs() {
    let source = phong_render::renderer::shadow_shader_source();
    let m = module(source, "shadow.wgsl");
    assert_eq!(
        struct_size(&m, "ShadowPass") as usize,
        size_of::<GpuShadowPass>()
    );
}

#[test]
fn fxaa_shader_validates() {
    module(phong_render::fxaa::fxaa_shader_source(), "fxaa.wgsl");
}
