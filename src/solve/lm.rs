//! Levenberg–Marquardt on the normal equations, one pass over the samples per iteration.
//!
//! Each pass accumulates `JᵀJ` (at most 10×10), `Jᵀr` and `Σr²` of the residuals
//! `r_i = q_i(p) − c`; no N×p Jacobian is stored. The `levenberg-marquardt` crate (MINPACK's
//! QR-based LM on the full Jacobian) solves the same problems in the tests (`src/solve/fit.rs`).

use nalgebra::{DMatrix, DVector, Vector3};
use serde::{Deserialize, Serialize};

use crate::error::FitError;
use crate::solve::solver::{diverged, Level, LevelSeries, SpreadModel, Termination, MAX_PARAMS};

/// Tolerances of the Levenberg–Marquardt solver (MINPACK's criteria).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, rename_all = "camelCase", deny_unknown_fields)]
pub struct LmSettings {
    /// Stop when the actual and predicted relative reductions of Σr² are at most this; default 1e-12.
    pub ftol: f64,
    /// Stop when the scaled step is at most this relative to the scaled parameters; default 1e-10.
    pub xtol: f64,
    /// Stop when the cosine between residuals and every Jacobian column is at most this; default 1e-10.
    pub gtol: f64,
    /// Accepted steps allowed; default 100.
    pub max_iterations: usize,
    /// Damping λ of the first step (relative to the scaled `JᵀJ`'s unit diagonal); default
    /// 1e-9, so that the first step is the linearised (Gauss–Newton) solution.
    pub initial_damping: f64,
    /// Give up raising λ past this (the step no longer moves in floating point); default 1e16.
    pub max_damping: f64,
    /// Eigenvalues of the scaled `JᵀJ` below this fraction of the largest are left out of the
    /// covariance (a pseudo-inverse), so that a barely determined parameter keeps a finite
    /// standard error; default 1e-14.
    pub covariance_cutoff: f64,
}

impl Default for LmSettings {
    fn default() -> Self {
        Self {
            ftol: 1e-12,
            xtol: 1e-10,
            gtol: 1e-10,
            max_iterations: 100,
            initial_damping: 1e-9,
            max_damping: 1e16,
            covariance_cutoff: 1e-14,
        }
    }
}

/// The sums of one pass over the samples at one parameter vector: everything an LM
/// iteration needs, without an N×p Jacobian (`JᵀJ` is at most 10×10).
#[derive(Clone, Debug)]
pub(crate) struct Pass {
    /// Number of solver parameters (model parameters, plus the level when free).
    pub(crate) p: usize,
    /// `JᵀJ` (full, symmetric).
    pub(crate) jtj: [[f64; MAX_PARAMS]; MAX_PARAMS],
    /// `Jᵀr`.
    pub(crate) jtr: [f64; MAX_PARAMS],
    /// `Σ r²`, nT².
    pub(crate) ssr: f64,
    /// The variance of `q` (the paper's objective), nT².
    pub(crate) variance: f64,
}

/// The standard errors and the correlation matrix of `n` parameters of covariance `cov(a, b)`
/// (a parameter with no variance, fixed or held, is uncorrelated with the others).
pub(crate) fn std_err_and_correlation(
    n: usize,
    cov: impl Fn(usize, usize) -> f64,
) -> (Vec<f64>, Vec<Vec<f64>>) {
    let std_err: Vec<f64> = (0..n).map(|a| cov(a, a).max(0.0).sqrt()).collect();
    let correlation = (0..n)
        .map(|a| {
            (0..n)
                .map(|b| {
                    let den = std_err[a] * std_err[b];
                    if den > 0.0 {
                        cov(a, b) / den
                    } else if a == b {
                        1.0
                    } else {
                        0.0
                    }
                })
                .collect()
        })
        .collect();
    (std_err, correlation)
}

/// The widest model the unrolled passes take.
const MAX_UNROLLED: usize = 9;

