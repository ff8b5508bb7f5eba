//! Summary statistics of a residual series: the figures every fit reports.

use serde::{Deserialize, Serialize};

/// The spread of one quantity (|B| or Bz) over the samples of a fit.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Spread {
    /// Population standard deviation (divided by N, as the paper's eq. 3), nT.
    pub std_nt: f64,
    /// Peak-to-peak range (maximum minus minimum), nT.
    pub ptp_nt: f64,
}

impl Spread {
    /// The spread of `values`; zero for an empty series.
    #[must_use]
    pub fn of(values: &[f64]) -> Spread {
        Spread {
            std_nt: variance(values).sqrt(),
            ptp_nt: peak_to_peak(values),
        }
    }
    /// The spread of a series given as an iterator, in one pass without storing it
    /// (`SpreadSums`).
    #[must_use]
    pub fn of_iter<I: Iterator<Item = f64>>(values: I) -> Spread {
        let mut sums = SpreadSums::default();
        values.for_each(|v| sums.push(v));
        sums.spread()
    }
}

/// The running sums of one series' spread, a value at a time.
///
/// Blocks of [`SPREAD_BLOCK`] values are summed about their first value (no division per
/// value, unlike Welford's update, whose division chains the values one after another) and
/// merged by Chan et al.'s pairwise update. As the shift is one of the block's values,
/// `(shift − mean)² ≤ M2` of the block, so `Σ(v − shift)² ≤ (m + 1)·M2` and the cancellation in
/// `Σ(v − shift)² − (Σ(v − shift))²/m` costs at most about `SPREAD_BLOCK²` ulps of M2 (when the
/// shift is an outlier), whatever the level of the values: far below the spreads reported.
#[derive(Clone, Copy, Debug)]
pub(crate) struct SpreadSums {
    count: usize,
    mean: f64,
    m2: f64,
    lo: f64,
    hi: f64,
    /// The open block: its shift, count, Σ(v − shift), Σ(v − shift)².
    shift: f64,
    block: usize,
    s1: f64,
    s2: f64,
}

impl Default for SpreadSums {
    fn default() -> Self {
        Self {
            count: 0,
            mean: 0.0,
            m2: 0.0,
            lo: f64::INFINITY,
            hi: f64::NEG_INFINITY,
            shift: 0.0,
            block: 0,
            s1: 0.0,
            s2: 0.0,
        }
    }
}

impl SpreadSums {
    #[inline]
    pub(crate) fn push(&mut self, v: f64) {
        if self.block == 0 {
            self.shift = v;
        }
        let d = v - self.shift;
        self.s1 += d;
        self.s2 += d * d;
        self.lo = self.lo.min(v);
        self.hi = self.hi.max(v);
        self.block += 1;
        if self.block == SPREAD_BLOCK {
            self.close_block();
        }
    }

    fn close_block(&mut self) {
        if self.block == 0 {
            return;
        }
        let mb = self.block as f64;
        let block_mean = self.shift + self.s1 / mb;
        // Below zero only by rounding; a NaN (from an infinite value) is kept, so that the
        // spread comes out as it does wherever the value falls.
        let q = self.s2 - self.s1 * self.s1 / mb;
        let block_m2 = if q < 0.0 { 0.0 } else { q };
        let total = (self.count + self.block) as f64;
        let delta = block_mean - self.mean;
        self.mean += delta * mb / total;
        self.m2 += block_m2 + delta * delta * self.count as f64 * mb / total;
        self.count += self.block;
        (self.block, self.s1, self.s2) = (0, 0.0, 0.0);
    }

    /// The mean and the spread (population standard deviation, peak to peak) so far; zero for
    /// no values.
    pub(crate) fn mean_and_spread(mut self) -> (f64, Spread) {
        self.close_block();
        if self.count == 0 {
            return (
                0.0,
                Spread {
                    std_nt: 0.0,
                    ptp_nt: 0.0,
                },
            );
        }
        (
            self.mean,
            Spread {
                std_nt: (self.m2 / self.count as f64).max(0.0).sqrt(),
                ptp_nt: self.hi - self.lo,
            },
        )
    }

