//! Robust fitting by a trimmed refit (a MAD rule), on by default: spikes, zeros and serial
//! glitches are left out so that they do not move the result, and each one is listed.
//!
//! Round 0 screens the raw scalar (|B| or Bz) about its median: a sample further than
//! [`RobustOptions::screen_sigmas`] robust spreads (1.4826 × the median absolute deviation)
//! is left out of the first fit (a zeroed sample has |B| = 0). On long runs that median and
//! spread are those of a sample of `SELECTION_SAMPLE` values spread over the run (within
//! about 1 % of the whole run's: the screen is loose, and only decides where the first fit
//! starts, as every later round judges every sample afresh). Every later round fits the
//! kept samples, computes every sample's residual, and leaves out those beyond
//! [`RobustOptions::threshold_sigmas`] robust spreads of the kept residuals, until the set
//! stops changing. On clean Gaussian data nothing is left out (at 5σ, fewer than one sample in
//! a million), so the result is the plain least-squares fit, with its standard errors.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::error::FitError;

/// Settings of the robust trimmed refit; every threshold has a documented default.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, rename_all = "camelCase", deny_unknown_fields)]
pub struct RobustOptions {
    /// Leave out outliers; default true (`--robust off` turns it off).
    pub enabled: bool,
    /// A residual beyond this many robust spreads makes a sample an outlier; default 5.
    pub threshold_sigmas: f64,
    /// Round 0: a raw |B| (or Bz) beyond this many robust spreads of its median is left out of
    /// the first fit; default 10 (looser: the raw spread holds the calibration's own errors).
    pub screen_sigmas: f64,
    /// The robust spread is taken as at least this share of the field's size, the median raw
    /// |B| (noise-free data would otherwise make every rounding error an outlier); default
    /// 2e-7, 0.01 nT in a 50 000 nT field. Relative, so that a file read in gauss or in nT
    /// leaves out the same samples.
    pub min_spread_ratio: f64,
    /// Rounds of refitting at most; default 5.
    pub max_rounds: usize,
    /// More outliers than this share of the samples means the data are not one sensor in one
    /// field: trimming stops, all samples are fitted, and a warning says so; default 0.25.
    pub max_outlier_share: f64,
}

impl Default for RobustOptions {
    fn default() -> Self {
        Self {
            enabled: true,
            threshold_sigmas: 5.0,
            screen_sigmas: 10.0,
            min_spread_ratio: 2e-7,
            max_rounds: 5,
            max_outlier_share: 0.25,
        }
    }
}

impl RobustOptions {
    pub(crate) fn check(&self) -> Result<(), FitError> {
        let ok = self.threshold_sigmas > 0.0
            && self.screen_sigmas > 0.0
            && self.min_spread_ratio > 0.0
            && (0.0..1.0).contains(&self.max_outlier_share)
            && self.max_rounds > 0;
        if ok {
            Ok(())
        } else {
            Err(FitError::BadOption(
                "robust: the thresholds and the minimum spread must be positive, maxRounds at least 1 and maxOutlierShare in [0, 1)".into(),
            ))
        }
    }
}

/// A sample the robust fit left out.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Outlier {
    /// 1-based number of the sample among the step's samples.
    pub sample: usize,
    /// The 1-based line of the input file, when known.
    #[serde(default)]
    pub line: Option<usize>,
    /// Its residual against the fit of the kept samples, nT.
    pub residual_nt: f64,
}

/// What the trimmed refit gives: the fit of the kept samples and what it left out.
pub(crate) struct Trimmed<F> {
    pub fit: F,
    pub outliers: Vec<Outlier>,
    /// The robust spread of the kept residuals, nT.
    pub spread_nt: f64,
    /// Doubts, in words.
    pub warnings: Vec<String>,
}

