//! The orthogonality (non-orthogonal axes) correction.
//!
//! Z is the reference axis. In the ideal orthogonal frame the sensor's axes are
//! `e_z = (0, 0, 1)`, `e_x = (cos α, 0, −sin α)` (X lies in the XOZ plane) and
//! `e_y = (sin γ, √(1 − sin²β − sin²γ), sin β)`. With `A` the matrix whose rows are
//! e_x, e_y, e_z, gains `K = diag(kx, ky, kz)` and offsets `o` (nT), a raw reading is
//! `B1 = K·A·B + o` and the correction is `B = A⁻¹·K⁻¹·(B1 − o)`.
//! The paper's "angles" model is the special case `K = I`, `o = 0`.

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

use crate::error::FitError;
use crate::fit::SpreadModel;

/// Which orthogonality model is fitted.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum OrthogonalityModelKind {
    /// The paper's three non-orthogonality angles (α, β, γ); unit gains, no offsets.
    #[default]
    Angles,
    /// Angles, per-axis gains and offsets (a Merayo-style scalar calibration).
    Full,
}

impl OrthogonalityModelKind {
    /// A name for messages ("angles model", "full model").
    #[must_use]
    pub fn describe(self) -> &'static str {
        match self {
            OrthogonalityModelKind::Angles => "angles model",
            OrthogonalityModelKind::Full => "full model",
        }
    }
}

impl std::str::FromStr for OrthogonalityModelKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.to_ascii_lowercase().as_str() {
            "angles" => Ok(Self::Angles),
            "full" => Ok(Self::Full),
            other => Err(format!(
                "unknown orthogonality model \"{other}\"; use angles or full"
            )),
        }
    }
}

/// The parameters of the orthogonality correction.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct OrthogonalityModel {
    /// Which model these parameters belong to ("model" in JSON, as in the document).
    #[serde(rename = "model")]
    pub kind: OrthogonalityModelKind,
    /// α: angle of the X axis out of the XOY plane, towards −Z, degrees.
    pub alpha_deg: f64,
    /// β: angle of the Y axis out of the XOY plane, towards +Z, degrees.
    pub beta_deg: f64,
    /// γ: angle of the Y axis towards +X in the XOY plane, degrees.
    pub gamma_deg: f64,
    /// Gains (kx, ky, kz), dimensionless; all 1 for the angles model.
    pub gains: [f64; 3],
    /// Offsets (ox, oy, oz) added by the sensor, nT; all 0 for the angles model.
    pub offsets_nt: [f64; 3],
}

impl OrthogonalityModel {
    /// The identity correction of a model kind.
    #[must_use]
    pub fn identity(kind: OrthogonalityModelKind) -> Self {
        Self {
            kind,
            alpha_deg: 0.0,
            beta_deg: 0.0,
            gamma_deg: 0.0,
            gains: [1.0; 3],
            offsets_nt: [0.0; 3],
        }
    }

    /// The paper's angles model with the given angles (degrees).
    #[must_use]
    pub fn angles(alpha_deg: f64, beta_deg: f64, gamma_deg: f64) -> Self {
        Self {
            alpha_deg,
            beta_deg,
            gamma_deg,
            ..Self::identity(OrthogonalityModelKind::Angles)
        }
    }

    /// The axis matrix `A` (rows e_x, e_y, e_z).
    ///
    /// # Errors
    /// [`FitError::InvalidModel`] when sin²β + sin²γ ≥ 1 or an angle is not finite.
    pub fn axis_matrix(&self) -> Result<Matrix3<f64>, FitError> {
        axis_matrix_rad(
            self.alpha_deg.to_radians(),
            self.beta_deg.to_radians(),
            self.gamma_deg.to_radians(),
        )
        .map(|(a, _)| a)
    }

    /// The sensor matrix `K·A`: what the sensor does to the true field.
    ///
    /// # Errors
    /// As [`OrthogonalityModel::axis_matrix`].
    pub fn sensor_matrix(&self) -> Result<Matrix3<f64>, FitError> {
        Ok(Matrix3::from_diagonal(&Vector3::from(self.gains)) * self.axis_matrix()?)
    }

