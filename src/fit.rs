//! The fitting engine shared by both corrections.
//!
//! Both of the paper's objectives are the variance of one scalar per sample, `q_i(p)`:
//! |B| for the orthogonality correction, the corrected Bz for the tilt correction.
//! Minimising `(1/N) Σ (q_i − q̄)²` is the least-squares problem `r_i = q_i(p) − c` with the
//! level `c` as one more (nuisance) parameter: at the optimum `c = q̄`. With a reference
//! total field `F` the level is fixed, `c = F`. This form gives Levenberg–Marquardt and the
//! standard errors from the Jacobian. Each LM iteration is one pass over the samples that
//! accumulates `JᵀJ` (at most 10×10) and `Jᵀr`; no N×p Jacobian is ever stored. The
//! `levenberg-marquardt` crate (MINPACK's QR-based LM on the full Jacobian) solves the same
//! problems in the tests, as the reference this solver must agree with.

use nalgebra::{DMatrix, DVector, Vector3};
use serde::{Deserialize, Serialize};

use crate::error::FitError;
use crate::paper_cg::PaperCgOptions;

/// A scalar per sample whose spread over the samples a fit minimises.
pub(crate) trait SpreadModel {
    /// What is precomputed once per parameter vector.
    type At;
    /// Number of model parameters (the level not counted).
    fn n_params(&self) -> usize;
    /// Precompute for one parameter vector (internal units: radians, plain numbers, nT).
    fn at(&self, params: &[f64]) -> Result<Self::At, FitError>;
    /// The scalar for one sample and, when asked, its gradient with respect to the parameters.
    fn eval(&self, at: &Self::At, sample: &Vector3<f64>, grad: Option<&mut [f64]>) -> f64;
}

/// The scalars `q_i` of all samples at one parameter vector.
pub(crate) fn values<M: SpreadModel>(
    model: &M,
    params: &[f64],
    samples: &[Vector3<f64>],
) -> Result<Vec<f64>, FitError> {
    let at = model.at(params)?;
    Ok(samples.iter().map(|s| model.eval(&at, s, None)).collect())
}

/// Which optimiser a fit uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// A linearised start, then Levenberg–Marquardt to convergence (the default).
    #[default]
    Lm,
    /// The paper's conjugate gradient with its empirical step matrix (a reference mode).
    PaperCg,
}

impl std::str::FromStr for Method {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.to_ascii_lowercase().as_str() {
            "lm" => Ok(Method::Lm),
            "paper-cg" => Ok(Method::PaperCg),
            other => Err(format!("unknown method \"{other}\"; use lm or paper-cg")),
        }
    }
}

impl Method {
    /// The method's name as the CLI spells it.
    #[must_use]
    pub fn name(self) -> &'static str {
        self.solver_name()
    }

    const fn solver_name(self) -> &'static str {
        match self {
            Method::Lm => "lm",
            Method::PaperCg => "paper-cg",
        }
    }
}

/// Why an optimiser stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
#[non_exhaustive]
pub enum Termination {
    /// The relative reduction of the objective fell below `ftol`.
    ConvergedFtol,
    /// The relative change of the parameters fell below `xtol`.
    ConvergedXtol,
    /// The residuals are orthogonal to the Jacobian's columns (`gtol`): a stationary point.
    ConvergedGradient,
    /// The residuals are exactly zero.
    ResidualsZero,
    /// The tolerances are below what floating point can resolve; the result is at machine precision.
    MachinePrecision,
    /// The iteration limit was reached before convergence.
    MaxIterations,
}

impl Termination {
    /// True when the optimiser reached a minimum by one of its criteria.
    #[must_use]
    pub fn was_successful(self) -> bool {
        !matches!(self, Termination::MaxIterations)
    }
}

impl std::fmt::Display for Termination {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Termination::ConvergedFtol => "converged (objective stopped decreasing, ftol)",
            Termination::ConvergedXtol => "converged (parameters stopped changing, xtol)",
            Termination::ConvergedGradient => "converged (gradient vanished)",
            Termination::ResidualsZero => "converged (residuals are zero)",
            Termination::MachinePrecision => "converged to machine precision",
            Termination::MaxIterations => "stopped at the iteration limit before converging",
        })
    }
}

