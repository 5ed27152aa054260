//! Flies a campaign's run indices on a worker pool and hands each result back on the calling
//! thread in index order, as soon as every result before it is in. Workers take the indices
//! one at a time in increasing order, so what waits to be handed back is bounded by the runs
//! in flight, and a campaign's files can grow as it flies.

use std::collections::BTreeMap;
use std::ops::Range;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc::{self, RecvTimeoutError};
use std::time::Duration;

/// How often `idle` is called at the least while no result comes.
pub const IDLE_EVERY: Duration = Duration::from_millis(250);

/// Where a campaign's results go, on the thread that flies it.
pub trait Sink<T> {
    /// The next result in index order.
    fn deliver(&mut self, result: T);
    /// Called at least every [`IDLE_EVERY`] while no result comes.
    fn idle(&mut self) {}
}

impl<T> Sink<T> for Vec<T> {
    fn deliver(&mut self, result: T) {
        self.push(result);
    }
}

/// Flies every index of `indices` on `pool` (`fly`; `None` drops a run, one cut off by an
/// interrupt) until `stop` says no new one should start, handing the results to `sink` in
/// index order. Results held up behind an index that never came are delivered in order at
/// the end.
pub fn fly_in_order<T: Send>(
    pool: &rayon::ThreadPool,
    indices: Range<u64>,
    fly: impl Fn(u64) -> Option<T> + Sync,
    stop: impl Fn() -> bool + Sync,
    sink: &mut impl Sink<T>,
) {
    let next = AtomicU64::new(indices.start);
    let (sender, results) = mpsc::channel::<(u64, Option<T>)>();
    let (fly, stop, next, end) = (&fly, &stop, &next, indices.end);
    std::thread::scope(|scope| {
        scope.spawn(move || {
            pool.scope(|workers| {
                for _ in 0..pool.current_num_threads() {
                    let sender = sender.clone();
                    workers.spawn(move |_| work(next, end, fly, stop, &sender));
                }
            });
            // The last sender goes here: the loop below ends when every worker has.
            drop(sender);
        });
        let mut waiting: BTreeMap<u64, Option<T>> = BTreeMap::new();
        let mut expected = indices.start;
        loop {
            match results.recv_timeout(IDLE_EVERY) {
                Ok((index, result)) => {
                    waiting.insert(index, result);
                    while let Some(result) = waiting.remove(&expected) {
                        result.into_iter().for_each(|r| sink.deliver(r));
                        expected += 1;
                    }
                }
                Err(RecvTimeoutError::Timeout) => sink.idle(),
                Err(RecvTimeoutError::Disconnected) => break,
            }
        }
        waiting.into_values().flatten().for_each(|r| sink.deliver(r));
    });
}

/// One worker: the next index not yet taken, until the end or a stop.
fn work<T>(
    next: &AtomicU64,
    end: u64,
    fly: &(impl Fn(u64) -> Option<T> + Sync),
    stop: &(impl Fn() -> bool + Sync),
    sender: &mpsc::Sender<(u64, Option<T>)>,
) {
    while !stop() {
        let index = next.fetch_add(1, Ordering::Relaxed);
        if index >= end || sender.send((index, fly(index))).is_err() {
            return;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::AtomicBool;

    fn pool(threads: usize) -> rayon::ThreadPool {
        rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap()
    }

    #[test]
    fn results_come_back_in_index_order_whatever_the_workers_take() {
        let pool = pool(4);
        // Later indices finish first: the reorder buffer must hold them back.
        let fly = |i: u64| {
            std::thread::sleep(Duration::from_micros(200 * (i % 5)));
            Some(i * 10)
        };
        let mut seen = Vec::new();
        fly_in_order(&pool, 3..203, fly, || false, &mut seen);
        assert_eq!(seen, (3..203).map(|i| i * 10).collect::<Vec<_>>());
    }

    #[test]
    fn a_dropped_run_does_not_hold_the_others_back_and_a_stop_ends_the_campaign() {
        let pool = pool(2);
        let stopped = AtomicBool::new(false);
        let fly = |i: u64| {
            if i == 50 {
                stopped.store(true, Ordering::SeqCst);
            }
            (!i.is_multiple_of(7)).then_some(i)
        };
        let mut seen = Vec::new();
        fly_in_order(&pool, 0..1_000_000, fly, || stopped.load(Ordering::SeqCst), &mut seen);
        assert!(seen.windows(2).all(|w| w[0] < w[1]), "in order");
        assert!(seen.iter().all(|i| !i.is_multiple_of(7)));
        assert!(seen.contains(&48) && seen.len() < 60, "{} delivered", seen.len());
    }

    #[test]
    fn idle_is_called_while_a_slow_run_flies() {
        let pool = pool(1);
        let fly = |_| {
            std::thread::sleep(IDLE_EVERY * 3);
            Some(())
        };
        struct Idles(u32);
        impl Sink<()> for Idles {
            fn deliver(&mut self, (): ()) {}
            fn idle(&mut self) {
                self.0 += 1;
            }
        }
        let mut idles = Idles(0);
        fly_in_order(&pool, 0..1, fly, || false, &mut idles);
        assert!(idles.0 >= 2, "{} idle calls", idles.0);
    }
}
