//! The one pipeline every shell calls: raw samples → orthogonality fit → its model applied to
//! the turn → tilt fit → the calibration document. Either step may be given alone.

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

use crate::calibration::certificate::{range_of, CertificateOptions, ReferenceKind};
use crate::calibration::certify::{add_levelness, certify, SessionFacts};
use crate::calibration::deviation::{
    deviation_card_of_turn, heading_error_of_levels, DeviationOptions, TurnLevels,
};
use crate::calibration::document::{
    CalibrationDocument, OrthogonalitySection, SiteCheck, TiltSection,
};
use crate::earth::geomag::{decimal_year, field_at, ModelField, Site};
use crate::earth::reference::ReferenceSeries;
use crate::error::FitError;
use crate::input::table::{RejectedLine, UnitsSource};
use crate::input::units::units_warning;
use crate::model::orthogonality::{
    fit_orthogonality_in_session, leave_one_out, OrthogonalityFit, OrthogonalityOptions, Session,
};
use crate::model::tilt::{fit_tilt, TiltFit, TiltOptions};

/// The samples of one step: raw readings (nT) and what is known of where they came from.
#[derive(Clone, Copy, Debug, Default)]
pub struct StepInput<'a> {
    /// Raw readings, nT.
    pub samples: &'a [Vector3<f64>],
    /// Lines of the source file that were not samples (carried into the document).
    pub rejected_lines: &'a [RejectedLine],
    /// The file line of each sample, when known (outliers are reported by line).
    pub lines: Option<&'a [usize]>,
    /// Where the units came from, when known: unless they were given (an option or the
    /// header), a field that is not an Earth's field in nT is warned about, naming the
    /// likely unit.
    pub units_source: Option<UnitsSource>,
    /// Each sample's time, s (a time column): drift is looked for, and a reference series
    /// or a drift term can be used.
    pub time_s: Option<&'a [f64]>,
    /// Each sample's sensor temperature, °C (a temperature column): the full model gets
    /// temperature terms.
    pub temperature_c: Option<&'a [f64]>,
    /// Each sample's reference heading, degrees (a heading column: a turntable's, a
    /// pelorus's): the tilt step gets a deviation card.
    pub heading_deg: Option<&'a [f64]>,
}

impl<'a> StepInput<'a> {
    /// Samples with nothing known of their source.
    #[must_use]
    pub fn new(samples: &'a [Vector3<f64>]) -> Self {
        Self {
            samples,
            ..Self::default()
        }
    }

    /// Outliers with their file lines, where known.
    fn with_lines(&self, outliers: &mut [crate::solve::robust::Outlier]) {
        if let Some(lines) = self.lines {
            for o in outliers {
                o.line = lines.get(o.sample - 1).copied();
            }
        }
    }

    /// The units warning, unless the units were given.
    fn units_warning(&self, median_field_nt: f64) -> Option<String> {
        match self.units_source {
            Some(UnitsSource::Option | UnitsSource::Header) => None,
            _ => units_warning(median_field_nt, whole_numbers(self.samples)),
        }
    }
}

/// Whether the samples' values are all integers, as raw counts are (judged on up to 4096 of
/// them spread over the run).
fn whole_numbers(samples: &[Vector3<f64>]) -> bool {
    /// Samples looked at, at most.
    const LOOKED_AT: usize = 4096;
    let step = samples.len().div_ceil(LOOKED_AT).max(1);
    !samples.is_empty()
        && samples
            .iter()
            .step_by(step)
            .all(|s| s.iter().all(|v| v.fract() == 0.0))
}

/// The median |B| of raw samples, nT (as read).
fn median_magnitude(samples: &[Vector3<f64>]) -> f64 {
    median_magnitude_about(samples, Vector3::zeros())
}

/// The median |B − o| of raw samples about offsets `o`, in the file's numbers (as read).
fn median_magnitude_about(samples: &[Vector3<f64>], offsets: Vector3<f64>) -> f64 {
    if samples.is_empty() {
        return f64::NAN;
    }
    let m: Vec<f64> = samples.iter().map(|s| (s - offsets).norm()).collect();
    crate::solve::robust::median_of(&m)
}

