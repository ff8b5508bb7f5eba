//! The orthogonality (non-orthogonal axes) correction.
//!
//! Z is the reference axis. In the ideal orthogonal frame the sensor's axes are
//! `e_z = (0, 0, 1)`, `e_x = (cos α, 0, −sin α)` (X lies in the XOZ plane) and
//! `e_y = (sin γ, √(1 − sin²β − sin²γ), sin β)`. With `A` the matrix whose rows are
//! e_x, e_y, e_z, gains `K = diag(kx, ky, kz)` and offsets `o` (nT), a raw reading is
//! `B1 = K·A·B + o` and the correction is `B = A⁻¹·K⁻¹·(B1 − o)`.
//! The paper's "angles" model is the special case `K = I`, `o = 0`.
//!
//! The sensor's model (axes, gains, offsets) lives in [`crate::sensor`]; this module fits it.
//!
//! The fit, by stage (each a child file; a stage uses only those before it):
//! - `start`: where the solver starts (the algebraic ellipsoid, or the sphere fit);
//! - `gains`: the gains the attitudes leave undetermined, and those the others mimic;
//! - `temperature`: the temperature terms of the full model;
//! - `one_fit`: one model fitted to the kept samples, with its standard errors and warnings;
//! - `session`: a session's level (times, reference series, drift) and its robust fit;
//! - `choice`: `model: auto`, the candidates compared by held-out |B| error.
//!
//! This file holds the options, the result and the entry points.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::error::FitError;
use crate::input::units::MAX_PLAUSIBLE_NT;
pub use crate::model::sensor::{OrthogonalityModel, OrthogonalityModelKind, OrthogonalityStdErr};
use crate::model::thermal::TemperatureTerms;
use crate::solve::fit::{Correlation, FitReport};
use crate::solve::lm::LmSettings;
use crate::solve::paper_cg::PaperCgOptions;
use crate::solve::robust::{Outlier, RobustOptions};
use crate::solve::solver::Method;

mod choice;
mod gains;
mod one_fit;
mod session;
mod start;
mod temperature;
use choice::choose_model;
pub use choice::{ModelCandidate, ModelChoice};
use session::fit_in_session;
pub use session::{ReferenceMode, Session};
pub use temperature::TemperatureMode;

