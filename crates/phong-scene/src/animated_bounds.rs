//! The box a scene's animations sweep: what a camera that frames every frame of them
//! must see (`phong snapshot --sequence`, the viewer's framing of an animated file).
//! Sampled, and bounded in work for huge scenes ([`BOUNDS_WORK`]).

use glam::Vec3;

use crate::animation::Animation;
use crate::{Bounds, Scene};

impl Scene {
    /// A box around everything the scene draws over the whole of every animation: each
    /// instance's mesh box under the instance's world transform, at every key time and
    /// at 30 samples a second between them (at most [`MAX_BOUNDS_SAMPLES`] times an
    /// animation, fewer for a scene so large that they would pass [`BOUNDS_WORK`]
    /// instances, placements and deformed vertices posed); deformed instances by their
    /// deformed vertices. Conservative (a rotated box's box), for framing; empty without a
    /// hierarchy.
    #[must_use]
    pub fn animated_bounds(&self) -> Bounds {
        let mut bounds = Bounds::EMPTY;
        let Some(hierarchy) = &self.hierarchy else {
            return bounds;
        };
        let mesh_boxes: Vec<Bounds> = self.meshes.iter().map(mesh_box).collect();
        // Each pose costs a pass over the placements and instances.
        let deforms = self.deforms();
        let deformed_vertices: usize = self
            .instances
            .iter()
            .filter(|i| self.is_deformed(i))
            .filter_map(|i| self.meshes.get(i.mesh))
            .map(|m| {
                m.primitives
                    .iter()
                    .map(|p| p.positions.len())
                    .sum::<usize>()
            })
            .sum();
        let per_pose = hierarchy.placements.len() + self.instances.len() + deformed_vertices;
        let samples = (BOUNDS_WORK / per_pose.max(1)).clamp(2, MAX_BOUNDS_SAMPLES);
        for animation in &self.animations {
            for time_s in sample_times(animation, samples) {
                let pose = hierarchy.pose(Some(animation), time_s);
                if deforms {
                    let deformed = self.deformed_bounds(&pose);
                    if !deformed.is_empty() {
                        bounds.add(deformed.min);
                        bounds.add(deformed.max);
                    }
                }
                for instance in self.instances.iter().filter(|i| !self.is_deformed(i)) {
                    let Some(b) = mesh_boxes.get(instance.mesh).filter(|b| !b.is_empty()) else {
                        continue;
                    };
                    let Some(world) = instance.placement.and_then(|p| pose.worlds.get(p)) else {
                        continue;
                    };
                    for corner in 0..8 {
                        let local = Vec3::new(
                            if corner & 1 == 0 { b.min.x } else { b.max.x },
                            if corner & 2 == 0 { b.min.y } else { b.max.y },
                            if corner & 4 == 0 { b.min.z } else { b.max.z },
                        );
                        let world = world.transform_point3(local);
                        if world.is_finite() {
                            bounds.add(world);
                        }
                    }
                }
            }
        }
        bounds
    }
}

/// The most times [`Scene::animated_bounds`] poses an animation at.
pub const MAX_BOUNDS_SAMPLES: usize = 512;

/// The most placements and instances [`Scene::animated_bounds`] poses an animation's
/// samples with (a fraction of a second).
pub const BOUNDS_WORK: usize = 4_000_000;

/// The times an animation is sampled at for its bounds: its key times and 30 a second
/// over its duration, at most `max_samples` (spread evenly when there are more).
fn sample_times(animation: &Animation, max_samples: usize) -> Vec<f32> {
    let duration_s = animation.duration_s();
    let steps = (duration_s * 30.0).ceil().clamp(1.0, max_samples as f32) as usize;
    let mut times: Vec<f32> = (0..=steps)
        .map(|k| duration_s * k as f32 / steps as f32)
        .chain(
            animation
                .channels
                .iter()
                .flat_map(|c| c.sampler.times_s.iter().copied()),
        )
        .collect();
    times.sort_by(f32::total_cmp);
    times.dedup();
    if times.len() > max_samples {
        let n = times.len();
        times = (0..max_samples)
            .map(|k| times[k * (n - 1) / (max_samples - 1)])
            .collect();
    }
    times
}

/// The object-space box of every position of a mesh.
fn mesh_box(mesh: &crate::Mesh) -> Bounds {
    let mut b = Bounds::EMPTY;
    for p in mesh.primitives.iter().flat_map(|p| &p.positions) {
        b.add(Vec3::from(*p));
    }
    b
}