/// What [`calibrate`] is given: samples for the orthogonality step, the tilt step, or both.
#[derive(Clone, Copy, Debug, Default)]
pub struct CalibrationInput<'a> {
    /// Samples at arbitrary attitudes.
    pub orthogonality: Option<StepInput<'a>>,
    /// One turn on a level base.
    pub tilt: Option<StepInput<'a>>,
    /// An orthogonality correction fitted before (a saved document's section): applied to the
    /// turn and carried into the document when no orthogonality samples are given.
    pub prior_orthogonality: Option<&'a OrthogonalitySection>,
    /// A scalar reference (a proton/Overhauser magnetometer beside the sensor, or an
    /// observatory's F record), interpolated to the orthogonality samples' times.
    pub reference_series: Option<&'a ReferenceSeries>,
}

/// The options of both steps (camelCase keys in JS: `{ orthogonality: {…}, tilt: {…} }`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, rename_all = "camelCase", deny_unknown_fields)]
pub struct CalibrateOptions {
    /// Options of the orthogonality fit.
    pub orthogonality: OrthogonalityOptions,
    /// Options of the tilt fit (its `orthogonality` is set by the pipeline).
    pub tilt: TiltOptions,
    /// Also compute the leave-one-out held-out |B| error of the orthogonality model (N more
    /// fits); default false.
    pub held_out: bool,
    /// Where the session was made (for the field model WMM2025): with `date`, the measured
    /// inclination and total field are checked against the model after the tilt step.
    pub site: Option<Site>,
    /// The session's date, `YYYY-MM-DD` or a decimal year (the field model needs it).
    pub date: Option<String>,
    /// Use the field model's total field at the site as the orthogonality's reference field
    /// (all three gains fitted; its uncertainty one common scale of the gains, carried into
    /// their standard errors and correlations); default false. The site check then does not
    /// check the total field (`f_independent: false`).
    pub field_model_reference: bool,
    /// The site check flags a difference beyond this many standard errors; default 3.
    pub site_check_sigmas: f64,
    /// The heading error and the deviation card after the tilt step.
    pub deviation: DeviationOptions,
    /// The probability the expanded uncertainties U = k·u cover (k from Student's t for the
    /// fit's degrees of freedom); default 0.95.
    pub coverage_probability: f64,
    /// Who, what, where and from which files: the certificate's identification, session,
    /// reference instrument and input files (the shells give the issued time and the files).
    pub certificate: CertificateOptions,
}

impl Default for CalibrateOptions {
    fn default() -> Self {
        Self {
            orthogonality: OrthogonalityOptions::default(),
            tilt: TiltOptions::default(),
            held_out: false,
            site: None,
            date: None,
            field_model_reference: false,
            site_check_sigmas: 3.0,
            deviation: DeviationOptions::default(),
            coverage_probability: 0.95,
            certificate: CertificateOptions::default(),
        }
    }
}

/// A calibration: the document and the fits it was made from.
#[derive(Clone, Debug)]
pub struct Calibration {
    /// The `fluxcal/2` document.
    pub document: CalibrationDocument,
    /// The orthogonality fit, when that step was given.
    pub orthogonality: Option<OrthogonalityFit>,
    /// The tilt fit, when that step was given.
    pub tilt: Option<TiltFit>,
}

/// Which step of the pipeline.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Step {
    /// The orthogonality fit.
    Orthogonality,
    /// The tilt fit.
    Tilt,
}

impl std::fmt::Display for Step {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Step::Orthogonality => "orthogonality",
            Step::Tilt => "tilt",
        })
    }
}

