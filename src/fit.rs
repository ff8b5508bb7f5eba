//! The fitting engine shared by both corrections.
//!
//! Both of the paper's objectives are the variance of one scalar per sample, `q_i(p)`:
//! |B| for the orthogonality correction, the corrected Bz for the tilt correction.
//! Minimising `(1/N) Σ (q_i − q̄)²` is the least-squares problem `r_i = q_i(p) − c` with the
//! level `c` as one more (nuisance) parameter: at the optimum `c = q̄`. With a reference
//! total field `F` the level is fixed, `c = F`. This form gives Levenberg–Marquardt
//! (the `levenberg-marquardt` crate) and the standard errors from the Jacobian.

use std::cell::RefCell;

use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt, TerminationReason};
use nalgebra::{storage::Owned, DMatrix, DVector, Dyn, Vector3};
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
    /// Both `ftol` and `xtol` were met.
    ConvergedFtolXtol,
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

    fn from_lm(reason: &TerminationReason) -> Result<Termination, String> {
        Ok(match reason {
            TerminationReason::Converged {
                ftol: true,
                xtol: true,
            } => Termination::ConvergedFtolXtol,
            TerminationReason::Converged { ftol: true, .. } => Termination::ConvergedFtol,
            TerminationReason::Converged { .. } => Termination::ConvergedXtol,
            TerminationReason::Orthogonal => Termination::ConvergedGradient,
            TerminationReason::ResidualsZero => Termination::ResidualsZero,
            TerminationReason::NoImprovementPossible(_) => Termination::MachinePrecision,
            TerminationReason::LostPatience => Termination::MaxIterations,
            other => return Err(format!("{other:?}")),
        })
    }
}

impl std::fmt::Display for Termination {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Termination::ConvergedFtol => "converged (objective stopped decreasing, ftol)",
            Termination::ConvergedXtol => "converged (parameters stopped changing, xtol)",
            Termination::ConvergedFtolXtol => "converged (ftol and xtol)",
            Termination::ConvergedGradient => "converged (gradient vanished)",
            Termination::ResidualsZero => "converged (residuals are zero)",
            Termination::MachinePrecision => "converged to machine precision",
            Termination::MaxIterations => "stopped at the iteration limit before converging",
        })
    }
}

/// Tolerances of the Levenberg–Marquardt solver (see the `levenberg-marquardt` crate).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LmSettings {
    /// Relative reduction of the sum of squares below which it stops; default 30·ε.
    pub ftol: f64,
    /// Relative change of the parameters below which it stops; default 30·ε.
    pub xtol: f64,
    /// Cosine between residuals and Jacobian columns below which it stops; default 30·ε.
    pub gtol: f64,
    /// Evaluations allowed, as a multiple of (parameters + 1); default 100.
    pub patience: usize,
}

impl Default for LmSettings {
    fn default() -> Self {
        let tol = 30.0 * f64::EPSILON;
        Self {
            ftol: tol,
            xtol: tol,
            gtol: tol,
            patience: 100,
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
    /// Outer iterations.
    pub iterations: usize,
    /// Why the solver stopped.
    pub termination: Termination,
    /// Objective and parameters (internal units) per iteration.
    pub trace: Vec<(f64, Vec<f64>)>,
}

/// How the level `c` of `r_i = q_i − c` is treated.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Level {
    /// Estimated with the parameters (the variance objective).
    Free,
    /// Fixed (a reference total field), nT.
    Fixed(f64),
}

/// The least-squares form of a [`SpreadModel`], for `levenberg-marquardt`.
pub(crate) struct LevelProblem<'a, M: SpreadModel> {
    pub model: &'a M,
    pub samples: &'a [Vector3<f64>],
    pub level: Level,
    pub x: DVector<f64>,
    /// Objective and model parameters at each Jacobian evaluation (one per outer iteration).
    pub trace: RefCell<Vec<(f64, Vec<f64>)>>,
}

impl<'a, M: SpreadModel> LevelProblem<'a, M> {
    pub(crate) fn new(
        model: &'a M,
        samples: &'a [Vector3<f64>],
        level: Level,
        start: &[f64],
    ) -> Self {
        let mut x: Vec<f64> = start.to_vec();
        if level == Level::Free {
            let q = values(model, start, samples).unwrap_or_default();
            x.push(crate::stats::mean(&q));
        }
        Self {
            model,
            samples,
            level,
            x: DVector::from_vec(x),
            trace: RefCell::new(Vec::new()),
        }
    }

    fn n(&self) -> usize {
        self.model.n_params()
    }

    fn level_value(&self) -> f64 {
        match self.level {
            Level::Free => self.x[self.n()],
            Level::Fixed(c) => c,
        }
    }

