//! The compass after both corrections: the heading error the calibration still implies, and,
//! where the turn has reference headings (a turntable's, a pelorus's), the classic deviation
//! card.
//!
//! **Heading.** The heading of a corrected level sample is its azimuth `atan2(By, Bx)`
//! ([`crate::model::geometry::azimuths_deg`], degrees 0..360).
//!
//! **Heading error** ([`heading_error`]), two figures:
//! - *from the parameters' uncertainty*: a synthetic level field `(H cos a, H sin a, V)` at
//!   each azimuth `a` (H the corrected turn's mean horizontal field, V its mean vertical) is
//!   put through the sensor as the document describes it (tilt, then orthogonality, eq. 1 and
//!   `B1 = K·A·B + o`) and corrected back. The azimuth's sensitivity `J` to the 11 parameters
//!   `p = (α, β, γ, kx, ky, kz, ox, oy, oz, θ, φ)` is taken by central differences (each
//!   parameter moved by ±1σ, its section's `std_err`), and the variance is `Jᵀ·Σ·J`, `Σ` the
//!   parameters' covariance: `Σ_ij = ρ_ij·σ_i·σ_j` within each step, `ρ` the section's
//!   `correlation` (its sub-block of these names: temperature terms and a drift are left out;
//!   a fixed parameter has no variance; one with a σ the correlation does not name, as in a
//!   document written before correlations were kept, is taken as uncorrelated).
//!   Between the steps: the tilt is fitted to the turn through the orthogonality correction,
//!   so a moved orthogonality parameter moves the tilt fitted through it; each orthogonality
//!   parameter's step carries that change (the closed-form tilt refitted to a noise-free turn),
//!   which is the cross-covariance `D·Σ_o` with `D = ∂(θ, φ)/∂p_o`. It is of second order (the
//!   corrected Z is `(B1z − oz)/kz` whatever the other parameters are, Z being the reference
//!   axis, so only the tilt itself couples them), and the turn's own noise (the tilt's σ) is
//!   independent of the attitudes'. A common scale of the three gains (a reference field's
//!   uncertainty, carried into the gains' σ and correlations) scales the corrected field and
//!   turns no heading: `J` is orthogonal to it and the full covariance cancels it.
//! - *from the residuals*: `atan(s / H)`, with `s` the standard deviation of the corrected
//!   turn's horizontal magnitude about its mean. The residuals are only seen along the field
//!   (a turn without references gives no heading to compare with); an error of the same size
//!   across the field turns the heading by `atan(s / H)`.
//!
//! **Deviation card** ([`deviation_card`]): `δ = measured − reference`, modelled as
//! `δ = A + B sin H + C cos H + D sin 2H + E cos 2H` against the reference heading `H`, with
//! the coefficients in degrees. `A` also holds any constant offset between the references'
//! zero and the direction the measured headings count from.

use nalgebra::{Matrix3, SMatrix, SVector, Vector3};
use serde::{Deserialize, Serialize};

pub use crate::calibration::document::{DeviationCard, HeadingError, MeasuredHeading};
use crate::calibration::document::{OrthogonalitySection, TiltSection};
use crate::error::FitError;
use crate::model::geometry::azimuths_deg;
use crate::model::sensor::{OrthogonalityModel, OrthogonalityModelKind};
use crate::model::tilt::TiltAngles;
use crate::model::tilt_closed_form::{tilt_from_moments, TurnMoments};
use crate::solve::fit::Correlation;

/// The fewest reference headings a card is fitted to: five coefficients and one degree of
/// freedom for their standard errors.
pub const MIN_HEADINGS: usize = 6;

/// The card's worst error is searched on a grid of headings this far apart, degrees.
const WORST_ERROR_GRID_DEG: f64 = 0.1;