/// Why [`calibrate`] gave no calibration.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum CalibrateError {
    /// Neither step has samples.
    #[error(
        "nothing to calibrate: give samples for the orthogonality step, the tilt step, or both"
    )]
    NoSteps,
    /// The field model could not be evaluated (site, date), or is asked for without them.
    #[error("field model: {0}")]
    FieldModel(String),
    /// The reference series cannot be used with these samples.
    #[error("reference series: {0}")]
    Reference(String),
    /// A step refused, with the reason.
    #[error("{step} step: {source}")]
    Step {
        /// The step that refused.
        step: Step,
        /// Its reason.
        source: FitError,
    },
}

impl CalibrateError {
    /// A machine-readable name of the error (JS: `error.kind`).
    #[must_use]
    pub fn kind(&self) -> &'static str {
        match self {
            CalibrateError::NoSteps => "no-steps",
            CalibrateError::FieldModel(_) => "field-model",
            CalibrateError::Reference(_) => "reference-series",
            CalibrateError::Step { source, .. } => source.kind(),
        }
    }

    /// The step that refused, if any (JS: `error.step`).
    #[must_use]
    pub fn step(&self) -> Option<Step> {
        match self {
            CalibrateError::NoSteps
            | CalibrateError::FieldModel(_)
            | CalibrateError::Reference(_) => None,
            CalibrateError::Step { step, .. } => Some(*step),
        }
    }

    /// The step's own reason, without the step's name (what the CLI prints after the file).
    #[must_use]
    pub fn reason(&self) -> String {
        match self {
            CalibrateError::NoSteps
            | CalibrateError::FieldModel(_)
            | CalibrateError::Reference(_) => self.to_string(),
            CalibrateError::Step { source, .. } => source.to_string(),
        }
    }
}

