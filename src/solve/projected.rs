//! A fit held off the combinations of parameters the samples do not determine.
//!
//! Where the samples leave a combination of the parameters undetermined (a level turn: a tilt
//! of X toward Z moves |B| as an offset of X does, because Z hardly changes), fixing whole
//! parameters either leaves the combination free (its σ huge, its value wherever the solver
//! wandered) or fixes more than the samples leave open (a gain the turn determines, with
//! standard errors that are no longer honest). Instead:
//!
//! 1. the information of the model's parameters, `I = JᵀJ` with the level profiled out, is
//!    scaled to a unit diagonal, `R = D⁻¹·I·D⁻¹` with `D = √diag(I)`;
//! 2. its eigenvectors with an eigenvalue below `min_information` are the *near-null
//!    directions* (for two parameters whose information correlation is ρ, the eigenvalue is
//!    `1 − |ρ|`, about half the inverse of their variance inflation);
//! 3. the fit is run again in the other directions only, `p = p₀ + D⁻¹·V·q` (`V` the other
//!    eigenvectors): `p₀` is the fit without any held, with each near-null combination moved
//!    to its value at a nominal point (the caller's: gains 1), so that the combinations are
//!    held there and not wherever the solver wandered along them;
//! 4. the covariance is mapped back, `Σₚ = (D⁻¹V)·Σ_q·(D⁻¹V)ᵀ`: each parameter's σ is what
//!    the samples determine of it once those combinations are held (zero along them).

use nalgebra::{DMatrix, DVector, Vector3};

use crate::error::FitError;
use crate::solve::fit::{run_method, Problem, Solver, SpreadFit};
use crate::solve::lm::std_err_and_correlation;
use crate::solve::solver::{ParamKind, SpreadModel, MAX_PARAMS};

/// A combination of the parameters the samples do not determine.
#[derive(Clone, Debug, PartialEq)]
pub struct NearNullDirection {
    /// The combination, a unit vector in the scaled parameters `D·p` (one weight a parameter).
    pub weights: Vec<f64>,
    /// Its eigenvalue in the scaled information (1 for a parameter no other mimics).
    pub information: f64,
}

impl NearNullDirection {
    /// The parameters that carry the combination: those whose weight is at least
    /// `min_weight` of the largest, largest first.
    pub fn main_parameters(&self, min_weight: f64) -> Vec<usize> {
        let max = self.weights.iter().fold(0.0f64, |m, w| m.max(w.abs()));
        let mut main: Vec<usize> = (0..self.weights.len())
            .filter(|&k| self.weights[k].abs() >= min_weight * max && max > 0.0)
            .collect();
        main.sort_by(|&a, &b| self.weights[b].abs().total_cmp(&self.weights[a].abs()));
        main
    }
}

/// The eigen-decomposition of the scaled information: the near-null directions and the others.
pub(crate) struct Directions {
    /// `√diag(I)` (1 where a parameter has no information at all).
    scales: Vec<f64>,
    /// The near-null directions.
    pub(crate) near_null: Vec<NearNullDirection>,
    /// The other eigenvectors (columns, scaled parameters) and their eigenvalues.
    free: DMatrix<f64>,
    free_information: Vec<f64>,
}

