//! A second thread for the length of one update that runs the second half
//! of every minibatch, handed over by spinning on an atomic flag.
//!
//! Why not `rayon::join` on a 2-thread pool: between two minibatches (the
//! clip and Adam, ~20 us) rayon's idle worker goes to sleep, and waking it
//! took longer than the half it was to run on this VM (measured: the main
//! thread had finished its half and run the other itself, 278 us of
//! `join` per 458 us minibatch, slower than one thread). The partner spins
//! instead (`spin_loop`, parking after 0.1 ms without work), and a job it
//! has not started when the main thread is done with its own half is
//! taken back and run there (the result is the same either way), which is
//! cheap here because it only lives while the update runs, when the env
//! threads are idle; the main thread spins for the partner's result for
//! 0.2 ms, then yields its core at each look (a busy machine).

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;
use std::thread::Thread;
use std::time::{Duration, Instant};

/// Spinning this long without a job, the partner parks.
const PARTNER_SPIN: Duration = Duration::from_micros(100);
/// Spinning this long for a result, the main thread starts yielding.
const MAIN_SPIN: Duration = Duration::from_micros(200);

/// The hand-over between the main thread and its partner.
pub(crate) struct Handoff<J, R> {
    job: Mutex<Option<J>>,
    result: Mutex<Option<R>>,
    has_job: AtomicBool,
    has_result: AtomicBool,
    stop: AtomicBool,
}

impl<J, R> Default for Handoff<J, R> {
    fn default() -> Self {
        Handoff {
            job: Mutex::new(None),
            result: Mutex::new(None),
            has_job: AtomicBool::new(false),
            has_result: AtomicBool::new(false),
            stop: AtomicBool::new(false),
        }
    }
}

impl<J, R> Handoff<J, R> {
    /// The partner's loop: runs `work` on every job until [`Handoff::stop`].
    pub fn serve(&self, mut work: impl FnMut(J) -> R) {
        while let Some(job) = self.next_job() {
            let r = work(job);
            if let Ok(mut slot) = self.result.lock() {
                *slot = Some(r);
            }
            self.has_result.store(true, Ordering::Release);
        }
    }

    fn next_job(&self) -> Option<J> {
        let start = Instant::now();
        loop {
            // Read first: a swap would take the cache line on every spin.
            if self.has_job.load(Ordering::Acquire) && self.has_job.swap(false, Ordering::Acquire) {
                return self.job.lock().ok().and_then(|mut j| j.take());
            }
            if self.stop.load(Ordering::Acquire) {
                return None;
            }
            if start.elapsed() < PARTNER_SPIN {
                std::hint::spin_loop();
            } else {
                std::thread::park_timeout(Duration::from_millis(1));
            }
        }
    }

    /// Hands `job` to the partner (`partner` is its thread, to unpark).
    pub fn submit(&self, job: J, partner: &Thread) {
        if let Ok(mut slot) = self.job.lock() {
            *slot = Some(job);
        }
        self.has_job.store(true, Ordering::Release);
        partner.unpark();
    }

    /// Takes the last job back if the partner has not started it (it was
    /// parked or off its core): the caller runs it itself, so a busy
    /// machine costs no waiting.
    pub fn reclaim(&self) -> Option<J> {
        if self.has_job.swap(false, Ordering::AcqRel) {
            self.job.lock().ok().and_then(|mut j| j.take())
        } else {
            None
        }
    }

    /// Waits (spinning) for the result of the last job; `None` if the
    /// partner is gone.
    pub fn wait(&self, partner_alive: impl Fn() -> bool) -> Option<R> {
        let start = Instant::now();
        while !(self.has_result.load(Ordering::Acquire)
            && self.has_result.swap(false, Ordering::Acquire))
        {
            if !partner_alive() {
                return None;
            }
            if start.elapsed() < MAIN_SPIN {
                std::hint::spin_loop();
            } else {
                std::thread::yield_now();
            }
        }
        self.result.lock().ok().and_then(|mut r| r.take())
    }

    /// Ends the partner's loop.
    pub fn stop(&self, partner: &Thread) {
        self.stop.store(true, Ordering::Release);
        partner.unpark();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_job_comes_back_in_order_and_stop_ends_the_partner() {
        let h: Handoff<u64, u64> = Handoff::default();
        std::thread::scope(|s| {
            let partner = s.spawn(|| h.serve(|x| x * x));
            let mut reclaimed = 0;
            for i in 0..200u64 {
                h.submit(i, partner.thread());
                if i % 50 == 0 {
                    // Long enough for the partner to park.
                    std::thread::sleep(Duration::from_millis(5));
                }
                let r = match h.reclaim() {
                    Some(j) => {
                        reclaimed += 1;
                        j * j
                    }
                    None => h.wait(|| !partner.is_finished()).unwrap_or(0),
                };
                assert_eq!(r, i * i);
            }
            assert!(reclaimed < 200, "the partner never ran a job");
            h.stop(partner.thread());
        });
    }
}
