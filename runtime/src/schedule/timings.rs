//! What a run measured: one HDR histogram per duration, its counts allocated at
//! start-up, so recording on the cycle is O(1) and allocates nothing, and every sample
//! of the run counts (not only the most recent ones); their order statistics, and the
//! interval log HdrHistogram's plotting tools read.

use hdrhistogram::Histogram;
use hdrhistogram::serialization::V2Serializer;
use hdrhistogram::serialization::interval_log::{IntervalLogWriterBuilder, Tag};

/// The longest duration a histogram resolves (ns): a minute. Longer samples are
/// recorded as a minute (and show as the maximum).
pub const LONGEST_NS: u64 = 60_000_000_000;

/// Significant decimal digits each histogram keeps: values within 0.1 % of each other
/// may share a bucket.
pub const DIGITS: u8 = 3;

/// Every sample of a duration (ns) over a run, in an HDR histogram allocated once.
#[derive(Clone, Debug)]
pub struct Series {
    histogram: Histogram<u64>,
}

/// Order statistics of a series (ns, within 0.1 %).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct Summary {
    /// Samples.
    pub count: u64,
    /// Median.
    pub median: u64,
    /// 99th percentile.
    pub p99: u64,
    /// 99.9th percentile.
    pub p999: u64,
    /// Largest.
    pub max: u64,
}

impl Default for Series {
    fn default() -> Series {
        Series::new()
    }
}

impl Series {
    /// An empty histogram from 1 ns to [`LONGEST_NS`] at [`DIGITS`] digits (about 200
    /// KiB of counts).
    pub fn new() -> Series {
        let histogram = Histogram::new_with_bounds(1, LONGEST_NS, DIGITS).expect("constant, valid bounds");
        Series { histogram }
    }

    /// Records one sample (clamped to 1 ns ..= [`LONGEST_NS`]); never allocates.
    pub fn push(&mut self, ns: u64) {
        self.histogram.saturating_record(ns.max(1));
    }

    /// Samples recorded over the whole run.
    pub fn len(&self) -> u64 {
        self.histogram.len()
    }

    /// Whether nothing was recorded.
    pub fn is_empty(&self) -> bool {
        self.histogram.is_empty()
    }

    /// Median, p99, p99.9 and max over every sample.
    pub fn summary(&self) -> Summary {
        let h = &self.histogram;
        if h.is_empty() {
            return Summary::default();
        }
        Summary {
            count: h.len(),
            median: h.value_at_quantile(0.5),
            p99: h.value_at_quantile(0.99),
            p999: h.value_at_quantile(0.999),
            max: h.max(),
        }
    }

    /// The histogram itself.
    pub fn histogram(&self) -> &Histogram<u64> {
        &self.histogram
    }

    /// Adds another run's samples (the halves of a real-time run, or several runs).
    pub fn merge(&mut self, other: &Series) {
        // Same bounds on both sides, so the addition cannot fail.
        let _ = self.histogram.add(&other.histogram);
    }
}

/// What a run measured.
#[derive(Clone, Debug, Default)]
pub struct Timings {
    /// Control cycle run time.
    pub control: Series,
    /// Control cycle start minus its deadline (real time only).
    pub control_jitter: Series,
    /// Perception cycle run time.
    pub perception: Series,
    /// Frame stamp to the first command published after the frame was explained
    /// (real time only: the stamps and the runtime share `CLOCK_MONOTONIC`).
    pub frame_to_command: Series,
    /// Control cycles that ran past their period (or whose deadline had passed).
    pub control_overruns: u64,
    /// Perception cycles that ran past the camera period.
    pub perception_overruns: u64,
}

impl Timings {
    /// Empty histograms.
    pub fn new() -> Timings {
        Timings::default()
    }

    /// Each series by the name the reports and the histogram log use.
    pub fn named(&self) -> [(&'static str, &Series); 4] {
        [
            ("control-cycle", &self.control),
            ("control-start-jitter", &self.control_jitter),
            ("perception-cycle", &self.perception),
            ("frame-to-command", &self.frame_to_command),
        ]
    }

    /// Writes every non-empty series as one tagged interval of an HdrHistogram interval
    /// log (V2, the format HdrHistogram's `HistogramLogAnalyzer` and plotter read),
    /// covering `run` (the run's wall-clock length).
    pub fn write_log(&self, out: &mut impl std::io::Write, run: std::time::Duration) -> std::io::Result<()> {
        let mut serializer = V2Serializer::new();
        let mut log = IntervalLogWriterBuilder::new()
            .add_comment("xnr runtime latencies, ns; one interval per series, tagged by name")
            .with_start_time(std::time::SystemTime::now() - run)
            .begin_log_with(out, &mut serializer)?;
        for (name, s) in self.named() {
            if s.is_empty() {
                continue;
            }
            let tag = Tag::new(name).ok_or_else(|| std::io::Error::other(format!("bad tag {name}")))?;
            log.write_histogram(s.histogram(), std::time::Duration::ZERO, run, Some(tag))
                .map_err(|e| std::io::Error::other(format!("{e:?}")))?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_sample_of_a_long_run_counts() {
        let mut s = Series::new();
        // 300,000 samples: more than the 120,000 the old ring kept; the slow ones first.
        for k in 0..300_000u64 {
            s.push(if k < 1000 { 5_000_000 } else { 1000 + k % 10 });
        }
        let m = s.summary();
        assert_eq!(m.count, 300_000);
        assert!((1000..=1010).contains(&m.median), "{m:?}");
        // The first thousand (0.33 %) are above the p99.9 and set the maximum.
        assert!(m.p999 >= 4_990_000 && m.max >= 4_990_000, "{m:?}");
        assert!(m.p99 <= 1010, "{m:?}");
    }

    #[test]
    fn recording_saturates_instead_of_failing() {
        let mut s = Series::new();
        s.push(0);
        s.push(u64::MAX);
        let m = s.summary();
        assert_eq!(m.count, 2);
        assert!(m.max >= LONGEST_NS && m.max <= LONGEST_NS + LONGEST_NS / 500, "{m:?}");
    }

    #[test]
    fn the_log_holds_one_tagged_interval_per_series() {
        let mut t = Timings::new();
        for k in 1..=100 {
            t.control.push(k * 1000);
            t.perception.push(k * 100_000);
        }
        let mut out = Vec::new();
        t.write_log(&mut out, std::time::Duration::from_secs(2)).unwrap();
        let text = String::from_utf8(out).unwrap();
        assert!(text.contains("Tag=control-cycle,") && text.contains("Tag=perception-cycle,"), "{text}");
        assert!(!text.contains("frame-to-command"), "empty series are left out: {text}");
        let intervals = text.lines().filter(|l| l.starts_with("Tag=")).count();
        assert_eq!(intervals, 2, "{text}");
    }
}
