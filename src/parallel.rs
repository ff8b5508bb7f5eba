//! A long pass over the samples in parts on threads, with the same result, to the last bit,
//! for any number of parts.
//!
//! A pass is defined by the sums of one block and a merge. The samples are cut into blocks of
//! [`BLOCK_SAMPLES`] (the last one shorter); each block's sums are formed in order within the
//! block, and the blocks' sums are merged in block order, a left fold from block 0. A part is
//! a run of whole blocks: the parts form their blocks' sums (one part on this thread, the
//! others on their own threads in a native build; wasm has one thread and one part), and the
//! merge waits for all of them. Which additions are grouped together depends only on the
//! blocks' indices, never on the parts, so 1, 2, 3 or 7 parts give the same bits; only how
//! long the pass takes changes.
//!
//! A scheduler outside the process (the page's Web Workers) can run the same pass: cut the
//! samples with [`Blocks::new`], give each worker a run of blocks ([`Blocks::parts`]), let it
//! form their sums ([`Blocks::sums`]), and merge all the blocks' sums in block order
//! ([`merge_in_order`]); the bits are those of [`fold_blocks`] in this process.
//!
//! Counting passes (a median's bisection) and maps (a value per sample) are independent of the
//! order anyway; they are run in the same parts, so that one scheduler serves every pass.

use std::ops::Range;

/// The samples of one block. Each block's sums are formed in order within it, and the blocks
/// are merged in order, so the grouping of additions depends only on this constant (and the
/// samples), never on the number of parts.
///
/// A multiple of 8, so that lanes of 2, 4 or 8 samples (SSE2 and simd128, AVX2, AVX-512) see
/// the same samples at the same lane in a block wherever the block is run. 8192 samples of
/// three `f64` are 192 KiB, within a core's L2 cache; a block's sums take hundreds of
/// operations to merge (a 10×10 translation of the quadratic moments: ~2·10³) beside the
/// block's own 8192 × 10–60, so the merges cost well under 1 % of a pass; and 10⁶ samples
/// make 123 blocks, so that [`MAX_PARTS`] parts share them to within one block (< 1 % of
/// a part's work at 10⁶ samples).
pub const BLOCK_SAMPLES: usize = 8192;

/// A part has at least this many samples: a pass of fewer than twice as many is one part on
/// one thread, as a thread's start (tens of microseconds) would cost more than it saves.
/// (Passes from 200 000 samples on are split, as the two halves were.)
pub const PARALLEL_MIN_SAMPLES: usize = 100_000;

/// The most parts a pass is run in, whatever the number of cores: beyond it a pass over 10⁶
/// samples (a few milliseconds) is bound by memory, not by the cores.
pub const MAX_PARTS: usize = 8;

/// How a pass's `len` samples are cut into blocks, of [`BLOCK_SAMPLES`] each (the last one
/// shorter). There is always at least one block (empty for no samples), so that a pass always
/// has one block's sums to begin the merge with.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Blocks {
    /// Samples in the pass.
    len: usize,
    /// Samples in each block but the last.
    size: usize,
}

impl Blocks {
    /// The blocks of a pass over `len` samples.
    #[must_use]
    pub fn new(len: usize) -> Self {
        Self {
            len,
            size: BLOCK_SAMPLES,
        }
    }

    /// The blocks a pass of this process uses (a test may ask for shorter ones).
    fn of_pass(len: usize) -> Self {
        #[cfg(test)]
        if let Some(f) = FORCED.with(std::cell::Cell::get) {
            assert!(
                f.block_samples > 0 && f.block_samples % 8 == 0,
                "a test's blocks are a positive multiple of 8 samples"
            );
            return Self {
                len,
                size: f.block_samples,
            };
        }
        Self::new(len)
    }

    /// How many blocks there are: at least one.
    #[must_use]
    pub fn count(&self) -> usize {
        self.len.div_ceil(self.size).max(1)
    }

    /// The indices of the samples of block `block` (empty past the last sample).
    #[must_use]
    pub fn samples(&self, block: usize) -> Range<usize> {
        let start = block.saturating_mul(self.size).min(self.len);
        start..start.saturating_add(self.size).min(self.len)
    }

    /// The samples of a run of blocks.
    #[must_use]
    pub fn samples_of(&self, blocks: &Range<usize>) -> Range<usize> {
        self.samples(blocks.start).start..self.samples(blocks.end).start
    }

    /// The blocks cut into `parts` runs of whole blocks, in order, as even as they can be
    /// (their lengths differ by one block at most); fewer when there are fewer blocks, at least
    /// one.
    #[must_use]
    pub fn parts(&self, parts: usize) -> Vec<Range<usize>> {
        let blocks = self.count();
        let parts = parts.clamp(1, blocks);
        let (each, more) = (blocks / parts, blocks % parts);
        let mut start = 0;
        (0..parts)
            .map(|p| {
                let end = start + each + usize::from(p < more);
                let run = start..end;
                start = end;
                run
            })
            .collect()
    }

