//! Filling a document's certificate: the uncertainty statement of each step and the
//! identification, session, reference, validity, frame and provenance sections, from what the
//! pipeline fitted and what the shells gave (see [`crate::calibration::certificate`]).

use crate::calibration::certificate::{
    certificate_id, measured_span_utc, range_of, CertificateOptions, Frame, Identification,
    InputFile, Provenance, ReferenceInfo, ReferenceKind, SessionInfo, Validity,
};
use crate::calibration::document::{CalibrationDocument, OrthogonalitySection, TiltSection};
use crate::calibration::uncertainty::{
    coverage_factor, BudgetEntry, Distribution, Sensitivity, Uncertainty,
};
use crate::error::FitError;
use crate::model::sensor::OrthogonalityStdErr;
use crate::model::tilt::TiltStdErr;

/// The parameters of a section, their names and standard errors, in the document's order.
fn ortho_params(e: &OrthogonalityStdErr) -> [(&'static str, f64); 9] {
    [
        ("alpha_deg", e.alpha_deg),
        ("beta_deg", e.beta_deg),
        ("gamma_deg", e.gamma_deg),
        ("kx", e.gains[0]),
        ("ky", e.gains[1]),
        ("kz", e.gains[2]),
        ("ox_nt", e.offsets_nt[0]),
        ("oy_nt", e.offsets_nt[1]),
        ("oz_nt", e.offsets_nt[2]),
    ]
}

/// The sensitivities of the non-zero coefficients.
fn sensitivities(named: impl IntoIterator<Item = (&'static str, f64)>) -> Vec<Sensitivity> {
    named
        .into_iter()
        .filter(|&(_, c)| c != 0.0 && c.is_finite())
        .map(|(p, c)| Sensitivity {
            parameter: p.to_string(),
            coefficient: c,
        })
        .collect()
}

/// The fit's Type A entry: u is the residual standard deviation s (nT, N − p in the
/// divisor), and each parameter's coefficient is its Type A standard error over s, so that
/// `cov = s²·(JᵀJ)⁻¹` is read back as coefficient·u.
fn type_a_entry(
    after_std_nt: f64,
    samples: usize,
    dof: usize,
    std_err: impl IntoIterator<Item = (&'static str, f64)>,
) -> BudgetEntry {
    let s = after_std_nt * (samples as f64 / dof as f64).sqrt();
    let per = |v: f64| if s > 0.0 { v / s } else { 0.0 };
    BudgetEntry {
        source: "fit (Type A)".into(),
        u: s,
        unit: "nT".into(),
        distribution: Distribution::StudentT,
        sensitivity: sensitivities(std_err.into_iter().map(|(p, v)| (p, per(v)))),
        in_std_err: true,
        note: Some("the residual standard deviation of the fit, N − p in the divisor".into()),
    }
}

/// The orthogonality section's statement. `type_a` is the fit's own standard errors (before
/// any Type B source was added to `section.std_err`); `reference_u_nt` the standard uncertainty
/// of the reference total field the fit was held to, when it is known (the field model's, or
/// the one entered with a numeric reference); `temperature_half_span_c` the largest |T − T0|
/// of the session's temperatures ([`half_span_c`]), for the temperature terms' entry.
///
/// # Errors
/// As [`coverage_factor`].
pub fn orthogonality_uncertainty(
    section: &OrthogonalitySection,
    type_a: &OrthogonalityStdErr,
    free_parameters: usize,
    reference_u_nt: Option<f64>,
    temperature_half_span_c: f64,
    coverage_probability: f64,
) -> Result<Uncertainty<OrthogonalityStdErr>, FitError> {
    let dof = section.samples.saturating_sub(free_parameters);
    let k = coverage_factor(dof, coverage_probability)?;
    let mut budget = vec![type_a_entry(
        section.after.std_nt,
        section.samples,
        dof,
        ortho_params(type_a),
    )];
    if let (Some(u), Some(f)) = (reference_u_nt, section.reference_field_nt) {
        // A common scale error of the reference moves the three gains in proportion (one
        // factor: their correlations carry it, and it turns no heading); the offsets, the
        // centre of the raw readings, do not move with it.
        let g = section.gains;
        budget.push(BudgetEntry {
            source: "reference field".into(),
            u,
            unit: "nT".into(),
            distribution: Distribution::Normal,
            // (the fitted gains only: a fixed gain carries nothing of it)
            sensitivity: sensitivities(
                [("kx", 0), ("ky", 1), ("kz", 2)]
                    .into_iter()
                    .filter(|&(_, i)| section.std_err.gains[i] > 0.0)
                    .map(|(name, i)| (name, g[i] / f)),
            ),
            in_std_err: true,
            note: None,
        });
    }
    if let Some(t) = &section.temperature {
        let span = temperature_half_span_c;
        let g = section.gains;
        let e = t.std_err;
        budget.push(BudgetEntry {
            source: "temperature".into(),
            u: span,
            unit: "degC".into(),
            distribution: Distribution::Normal,
            sensitivity: sensitivities([
                ("kx", g[0] * e.kappa_per_c[0]),
                ("ky", g[1] * e.kappa_per_c[1]),
                ("kz", g[2] * e.kappa_per_c[2]),
                ("ox_nt", e.omega_nt_per_c[0]),
                ("oy_nt", e.omega_nt_per_c[1]),
                ("oz_nt", e.omega_nt_per_c[2]),
            ]),
            in_std_err: false,
            note: Some("the temperature terms' standard errors times the distance from T0 to the edge of the validity range (u): what the corrected gains and offsets add away from T0; the parameters above are those at T0, whose std_err does not include it".into()),
        });
    }
    let e = &section.std_err;
    Ok(Uncertainty {
        dof,
        coverage_factor: k,
        coverage_probability,
        expanded: OrthogonalityStdErr {
            alpha_deg: k * e.alpha_deg,
            beta_deg: k * e.beta_deg,
            gamma_deg: k * e.gamma_deg,
            gains: e.gains.map(|v| k * v),
            offsets_nt: e.offsets_nt.map(|v| k * v),
        },
        budget,
    })
}

/// The largest |T − T0| over `temps`, °C.
#[must_use]
pub fn half_span_c(temps: &[f64], t0_c: f64) -> f64 {
    temps
        .iter()
        .filter(|t| t.is_finite())
        .fold(0.0, |m: f64, &t| m.max((t - t0_c).abs()))
}

/// The tilt section's statement. `type_a` is the fit's own standard errors; `level_u_deg` the
/// base's levelness (its standard uncertainty, degrees), which moves θ and φ one for one, as
/// they are measured against the turn axis.
///
/// # Errors
/// As [`coverage_factor`].
pub fn tilt_uncertainty(
    section: &TiltSection,
    type_a: &TiltStdErr,
    level_u_deg: Option<f64>,
    coverage_probability: f64,
) -> Result<Uncertainty<TiltStdErr>, FitError> {
    /// θ, φ and the level of Bz.
    const TILT_PARAMETERS: usize = 3;
    let dof = section.samples.saturating_sub(TILT_PARAMETERS);
    let k = coverage_factor(dof, coverage_probability)?;
    let mut budget = vec![type_a_entry(
        section.after.std_nt,
        section.samples,
        dof,
        [("theta_deg", type_a.theta_deg), ("phi_deg", type_a.phi_deg)],
    )];
    if let Some(u) = level_u_deg {
        budget.push(BudgetEntry {
            source: "base levelness".into(),
            u,
            unit: "deg".into(),
            distribution: Distribution::Normal,
            sensitivity: sensitivities([("theta_deg", 1.0), ("phi_deg", 1.0)]),
            in_std_err: true,
            note: Some("θ and φ are against the turn axis: a base tilted by ε moves each by up to ε against the true vertical".into()),
        });
    }
    let e = &section.std_err;
    Ok(Uncertainty {
        dof,
        coverage_factor: k,
        coverage_probability,
        expanded: TiltStdErr {
            theta_deg: k * e.theta_deg,
            phi_deg: k * e.phi_deg,
        },
        budget,
    })
}

/// The base's levelness added to θ's and φ's standard errors (in quadrature), independent of
/// the fit: their covariance stays, so their correlation shrinks as their σ grow.
pub fn add_levelness(
    std_err: &mut TiltStdErr,
    correlation: &mut crate::solve::fit::Correlation,
    level_u_deg: Option<f64>,
) {
    let Some(u) = level_u_deg else {
        return;
    };
    let old = [std_err.theta_deg, std_err.phi_deg];
    std_err.theta_deg = std_err.theta_deg.hypot(u);
    std_err.phi_deg = std_err.phi_deg.hypot(u);
    let new = [std_err.theta_deg, std_err.phi_deg];
    let factor = |name: &str| match name {
        "theta_deg" if new[0] > 0.0 => old[0] / new[0],
        "phi_deg" if new[1] > 0.0 => old[1] / new[1],
        _ => 1.0,
    };
    let f: Vec<f64> = correlation.parameters.iter().map(|n| factor(n)).collect();
    for (a, row) in correlation.matrix.iter_mut().enumerate() {
        for (b, rho) in row.iter_mut().enumerate() {
            if a != b {
                *rho *= f.get(a).copied().unwrap_or(1.0) * f.get(b).copied().unwrap_or(1.0);
            }
        }
    }
}

/// What the pipeline knows of a session, for [`certify`].
#[derive(Clone, Debug, Default)]
pub struct SessionFacts<'a> {
    /// The orthogonality fit's own (Type A) standard errors and its free parameters (the
    /// level's terms counted), when that step was fitted here.
    pub orthogonality_type_a: Option<(OrthogonalityStdErr, usize)>,
    /// The tilt fit's own (Type A) standard errors, when that step was fitted here.
    pub tilt_type_a: Option<TiltStdErr>,
    /// What the orthogonality fit was held to: its kind, its name (a field model's) and its
    /// standard uncertainty, nT, when known.
    pub reference: Option<(ReferenceKind, Option<String>, Option<f64>)>,
    /// The steps' sample times, s.
    pub times: Vec<&'a [f64]>,
    /// The orthogonality step's temperatures, °C.
    pub orthogonality_temperatures: Option<&'a [f64]>,
    /// The tilt step's temperatures, °C.
    pub tilt_temperatures: Option<&'a [f64]>,
    /// The smallest and largest corrected |B| of the steps' samples, nT.
    pub field_range_nt: Option<(f64, f64)>,
    /// The base's levelness, degrees, when given.
    pub level_u_deg: Option<f64>,
    /// The coverage probability of the expanded uncertainties.
    pub coverage_probability: f64,
    /// The site, in words, when one was given.
    pub site: Option<String>,
    /// The pipeline's options as used.
    pub options: serde_json::Value,
}

/// Fill the document's uncertainty statements and its certificate sections.
///
/// # Errors
/// As [`coverage_factor`] (a bad coverage probability; no degrees of freedom left).
pub fn certify(
    document: &mut CalibrationDocument,
    facts: &SessionFacts<'_>,
    certificate: &CertificateOptions,
) -> Result<(), FitError> {
    let p = facts.coverage_probability;
    if let (Some(o), Some((type_a, free))) =
        (document.orthogonality.as_mut(), &facts.orthogonality_type_a)
    {
        let span = match (&o.temperature, facts.orthogonality_temperatures) {
            (Some(t), Some(temps)) => half_span_c(temps, t.t0_c),
            _ => 0.0,
        };
        let u_ref = facts.reference.as_ref().and_then(|r| r.2);
        o.uncertainty = Some(orthogonality_uncertainty(o, type_a, *free, u_ref, span, p)?);
    }
    if let (Some(t), Some(type_a)) = (document.tilt.as_mut(), &facts.tilt_type_a) {
        t.uncertainty = Some(tilt_uncertainty(t, type_a, facts.level_u_deg, p)?);
    }
    // (the results with who, what and when: a reissue, another serial or other inputs is
    // another certificate, and an edit of any of them no longer matches its ID)
    let results =
        crate::calibration::json::compact(&(&document.orthogonality, &document.tilt, certificate));
    document.identification = Some(Identification {
        certificate_id: certificate_id(&results),
        sensor: certificate.sensor.clone(),
        customer: certificate.customer.clone(),
        laboratory: certificate.laboratory.clone(),
        operator: certificate.operator.clone(),
        authorized_by: certificate.authorized_by.clone(),
    });
    let times: Vec<f64> = facts.times.iter().flat_map(|t| t.iter().copied()).collect();
    let (start, end) = measured_span_utc(&times);
    document.session = Some(SessionInfo {
        measured_start_utc: start,
        measured_end_utc: end,
        issued_utc: certificate.issued_utc.clone(),
        location: certificate.location.clone().or_else(|| facts.site.clone()),
    });
    document.reference = facts
        .reference
        .as_ref()
        .map(|(kind, name, u)| ReferenceInfo {
            kind: *kind,
            instrument: certificate
                .reference_instrument
                .clone()
                .or_else(|| name.clone()),
            serial: certificate.reference_serial.clone(),
            certificate_id: certificate.reference_certificate_id.clone(),
            u_nt: *u,
        });
    let temps = facts
        .orthogonality_temperatures
        .into_iter()
        .chain(facts.tilt_temperatures)
        .flat_map(|t| t.iter().copied());
    let t_range = range_of(temps);
    document.validity = Some(Validity {
        temperature_min_c: t_range.map(|r| r.0),
        temperature_max_c: t_range.map(|r| r.1),
        field_min_nt: facts.field_range_nt.map(|r| r.0),
        field_max_nt: facts.field_range_nt.map(|r| r.1),
    });
    if document.tilt.is_some() {
        document.frame = Some(Frame {
            tilt_reference: "turn axis".into(),
            level_u_deg: facts.level_u_deg,
        });
    }
    let inputs: Vec<InputFile> = certificate.inputs.clone();
    document.provenance = Some(Provenance::of_this_build(facts.options.clone(), inputs));
    Ok(())
}