/// From this many values on, a median is found by [`Values::select_sampled`]; below it, by one
/// `select_nth_unstable` over a copy.
const SAMPLED_SELECTION_MIN: usize = 16_384;
/// How many values [`Values::select_sampled`]'s sample holds.
const SELECTION_SAMPLE: usize = 8_192;
/// How far, in ranks of the sorted sample, the bounds lie on either side of the median's rank:
/// about six standard deviations of that rank (√m / 2 = 45 for m = 8192), so that the median
/// falls outside them about once in 10⁹ draws, and the values between them are ~6.6 % of all
/// (2 × 272 / 8192).
const SELECTION_MARGIN: usize = 272;

/// The values a median is taken of: `values[i]` mapped, for every `i` not left out, when
/// `values[i]` is finite.
struct Values<'a, M> {
    values: &'a [f64],
    left_out: Option<&'a [bool]>,
    map: M,
}

impl<M: Fn(f64) -> f64 + Sync> Values<'_, M> {
    fn at(&self, i: usize) -> Option<f64> {
        let x = self.values[i];
        if !x.is_finite() || self.left_out.is_some_and(|o| o[i]) {
            return None;
        }
        Some((self.map)(x))
    }

    fn all(&self) -> Vec<f64> {
        (0..self.values.len()).filter_map(|i| self.at(i)).collect()
    }

    /// The median of the values; 0 for none.
    fn median(&self) -> f64 {
        if self.values.len() >= SAMPLED_SELECTION_MIN {
            if let Some(m) = self.select_sampled() {
                return m;
            }
        }
        median(&mut self.all())
    }

    /// The median by one pass instead of a selection over all values: the median and the
    /// mean of the two middle values, exactly as `select_nth_unstable` gives them. A sample
    /// of [`SELECTION_SAMPLE`] values, spread over the whole run, is sorted; two of its
    /// quantiles bound the median's rank; one pass (in parts on threads on long runs) counts the
    /// values below the lower bound and keeps those between the bounds, and the median is
    /// selected among those. `None` when the median is not between the bounds (the caller
    /// selects over all values).
    fn select_sampled(&self) -> Option<f64> {
        let n = self.values.len();
        let mut sample: Vec<f64> = sample_indices(n).filter_map(|i| self.at(i)).collect();
        if sample.is_empty() {
            return None;
        }
        sample.sort_unstable_by(f64::total_cmp);
        let m = sample.len();
        let (lo, hi) = rank_bounds(&sample);
        // (values below lo, values counted, values in [lo, hi]), over the items of a block
        let pass = |items: &[f64], offset: usize| {
            // Copies, so that the bounds stay in registers while `inside` grows.
            let (lo, hi, map) = (lo, hi, &self.map);
            let (mut below, mut count) = (0usize, 0usize);
            // Room for twice the expected share (more is made as needed), never more than the
            // block's values (a sample of few finite values would ask for far more).
            let expected = items.len() as f64 * (2 * SELECTION_MARGIN) as f64 / m as f64;
            let mut inside = Vec::with_capacity(((2.0 * expected) as usize + 16).min(items.len()));
            let left_out = self.left_out.map(|o| &o[offset..offset + items.len()]);
            // Blocks of BLOCK values without a branch per value (a CPU cannot predict the
            // comparisons of values about the median): each value is written to the block's
            // buffer and kept by counting, and the kept ones are appended at once (no check of
            // the room per value).
            const BLOCK: usize = 64;
            let mut buffer = [0.0; BLOCK];
            for (b, values) in items.chunks(BLOCK).enumerate() {
                let out = left_out.map(|o| &o[b * BLOCK..b * BLOCK + values.len()]);
                let mut kept = 0;
                for (j, &x) in values.iter().enumerate() {
                    let counted = x.is_finite() & !out.is_some_and(|o| o[j]);
                    let y = map(x);
                    count += usize::from(counted);
                    below += usize::from(counted & (y < lo));
                    buffer[kept % BLOCK] = y;
                    kept += usize::from(counted & (y >= lo) & (y <= hi));
                }
                inside.extend_from_slice(&buffer[..kept]);
            }
            (below, count, inside)
        };
        // Counts and a set of values: the same in any order; merged in block order as every
        // pass is.
        let (below, count, mut inside) =
            crate::parallel::fold_blocks(self.values, pass, |(b1, c1, mut i1), (b2, c2, i2)| {
                i1.extend(i2);
                (b1 + b2, c1 + c2, i1)
            });
        middle_of(count, below, &mut inside)
    }
}

