//! The fitting engine shared by both corrections.
//!
//! Both of the paper's objectives are the variance of one scalar per sample, `q_i(p)`:
//! |B| for the orthogonality correction, the corrected Bz for the tilt correction.
//! Minimising `(1/N) Σ (q_i − q̄)²` is the least-squares problem `r_i = q_i(p) − c` with the
//! level `c` as one more (nuisance) parameter: at the optimum `c = q̄`. With a reference
//! total field `F` the level is fixed, `c = F`. This form gives Levenberg–Marquardt
//! ([`crate::lm`]) and the standard errors from the Jacobian; the paper's CG
//! ([`crate::paper_cg`]) is the reference mode. This module runs the chosen method, refuses what
//! the data cannot determine, and says what every fit reports.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::error::FitError;
use crate::solve::lm::{lm, pass, LmOutcome, LmSettings};
use crate::solve::paper_cg::PaperCgOptions;
use crate::solve::solver::Termination;
use crate::solve::solver::{
    diverged, mean_value, solver_vector, Level, Method, ParamKind, SpreadModel,
};
use crate::solve::stats::Spread;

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
    /// Variance inflation of each parameter at the end (see `Pass::inflation`).
    pub inflation: Vec<f64>,
    /// The level's fitted terms (the free level; a series' polynomial coefficients).
    pub level_terms: Vec<f64>,
    /// `JᵀJ` of `params` at the end with the level profiled out (internal units; see
    /// `Pass::profiled_information`): the near-null directions are found in it.
    pub information: nalgebra::DMatrix<f64>,
}

/// Which optimiser to run, with its settings.
pub(crate) struct Solver<'a> {
    pub method: Method,
    pub lm: &'a LmSettings,
    pub cg: &'a PaperCgOptions,
    /// Largest condition number of the start Jacobian accepted.
    pub max_condition: f64,
}

/// The problem a solver is run on: the model, its samples, the level and the start.
pub(crate) struct Problem<'a, M: SpreadModel> {
    pub model: &'a M,
    pub samples: &'a [Vector3<f64>],
    /// The samples a robust refit leaves out (`None`: none): the others are fitted where they
    /// are, numbered as among all (LM only; the paper's CG takes a copy of the kept ones).
    pub left_out: Option<&'a [bool]>,
    pub level: Level<'a>,
    /// Start, internal units.
    pub start: &'a [f64],
    /// The kind of each parameter (how it is reported, which domain it has).
    pub kinds: &'a [ParamKind],
}

impl<M: SpreadModel> Problem<'_, M> {
    /// The samples fitted.
    fn kept(&self) -> usize {
        self.left_out.map_or(self.samples.len(), |m| {
            m.iter().filter(|&&out| !out).count()
        })
    }

    fn to_reported(&self) -> Vec<f64> {
        self.kinds.iter().map(|k| k.to_reported()).collect()
    }
    /// The level's start terms at `params`: the mean for a free level; for a series, the
    /// mean of `q − known` as the constant and zeros for the drift terms.
    fn level_start(&self, params: &[f64]) -> Result<Vec<f64>, FitError> {
        match self.level {
            Level::Free => Ok(vec![mean_value(
                self.model,
                params,
                self.samples,
                self.left_out,
            )?]),
            Level::Fixed(_) => Ok(Vec::new()),
            Level::Series(s) => {
                let q = crate::solve::solver::values(self.model, params, self.samples)?;
                let mut terms = vec![0.0; s.terms];
                if let Some(c0) = terms.first_mut() {
                    let n = self.kept().max(1) as f64;
                    *c0 = q
                        .iter()
                        .enumerate()
                        .filter(|&(i, _)| crate::solve::robust::is_kept(self.left_out, i))
                        .map(|(i, q)| q - s.at(i, &[]))
                        .sum::<f64>()
                        / n;
                }
                Ok(terms)
            }
        }
    }

    /// The mean level over the samples with the fitted terms, nT.
    fn mean_level(&self, terms: &[f64]) -> f64 {
        match self.level {
            Level::Free => terms[0],
            Level::Fixed(c) => c,
            Level::Series(s) => {
                let n = self.kept().max(1) as f64;
                (0..self.samples.len())
                    .filter(|&i| crate::solve::robust::is_kept(self.left_out, i))
                    .map(|i| s.at(i, terms))
                    .sum::<f64>()
                    / n
            }
        }
    }
}

