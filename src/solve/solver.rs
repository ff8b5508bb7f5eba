//! What both solvers share (the one-pass LM in [`crate::lm`] and the paper's CG in
//! [`crate::paper_cg`]): the model interface, the method and termination names, how the level of
//! the variance objective is treated, and how a divergence is reported.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::error::FitError;

/// A scalar per sample whose spread over the samples a fit minimises.
pub(crate) trait SpreadModel: Sync {
    /// What is precomputed once per parameter vector (shared by the threads of a pass).
    type At: Sync;
    /// Whether the solver's passes are unrolled for this model's width (narrow models with
    /// constant widths); wide or variable models say false and take the general pass.
    const UNROLLED: bool = true;
    /// Number of model parameters (the level not counted).
    fn n_params(&self) -> usize;
    /// Precompute for one parameter vector (internal units: radians, plain numbers, nT).
    fn at(&self, params: &[f64]) -> Result<Self::At, FitError>;
    /// The scalar for one sample and, when asked, its gradient with respect to the parameters.
    fn eval(&self, at: &Self::At, sample: &Vector3<f64>, grad: Option<&mut [f64]>) -> f64;
    /// The same for sample number `index` of the fit (models with per-sample data, such as a
    /// temperature, use it); by default [`SpreadModel::eval`].
    #[inline(always)]
    fn eval_at(
        &self,
        at: &Self::At,
        index: usize,
        sample: &Vector3<f64>,
        grad: Option<&mut [f64]>,
    ) -> f64 {
        let _ = index;
        self.eval(at, sample, grad)
    }
}

/// The scalars `q_i` of all samples at one parameter vector.
pub(crate) fn values<M: SpreadModel>(
    model: &M,
    params: &[f64],
    samples: &[Vector3<f64>],
) -> Result<Vec<f64>, FitError> {
    let at = model.at(params)?;
    Ok(samples
        .iter()
        .enumerate()
        .map(|(i, s)| model.eval_at(&at, i, s, None))
        .collect())
}

/// Which optimiser a fit uses.

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// A linearised start, then Levenberg–Marquardt to convergence (the orthogonality fit's
    /// default).
    #[default]
    Lm,
    /// The paper's conjugate gradient with its empirical step matrix (a reference mode).
    PaperCg,
    /// The tilt fit's exact minimum in one pass, without iteration: the eigenvector of the
    /// smallest eigenvalue of the turn's covariance (the tilt fit's default; the tilt fit only).
    ClosedForm,
}

impl std::str::FromStr for Method {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.to_ascii_lowercase().as_str() {
            "lm" => Ok(Method::Lm),
            "paper-cg" => Ok(Method::PaperCg),
            "closed-form" => Ok(Method::ClosedForm),
            other => Err(format!(
                "unknown method \"{other}\"; use lm, paper-cg or closed-form (the tilt fit only)"
            )),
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
            Method::ClosedForm => "closed-form",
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
    /// Solved in closed form, without iteration (the exact minimum).
    ClosedForm,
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
            Termination::ClosedForm => "solved in closed form (the exact minimum, no iteration)",
        })
    }
}

/// What kind of quantity a solver parameter is: how it is reported and which domain it has.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum ParamKind {
    /// An angle: radians inside the solver, degrees in reports, domain (−90°, 90°).
    Angle,
    /// A gain: dimensionless, reported as is.
    Gain,
    /// An offset or another field value: nT, reported as is.
    Offset,
}

impl ParamKind {
    /// Reported units per internal unit (degrees per radian for an angle, else 1).
    pub(crate) fn to_reported(self) -> f64 {
        match self {
            ParamKind::Angle => 180.0 / std::f64::consts::PI,
            ParamKind::Gain | ParamKind::Offset => 1.0,
        }
    }
}

/// Why [`Method::ClosedForm`] is refused outside the tilt fit (the text of a
/// [`FitError::BadOption`]).
pub(crate) const CLOSED_FORM_TILT_ONLY: &str =
    "the closed-form method solves the tilt fit only; use --method lm or paper-cg for the orthogonality fit";

/// How the level `c` of `r_i = q_i − c` is treated.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Level<'a> {
    /// Estimated with the parameters (the variance objective).
    Free,
    /// Fixed (a reference total field), nT.
    Fixed(f64),
    /// A level that moves during the session: `c_i = known_i + Σ_k c_k τ_i^k` (a reference
    /// series, a drift polynomial, or both).
    Series(&'a LevelSeries),
}

/// A level that moves with time: what is known of it per sample, and how many polynomial
/// terms in the normalised time are fitted.
#[derive(Clone, Debug, PartialEq, Default)]
pub(crate) struct LevelSeries {
    /// The known part of each sample's level (a reference series), nT; empty = 0.
    pub known: Vec<f64>,
    /// Each sample's time normalised to −1..1 over the session; empty when `terms` ≤ 1.
    pub tau: Vec<f64>,
    /// Polynomial terms fitted: 0 (the level is known), 1 (a constant), 2 (and a drift), …
    pub terms: usize,
    /// The time at τ = 0 and the half-span (τ = (t − mid) / half), s; 0 without times.
    pub time_mid_s: f64,
    pub time_half_s: f64,
    /// What was subtracted from the reference series to give `known` (its mean in variation
    /// mode), nT.
    pub known_shift_nt: f64,
}