/// Settings of the heading error and the deviation card; every threshold has a documented
/// default. camelCase keys in JS and in the CLI's `--set deviation.key=value`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, rename_all = "camelCase", deny_unknown_fields)]
pub struct DeviationOptions {
    /// The heading error is given at azimuths this far apart, degrees; default 10.
    pub heading_error_step_deg: f64,
    /// The card's table gives the fitted deviation at headings this far apart, degrees;
    /// default 15.
    pub table_step_deg: f64,
    /// Largest condition number accepted of the card's normalised normal matrix
    /// `(1/N)·Σ x·xᵀ`, `x = [1, sin H, cos H, sin 2H, cos 2H]`: headings evenly all round
    /// give 2 (6 or more of them), 12 headings over 300° give 3.2, over 270° 6.7, over 240°
    /// 18, over 180° 260; default 10.
    pub max_condition: f64,
    /// Smallest agreement accepted between the measured and the reference headings: the mean
    /// resultant length of their differences (1 when every difference is the same, 0 when
    /// they spread evenly round the circle; a deviation of ±30° still gives 0.93); default 0.5.
    pub min_agreement: f64,
}

impl Default for DeviationOptions {
    fn default() -> Self {
        Self {
            heading_error_step_deg: 10.0,
            table_step_deg: 15.0,
            max_condition: 10.0,
            min_agreement: 0.5,
        }
    }
}

impl DeviationOptions {
    /// Refuse settings that cannot be used.
    ///
    /// # Errors
    /// [`FitError::BadOption`] naming the setting.
    pub fn check(&self) -> Result<(), FitError> {
        for (name, v) in [
            ("headingErrorStepDeg", self.heading_error_step_deg),
            ("tableStepDeg", self.table_step_deg),
        ] {
            if !(v.is_finite() && v > 0.0 && v <= 360.0) {
                return Err(FitError::BadOption(format!(
                    "deviation.{name} must be more than 0 and at most 360 degrees, got {v}"
                )));
            }
        }
        if !(self.max_condition.is_finite() && self.max_condition >= 1.0) {
            return Err(FitError::BadOption(format!(
                "deviation.maxCondition must be at least 1, got {}",
                self.max_condition
            )));
        }
        if !(0.0..=1.0).contains(&self.min_agreement) {
            return Err(FitError::BadOption(format!(
                "deviation.minAgreement must be from 0 to 1, got {}",
                self.min_agreement
            )));
        }
        Ok(())
    }
}

impl DeviationCard {
    /// The card's deviation at heading `h` (degrees), wrapped to (−180, 180].
    #[must_use]
    pub fn deviation_at(&self, h_deg: f64) -> f64 {
        let c = [self.a_deg, self.b_deg, self.c_deg, self.d_deg, self.e_deg];
        wrap_deg(design(h_deg).dot(&SVector::from(c)))
    }
}

/// An angle wrapped to (−180, 180], degrees.
#[must_use]
pub fn wrap_deg(x: f64) -> f64 {
    let r = x.rem_euclid(360.0);
    if r > 180.0 {
        r - 360.0
    } else {
        r
    }
}

/// `[1, sin H, cos H, sin 2H, cos 2H]` at heading `h` (degrees).
fn design(h_deg: f64) -> SVector<f64, 5> {
    let h = h_deg.to_radians();
    let (s1, c1) = h.sin_cos();
    let (s2, c2) = (2.0 * h).sin_cos();
    SVector::from([1.0, s1, c1, s2, c2])
}

/// Mean direction and mean resultant length of angles (degrees).
fn circular_mean(angles_deg: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut s, mut c, mut n) = (0.0, 0.0, 0usize);
    for a in angles_deg {
        let (sa, ca) = a.to_radians().sin_cos();
        s += sa;
        c += ca;
        n += 1;
    }
    let n = n.max(1) as f64;
    (s.atan2(c).to_degrees(), s.hypot(c) / n)
}

/// The deviation card of measured against reference headings (degrees), with the default
/// [`DeviationOptions`].
///
/// # Errors
/// As [`deviation_card_with`].
pub fn deviation_card(
    measured_heading_deg: &[f64],
    reference_heading_deg: &[f64],
) -> Result<DeviationCard, String> {
    deviation_card_with(
        measured_heading_deg,
        reference_heading_deg,
        &DeviationOptions::default(),
    )
}