/// The median of `count` values of which `below` lie below `inside` (the rest above): the
/// middle value, or the mean of the two middle ones for an even count; `None` when they are
/// not in `inside`.
fn middle_of(count: usize, below: usize, inside: &mut [f64]) -> Option<f64> {
    // 0-based ranks of the middle values among the values counted.
    let upper = count / 2;
    let lower = if count % 2 == 1 {
        upper
    } else {
        upper.checked_sub(1)?
    };
    if lower < below || upper >= below + inside.len() {
        return None;
    }
    let k = upper - below;
    let (left, m, _) = inside.select_nth_unstable_by(k, f64::total_cmp);
    let m = *m;
    Some(if lower == upper {
        m
    } else {
        // rank `lower` is the largest of the values left of rank `upper` (k ≥ 1 here)
        0.5 * (m + left.iter().copied().fold(f64::NEG_INFINITY, f64::max))
    })
}

/// The bounds of a sorted sample's median rank, [`SELECTION_MARGIN`] ranks either side.
fn rank_bounds(sorted: &[f64]) -> (f64, f64) {
    let m = sorted.len();
    (
        sorted[(m / 2).saturating_sub(SELECTION_MARGIN)],
        sorted[(m / 2 + SELECTION_MARGIN).min(m - 1)],
    )
}

/// The indices of the sample of [`Values::select_sampled`] and of round 0's screen among `n`:
/// [`SELECTION_SAMPLE`] of a low-discrepancy sequence (the golden ratio's Weyl sequence),
/// spread over the run however its values are ordered, and the same from run to run.
fn sample_indices(n: usize) -> impl Iterator<Item = usize> {
    const GOLDEN: f64 = 0.618_033_988_749_894_9;
    (0..SELECTION_SAMPLE).map(move |j| ((j as f64 * GOLDEN).fract() * n as f64) as usize)
}

/// The median of `v` (reordered in place); 0 for none.
fn median(v: &mut [f64]) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    let mid = v.len() / 2;
    let (_, m, _) = v.select_nth_unstable_by(mid, f64::total_cmp);
    let m = *m;
    if v.len() % 2 == 1 {
        m
    } else {
        let below = v[..mid].iter().copied().fold(f64::NEG_INFINITY, f64::max);
        0.5 * (m + below)
    }
}

/// The median of the finite `values` (the mean of the two middle ones for an even count); 0
/// for none.
pub(crate) fn median_of(values: &[f64]) -> f64 {
    Values {
        values,
        left_out: None,
        map: |x: f64| x,
    }
    .median()
}

/// The median and the robust spread (1.4826 × MAD, the σ of Gaussian data) of the finite
/// `values`, except those `left_out` marks; no copy of the values is made on long runs.
fn median_and_spread_where(
    values: &[f64],
    left_out: Option<&[bool]>,
    min_spread: f64,
) -> (f64, f64) {
    /// The MAD of Gaussian data times this is its σ.
    const MAD_TO_SIGMA: f64 = 1.482_602_218_505_602;
    let med = Values {
        values,
        left_out,
        map: |x: f64| x,
    }
    .median();
    let mad = Values {
        values,
        left_out,
        map: move |x: f64| (x - med).abs(),
    }
    .median();
    (med, (MAD_TO_SIGMA * mad).max(min_spread))
}

/// The median and the robust spread (1.4826 × MAD, the σ of Gaussian data) of the finite
/// `values`.
pub(crate) fn median_and_spread(values: &[f64], min_spread: f64) -> (f64, f64) {
    median_and_spread_where(values, None, min_spread)
}