impl LevelSeries {
    /// The subset of the samples `left_out` does not mark.
    pub(crate) fn subset(&self, left_out: &[bool]) -> LevelSeries {
        let pick = |v: &Vec<f64>| {
            if v.is_empty() {
                Vec::new()
            } else {
                crate::solve::robust::kept(v, left_out)
            }
        };
        LevelSeries {
            known: pick(&self.known),
            tau: pick(&self.tau),
            ..*self
        }
    }

    /// The level at a sample this series was not built from (a held-out one), from its time
    /// and its reading of the reference series, with the polynomial coefficients `c`.
    pub(crate) fn at_time(&self, time_s: Option<f64>, reference_nt: Option<f64>, c: &[f64]) -> f64 {
        let tau = match (time_s, self.time_half_s > 0.0) {
            (Some(t), true) => (t - self.time_mid_s) / self.time_half_s,
            _ => 0.0,
        };
        reference_nt.map_or(0.0, |r| r - self.known_shift_nt) + self.polynomial(tau, c)
    }

    /// The level of sample `i` with the polynomial coefficients `c`.
    pub(crate) fn at(&self, i: usize, c: &[f64]) -> f64 {
        self.known.get(i).copied().unwrap_or(0.0)
            + self.polynomial(self.tau.get(i).copied().unwrap_or(0.0), c)
    }

    /// The fitted polynomial `Σ_k c_k τ^k` at the normalised time `tau`.
    fn polynomial(&self, tau: f64, c: &[f64]) -> f64 {
        let mut sum = 0.0;
        let mut pw = 1.0;
        for ck in c.iter().take(self.terms) {
            sum += ck * pw;
            pw *= tau;
        }
        sum
    }
}

impl Level<'_> {
    /// How many level parameters the solver fits.
    pub(crate) fn free_terms(&self) -> usize {
        match self {
            Level::Free => 1,
            Level::Fixed(_) => 0,
            Level::Series(s) => s.terms,
        }
    }
}

/// The most parameters the solver takes: a model's (at most 9) and the level's terms.
pub(crate) const MAX_PARAMS: usize = 16;

/// The solver's vector: the model parameters, then the level's free terms.
pub(crate) fn solver_vector(params: &[f64], level_terms: &[f64]) -> Vec<f64> {
    let mut x = params.to_vec();
    x.extend_from_slice(level_terms);
    x
}

/// Mean of `q` over the samples `left_out` does not mark (all for `None`), in one pass
/// without gradients.
pub(crate) fn mean_value<M: SpreadModel>(
    model: &M,
    params: &[f64],
    samples: &[Vector3<f64>],
    left_out: Option<&[bool]>,
) -> Result<f64, FitError> {
    let at = model.at(params)?;
    let each = |part: &[Vector3<f64>], offset: usize| -> (f64, usize) {
        let mut sum = 0.0;
        let mut kept = 0;
        for (i, s) in part.iter().enumerate() {
            if left_out.is_some_and(|m| m[offset + i]) {
                continue;
            }
            sum += model.eval_at(&at, offset + i, s, None);
            kept += 1;
        }
        (sum, kept)
    };
    let (sum, kept) = crate::parallel::fold_blocks(samples, each, |a, b| (a.0 + b.0, a.1 + b.1));
    Ok(sum / kept.max(1) as f64)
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A model whose value is the sample's number in the fit: a per-sample model's index.
    struct SampleNumber;

    impl SpreadModel for SampleNumber {
        type At = ();
        fn n_params(&self) -> usize {
            0
        }
        fn at(&self, _: &[f64]) -> Result<(), FitError> {
            Ok(())
        }
        fn eval(&self, _: &(), _: &Vector3<f64>, _: Option<&mut [f64]>) -> f64 {
            f64::NAN
        }
        fn eval_at(&self, _: &(), index: usize, _: &Vector3<f64>, _: Option<&mut [f64]>) -> f64 {
            index as f64
        }
    }

    /// In blocks in parts (a long run's), each sample keeps its number in the fit.
    #[test]
    fn the_mean_value_in_blocks_numbers_the_samples_as_one_pass() {
        let samples = vec![Vector3::new(1.0, 2.0, 3.0); 21];
        let one = mean_value(&SampleNumber, &[], &samples, None).unwrap();
        crate::parallel::force_parts(Some(3), 8);
        let two = mean_value(&SampleNumber, &[], &samples, None).unwrap();
        crate::parallel::force_parts(None, 0);
        assert_eq!((one, two), (10.0, 10.0));
    }
}