/// Fit what is given and build the document: the orthogonality step, then the tilt step with
/// the orthogonality correction (fitted here, or the prior one) applied to the turn.
///
/// # Errors
/// [`CalibrateError::NoSteps`] when neither step has samples; [`CalibrateError::Step`] with
/// the first refusal.
pub fn calibrate(
    input: &CalibrationInput<'_>,
    options: &CalibrateOptions,
) -> Result<Calibration, CalibrateError> {
    if input.orthogonality.is_none() && input.tilt.is_none() {
        return Err(CalibrateError::NoSteps);
    }
    crate::calibration::uncertainty::check_level_u_deg(options.tilt.level_u_deg).map_err(
        |source| CalibrateError::Step {
            step: Step::Tilt,
            source,
        },
    )?;
    let model_field = model_field(options)?;
    let step_err = |step| move |source| CalibrateError::Step { step, source };
    let mut ortho_section = input.prior_orthogonality.cloned();
    let mut ortho_fit = None;
    let mut o = options.orthogonality.clone();
    if options.field_model_reference {
        let m = model_field.as_ref().ok_or_else(|| {
            CalibrateError::FieldModel(
                "a reference field from the field model needs the site and the date".into(),
            )
        })?;
        if let Some(u) = o.reference_field_u_nt {
            return Err(CalibrateError::FieldModel(format!(
                "the field model's reference carries its own uncertainty ({} ± {:.0} nT): a reference field's uncertainty ({u} nT) goes only with a numeric reference field",
                m.model, m.uncertainty.f_nt
            )));
        }
        o.reference_field_nt = Some(m.f_nt);
        o.reference_field_u_nt = Some(m.uncertainty.f_nt);
    }
    if let Some(step) = &input.orthogonality {
        let o = &o;
        let reference = match (input.reference_series, step.time_s) {
            (Some(series), Some(t)) => Some(series.at_times(t).map_err(CalibrateError::Reference)?),
            (Some(_), None) => {
                return Err(CalibrateError::Reference(
                    "a reference series needs the samples' times: the file has no time column"
                        .into(),
                ))
            }
            (None, _) => None,
        };
        let session = Session {
            time_s: step.time_s,
            reference_nt: reference.as_deref(),
            temperature_c: step.temperature_c,
        };
        let mut fit = fit_orthogonality_in_session(step.samples, &session, o)
            .map_err(step_err(Step::Orthogonality))?;
        step.with_lines(&mut fit.outliers);
        // Judged from the readings about the fitted offsets, not the raw |B| (a hard iron of
        // 223 µT beside a field of 37.5 µT makes the raw magnitudes look like milligauss) and
        // not the fit's level (a reference field or series sets it, whatever the file's unit).
        let about_offsets = median_magnitude_about(step.samples, fit.model.offsets_nt.into());
        fit.report
            .warnings
            .extend(step.units_warning(about_offsets));
        let mut section = OrthogonalitySection::from_fit(
            &fit,
            o.reference_field_nt,
            step.rejected_lines.to_vec(),
        );
        section.reference_series = input.reference_series.map(|r| r.summary(o.reference_mode));
        if options.held_out {
            let held = leave_one_out(step.samples, o).map_err(step_err(Step::Orthogonality))?;
            section.held_out_rms_nt = Some(held.rms_nt);
        }
        if let (true, Some(m)) = (options.field_model_reference, &model_field) {
            section.warnings.push(field_model_warning(m));
        }
        ortho_section = Some(section);
        ortho_fit = Some(fit);
    }
    let mut tilt_fit = None;
    let mut tilt_section = None;
    if let Some(step) = &input.tilt {
        let t = TiltOptions {
            orthogonality: ortho_section
                .as_ref()
                .map(OrthogonalitySection::model)
                .or(options.tilt.orthogonality),
            ..options.tilt.clone()
        };
        let mut fit = fit_tilt(step.samples, &t).map_err(step_err(Step::Tilt))?;
        step.with_lines(&mut fit.outliers);
        if input.orthogonality.is_none() {
            // The turn through the orthogonality correction it was given, when it was given one
            // (its offsets taken out), else as read.
            let field = match &t.orthogonality {
                Some(m) => m
                    .correct(step.samples)
                    .map_or_else(|_| median_magnitude(step.samples), |b| median_magnitude(&b)),
                None => median_magnitude(step.samples),
            };
            fit.report.warnings.extend(step.units_warning(field));
        }
        let mut section = TiltSection::from_fit(&fit, step.rejected_lines.to_vec());
        add_levelness(
            &mut section.std_err,
            &mut section.correlation,
            options.tilt.level_u_deg,
        );
        tilt_section = Some(section);
        tilt_fit = Some(fit);
    }
    let mut document = CalibrationDocument::new(ortho_section, tilt_section);
    if let (Some(step), Some(fit)) = (&input.tilt, tilt_fit.as_mut()) {
        let warnings =
            compass(step, fit, &mut document, &options.deviation).map_err(step_err(Step::Tilt))?;
        fit.report.warnings.extend(warnings.iter().cloned());
        if let Some(t) = document.tilt.as_mut() {
            t.warnings.extend(warnings);
        }
    }
    if let Some(m) = model_field.clone() {
        let horizontal = match (&input.tilt, &document.tilt) {
            (Some(step), Some(_)) => {
                Some(mean_horizontal(step.samples, &document).map_err(step_err(Step::Tilt))?)
            }
            _ => None,
        };
        document.site_check = Some(site_check(&document, horizontal, m, options));
    }
    let facts = session_facts(
        input,
        options,
        &document,
        ortho_fit.as_ref(),
        tilt_fit.as_ref(),
    )
    .map_err(step_err(Step::Orthogonality))?;
    certify(&mut document, &facts, &options.certificate).map_err(step_err(
        if ortho_fit.is_some() {
            Step::Orthogonality
        } else {
            Step::Tilt
        },
    ))?;
    Ok(Calibration {
        document,
        orthogonality: ortho_fit,
        tilt: tilt_fit,
    })
}

/// The samples corrected at a time for the certificate's range of the corrected |B|.
const RANGE_BLOCK_SAMPLES: usize = 1 << 16;

