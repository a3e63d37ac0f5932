//! When the independent parts of a fluid step run as rayon tasks: only on a rayon worker
//! thread (a campaign's pool, `ibsweep case`), so that a test or a caller on a plain thread
//! never pays for handing work to another thread, and only on grids big enough that a task
//! outweighs waking an idle thread. Either way every value is computed by the same
//! arithmetic, so no result depends on this choice or on the thread count.

use std::sync::atomic::{AtomicUsize, Ordering};

/// Grids with fewer cells run their parts in sequence. Waking an idle worker costs tens of
/// microseconds on these VMs, about one u solve at 128×32.
pub const MIN_CELLS: usize = 128 * 64;

/// Cases running in the campaign runner's pool, and that pool's threads (0: no runner, as in
/// `ibsweep case`). While every thread runs a case, splitting a step into tasks would only add
/// overhead; once one is left without (the tail of a campaign) the running cases use it.
static RUNNING_CASES: AtomicUsize = AtomicUsize::new(0);
static RUNNER_THREADS: AtomicUsize = AtomicUsize::new(0);

/// Records the runner's pool size until the guard drops.
pub fn runner_pool(threads: usize) -> RunnerPool {
    RUNNER_THREADS.store(threads, Ordering::SeqCst);
    RunnerPool
}

/// See [`runner_pool`].
pub struct RunnerPool;

impl Drop for RunnerPool {
    fn drop(&mut self) {
        RUNNER_THREADS.store(0, Ordering::SeqCst);
    }
}

/// Counts a case as running until the guard drops.
pub fn running_case() -> RunningCase {
    RUNNING_CASES.fetch_add(1, Ordering::SeqCst);
    RunningCase
}

/// See [`running_case`].
pub struct RunningCase;

impl Drop for RunningCase {
    fn drop(&mut self) {
        RUNNING_CASES.fetch_sub(1, Ordering::SeqCst);
    }
}

fn spare_threads() -> bool {
    let threads = RUNNER_THREADS.load(Ordering::Relaxed);
    threads == 0 || RUNNING_CASES.load(Ordering::Relaxed) < threads
}

thread_local! {
    static SERIAL: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Whether a grid of `cells` cells splits its work into tasks here.
pub fn parallel(cells: usize) -> bool {
    cells >= MIN_CELLS
        && !SERIAL.get()
        && spare_threads()
        && rayon::current_thread_index().is_some()
}

/// Runs `f` with every fluid step on this thread alone: for runs whose cost is measured in
/// this thread's CPU time (`accuracy`, `stability`) and for `run --serial-cases`.
pub fn serial<T>(f: impl FnOnce() -> T) -> T {
    let before = SERIAL.replace(true);
    let out = f();
    SERIAL.set(before);
    out
}

/// `a` and `b` as two rayon tasks when `par`, else one after the other.
pub fn join<A, B>(par: bool, a: A, b: B)
where
    A: FnOnce() + Send,
    B: FnOnce() + Send,
{
    if par {
        rayon::join(a, b);
    } else {
        a();
        b();
    }
}
