//! Import time of the medium real models: phong-gltf (parse, buffers, images, meshes,
//! material mapping with its BRDF fit, lights) against the `gltf` crate's own
//! `gltf::import` of the same file (parse, buffers, images): the floor.
//!
//! Run: `cargo bench -p phong-gltf --bench import` (needs `../shared/gltf/real`).

// criterion_group! generates an undocumented function.
#![allow(missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};

fn imports(c: &mut Criterion) {
    let Some(shared) = phong_test_support::shared_dir("the import benchmark") else {
        return;
    };
    let real = shared.join("gltf/real");
    let mut group = c.benchmark_group("import");
    group.sample_size(20);
    for model in [
        "2CylinderEngine/2CylinderEngine.glb",
        "FlightHelmet/FlightHelmet.gltf",
    ] {
        let path = real.join(model);
        let name = model.split('/').next().unwrap_or(model);
        group.bench_function(format!("phong-gltf/{name}"), |b| {
            b.iter(|| {
                phong_gltf::import_file(&path, &phong_gltf::ImportOptions::default())
                    .expect("imports")
            });
        });
        group.bench_function(format!("gltf::import/{name}"), |b| {
            b.iter(|| gltf::import(&path).expect("imports"));
        });
    }
    group.finish();
}

criterion_group!(benches, imports);
criterion_main!(benches);
