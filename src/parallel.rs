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
    let mid = split_point(items.len())?;
    let (first, second) = items.split_at(mid);
    Some(on_two_threads(|| f(first, 0), || f(second, mid)))
}

/// `f` of each item into its place in a new vector, the two halves on two threads as in
/// [`in_halves`] (one pass otherwise): the same values as `items.iter().map(f).collect()`.
pub(crate) fn map_in_halves<S: Sync, T: Send + Copy + Default>(
    items: &[S],
    f: impl Fn(&S) -> T + Sync,
) -> Vec<T> {
    let mut out = vec![T::default(); items.len()];
    let fill = |from: &[S], to: &mut [T]| {
        for (o, x) in to.iter_mut().zip(from) {
            *o = f(x);
        }
    };
    match split_point(items.len()) {
        Some(mid) => {
            let (first, second) = items.split_at(mid);
            let (out_first, out_second) = out.split_at_mut(mid);
            on_two_threads(|| fill(first, out_first), || fill(second, out_second));
        }
        None => fill(items, &mut out),
    }
    out
}

/// Where [`in_halves`] splits `len` items: at a multiple of 8 near the middle, when there are at
/// least [`PARALLEL_MIN_SAMPLES`] of them in a native build; `None` otherwise.
fn split_point(len: usize) -> Option<usize> {
    #[cfg(not(target_arch = "wasm32"))]
    if len >= min_items() {
        return Some(len / 16 * 8);
    }
    let _ = len;
    None
}

/// `first()` on this thread and `second()` on another, both results; on a system that refuses
/// a thread (and in wasm, which has one), `second()` after `first()` on this one. A panic in
/// the other thread is a bug: it goes on as one here.
pub(crate) fn on_two_threads<A, B: Send>(
    first: impl FnOnce() -> A,
    second: impl FnOnce() -> B + Send,
) -> (A, B) {
    #[cfg(not(target_arch = "wasm32"))]
    {
        // The second job, taken by the other thread, or by this one when there is none.
        let job = std::sync::Mutex::new(Some(second));
        let run = || {
            job.lock()
                .ok()
                .and_then(|mut j| j.take())
                .map(|second| second())
        };
        std::thread::scope(|scope| {
            let other = std::thread::Builder::new()
                .name("fluxcal-half".into())
                .spawn_scoped(scope, run);
            let a = first();
            let b = match other {
                Ok(h) => h.join().unwrap_or_else(|p| std::panic::resume_unwind(p)),
                Err(_) => None,
            };
            // (the job is still there when the thread was refused)
            let b = b
                .or_else(run)
                .expect("the second job runs once, on one of the threads");
            (a, b)
        })
    }
    #[cfg(target_arch = "wasm32")]
    {
        let a = first();
        (a, second())
    }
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

#[cfg(test)]
mod tests {
    #[test]
    fn a_map_in_halves_is_the_map_in_one_pass() {
        let items: Vec<u32> = (0..1003).collect();
        let one: Vec<u64> = items.iter().map(|&i| u64::from(i) * 3 + 1).collect();
        super::SPLIT_FROM.with(|f| f.set(Some(1)));
        let halves = super::map_in_halves(&items, |&i| u64::from(i) * 3 + 1);
        super::SPLIT_FROM.with(|f| f.set(None));
        assert_eq!(halves, one);
        assert_eq!(super::map_in_halves(&items, |&i| u64::from(i) * 3 + 1), one);
        assert!(super::map_in_halves(&[] as &[u32], |&i| i).is_empty());
    }
}
