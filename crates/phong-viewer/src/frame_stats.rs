//! Frame times by what the frame drew: the status bar's averaged frame rate, and the
//! summary a scripted run (`--frames N`) prints, which is the viewer's benchmark.

use std::collections::VecDeque;
use std::fmt;

/// What a frame drew of the 3D view.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FrameKind {
    /// Only the UI: the view's last image was painted again.
    UiOnly,
    /// The view drawn as a preview (reduced resolution, simplified geometry).
    Preview,
    /// The view drawn at full quality.
    Full,
    /// The first full-quality frame of a scene just loaded, counted apart: it makes the
    /// scene's pipelines and every shadow mask, which later frames keep.
    FirstAfterLoad,
}

impl FrameKind {
    const ALL: [FrameKind; 4] = [
        FrameKind::FirstAfterLoad,
        FrameKind::Full,
        FrameKind::Preview,
        FrameKind::UiOnly,
    ];

    fn index(self) -> usize {
        match self {
            FrameKind::FirstAfterLoad => 0,
            FrameKind::Full => 1,
            FrameKind::Preview => 2,
            FrameKind::UiOnly => 3,
        }
    }

    fn name(self) -> &'static str {
        match self {
            FrameKind::FirstAfterLoad => "first after the load",
            FrameKind::Full => "full quality",
            FrameKind::Preview => "preview",
            FrameKind::UiOnly => "UI only",
        }
    }
}

/// How many of the latest frames the status bar's average covers.
pub const RECENT_FRAMES: usize = 30;

/// Every frame time since the scene loaded, by kind, and the latest ones in order.
#[derive(Clone, Debug, Default)]
pub struct FrameStats {
    by_kind: [Vec<f32>; 4],
    recent: VecDeque<f32>,
}

/// Count, mean and 95th percentile of one kind of frame, in milliseconds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KindSummary {
    /// The kind.
    pub kind: FrameKind,
    /// Frames of this kind.
    pub count: usize,
    /// Mean frame time.
    pub mean_ms: f32,
    /// The time 95% of the frames of this kind stay within (nearest rank).
    pub p95_ms: f32,
}

impl fmt::Display for KindSummary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} {}: mean {:.1} ms ({:.1} fps), 95th percentile {:.1} ms",
            self.count,
            self.kind.name(),
            self.mean_ms,
            1000.0 / self.mean_ms.max(1e-3),
            self.p95_ms
        )
    }
}

impl FrameStats {
    /// Records one frame.
    pub fn push(&mut self, kind: FrameKind, ms: f32) {
        self.by_kind[kind.index()].push(ms);
        if self.recent.len() == RECENT_FRAMES {
            self.recent.pop_front();
        }
        self.recent.push_back(ms);
    }

    /// No frame recorded.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.recent.is_empty()
    }

    /// Mean time of the latest [`RECENT_FRAMES`] frames (any kind), if any.
    #[must_use]
    pub fn recent_mean_ms(&self) -> Option<f32> {
        (!self.recent.is_empty())
            .then(|| self.recent.iter().sum::<f32>() / self.recent.len() as f32)
    }

    /// The summary of each kind that occurred: full quality, preview, UI only.
    #[must_use]
    pub fn summaries(&self) -> Vec<KindSummary> {
        FrameKind::ALL
            .into_iter()
            .filter_map(|kind| {
                let times = &self.by_kind[kind.index()];
                if times.is_empty() {
                    return None;
                }
                let mut sorted = times.clone();
                sorted.sort_by(f32::total_cmp);
                let rank = (sorted.len() as f32 * 0.95).ceil() as usize;
                Some(KindSummary {
                    kind,
                    count: times.len(),
                    mean_ms: times.iter().sum::<f32>() / times.len() as f32,
                    p95_ms: sorted[rank.clamp(1, sorted.len()) - 1],
                })
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn summaries_per_kind_with_the_nearest_rank_percentile() {
        let mut stats = FrameStats::default();
        for ms in 1..=20 {
            stats.push(FrameKind::Preview, ms as f32);
        }
        stats.push(FrameKind::Full, 150.0);
        let s = stats.summaries();
        assert_eq!(s.len(), 2);
        assert_eq!(s[0].kind, FrameKind::Full);
        assert_eq!((s[0].count, s[0].mean_ms, s[0].p95_ms), (1, 150.0, 150.0));
        assert_eq!(s[1].kind, FrameKind::Preview);
        assert_eq!(s[1].count, 20);
        assert!((s[1].mean_ms - 10.5).abs() < 1e-6);
        // 95% of 20 frames is 19: the 19th smallest.
        assert_eq!(s[1].p95_ms, 19.0);
        assert!(
            s[1].to_string()
                .starts_with("20 preview: mean 10.5 ms (95.2 fps)")
        );
    }

    #[test]
    fn the_first_frame_after_a_load_is_summarised_apart_and_first() {
        let mut stats = FrameStats::default();
        stats.push(FrameKind::Full, 150.0);
        stats.push(FrameKind::FirstAfterLoad, 500.0);
        let s = stats.summaries();
        assert_eq!(s.len(), 2);
        assert_eq!(
            (s[0].kind, s[0].count, s[0].mean_ms),
            (FrameKind::FirstAfterLoad, 1, 500.0)
        );
        assert_eq!(
            (s[1].kind, s[1].count, s[1].mean_ms),
            (FrameKind::Full, 1, 150.0)
        );
        assert!(
            s[0].to_string()
                .starts_with("1 first after the load: mean 500.0 ms")
        );
    }

    #[test]
    fn the_recent_mean_covers_the_latest_frames_only() {
        let mut stats = FrameStats::default();
        assert_eq!(stats.recent_mean_ms(), None);
        for _ in 0..RECENT_FRAMES {
            stats.push(FrameKind::Full, 200.0);
        }
        for _ in 0..RECENT_FRAMES {
            stats.push(FrameKind::UiOnly, 10.0);
        }
        assert_eq!(stats.recent_mean_ms(), Some(10.0));
        assert!(!stats.is_empty());
    }
}