/// One pass: residuals and Jacobian rows are accumulated into `JᵀJ`, `Jᵀr` and `Σr²`, over
/// the samples `left_out` does not mark (all of them for `None`; a robust refit's mask, so
/// that the kept samples need no copy: sample `i` keeps its number, its level and its terms).
pub(crate) fn pass<M: SpreadModel>(
    model: &M,
    samples: &[Vector3<f64>],
    level: Level<'_>,
    x: &[f64],
    left_out: Option<&[bool]>,
) -> Result<Pass, FitError> {
    let n = model.n_params();
    if let Some(m) = left_out {
        if m.len() != samples.len() {
            return Err(FitError::BadOption(
                "the left-out mask and the samples differ in length".into(),
            ));
        }
    }
    if let Level::Series(series) = level {
        return pass_series(model, samples, series, 0.0, x, left_out);
    }
    // Wider models than the unrolled passes take (and models that say so) go through the
    // general one; the unrolled copies are then not compiled for them.
    if !M::UNROLLED || n > MAX_UNROLLED {
        let (series, constant) = match level {
            Level::Fixed(c) => (LevelSeries::default(), c),
            _ => (
                LevelSeries {
                    terms: 1,
                    ..LevelSeries::default()
                },
                0.0,
            ),
        };
        return pass_series(model, samples, &series, constant, x, left_out);
    }
    let free = level == Level::Free;
    // The model's width as a constant, so that the inner loops unroll and lose their bounds
    // checks; the level's column (all −1) is summed apart.
    macro_rules! dispatch {
        ($($k:literal)*) => {
            match (n, free) {
                $(($k, true) => pass_p::<M, $k, true>(model, samples, level, x, left_out),
                  ($k, false) => pass_p::<M, $k, false>(model, samples, level, x, left_out),)*
                _ => Err(FitError::BadOption(format!(
                    "{n} parameters are more than the solver takes"
                ))),
            }
        };
    }
    dispatch!(1 2 3 4 5 6 7 8 9)
}

fn pass_p<M: SpreadModel, const N: usize, const FREE: bool>(
    model: &M,
    samples: &[Vector3<f64>],
    level: Level<'_>,
    x: &[f64],
    left_out: Option<&[bool]>,
) -> Result<Pass, FitError> {
    let at = model.at(&x[..N])?;
    let c = level_constant::<N>(level, x);
    // decided here, once, for every block (on this thread: a test may force two lanes)
    let lanes = Lanes::of_cpu();
    let (sums, sum_r, kept) = crate::parallel::fold_blocks(
        samples,
        |block, offset| {
            let left_out = left_out.map(|m| &m[offset..offset + block.len()]);
            sums_p::<M, N, FREE>(model, &at, c, block, offset, left_out, lanes)
        },
        |a, b| (a.0.plus(&b.0), a.1 + b.1, a.2 + b.2),
    );
    finish_pass(sums, kept, sum_r)
}

/// The pass's fixed level, or the free level's current value (`x[N]`).
fn level_constant<const N: usize>(level: Level<'_>, x: &[f64]) -> f64 {
    match level {
        Level::Free => x[N],
        Level::Fixed(c) => c,
        Level::Series(_) => unreachable!("pass() sends a series level to pass_series"),
    }
}

/// How many lanes a pass sums in.
#[derive(Clone, Copy)]
pub(crate) enum Lanes {
    Two,
    /// Four, compiled for AVX2: only made by [`Lanes::of_cpu`] on a CPU that has it.
    #[cfg(target_arch = "x86_64")]
    FourAvx2,
}

impl Lanes {
    /// The CPU's: four with AVX2, else two.
    pub(crate) fn of_cpu() -> Self {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") && !two_lanes_forced() {
            return Lanes::FourAvx2;
        }
        Lanes::Two
    }
}

/// The sums of one pass over `samples` (sample `offset + i` of the fit is `samples[i]`, left
/// out where `left_out[i]`), in `lanes`, not yet finished; `Σ r` and the samples summed.
fn sums_p<M: SpreadModel, const N: usize, const FREE: bool>(
    model: &M,
    at: &M::At,
    c: f64,
    samples: &[Vector3<f64>],
    offset: usize,
    left_out: Option<&[bool]>,
    lanes: Lanes,
) -> (Pass, f64, usize) {
    match lanes {
        // SAFETY: `Lanes::FourAvx2` is only made on a CPU with AVX2 (`Lanes::of_cpu`).
        #[cfg(target_arch = "x86_64")]
        Lanes::FourAvx2 => unsafe {
            sums_p_avx2::<M, N, FREE>(model, at, c, samples, offset, left_out)
        },
        Lanes::Two => sums_p_lanes::<M, N, FREE, 2>(model, at, c, samples, offset, left_out),
    }
}