/// The deviation card: `δ_i = measured_i − reference_i`, wrapped to (−180, 180] about the
/// differences' circular mean (so that a constant near ±180° does not split), fitted by
/// linear least squares against `H = reference_i`; the coefficients' 1σ from the fit
/// (`s²·(XᵀX)⁻¹`, `s²` the residual sum of squares over N − 5); `A` wrapped to (−180, 180].
///
/// # Errors
/// A plain message: headings of different counts, a heading that is not a finite number,
/// fewer than [`MIN_HEADINGS`], reference headings that do not spread over the circle
/// ([`DeviationOptions::max_condition`]), or measured headings that do not follow the
/// references ([`DeviationOptions::min_agreement`]).
pub fn deviation_card_with(
    measured_heading_deg: &[f64],
    reference_heading_deg: &[f64],
    options: &DeviationOptions,
) -> Result<DeviationCard, String> {
    let (m, r) = (measured_heading_deg, reference_heading_deg);
    if m.len() != r.len() {
        return Err(format!(
            "{} measured headings for {} reference headings",
            m.len(),
            r.len()
        ));
    }
    for (what, v) in [("measured", m), ("reference", r)] {
        if let Some(i) = v.iter().position(|h| !h.is_finite()) {
            return Err(format!(
                "{what} heading {} is not a finite number ({})",
                i + 1,
                v[i]
            ));
        }
    }
    let n = r.len();
    if n < MIN_HEADINGS {
        return Err(format!(
            "a deviation card needs at least {MIN_HEADINGS} reference headings (5 coefficients and a degree of freedom), got {n}"
        ));
    }
    let mut normal = SMatrix::<f64, 5, 5>::zeros();
    for &h in r {
        let x = design(h);
        normal += x * x.transpose();
    }
    let eig = (normal / n as f64).symmetric_eigen().eigenvalues;
    let (lo, hi) = (eig.min(), eig.max());
    let condition = if lo > 0.0 { hi / lo } else { f64::INFINITY };
    if condition.is_nan() || condition > options.max_condition {
        return Err(format!(
            "the reference headings do not spread over the circle (condition number {condition:.3e} of the card's normal matrix, at most {} accepted): take headings all the way round, every 45° or closer",
            options.max_condition
        ));
    }
    let (mean, agreement) = circular_mean(m.iter().zip(r).map(|(m, r)| m - r));
    if agreement < options.min_agreement {
        return Err(format!(
            "the measured headings do not follow the reference headings (agreement {agreement:.2} of their differences, at least {} needed): are the references those of these samples, in the same order?",
            options.min_agreement
        ));
    }
    let delta: Vec<f64> = m
        .iter()
        .zip(r)
        .map(|(m, r)| mean + wrap_deg(m - r - mean))
        .collect();
    let mut rhs = SVector::<f64, 5>::zeros();
    for (&h, &d) in r.iter().zip(&delta) {
        rhs += design(h) * d;
    }
    let chol = normal
        .cholesky()
        .ok_or("the card's normal matrix is singular: take headings all the way round")?;
    let coef = chol.solve(&rhs);
    let residuals: Vec<f64> = r
        .iter()
        .zip(&delta)
        .map(|(&h, &d)| d - design(h).dot(&coef))
        .collect();
    let rss: f64 = residuals.iter().map(|e| e * e).sum();
    let s2 = rss / (n - 5) as f64;
    let inv = chol.inverse();
    let std_err = [0, 1, 2, 3, 4].map(|k| (s2 * inv[(k, k)]).sqrt());
    let mut card = DeviationCard {
        a_deg: wrap_deg(coef[0]),
        b_deg: coef[1],
        c_deg: coef[2],
        d_deg: coef[3],
        e_deg: coef[4],
        std_err,
        residual_rms_deg: (rss / n as f64).sqrt(),
        worst_residual_deg: residuals.iter().fold(0.0, |w, e| w.max(e.abs())),
        worst_error_deg: 0.0,
        worst_error_heading_deg: 0.0,
        headings: n,
        condition_number: condition,
        measured_heading: MeasuredHeading::Given,
        table: Vec::new(),
    };
    let steps = (360.0 / WORST_ERROR_GRID_DEG).round() as usize;
    for k in 0..steps {
        let h = k as f64 * WORST_ERROR_GRID_DEG;
        let d = card.deviation_at(h).abs();
        if d > card.worst_error_deg {
            card.worst_error_deg = d;
            card.worst_error_heading_deg = h;
        }
    }
    card.table = headings_every(options.table_step_deg)
        .map(|h| (h, card.deviation_at(h)))
        .collect();
    Ok(card)
}

/// Headings from 0 below 360 at `step` degrees.
fn headings_every(step: f64) -> impl Iterator<Item = f64> {
    let n = (360.0 / step - 1e-9).ceil().max(1.0) as usize;
    (0..n).map(move |k| k as f64 * step)
}