    /// The correction matrix `(K·A)⁻¹`, applied after subtracting the offsets.
    ///
    /// # Errors
    /// [`FitError::InvalidModel`] when the parameters are outside the model's domain
    /// or the sensor matrix is singular (a zero gain).
    pub fn correction_matrix(&self) -> Result<Matrix3<f64>, FitError> {
        let m = self.sensor_matrix()?;
        m.try_inverse()
            .filter(|inv| inv.iter().all(|v| v.is_finite()))
            .ok_or_else(|| {
                FitError::InvalidModel(format!(
                    "the sensor matrix is singular (gains {:?})",
                    self.gains
                ))
            })
    }

    /// Correct raw readings (nT): `B = (K·A)⁻¹·(B1 − o)`.
    ///
    /// # Errors
    /// As [`OrthogonalityModel::correction_matrix`].
    pub fn correct(&self, raw: &[Vector3<f64>]) -> Result<Vec<Vector3<f64>>, FitError> {
        let inv = self.correction_matrix()?;
        let o = Vector3::from(self.offsets_nt);
        Ok(raw.iter().map(|b| inv * (b - o)).collect())
    }

    /// What the sensor would read for true fields `b` (nT): `B1 = K·A·B + o`.
    ///
    /// # Errors
    /// As [`OrthogonalityModel::axis_matrix`].
    pub fn distort(&self, b: &[Vector3<f64>]) -> Result<Vec<Vector3<f64>>, FitError> {
        let m = self.sensor_matrix()?;
        let o = Vector3::from(self.offsets_nt);
        Ok(b.iter().map(|v| m * v + o).collect())
    }
}

/// `A` and its derivatives with respect to α, β, γ (radians).
fn axis_matrix_rad(
    alpha: f64,
    beta: f64,
    gamma: f64,
) -> Result<(Matrix3<f64>, [Matrix3<f64>; 3]), FitError> {
    let (sa, ca) = alpha.sin_cos();
    let (sb, cb) = beta.sin_cos();
    let (sg, cg) = gamma.sin_cos();
    let rest = 1.0 - sb * sb - sg * sg;
    if rest.is_nan() || rest <= 0.0 || !alpha.is_finite() {
        return Err(FitError::InvalidModel(format!(
            "sin²β + sin²γ must be below 1 (β = {:.3} deg, γ = {:.3} deg)",
            beta.to_degrees(),
            gamma.to_degrees()
        )));
    }
    let s = rest.sqrt();
    #[rustfmt::skip]
    let a = Matrix3::new(
        ca, 0.0, -sa,
        sg, s, sb,
        0.0, 0.0, 1.0,
    );
    #[rustfmt::skip]
    let d_alpha = Matrix3::new(
        -sa, 0.0, -ca,
        0.0, 0.0, 0.0,
        0.0, 0.0, 0.0,
    );
    #[rustfmt::skip]
    let d_beta = Matrix3::new(
        0.0, 0.0, 0.0,
        0.0, -sb * cb / s, cb,
        0.0, 0.0, 0.0,
    );
    #[rustfmt::skip]
    let d_gamma = Matrix3::new(
        0.0, 0.0, 0.0,
        cg, -sg * cg / s, 0.0,
        0.0, 0.0, 0.0,
    );
    Ok((a, [d_alpha, d_beta, d_gamma]))
}

/// One parameter of the orthogonality model, as the solvers see it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum OrthoParam {
    Alpha,
    Beta,
    Gamma,
    Gain(usize),
    Offset(usize),
}

impl OrthoParam {
    /// The name used in reports, with its unit.
    pub(crate) fn name(self) -> &'static str {
        match self {
            OrthoParam::Alpha => "alpha_deg",
            OrthoParam::Beta => "beta_deg",
            OrthoParam::Gamma => "gamma_deg",
            OrthoParam::Gain(0) => "kx",
            OrthoParam::Gain(1) => "ky",
            OrthoParam::Gain(_) => "kz",
            OrthoParam::Offset(0) => "ox_nt",
            OrthoParam::Offset(1) => "oy_nt",
            OrthoParam::Offset(_) => "oz_nt",
        }
    }

    /// Internal (radians, plain) to reported units (degrees, plain).
    pub(crate) fn to_reported(self) -> f64 {
        match self {
            OrthoParam::Alpha | OrthoParam::Beta | OrthoParam::Gamma => {
                180.0 / std::f64::consts::PI
            }
            _ => 1.0,
        }
    }
}

