//! A long pass over the samples in two halves on two threads (native builds; wasm has one
//! thread). The machine this product is built for has two cores, and most passes are bound
//! by memory or by arithmetic per sample, so two halves take about half the time; each half's
//! sums are added, so only the order of the sums differs from one thread's.

/// From this many samples on a pass is split in two; below it a thread's start (tens of
/// microseconds) would cost more than it saves.
pub const PARALLEL_MIN_SAMPLES: usize = 200_000;

/// `f(half, offset)` over the two halves of `items` (`offset`: the index of the half's first
/// item), the second on another thread, when there are at least [`PARALLEL_MIN_SAMPLES`] of
/// them in a native build; `None` otherwise (the caller makes one pass). The halves split at a
/// multiple of 8, so that lanes of 2, 4 or 8 see the same samples in a half as in the whole.
pub(crate) fn in_halves<S: Sync, T: Send>(
    items: &[S],
    f: impl Fn(&[S], usize) -> T + Sync,
) -> Option<(T, T)> {
    #[cfg(not(target_arch = "wasm32"))]
    if items.len() >= min_items() {
        let mid = items.len() / 16 * 8;
        let (first, second) = items.split_at(mid);
        return std::thread::scope(|scope| {
            // A system that refuses a thread gets the two halves one after the other.
            let other = std::thread::Builder::new()
                .name("fluxcal-half".into())
                .spawn_scoped(scope, || f(second, mid));
            let a = f(first, 0);
            let b = match other {
                // a panic in the other half is a bug: it goes on as one
                Ok(h) => h.join().unwrap_or_else(|p| std::panic::resume_unwind(p)),
                Err(_) => f(second, mid),
            };
            Some((a, b))
        });
    }
    let _ = (items, &f);
    None
}

#[cfg(not(target_arch = "wasm32"))]
fn min_items() -> usize {
    #[cfg(test)]
    if let Some(n) = SPLIT_FROM.with(std::cell::Cell::get) {
        return n;
    }
    PARALLEL_MIN_SAMPLES
}

#[cfg(test)]
thread_local! {
    /// Set by a test to split short passes as long ones are.
    pub(crate) static SPLIT_FROM: std::cell::Cell<Option<usize>> = const { std::cell::Cell::new(None) };
}