/// The deviation card of a corrected turn against its reference headings: the measured
/// heading is the azimuth `atan2(By, Bx)` when the references turn the same way, else
/// `360° − azimuth` (the sense whose differences agree better, [`MeasuredHeading`]).
///
/// # Errors
/// As [`deviation_card_with`].
pub fn deviation_card_of_turn(
    corrected: &[Vector3<f64>],
    reference_heading_deg: &[f64],
    options: &DeviationOptions,
) -> Result<DeviationCard, String> {
    if corrected.len() != reference_heading_deg.len() {
        return Err(format!(
            "{} reference headings for {} samples",
            reference_heading_deg.len(),
            corrected.len()
        ));
    }
    let az = azimuths_deg(corrected);
    let reversed: Vec<f64> = az.iter().map(|a| (360.0 - a).rem_euclid(360.0)).collect();
    let agreement =
        |m: &[f64]| circular_mean(m.iter().zip(reference_heading_deg).map(|(m, r)| m - r)).1;
    let (measured, sense) = if agreement(&reversed) > agreement(&az) {
        (reversed, MeasuredHeading::ReversedAzimuth)
    } else {
        (az, MeasuredHeading::Azimuth)
    };
    let mut card = deviation_card_with(&measured, reference_heading_deg, options)?;
    card.measured_heading = sense;
    Ok(card)
}

/// The parameters a heading error is propagated from, in one vector: α, β, γ (degrees), the
/// gains, the offsets (nT), θ, φ (degrees).
const N_PARAMS: usize = 11;

/// The orthogonality step's parameters of the vector, by their names in
/// [`OrthogonalitySection::correlation`] (the first 9 of [`params_of`]'s).
const ORTHO_NAMES: [&str; 9] = [
    "alpha_deg",
    "beta_deg",
    "gamma_deg",
    "kx",
    "ky",
    "kz",
    "ox_nt",
    "oy_nt",
    "oz_nt",
];

/// The tilt step's parameters, by their names in [`TiltSection::correlation`] (the last 2).
const TILT_NAMES: [&str; 2] = ["theta_deg", "phi_deg"];

/// Samples of the noise-free level turn the tilt is refitted to when an orthogonality
/// parameter moves (the turn's image through any affine correction is a plane, so a few evenly
/// spaced azimuths give its normal exactly).
const REFIT_TURN_SAMPLES: usize = 12;

fn params_of(o: &OrthogonalityModel, t: &TiltAngles) -> [f64; N_PARAMS] {
    [
        o.alpha_deg,
        o.beta_deg,
        o.gamma_deg,
        o.gains[0],
        o.gains[1],
        o.gains[2],
        o.offsets_nt[0],
        o.offsets_nt[1],
        o.offsets_nt[2],
        t.theta_deg,
        t.phi_deg,
    ]
}

/// The orthogonality correction of parameters `p` (as [`params_of`]).
fn orthogonality_of(kind: OrthogonalityModelKind, p: &[f64; N_PARAMS]) -> OrthogonalityModel {
    OrthogonalityModel {
        kind,
        alpha_deg: p[0],
        beta_deg: p[1],
        gamma_deg: p[2],
        gains: [p[3], p[4], p[5]],
        offsets_nt: [p[6], p[7], p[8]],
    }
}

/// The whole correction `B = C·(B1 − o)` of parameters `p`: `(C, o)`.
fn correction_of(
    kind: OrthogonalityModelKind,
    p: &[f64; N_PARAMS],
) -> Result<(Matrix3<f64>, Vector3<f64>), FitError> {
    let o = orthogonality_of(kind, p);
    let t = TiltAngles {
        theta_deg: p[9],
        phi_deg: p[10],
    };
    Ok((
        t.correction_matrix() * o.correction_matrix()?,
        Vector3::from(o.offsets_nt),
    ))
}