    /// Residuals and Jacobian at the current parameters.
    pub(crate) fn evaluate(&self) -> Option<(DVector<f64>, DMatrix<f64>)> {
        let n = self.n();
        let at = self.model.at(&self.x.as_slice()[..n]).ok()?;
        let cols = self.x.len();
        let c = self.level_value();
        let mut r = DVector::zeros(self.samples.len());
        // Column-major storage: fill row by row through a row buffer.
        let mut j = DMatrix::zeros(self.samples.len(), cols);
        let mut g = vec![0.0; n];
        for (i, s) in self.samples.iter().enumerate() {
            r[i] = self.model.eval(&at, s, Some(&mut g)) - c;
            for (k, v) in g.iter().enumerate() {
                j[(i, k)] = *v;
            }
            if self.level == Level::Free {
                j[(i, n)] = -1.0;
            }
        }
        (r.iter().all(|v| v.is_finite()) && j.iter().all(|v| v.is_finite())).then_some((r, j))
    }
}

impl<M: SpreadModel> LeastSquaresProblem<f64, Dyn, Dyn> for LevelProblem<'_, M> {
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
        let n = self.n();
        let at = self.model.at(&self.x.as_slice()[..n]).ok()?;
        let c = self.level_value();
        let r = DVector::from_iterator(
            self.samples.len(),
            self.samples
                .iter()
                .map(|s| self.model.eval(&at, s, None) - c),
        );
        r.iter().all(|v| v.is_finite()).then_some(r)
    }

    fn jacobian(&self) -> Option<DMatrix<f64>> {
        let (_, j) = self.evaluate()?;
        let n = self.n();
        let q = values(self.model, &self.x.as_slice()[..n], self.samples).ok()?;
        self.trace
            .borrow_mut()
            .push((crate::stats::variance(&q), self.x.as_slice()[..n].to_vec()));
        Some(j)
    }
}

/// The condition number of the column-scaled Jacobian: how well the data determine the parameters.
pub(crate) fn condition_number(j: &DMatrix<f64>) -> f64 {
    let mut scaled = j.clone();
    for mut col in scaled.column_iter_mut() {
        let norm = col.norm();
        if norm > 0.0 {
            col /= norm;
        }
    }
    let sv = scaled.singular_values();
    let max = sv.iter().copied().fold(0.0, f64::max);
    let min = sv.iter().copied().fold(f64::INFINITY, f64::min);
    if min > 0.0 {
        max / min
    } else {
        f64::INFINITY
    }
}

