//! Counting saturations.
//!
//! Every arithmetic operation of the simulation saturates instead of wrapping or panicking
//! (see ARCHITECTURE.md, "Overflow policy"), and each saturation is counted here. The counter
//! is per thread, since an arithmetic operation cannot return a count without every rule
//! carrying one: the engine measures each pass on the calling thread (`step`'s pass table
//! turns the count into the pass's tally), and a pass that runs on rayon's workers runs its
//! chunks through [`par_for_each`], which measures each chunk on the thread that runs it and
//! adds the total back on the calling thread once. So the count is exact and independent of
//! the thread count (addition of integers is associative), and no pass handles it.

use std::cell::Cell;

thread_local! {
    static COUNT: Cell<u64> = const { Cell::new(0) };
}

/// Records one saturation on this thread.
#[inline(never)]
#[cold]
pub fn hit() {
    COUNT.with(|c| c.set(c.get().wrapping_add(1)));
}

/// Adds `n` saturations counted elsewhere (on a worker thread) to this thread.
pub fn add(n: u64) {
    if n > 0 {
        COUNT.with(|c| c.set(c.get().wrapping_add(n)));
    }
}

/// This thread's running total.
pub fn total() -> u64 {
    COUNT.with(|c| c.get())
}

/// Runs `f` and returns its result with the saturations it caused on this thread.
pub fn measure<R>(f: impl FnOnce() -> R) -> (R, u64) {
    let before = total();
    let r = f();
    (r, total().wrapping_sub(before))
}

/// Runs `work` on every item of a parallel iterator (the chunks of a parallel pass). The
/// saturations each item causes, on whichever thread runs it, are added to the calling
/// thread's count once: the one way parallel code reports its saturations.
pub fn par_for_each<I, F>(items: I, work: F)
where
    I: rayon::iter::ParallelIterator,
    F: Fn(I::Item) + Sync + Send,
{
    use rayon::iter::ParallelIterator;
    let n: u64 = items.map(|item| isolate(|| work(item)).1).sum();
    add(n);
}

/// `measure` for a chunk of a parallel pass, whose count the caller adds back: the count
/// leaves this thread's total. Else a chunk that rayon runs on the calling thread itself
/// (inside `ThreadPool::install`, or with one thread) would be counted twice.
pub fn isolate<R>(f: impl FnOnce() -> R) -> (R, u64) {
    let before = total();
    let r = f();
    let n = total().wrapping_sub(before);
    COUNT.with(|c| c.set(before));
    (r, n)
}