/// The covariance of parameters with 1σ `sigma`, correlated as `correlation` says: a
/// parameter with no σ (fixed, or not finite) has none; one with a σ that the correlation
/// does not name (a document written before correlations were kept) is taken as uncorrelated.
/// Names the correlation has beyond `names` (temperature terms, a drift) are left out: the
/// sub-block of these parameters is their covariance.
fn covariance_of<const N: usize>(
    names: &[&str; N],
    sigma: &[f64; N],
    correlation: &Correlation,
) -> SMatrix<f64, N, N> {
    let at = names.map(|n| correlation.parameters.iter().position(|p| p == n));
    let has = |i: usize| sigma[i].is_finite() && sigma[i] > 0.0;
    let mut cov = SMatrix::<f64, N, N>::zeros();
    for i in (0..N).filter(|&i| has(i)) {
        for j in (0..N).filter(|&j| has(j)) {
            let rho = if i == j {
                1.0
            } else {
                at[i]
                    .zip(at[j])
                    .and_then(|(a, b)| correlation.matrix.get(a)?.get(b).copied())
                    .filter(|r| r.is_finite())
                    .unwrap_or(0.0)
            };
            cov[(i, j)] = rho * sigma[i] * sigma[j];
        }
    }
    cov
}

/// The tilt (θ, φ, degrees) refitted, by the closed form of eq. (3), to the moments of a raw
/// turn corrected with orthogonality parameters `p`.
fn refitted_tilt(
    kind: OrthogonalityModelKind,
    p: &[f64; N_PARAMS],
    raw_turn: &TurnMoments,
) -> Result<(f64, f64), FitError> {
    let o = orthogonality_of(kind, p);
    let m = raw_turn.transformed(&o.correction_matrix()?, &Vector3::from(o.offsets_nt));
    let t = tilt_from_moments(&m)?;
    Ok((t.theta_deg(), t.phi_deg()))
}

/// The heading error of a calibration (see the module's doc): `corrected` is the turn after
/// both corrections (the tilt fit's outliers left out).
///
/// # Errors
/// [`FitError::BadOption`] for bad options or fewer than 2 samples; [`FitError::InvalidModel`]
/// when a parameter moved by its σ leaves the model's domain.
pub fn heading_error(
    orthogonality: &OrthogonalitySection,
    tilt: &TiltSection,
    corrected: &[Vector3<f64>],
    options: &DeviationOptions,
) -> Result<HeadingError, FitError> {
    let levels = TurnLevels::of(corrected, &Matrix3::identity(), &Vector3::zeros(), None);
    heading_error_of_levels(orthogonality, tilt, &levels, options)
}

/// What [`heading_error`] needs of the corrected turn: its mean horizontal and vertical field
/// and the sample standard deviation of the horizontal magnitude, nT.
#[derive(Clone, Copy, Debug)]
pub(crate) struct TurnLevels {
    count: usize,
    horizontal_nt: f64,
    vertical_nt: f64,
    horizontal_std_nt: f64,
}

impl TurnLevels {
    /// The levels of raw samples after the correction `B = C·(s − o)`, leaving out those
    /// `left_out` marks: one pass (in parts on a long turn), no copy of the samples.
    pub(crate) fn of(
        raw: &[Vector3<f64>],
        c: &Matrix3<f64>,
        o: &Vector3<f64>,
        left_out: Option<&[bool]>,
    ) -> Self {
        let [h, v] = crate::solve::stats::SpreadSums::of_items_where(
            raw,
            |i| crate::solve::robust::is_kept(left_out, i),
            |s| {
                let b = c * (s - o);
                // |B| of nT-sized readings neither overflows nor underflows: no hypot
                [(b.x * b.x + b.y * b.y).sqrt(), b.z]
            },
        );
        let (count, horizontal_nt, m2) = h.count_mean_m2();
        let (_, vertical_nt, _) = v.count_mean_m2();
        Self {
            count,
            horizontal_nt,
            vertical_nt,
            horizontal_std_nt: (m2 / (count as f64 - 1.0)).sqrt(),
        }
    }

    /// The mean horizontal field, nT.
    pub(crate) fn horizontal_nt(&self) -> f64 {
        self.horizontal_nt
    }
}