/// Settings of [`fit_orthogonality`]; every threshold has a documented default. In JS and in
/// the CLI's `--set key=value` the keys are camelCase; missing keys take their defaults and an
/// unknown key is refused.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, rename_all = "camelCase", deny_unknown_fields)]
pub struct OrthogonalityOptions {
    /// Which model to fit; default the paper's angles.
    pub model: OrthogonalityModelKind,
    /// Which optimiser; default LM.
    pub method: Method,
    /// A known total field (nT): the fit makes |B| equal to it and (full model) fits all three gains.
    pub reference_field_nt: Option<f64>,
    /// The standard uncertainty (1σ) of `reference_field_nt`, nT (e.g. 0.5 for a proton
    /// magnetometer's reading beside the sensor); default none. Its relative size `u/F` is
    /// one common scale of the three gains: carried into the gains' standard errors and
    /// their correlations (a rank-one term), and into `field_u_nt`; it turns no heading. JS
    /// also accepts the key `referenceFieldU`.
    #[serde(alias = "referenceFieldU")]
    pub reference_field_u_nt: Option<f64>,
    /// Largest condition number of the start Jacobian accepted; default 1e6.
    pub max_condition: f64,
    /// Correlations above this are reported as warnings; default 0.95.
    pub max_correlation: f64,
    /// Angles above this (degrees) are reported as implausible; default 5.
    pub max_plausible_angle_deg: f64,
    /// Gains further than this from 1 are reported (an axis's sensitivity against Z's, or with a
    /// reference field the units or the reference); default 0.2.
    pub max_gain_deviation: f64,
    /// Fewer samples than this many per parameter are reported as giving rough standard
    /// errors; default 3.
    pub min_samples_per_parameter: usize,
    /// A correction that leaves |B|'s std above this share of what it was is reported as
    /// improving little; default 0.9.
    pub little_improvement_ratio: f64,
    /// For the angles model, also try the full model and warn when it does far better; default true.
    pub compare_with_full: bool,
    /// The full model "does far better" when its |B| std is below this share of the angles
    /// model's; default 0.5.
    pub full_model_better_ratio: f64,
    /// Components beyond this (nT) are refused as not a plausible field; default 1e9.
    pub max_component_nt: f64,
    /// A combination of the parameters whose scaled information (an eigenvalue of `JᵀJ` scaled
    /// to a unit diagonal, the level profiled out) is below half the inverse of this (for two
    /// parameters, an inflation of their variance beyond it) is not
    /// determined by the attitudes: it is held at its value for gains of 1 and the rest fitted
    /// (`crate::solve::projected`); a parameter whose variance is inflated beyond it is said
    /// to be barely determined. Default 1e4 (a field kept within about 6° of a plane; the
    /// paper's 20 attitudes give 1400 for kx).
    pub max_variance_inflation: f64,
    /// Fix undetermined gains at 1 and say so (true, the default), or refuse the fit (false).
    pub fix_undetermined_gains: bool,
    /// An axis whose raw reading varies (RMS about its mean) by less than this share of |B|
    /// does not determine its gain (full model); default 0.05 (the paper's near-level
    /// attitudes vary Z by 9 %; a turn about Z on a bench by 1–3 %).
    pub min_axis_variation: f64,
    /// A free parameter whose variance the others inflate beyond this factor after the gains
    /// were fixed refuses the fit ([`FitError::UndeterminedParameters`]); default 1e8 (a turn
    /// about Z with no wobble at all: the angles cannot be told from the offsets; a turn on
    /// a hand-held board inflates the offset of Z by 3·10⁴).
    pub max_parameter_inflation: f64,
    /// Robust fitting (outliers left out and listed); on by default.
    pub robust: RobustOptions,
    /// Temperature terms for the full model when the samples have temperatures: auto
    /// (default) or off.
    pub temperature: TemperatureMode,
    /// With a reference series: absolute (default) or variation.
    pub reference_mode: ReferenceMode,
    /// `model: auto`: folds of the cross-validation; default 5.
    pub model_choice_folds: usize,
    /// `model: auto`: a richer model must bring the held-out error down by more than this share
    /// to be chosen; default 0.02.
    pub model_choice_tolerance: f64,
    /// Order of a polynomial drift of the level in time (0 = none, the default; 1 = linear…);
    /// needs the samples' times.
    pub drift_order: usize,
    /// A residual trend changing |B| by more than this (nT) over the session is warned about
    /// as drift; default 1.
    pub drift_warning_nt: f64,
    /// … and by more than this many of its standard errors; default 5.
    pub drift_warning_sigmas: f64,
    /// Temperature terms fitted without a reference series, on a temperature that follows the
    /// time this closely (|Pearson r|), are warned about: they cannot be told from a drift of
    /// the field; default 0.9.
    pub max_temperature_time_correlation: f64,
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
            reference_field_u_nt: None,
            max_condition: 1e6,
            max_correlation: 0.95,
            max_plausible_angle_deg: 5.0,
            max_gain_deviation: 0.2,
            min_samples_per_parameter: 3,
            little_improvement_ratio: 0.9,
            compare_with_full: true,
            full_model_better_ratio: 0.5,
            max_component_nt: MAX_PLAUSIBLE_NT,
            max_variance_inflation: 1e4,
            fix_undetermined_gains: true,
            min_axis_variation: 0.05,
            max_parameter_inflation: 1e8,
            robust: RobustOptions::default(),
            temperature: TemperatureMode::Auto,
            reference_mode: ReferenceMode::Absolute,
            model_choice_folds: 5,
            model_choice_tolerance: 0.02,
            drift_order: 0,
            drift_warning_nt: 1.0,
            drift_warning_sigmas: 5.0,
            max_temperature_time_correlation: 0.9,
            lm: LmSettings::default(),
            paper_cg: PaperCgOptions::default(),
        }
    }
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
    /// The standard uncertainty of `field_nt` when it is a reference field's with a stated
    /// uncertainty ([`OrthogonalityOptions::reference_field_u_nt`]), nT.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub field_u_nt: Option<f64>,
    /// Temperature terms (full model with the samples' temperatures); `model`'s gains and
    /// offsets are then those at `t0_c`.
    pub temperature: Option<TemperatureTerms>,
    /// Samples the robust fit left out (empty when robust fitting is off).
    pub outliers: Vec<Outlier>,
    /// The fitted level's terms: the mean field, or a moving level's polynomial coefficients
    /// (nT per power of the time normalised to −1..1 over the session).
    pub level_terms: Vec<f64>,
    /// The trend of the |B| residuals against time (when the samples have times): what drift
    /// is left after the fit.
    pub residual_trend: Option<crate::solve::stats::Trend>,
    /// What `model: auto` compared, when it chose.
    pub model_choice: Option<ModelChoice>,
    /// The fitted level of each sample when it moves (a reference series, a drift term), nT;
    /// `None` for a constant level (`field_nt`).
    #[serde(skip)]
    pub sample_levels_nt: Option<Vec<f64>>,
    /// Iterations, termination, spreads before and after, warnings, trace.
    pub report: FitReport,
}