/// The orthogonality model with some of its parameters free, as a [`SpreadModel`] of |B|.
/// The free parameters are always α, β, γ, then the free gains, then the offsets (`for_kind`).
#[derive(Clone, Debug)]
pub(crate) struct MagnitudeModel {
    /// The free parameters, in the solver's order.
    pub free: Vec<OrthoParam>,
    /// Values of the parameters that are not free.
    pub base: OrthogonalityModel,
}

impl MagnitudeModel {
    pub(crate) fn for_kind(kind: OrthogonalityModelKind, gains_absolute: bool) -> Self {
        use OrthoParam::*;
        let free = match (kind, gains_absolute) {
            (OrthogonalityModelKind::Angles, _) => vec![Alpha, Beta, Gamma],
            (OrthogonalityModelKind::Full, false) => vec![
                Alpha,
                Beta,
                Gamma,
                Gain(0),
                Gain(1),
                Offset(0),
                Offset(1),
                Offset(2),
            ],
            (OrthogonalityModelKind::Full, true) => vec![
                Alpha,
                Beta,
                Gamma,
                Gain(0),
                Gain(1),
                Gain(2),
                Offset(0),
                Offset(1),
                Offset(2),
            ],
        };
        Self {
            free,
            base: OrthogonalityModel::identity(kind),
        }
    }

    /// The model with the free parameters set from the solver's vector (internal units).
    pub(crate) fn model_at(&self, params: &[f64]) -> OrthogonalityModel {
        let mut m = self.base;
        for (p, &v) in self.free.iter().zip(params) {
            match *p {
                OrthoParam::Alpha => m.alpha_deg = v.to_degrees(),
                OrthoParam::Beta => m.beta_deg = v.to_degrees(),
                OrthoParam::Gamma => m.gamma_deg = v.to_degrees(),
                OrthoParam::Gain(i) => m.gains[i] = v,
                OrthoParam::Offset(i) => m.offsets_nt[i] = v,
            }
        }
        m
    }

    /// The solver's vector (internal units) of a model.
    pub(crate) fn params_of(&self, m: &OrthogonalityModel) -> Vec<f64> {
        self.free
            .iter()
            .map(|p| match *p {
                OrthoParam::Alpha => m.alpha_deg.to_radians(),
                OrthoParam::Beta => m.beta_deg.to_radians(),
                OrthoParam::Gamma => m.gamma_deg.to_radians(),
                OrthoParam::Gain(i) => m.gains[i],
                OrthoParam::Offset(i) => m.offsets_nt[i],
            })
            .collect()
    }
}

/// Precomputed matrices of [`MagnitudeModel`] at one parameter vector.
pub(crate) struct MagnitudeAt {
    /// `M⁻¹ = (K·A)⁻¹`.
    inv: Matrix3<f64>,
    /// `M⁻ᵀ`.
    inv_t: Matrix3<f64>,
    /// `A`.
    a: Matrix3<f64>,
    offsets: Vector3<f64>,
    gains: [f64; 3],
    /// The one non-zero row of dA/dα (row 0), dA/dβ and dA/dγ (row 1).
    d_rows: [nalgebra::RowVector3<f64>; 3],
    /// How many gains are free (0, kx ky, or all three), after the three angles.
    free_gains: usize,
    /// Whether the three offsets are free, after the gains.
    free_offsets: bool,
}

impl SpreadModel for MagnitudeModel {
    type At = MagnitudeAt;

    fn n_params(&self) -> usize {
        self.free.len()
    }