/// Refuse what the data cannot determine (judged by the conditioning at the start), then run
/// the chosen method from the start; the paper's CG gets its standard errors from the same sums.
pub(crate) fn run_method<M: SpreadModel>(
    solver: &Solver<'_>,
    problem: &Problem<'_, M>,
) -> Result<SpreadFit, FitError> {
    let s = solver.lm;
    let damping_ok = s.initial_damping > 0.0 && s.max_damping > s.initial_damping;
    let tolerances_ok = s.ftol >= 0.0 && s.xtol >= 0.0 && s.gtol >= 0.0 && s.max_iterations > 0;
    if !(tolerances_ok && damping_ok && (0.0..1.0).contains(&s.covariance_cutoff)) {
        return Err(FitError::BadOption(
            "the LM tolerances must be zero or positive, max_iterations at least 1, the damping limits positive and increasing, and the covariance cutoff in [0, 1)".into(),
        ));
    }
    if solver.method == Method::PaperCg && matches!(problem.level, Level::Series(_)) {
        return Err(FitError::BadOption(
            "the paper-cg method fits the paper's variance objective; a reference series or a drift term needs the lm method".into(),
        ));
    }
    let x0 = solver_vector(problem.start, &problem.level_start(problem.start)?);
    if problem.left_out.is_some() && solver.method != Method::Lm {
        return Err(FitError::BadOption(
            "a refit through a mask is run by the lm method only".into(),
        ));
    }
    let first = pass(
        problem.model,
        problem.samples,
        problem.level,
        &x0,
        problem.left_out,
    )?;
    let condition = first.condition_number();
    if condition.is_nan() || condition > solver.max_condition {
        return Err(FitError::PoorCoverage {
            condition,
            limit: solver.max_condition,
        });
    }
    let fit = match solver.method {
        Method::Lm => run_lm(solver, problem, x0, first, condition)?,
        Method::PaperCg => run_paper_cg(solver, problem, condition)?,
        Method::ClosedForm => {
            return Err(FitError::BadOption(
                crate::solve::solver::CLOSED_FORM_TILT_ONLY.into(),
            ))
        }
    };
    check_result(&fit, solver.method, problem.kinds)?;
    Ok(fit)
}

fn run_lm<M: SpreadModel>(
    solver: &Solver<'_>,
    problem: &Problem<'_, M>,
    x0: Vec<f64>,
    first: crate::solve::lm::Pass,
    condition: f64,
) -> Result<SpreadFit, FitError> {
    let n = problem.model.n_params();
    let LmOutcome {
        x,
        last,
        iterations,
        termination,
        trace,
    } = lm(
        problem.model,
        problem.samples,
        problem.left_out,
        problem.level,
        x0,
        first,
        solver.lm,
    )?;
    if x.iter().any(|v| !v.is_finite()) {
        return Err(diverged("lm", iterations, "the parameters are not finite"));
    }
    let (std_err, correlation) =
        last.covariance(n, last.ssr, problem.kept(), solver.lm.covariance_cutoff);
    let level_terms = x[n..].to_vec();
    Ok(SpreadFit {
        params: x[..n].to_vec(),
        level: problem.mean_level(&level_terms),
        level_terms,
        std_err,
        correlation,
        iterations,
        termination,
        trace,
        condition,
        inflation: last.inflation(n),
        information: last.profiled_information(n),
    })
}

