//! Which worker computes which cells (pure, tested natively): the cells are handed out in
//! small batches, in index order, two batches ahead per worker, so that a worker never waits
//! for the page between cells and a fast worker takes more of them than a slow one. A worker
//! that is lost (its script failed) gives its unfinished cells back to the others.

use std::collections::VecDeque;

/// Cells per batch.
pub const BATCH: usize = 4;

/// The hand-out of one sweep's cells to its workers.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Dispatch {
    /// The cells not handed out yet (given back ones first).
    queue: VecDeque<u64>,
    /// Per worker: the cells it was given and has not answered; `None` once it is lost.
    outstanding: Vec<Option<Vec<u64>>>,
    /// Cells answered.
    done: u64,
    len: u64,
}

impl Dispatch {
    /// The cells `0..len` for workers `0, 1, ...`, each running or not (`live`, a worker that did
    /// not start is lost from the start); nothing is handed out before [`Dispatch::top_up`].
    pub fn new(len: u64, live: impl IntoIterator<Item = bool>) -> Dispatch {
        Dispatch {
            queue: (0..len).collect(),
            outstanding: live.into_iter().map(|l| l.then(Vec::new)).collect(),
            done: 0,
            len,
        }
    }

    /// Hands out batches, one worker after the other, until every worker not lost holds two
    /// batches (or the queue is empty): the batches to send.
    pub fn top_up(&mut self) -> Vec<(usize, Vec<u64>)> {
        let mut out = Vec::new();
        loop {
            let before = out.len();
            for w in 0..self.outstanding.len() {
                let low = matches!(&self.outstanding[w], Some(s) if s.len() <= BATCH);
                if low {
                    if let Some(b) = self.take(w) {
                        out.push((w, b));
                    }
                }
            }
            if out.len() == before {
                return out;
            }
        }
    }

    /// The next batch for worker `w`, recorded as its.
    fn take(&mut self, w: usize) -> Option<Vec<u64>> {
        if self.queue.is_empty() {
            return None;
        }
        let slot = self.outstanding.get_mut(w)?.as_mut()?;
        let n = BATCH.min(self.queue.len());
        let batch: Vec<u64> = self.queue.drain(..n).collect();
        slot.extend_from_slice(&batch);
        Some(batch)
    }

    /// Worker `w` answered cell `index`. Returns whether the answer is new (a repeat or a cell
    /// it was not given is `false`) and the next batch to send it when it is down to one batch.
    pub fn answered(&mut self, w: usize, index: u64) -> (bool, Option<Vec<u64>>) {
        let Some(Some(slot)) = self.outstanding.get_mut(w) else {
            return (false, None);
        };
        let Some(pos) = slot.iter().position(|&i| i == index) else {
            return (false, None);
        };
        slot.remove(pos);
        self.done += 1;
        let low = slot.len() <= BATCH;
        (true, if low { self.take(w) } else { None })
    }

    /// Worker `w` is lost: its unanswered cells go back to the front of the queue and are
    /// handed out to the workers left ([`Dispatch::top_up`]: the batches to send); with none
    /// left they wait in the queue ([`Dispatch::live`] is then 0).
    pub fn lost(&mut self, w: usize) -> Vec<(usize, Vec<u64>)> {
        let Some(slot) = self.outstanding.get_mut(w).and_then(Option::take) else {
            return Vec::new();
        };
        for &i in slot.iter().rev() {
            self.queue.push_front(i);
        }
        self.top_up()
    }

    /// Takes every cell not answered yet (for computing them elsewhere): the queue and every
    /// worker's outstanding cells, in index order; the workers are lost.
    pub fn take_all(&mut self) -> Vec<u64> {
        let mut all: Vec<u64> = self.queue.drain(..).collect();
        for slot in self.outstanding.iter_mut() {
            if let Some(s) = slot.take() {
                all.extend(s);
            }
        }
        all.sort_unstable();
        all
    }

    /// How many workers are not lost.
    pub fn live(&self) -> usize {
        self.outstanding.iter().filter(|s| s.is_some()).count()
    }

    /// How many cells were answered.
    pub fn done(&self) -> u64 {
        self.done
    }