    /// `block(samples, first)` of each block of the run `blocks`, in order: `samples` the
    /// block's items of `items` (the pass's whole items, `len` of them), `first` the index of
    /// its first item in `items`. These are one part's sums, to be merged with the other parts'
    /// in block order by [`merge_in_order`].
    ///
    /// # Panics
    /// When `items` is not the pass's (its length is not the one the blocks were cut for).
    pub fn sums<S, T>(
        &self,
        items: &[S],
        blocks: Range<usize>,
        block: impl Fn(&[S], usize) -> T,
    ) -> Vec<T> {
        assert_eq!(
            items.len(),
            self.len,
            "the items of a block pass are those the blocks were cut for"
        );
        blocks
            .map(|b| {
                let at = self.samples(b);
                let first = at.start;
                block(&items[at], first)
            })
            .collect()
    }
}

/// The blocks' sums merged in block order (`sums` from block 0 on): `merge(earlier, later)`
/// as a left fold, `((s₀ ⊕ s₁) ⊕ s₂) ⊕ …`; `None` for no sums.
pub fn merge_in_order<T>(
    sums: impl IntoIterator<Item = T>,
    merge: impl FnMut(T, T) -> T,
) -> Option<T> {
    let mut sums = sums.into_iter();
    let first = sums.next()?;
    Some(sums.fold(first, merge))
}

/// How many parts a pass over `len` samples is run in, in this process: one per core
/// (`available_parallelism`), at most [`MAX_PARTS`], and never more than one per
/// [`PARALLEL_MIN_SAMPLES`]; one in wasm (one thread).
#[must_use]
pub fn part_count(len: usize) -> usize {
    #[cfg(test)]
    if let Some(f) = FORCED.with(std::cell::Cell::get) {
        return f.parts.max(1);
    }
    #[cfg(not(target_arch = "wasm32"))]
    {
        (len / PARALLEL_MIN_SAMPLES)
            .min(cores())
            .clamp(1, MAX_PARTS)
    }
    #[cfg(target_arch = "wasm32")]
    {
        let _ = len;
        1
    }
}

/// The cores this process may use, asked once (the question reads the cgroup's files).
#[cfg(not(target_arch = "wasm32"))]
fn cores() -> usize {
    static CORES: std::sync::OnceLock<usize> = std::sync::OnceLock::new();
    *CORES.get_or_init(|| std::thread::available_parallelism().map_or(1, usize::from))
}

/// The pass over `items` defined by `block` (one block's sums, as in [`Blocks::sums`]) and
/// `merge` (two neighbouring runs' sums, the earlier first), in [`part_count`] parts: the same
/// bits for any number of parts.
pub fn fold_blocks<S: Sync, T: Send>(
    items: &[S],
    block: impl Fn(&[S], usize) -> T + Sync,
    merge: impl FnMut(T, T) -> T,
) -> T {
    let blocks = Blocks::of_pass(items.len());
    let parts = blocks.parts(part_count(items.len()));
    let block = &block;
    let sums = on_threads(
        parts
            .into_iter()
            .map(|run| move || blocks.sums(items, run, block))
            .collect(),
    );
    merge_in_order(sums.into_iter().flatten(), merge)
        .expect("a pass has at least one block (an empty one for no samples)")
}

/// `f` of each item into its place in a new vector, in the parts of [`fold_blocks`]: the same
/// values as `items.iter().map(f).collect()`.
pub fn map_in_parts<S: Sync, T: Send + Copy + Default>(
    items: &[S],
    f: impl Fn(&S) -> T + Sync,
) -> Vec<T> {
    let blocks = Blocks::of_pass(items.len());
    let parts = blocks.parts(part_count(items.len()));
    let mut out = vec![T::default(); items.len()];
    let f = &f;
    let mut rest: &mut [T] = &mut out;
    let mut jobs = Vec::with_capacity(parts.len());
    for run in &parts {
        let at = blocks.samples_of(run);
        let (mine, later) = std::mem::take(&mut rest).split_at_mut(at.len());
        rest = later;
        let from = &items[at];
        jobs.push(move || {
            for (o, x) in mine.iter_mut().zip(from) {
                *o = f(x);
            }
        });
    }
    on_threads(jobs);
    out
}