/// Fit the orthogonality correction to samples taken at arbitrary attitudes in a constant field.
///
/// Objective: the variance of |B| over the samples (or, with a reference field, the mean
/// square of |B| − F). Samples are raw readings in nT. With `options.robust` on (the default)
/// outliers are left out by a trimmed refit ([`crate::robust`]) and listed in
/// [`OrthogonalityFit::outliers`].
///
/// # Errors
/// [`FitError::NonFinite`], [`FitError::TooFewSamples`], [`FitError::PoorCoverage`] (the
/// attitudes do not determine the parameters), [`FitError::BadReferenceField`],
/// [`FitError::PaperCgNeedsAngles`], [`FitError::Diverged`], [`FitError::BadOption`],
/// [`FitError::ZeroSample`] (robust fitting off).
pub fn fit_orthogonality(
    samples: &[Vector3<f64>],
    options: &OrthogonalityOptions,
) -> Result<OrthogonalityFit, FitError> {
    fit_orthogonality_in_session(samples, &Session::default(), options)
}

/// Fit the orthogonality correction to a session: samples with their times and, when there is
/// one, a reference total field per sample (see [`Session`], [`ReferenceMode`] and
/// `OrthogonalityOptions::drift_order`). Without times or a reference it is
/// [`fit_orthogonality`].
///
/// # Errors
/// As [`fit_orthogonality`]; [`FitError::BadOption`] for times or a reference series that do
/// not match the samples.
pub fn fit_orthogonality_in_session(
    samples: &[Vector3<f64>],
    session: &Session<'_>,
    options: &OrthogonalityOptions,
) -> Result<OrthogonalityFit, FitError> {
    let scale = reference_scale(options)?;
    let mut fit = if options.model == OrthogonalityModelKind::Auto {
        let (chosen, choice) = choose_model(samples, session, options)?;
        let mut fit = fit_in_session(samples, session, &chosen)?;
        fit.report.warnings.push(choice.sentence());
        fit.model_choice = Some(choice);
        fit
    } else {
        fit_in_session(samples, session, options)?
    };
    if let Some((f, u)) = scale {
        carry_reference_scale(&mut fit, u / f);
        fit.field_u_nt = Some(u);
    }
    Ok(fit)
}

/// The reference field and its uncertainty, nT, when an uncertainty is given.
///
/// # Errors
/// [`FitError::BadOption`] for an uncertainty that is not a finite number at least 0, or one
/// given without a numeric reference field.
fn reference_scale(options: &OrthogonalityOptions) -> Result<Option<(f64, f64)>, FitError> {
    let Some(u) = options.reference_field_u_nt else {
        return Ok(None);
    };
    if !(u.is_finite() && u >= 0.0) {
        return Err(FitError::BadOption(format!(
            "the reference field's uncertainty (referenceFieldUNt) must be a finite number of nT, at least 0, got {u}"
        )));
    }
    match options.reference_field_nt {
        Some(f) => Ok(Some((f, u))),
        None => Err(FitError::BadOption(format!(
            "a reference field's uncertainty ({u} nT) needs a numeric reference field (referenceFieldNt) to be the uncertainty of"
        ))),
    }
}