/// Whether sample `i` is fitted: `left_out` (a robust round's mask) does not mark it, or
/// there is no mask.
#[inline]
pub(crate) fn is_kept(left_out: Option<&[bool]>, i: usize) -> bool {
    left_out.is_none_or(|m| !m[i])
}

/// The items `left_out` does not mark (every item for `None`), in order.
pub(crate) fn kept_iter<'a, T>(
    items: &'a [T],
    left_out: Option<&'a [bool]>,
) -> impl Iterator<Item = &'a T> + 'a {
    items
        .iter()
        .enumerate()
        .filter(move |&(i, _)| is_kept(left_out, i))
        .map(|(_, x)| x)
}

/// The items `left_out` does not mark, in order (a copy).
pub(crate) fn kept<T: Copy>(items: &[T], left_out: &[bool]) -> Vec<T> {
    kept_iter(items, Some(left_out)).copied().collect()
}

/// Fit with outliers left out. `screen` is the raw scalar of round 0; `fit` fits the samples
/// that its mask does not mark (`mask[i]`: sample `i` is left out), or every sample for `None`
/// (nothing left out: the caller fits the samples as they are, with no copy); `residuals_of`
/// gives every sample's residual against a fit.
pub(crate) fn trimmed_fit<F>(
    samples: &[Vector3<f64>],
    options: &RobustOptions,
    screen: impl Fn(&Vector3<f64>) -> f64 + Sync,
    fit: impl Fn(Option<&[bool]>) -> Result<F, FitError>,
    residuals_of: impl Fn(&F) -> Result<Vec<f64>, FitError>,
) -> Result<Trimmed<F>, FitError> {
    options.check()?;
    let n = samples.len();
    let max_out = (options.max_outlier_share * n as f64).floor() as usize;
    // Round 0's median and spread: of every value on a short run, of a sample on a long one.
    let screened: Vec<f64> = if n >= SAMPLED_SELECTION_MIN {
        sample_indices(n).map(|i| screen(&samples[i])).collect()
    } else {
        samples.iter().map(&screen).collect()
    };
    // The field's size, which the spread's floor is relative to: the median raw |B| (of a
    // sample of them on a long run), whatever the unit the file was read in.
    let norms: Vec<f64> = if n >= SAMPLED_SELECTION_MIN {
        sample_indices(n).map(|i| samples[i].norm()).collect()
    } else {
        samples.iter().map(|s| s.norm()).collect()
    };
    let min_spread = options.min_spread_ratio * median_of(&norms).abs();
    let (med, spread) = median_and_spread(&screened, min_spread);
    let mut out: Vec<bool> = crate::parallel::map_in_parts(samples, |s| {
        let q = screen(s);
        !q.is_finite() || (q - med).abs() > options.screen_sigmas * spread
    });
    if out.iter().filter(|&&o| o).count() > max_out {
        out.iter_mut().for_each(|o| *o = false);
    }
    // The mask the fit is given: none when it marks nothing.
    fn mask(out: &[bool]) -> Option<&[bool]> {
        out.contains(&true).then_some(out)
    }
    let mut current = fit(mask(&out))?;
    let mut warnings = Vec::new();
    let mut residuals: Vec<f64>;
    let mut spread_nt;
    let mut rounds = 0;
    loop {
        residuals = residuals_of(&current)?;
        // The fit levels the kept residuals at zero: their spread about zero is the scale.
        let (_, s) = median_and_spread_where(&residuals, Some(&out), min_spread);
        spread_nt = s;
        let next: Vec<bool> = crate::parallel::map_in_parts(&residuals, |r| {
            !r.is_finite() || r.abs() > options.threshold_sigmas * spread_nt
        });
        let count = next.iter().filter(|&&o| o).count();
        if count > max_out {
            warnings.push(format!(
                "{count} of {n} samples lie more than {} robust spreads ({} nT) from the fit, more than {:.0} % of them: robust trimming was stopped and every sample fitted; the data may not be one sensor turned in one steady field",
                options.threshold_sigmas,
                crate::error::significant(spread_nt, 3),
                100.0 * options.max_outlier_share
            ));
            out.iter_mut().for_each(|o| *o = false);
            current = fit(None)?;
            residuals = residuals_of(&current)?;
            break;
        }
        rounds += 1;
        if next == out || rounds >= options.max_rounds {
            if next != out {
                warnings.push(format!(
                    "the outlier set still changed after {} rounds of robust refitting; the result may depend on borderline samples",
                    options.max_rounds
                ));
            }
            break;
        }
        out = next;
        current = fit(mask(&out))?;
    }
    let outliers: Vec<Outlier> = out
        .iter()
        .enumerate()
        .filter(|(_, &o)| o)
        .map(|(i, _)| Outlier {
            sample: i + 1,
            line: None,
            residual_nt: residuals[i],
        })
        .collect();
    Ok(Trimmed {
        fit: current,
        outliers,
        spread_nt,
        warnings,
    })
}