/// What the certificate needs of the session: the fits' own standard errors, the reference,
/// the samples' times, temperatures and corrected fields, the options as used.
fn session_facts<'a>(
    input: &CalibrationInput<'a>,
    options: &CalibrateOptions,
    document: &CalibrationDocument,
    ortho: Option<&OrthogonalityFit>,
    tilt: Option<&TiltFit>,
) -> Result<SessionFacts<'a>, FitError> {
    let steps = || input.orthogonality.iter().chain(input.tilt.iter());
    // The corrected |B|'s range, a block of samples at a time: no corrected copy of a whole run
    // (24 MB for 10⁶ samples, which wasm memory would keep).
    let mut field_range: Option<(f64, f64)> = None;
    for step in steps() {
        let temperature_c = match step.temperature_c {
            Some(t) if t.len() != step.samples.len() => {
                // the document's own refusal, in its words, when its temperature terms need
                // them; else they are not read
                document.apply_at(step.samples, Some(t))?;
                None
            }
            other => other,
        };
        for (k, block) in step.samples.chunks(RANGE_BLOCK_SAMPLES).enumerate() {
            let from = k * RANGE_BLOCK_SAMPLES;
            let temperatures = temperature_c.map(|t| &t[from..from + block.len()]);
            let b = document.apply_at(block, temperatures)?;
            if let Some((lo, hi)) = range_of(b.iter().map(|v| v.norm())) {
                field_range = Some(field_range.map_or((lo, hi), |(l, h)| (l.min(lo), h.max(hi))));
            }
        }
    }
    let reference = if input.reference_series.is_some() && ortho.is_some() {
        Some((ReferenceKind::Series, None, None))
    } else if options.field_model_reference && ortho.is_some() {
        let m = model_field(options).ok().flatten();
        Some((
            ReferenceKind::FieldModel,
            m.as_ref().map(|m| m.model.clone()),
            m.map(|m| m.uncertainty.f_nt),
        ))
    } else if let (Some(_), Some(_)) = (options.orthogonality.reference_field_nt, ortho) {
        Some((
            ReferenceKind::ScalarMagnetometer,
            None,
            options.orthogonality.reference_field_u_nt,
        ))
    } else {
        None
    };
    let mut used = options.clone();
    used.certificate = CertificateOptions::default();
    Ok(SessionFacts {
        orthogonality_type_a: ortho.map(|f| {
            let temperature_terms = f.temperature.map_or(0, |t| {
                t.std_err
                    .omega_nt_per_c
                    .iter()
                    .chain(&t.std_err.kappa_per_c)
                    .filter(|&&e| e > 0.0)
                    .count()
            });
            let in_names = f
                .correlation
                .parameters
                .iter()
                .any(|p| p.starts_with("omega"));
            let free = f.correlation.parameters.len()
                + f.level_terms.len()
                + if in_names { 0 } else { temperature_terms };
            // (the fit's own part: a reference's common scale, added to the gains' σ by the
            // fit, is the budget's reference entry, not Type A)
            let mut type_a = f.std_err;
            if let Some(u) = f.field_u_nt {
                let s = u / f.field_nt;
                for (e, g) in type_a.gains.iter_mut().zip(f.model.gains) {
                    if *e > 0.0 {
                        *e = (*e * *e - (s * g).powi(2)).max(0.0).sqrt();
                    }
                }
            }
            (type_a, free)
        }),
        tilt_type_a: tilt.map(|f| f.std_err),
        reference,
        times: steps().filter_map(|s| s.time_s).collect(),
        orthogonality_temperatures: input.orthogonality.and_then(|s| s.temperature_c),
        tilt_temperatures: input.tilt.and_then(|s| s.temperature_c),
        field_range_nt: field_range,
        level_u_deg: options.tilt.level_u_deg,
        coverage_probability: options.coverage_probability,
        site: options
            .site
            .as_ref()
            .map(|s| format!("{:.5}°, {:.5}°, {} km", s.lat_deg, s.lon_deg, s.alt_km)),
        options: serde_json::to_value(&used).unwrap_or_default(),
    })
}