    fn at(&self, params: &[f64]) -> Result<MagnitudeAt, FitError> {
        let m = self.model_at(params);
        let (a, d_a) = axis_matrix_rad(
            m.alpha_deg.to_radians(),
            m.beta_deg.to_radians(),
            m.gamma_deg.to_radians(),
        )?;
        let inv = m.correction_matrix()?;
        Ok(MagnitudeAt {
            inv,
            inv_t: inv.transpose(),
            a,
            offsets: Vector3::from(m.offsets_nt),
            gains: m.gains,
            d_rows: [
                d_a[0].row(0).into(),
                d_a[1].row(1).into(),
                d_a[2].row(1).into(),
            ],
            free_gains: self
                .free
                .iter()
                .filter(|p| matches!(p, OrthoParam::Gain(_)))
                .count(),
            free_offsets: self.free.contains(&OrthoParam::Offset(0)),
        })
    }

    fn eval(&self, at: &MagnitudeAt, raw: &Vector3<f64>, grad: Option<&mut [f64]>) -> f64 {
        let b = at.inv * (raw - at.offsets);
        let n = b.norm();
        if let Some(grad) = grad {
            // d|B|/dp = −wᵀ·(dM/dp)·B for the matrix parameters and −w_j for offset j, with
            // w = M⁻ᵀ·B/|B|. dM/dα = K·dA/dα has one non-zero row (0), dM/dβ and dM/dγ one
            // (row 1), and dM/dk_i = e_i·e_iᵀ·A, so each derivative is a dot product or less.
            // The layout is `for_kind`'s: α, β, γ, then the free gains, then the offsets.
            let w = at.inv_t * (b / n);
            let bt = b.transpose();
            grad[0] = -w[0] * at.gains[0] * at.d_rows[0].dot(&bt);
            grad[1] = -w[1] * at.gains[1] * at.d_rows[1].dot(&bt);
            grad[2] = -w[1] * at.gains[1] * at.d_rows[2].dot(&bt);
            if at.free_gains > 0 {
                let ab = at.a * b;
                for i in 0..at.free_gains {
                    grad[3 + i] = -w[i] * ab[i];
                }
            }
            if at.free_offsets {
                let k = 3 + at.free_gains;
                grad[k] = -w[0];
                grad[k + 1] = -w[1];
                grad[k + 2] = -w[2];
            }
        }
        n
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axes_are_unit_vectors_and_z_is_the_reference() {
        let m = OrthogonalityModel::angles(0.6, -0.8, -0.1);
        let a = m.axis_matrix().unwrap();
        for r in 0..3 {
            assert!((a.row(r).norm() - 1.0).abs() < 1e-15);
        }
        assert_eq!(a.row(2), nalgebra::RowVector3::new(0.0, 0.0, 1.0));
        assert_eq!(a[(0, 1)], 0.0);
    }

    #[test]
    fn correct_undoes_distort() {
        let m = OrthogonalityModel {
            kind: OrthogonalityModelKind::Full,
            alpha_deg: 1.0,
            beta_deg: -2.0,
            gamma_deg: 0.5,
            gains: [1.01, 0.98, 1.002],
            offsets_nt: [120.0, -40.0, 7.0],
        };
        let b = vec![Vector3::new(20000.0, 26000.0, 35000.0)];
        let back = m.correct(&m.distort(&b).unwrap()).unwrap();
        assert!((back[0] - b[0]).norm() < 1e-8);
    }

    #[test]
    fn invalid_angles_are_refused() {
        let m = OrthogonalityModel::angles(0.0, 80.0, 40.0);
        let err = m.axis_matrix().unwrap_err();
        assert_eq!(
            err.to_string(),
            "the orthogonality parameters are invalid: sin²β + sin²γ must be below 1 (β = 80.000 deg, γ = 40.000 deg)"
        );
    }
}

use crate::fit::{
    check_samples, correlation_warnings, reported_trace, run_method, Correlation, FitReport, Level,
    LmSettings, Method, Solver,
};
use crate::paper_cg::PaperCgOptions;
use crate::stats::Spread;

/// Settings of [`fit_orthogonality`]; every threshold has a documented default.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct OrthogonalityOptions {
    /// Which model to fit; default the paper's angles.
    pub model: OrthogonalityModelKind,
    /// Which optimiser; default LM.
    pub method: Method,
    /// A known total field (nT): the fit makes |B| equal to it and (full model) fits all three gains.
    pub reference_field_nt: Option<f64>,
    /// Largest condition number of the start Jacobian accepted; default 1e6.
    pub max_condition: f64,
    /// Correlations above this are reported as warnings; default 0.95.
    pub max_correlation: f64,
    /// Angles above this (degrees) are reported as implausible; default 5.
    pub max_plausible_angle_deg: f64,
    /// For the angles model, also try the full model and warn when it does far better; default true.
    pub compare_with_full: bool,
    /// LM tolerances.
    pub lm: LmSettings,
    /// Settings of the paper's CG method.
    pub paper_cg: PaperCgOptions,
}