/// Tolerances of the Levenberg–Marquardt solver (MINPACK's criteria).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LmSettings {
    /// Stop when the actual and predicted relative reductions of Σr² are at most this; default 1e-12.
    pub ftol: f64,
    /// Stop when the scaled step is at most this relative to the scaled parameters; default 1e-10.
    pub xtol: f64,
    /// Stop when the cosine between residuals and every Jacobian column is at most this; default 1e-10.
    pub gtol: f64,
    /// Accepted steps allowed; default 100.
    pub max_iterations: usize,
}

impl Default for LmSettings {
    fn default() -> Self {
        Self {
            ftol: 1e-12,
            xtol: 1e-10,
            gtol: 1e-10,
            max_iterations: 100,
        }
    }
}

/// One iteration of an optimiser: the paper's Fig. 3.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TraceStep {
    /// Iteration number, 0 for the start point.
    pub iteration: usize,
    /// The objective (variance of |B| or Bz), nT².
    pub objective_nt2: f64,
    /// The model's parameters at this iteration, in reported units (degrees, plain gains, nT).
    pub params: Vec<f64>,
}

/// Correlations between the fitted parameters.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Default)]
pub struct Correlation {
    /// The parameters' names, in the matrix's order.
    pub parameters: Vec<String>,
    /// The correlation matrix, row-major.
    pub matrix: Vec<Vec<f64>>,
}

/// What a solver returns for a [`SpreadModel`].
#[derive(Clone, Debug)]
pub(crate) struct SpreadFit {
    /// Fitted parameters, internal units.
    pub params: Vec<f64>,
    /// The fitted (or fixed) level, nT.
    pub level: f64,
    /// 1σ standard errors of `params`, internal units.
    pub std_err: Vec<f64>,
    /// Correlation of `params` (level excluded).
    pub correlation: Vec<Vec<f64>>,
    /// Outer iterations (accepted steps).
    pub iterations: usize,
    /// Why the solver stopped.
    pub termination: Termination,
    /// Objective and parameters (internal units) per iteration.
    pub trace: Vec<(f64, Vec<f64>)>,
    /// Condition number of the column-scaled Jacobian at the start.
    pub condition: f64,
}

/// How the level `c` of `r_i = q_i − c` is treated.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Level {
    /// Estimated with the parameters (the variance objective).
    Free,
    /// Fixed (a reference total field), nT.
    Fixed(f64),
}

/// The most parameters any model has (9), plus the level.
pub(crate) const MAX_PARAMS: usize = 10;

/// The sums of one pass over the samples at one parameter vector: everything an LM
/// iteration needs, without an N×p Jacobian (`JᵀJ` is at most 10×10).
#[derive(Clone, Debug)]
pub(crate) struct Pass {
    /// Number of solver parameters (model parameters, plus the level when free).
    p: usize,
    /// `JᵀJ` (full, symmetric).
    jtj: [[f64; MAX_PARAMS]; MAX_PARAMS],
    /// `Jᵀr`.
    jtr: [f64; MAX_PARAMS],
    /// `Σ r²`, nT².
    ssr: f64,
    /// The variance of `q` (the paper's objective), nT².
    variance: f64,
}

/// The solver's vector: the model parameters, then the level when it is free.
fn solver_vector(params: &[f64], level: Level, level_value: f64) -> Vec<f64> {
    let mut x = params.to_vec();
    if level == Level::Free {
        x.push(level_value);
    }
    x
}

/// Mean of `q` over the samples, in one pass without gradients.
fn mean_value<M: SpreadModel>(
    model: &M,
    params: &[f64],
    samples: &[Vector3<f64>],
) -> Result<f64, FitError> {
    let at = model.at(params)?;
    let sum: f64 = samples.iter().map(|s| model.eval(&at, s, None)).sum();
    Ok(sum / samples.len().max(1) as f64)
}