/// A reference field's relative uncertainty `s` as one common scale of the three gains: the
/// free gains `g` gain the covariance `s²·g·gᵀ` (a rank-one term: every gain off by the same
/// factor), so their standard errors grow and their correlations follow; the other
/// parameters (angles, offsets: the centre of the raw readings' ellipsoid, whatever the
/// scale) keep their variances, and their correlations with a gain shrink as its σ grows.
pub(crate) fn carry_reference_scale(fit: &mut OrthogonalityFit, s: f64) {
    let gains = fit.model.gains;
    let names = &fit.correlation.parameters;
    let gain_of = |name: &str| ["kx", "ky", "kz"].iter().position(|g| *g == name);
    let of: Vec<Option<usize>> = names.iter().map(|n| gain_of(n)).collect();
    let old = fit.std_err.gains;
    let mut new = old;
    for (i, g) in gains.iter().enumerate() {
        if of.contains(&Some(i)) {
            new[i] = old[i].hypot(s * g);
        }
    }
    for (a, row) in fit.correlation.matrix.iter_mut().enumerate() {
        for (b, rho) in row.iter_mut().enumerate() {
            let (Some(ga), Some(gb)) = (of.get(a).copied().flatten(), of.get(b).copied().flatten())
            else {
                // A gain against another parameter: the covariance stays, the gain's σ grows.
                if let Some(g) = of
                    .get(a)
                    .copied()
                    .flatten()
                    .or(of.get(b).copied().flatten())
                {
                    if new[g] > 0.0 {
                        *rho *= old[g] / new[g];
                    }
                }
                continue;
            };
            let cov = *rho * old[ga] * old[gb] + s * s * gains[ga] * gains[gb];
            let den = new[ga] * new[gb];
            if den > 0.0 {
                *rho = cov / den;
            }
        }
    }
    fit.std_err.gains = new;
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
    let rms_nt = crate::solve::stats::rms(&errors_nt);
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

impl OrthogonalityFit {
    /// What a chart of this fit needs: the samples corrected (at their temperatures, when the
    /// fit has temperature terms and they are given), |B| before and after, and the residual
    /// against the fitted level of each sample (the reference series, the drift, or the field).
    ///
    /// # Errors
    /// As [`OrthogonalityModel::correction_matrix`]; temperatures and samples that differ in
    /// number.
    pub fn chart_series(
        &self,
        raw: &[Vector3<f64>],
        temperature_c: Option<&[f64]>,
    ) -> Result<OrthogonalitySeries, FitError> {
        let value = self.chart_values(raw, temperature_c)?;
        let n = raw.len();
        let mut series = OrthogonalitySeries {
            magnitude_before_nt: Vec::with_capacity(n),
            magnitude_after_nt: Vec::with_capacity(n),
            residual_nt: Vec::with_capacity(n),
            corrected: Vec::with_capacity(n),
        };
        for i in 0..n {
            let [before, after, residual, x, y, z] = value(i)?;
            series.magnitude_before_nt.push(before);
            series.magnitude_after_nt.push(after);
            series.residual_nt.push(residual);
            series.corrected.push(Vector3::new(x, y, z));
        }
        Ok(series)
    }

    /// [`OrthogonalityFit::chart_series`] one sample at a time, for a shell that copies the
    /// series out without holding them (the page's wasm memory): the values of sample `i`
    /// (0-based) in the order [`OrthogonalityFit::CHART_VALUES`] names.
    ///
    /// # Errors
    /// As [`OrthogonalityFit::chart_series`]; the function's, for a temperature that makes a
    /// gain zero.
    pub fn chart_values<'a>(
        &'a self,
        raw: &'a [Vector3<f64>],
        temperature_c: Option<&'a [f64]>,
    ) -> Result<impl Fn(usize) -> Result<[f64; 6], FitError> + 'a, FitError> {
        let thermal = match (&self.temperature, temperature_c) {
            (Some(terms), Some(t)) if t.len() == raw.len() => Some((terms, t)),
            (Some(_), Some(t)) => {
                return Err(FitError::BadOption(format!(
                    "{} temperatures for {} samples",
                    t.len(),
                    raw.len()
                )))
            }
            _ => None,
        };
        let (inv, o) = (
            self.model.correction_matrix()?,
            Vector3::from(self.model.offsets_nt),
        );
        let levels = self
            .sample_levels_nt
            .as_deref()
            .filter(|l| l.len() == raw.len());
        Ok(move |i: usize| {
            let s = &raw[i];
            let b = match thermal {
                Some((terms, t)) => terms.correct(&self.model, s, t[i])?,
                None => inv * (s - o),
            };
            let after = b.norm();
            let level = levels.map_or(self.field_nt, |l| l[i]);
            Ok([s.norm(), after, after - level, b.x, b.y, b.z])
        })
    }

    /// The names of [`OrthogonalityFit::chart_values`]'s values, as the JS API calls them.
    pub const CHART_VALUES: [&'static str; 6] = [
        "magnitudeBeforeNt",
        "magnitudeAfterNt",
        "residualNt",
        "correctedX",
        "correctedY",
        "correctedZ",
    ];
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

#[cfg(test)]
mod tests;