/// The compass after the tilt step: the heading error (with both corrections) and, with
/// reference headings, the deviation card, of the turn after the document's correction, the
/// tilt fit's outliers left out. What cannot be given is said in the returned warnings.
fn compass(
    step: &StepInput<'_>,
    fit: &TiltFit,
    document: &mut CalibrationDocument,
    options: &DeviationOptions,
) -> Result<Vec<String>, FitError> {
    options.check()?;
    let mut warnings = Vec::new();
    let left_out: Option<Vec<bool>> = (!fit.outliers.is_empty()).then(|| {
        let mut m = vec![false; step.samples.len()];
        for o in &fit.outliers {
            m[o.sample - 1] = true;
        }
        m
    });
    let thermal = step.temperature_c.is_some() && document.has_temperature_terms();
    // The corrected turn is only made when the deviation card or temperature terms need it;
    // otherwise its levels come from the raw samples in one pass.
    let corrected: Option<Vec<Vector3<f64>>> = if thermal || step.heading_deg.is_some() {
        Some(
            crate::solve::robust::kept_iter(
                &document.apply_at(step.samples, step.temperature_c)?,
                left_out.as_deref(),
            )
            .copied()
            .collect(),
        )
    } else {
        None
    };
    if let (Some(o), Some(t)) = (&document.orthogonality, &document.tilt) {
        let levels = match &corrected {
            Some(b) => TurnLevels::of(b, &Matrix3::identity(), &Vector3::zeros(), None),
            None => {
                let (c, offsets) = document.combined_correction()?;
                TurnLevels::of(step.samples, &c, &offsets, left_out.as_deref())
            }
        };
        match heading_error_of_levels(o, t, &levels, options) {
            Ok(h) => document.heading_error = Some(h),
            Err(e) => warnings.push(format!("no heading error: {e}")),
        }
    }
    let Some(headings) = step.heading_deg else {
        return Ok(warnings);
    };
    if headings.len() != step.samples.len() {
        warnings.push(format!(
            "no deviation card: {} reference headings for {} samples",
            headings.len(),
            step.samples.len()
        ));
        return Ok(warnings);
    }
    let headings: Vec<f64> = crate::solve::robust::kept_iter(headings, left_out.as_deref())
        .copied()
        .collect();
    let corrected = corrected.unwrap_or_default();
    match deviation_card_of_turn(&corrected, &headings, options) {
        Ok(card) => document.deviation = Some(card),
        Err(reason) => warnings.push(format!("no deviation card: {reason}")),
    }
    Ok(warnings)
}

/// The field model at the options' site and date, when both are given.
fn model_field(options: &CalibrateOptions) -> Result<Option<ModelField>, CalibrateError> {
    let fm = |e: crate::earth::geomag::GeomagError| CalibrateError::FieldModel(e.to_string());
    match (&options.site, &options.date) {
        (Some(site), Some(date)) => {
            let year = decimal_year(date).map_err(fm)?;
            Ok(Some(field_at(site, year).map_err(fm)?))
        }
        (Some(_), None) => Err(CalibrateError::FieldModel(
            "a site needs the session's date (YYYY-MM-DD) for the field model".into(),
        )),
        (None, Some(_)) | (None, None) => Ok(None),
    }
}

/// A reference field from the model: its uncertainty is one common scale of the three gains
/// (carried by the fit into their standard errors and correlations), said.
fn field_model_warning(m: &ModelField) -> String {
    format!(
        "the reference field is {}'s total field at the site, {:.0} ± {:.0} nT ({:.2} %): one common scale of the three gains, carried into their standard errors and correlations; it moves |B| and the gains' absolute values, not a heading",
        m.model,
        m.f_nt,
        m.uncertainty.f_nt,
        100.0 * m.uncertainty.f_nt / m.f_nt
    )
}

/// The mean horizontal field of the corrected turn, nT.
fn mean_horizontal(
    samples: &[Vector3<f64>],
    document: &CalibrationDocument,
) -> Result<f64, FitError> {
    let (c, o) = document.combined_correction()?;
    Ok(TurnLevels::of(samples, &c, &o, None).horizontal_nt())
}