/// One pass: residuals and Jacobian rows are accumulated into `JᵀJ`, `Jᵀr` and `Σr²`.
pub(crate) fn pass<M: SpreadModel>(
    model: &M,
    samples: &[Vector3<f64>],
    level: Level,
    x: &[f64],
) -> Result<Pass, FitError> {
    let n = model.n_params();
    let free = level == Level::Free;
    // The model's width as a constant, so that the inner loops unroll and lose their bounds
    // checks; the level's column (all −1) is summed apart.
    macro_rules! dispatch {
        ($($k:literal)*) => {
            match (n, free) {
                $(($k, true) => pass_p::<M, $k, true>(model, samples, level, x),
                  ($k, false) => pass_p::<M, $k, false>(model, samples, level, x),)*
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
    level: Level,
    x: &[f64],
) -> Result<Pass, FitError> {
    let c = match level {
        Level::Free => x[N],
        Level::Fixed(c) => c,
    };
    let at = model.at(&x[..N])?;
    let mut jtj = [[0.0; N]; N];
    let mut jtr = [0.0; N];
    let mut sum_g = [0.0; N];
    let mut g = [0.0; N];
    let (mut ssr, mut sum_r) = (0.0, 0.0);
    for s in samples {
        let r = model.eval(&at, s, Some(&mut g)) - c;
        ssr += r * r;
        sum_r += r;
        for a in 0..N {
            let ga = g[a];
            jtr[a] += ga * r;
            if FREE {
                sum_g[a] += ga;
            }
            for b in a..N {
                jtj[a][b] += ga * g[b];
            }
        }
    }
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
        out.jtj[N][N] = samples.len() as f64;
        out.jtr[N] = -sum_r;
    }
    let count = samples.len().max(1) as f64;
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
    fn condition_number(&self) -> f64 {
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
    fn covariance(&self, n: usize, ssr: f64, samples: usize) -> (Vec<f64>, Vec<Vec<f64>>) {
        let d = self.scales();
        let s = self.scaled_normal(&d);
        let eig = s.symmetric_eigen();
        let max = eig.eigenvalues.iter().copied().fold(0.0, f64::max);
        // A pseudo-inverse stays finite where a parameter is barely determined.
        let mut inv = DMatrix::zeros(self.p, self.p);
        for (k, &l) in eig.eigenvalues.iter().enumerate() {
            if l > 1e-14 * max {
                let v = eig.eigenvectors.column(k);
                inv += (v * v.transpose()) / l;
            }
        }
        let dof = samples.saturating_sub(self.p).max(1) as f64;
        let s2 = ssr / dof;
        let cov = |a: usize, b: usize| s2 * inv[(a, b)] / (d[a] * d[b]);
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

pub(crate) fn diverged(
    method: &'static str,
    iterations: usize,
    detail: impl Into<String>,
) -> FitError {
    FitError::Diverged {
        method,
        iterations,
        detail: detail.into(),
        hint: if method == "paper-cg" {
            "reduce the step scales (--cg-step) or raise the decays (--cg-decay)"
        } else {
            "check the input for outliers or a wrong axis assignment"
        },
    }
}

/// Where [`lm`] stopped: the solver vector, the pass there, accepted steps, why, and the trace.
struct LmOutcome {
    x: Vec<f64>,
    last: Pass,
    iterations: usize,
    termination: Termination,
    trace: Vec<(f64, Vec<f64>)>,
}

/// Levenberg–Marquardt on the normal equations from the pass at `x`: each iteration is one
/// pass over the samples, accumulating `JᵀJ` and `Jᵀr` (Marquardt's scaling, Nielsen's
/// damping update). The first step from the start, with λ ≈ 0, is the linearised
/// (Gauss–Newton) solution.
fn lm<M: SpreadModel>(
    model: &M,
    samples: &[Vector3<f64>],
    level: Level,
    mut x: Vec<f64>,
    mut current: Pass,
    settings: &LmSettings,
) -> Result<LmOutcome, FitError> {
    let n = model.n_params();
    let mut trace = vec![(current.variance, x[..n].to_vec())];
    let mut lambda = 1e-9;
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
                if lambda > 1e16 {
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
            let next = pass(model, samples, level, &trial);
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
                    if lambda > 1e16 {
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

/// Which optimiser to run, with its settings.
pub(crate) struct Solver<'a> {
    pub method: Method,
    pub lm: &'a LmSettings,
    pub cg: &'a PaperCgOptions,
    /// Largest condition number of the start Jacobian accepted.
    pub max_condition: f64,
}

/// Refuse what the data cannot determine (judged by the conditioning at the start), then run
/// the chosen method from `start`; the paper's CG gets its standard errors from the same sums.
pub(crate) fn run_method<M: SpreadModel>(
    solver: &Solver<'_>,
    model: &M,
    samples: &[Vector3<f64>],
    level: Level,
    start: &[f64],
    to_reported: &[f64],
) -> Result<SpreadFit, FitError> {
    let s = solver.lm;
    if !(s.ftol >= 0.0 && s.xtol >= 0.0 && s.gtol >= 0.0 && s.max_iterations > 0) {
        return Err(FitError::BadOption(
            "the LM tolerances must be zero or positive and max_iterations at least 1".into(),
        ));
    }
    let n = model.n_params();
    let start_level = match level {
        Level::Free => mean_value(model, start, samples)?,
        Level::Fixed(c) => c,
    };
    let x0 = solver_vector(start, level, start_level);
    let first = pass(model, samples, level, &x0)?;
    let condition = first.condition_number();
    if condition.is_nan() || condition > solver.max_condition {
        return Err(FitError::PoorCoverage {
            condition,
            limit: solver.max_condition,
        });
    }
    let fit = match solver.method {
        Method::Lm => {
            let LmOutcome {
                x,
                last,
                iterations,
                termination,
                trace,
            } = lm(model, samples, level, x0, first, solver.lm)?;
            if x.iter().any(|v| !v.is_finite()) {
                return Err(diverged("lm", iterations, "the parameters are not finite"));
            }
            let (std_err, correlation) = last.covariance(n, last.ssr, samples.len());
            let level_value = match level {
                Level::Free => x[n],
                Level::Fixed(c) => c,
            };
            SpreadFit {
                params: x[..n].to_vec(),
                level: level_value,
                std_err,
                correlation,
                iterations,
                termination,
                trace,
                condition,
            }
        }
        Method::PaperCg => {
            let cg = crate::paper_cg::minimise(model, samples, start, solver.cg, to_reported)?;
            let level_value = match level {
                Level::Free => mean_value(model, &cg.params, samples)?,
                Level::Fixed(c) => c,
            };
            let at_end = pass(
                model,
                samples,
                level,
                &solver_vector(&cg.params, level, level_value),
            )?;
            let (std_err, correlation) = at_end.covariance(n, at_end.ssr, samples.len());
            SpreadFit {
                params: cg.params,
                level: level_value,
                std_err,
                correlation,
                iterations: cg.iterations,
                termination: cg.termination,
                trace: cg.trace,
                condition,
            }
        }
    };
    check_result(&fit, solver.method, to_reported)?;
    Ok(fit)
}

/// A result is returned only if every number in it is finite and every angle (a parameter
/// reported in degrees) lies in (−90°, 90°), the domain of the paper's models.
fn check_result(fit: &SpreadFit, method: Method, to_reported: &[f64]) -> Result<(), FitError> {
    for (v, s) in fit.params.iter().zip(to_reported) {
        let reported = v * s;
        if !reported.is_finite() || (*s != 1.0 && reported.abs() >= 90.0) {
            return Err(diverged(
                method.solver_name(),
                fit.iterations,
                format!("a parameter reached {reported:.3e}, outside its domain"),
            ));
        }
    }
    let finite = fit.level.is_finite()
        && fit.std_err.iter().all(|v| v.is_finite())
        && fit.correlation.iter().flatten().all(|v| v.is_finite());
    if !finite {
        return Err(diverged(
            method.solver_name(),
            fit.iterations,
            "the standard errors are not finite: the data do not determine the parameters",
        ));
    }
    Ok(())
}

/// What every fit reports besides its parameters.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FitReport {
    /// The optimiser used.
    pub method: Method,
    /// Samples used.
    pub samples: usize,
    /// Outer iterations of the optimiser.
    pub iterations: usize,
    /// Why the optimiser stopped.
    pub termination: Termination,
    /// Spread of the fitted quantity (|B| or Bz) before the correction.
    pub before: Spread,
    /// Spread of the fitted quantity after the correction.
    pub after: Spread,
    /// Condition number of the column-scaled Jacobian at the start (coverage of the data).
    pub condition_number: f64,
    /// Doubts about the result, in words.
    pub warnings: Vec<String>,
    /// Objective and parameters per iteration (the paper's Fig. 3).
    pub trace: Vec<TraceStep>,
}

use crate::stats::Spread;

/// Refuse non-finite and implausible samples, and too few of them.
pub(crate) fn check_samples(
    samples: &[Vector3<f64>],
    model: &'static str,
    params: usize,
) -> Result<(), FitError> {
    let limit = crate::table::MAX_PLAUSIBLE_NT;
    for (i, s) in samples.iter().enumerate() {
        if let Some(&value) = s.iter().find(|v| !v.is_finite()) {
            return Err(FitError::NonFinite {
                index: i + 1,
                value,
            });
        }
        if let Some(&value) = s.iter().find(|v| v.abs() > limit) {
            return Err(FitError::ImplausibleValue {
                index: i + 1,
                value,
                limit,
            });
        }
    }
    let need = params + 1;
    if samples.len() < need {
        return Err(FitError::TooFewSamples {
            model,
            need,
            got: samples.len(),
        });
    }
    Ok(())
}

/// Warnings about strongly correlated parameter pairs.
pub(crate) fn correlation_warnings(
    names: &[&str],
    correlation: &[Vec<f64>],
    limit: f64,
) -> Vec<String> {
    let mut out = Vec::new();
    for a in 0..names.len() {
        for b in a + 1..names.len() {
            let r = correlation[a][b];
            if r.abs() > limit {
                out.push(format!(
                    "{} and {} are strongly correlated ({r:+.3}); more varied data would separate them",
                    names[a], names[b]
                ));
            }
        }
    }
    out
}

/// The trace in reported units.
pub(crate) fn reported_trace(trace: &[(f64, Vec<f64>)], to_reported: &[f64]) -> Vec<TraceStep> {
    trace
        .iter()
        .enumerate()
        .map(|(iteration, (objective_nt2, p))| TraceStep {
            iteration,
            objective_nt2: *objective_nt2,
            params: p.iter().zip(to_reported).map(|(v, s)| v * s).collect(),
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::orthogonality::{MagnitudeModel, OrthogonalityModelKind};
    use crate::tilt::VerticalModel;
    use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt};
    use nalgebra::{storage::Owned, Dyn};

    /// The same least-squares problem with a stored N×p Jacobian, for the
    /// `levenberg-marquardt` crate: the reference our one-pass solver must agree with.
    struct Reference<'a, M: SpreadModel> {
        model: &'a M,
        samples: &'a [Vector3<f64>],
        level: Level,
        x: DVector<f64>,
    }

    impl<M: SpreadModel> Reference<'_, M> {
        fn level_value(&self) -> f64 {
            match self.level {
                Level::Free => self.x[self.model.n_params()],
                Level::Fixed(c) => c,
            }
        }
    }

    impl<M: SpreadModel> LeastSquaresProblem<f64, Dyn, Dyn> for Reference<'_, M> {
        type ResidualStorage = Owned<f64, Dyn>;
        type JacobianStorage = Owned<f64, Dyn, Dyn>;
        type ParameterStorage = Owned<f64, Dyn>;

        fn set_params(&mut self, x: &DVector<f64>) {
            self.x.copy_from(x);
        }

        fn params(&self) -> DVector<f64> {
            self.x.clone()
        }

        fn residuals(&self) -> Option<DVector<f64>> {
            let n = self.model.n_params();
            let at = self.model.at(&self.x.as_slice()[..n]).ok()?;
            let c = self.level_value();
            Some(DVector::from_iterator(
                self.samples.len(),
                self.samples
                    .iter()
                    .map(|s| self.model.eval(&at, s, None) - c),
            ))
        }

        fn jacobian(&self) -> Option<DMatrix<f64>> {
            let n = self.model.n_params();
            let at = self.model.at(&self.x.as_slice()[..n]).ok()?;
            let mut j = DMatrix::zeros(self.samples.len(), self.x.len());
            let mut g = vec![0.0; n];
            for (i, s) in self.samples.iter().enumerate() {
                self.model.eval(&at, s, Some(&mut g));
                for (k, v) in g.iter().enumerate() {
                    j[(i, k)] = *v;
                }
                if self.level == Level::Free {
                    j[(i, n)] = -1.0;
                }
            }
            Some(j)
        }
    }

    fn reference<'a, M: SpreadModel>(
        model: &'a M,
        samples: &'a [Vector3<f64>],
        level: Level,
        params: &[f64],
    ) -> Reference<'a, M> {
        let c = mean_value(model, params, samples).unwrap();
        Reference {
            model,
            samples,
            level,
            x: DVector::from_vec(solver_vector(params, level, c)),
        }
    }

    fn check_jacobian<M: SpreadModel>(model: &M, level: Level, params: &[f64], what: &str) {
        let samples = crate::paper::table1();
        let mut problem = reference(model, &samples, level, params);
        let analytic = problem.jacobian().unwrap();
        let numeric = levenberg_marquardt::differentiate_numerically(&mut problem).unwrap();
        for c in 0..analytic.ncols() {
            let scale = analytic.column(c).amax().max(1e-12);
            let err = (analytic.column(c) - numeric.column(c)).amax() / scale;
            assert!(
                err < 1e-6,
                "{what}: column {c} differs by {err:e} (relative)"
            );
        }
        // And the one-pass sums are JᵀJ and Jᵀr of that Jacobian.
        let sums = pass(model, &samples, level, problem.x.as_slice()).unwrap();
        let jtj = analytic.transpose() * &analytic;
        let jtr = analytic.transpose() * problem.residuals().unwrap();
        for a in 0..sums.p {
            assert!(
                (sums.jtr[a] - jtr[a]).abs() <= 1e-9 * jtr.amax().max(1.0),
                "{what}: Jᵀr[{a}]"
            );
            for b in 0..sums.p {
                assert!(
                    (sums.jtj[a][b] - jtj[(a, b)]).abs() <= 1e-9 * jtj.amax(),
                    "{what}: JᵀJ[{a}][{b}]"
                );
            }
        }
    }

    #[test]
    fn analytic_jacobians_match_finite_differences() {
        let angles = MagnitudeModel::for_kind(OrthogonalityModelKind::Angles, false);
        let p = [0.01, -0.013, -0.002];
        check_jacobian(&angles, Level::Free, &p, "angles");
        check_jacobian(&angles, Level::Fixed(49000.0), &p, "angles, reference");
        let full = MagnitudeModel::for_kind(OrthogonalityModelKind::Full, false);
        let p = [0.01, -0.013, -0.002, 1.01, 0.99, -300.0, 250.0, 120.0];
        check_jacobian(&full, Level::Free, &p, "full");
        let full_ref = MagnitudeModel::for_kind(OrthogonalityModelKind::Full, true);
        let p = [
            0.01, -0.013, -0.002, 1.01, 0.99, 1.003, -300.0, 250.0, 120.0,
        ];
        check_jacobian(&full_ref, Level::Fixed(49000.0), &p, "full, reference");
        check_jacobian(&VerticalModel, Level::Free, &[0.005, -0.002], "tilt");
    }

    fn agree_with_minpack<M: SpreadModel>(
        model: &M,
        samples: &[Vector3<f64>],
        level: Level,
        start: &[f64],
        what: &str,
    ) {
        let solver = Solver {
            method: Method::Lm,
            lm: &LmSettings::default(),
            cg: &PaperCgOptions::for_tilt(),
            max_condition: 1e6,
        };
        let ours = run_method(
            &solver,
            model,
            samples,
            level,
            start,
            &vec![1.0; start.len()],
        )
        .unwrap();
        let (theirs, report) =
            LevenbergMarquardt::new().minimize(reference(model, samples, level, start));
        assert!(
            report.termination.was_successful(),
            "{what}: {:?}",
            report.termination
        );
        for (k, (a, b)) in ours.params.iter().zip(theirs.x.iter()).enumerate() {
            assert!(
                (a - b).abs() <= 1e-9 * b.abs().max(1.0),
                "{what}: parameter {k}: ours {a}, MINPACK {b}"
            );
        }
    }

    #[test]
    fn one_pass_lm_agrees_with_minpack() {
        let t1 = crate::paper::table1();
        let angles = MagnitudeModel::for_kind(OrthogonalityModelKind::Angles, false);
        agree_with_minpack(&angles, &t1, Level::Free, &[0.0; 3], "angles, Table 1");
        let full = MagnitudeModel::for_kind(OrthogonalityModelKind::Full, false);
        agree_with_minpack(
            &full,
            &t1,
            Level::Free,
            &[0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0],
            "full, Table 1",
        );
        let full_ref = MagnitudeModel::for_kind(OrthogonalityModelKind::Full, true);
        agree_with_minpack(
            &full_ref,
            &t1,
            Level::Fixed(49390.0),
            &[0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0],
            "full with reference, Table 1",
        );
        agree_with_minpack(
            &VerticalModel,
            &crate::paper::table2(),
            Level::Free,
            &[0.0, 0.0],
            "tilt, Table 2",
        );
    }

    #[test]
    fn condition_number_sees_a_degenerate_problem() {
        let samples = crate::paper::table2();
        // A level turn determines the tilt well...
        let good = pass(&VerticalModel, &samples, Level::Free, &[0.0, 0.0, 35000.0]).unwrap();
        assert!(good.condition_number() < 2.0, "{}", good.condition_number());
        // ...but not the full orthogonality model (no attitude has Z horizontal).
        let full = MagnitudeModel::for_kind(OrthogonalityModelKind::Full, false);
        let bad = pass(
            &full,
            &samples,
            Level::Free,
            &[0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 49000.0],
        )
        .unwrap();
        assert!(bad.condition_number() > 1e5, "{}", bad.condition_number());
    }
}