impl Default for OrthogonalityOptions {
    fn default() -> Self {
        Self {
            model: OrthogonalityModelKind::Angles,
            method: Method::Lm,
            reference_field_nt: None,
            max_condition: 1e6,
            max_correlation: 0.95,
            max_plausible_angle_deg: 5.0,
            compare_with_full: true,
            lm: LmSettings::default(),
            paper_cg: PaperCgOptions::for_orthogonality(),
        }
    }
}

/// 1σ standard errors of an [`OrthogonalityModel`]'s parameters (0 where a parameter is fixed).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, Default)]
pub struct OrthogonalityStdErr {
    /// Of α, degrees.
    pub alpha_deg: f64,
    /// Of β, degrees.
    pub beta_deg: f64,
    /// Of γ, degrees.
    pub gamma_deg: f64,
    /// Of the gains.
    pub gains: [f64; 3],
    /// Of the offsets, nT.
    pub offsets_nt: [f64; 3],
}

/// The result of [`fit_orthogonality`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct OrthogonalityFit {
    /// The fitted correction.
    pub model: OrthogonalityModel,
    /// Its 1σ standard errors.
    pub std_err: OrthogonalityStdErr,
    /// Correlations between the free parameters.
    pub correlation: Correlation,
    /// The total field the corrected |B| is level with (fitted mean, or the reference), nT.
    pub field_nt: f64,
    /// Iterations, termination, spreads before and after, warnings, trace.
    pub report: FitReport,
}

/// The closed-form sphere fit `|B1 − o|² = R²`: offsets and radius, if determined.
///
/// Linear in `(o, R² − |o|²)`: `|B1|² = 2·o·B1 + (R² − |o|²)`. Solved from its 4×4 normal
/// equations, accumulated in one pass about the samples' mean for precision.
fn sphere_fit(samples: &[Vector3<f64>]) -> Option<(Vector3<f64>, f64)> {
    let n = samples.len() as f64;
    let centre = samples.iter().fold(Vector3::zeros(), |a, s| a + s) / n;
    let mut ata = nalgebra::Matrix4::<f64>::zeros();
    let mut atb = nalgebra::Vector4::<f64>::zeros();
    for s in samples {
        let d = s - centre;
        let row = nalgebra::Vector4::new(2.0 * d.x, 2.0 * d.y, 2.0 * d.z, 1.0);
        ata += row * row.transpose();
        atb += row * d.norm_squared();
    }
    let x = ata.cholesky()?.solve(&atb);
    let o = Vector3::new(x[0], x[1], x[2]);
    let r2 = x[3] + o.norm_squared();
    (r2 > 0.0 && r2.is_finite() && o.iter().all(|v| v.is_finite())).then(|| (o + centre, r2.sqrt()))
}