#[cfg(test)]
thread_local! {
    /// Set by a test to check the two-lane pass on a CPU that would take four.
    pub(crate) static FORCE_TWO_LANES: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Whether this thread's test asked for the two-lane pass (never, outside tests).
#[cfg(target_arch = "x86_64")]
#[inline]
fn two_lanes_forced() -> bool {
    #[cfg(test)]
    return FORCE_TWO_LANES.with(std::cell::Cell::get);
    #[cfg(not(test))]
    false
}

/// [`sums_p_lanes`] in four lanes, compiled for AVX2 (one 256-bit operation per four samples'
/// products); chosen at run time on a CPU that has it. There is no FMA contraction (Rust
/// rounds every product and sum), so only the order of the sums differs from two lanes.
/// (Eight lanes for AVX-512 were measured twice as slow: 288 accumulators spill.)
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn sums_p_avx2<M: SpreadModel, const N: usize, const FREE: bool>(
    model: &M,
    at: &M::At,
    c: f64,
    samples: &[Vector3<f64>],
    offset: usize,
    left_out: Option<&[bool]>,
) -> (Pass, f64, usize) {
    sums_p_lanes::<M, N, FREE, 4>(model, at, c, samples, offset, left_out)
}

#[inline(always)]
fn sums_p_lanes<M: SpreadModel, const N: usize, const FREE: bool, const L: usize>(
    model: &M,
    at: &M::At,
    c: f64,
    samples: &[Vector3<f64>],
    offset: usize,
    left_out: Option<&[bool]>,
) -> (Pass, f64, usize) {
    // L samples at a time, each sum in L lanes (`[f64; L]`: sample i goes to lane i mod L),
    // so that the products and sums of L samples are one packed operation each (SSE2 and
    // wasm's simd128 for two lanes, AVX2 for four); the lanes are added at the end.
    let mut jtj = [[[0.0; L]; N]; N];
    let mut jtr = [[0.0; L]; N];
    let mut sum_g = [[0.0; L]; N];
    let (mut ssr, mut sum_r) = ([0.0; L], [0.0; L]);
    let mut gi = [0.0; N];
    let mut kept = samples.len();
    for k in 0..samples.len().div_ceil(L) {
        // A count that is not a multiple of L leaves lanes of zeros, which add nothing; so does
        // a sample left out.
        let mut r = [0.0; L];
        let mut g = [[0.0; L]; N];
        for l in 0..L {
            let i = L * k + l;
            if left_out.is_some_and(|m| m.get(i) == Some(&true)) {
                kept -= 1;
                continue;
            }
            if let Some(s) = samples.get(i) {
                r[l] = model.eval_at(at, offset + i, s, Some(&mut gi)) - c;
                for a in 0..N {
                    g[a][l] = gi[a];
                }
            }
        }
        for l in 0..L {
            ssr[l] += r[l] * r[l];
            sum_r[l] += r[l];
        }
        for a in 0..N {
            let ga = g[a];
            for l in 0..L {
                jtr[a][l] += ga[l] * r[l];
                if FREE {
                    sum_g[a][l] += ga[l];
                }
            }
            for b in a..N {
                for l in 0..L {
                    jtj[a][b][l] += ga[l] * g[b][l];
                }
            }
        }
    }
    let lanes = |v: [f64; L]| v.iter().sum::<f64>();
    let (ssr, sum_r) = (lanes(ssr), lanes(sum_r));
    let jtr = jtr.map(lanes);
    let sum_g = sum_g.map(lanes);
    let jtj = jtj.map(|row| row.map(lanes));
    let mut out = Pass {
        p: N + usize::from(FREE),
        jtj: [[0.0; MAX_PARAMS]; MAX_PARAMS],
        jtr: [0.0; MAX_PARAMS],
        ssr,
        variance: 0.0,
    };
    out.jtr[..N].copy_from_slice(&jtr);
    for (a, row) in jtj.iter().enumerate() {
        for (b, &v) in row.iter().enumerate().skip(a) {
            out.jtj[a][b] = v;
            out.jtj[b][a] = v;
        }
    }
    if FREE {
        // The level's Jacobian column is −1 for every sample.
        for (a, &sg) in sum_g.iter().enumerate() {
            out.jtj[a][N] = -sg;
            out.jtj[N][a] = -sg;
        }
        out.jtj[N][N] = kept as f64;
        out.jtr[N] = -sum_r;
    }
    (out, sum_r, kept)
}

/// A pass with a moving level: the level's columns are `−τ_i^k`; no unrolling (the model's and
/// the level's widths vary), the same sums.
fn pass_series<M: SpreadModel>(
    model: &M,
    samples: &[Vector3<f64>],
    series: &LevelSeries,
    constant: f64,
    x: &[f64],
    left_out: Option<&[bool]>,
) -> Result<Pass, FitError> {
    let n = model.n_params();
    let m = series.terms;
    let p = n + m;
    if p > MAX_PARAMS {
        return Err(FitError::BadOption(format!(
            "{p} parameters (the model's {n} and {m} level terms) are more than the solver takes ({MAX_PARAMS})"
        )));
    }
    let known = !series.known.is_empty();
    let timed = !series.tau.is_empty();
    if (known && series.known.len() != samples.len())
        || (timed && series.tau.len() != samples.len())
    {
        return Err(FitError::BadOption(
            "the level series and the samples differ in length".into(),
        ));
    }
    let at = model.at(&x[..n])?;
    let mut out = Pass {
        p,
        jtj: [[0.0; MAX_PARAMS]; MAX_PARAMS],
        jtr: [0.0; MAX_PARAMS],
        ssr: 0.0,
        variance: 0.0,
    };
    let mut row = [0.0; MAX_PARAMS];
    let mut sum_r = 0.0;
    let mut kept = 0;
    for (i, s) in samples.iter().enumerate() {
        if left_out.is_some_and(|l| l[i]) {
            continue;
        }
        kept += 1;
        let q = model.eval_at(&at, i, s, Some(&mut row[..n]));
        let mut c = constant + if known { series.known[i] } else { 0.0 };
        let t = if timed { series.tau[i] } else { 0.0 };
        let mut pw = 1.0;
        for k in 0..m {
            c += x[n + k] * pw;
            row[n + k] = -pw;
            pw *= t;
        }
        let r = q - c;
        out.ssr += r * r;
        sum_r += r;
        for a in 0..p {
            let ra = row[a];
            out.jtr[a] += ra * r;
            for (acc, &rb) in out.jtj[a][a..p].iter_mut().zip(&row[a..p]) {
                *acc += ra * rb;
            }
        }
    }
    for a in 0..p {
        for b in 0..a {
            out.jtj[a][b] = out.jtj[b][a];
        }
    }
    finish_pass(out, kept, sum_r)
}

/// The objective and the finiteness check common to both passes.
fn finish_pass(mut out: Pass, samples: usize, sum_r: f64) -> Result<Pass, FitError> {
    let ssr = out.ssr;
    let count = samples.max(1) as f64;
    let mean_r = sum_r / count;
    out.variance = (ssr / count - mean_r * mean_r).max(0.0);
    let finite = ssr.is_finite()
        && out
            .jtr
            .iter()
            .chain(out.jtj.iter().flatten())
            .all(|v| v.is_finite());
    if !finite {
        return Err(diverged(
            "lm",
            0,
            "the residuals or their derivatives are not finite",
        ));
    }
    Ok(out)
}

impl Pass {
    /// The sums of two passes over two runs of the samples, these and `other`'s after them
    /// (not finished: no variance).
    fn plus(mut self, other: &Pass) -> Pass {
        let out = &mut self;
        for (a, b) in out.jtj.iter_mut().flatten().zip(other.jtj.iter().flatten()) {
            *a += b;
        }
        for (a, b) in out.jtr.iter_mut().zip(&other.jtr) {
            *a += b;
        }
        out.ssr += other.ssr;
        self
    }

    /// Column scales `d_a = √(JᵀJ)_aa` (1 for an all-zero column).
    fn scales(&self) -> [f64; MAX_PARAMS] {
        let mut d = [1.0; MAX_PARAMS];
        for (a, da) in d.iter_mut().enumerate().take(self.p) {
            let v = self.jtj[a][a].sqrt();
            if v > 0.0 {
                *da = v;
            }
        }
        d
    }

    /// `D⁻¹·JᵀJ·D⁻¹`: the normal matrix of the column-scaled Jacobian (unit diagonal).
    fn scaled_normal(&self, d: &[f64; MAX_PARAMS]) -> DMatrix<f64> {
        DMatrix::from_fn(self.p, self.p, |a, b| self.jtj[a][b] / (d[a] * d[b]))
    }

    /// Condition number of the column-scaled Jacobian: √(λmax/λmin) of its normal matrix.
    pub(crate) fn condition_number(&self) -> f64 {
        let eig = self.scaled_normal(&self.scales()).symmetric_eigenvalues();
        let max = eig.iter().copied().fold(0.0, f64::max);
        let min = eig.iter().copied().fold(f64::INFINITY, f64::min);
        if min > 0.0 {
            (max / min).sqrt()
        } else {
            f64::INFINITY
        }
    }

    /// Standard errors and correlation of the first `n` parameters:
    /// `cov = s²·(JᵀJ)⁻¹`, `s² = Σr²/(N − p)`, with `ssr` the residual sum at the optimum.
    pub(crate) fn covariance(
        &self,
        n: usize,
        ssr: f64,
        samples: usize,
        cutoff: f64,
    ) -> (Vec<f64>, Vec<Vec<f64>>) {
        let d = self.scales();
        let s = self.scaled_normal(&d);
        let eig = s.symmetric_eigen();
        let max = eig.eigenvalues.iter().copied().fold(0.0, f64::max);
        // A pseudo-inverse stays finite where a parameter is barely determined.
        let mut inv = DMatrix::zeros(self.p, self.p);
        for (k, &l) in eig.eigenvalues.iter().enumerate() {
            if l > cutoff * max {
                let v = eig.eigenvectors.column(k);
                inv += (v * v.transpose()) / l;
            }
        }
        let dof = samples.saturating_sub(self.p).max(1) as f64;
        let s2 = ssr / dof;
        std_err_and_correlation(n, |a, b| s2 * inv[(a, b)] / (d[a] * d[b]))
    }

    /// How much each of the first `n` parameters' variance is inflated by its correlation with
    /// the others: the diagonal of the inverse of the column-scaled `JᵀJ` (1 for a parameter
    /// the others do not mimic, `1/(1 − R²)` in general; huge when the data cannot tell it
    /// from a combination of the others).
    pub(crate) fn inflation(&self, n: usize) -> Vec<f64> {
        let s = self.scaled_normal(&self.scales());
        match s.try_inverse() {
            Some(inv) => (0..n).map(|a| inv[(a, a)].abs()).collect(),
            None => vec![f64::INFINITY; n],
        }
    }

    /// `JᵀJ` of the first `n` parameters with the others (the level's terms) profiled out,
    /// `I₁₁ − I₁₂·I₂₂⁻¹·I₂₁`: what the samples tell of the model's parameters whatever the
    /// level (a pseudo-inverse where the level's own block is singular).
    pub(crate) fn profiled_information(&self, n: usize) -> DMatrix<f64> {
        let full = DMatrix::from_fn(self.p, self.p, |a, b| self.jtj[a][b]);
        let i11 = full.view((0, 0), (n, n)).into_owned();
        if self.p == n {
            return i11;
        }
        let m = self.p - n;
        let i12 = full.view((0, n), (n, m)).into_owned();
        let i22 = full.view((n, n), (m, m)).into_owned();
        match i22
            .clone()
            .pseudo_inverse(1e-14 * i22.amax().max(f64::MIN_POSITIVE))
        {
            Ok(inv) => &i11 - &i12 * inv * i12.transpose(),
            Err(_) => i11,
        }
    }

    /// The damped step `δ` solving `(JᵀJ + λ·diag(JᵀJ))·δ = −Jᵀr`, and its predicted
    /// reduction of `Σr²`; `None` when the system is not positive definite.
    fn damped_step(&self, lambda: f64) -> Option<(Vec<f64>, f64, f64)> {
        let d = self.scales();
        let mut m = self.scaled_normal(&d);
        for a in 0..self.p {
            m[(a, a)] += lambda;
        }
        let g = DVector::from_fn(self.p, |a, _| self.jtr[a] / d[a]);
        let y = m.cholesky()?.solve(&(-&g));
        let s = self.scaled_normal(&d);
        let predicted = -(2.0 * g.dot(&y) + (y.transpose() * &s * &y)[(0, 0)]);
        let step: Vec<f64> = (0..self.p).map(|a| y[a] / d[a]).collect();
        Some((step, predicted, y.norm()))
    }

    /// The cosine between the residuals and the Jacobian's columns (MINPACK's gtol test).
    fn gradient_cosine(&self) -> f64 {
        if self.ssr <= 0.0 {
            return 0.0;
        }
        let d = self.scales();
        let r = self.ssr.sqrt();
        (0..self.p)
            .map(|a| (self.jtr[a] / (d[a] * r)).abs())
            .fold(0.0, f64::max)
    }
}

/// Where [`lm`] stopped: the solver vector, the pass there, accepted steps, why, and the trace.
pub(crate) struct LmOutcome {
    pub x: Vec<f64>,
    pub last: Pass,
    pub iterations: usize,
    pub termination: Termination,
    pub trace: Vec<(f64, Vec<f64>)>,
}

/// Levenberg–Marquardt on the normal equations from the pass at `x`: each iteration is one
/// pass over the samples, accumulating `JᵀJ` and `Jᵀr` (Marquardt's scaling, Nielsen's
/// damping update). The first step from the start, with λ ≈ 0, is the linearised
/// (Gauss–Newton) solution.
pub(crate) fn lm<M: SpreadModel>(
    model: &M,
    samples: &[Vector3<f64>],
    left_out: Option<&[bool]>,
    level: Level<'_>,
    mut x: Vec<f64>,
    mut current: Pass,
    settings: &LmSettings,
) -> Result<LmOutcome, FitError> {
    let n = model.n_params();
    let mut trace = vec![(current.variance, x[..n].to_vec())];
    let mut lambda = settings.initial_damping;
    let mut nu = 2.0;
    let mut iterations = 0;
    let termination = 'outer: loop {
        if current.ssr == 0.0 {
            break Termination::ResidualsZero;
        }
        if current.gradient_cosine() <= settings.gtol {
            break Termination::ConvergedGradient;
        }
        if iterations >= settings.max_iterations {
            break Termination::MaxIterations;
        }
        loop {
            let Some((step, predicted, step_norm)) = current.damped_step(lambda) else {
                lambda *= nu;
                nu *= 2.0;
                if lambda > settings.max_damping {
                    break 'outer Termination::MachinePrecision;
                }
                continue;
            };
            let d = current.scales();
            let x_norm = (0..current.p)
                .map(|a| (d[a] * x[a]).powi(2))
                .sum::<f64>()
                .sqrt();
            if step_norm <= settings.xtol * (x_norm + settings.xtol) {
                break 'outer Termination::ConvergedXtol;
            }
            // A step that could gain no more than ftol·Σr² is not worth a pass: over 10⁶ samples
            // such a gain is below what the sum itself resolves, and the trial would be rejected.
            if predicted <= settings.ftol * current.ssr {
                break 'outer Termination::ConvergedFtol;
            }
            let trial: Vec<f64> = x.iter().zip(&step).map(|(a, b)| a + b).collect();
            let next = pass(model, samples, level, &trial, left_out);
            let accepted = match &next {
                Ok(next) if predicted > 0.0 && next.ssr < current.ssr => {
                    Some((current.ssr - next.ssr) / predicted)
                }
                _ => None,
            };
            match (accepted, next) {
                (Some(rho), Ok(next)) => {
                    let reduction = current.ssr - next.ssr;
                    let old = current.ssr;
                    x = trial;
                    current = next;
                    iterations += 1;
                    trace.push((current.variance, x[..n].to_vec()));
                    lambda *= (1.0 - (2.0 * rho - 1.0).powi(3)).max(1.0 / 3.0);
                    nu = 2.0;
                    if reduction <= settings.ftol * old && predicted <= settings.ftol * old {
                        break 'outer Termination::ConvergedFtol;
                    }
                    break;
                }
                _ => {
                    lambda *= nu;
                    nu *= 2.0;
                    if lambda > settings.max_damping {
                        break 'outer Termination::MachinePrecision;
                    }
                }
            }
        }
    };
    Ok(LmOutcome {
        x,
        last: current,
        iterations,
        termination,
        trace,
    })
}