/// The directions of `information` (the model's parameters, level profiled out) whose scaled
/// eigenvalue is below `min_information` and whose weights (a unit vector in the scaled
/// parameters) `hold` accepts (none when every one is above it).
pub(crate) fn near_null_directions(
    information: &DMatrix<f64>,
    min_information: f64,
    hold: impl Fn(&[f64]) -> bool,
) -> Directions {
    let n = information.nrows();
    let scales: Vec<f64> = (0..n)
        .map(|a| {
            let d = information[(a, a)].max(0.0).sqrt();
            if d > 0.0 && d.is_finite() {
                d
            } else {
                1.0
            }
        })
        .collect();
    let scaled = DMatrix::from_fn(n, n, |a, b| information[(a, b)] / (scales[a] * scales[b]));
    let eig = scaled.symmetric_eigen();
    let (mut near_null, mut free_cols, mut free_information) = (Vec::new(), Vec::new(), Vec::new());
    for (k, &l) in eig.eigenvalues.iter().enumerate() {
        let v: DVector<f64> = eig.eigenvectors.column(k).into_owned();
        let weights: Vec<f64> = v.iter().copied().collect();
        if (l.is_nan() || l < min_information) && hold(&weights) {
            // (a sign that makes the largest weight positive: the same combination every run)
            let big = v
                .iter()
                .copied()
                .fold(0.0f64, |m, w| if w.abs() > m.abs() { w } else { m });
            let sign = if big < 0.0 { -1.0 } else { 1.0 };
            near_null.push(NearNullDirection {
                weights: v.iter().map(|w| sign * w).collect(),
                information: l.max(0.0),
            });
        } else {
            free_cols.push(v);
            free_information.push(l);
        }
    }
    near_null.sort_by(|a, b| a.information.total_cmp(&b.information));
    let free = if free_cols.is_empty() {
        DMatrix::zeros(n, 0)
    } else {
        DMatrix::from_columns(&free_cols)
    };
    Directions {
        scales,
        near_null,
        free,
        free_information,
    }
}

impl Directions {
    /// The variance inflation each parameter keeps once the near-null directions are held:
    /// `Σ_free v_k²/λ` (the diagonal of the scaled inverse information within the free space).
    pub(crate) fn held_inflation(&self) -> Vec<f64> {
        (0..self.free.nrows())
            .map(|a| {
                (0..self.free.ncols())
                    .map(|j| {
                        // (a direction with no information leaves its parameters unbounded)
                        let l = self.free_information[j];
                        if l > 0.0 {
                            self.free[(a, j)].powi(2) / l
                        } else if self.free[(a, j)] == 0.0 {
                            0.0
                        } else {
                            f64::INFINITY
                        }
                    })
                    .sum()
            })
            .collect()
    }

    /// The same with `more` parameters after the model's, each free on its own (a model's
    /// extra terms fitted beside it; their inflation is reported as 1).
    pub(crate) fn with_more_free(&self, more: usize) -> Self {
        let (n, m) = self.free.shape();
        let mut free = DMatrix::zeros(n + more, m + more);
        free.view_mut((0, 0), (n, m)).copy_from(&self.free);
        for k in 0..more {
            free[(n + k, m + k)] = 1.0;
        }
        let mut scales = self.scales.clone();
        scales.extend(std::iter::repeat_n(1.0, more));
        let mut free_information = self.free_information.clone();
        free_information.extend(std::iter::repeat_n(1.0, more));
        Self {
            scales,
            near_null: self
                .near_null
                .iter()
                .map(|d| NearNullDirection {
                    weights: d
                        .weights
                        .iter()
                        .copied()
                        .chain(std::iter::repeat_n(0.0, more))
                        .collect(),
                    information: d.information,
                })
                .collect(),
            free,
            free_information,
        }
    }

    /// The free directions in the model's parameters, `D⁻¹·V` (n × m).
    fn basis(&self) -> DMatrix<f64> {
        let mut b = self.free.clone();
        for (a, d) in self.scales.iter().enumerate() {
            b.row_mut(a).unscale_mut(*d);
        }
        b
    }

    /// `point` with each near-null combination moved to its value at `nominal` (and nothing
    /// else moved): `p − Σ D⁻¹·w·(wᵀ·D·(p − nominal))`. Where a combination is held matters
    /// (the samples barely tell, so a fit wanders along it: a common scale of 3.3 on a level
    /// turn); the nominal sensor's (gains 1) is the one a user expects.
    pub(crate) fn held_at(&self, point: &[f64], nominal: &[f64]) -> Vec<f64> {
        let mut p = point.to_vec();
        for d in &self.near_null {
            let along: f64 = (0..p.len())
                .map(|a| d.weights[a] * self.scales[a] * (point[a] - nominal[a]))
                .sum();
            for (a, pa) in p.iter_mut().enumerate() {
                *pa -= d.weights[a] / self.scales[a] * along;
            }
        }
        p
    }

