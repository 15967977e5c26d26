//! How many texels a side a plane-space shadow mask needs for a view: enough that no
//! texel of the ground's square is larger than a pixel where the view sees the square,
//! and no more, since drawing a mask costs in proportion to its texels on a CPU
//! rasteriser (docs/ACCURACY.md, "Shadow masks", gives each case's side and time).

use glam::{DVec3, DVec4};

use crate::camera::View;

/// The fewest texels a side of a plane-space mask (a square seen from far away).
pub const MIN_PLANE_MASK_TEXELS: u32 = 256;

/// Texels a side, from [`MIN_PLANE_MASK_TEXELS`] (or `max_side` where that is less) to
/// `max_side`, such that one texel of
/// the square `corners` (in order around it) is at most one pixel of a `width` x
/// `height` viewport of `view` wherever the view sees the square. A pixel's size at a
/// point is taken across the line of sight (the finest it gets; at grazing angles texels
/// shrink on screen), at the nearest point of the square in view. Sides come from a
/// ladder of quarter octaves (each about 19% above the one before, a multiple of 8), so
/// that a gradual zoom makes the masks again at most four times per doubling.
#[must_use]
pub fn plane_mask_side(
    corners: &[DVec3; 4],
    view: &View,
    (width, height): (u32, u32),
    max_side: u32,
) -> u32 {
    // A device whose textures cannot hold the fewest gets its largest (and no panic).
    let max_side = max_side.max(1);
    let fewest = MIN_PLANE_MASK_TEXELS.min(max_side);
    let clip_from_world = view.clip_from_world().as_dmat4();
    let polygon: Vec<DVec4> = corners
        .iter()
        .map(|c| clip_from_world * c.extend(1.0))
        .collect();
    let visible = clip_to_frustum(polygon);
    let Some(nearest_w) = visible
        .iter()
        .map(|p| p.w)
        .filter(|w| w.is_finite() && *w > 0.0)
        .min_by(f64::total_cmp)
    else {
        return fewest;
    };
    // A pixel spans 2 / (P00 * width) of x/w and 2 / (P11 * height) of y/w: across the
    // line of sight at clip w, 2 w / (P00 * width) world units (w is 1 for orthographic).
    let projection = view.clip_from_view.as_dmat4();
    let per_unit = (projection.x_axis.x.abs() * f64::from(width))
        .max(projection.y_axis.y.abs() * f64::from(height));
    let pixel_world = 2.0 * nearest_w / per_unit;
    let square_side = corners[0].distance(corners[1]);
    // Within a millionth of a pixel counts as a pixel.
    let texels = (square_side / pixel_world * (1.0 - 1e-6)).ceil();
    let min = f64::from(MIN_PLANE_MASK_TEXELS);
    if !texels.is_finite() || texels >= f64::from(max_side) {
        return max_side;
    }
    if texels <= min {
        return fewest;
    }
    let quarter_octaves = (4.0 * (texels / min).log2()).ceil();
    let side = (min * (quarter_octaves / 4.0).exp2()).ceil() as u32;
    side.next_multiple_of(8).clamp(fewest, max_side)
}