fn run_paper_cg<M: SpreadModel>(
    solver: &Solver<'_>,
    problem: &Problem<'_, M>,
    condition: f64,
) -> Result<SpreadFit, FitError> {
    let n = problem.model.n_params();
    let to_reported = problem.to_reported();
    let cg = crate::solve::paper_cg::minimise(
        problem.model,
        problem.samples,
        problem.start,
        solver.cg,
        &to_reported,
    )?;
    let level_terms = problem.level_start(&cg.params)?;
    let level = problem.mean_level(&level_terms);
    let at_end = pass(
        problem.model,
        problem.samples,
        problem.level,
        &solver_vector(&cg.params, &level_terms),
        None,
    )?;
    let (std_err, correlation) = at_end.covariance(
        n,
        at_end.ssr,
        problem.samples.len(),
        solver.lm.covariance_cutoff,
    );
    Ok(SpreadFit {
        params: cg.params,
        level,
        std_err,
        correlation,
        iterations: cg.iterations,
        termination: cg.termination,
        trace: cg.trace,
        condition,
        inflation: at_end.inflation(n),
        information: at_end.profiled_information(n),
        level_terms,
    })
}

/// A result is returned only if every number in it is finite and every angle lies in
/// (−90°, 90°), the domain of the paper's models.
pub(crate) fn check_result(
    fit: &SpreadFit,
    method: Method,
    kinds: &[ParamKind],
) -> Result<(), FitError> {
    for (v, kind) in fit.params.iter().zip(kinds) {
        let reported = v * kind.to_reported();
        if !reported.is_finite() || (*kind == ParamKind::Angle && reported.abs() >= 90.0) {
            return Err(diverged(
                method.name(),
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
            method.name(),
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

/// Refuse non-finite samples, components beyond `limit_nt` (no magnetometer reads them: wrong
/// units or a mis-chosen column), and fewer samples than `params + 1`.
pub(crate) fn check_samples(
    samples: &[Vector3<f64>],
    model: &'static str,
    params: usize,
    limit_nt: f64,
) -> Result<(), FitError> {
    let checked = check_values(samples, limit_nt)?;
    check_count_and_zeros(samples, checked, model, params)
}

/// [`check_samples`] after [`check_values`]: enough samples, and none all zeros.
fn check_count_and_zeros(
    samples: &[Vector3<f64>],
    checked: CheckedValues,
    model: &'static str,
    params: usize,
) -> Result<(), FitError> {
    let need = params + 1;
    if samples.len() < need {
        return Err(FitError::TooFewSamples {
            model,
            need,
            got: samples.len(),
        });
    }
    if checked.any_zero {
        if let Some(i) = samples.iter().position(|s| *s == Vector3::zeros()) {
            return Err(FitError::ZeroSample { index: i + 1 });
        }
    }
    Ok(())
}

/// What [`check_values`] found of samples whose values it accepted: whether any is all zeros
/// (found in the same pass). A robust fit checks the values once and gives this to each
/// round's fit, which then needs no pass of its own ([`check_fitted`]).
#[derive(Clone, Copy, Debug)]
pub(crate) struct CheckedValues {
    pub any_zero: bool,
}

/// One pass without a branch per sample (the passes over 10⁶ samples are bound by memory):
/// whether every component is finite and within `limit_nt` (`|v| ≤ limit` fails for NaN and
/// ±∞), and whether any sample is all zeros. The sample at fault is looked for only when there
/// is one.
fn survey_values(samples: &[Vector3<f64>], limit_nt: f64) -> (bool, bool) {
    // An infinite limit must still refuse ±∞ (`∞ ≤ ∞` holds): compare with the largest finite.
    let limit = limit_nt.min(f64::MAX);
    let each = |part: &[Vector3<f64>], _: usize| {
        part.iter().fold((true, false), |(ok, zero), s| {
            (
                ok & (s.x.abs() <= limit) & (s.y.abs() <= limit) & (s.z.abs() <= limit),
                zero | ((s.x == 0.0) & (s.y == 0.0) & (s.z == 0.0)),
            )
        })
    };
    crate::parallel::fold_blocks(samples, each, |a, b| (a.0 & b.0, a.1 | b.1))
}

/// The samples a fit is given, checked: every one by [`check_samples`] (`None`), or by its
/// count and zeros when `checked` says that [`check_values`] accepted them already, or those
/// a robust round's mask keeps by [`check_kept`]. Their number.
pub(crate) fn check_fitted(
    samples: &[Vector3<f64>],
    left_out: Option<&[bool]>,
    checked: Option<CheckedValues>,
    model: &'static str,
    params: usize,
    limit_nt: f64,
) -> Result<usize, FitError> {
    match (left_out, checked) {
        (Some(m), checked) => check_kept(samples, m, checked, model, params),
        (None, Some(c)) => check_count_and_zeros(samples, c, model, params).map(|()| samples.len()),
        (None, None) => check_samples(samples, model, params, limit_nt).map(|()| samples.len()),
    }
}

/// [`check_samples`] of the samples `left_out` does not mark, whose values were checked
/// already ([`check_values`]): enough of them, and none all zeros (looked for only when
/// `checked` does not say there is none). Their number.
pub(crate) fn check_kept(
    samples: &[Vector3<f64>],
    left_out: &[bool],
    checked: Option<CheckedValues>,
    model: &'static str,
    params: usize,
) -> Result<usize, FitError> {
    if left_out.len() != samples.len() {
        return Err(FitError::BadOption(
            "the left-out mask and the samples differ in length".into(),
        ));
    }
    let (kept, zero) = if checked.is_some_and(|c| !c.any_zero) {
        (left_out.iter().filter(|&&out| !out).count(), None)
    } else {
        let (mut kept, mut zero) = (0, None);
        for (i, (s, &out)) in samples.iter().zip(left_out).enumerate() {
            if !out {
                kept += 1;
                if zero.is_none() && *s == Vector3::zeros() {
                    zero = Some(i);
                }
            }
        }
        (kept, zero)
    };
    // in check_samples' order: the count, then a zero sample
    let need = params + 1;
    if kept < need {
        return Err(FitError::TooFewSamples {
            model,
            need,
            got: kept,
        });
    }
    match zero {
        Some(i) => Err(FitError::ZeroSample { index: i + 1 }),
        None => Ok(kept),
    }
}

/// Refuse non-finite samples and components beyond `limit_nt`.
pub(crate) fn check_values(
    samples: &[Vector3<f64>],
    limit_nt: f64,
) -> Result<CheckedValues, FitError> {
    let (all_within, any_zero) = survey_values(samples, limit_nt);
    if !all_within {
        refuse_bad_value(samples, limit_nt)?;
    }
    Ok(CheckedValues { any_zero })
}

/// The refusal of the first sample with a non-finite component or one beyond `limit_nt`.
fn refuse_bad_value(samples: &[Vector3<f64>], limit_nt: f64) -> Result<(), FitError> {
    for (i, s) in samples.iter().enumerate() {
        if let Some(&value) = s.iter().find(|v| !v.is_finite()) {
            return Err(FitError::NonFinite {
                index: i + 1,
                value,
            });
        }
        if let Some(&value) = s.iter().find(|v| v.abs() > limit_nt) {
            return Err(FitError::ImplausibleValue {
                index: i + 1,
                value,
                limit: limit_nt,
            });
        }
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
pub(crate) fn reported_trace(trace: &[(f64, Vec<f64>)], kinds: &[ParamKind]) -> Vec<TraceStep> {
    trace
        .iter()
        .enumerate()
        .map(|(iteration, (objective_nt2, p))| TraceStep {
            iteration,
            objective_nt2: *objective_nt2,
            params: p
                .iter()
                .zip(kinds)
                .map(|(v, k)| v * k.to_reported())
                .collect(),
        })
        .collect()
}

#[cfg(test)]
mod tests;
