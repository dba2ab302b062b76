//! What a run measured: fixed-size rings of durations allocated at start-up, so
//! recording on the cycle allocates nothing, and their order statistics.

/// The most recent `capacity` samples of a duration (ns), in a ring allocated once.
#[derive(Clone, Debug)]
pub struct Series {
    data: Box<[u64]>,
    len: usize,
    next: usize,
}

/// Order statistics of a series (ns).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct Summary {
    /// Samples.
    pub count: usize,
    /// Median.
    pub median: u64,
    /// 99th percentile.
    pub p99: u64,
    /// 99.9th percentile.
    pub p999: u64,
    /// Largest.
    pub max: u64,
}

impl Series {
    /// A ring of `capacity` samples.
    pub fn new(capacity: usize) -> Series {
        Series { data: vec![0; capacity.max(1)].into_boxed_slice(), len: 0, next: 0 }
    }

    /// Records one sample (the oldest is overwritten once full).
    pub fn push(&mut self, ns: u64) {
        self.data[self.next] = ns;
        self.next = (self.next + 1) % self.data.len();
        self.len = (self.len + 1).min(self.data.len());
    }

    /// Samples recorded (at most the capacity).
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether nothing was recorded.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The samples held, in ring order.
    pub fn values(&self) -> &[u64] {
        &self.data[..self.len]
    }

    /// Median, p99, p99.9 and max (allocates: call after the run).
    pub fn summary(&self) -> Summary {
        let mut v: Vec<u64> = self.data[..self.len].to_vec();
        if v.is_empty() {
            return Summary::default();
        }
        v.sort_unstable();
        let at = |q: f64| v[((v.len() - 1) as f64 * q).round() as usize];
        Summary { count: v.len(), median: at(0.5), p99: at(0.99), p999: at(0.999), max: v[v.len() - 1] }
    }
}

/// What a run measured.
#[derive(Clone, Debug)]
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
    /// Rings of `capacity` samples each.
    pub fn new(capacity: usize) -> Timings {
        Timings {
            control: Series::new(capacity),
            control_jitter: Series::new(capacity),
            perception: Series::new(capacity),
            frame_to_command: Series::new(capacity),
            control_overruns: 0,
            perception_overruns: 0,
        }
    }
}
