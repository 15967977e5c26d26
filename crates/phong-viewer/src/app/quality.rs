//! How the 3D view is drawn: a preview while it keeps changing, full quality once it
//! rests, and the previews' resolution adapted to their frame time.

use super::*;

/// What a drawn view shows: the edits, the soloed light, the camera, the size in
/// pixels, the animation's pose and the anti-aliasing chosen.
pub(super) type ViewKey = (
    Edits,
    Option<usize>,
    ViewCamera,
    (u32, u32),
    PlaybackKey,
    AntiAliasing,
);

/// The animation and time the view is posed at ([`crate::playback::Playback::key`]).
pub(super) type PlaybackKey = (Option<usize>, u32);

/// How the 3D view is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Quality {
    /// While the view keeps changing (a drag, a zoom, a slider): half the resolution in
    /// each direction and no anti-aliasing, so that interaction stays responsive.
    Preview,
    /// Full resolution with the chosen anti-aliasing: the view at rest, and every snapshot.
    Full,
}

/// How long the view must stay unchanged before a preview is redrawn at full quality;
/// also how close two changes must follow each other for the second to be a preview.
pub(super) const PREVIEW_HOLD: std::time::Duration = std::time::Duration::from_millis(300);

/// Whether and how to redraw the view showing `key`, given what is drawn, when the view
/// last changed and whether the user is interacting (a button held down): `None` keeps
/// the texture. A change right after another, or during an interaction, is drawn as a
/// preview; a lone change (a click, a typed value) at full quality at once; a preview is
/// redrawn at full quality once the view has rested for [`PREVIEW_HOLD`].
pub(super) fn choose_quality(
    drawn: Option<&(ViewKey, Quality)>,
    key: &ViewKey,
    last_change: Option<Instant>,
    now: Instant,
    interacting: bool,
    previews: bool,
) -> Option<Quality> {
    if !previews {
        return match drawn {
            Some((k, Quality::Full)) if k == key => None,
            _ => Some(Quality::Full),
        };
    }
    let recent = last_change.is_some_and(|t| now.saturating_duration_since(t) < PREVIEW_HOLD);
    match drawn {
        Some((k, quality)) if k == key => {
            (*quality == Quality::Preview && !interacting && !recent).then_some(Quality::Full)
        }
        Some(_) if interacting || recent => Some(Quality::Preview),
        _ => Some(Quality::Full),
    }
}

/// The frame time previews aim for: 20 frames per second with some margin.
pub(super) const PREVIEW_TARGET_MS: f32 = 45.0;

/// The largest and smallest preview resolutions, as a fraction of the view's in each
/// direction.
pub(super) const PREVIEW_SCALES: std::ops::RangeInclusive<f32> = 0.25..=0.5;

/// The preview resolution for the next preview after one at `scale` took a frame of
/// `frame_ms`: smaller after a frame slower than [`PREVIEW_TARGET_MS`], larger after
/// one well under it (the gap between the two keeps it from see-sawing), within
/// [`PREVIEW_SCALES`].
pub(super) fn next_preview_scale(scale: f32, frame_ms: f32) -> f32 {
    const STEP: f32 = 0.85;
    let next = if frame_ms > PREVIEW_TARGET_MS {
        scale * STEP
    } else if frame_ms < 0.6 * PREVIEW_TARGET_MS {
        scale / STEP
    } else {
        scale
    };
    next.clamp(*PREVIEW_SCALES.start(), *PREVIEW_SCALES.end())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn key(yaw: f32) -> ViewKey {
        let mut camera = ViewCamera::Orbit {
            orbit: phong_render::Orbit::default(),
            pan: glam::Vec3::ZERO,
        };
        if let ViewCamera::Orbit { orbit, .. } = &mut camera {
            orbit.yaw_deg = yaw;
        }
        let state = ViewerState::new(Scene::empty(), None);
        (
            state.edits,
            None,
            camera,
            (640, 360),
            (None, 0),
            AntiAliasing::Auto,
        )
    }

    #[test]
    fn previews_shrink_when_slow_and_grow_back_when_fast_within_their_range() {
        let (smallest, largest) = (*PREVIEW_SCALES.start(), *PREVIEW_SCALES.end());
        let mut scale = largest;
        // Slow frames: down step by step to the smallest preview, and no further.
        let mut steps = 0;
        while scale > smallest {
            let next = next_preview_scale(scale, 2.0 * PREVIEW_TARGET_MS);
            assert!(next < scale);
            scale = next;
            steps += 1;
        }
        assert!(steps > 1, "more than one step from half to a quarter");
        assert_eq!(next_preview_scale(scale, 1000.0), smallest);
        // Frames near the target keep the scale.
        assert_eq!(next_preview_scale(0.4, PREVIEW_TARGET_MS), 0.4);
        assert_eq!(next_preview_scale(0.4, 0.7 * PREVIEW_TARGET_MS), 0.4);
        // Fast frames: back up to the largest, and no further.
        while scale < largest {
            let next = next_preview_scale(scale, 0.3 * PREVIEW_TARGET_MS);
            assert!(next > scale);
            scale = next;
        }
        assert_eq!(scale, largest);
        assert_eq!(next_preview_scale(scale, 1.0), largest);
    }

    #[test]
    fn lone_changes_are_full_quality_and_runs_of_changes_previews_until_the_view_rests() {
        let t0 = Instant::now();
        let ms = |n| t0 + std::time::Duration::from_millis(n);
        // The first frame, and a lone change after a rest: full quality at once.
        assert_eq!(
            choose_quality(None, &key(0.0), None, t0, false, true),
            Some(Quality::Full)
        );
        let drawn = (key(0.0), Quality::Full);
        assert_eq!(
            choose_quality(Some(&drawn), &key(0.0), Some(t0), ms(5), false, true),
            None
        );
        assert_eq!(
            choose_quality(Some(&drawn), &key(1.0), Some(t0), ms(1000), false, true),
            Some(Quality::Full)
        );
        // A change soon after another, or while a button is held: a preview.
        assert_eq!(
            choose_quality(Some(&drawn), &key(1.0), Some(t0), ms(50), false, true),
            Some(Quality::Preview)
        );
        assert_eq!(
            choose_quality(Some(&drawn), &key(1.0), Some(t0), ms(1000), true, true),
            Some(Quality::Preview)
        );
        // A preview is redrawn at full quality only once the view rested, button up.
        let preview = (key(1.0), Quality::Preview);
        assert_eq!(
            choose_quality(
                Some(&preview),
                &key(1.0),
                Some(ms(50)),
                ms(100),
                false,
                true
            ),
            None
        );
        assert_eq!(
            choose_quality(Some(&preview), &key(1.0), Some(ms(50)), ms(900), true, true),
            None
        );
        assert_eq!(
            choose_quality(
                Some(&preview),
                &key(1.0),
                Some(ms(50)),
                ms(400),
                false,
                true
            ),
            Some(Quality::Full)
        );
        // Without previews every change is full quality.
        assert_eq!(
            choose_quality(Some(&drawn), &key(2.0), Some(t0), ms(10), true, false),
            Some(Quality::Full)
        );
        assert_eq!(
            choose_quality(Some(&drawn), &key(0.0), Some(t0), ms(10), true, false),
            None
        );
    }
}
