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
    /// (Welford's running mean and sum of squares).
    #[must_use]
    pub fn of_iter<I: Iterator<Item = f64>>(values: I) -> Spread {
        let (mut count, mut mean, mut m2) = (0usize, 0.0, 0.0);
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for v in values {
            count += 1;
            let d = v - mean;
            mean += d / count as f64;
            m2 += d * (v - mean);
            lo = lo.min(v);
            hi = hi.max(v);
        }
        if count == 0 {
            return Spread {
                std_nt: 0.0,
                ptp_nt: 0.0,
            };
        }
        Spread {
            std_nt: (m2 / count as f64).max(0.0).sqrt(),
            ptp_nt: hi - lo,
        }
    }
}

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
}
