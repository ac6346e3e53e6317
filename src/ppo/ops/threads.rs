//! Keeps candle single-threaded for the learner without touching the global
//! rayon pool that the environments use.
//!
//! The networks' products are this crate's own (`matmul.rs`, on the calling
//! thread), and the update's second thread is its own (`partner.rs`); what
//! candle still runs is its autodiff's element-wise ops, which on >= 64Ki
//! elements (the gradient of 256-wide nets) go to candle's "barrier pool":
//! `CANDLE_NUM_THREADS - 1` extra OS threads (default: `RAYON_NUM_THREADS`,
//! then the physical cores), created once on first use, each spinning ~25k
//! iterations after every op before parking, which steals a core from the
//! environments on a 2-core box. And when `RAYON_NUM_THREADS` is unset,
//! candle's `get_num_threads()` re-reads `/proc/cpuinfo` on every call.
//!
//! So [`init_threads`] sets, unless the user already did,
//! `CANDLE_NUM_THREADS=1` (no barrier-pool workers) and
//! `RAYON_NUM_THREADS` to what rayon would pick anyway
//! (`available_parallelism`), which only spares candle the `/proc` reads:
//! the global pool (built lazily, or explicitly by `build_global`) gets
//! the same size it would have had.

/// Sets `CANDLE_NUM_THREADS=1` and `RAYON_NUM_THREADS` (to rayon's own
/// default) unless already set; see the module docs for why. Call it first
/// thing in `main`, before any thread is spawned (setting environment
/// variables races with C code reading them on other threads);
/// `Learner::new` calls it too as a fallback. Returns candle's extra
/// element-wise worker count (0 when it worked; more if candle's pool
/// already existed or the user set `CANDLE_NUM_THREADS`).
pub fn init_threads() -> usize {
    if std::env::var_os("CANDLE_NUM_THREADS").is_none() {
        std::env::set_var("CANDLE_NUM_THREADS", "1");
    }
    if std::env::var_os("RAYON_NUM_THREADS").is_none() {
        let n = std::thread::available_parallelism().map_or(1, |n| n.get());
        std::env::set_var("RAYON_NUM_THREADS", n.to_string());
    }
    // Creating the barrier pool now fixes its size at the setting above.
    candle_core::utils::barrier_pool().n_workers()
}