    /// These sums and those of values after them (Chan et al.'s update): what one pass over
    /// both would give, to rounding.
    pub(crate) fn then(mut self, mut later: SpreadSums) -> SpreadSums {
        self.close_block();
        later.close_block();
        if later.count == 0 {
            return self;
        }
        if self.count == 0 {
            return later;
        }
        let (na, nb) = (self.count as f64, later.count as f64);
        let n = na + nb;
        let delta = later.mean - self.mean;
        self.mean += delta * nb / n;
        self.m2 += later.m2 + delta * delta * na * nb / n;
        self.count += later.count;
        self.lo = self.lo.min(later.lo);
        self.hi = self.hi.max(later.hi);
        self
    }

    /// The sums of `f` of each item whose index `keep` accepts: each block's in order, merged
    /// in block order (the same bits in any number of parts, [`crate::parallel`]).
    pub(crate) fn of_items_where<T: Sync, const K: usize>(
        items: &[T],
        keep: impl Fn(usize) -> bool + Sync,
        f: impl Fn(&T) -> [f64; K] + Sync,
    ) -> [SpreadSums; K] {
        let each = |part: &[T], offset: usize| {
            let mut sums = [SpreadSums::default(); K];
            for (i, item) in part.iter().enumerate() {
                if !keep(offset + i) {
                    continue;
                }
                for (s, v) in sums.iter_mut().zip(f(item)) {
                    s.push(v);
                }
            }
            sums
        };
        crate::parallel::fold_blocks(items, each, |mut earlier, later| {
            for (o, b) in earlier.iter_mut().zip(later) {
                *o = o.then(b);
            }
            earlier
        })
    }

    /// The count, the mean and the sum of squared deviations from it.
    pub(crate) fn count_mean_m2(mut self) -> (usize, f64, f64) {
        self.close_block();
        (self.count, self.mean, self.m2)
    }

    /// [`SpreadSums::mean_and_spread`]'s spread.
    pub(crate) fn spread(self) -> Spread {
        self.mean_and_spread().1
    }
}

/// The smallest and largest `f(item)` of the items `left_out` does not mark (every item for
/// `None`; NaN values are passed over): (∞, −∞) for none. One pass, in parts on long runs.
pub(crate) fn range_where<T: Sync>(
    items: &[T],
    left_out: Option<&[bool]>,
    f: impl Fn(&T) -> f64 + Sync,
) -> (f64, f64) {
    let each = |part: &[T], offset: usize| {
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        let mut take = |v: f64| {
            // (comparisons, not `min`: no NaN handling per value; NaN compares false)
            if v < lo {
                lo = v;
            }
            if v > hi {
                hi = v;
            }
        };
        match left_out {
            None => part.iter().for_each(|x| take(f(x))),
            Some(m) => part
                .iter()
                .zip(&m[offset..offset + part.len()])
                .filter(|(_, &out)| !out)
                .for_each(|(x, _)| take(f(x))),
        }
        (lo, hi)
    };
    crate::parallel::fold_blocks(items, each, |(lo1, hi1), (lo2, hi2)| {
        (lo1.min(lo2), hi1.max(hi2))
    })
}

/// How many values [`Spread::of_iter`] sums about one shift.
const SPREAD_BLOCK: usize = 1024;

/// Arithmetic mean; zero for an empty series.
#[must_use]
pub fn mean(values: &[f64]) -> f64 {
    if values.is_empty() {
        return 0.0;
    }
    values.iter().sum::<f64>() / values.len() as f64
}

/// Population variance (divided by N), the objective of the paper's eq. 3.
#[must_use]
pub fn variance(values: &[f64]) -> f64 {
    if values.is_empty() {
        return 0.0;
    }
    let m = mean(values);
    values.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / values.len() as f64
}

/// Maximum minus minimum; zero for an empty series.
#[must_use]
pub fn peak_to_peak(values: &[f64]) -> f64 {
    let (lo, hi) = values
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        });
    if values.is_empty() {
        0.0
    } else {
        hi - lo
    }
}

