//! Frame time of the renderer on lavapipe (or whatever adapter wgpu finds) at 1280x720:
//! against the number of lights (1, 8, 64, 256), per-vertex and per-fragment, with the
//! pipelines specialised to the scene and with the one generic pipeline, and (specialised)
//! with the lights read from storage instead of uniform buffers. The scene is a
//! 6 x 6 grid of spheres (36 x 2,304 triangles) lit by directional lights, so that the
//! specialised pipelines leave out the distance, attenuation, spot and texture work.
//!
//! `cargo bench -p phong-render --bench frame`; results in docs/PERFORMANCE.md.

// criterion_group! generates an undocumented function.
#![allow(missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use phong_render::camera::View;
use phong_render::workload::{LightKind, sphere_grid};
use phong_render::{
    AntiAliasing, CameraChoice, LightBuffers, Offscreen, Orbit, RenderSettings, Shading,
};

const WIDTH: u32 = 1280;
const HEIGHT: u32 = 720;

fn frames(c: &mut Criterion) {
    let mut group = c.benchmark_group("frame_1280x720");
    group.sample_size(10);
    group.measurement_time(std::time::Duration::from_secs(3));
    group.warm_up_time(std::time::Duration::from_millis(500));
    let mut offscreen: Option<Offscreen> = None;
    for lights in [1usize, 8, 64, 256] {
        let scene = sphere_grid(6, 24, 48, lights, LightKind::Directional);
        let mut off = match offscreen.take() {
            Some(mut o) => {
                o.gpu_scene = o.renderer.upload(&o.ctx, &scene).expect("upload");
                o
            }
            None => Offscreen::new(&scene).expect("a GPU adapter"),
        };
        let view =
            View::new(&scene, CameraChoice::Orbit(Orbit::default()), WIDTH, HEIGHT).expect("view");
        for shading in [Shading::Vertex, Shading::Fragment] {
            let variants = [
                ("specialised", true, LightBuffers::Auto),
                ("generic", false, LightBuffers::Auto),
                ("specialised-storage", true, LightBuffers::Storage),
            ];
            for (variant, specialize, light_buffers) in variants {
                let settings = RenderSettings {
                    shading,
                    specialize,
                    light_buffers,
                    shadows: false,
                    // What docs/PERFORMANCE.md's table was measured with.
                    antialiasing: AntiAliasing::Msaa4,
                    ..RenderSettings::default()
                };
                let shading_name = if shading == Shading::Vertex {
                    "vertex"
                } else {
                    "fragment"
                };
                let name = format!("{lights}_lights/{shading_name}/{variant}");
                group.bench_function(name, |b| {
                    b.iter(|| {
                        off.render_and_wait(&scene, &view, &settings, WIDTH, HEIGHT)
                            .expect("render")
                    });
                });
            }
        }
        offscreen = Some(off);
    }
    group.finish();
}

criterion_group!(benches, frames);
criterion_main!(benches);