    /// `Vᵀ·D` (m × n), the left inverse of [`Directions::basis`].
    fn left_inverse(&self) -> DMatrix<f64> {
        let mut b = self.free.transpose();
        for (a, d) in self.scales.iter().enumerate() {
            b.column_mut(a).scale_mut(*d);
        }
        b
    }
}

/// A model whose parameters are `q`, with `p = origin + basis·q` given to `inner`.
struct Held<'a, M: SpreadModel> {
    inner: &'a M,
    origin: &'a [f64],
    basis: &'a DMatrix<f64>,
}

impl<M: SpreadModel> Held<'_, M> {
    fn params(&self, q: &[f64]) -> Vec<f64> {
        let mut p = self.origin.to_vec();
        for (j, qj) in q.iter().enumerate() {
            for (a, pa) in p.iter_mut().enumerate() {
                *pa += self.basis[(a, j)] * qj;
            }
        }
        p
    }

    #[inline(always)]
    fn chain(&self, grad_p: &[f64], grad_q: &mut [f64]) {
        for (j, g) in grad_q.iter_mut().enumerate() {
            *g = (0..grad_p.len())
                .map(|a| self.basis[(a, j)] * grad_p[a])
                .sum();
        }
    }
}

impl<M: SpreadModel> SpreadModel for Held<'_, M> {
    type At = M::At;
    const UNROLLED: bool = false;

    fn n_params(&self) -> usize {
        self.basis.ncols()
    }

    fn at(&self, q: &[f64]) -> Result<M::At, FitError> {
        self.inner.at(&self.params(q))
    }

    fn eval(&self, at: &M::At, sample: &Vector3<f64>, grad: Option<&mut [f64]>) -> f64 {
        self.eval_at(at, 0, sample, grad)
    }

    #[inline(always)]
    fn eval_at(
        &self,
        at: &M::At,
        index: usize,
        sample: &Vector3<f64>,
        grad: Option<&mut [f64]>,
    ) -> f64 {
        match grad {
            None => self.inner.eval_at(at, index, sample, None),
            Some(g) => {
                let n = self.origin.len();
                let mut grad_p = [0.0; MAX_PARAMS];
                let v = self
                    .inner
                    .eval_at(at, index, sample, Some(&mut grad_p[..n]));
                self.chain(&grad_p[..n], g);
                v
            }
        }
    }
}