/// The sentence that says how many samples were left out.
pub(crate) fn outlier_sentence(
    outliers: &[Outlier],
    total: usize,
    spread_nt: f64,
    options: &RobustOptions,
) -> Option<String> {
    if outliers.is_empty() {
        return None;
    }
    /// How many of them the sentence names.
    const NAMED: usize = 5;
    let which: Vec<String> = outliers
        .iter()
        .take(NAMED)
        .map(|o| match o.line {
            Some(l) => format!("line {l}"),
            None => format!("sample {}", o.sample),
        })
        .collect();
    let more = if outliers.len() > NAMED { ", …" } else { "" };
    let (one, verb) = if outliers.len() == 1 {
        ("sample was", "it is")
    } else {
        ("samples were", "they are")
    };
    Some(format!(
        "{} of {total} {one} left out as outliers (residual beyond {} × the robust spread of {} nT: {}{more}); {verb} listed in outliers",
        outliers.len(),
        options.threshold_sigmas,
        crate::error::significant(spread_nt, 3),
        which.join(", ")
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The order statistics by sorting, for comparison.
    fn sorted_median(v: &[f64]) -> f64 {
        let mut s = v.to_vec();
        s.sort_by(f64::total_cmp);
        let n = s.len();
        if n % 2 == 1 {
            s[n / 2]
        } else {
            0.5 * (s[n / 2] + s[n / 2 - 1])
        }
    }

    /// The median and spread by sorting the finite values `left_out` does not mark.
    fn sorted_median_and_spread(v: &[f64], left_out: Option<&[bool]>) -> (f64, f64) {
        let kept: Vec<f64> = (0..v.len())
            .filter(|&i| v[i].is_finite() && !left_out.is_some_and(|o| o[i]))
            .map(|i| v[i])
            .collect();
        let m = if kept.is_empty() {
            0.0
        } else {
            sorted_median(&kept)
        };
        let dev: Vec<f64> = kept.iter().map(|x| (x - m).abs()).collect();
        let mad = if dev.is_empty() {
            0.0
        } else {
            sorted_median(&dev)
        };
        (m, mad * 1.482_602_218_505_602)
    }

    #[test]
    fn the_sampled_selection_equals_a_sort() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        for n in [
            1, 2, 3, 4095, 4096, 4097, 5000, 16_383, 16_384, 20_001, 100_000,
        ] {
            for shape in 0..4 {
                let v: Vec<f64> = (0..n)
                    .map(|i| match shape {
                        // Gaussian-like values
                        0 => rng.random::<f64>() + rng.random::<f64>() - 1.0,
                        // few distinct values (ties across bins and within them)
                        1 => f64::from(rng.random_range(0..7u8)),
                        // a tight cluster and a few huge spikes (one bin holds almost all)
                        2 if i % 997 == 0 => 1e12,
                        2 => 48_000.0 + 1e-6 * rng.random::<f64>(),
                        // all equal
                        _ => 5.0,
                    })
                    .collect();
                let (m, s) = median_and_spread(&v, 0.0);
                assert_eq!(m, sorted_median(&v), "median, n {n}, shape {shape}");
                let dev: Vec<f64> = v.iter().map(|x| (x - m).abs()).collect();
                let mad = sorted_median(&dev) * 1.482_602_218_505_602;
                assert_eq!(s, mad, "spread, n {n}, shape {shape}");
            }
        }
        // Values left out, every third and a run of them, and non-finite ones, at lengths
        // that take the sampled path, in one block and in blocks in 2, 3 and 7 parts.
        for split in [None, Some(2), Some(3), Some(7)] {
            crate::parallel::force_parts(split, 1024);
            for n in [16_384, 50_001, 50_002] {
                let v: Vec<f64> = (0..n)
                    .map(|i| match i % 101 {
                        0 => f64::NAN,
                        7 => f64::INFINITY,
                        _ => rng.random::<f64>() * 100.0,
                    })
                    .collect();
                let left_out: Vec<bool> = (0..n)
                    .map(|i| i % 3 == 0 || (1000..9000).contains(&i))
                    .collect();
                for mask in [None, Some(&left_out[..])] {
                    let values = Values {
                        values: &v,
                        left_out: mask,
                        map: |x: f64| x,
                    };
                    assert!(
                        values.select_sampled().is_some(),
                        "the sampled path should find it"
                    );
                    let got = median_and_spread_where(&v, mask, 0.0);
                    assert_eq!(
                        got,
                        sorted_median_and_spread(&v, mask),
                        "n {n}, mask {}, split {split:?}",
                        mask.is_some()
                    );
                }
            }
            crate::parallel::force_parts(None, 0);
        }
        // The sampled path's counts and kept values in blocks of 1024 (49 of them): the same
        // median and spread, to the bit, in 1, 2, 3 or 7 parts; and the masks of a robust fit.
        let v: Vec<f64> = (0..50_001).map(|_| rng.random::<f64>() * 100.0).collect();
        let mask: Vec<bool> = (0..v.len()).map(|i| i % 3 == 0).collect();
        for left_out in [None, Some(&mask[..])] {
            crate::parallel::same_in_any_parts(1024, || median_and_spread_where(&v, left_out, 0.0));
        }
        crate::parallel::same_in_any_parts(1024, || {
            crate::parallel::map_in_parts(&v, |&x| x > 50.0)
        });
        // A sample that misses the median (every sampled index holds a huge value): the
        // selection falls back to all values and is still exact.
        let n = 40_000;
        let mut v: Vec<f64> = (0..n).map(|_| rng.random::<f64>()).collect();
        for j in 0..SELECTION_SAMPLE {
            v[((j as f64 * 0.618_033_988_749_894_9).fract() * n as f64) as usize] = 1e9;
        }
        let values = Values {
            values: &v,
            left_out: None,
            map: |x: f64| x,
        };
        assert_eq!(
            values.select_sampled(),
            None,
            "the sample should miss the median"
        );
        assert_eq!(
            median_and_spread(&v, 0.0),
            sorted_median_and_spread(&v, None)
        );
        // Non-finite values are not counted.
        let (m, _) = median_and_spread(&[f64::NAN, 1.0, f64::INFINITY, 3.0, 2.0], 0.0);
        assert_eq!(m, 2.0);
        assert_eq!(median_and_spread(&[], 0.5), (0.0, 0.5));
    }

    #[test]
    fn median_and_spread_of_known_values() {
        let (m, s) = median_and_spread(&[1.0, 2.0, 3.0, 4.0, 100.0], 0.0);
        assert_eq!(m, 3.0);
        assert!((s - 1.482_602_218_505_602).abs() < 1e-12);
        let (m, _) = median_and_spread(&[4.0, 1.0, 3.0, 2.0], 0.0);
        assert_eq!(m, 2.5);
    }
}