/// Fit the orthogonality correction to samples taken at arbitrary attitudes in a constant field.
///
/// Objective: the variance of |B| over the samples (or, with a reference field, the mean
/// square of |B| − F). Samples are raw readings in nT.
///
/// # Errors
/// [`FitError::NonFinite`], [`FitError::TooFewSamples`], [`FitError::PoorCoverage`] (the
/// attitudes do not determine the parameters), [`FitError::BadReferenceField`],
/// [`FitError::PaperCgNeedsAngles`], [`FitError::Diverged`], [`FitError::BadOption`].
pub fn fit_orthogonality(
    samples: &[Vector3<f64>],
    options: &OrthogonalityOptions,
) -> Result<OrthogonalityFit, FitError> {
    let reference = match options.reference_field_nt {
        Some(f) if !(f.is_finite() && f > 0.0) => return Err(FitError::BadReferenceField(f)),
        other => other,
    };
    if options.method == Method::PaperCg && options.model == OrthogonalityModelKind::Full {
        return Err(FitError::PaperCgNeedsAngles);
    }
    let model = MagnitudeModel::for_kind(options.model, reference.is_some());
    let level = reference.map_or(Level::Free, Level::Fixed);
    let n_params = model.n_params() + usize::from(level == Level::Free);
    check_samples(samples, options.model.describe(), n_params)?;

    let mut start_model = OrthogonalityModel::identity(options.model);
    if options.model == OrthogonalityModelKind::Full {
        if let Some((o, radius)) = sphere_fit(samples) {
            start_model.offsets_nt = o.into();
            if let Some(f) = reference {
                start_model.gains = [radius / f; 3];
            }
        }
    }
    let start = model.params_of(&start_model);
    let to_reported: Vec<f64> = model.free.iter().map(|p| p.to_reported()).collect();
    let solver = Solver {
        method: options.method,
        lm: &options.lm,
        cg: &options.paper_cg,
        max_condition: options.max_condition,
    };
    let fit = run_method(&solver, &model, samples, level, &start, &to_reported)?;
    let fitted = model.model_at(&fit.params);
    let mut std_err = OrthogonalityStdErr::default();
    for ((p, e), s) in model.free.iter().zip(&fit.std_err).zip(&to_reported) {
        let e = e * s;
        match *p {
            OrthoParam::Alpha => std_err.alpha_deg = e,
            OrthoParam::Beta => std_err.beta_deg = e,
            OrthoParam::Gamma => std_err.gamma_deg = e,
            OrthoParam::Gain(i) => std_err.gains[i] = e,
            OrthoParam::Offset(i) => std_err.offsets_nt[i] = e,
        }
    }
    let before = Spread::of_iter(samples.iter().map(|s| s.norm()));
    let inverse = fitted.correction_matrix()?;
    let offsets = Vector3::from(fitted.offsets_nt);
    let after = Spread::of_iter(samples.iter().map(|s| (inverse * (s - offsets)).norm()));
    let names: Vec<&str> = model.free.iter().map(|p| p.name()).collect();

    let mut warnings = Vec::new();
    if !fit.termination.was_successful() {
        warnings.push(format!(
            "the {} solver {}; the result may not be the minimum",
            options.method.name(),
            fit.termination
        ));
    }
    for (name, value) in [
        ("alpha", fitted.alpha_deg),
        ("beta", fitted.beta_deg),
        ("gamma", fitted.gamma_deg),
    ] {
        if value.abs() > options.max_plausible_angle_deg {
            warnings.push(format!(
                "{name} = {value:.3} deg is larger than a fluxgate's usual non-orthogonality (< {} deg); check the axis assignment and each axis's sign",
                options.max_plausible_angle_deg
            ));
        }
    }
    for (axis, g) in ["kx", "ky", "kz"].iter().zip(fitted.gains) {
        if (g - 1.0).abs() > 0.2 {
            warnings.push(format!(
                "gain {axis} = {g:.4} is far from 1; check the units and the reference field"
            ));
        }
    }
    warnings.extend(correlation_warnings(
        &names,
        &fit.correlation,
        options.max_correlation,
    ));
    if samples.len() < 3 * n_params {
        warnings.push(format!(
            "only {} samples for {n_params} parameters; the standard errors are rough",
            samples.len()
        ));
    }
    if after.std_nt > 0.9 * before.std_nt && before.std_nt > 0.0 {
        warnings.push(format!(
            "the correction improves |B| little (std {:.1} -> {:.1} nT); the spread may come from something the model lacks, or the field was not constant",
            before.std_nt, after.std_nt
        ));
    }
    if options.model == OrthogonalityModelKind::Angles && options.compare_with_full {
        let full_options = OrthogonalityOptions {
            model: OrthogonalityModelKind::Full,
            method: Method::Lm,
            compare_with_full: false,
            ..options.clone()
        };
        if let Ok(full) = fit_orthogonality(samples, &full_options) {
            if full.report.after.std_nt < 0.5 * after.std_nt {
                warnings.push(format!(
                    "the full model (gains and offsets) brings |B| std to {:.1} nT against {:.1} nT here: the angles model is absorbing offsets or gains it does not model",
                    full.report.after.std_nt, after.std_nt
                ));
            }
        }
    }
    Ok(OrthogonalityFit {
        model: fitted,
        std_err,
        correlation: Correlation {
            parameters: names.iter().map(|s| (*s).to_string()).collect(),
            matrix: fit.correlation,
        },
        field_nt: fit.level,
        report: FitReport {
            method: options.method,
            samples: samples.len(),
            iterations: fit.iterations,
            termination: fit.termination,
            before,
            after,
            condition_number: fit.condition,
            warnings,
            trace: reported_trace(&fit.trace, &to_reported),
        },
    })
}