    /// Whether every cell was answered.
    pub fn finished(&self) -> bool {
        self.done == self.len
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Answers every cell, each worker in turn taking its oldest cell, and returns who did what.
    fn drain(d: &mut Dispatch, sent: Vec<(usize, Vec<u64>)>, workers: usize) -> Vec<Vec<u64>> {
        let mut inbox: Vec<VecDeque<u64>> = vec![VecDeque::new(); workers];
        for (w, b) in sent {
            inbox[w].extend(b);
        }
        let mut did = vec![Vec::new(); workers];
        while inbox.iter().any(|q| !q.is_empty()) {
            for w in 0..workers {
                if let Some(i) = inbox[w].pop_front() {
                    let (new, more) = d.answered(w, i);
                    assert!(new);
                    did[w].push(i);
                    if let Some(b) = more {
                        inbox[w].extend(b);
                    }
                }
            }
        }
        did
    }

    #[test]
    fn every_cell_is_computed_once() {
        let mut d = Dispatch::new(403, [true; 2]);
        let first = d.top_up();
        assert_eq!(first.len(), 4);
        assert_eq!(first[0], (0, vec![0, 1, 2, 3]));
        assert_eq!(first[1], (1, vec![4, 5, 6, 7]));
        let did = drain(&mut d, first, 2);
        let mut all: Vec<u64> = did.concat();
        all.sort_unstable();
        assert_eq!(all, (0..403).collect::<Vec<_>>());
        assert!(d.finished());
        assert_eq!(d.done(), 403);
    }

    #[test]
    fn few_cells_and_more_workers_than_cells() {
        let mut d = Dispatch::new(3, [true; 4]);
        let first = d.top_up();
        assert_eq!(first, vec![(0, vec![0, 1, 2])]);
        assert_eq!(d.answered(0, 1), (true, None));
        assert_eq!(d.answered(0, 1), (false, None), "a repeat");
        assert_eq!(d.answered(2, 0), (false, None), "not its cell");
        assert_eq!(d.answered(9, 0), (false, None), "no such worker");
        d.answered(0, 0);
        d.answered(0, 2);
        assert!(d.finished());
        let mut d = Dispatch::new(0, [true; 2]);
        assert!(d.top_up().is_empty() && d.finished());
    }

    #[test]
    fn a_lost_workers_cells_go_to_the_others() {
        let mut d = Dispatch::new(40, [true; 2]);
        let first = d.top_up();
        // Worker 1 answers one cell, then is lost.
        assert!(d.answered(1, 4).0);
        let resent = d.lost(1);
        assert_eq!(d.live(), 1);
        assert!(resent.iter().all(|(w, _)| *w == 0));
        assert!(d.lost(1).is_empty(), "lost once");
        let mut inbox: Vec<u64> = first
            .into_iter()
            .filter(|(w, _)| *w == 0)
            .flat_map(|(_, b)| b)
            .collect();
        inbox.extend(resent.into_iter().flat_map(|(_, b)| b));
        let mut seen = vec![4u64];
        while let Some(i) = (!inbox.is_empty()).then(|| inbox.remove(0)) {
            let (new, more) = d.answered(0, i);
            assert!(new, "cell {i}");
            seen.push(i);
            inbox.extend(more.unwrap_or_default());
        }
        seen.sort_unstable();
        assert_eq!(seen, (0..40).collect::<Vec<_>>());
        assert!(d.finished());
    }

    #[test]
    fn a_worker_that_never_started_gets_nothing() {
        let mut d = Dispatch::new(20, [true, false, true]);
        let first = d.top_up();
        assert!(first.iter().all(|(w, _)| *w != 1));
        assert_eq!(first.len(), 4);
        assert_eq!(d.live(), 2);
    }

    #[test]
    fn the_last_worker_lost_leaves_the_cells_to_take() {
        let mut d = Dispatch::new(20, [true]);
        d.top_up();
        d.answered(0, 0);
        assert!(d.lost(0).is_empty());
        assert_eq!(d.live(), 0);
        assert_eq!(d.take_all(), (1..20).collect::<Vec<_>>());
        assert!(d.take_all().is_empty());
    }
}
