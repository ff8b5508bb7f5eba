//! Robust fitting by a trimmed refit (a MAD rule), on by default: spikes, zeros and serial
//! glitches are left out so that they do not move the result, and each one is listed.
//!
//! Round 0 screens the raw scalar (|B| or Bz) about its median: a sample further than
//! [`RobustOptions::screen_sigmas`] robust spreads (1.4826 × the median absolute deviation)
//! is left out of the first fit (a zeroed sample has |B| = 0). Every later round fits the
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
    /// The robust spread is taken as at least this, nT (noise-free data would otherwise make
    /// every rounding error an outlier); default 0.01.
    pub min_spread_nt: f64,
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
            min_spread_nt: 0.01,
            max_rounds: 5,
            max_outlier_share: 0.25,
        }
    }
}

impl RobustOptions {
    pub(crate) fn check(&self) -> Result<(), FitError> {
        let ok = self.threshold_sigmas > 0.0
            && self.screen_sigmas > 0.0
            && self.min_spread_nt > 0.0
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

/// The median and the robust spread (1.4826 × MAD, the σ of Gaussian data) of `values`.
pub(crate) fn median_and_spread(values: &[f64], min_spread: f64) -> (f64, f64) {
    median_and_spread_of(values.to_vec(), min_spread)
}

/// [`median_and_spread`] of values the caller no longer needs (reordered and overwritten: no
/// copy of 10⁶ values).
fn median_and_spread_of(mut v: Vec<f64>, min_spread: f64) -> (f64, f64) {
    v.retain(|x| x.is_finite());
    let med = median(&mut v);
    for x in &mut v {
        *x = (*x - med).abs();
    }
    /// The MAD of Gaussian data times this is its σ.
    const MAD_TO_SIGMA: f64 = 1.482_602_218_505_602;
    (med, (MAD_TO_SIGMA * median(&mut v)).max(min_spread))
}

/// Fit with outliers left out. `screen` is the raw scalar of round 0; `fit` fits the samples
/// at the given indices; `residuals_of` gives every sample's residual against a fit.
pub(crate) fn trimmed_fit<F>(
    samples: &[Vector3<f64>],
    options: &RobustOptions,
    screen: impl Fn(&Vector3<f64>) -> f64,
    fit: impl Fn(&[usize]) -> Result<F, FitError>,
    residuals_of: impl Fn(&F) -> Result<Vec<f64>, FitError>,
) -> Result<Trimmed<F>, FitError> {
    options.check()?;
    let n = samples.len();
    let max_out = (options.max_outlier_share * n as f64).floor() as usize;
    let (med, spread) =
        median_and_spread_of(samples.iter().map(&screen).collect(), options.min_spread_nt);
    // The screen's values again (cheaper than keeping a copy of them in order).
    let mut out: Vec<bool> = samples
        .iter()
        .map(|s| {
            let q = screen(s);
            !q.is_finite() || (q - med).abs() > options.screen_sigmas * spread
        })
        .collect();
    if out.iter().filter(|&&o| o).count() > max_out {
        out.iter_mut().for_each(|o| *o = false);
    }
    let kept_of = |out: &[bool]| -> Vec<usize> {
        let mut kept = Vec::with_capacity(n);
        kept.extend((0..n).filter(|&i| !out[i]));
        kept
    };
    let mut current = fit(&kept_of(&out))?;
    let mut warnings = Vec::new();
    let mut residuals: Vec<f64>;
    let mut spread_nt;
    let mut rounds = 0;
    loop {
        residuals = residuals_of(&current)?;
        let kept_r: Vec<f64> = residuals
            .iter()
            .zip(&out)
            .filter(|(_, &o)| !o)
            .map(|(r, _)| *r)
            .collect();
        // The fit levels the kept residuals at zero: their spread about zero is the scale.
        let (_, s) = median_and_spread_of(kept_r, options.min_spread_nt);
        spread_nt = s;
        let next: Vec<bool> = residuals
            .iter()
            .map(|r| !r.is_finite() || r.abs() > options.threshold_sigmas * spread_nt)
            .collect();
        let count = next.iter().filter(|&&o| o).count();
        if count > max_out {
            warnings.push(format!(
                "{count} of {n} samples lie more than {} robust spreads ({:.2} nT) from the fit, more than {:.0} % of them: robust trimming was stopped and every sample fitted; the data may not be one sensor turned in one steady field",
                options.threshold_sigmas,
                spread_nt,
                100.0 * options.max_outlier_share
            ));
            out.iter_mut().for_each(|o| *o = false);
            current = fit(&(0..n).collect::<Vec<usize>>())?;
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
        current = fit(&kept_of(&out))?;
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
        "{} of {total} {one} left out as outliers (residual beyond {} × the robust spread of {spread_nt:.2} nT: {}{more}); {verb} listed in outliers",
        outliers.len(),
        options.threshold_sigmas,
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

    #[test]
    fn the_histogram_selection_equals_a_sort() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        for n in [1, 2, 3, 4095, 4096, 4097, 5000, 20_001, 100_000] {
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
