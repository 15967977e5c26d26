//! Repeated timing: the median of several runs with their spread.

use std::time::Instant;

/// Wall-clock times of repeated runs of one thing, in seconds.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Timing {
    /// Median run time.
    pub median_s: f64,
    /// Fastest run.
    pub min_s: f64,
    /// Slowest run.
    pub max_s: f64,
    /// Number of timed runs.
    pub runs: usize,
}

impl Timing {
    /// Summarises run times (seconds); `None` for no runs.
    #[must_use]
    pub fn from_runs(mut times: Vec<f64>) -> Option<Self> {
        if times.is_empty() {
            return None;
        }
        times.sort_by(f64::total_cmp);
        let n = times.len();
        let median_s = if n % 2 == 1 {
            times[n / 2]
        } else {
            0.5 * (times[n / 2 - 1] + times[n / 2])
        };
        Some(Self {
            median_s,
            min_s: times[0],
            max_s: times[n - 1],
            runs: n,
        })
    }

    /// Half the range of the runs relative to the median, in percent.
    #[must_use]
    pub fn spread_percent(&self) -> f64 {
        if self.median_s > 0.0 {
            50.0 * (self.max_s - self.min_s) / self.median_s
        } else {
            0.0
        }
    }
}

/// Runs `f` once untimed (warm-up), then `runs` times timed (at least 1).
pub fn measure<T, E>(runs: usize, mut f: impl FnMut() -> Result<T, E>) -> Result<(Timing, T), E> {
    let mut last = f()?;
    let mut times = Vec::with_capacity(runs);
    for _ in 0..runs.max(1) {
        let start = Instant::now();
        last = f()?;
        times.push(start.elapsed().as_secs_f64());
    }
    let timing = Timing::from_runs(times).expect("at least one run");
    Ok((timing, last))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn median_and_spread() {
        let t = Timing::from_runs(vec![3.0, 1.0, 2.0]).expect("runs");
        assert_eq!((t.median_s, t.min_s, t.max_s, t.runs), (2.0, 1.0, 3.0, 3));
        assert!((t.spread_percent() - 50.0).abs() < 1e-12);
        let even = Timing::from_runs(vec![4.0, 1.0, 2.0, 3.0]).expect("runs");
        assert_eq!(even.median_s, 2.5);
        assert_eq!(Timing::from_runs(Vec::new()), None);
    }
}