/// Root mean square; zero for an empty series.
#[must_use]
pub fn rms(values: &[f64]) -> f64 {
    if values.is_empty() {
        return 0.0;
    }
    (values.iter().map(|v| v * v).sum::<f64>() / values.len() as f64).sqrt()
}

/// The sample standard deviation (divided by N − 1), used for Monte Carlo spreads.
#[must_use]
pub fn sample_std(values: &[f64]) -> f64 {
    if values.len() < 2 {
        return 0.0;
    }
    let n = values.len() as f64;
    (variance(values) * n / (n - 1.0)).sqrt()
}

/// Pearson's correlation of two series of equal length; `None` when either is constant or
/// there are fewer than 3 pairs.
#[must_use]
pub fn correlation(a: &[f64], b: &[f64]) -> Option<f64> {
    if a.len() != b.len() || a.len() < 3 {
        return None;
    }
    let (ma, mb) = (mean(a), mean(b));
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        let (dx, dy) = (x - ma, y - mb);
        sab += dx * dy;
        saa += dx * dx;
        sbb += dy * dy;
    }
    (saa > 0.0 && sbb > 0.0).then(|| sab / (saa * sbb).sqrt())
}

/// A straight-line trend of a series against time: what drift it shows.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Trend {
    /// Slope, nT per second.
    pub rate_nt_per_s: f64,
    /// Its 1σ standard error, nT per second.
    pub rate_std_err_nt_per_s: f64,
    /// The change over the series' span (slope × span), nT.
    pub change_nt: f64,
    /// Its 1σ standard error, nT.
    pub change_std_err_nt: f64,
    /// The span of the times, s.
    pub span_s: f64,
}