/// Leave-one-out cross-validation: each sample's |B| error when the model is fitted without it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct HeldOut {
    /// Held-out |B| error of each sample (|B_i| − field of the fit without i), nT.
    pub errors_nt: Vec<f64>,
    /// Their root mean square, nT.
    pub rms_nt: f64,
}

/// Leave-one-out held-out |B| errors of a model (N fits of N − 1 samples).
///
/// # Errors
/// Any error of [`fit_orthogonality`] on a subset.
pub fn leave_one_out(
    samples: &[Vector3<f64>],
    options: &OrthogonalityOptions,
) -> Result<HeldOut, FitError> {
    let options = OrthogonalityOptions {
        compare_with_full: false,
        ..options.clone()
    };
    let mut errors_nt = Vec::with_capacity(samples.len());
    let mut rest = Vec::with_capacity(samples.len());
    for i in 0..samples.len() {
        rest.clear();
        rest.extend(
            samples
                .iter()
                .enumerate()
                .filter(|(j, _)| *j != i)
                .map(|(_, s)| *s),
        );
        let fit = fit_orthogonality(&rest, &options)?;
        let b = fit.model.correct(&samples[i..=i])?[0];
        errors_nt.push(b.norm() - fit.field_nt);
    }
    let rms_nt = crate::stats::rms(&errors_nt);
    Ok(HeldOut { errors_nt, rms_nt })
}

/// What a chart of the orthogonality step needs (the paper's Fig. 2), per sample.
#[derive(Clone, Debug, PartialEq)]
pub struct OrthogonalitySeries {
    /// |B1| of the raw readings, nT.
    pub magnitude_before_nt: Vec<f64>,
    /// |B| after the correction, nT.
    pub magnitude_after_nt: Vec<f64>,
    /// The fit's residuals, |B| after the correction minus the fitted (or reference) field, nT.
    pub residual_nt: Vec<f64>,
    /// The corrected components, nT.
    pub corrected: Vec<Vector3<f64>>,
}

impl OrthogonalityModel {
    /// The corrected samples, |B| before and after and the residuals about `field_nt` (the
    /// fit's [`OrthogonalityFit::field_nt`]), for charts.
    ///
    /// # Errors
    /// As [`OrthogonalityModel::correction_matrix`].
    pub fn series(
        &self,
        raw: &[Vector3<f64>],
        field_nt: f64,
    ) -> Result<OrthogonalitySeries, FitError> {
        let corrected = self.correct(raw)?;
        let magnitude_after_nt: Vec<f64> = corrected.iter().map(|b| b.norm()).collect();
        Ok(OrthogonalitySeries {
            magnitude_before_nt: raw.iter().map(|b| b.norm()).collect(),
            residual_nt: magnitude_after_nt.iter().map(|m| m - field_nt).collect(),
            magnitude_after_nt,
            corrected,
        })
    }
}

/// The direction of each sample as (azimuth, elevation) in degrees: azimuth `atan2(y, x)`
/// in 0..360, elevation `asin(z/|B|)` in −90..90 (0 for a zero vector). For coverage views.
#[must_use]
pub fn directions_deg(b: &[Vector3<f64>]) -> (Vec<f64>, Vec<f64>) {
    let azimuth = crate::tilt::azimuths_deg(b);
    let elevation = b
        .iter()
        .map(|v| {
            let n = v.norm();
            if n > 0.0 {
                (v.z / n).clamp(-1.0, 1.0).asin().to_degrees()
            } else {
                0.0
            }
        })
        .collect();
    (azimuth, elevation)
}