/// Each job's result, in order: the first job on this thread, each other on a thread of its
/// own (native builds); a job whose thread the system refuses, and every job in wasm (one
/// thread), on this thread after the first. A panic in another thread goes on here.
fn on_threads<R: Send>(jobs: Vec<impl FnOnce() -> R + Send>) -> Vec<R> {
    #[cfg(not(target_arch = "wasm32"))]
    if jobs.len() > 1 {
        return std::thread::scope(|scope| {
            let mut jobs = jobs.into_iter();
            let first = jobs.next();
            // Each other job with its thread, or (refused) still to run here.
            let others: Vec<_> = jobs
                .map(|job| {
                    // The job, taken by its thread, or by this one when there is none.
                    let job = std::sync::Arc::new(std::sync::Mutex::new(Some(job)));
                    let theirs = std::sync::Arc::clone(&job);
                    let thread = std::thread::Builder::new()
                        .name("fluxcal-part".into())
                        .spawn_scoped(scope, move || take(&theirs).map(|job| job()));
                    (job, thread)
                })
                .collect();
            let mut out = Vec::with_capacity(others.len() + 1);
            out.extend(first.map(|job| job()));
            for (job, thread) in others {
                let done = match thread {
                    Ok(h) => h.join().unwrap_or_else(|p| std::panic::resume_unwind(p)),
                    Err(_) => None,
                };
                // (the job is still there when its thread was refused)
                let r = done
                    .or_else(|| take(&job).map(|job| job()))
                    .expect("each job runs once, on one of the threads");
                out.push(r);
            }
            out
        });
    }
    jobs.into_iter().map(|job| job()).collect()
}

/// The job in `slot`, taken once.
#[cfg(not(target_arch = "wasm32"))]
fn take<J>(slot: &std::sync::Mutex<Option<J>>) -> Option<J> {
    slot.lock().ok().and_then(|mut j| j.take())
}

/// `first()` on this thread and `second()` on another, both results; on a system that refuses
/// a thread (and in wasm, which has one), `second()` after `first()` on this one. A panic in
/// the other thread is a bug: it goes on as one here. (The table reader's two halves.)
pub(crate) fn on_two_threads<A, B: Send>(
    first: impl FnOnce() -> A,
    second: impl FnOnce() -> B + Send,
) -> (A, B) {
    #[cfg(not(target_arch = "wasm32"))]
    {
        // The second job, taken by the other thread, or by this one when there is none.
        let job = std::sync::Mutex::new(Some(second));
        let run = || take(&job).map(|second| second());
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

/// A test's cut of every pass on its thread, whatever the pass's length.
#[cfg(test)]
#[derive(Clone, Copy, Debug)]
pub(crate) struct Forced {
    /// Parts each pass is run in (fewer when there are fewer blocks).
    pub parts: usize,
    /// Samples in a block: a multiple of 8.
    pub block_samples: usize,
}

#[cfg(test)]
thread_local! {
    /// Set by a test to cut the passes of its thread as it says (`None`: as in the product).
    pub(crate) static FORCED: std::cell::Cell<Option<Forced>> = const { std::cell::Cell::new(None) };
}

/// Cut this thread's passes into blocks of `block_samples` and run them in `parts` parts
/// (`None`: as in the product).
#[cfg(test)]
pub(crate) fn force_parts(parts: Option<usize>, block_samples: usize) {
    FORCED.with(|c| {
        c.set(parts.map(|parts| Forced {
            parts,
            block_samples,
        }));
    });
}

/// `f()` with this thread's passes cut into blocks of `block_samples` and run in `parts`
/// parts (then as before, also when `f` panics).
#[cfg(test)]
pub(crate) fn with_parts<R>(parts: usize, block_samples: usize, f: impl FnOnce() -> R) -> R {
    struct Restore(Option<Forced>);
    impl Drop for Restore {
        fn drop(&mut self) {
            FORCED.with(|c| c.set(self.0));
        }
    }
    let _restore = Restore(FORCED.with(|c| {
        c.replace(Some(Forced {
            parts,
            block_samples,
        }))
    }));
    f()
}

/// The part counts the tests compare: one, two, an odd count and a count that leaves parts of
/// unequal lengths.
#[cfg(test)]
pub(crate) const TEST_PART_COUNTS: [usize; 4] = [1, 2, 3, 7];

/// `run()` with its passes in each of [`TEST_PART_COUNTS`] parts of blocks of `block_samples`:
/// asserts that the results are the same to the last bit and gives the first. They are
/// compared as printed by `{:?}`, which prints an `f64` in the shortest digits that read back
/// to its bits (so equal prints are equal bits, a NaN's payload aside), and a struct field by
/// field.
#[cfg(test)]
pub(crate) fn same_in_any_parts<R: std::fmt::Debug>(
    block_samples: usize,
    run: impl Fn() -> R,
) -> R {
    let mut results = TEST_PART_COUNTS
        .iter()
        .map(|&parts| (parts, with_parts(parts, block_samples, &run)));
    let (_, first) = results.next().expect("there are part counts to compare");
    let printed = format!("{first:?}");
    for (parts, r) in results {
        assert!(
            format!("{r:?}") == printed,
            "{parts} parts give other bits than 1:\n{r:?}\nagainst\n{printed}"
        );
    }
    first
}

#[cfg(test)]
mod tests;
