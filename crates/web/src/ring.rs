//! The scrolling window of the hands-on mode (pure, tested natively): a ring buffer of the last
//! samples of a running loop, oldest first, with the index of the first sample of a time window
//! found by bisection (the samples' times increase).

use std::collections::VecDeque;

use impedance_core::Sample;

/// The last `capacity` samples, oldest first.
#[derive(Clone, Debug)]
pub struct Ring {
    samples: VecDeque<Sample>,
    capacity: usize,
}

impl Ring {
    /// An empty ring keeping at most `capacity` samples (at least one).
    pub fn new(capacity: usize) -> Ring {
        let capacity = capacity.max(1);
        Ring {
            samples: VecDeque::with_capacity(capacity),
            capacity,
        }
    }

    /// Adds the newest sample, dropping the oldest when full.
    pub fn push(&mut self, s: Sample) {
        if self.samples.len() == self.capacity {
            self.samples.pop_front();
        }
        self.samples.push_back(s);
    }

    /// Forgets every sample.
    pub fn clear(&mut self) {
        self.samples.clear();
    }

    /// How many samples it holds.
    pub fn len(&self) -> usize {
        self.samples.len()
    }

    /// Whether it holds none.
    pub fn is_empty(&self) -> bool {
        self.samples.is_empty()
    }

    /// The `i`-th sample, oldest first.
    pub fn get(&self, i: usize) -> Option<&Sample> {
        self.samples.get(i)
    }

    /// The newest sample.
    pub fn last(&self) -> Option<&Sample> {
        self.samples.back()
    }

    /// The samples, oldest first.
    pub fn iter(&self) -> impl Iterator<Item = &Sample> + '_ {
        self.samples.iter()
    }

    /// The samples as two slices, oldest first (the second continues the first).
    pub fn slices(&self) -> (&[Sample], &[Sample]) {
        self.samples.as_slices()
    }

    /// The index of the first sample at or after `t` (`len()` when none is).
    pub fn first_at_or_after(&self, t: f64) -> usize {
        self.samples.partition_point(|s| s.t < t)
    }

    /// The samples from `t` on, oldest first (copied: for a fit that wants a slice).
    pub fn since(&self, t: f64) -> Vec<Sample> {
        let first = self.first_at_or_after(t);
        self.samples.range(first..).copied().collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use impedance_core::record::Terms;

    fn at(t: f64) -> Sample {
        Sample {
            t,
            q: [0.0; 2],
            qd: [0.0; 2],
            x: [t, 0.0],
            xd: [0.0; 2],
            xt: [0.0; 2],
            e: [0.0; 2],
            fe: [0.0; 2],
            tau: [0.0; 2],
            s: [0.0; 2],
            v: 0.0,
            eta: 0.0,
            terms: Terms::default(),
        }
    }

    #[test]
    fn keeps_the_newest_samples_oldest_first() {
        let mut r = Ring::new(3);
        assert!(r.is_empty() && r.last().is_none());
        for i in 0..5 {
            r.push(at(f64::from(i)));
        }
        assert_eq!(r.len(), 3);
        let ts: Vec<f64> = r.iter().map(|s| s.t).collect();
        assert_eq!(ts, vec![2.0, 3.0, 4.0]);
        assert_eq!(r.get(0).map(|s| s.t), Some(2.0));
        assert_eq!(r.last().map(|s| s.t), Some(4.0));
        r.clear();
        assert!(r.is_empty());
        assert_eq!(Ring::new(0).capacity, 1, "at least one sample");
    }

    #[test]
    fn finds_a_window_by_time() {
        let mut r = Ring::new(100);
        for i in 0..10 {
            r.push(at(f64::from(i) * 0.5));
        }
        assert_eq!(r.first_at_or_after(-1.0), 0);
        assert_eq!(r.first_at_or_after(1.0), 2);
        assert_eq!(r.first_at_or_after(1.1), 3);
        assert_eq!(r.first_at_or_after(99.0), 10);
        let w = r.since(3.5);
        assert_eq!(
            w.iter().map(|s| s.t).collect::<Vec<_>>(),
            vec![3.5, 4.0, 4.5]
        );
    }
}