/// [`heading_error`] of the levels of the corrected turn.
pub(crate) fn heading_error_of_levels(
    orthogonality: &OrthogonalitySection,
    tilt: &TiltSection,
    levels: &TurnLevels,
    options: &DeviationOptions,
) -> Result<HeadingError, FitError> {
    options.check()?;
    if levels.count < 2 {
        return Err(FitError::BadOption(format!(
            "the heading error needs at least 2 corrected samples, got {}",
            levels.count
        )));
    }
    let (h, v, spread) = (
        levels.horizontal_nt,
        levels.vertical_nt,
        levels.horizontal_std_nt,
    );
    let model = orthogonality.model();
    let angles = tilt.angles();
    let p0 = params_of(&model, &angles);
    let e = &orthogonality.std_err;
    let ortho_sigma = [
        e.alpha_deg,
        e.beta_deg,
        e.gamma_deg,
        e.gains[0],
        e.gains[1],
        e.gains[2],
        e.offsets_nt[0],
        e.offsets_nt[1],
        e.offsets_nt[2],
    ];
    let tilt_sigma = [tilt.std_err.theta_deg, tilt.std_err.phi_deg];
    let ortho_cov = covariance_of(&ORTHO_NAMES, &ortho_sigma, &orthogonality.correlation);
    let tilt_cov = covariance_of(&TILT_NAMES, &tilt_sigma, &tilt.correlation);
    let sensor = model.sensor_matrix()?;
    let offsets = Vector3::from(model.offsets_nt);
    let tilt_sensor = angles.sensor_matrix();
    let raw_at = |a: f64| {
        let (s, c) = a.to_radians().sin_cos();
        sensor * (tilt_sensor * Vector3::new(h * c, h * s, v)) + offsets
    };
    // The tilt is fitted to the turn through the orthogonality correction: when an
    // orthogonality parameter moves, the tilt fitted through it moves too. Each orthogonality
    // parameter's step carries the tilt's change, refitted to a noise-free turn.
    let raw_turn = TurnMoments::of(
        &headings_every(360.0 / REFIT_TURN_SAMPLES as f64)
            .map(raw_at)
            .collect::<Vec<_>>(),
    );
    let tilt0 = refitted_tilt(model.kind, &p0, &raw_turn)?;
    let sigma: Vec<f64> = ortho_sigma.iter().chain(&tilt_sigma).copied().collect();
    // The corrections at p ± σ_k (no step for a parameter without a σ).
    let mut steps = Vec::new();
    for k in 0..N_PARAMS {
        if !(sigma[k].is_finite() && sigma[k] > 0.0) {
            steps.push(None);
            continue;
        }
        let mut pair = [p0; 2];
        for (p, sign) in pair.iter_mut().zip([1.0, -1.0]) {
            p[k] += sign * sigma[k];
            if k < ORTHO_NAMES.len() {
                let (theta, phi) = refitted_tilt(model.kind, p, &raw_turn)?;
                p[9] += theta - tilt0.0;
                p[10] += phi - tilt0.1;
            }
        }
        steps.push(Some([
            correction_of(model.kind, &pair[0])?,
            correction_of(model.kind, &pair[1])?,
        ]));
    }
    let mut azimuth_deg = Vec::new();
    let mut sigma_deg = Vec::new();
    for a in headings_every(options.heading_error_step_deg) {
        let raw = raw_at(a);
        // ∂azimuth/∂p_k by central difference, degrees per unit of p_k.
        let mut j = SVector::<f64, N_PARAMS>::zeros();
        for (k, step) in steps.iter().enumerate() {
            if let Some([(cp, op), (cm, om)]) = step {
                let az = |c: &Matrix3<f64>, o: &Vector3<f64>| {
                    let b = c * (raw - o);
                    b.y.atan2(b.x).to_degrees()
                };
                j[k] = 0.5 * wrap_deg(az(cp, op) - az(cm, om)) / sigma[k];
            }
        }
        let jo = j.fixed_rows::<9>(0);
        let jt = j.fixed_rows::<2>(9);
        let var =
            (jo.transpose() * ortho_cov * jo)[(0, 0)] + (jt.transpose() * tilt_cov * jt)[(0, 0)];
        azimuth_deg.push(a);
        sigma_deg.push(var.max(0.0).sqrt());
    }
    let m = sigma_deg.len().max(1) as f64;
    Ok(HeadingError {
        rms_deg: (sigma_deg.iter().map(|s| s * s).sum::<f64>() / m).sqrt(),
        max_deg: sigma_deg.iter().fold(0.0, |w: f64, s| w.max(*s)),
        azimuth_deg,
        sigma_deg,
        horizontal_nt: h,
        vertical_nt: v,
        residual_horizontal_std_nt: spread,
        residual_deg: spread.atan2(h).to_degrees(),
    })
}

#[cfg(test)]
mod tests;