/// The measured field against the model at the site: the inclination from the tilt step
/// (vertical against horizontal), the total field from the orthogonality step.
fn site_check(
    document: &CalibrationDocument,
    horizontal_nt: Option<f64>,
    model: ModelField,
    options: &CalibrateOptions,
) -> SiteCheck {
    let k = options.site_check_sigmas;
    let inclination = document
        .tilt
        .as_ref()
        .zip(horizontal_nt)
        .map(|(t, h)| t.vertical_nt.atan2(h).to_degrees());
    let f = document.orthogonality.as_ref().map(|o| o.field_nt);
    let mut notes = Vec::new();
    let mut flagged = false;
    let di = inclination.map(|i| i.abs() - model.inclination_deg.abs());
    if let (Some(i), Some(d)) = (inclination, di) {
        if i.signum() != model.inclination_deg.signum() && i != 0.0 {
            notes.push("the measured vertical has the opposite sign to the model's (the sensor's Z points up, the model's down): the magnitudes are compared".to_string());
        }
        if d.abs() > k * model.uncertainty.inclination_deg {
            flagged = true;
            notes.push(format!(
                "the measured inclination {:.2}° differs from {}'s {:.2} ± {:.2}° by {:.2}° ({:.0} sigma): a local anomaly, or a magnetic object near the sensor (a vehicle, rebar, a steel table, tools)?",
                i.abs(),
                model.model,
                model.inclination_deg.abs(),
                model.uncertainty.inclination_deg,
                d,
                d.abs() / model.uncertainty.inclination_deg
            ));
        }
    }
    // With the field model as the reference the measured total field is the model's own.
    let f_independent = !options.field_model_reference;
    let df = f.filter(|_| f_independent).map(|f| f - model.f_nt);
    if f.is_some() && !f_independent {
        notes.push(format!(
            "the total field is not checked: the fit was held to {}'s total field, so the measured field is the reference's own; the inclination is checked",
            model.model
        ));
    }
    if let (Some(f), Some(d)) = (f, df) {
        if d.abs() > k * model.uncertainty.f_nt {
            flagged = true;
            notes.push(format!(
                "the measured total field {f:.0} nT differs from {}'s {:.0} ± {:.0} nT by {d:+.0} nT ({:.0} sigma): a local anomaly, a magnetic object nearby, or the Z axis's scale (the gains are relative to Z unless a reference field was given)?",
                model.model,
                model.f_nt,
                model.uncertainty.f_nt,
                d.abs() / model.uncertainty.f_nt
            ));
        }
    }
    if !flagged {
        let what = if f_independent {
            "field"
        } else {
            "inclination"
        };
        notes.push(format!(
            "the measured {what} agrees with {} at the site within {k} sigma",
            model.model
        ));
    }
    SiteCheck {
        measured_inclination_deg: inclination,
        measured_f_nt: f,
        inclination_difference_deg: di,
        f_independent,
        f_difference_nt: df,
        flagged,
        notes,
        model,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::paper;

    #[test]
    fn both_steps_give_the_papers_figures_and_either_step_alone_its_section() {
        let (t1, t2) = (paper::table1(), paper::table2());
        let step = StepInput::new;
        let both = calibrate(
            &CalibrationInput {
                orthogonality: Some(step(&t1)),
                tilt: Some(step(&t2)),
                prior_orthogonality: None,
                reference_series: None,
            },
            &CalibrateOptions::default(),
        )
        .unwrap();
        let o = both.document.orthogonality.as_ref().unwrap();
        let t = both.document.tilt.as_ref().unwrap();
        assert!((o.alpha_deg - 0.5974).abs() < 1e-3 && (t.theta_deg - 0.3128).abs() < 1e-3);
        // The tilt alone, with the orthogonality section as the prior: the same tilt.
        let tilt_only = calibrate(
            &CalibrationInput {
                orthogonality: None,
                tilt: Some(step(&t2)),
                prior_orthogonality: Some(o),
                reference_series: None,
            },
            &CalibrateOptions::default(),
        )
        .unwrap();
        assert_eq!(tilt_only.document.tilt.unwrap().theta_deg, t.theta_deg);
        assert_eq!(tilt_only.document.orthogonality.as_ref(), Some(o));
        let err = calibrate(&CalibrationInput::default(), &CalibrateOptions::default());
        assert_eq!(
            err.unwrap_err().to_string(),
            "nothing to calibrate: give samples for the orthogonality step, the tilt step, or both"
        );
        // A refusal names its step.
        let err = calibrate(
            &CalibrationInput {
                orthogonality: Some(step(&t1)),
                tilt: Some(step(&t1)),
                prior_orthogonality: None,
                reference_series: None,
            },
            &CalibrateOptions::default(),
        )
        .unwrap_err();
        assert_eq!(err.step(), Some(Step::Tilt));
        assert_eq!(err.kind(), "horizontal-field-varies");
        assert!(err
            .to_string()
            .starts_with("tilt step: the tilt run is not a rotation about Z"));
    }

    /// The whole calibration (the full orthogonality model, robust trimming on, the tilt step)
    /// of 50 000 simulated samples a step, seven blocks of the product's, has the same bits in
    /// 1, 2, 3 or 7 parts: the document as JSON, and the fits as printed to the last digit.
    #[test]
    fn the_calibration_has_the_same_bits_in_any_number_of_parts() {
        use crate::model::orthogonality::{OrthogonalityModel, OrthogonalityModelKind};
        use crate::simulate::{simulate, RunKind, SimulationOptions};
        let sensor = OrthogonalityModel {
            kind: OrthogonalityModelKind::Full,
            alpha_deg: 0.6,
            beta_deg: -0.8,
            gamma_deg: -0.1,
            gains: [1.003, 0.996, 1.0],
            offsets_nt: [-330.0, -270.0, 200.0],
        };
        let n = 50_000;
        let run = |run, seed| {
            let mut samples = simulate(&SimulationOptions {
                run,
                samples: n,
                orthogonality: sensor,
                tilt: crate::model::tilt::TiltAngles {
                    theta_deg: 0.31,
                    phi_deg: -0.09,
                },
                noise_nt: 2.0,
                seed,
                ..SimulationOptions::default()
            })
            .unwrap();
            // outliers in several blocks, for the robust rounds to find
            for i in (777..n).step_by(6007) {
                samples[i].z += 500.0;
            }
            samples
        };
        let (attitudes, turn) = (run(RunKind::Attitudes, 1), run(RunKind::LevelTurn, 2));
        assert!(n > 6 * crate::parallel::BLOCK_SAMPLES);
        let mut options = CalibrateOptions::default();
        options.orthogonality.model = OrthogonalityModelKind::Full;
        assert!(options.orthogonality.robust.enabled && options.tilt.robust.enabled);
        let (cal, json) =
            crate::parallel::same_in_any_parts(crate::parallel::BLOCK_SAMPLES, || {
                let cal = calibrate(
                    &CalibrationInput {
                        orthogonality: Some(StepInput::new(&attitudes)),
                        tilt: Some(StepInput::new(&turn)),
                        ..CalibrationInput::default()
                    },
                    &options,
                )
                .unwrap();
                let json = serde_json::to_string(&cal.document).unwrap();
                (cal, json)
            });
        assert!(json.len() > 1000, "{json}");
        let (o, t) = (cal.orthogonality.unwrap(), cal.tilt.unwrap());
        assert!(!o.outliers.is_empty() && !t.outliers.is_empty());
        assert!((o.model.alpha_deg - 0.6).abs() < 0.01, "{:?}", o.model);
        assert!((t.angles.theta_deg - 0.31).abs() < 0.01, "{:?}", t.angles);
    }
}