/// The part of the clip-space `polygon` inside the view volume (wgpu's: -w <= x, y <= w
/// and 0 <= z <= w), by clipping it against each plane in turn.
fn clip_to_frustum(mut polygon: Vec<DVec4>) -> Vec<DVec4> {
    let planes: [fn(DVec4) -> f64; 6] = [
        |p| p.w + p.x,
        |p| p.w - p.x,
        |p| p.w + p.y,
        |p| p.w - p.y,
        |p| p.z,
        |p| p.w - p.z,
    ];
    for inside in planes {
        let mut kept = Vec::with_capacity(polygon.len() + 1);
        for (k, &a) in polygon.iter().enumerate() {
            let b = polygon[(k + 1) % polygon.len()];
            let (da, db) = (inside(a), inside(b));
            if da >= 0.0 {
                kept.push(a);
            }
            if (da >= 0.0) != (db >= 0.0) {
                kept.push(a + (b - a) * (da / (da - db)));
            }
        }
        polygon = kept;
        if polygon.is_empty() {
            break;
        }
    }
    polygon
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    /// A square of `half` on the plane y = 0 around the origin.
    fn square(half: f64) -> [DVec3; 4] {
        [
            DVec3::new(-half, 0.0, -half),
            DVec3::new(half, 0.0, -half),
            DVec3::new(half, 0.0, half),
            DVec3::new(-half, 0.0, half),
        ]
    }

    /// Looking down at the origin from `height`, a 90 degree vertical field of view.
    fn looking_down(height: f32) -> View {
        let view_from_world =
            glam::camera::rh::view::look_at_mat4(Vec3::new(0.0, height, 0.0), Vec3::ZERO, Vec3::Z);
        View {
            view_from_world,
            clip_from_view: glam::camera::rh::proj::directx::perspective(
                std::f32::consts::FRAC_PI_2,
                1.0,
                0.1,
                100.0,
            ),
            eye: Vec3::new(0.0, height, 0.0),
            orthographic: false,
        }
    }

    #[test]
    fn a_square_filling_the_view_gets_about_a_texel_a_pixel() {
        // From height 1 with a 90 degree view, the view spans 2 units at the plane: a
        // square of side 2 fills 512 pixels, so 512 texels; a square of side 4 (its
        // middle half in view) needs 1024.
        let view = looking_down(1.0);
        assert_eq!(plane_mask_side(&square(1.0), &view, (512, 512), 2048), 512);
        assert_eq!(plane_mask_side(&square(2.0), &view, (512, 512), 2048), 1024);
        // Twice the pixels, twice the texels, up to the largest allowed.
        assert_eq!(
            plane_mask_side(&square(2.0), &view, (1024, 1024), 2048),
            2048
        );
        assert_eq!(
            plane_mask_side(&square(2.0), &view, (4096, 4096), 2048),
            2048
        );
    }

    #[test]
    fn sides_between_powers_of_two_take_the_next_quarter_octave() {
        // A square of side 2 filling 600 pixels needs 600 texels: the next rung of the
        // ladder is 256 * 2^(5/4) = 608.9, so 616 (a multiple of 8).
        let view = looking_down(1.0);
        assert_eq!(plane_mask_side(&square(1.0), &view, (600, 600), 2048), 616);
        // A limit that is not on the ladder is still the most.
        assert_eq!(
            plane_mask_side(&square(2.0), &view, (1024, 1024), 1500),
            1500
        );
    }

    #[test]
    fn far_away_or_out_of_view_needs_the_fewest() {
        assert_eq!(
            plane_mask_side(&square(1.0), &looking_down(90.0), (512, 512), 2048),
            MIN_PLANE_MASK_TEXELS
        );
        let mut away = looking_down(1.0);
        away.view_from_world =
            glam::camera::rh::view::look_at_mat4(Vec3::new(0.0, 1.0, 0.0), Vec3::Y * 2.0, Vec3::Z);
        assert_eq!(
            plane_mask_side(&square(1.0), &away, (512, 512), 2048),
            MIN_PLANE_MASK_TEXELS
        );
    }

    #[test]
    fn a_view_along_the_plane_takes_its_nearest_point_in_view() {
        // Standing on the square's edge at eye height 0.5 looking across it: the nearest
        // point in view is where the bottom of the view meets the plane, 0.5 units
        // ahead (45 degrees down).
        let eye = Vec3::new(0.0, 0.5, -2.0);
        let view = View {
            view_from_world: glam::camera::rh::view::look_at_mat4(eye, eye + Vec3::Z, Vec3::Y),
            clip_from_view: glam::camera::rh::proj::directx::perspective(
                std::f32::consts::FRAC_PI_2,
                1.0,
                0.1,
                100.0,
            ),
            eye,
            orthographic: false,
        };
        // Clip w there is the depth along the line of sight, 0.5; 4 units / (2 * 0.5 /
        // 512) = 2048 texels.
        assert_eq!(plane_mask_side(&square(2.0), &view, (512, 512), 4096), 2048);
    }

    #[test]
    fn orthographic_views_use_their_constant_pixel() {
        // An orthographic view 8 units high over 256 pixels: 1/32 unit a pixel, so a
        // square of side 4 needs 128 texels, raised to the fewest.
        let view = View {
            view_from_world: glam::camera::rh::view::look_at_mat4(
                Vec3::Y * 5.0,
                Vec3::ZERO,
                Vec3::Z,
            ),
            clip_from_view: glam::camera::rh::proj::directx::orthographic(
                -4.0, 4.0, -4.0, 4.0, 0.1, 100.0,
            ),
            eye: Vec3::Y * 5.0,
            orthographic: true,
        };
        assert_eq!(plane_mask_side(&square(2.0), &view, (256, 256), 2048), 256);
        assert_eq!(
            plane_mask_side(&square(2.0), &view, (1024, 1024), 2048),
            512
        );
    }
}