/// Standard errors and correlation of the parameters at the problem's current point:
/// `cov = s²·(JᵀJ)⁻¹`, `s² = Σr²/(N − p)`.
pub(crate) fn covariance<M: SpreadModel>(
    problem: &LevelProblem<'_, M>,
) -> Result<(Vec<f64>, Vec<Vec<f64>>), FitError> {
    let n = problem.n();
    let (r, j) = problem
        .evaluate()
        .ok_or_else(|| diverged("lm", 0, "the residuals at the optimum are not finite"))?;
    let dof = problem.samples.len().saturating_sub(j.ncols()).max(1);
    let s2 = r.norm_squared() / dof as f64;
    let jtj = j.transpose() * &j;
    // A pseudo-inverse through the SVD stays finite when a parameter is barely determined.
    let inv = jtj
        .clone()
        .pseudo_inverse(1e-14 * jtj.norm())
        .map_err(|e| diverged("lm", 0, e))?;
    let cov = inv * s2;
    let std_err: Vec<f64> = (0..n).map(|i| cov[(i, i)].max(0.0).sqrt()).collect();
    let correlation = (0..n)
        .map(|a| {
            (0..n)
                .map(|b| {
                    let d = std_err[a] * std_err[b];
                    if d > 0.0 {
                        cov[(a, b)] / d
                    } else if a == b {
                        1.0
                    } else {
                        0.0
                    }
                })
                .collect()
        })
        .collect();
    Ok((std_err, correlation))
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

/// Refuse problems the data cannot determine, judged by the Jacobian at the start.
pub(crate) fn check_conditioning<M: SpreadModel>(
    model: &M,
    samples: &[Vector3<f64>],
    level: Level,
    start: &[f64],
    limit: f64,
) -> Result<f64, FitError> {
    let problem = LevelProblem::new(model, samples, level, start);
    let (_, j) = problem
        .evaluate()
        .ok_or_else(|| diverged("lm", 0, "the start point gives non-finite residuals"))?;
    let condition = condition_number(&j);
    if condition > limit {
        return Err(FitError::PoorCoverage { condition, limit });
    }
    Ok(condition)
}

/// A Gauss–Newton step from `start`: the linearised solution used as the solvers' start.
pub(crate) fn linearised_start<M: SpreadModel>(
    model: &M,
    samples: &[Vector3<f64>],
    level: Level,
    start: &[f64],
) -> Vec<f64> {
    let problem = LevelProblem::new(model, samples, level, start);
    let Some((r, j)) = problem.evaluate() else {
        return start.to_vec();
    };
    let step = j.svd(true, true).solve(&(-r), 1e-12);
    match step {
        Ok(step) => {
            let next: Vec<f64> = start.iter().zip(step.iter()).map(|(x, d)| x + d).collect();
            // Keep the start only where the linearisation made things better.
            let before = values(model, start, samples).map(|q| sum_sq(&q, level));
            let after = values(model, &next, samples).map(|q| sum_sq(&q, level));
            match (before, after) {
                (Ok(b), Ok(a)) if a.is_finite() && a <= b => next,
                _ => start.to_vec(),
            }
        }
        Err(_) => start.to_vec(),
    }
}

fn sum_sq(q: &[f64], level: Level) -> f64 {
    match level {
        Level::Free => crate::stats::variance(q),
        Level::Fixed(c) => q.iter().map(|v| (v - c) * (v - c)).sum::<f64>() / q.len().max(1) as f64,
    }
}

/// Levenberg–Marquardt from `start` to convergence.
pub(crate) fn fit_lm<M: SpreadModel>(
    model: &M,
    samples: &[Vector3<f64>],
    level: Level,
    start: &[f64],
    settings: &LmSettings,
) -> Result<SpreadFit, FitError> {
    if !(settings.ftol >= 0.0
        && settings.xtol >= 0.0
        && settings.gtol >= 0.0
        && settings.patience > 0)
    {
        return Err(FitError::BadOption(
            "the LM tolerances must be zero or positive and patience at least 1".into(),
        ));
    }
    let problem = LevelProblem::new(model, samples, level, start);
    let (problem, report) = LevenbergMarquardt::new()
        .with_ftol(settings.ftol)
        .with_xtol(settings.xtol)
        .with_gtol(settings.gtol)
        .with_patience(settings.patience)
        .minimize(problem);
    let iterations = problem.trace.borrow().len();
    let termination = Termination::from_lm(&report.termination)
        .map_err(|detail| diverged("lm", iterations, detail))?;
    let n = model.n_params();
    let params = problem.x.as_slice()[..n].to_vec();
    if params.iter().any(|v| !v.is_finite()) {
        return Err(diverged("lm", iterations, "the parameters are not finite"));
    }
    let (std_err, correlation) = covariance(&problem)?;
    let level_value = problem.level_value();
    let mut trace = problem.trace.into_inner();
    if let Ok(q) = values(model, &params, samples) {
        let final_objective = crate::stats::variance(&q);
        if trace.last().map(|t| &t.1) != Some(&params) {
            trace.push((final_objective, params.clone()));
        }
    }
    Ok(SpreadFit {
        params,
        level: level_value,
        std_err,
        correlation,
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
}

/// Run the chosen method; the paper's CG gets its standard errors from the same Jacobian.
pub(crate) fn run_method<M: SpreadModel>(
    solver: &Solver<'_>,
    model: &M,
    samples: &[Vector3<f64>],
    level: Level,
    start: &[f64],
    to_reported: &[f64],
) -> Result<SpreadFit, FitError> {
    match solver.method {
        Method::Lm => {
            let start = linearised_start(model, samples, level, start);
            fit_lm(model, samples, level, &start, solver.lm)
        }
        Method::PaperCg => {
            let cg_fit = crate::paper_cg::minimise(model, samples, start, solver.cg, to_reported)?;
            let problem = LevelProblem::new(model, samples, level, &cg_fit.params);
            let (std_err, correlation) = covariance(&problem)?;
            Ok(SpreadFit {
                level: problem.level_value(),
                params: cg_fit.params,
                std_err,
                correlation,
                iterations: cg_fit.iterations,
                termination: cg_fit.termination,
                trace: cg_fit.trace,
            })
        }
    }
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

/// Refuse non-finite samples and too few of them.
pub(crate) fn check_samples(
    samples: &[Vector3<f64>],
    model: &'static str,
    params: usize,
) -> Result<(), FitError> {
    for (i, s) in samples.iter().enumerate() {
        if let Some(&value) = s.iter().find(|v| !v.is_finite()) {
            return Err(FitError::NonFinite {
                index: i + 1,
                value,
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

    fn check_jacobian<M: SpreadModel>(model: &M, level: Level, params: &[f64], what: &str) {
        let samples = crate::paper::table1();
        let mut problem = LevelProblem::new(model, &samples, level, params);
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

    #[test]
    fn condition_number_sees_a_degenerate_problem() {
        let j = DMatrix::from_row_slice(3, 2, &[1.0, 2.0, 2.0, 4.0, 3.0, 6.0]);
        assert!(condition_number(&j) > 1e12);
        let j = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, 5.0]);
        assert!((condition_number(&j) - 1.0).abs() < 1e-12);
    }
}