/// The least-squares line through (t, v) pairs; `None` for fewer than 3 points or one time.
#[must_use]
pub fn trend(points: &[(f64, f64)]) -> Option<Trend> {
    let n = points.len();
    if n < 3 {
        return None;
    }
    let nf = n as f64;
    let tm = points.iter().map(|p| p.0).sum::<f64>() / nf;
    let vm = points.iter().map(|p| p.1).sum::<f64>() / nf;
    let (mut stt, mut stv) = (0.0, 0.0);
    for &(t, v) in points {
        stt += (t - tm) * (t - tm);
        stv += (t - tm) * (v - vm);
    }
    if stt <= 0.0 {
        return None;
    }
    let b = stv / stt;
    let ssr: f64 = points
        .iter()
        .map(|&(t, v)| (v - vm - b * (t - tm)).powi(2))
        .sum();
    let s2 = ssr / (nf - 2.0);
    let se = (s2 / stt).sqrt();
    let (lo, hi) = points
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, c), p| {
            (a.min(p.0), c.max(p.0))
        });
    let span = hi - lo;
    Some(Trend {
        rate_nt_per_s: b,
        rate_std_err_nt_per_s: se,
        change_nt: b * span,
        change_std_err_nt: se * span,
        span_s: span,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_range_of_the_kept_items_in_blocks_is_that_of_one_pass() {
        let values: Vec<f64> = (0..1000)
            .map(|i| ((i * 7919) % 1000) as f64 - 500.0)
            .chain([f64::NAN])
            .collect();
        // the extremes left out, in two blocks
        let low = values.iter().position(|&v| v == -500.0).unwrap();
        let high = values.iter().position(|&v| v == 499.0).unwrap();
        let mut mask = vec![false; values.len()];
        (mask[low], mask[high]) = (true, true);
        for split in [None, Some(2), Some(7)] {
            crate::parallel::force_parts(split, 8);
            let all = range_where(&values, None, |&v| v);
            let kept = range_where(&values, Some(&mask), |&v| v);
            let none = range_where(&values, Some(&vec![true; values.len()]), |&v| v);
            crate::parallel::force_parts(None, 0);
            assert_eq!(all, (-500.0, 499.0), "split {split:?}");
            assert_eq!(kept, (-499.0, 498.0), "split {split:?}");
            assert_eq!(none, (f64::INFINITY, f64::NEG_INFINITY), "split {split:?}");
        }
    }

    /// The spreads' sums (blocks of SPREAD_BLOCK values about a shift, merged by Chan's
    /// update) and the ranges, in blocks of 64 items, have the same bits in 1, 2, 3 or 7 parts.
    #[test]
    fn the_spread_sums_have_the_same_bits_in_any_number_of_parts() {
        let items: Vec<f64> = (0..5001)
            .map(|i| {
                let f = f64::from(i);
                48_000.0 + 2.0 * (f * 0.37).sin() + if i % 613 == 5 { 1e7 } else { 0.0 }
            })
            .collect();
        let mask: Vec<bool> = (0..items.len()).map(|i| i % 9 == 4).collect();
        crate::parallel::same_in_any_parts(64, || {
            SpreadSums::of_items_where(&items, |i| !mask[i], |&x| [x, x * x, (x - 48_000.0).abs()])
        });
        crate::parallel::same_in_any_parts(64, || {
            SpreadSums::of_items_where(&items, |_| true, |&x| [x]).map(SpreadSums::mean_and_spread)
        });
        crate::parallel::same_in_any_parts(64, || range_where(&items, Some(&mask), |&x| -x));
    }

    #[test]
    fn spread_of_a_known_series() {
        let s = Spread::of(&[1.0, 2.0, 3.0, 4.0]);
        assert!((s.std_nt - 1.25f64.sqrt()).abs() < 1e-15);
        assert_eq!(s.ptp_nt, 3.0);
        assert_eq!(Spread::of(&[]).ptp_nt, 0.0);
        let t = Spread::of_iter([1.0, 2.0, 3.0, 4.0].into_iter());
        assert!((t.std_nt - s.std_nt).abs() < 1e-15 && t.ptp_nt == s.ptp_nt);
        assert!((sample_std(&[1.0, 2.0, 3.0, 4.0]) - (5.0f64 / 3.0).sqrt()).abs() < 1e-15);
        assert!((rms(&[3.0, 4.0]) - 12.5f64.sqrt()).abs() < 1e-15);
    }

    /// The blocked one-pass spread equals the two-pass one, across block edges, on a high level
    /// with a small spread (|B| ≈ 48000 nT ± 2 nT) and with a spike as a block's first value.
    #[test]
    fn the_one_pass_spread_equals_the_two_pass_one() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        for n in [1, 2, 3, 1023, 1024, 1025, 2049, 300_001] {
            for spike in [false, true] {
                let v: Vec<f64> = (0..n)
                    .map(|i| {
                        if spike && i % SPREAD_BLOCK == 0 && i > 0 {
                            1e9
                        } else {
                            48_000.0 + 2.0 * (rng.random::<f64>() - 0.5)
                        }
                    })
                    .collect();
                let (a, b) = (Spread::of(&v), Spread::of_iter(v.iter().copied()));
                // and in blocks in three parts on threads, merged
                crate::parallel::force_parts(Some(3), 1024);
                let [blocks] = SpreadSums::of_items_where(&v, |_| true, |&x| [x]);
                crate::parallel::force_parts(None, 0);
                let (mean_h, c) = blocks.mean_and_spread();
                for (what, s) in [("one pass", b), ("blocks", c)] {
                    assert!(
                        (a.std_nt - s.std_nt).abs() <= 1e-9 * a.std_nt.max(1e-300),
                        "n {n} spike {spike}, {what}: {} vs {}",
                        a.std_nt,
                        s.std_nt
                    );
                    assert_eq!(a.ptp_nt, s.ptp_nt, "n {n} spike {spike}, {what}");
                }
                let mean = v.iter().sum::<f64>() / n as f64;
                assert!(
                    (mean_h - mean).abs() <= 1e-9 * mean.abs(),
                    "n {n}: mean {mean_h}"
                );
            }
        }
        // An infinite value gives the same spread wherever it falls.
        let mut late = vec![0.0; SPREAD_BLOCK];
        late.extend([0.0, f64::INFINITY]);
        let (a, b) = (
            Spread::of_iter(late.into_iter()),
            Spread::of_iter([1.0, f64::INFINITY].into_iter()),
        );
        assert_eq!(a.std_nt, b.std_nt);
    }
}
