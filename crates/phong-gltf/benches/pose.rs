//! What a frame of an animated scene costs the CPU before drawing: posing the hierarchy
//! with its animated light and material values mapped to GL (`Scene::pose_at`), and
//! skinning and morphing the meshes (`Scene::deformed`), on the skinned files of
//! `../shared/gltf/animated`. Compared with the viewer's frame times
//! (`docs/PERFORMANCE.md`), it bounds what skinning on the GPU could save: on lavapipe
//! a vertex shader runs the same arithmetic on the same cores, once per pass.
//!
//! Run: `cargo bench -p phong-gltf --bench pose` (needs `../shared/gltf/animated`).

// criterion_group! generates an undocumented function.
#![allow(missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};

fn poses(c: &mut Criterion) {
    let Some(shared) = phong_test_support::shared_dir("the pose benchmark") else {
        return;
    };
    let animated = shared.join("gltf/animated");
    let mut group = c.benchmark_group("pose");
    group.sample_size(30);
    for model in [
        "CesiumMan/CesiumMan.glb",
        "RiggedFigure/RiggedFigure.glb",
        "BlenderIO-24_animation_pointer/24_animation_pointer.gltf",
    ] {
        let path = animated.join(model);
        let name = model.split('/').next().unwrap_or(model);
        let mut scene = phong_gltf::import_file(&path, &phong_gltf::ImportOptions::default())
            .expect("imports")
            .scene;
        let duration_s = scene.animations[0].duration_s();
        let mut t = 0.0f32;
        group.bench_function(format!("pose_at/{name}"), |b| {
            b.iter(|| {
                t = (t + 0.033) % duration_s;
                scene.pose_at(0, t).expect("a hierarchy")
            });
        });
        let pose = scene.pose_at(0, duration_s / 2.0).expect("a hierarchy");
        group.bench_function(format!("deformed/{name}"), |b| {
            b.iter(|| scene.deformed(&pose));
        });
    }
    group.finish();
}

criterion_group!(benches, poses);
criterion_main!(benches);