/// `problem` fitted with the near-null directions of `directions` held at their values at
/// `origin` (see [`Directions::held_at`]), the others started there (see the module's doc);
/// the fit is reported in the model's parameters, as [`run_method`]'s.
pub(crate) fn run_held<M: SpreadModel>(
    solver: &Solver<'_>,
    problem: &Problem<'_, M>,
    directions: &Directions,
    origin: &[f64],
) -> Result<SpreadFit, FitError> {
    let basis = directions.basis();
    let held = Held {
        inner: problem.model,
        origin,
        basis: &basis,
    };
    let m = basis.ncols();
    let start = vec![0.0; m];
    // (the combinations have no reported unit or domain: the model's are checked below)
    let kinds = vec![ParamKind::Gain; m];
    let fit = run_method(
        solver,
        &Problem {
            model: &held,
            samples: problem.samples,
            left_out: problem.left_out,
            level: problem.level,
            start: &start,
            kinds: &kinds,
        },
    )?;
    let params = held.params(&fit.params);
    let cov_q = DMatrix::from_fn(m, m, |a, b| {
        fit.correlation[a][b] * fit.std_err[a] * fit.std_err[b]
    });
    let cov = &basis * cov_q * basis.transpose();
    let n = params.len();
    let (std_err, correlation) = std_err_and_correlation(n, |a, b| cov[(a, b)]);
    let trace = fit
        .trace
        .iter()
        .map(|(objective, q)| (*objective, held.params(q)))
        .collect();
    // (the information in the model's parameters within the free directions, zero along the
    // held ones: `B⁺ᵀ·I_q·B⁺` with `B⁺ = Vᵀ·D` the left inverse of the basis)
    let left_inverse = directions.left_inverse();
    let information = left_inverse.transpose() * &fit.information * left_inverse;
    let fit = SpreadFit {
        params,
        std_err,
        correlation,
        trace,
        inflation: directions.held_inflation(),
        information,
        ..fit
    };
    crate::solve::fit::check_result(&fit, solver.method, problem.kinds)?;
    Ok(fit)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lm::LmSettings;
    use crate::paper_cg::PaperCgOptions;
    use crate::solve::solver::{Level, Method};

    /// `q = (a + b)·x + c·y − z`: only a + b is determined, a − b is not.
    struct TwoAlike;

    impl SpreadModel for TwoAlike {
        type At = [f64; 3];
        const UNROLLED: bool = false;
        fn n_params(&self) -> usize {
            3
        }
        fn at(&self, p: &[f64]) -> Result<[f64; 3], FitError> {
            Ok([p[0], p[1], p[2]])
        }
        fn eval(&self, p: &[f64; 3], s: &Vector3<f64>, grad: Option<&mut [f64]>) -> f64 {
            if let Some(g) = grad {
                g.copy_from_slice(&[s.x, s.x, s.y]);
            }
            (p[0] + p[1]) * s.x + p[2] * s.y - s.z
        }
    }

    #[test]
    fn the_undetermined_combination_is_held_and_the_rest_fitted() {
        // samples whose z is 3·x − 2·y + 7, with a little noise: a + b = 3, c = −2
        let samples: Vec<Vector3<f64>> = (0..50)
            .map(|i| {
                let t = f64::from(i);
                let (x, y) = ((0.7 * t).sin(), (1.3 * t).cos());
                Vector3::new(x, y, 3.0 * x - 2.0 * y + 7.0 + 1e-3 * (2.1 * t).sin())
            })
            .collect();
        let lm = LmSettings::default();
        let cg = PaperCgOptions::default();
        let solver = Solver {
            method: Method::Lm,
            lm: &lm,
            cg: &cg,
            max_condition: f64::INFINITY,
        };
        let kinds = [ParamKind::Gain; 3];
        let start = [1.0, 1.0, 0.0];
        let problem = Problem {
            model: &TwoAlike,
            samples: &samples,
            left_out: None,
            level: Level::Free,
            start: &start,
            kinds: &kinds,
        };
        // the information of a + b and c: a − b has none
        let mut info = DMatrix::zeros(3, 3);
        for s in &samples {
            let g = [s.x, s.x, s.y];
            for a in 0..3 {
                for b in 0..3 {
                    info[(a, b)] += g[a] * g[b];
                }
            }
        }
        let d = near_null_directions(&info, 1e-6, |_| true);
        assert_eq!(d.near_null.len(), 1);
        let w = &d.near_null[0].weights;
        assert!((w[0] + w[1]).abs() < 1e-9 && w[2].abs() < 1e-9, "{w:?}");
        assert_eq!(d.near_null[0].main_parameters(0.3).len(), 2);
        // held where a = b (a nominal of 2, 2): the fit leaves a − b there
        let origin = d.held_at(&[2.5, 1.5, 0.0], &[2.0, 2.0, 0.0]);
        assert!((origin[0] - origin[1]).abs() < 1e-12, "{origin:?}");
        let fit = run_held(&solver, &problem, &d, &origin).unwrap();
        let p = &fit.params;
        assert!((p[0] - p[1]).abs() < 1e-9, "{p:?}");
        assert!(
            (p[0] + p[1] - 3.0).abs() < 1e-3 && (p[2] + 2.0).abs() < 1e-3,
            "{p:?}"
        );
        assert!((fit.level + 7.0).abs() < 1e-3, "level {}", fit.level);
        // nothing about a − b is claimed: a and b move together, fully correlated
        assert!((fit.correlation[0][1] - 1.0).abs() < 1e-9);
        assert!(fit.std_err[0] > 0.0 && fit.std_err[2] > 0.0);
    }
}
