//! The calibration document, `fluxcal/2`: what `fit-ortho`, `fit-tilt` and `calibrate` write
//! and `apply` reads (JSON, snake_case field names, angles in degrees, fields in nT).
//! `fluxcal/1` documents (without the uncertainty statements and the certificate's sections)
//! still read, apply and export.

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

use crate::calibration::certificate::{
    Frame, Identification, Provenance, ReferenceInfo, SessionInfo, Validity,
};
use crate::calibration::uncertainty::Uncertainty;
use crate::error::{DocumentError, FitError};
use crate::input::table::RejectedLine;
use crate::model::orthogonality::{
    OrthogonalityFit, OrthogonalityModel, OrthogonalityModelKind, OrthogonalityStdErr,
};
use crate::model::thermal::TemperatureTerms;
use crate::model::tilt::{TiltAngles, TiltFit, TiltStdErr};
use crate::solve::fit::Correlation;
use crate::solve::robust::Outlier;
use crate::solve::solver::{Method, Termination};
use crate::solve::stats::Spread;

/// The format this build writes (and the newest it reads).
pub const FORMAT: &str = "fluxcal/2";

/// The formats this build reads.
pub const READS: [&str; 2] = ["fluxcal/1", FORMAT];

/// A calibration: the orthogonality correction, the tilt correction, or both.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CalibrationDocument {
    /// [`FORMAT`] when written by this build; a `fluxcal/1` document read keeps its format.
    pub format: String,
    /// Who and what was calibrated (`fluxcal/2`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub identification: Option<Identification>,
    /// When and where (`fluxcal/2`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub session: Option<SessionInfo>,
    /// What the orthogonality fit was held to, when it was held to a reference (`fluxcal/2`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reference: Option<ReferenceInfo>,
    /// The temperatures and fields the samples covered (`fluxcal/2`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub validity: Option<Validity>,
    /// What θ and φ are measured against (`fluxcal/2`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frame: Option<Frame>,
    /// The software, its version, the options as used and the input files (`fluxcal/2`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub provenance: Option<Provenance>,
    /// The orthogonality correction, applied first.
    pub orthogonality: Option<OrthogonalitySection>,
    /// The tilt correction, applied to orthogonality-corrected data.
    pub tilt: Option<TiltSection>,
    /// The measured field against the field model at the session's site, when one was given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub site_check: Option<SiteCheck>,
    /// The heading error the calibration still implies against azimuth (both corrections).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub heading_error: Option<HeadingError>,
    /// The deviation card against the turn's reference headings, when it had them.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub deviation: Option<DeviationCard>,
}

/// The measured field against a field model (WMM2025) at the site: is the site clean?
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SiteCheck {
    /// What the model gives at the site and date, with its 1σ uncertainty.
    pub model: crate::earth::geomag::ModelField,
    /// The inclination the tilt step measured (vertical against horizontal), degrees.
    pub measured_inclination_deg: Option<f64>,
    /// The total field the orthogonality step measured, nT.
    pub measured_f_nt: Option<f64>,
    /// |measured| − |model| inclination, degrees.
    pub inclination_difference_deg: Option<f64>,
    /// Whether the measured total field is independent of the model's: false when the field
    /// model was the orthogonality's reference field (the measured field is then the model's
    /// own, and is not checked). Documents written before this field read as true.
    #[serde(default = "independent")]
    pub f_independent: bool,
    /// Measured − model total field, nT; none when the total field is not independent.
    pub f_difference_nt: Option<f64>,
    /// True when a difference is beyond the check's limit (a local anomaly, an object nearby).
    pub flagged: bool,
    /// What the check found, in words.
    pub notes: Vec<String>,
}

/// The serde default of [`SiteCheck::f_independent`]: an older document's total field was
/// checked.
fn independent() -> bool {
    true
}

/// The orthogonality part of a [`CalibrationDocument`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct OrthogonalitySection {
    /// "angles" or "full".
    pub model: OrthogonalityModelKind,
    /// α, degrees.
    pub alpha_deg: f64,
    /// β, degrees.
    pub beta_deg: f64,
    /// γ, degrees.
    pub gamma_deg: f64,
    /// Gains (kx, ky, kz).
    pub gains: [f64; 3],
    /// Offsets (ox, oy, oz), nT.
    pub offsets_nt: [f64; 3],
    /// Standard uncertainties u (k = 1; 0 for parameters the model fixes): the fit's and the
    /// Type B sources' the budget marks `in_std_err`.
    pub std_err: OrthogonalityStdErr,
    /// The GUM statement: ν, k, the expanded uncertainties U = k·u and the budget (`fluxcal/2`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub uncertainty: Option<Uncertainty<OrthogonalityStdErr>>,
    /// Correlations between the free parameters.
    #[serde(default)]
    pub correlation: Correlation,
    /// The total field the corrected |B| levels at, nT.
    pub field_nt: f64,
    /// The standard uncertainty of `field_nt`, nT, when it is a reference field's with a
    /// stated uncertainty (`--reference-field-u`, or the field model's).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub field_u_nt: Option<f64>,
    /// The reference total field the fit was held to, nT, if any.
    #[serde(default)]
    pub reference_field_nt: Option<f64>,
    /// "lm" or "paper-cg".
    pub method: Method,
    /// Samples used.
    pub samples: usize,
    /// Lines of the input file that were skipped, with the reason.
    #[serde(default)]
    pub rejected_lines: Vec<RejectedLine>,
    /// Samples the robust fit left out, with their residuals (apart from `rejected_lines`).
    #[serde(default)]
    pub outliers: Vec<Outlier>,
    /// |B| spread before the correction.
    pub before: Spread,
    /// |B| spread after the correction.
    pub after: Spread,
    /// Optimiser iterations.
    pub iterations: usize,
    /// Why the optimiser stopped.
    pub termination: Termination,
    /// Condition number of the start Jacobian.
    #[serde(default)]
    pub condition_number: f64,
    /// Doubts about the result.
    #[serde(default)]
    pub warnings: Vec<String>,
    /// Leave-one-out held-out |B| error RMS, nT, when it was computed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub held_out_rms_nt: Option<f64>,
    /// Temperature terms: the gains and offsets above are those at `t0_c`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub temperature: Option<TemperatureTerms>,
    /// What `model: auto` compared (each candidate's held-out |B| error) and chose.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model_choice: Option<crate::model::orthogonality::ModelChoice>,
    /// The trend of the |B| residuals against time, when the samples have times.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub residual_trend: Option<crate::solve::stats::Trend>,
    /// The scalar reference series the fit was held to: its span, cadence and mode.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reference_series: Option<crate::earth::reference::ReferenceSummary>,
}

/// The tilt part of a [`CalibrationDocument`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TiltSection {
    /// θ, degrees.
    pub theta_deg: f64,
    /// φ, degrees.
    pub phi_deg: f64,
    /// Standard uncertainties u (k = 1): the fit's, and the base's levelness when given.
    pub std_err: TiltStdErr,
    /// The GUM statement: ν, k, the expanded uncertainties U = k·u and the budget (`fluxcal/2`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub uncertainty: Option<Uncertainty<TiltStdErr>>,
    /// Correlation of θ and φ.
    #[serde(default)]
    pub correlation: Correlation,
    /// Mean vertical field of the corrected turn, nT.
    pub vertical_nt: f64,
    /// "closed-form", "lm" or "paper-cg".
    pub method: Method,
    /// Samples used.
    pub samples: usize,
    /// Lines of the input file that were skipped, with the reason.
    #[serde(default)]
    pub rejected_lines: Vec<RejectedLine>,
    /// Samples the robust fit left out, with their residuals (apart from `rejected_lines`).
    #[serde(default)]
    pub outliers: Vec<Outlier>,
    /// Bz spread before the tilt correction (after the orthogonality correction).
    pub before: Spread,
    /// Bz spread after the tilt correction.
    pub after: Spread,
    /// Optimiser iterations.
    pub iterations: usize,
    /// Why the optimiser stopped.
    pub termination: Termination,
    /// Condition number of the start Jacobian.
    #[serde(default)]
    pub condition_number: f64,
    /// Doubts about the result.
    #[serde(default)]
    pub warnings: Vec<String>,
}

impl OrthogonalitySection {
    /// The section of a fit, with the input's rejected lines.
    #[must_use]
    pub fn from_fit(
        fit: &OrthogonalityFit,
        reference_field_nt: Option<f64>,
        rejected_lines: Vec<RejectedLine>,
    ) -> Self {
        let m = &fit.model;
        let r = &fit.report;
        Self {
            model: m.kind,
            alpha_deg: m.alpha_deg,
            beta_deg: m.beta_deg,
            gamma_deg: m.gamma_deg,
            gains: m.gains,
            offsets_nt: m.offsets_nt,
            std_err: fit.std_err,
            uncertainty: None,
            correlation: fit.correlation.clone(),
            field_nt: fit.field_nt,
            field_u_nt: fit.field_u_nt,
            reference_field_nt,
            method: r.method,
            samples: r.samples,
            rejected_lines,
            outliers: fit.outliers.clone(),
            before: r.before,
            after: r.after,
            iterations: r.iterations,
            termination: r.termination,
            condition_number: r.condition_number,
            warnings: r.warnings.clone(),
            held_out_rms_nt: None,
            temperature: fit.temperature,
            model_choice: fit.model_choice.clone(),
            residual_trend: fit.residual_trend,
            reference_series: None,
        }
    }

    /// The correction this section describes.
    #[must_use]
    pub fn model(&self) -> OrthogonalityModel {
        OrthogonalityModel {
            kind: self.model,
            alpha_deg: self.alpha_deg,
            beta_deg: self.beta_deg,
            gamma_deg: self.gamma_deg,
            gains: self.gains,
            offsets_nt: self.offsets_nt,
        }
    }
}

impl TiltSection {
    /// The section of a fit, with the input's rejected lines.
    #[must_use]
    pub fn from_fit(fit: &TiltFit, rejected_lines: Vec<RejectedLine>) -> Self {
        let r = &fit.report;
        Self {
            theta_deg: fit.angles.theta_deg,
            phi_deg: fit.angles.phi_deg,
            std_err: fit.std_err,
            uncertainty: None,
            correlation: fit.correlation.clone(),
            vertical_nt: fit.vertical_nt,
            method: r.method,
            samples: r.samples,
            rejected_lines,
            outliers: fit.outliers.clone(),
            before: r.before,
            after: r.after,
            iterations: r.iterations,
            termination: r.termination,
            condition_number: r.condition_number,
            warnings: r.warnings.clone(),
        }
    }

    /// The correction this section describes.
    #[must_use]
    pub fn angles(&self) -> TiltAngles {
        TiltAngles {
            theta_deg: self.theta_deg,
            phi_deg: self.phi_deg,
        }
    }
}

impl CalibrationDocument {
    /// A document with the given sections.
    #[must_use]
    pub fn new(orthogonality: Option<OrthogonalitySection>, tilt: Option<TiltSection>) -> Self {
        Self {
            format: FORMAT.to_string(),
            identification: None,
            session: None,
            reference: None,
            validity: None,
            frame: None,
            provenance: None,
            orthogonality,
            tilt,
            site_check: None,
            heading_error: None,
            deviation: None,
        }
    }

    /// Pretty JSON text of the document.
    #[must_use]
    pub fn to_json(&self) -> String {
        // Serialising plain numbers, strings and vectors cannot fail.
        crate::calibration::json::pretty(self)
    }

    /// Read a document (`fluxcal/1` or `fluxcal/2`), refusing other and newer formats with a
    /// clear reason.
    ///
    /// # Errors
    /// [`DocumentError`] naming what is wrong.
    pub fn from_json(text: &str) -> Result<Self, DocumentError> {
        let text = text.trim_start_matches('\u{feff}');
        let value: serde_json::Value =
            serde_json::from_str(text).map_err(|e| DocumentError::NotJson(e.to_string()))?;
        let format = match value.get("format") {
            Some(serde_json::Value::String(s)) => s.clone(),
            Some(other) => {
                return Err(DocumentError::BadField(format!(
                    "\"format\" must be a string, got {other}"
                )))
            }
            None => return Err(DocumentError::NoFormat),
        };
        if !READS.contains(&format.as_str()) {
            let newer = format
                .strip_prefix("fluxcal/")
                .and_then(|v| v.parse::<u32>().ok())
                .is_some_and(|v| v > 2);
            return Err(if newer {
                DocumentError::NewerFormat {
                    found: format,
                    supported: FORMAT,
                }
            } else {
                DocumentError::UnknownFormat {
                    found: format,
                    supported: FORMAT,
                }
            });
        }
        // Read again from the text, not from the Value: each type's Deserialize is then compiled
        // for one deserializer only (in the wasm module, options come as text too), and the
        // refusal names the line and column.
        let doc: CalibrationDocument =
            serde_json::from_str(text).map_err(|e| DocumentError::BadField(e.to_string()))?;
        if doc.orthogonality.is_none() && doc.tilt.is_none() {
            return Err(DocumentError::Empty);
        }
        doc.validate()?;
        Ok(doc)
    }

    fn validate(&self) -> Result<(), DocumentError> {
        if let Some(o) = &self.orthogonality {
            let m = o.model();
            let all = [m.alpha_deg, m.beta_deg, m.gamma_deg]
                .into_iter()
                .chain(m.gains)
                .chain(m.offsets_nt);
            if all.into_iter().any(|v| !v.is_finite()) {
                return Err(DocumentError::BadField(
                    "an orthogonality parameter is not a finite number".into(),
                ));
            }
            m.correction_matrix()?;
        }
        if let Some(t) = &self.tilt {
            if !(t.theta_deg.is_finite() && t.phi_deg.is_finite()) {
                return Err(DocumentError::BadField(
                    "a tilt angle is not a finite number".into(),
                ));
            }
        }
        Ok(())
    }

    /// The whole correction as one affine map, `B = C·(B1 − o)`: `C = A0ᵀ·(K·A)⁻¹`
    /// (identity parts where a section is absent) and `o` the offsets, nT.
    ///
    /// # Errors
    /// [`FitError::InvalidModel`] when the orthogonality parameters cannot be inverted.
    pub fn combined_correction(&self) -> Result<(Matrix3<f64>, Vector3<f64>), FitError> {
        let (ortho, offsets) = match &self.orthogonality {
            Some(o) => (o.model().correction_matrix()?, Vector3::from(o.offsets_nt)),
            None => (Matrix3::identity(), Vector3::zeros()),
        };
        let tilt = self
            .tilt
            .as_ref()
            .map_or_else(Matrix3::identity, |t| t.angles().correction_matrix());
        Ok((tilt * ortho, offsets))
    }

    /// A C header for firmware: the combined correction matrix and offsets as constants,
    /// with the parameters, their standard errors and the equation in comments.
    ///
    /// # Errors
    /// As [`CalibrationDocument::combined_correction`].
    pub fn c_header(&self) -> Result<String, FitError> {
        let (c, o) = self.combined_correction()?;
        let mut h = String::new();
        h.push_str("/* fluxcal calibration (format ");
        h.push_str(&self.format);
        h.push_str("), generated by fluxcal ");
        h.push_str(env!("CARGO_PKG_VERSION"));
        h.push_str(
            ".
 *
 * Corrected field, nT:  B = FLUXCAL_MATRIX * (B_raw - FLUXCAL_OFFSET_NT)
",
        );
        h.push_str(
            " * (the orthogonality correction (K*A)^-1 followed by the tilt correction A0^T).
",
        );
        if let Some(s) = &self.orthogonality {
            h.push_str(&format!(
                " *
 * orthogonality ({:?} model, {} samples; u = standard uncertainty, k = 1): alpha {:.5} (u {:.5}) deg, beta {:.5} (u {:.5}) deg, gamma {:.5} (u {:.5}) deg
 *   gains {:?}, offsets {:?} nT; |B| std {:.2} -> {:.2} nT
",
                s.model.describe(), s.samples, s.alpha_deg, s.std_err.alpha_deg, s.beta_deg, s.std_err.beta_deg,
                s.gamma_deg, s.std_err.gamma_deg, s.gains, s.offsets_nt, s.before.std_nt, s.after.std_nt
            ));
        }
        if let Some(t) = &self.tilt {
            h.push_str(&format!(
                " * tilt ({} samples, against the turn axis): theta {:.5} (u {:.5}) deg, phi {:.5} (u {:.5}) deg; Bz std {:.2} -> {:.2} nT
",
                t.samples, t.theta_deg, t.std_err.theta_deg, t.phi_deg, t.std_err.phi_deg,
                t.before.std_nt, t.after.std_nt
            ));
        }
        h.push_str(
            " */
#ifndef FLUXCAL_CALIBRATION_H
#define FLUXCAL_CALIBRATION_H

",
        );
        h.push_str(&self.c_identification());
        h.push_str(
            "static const double FLUXCAL_MATRIX[3][3] = {
",
        );
        for r in 0..3 {
            h.push_str(&format!(
                "    {{ {:.17e}, {:.17e}, {:.17e} }},
",
                c[(r, 0)],
                c[(r, 1)],
                c[(r, 2)]
            ));
        }
        h.push_str(
            "};

",
        );
        h.push_str(&format!(
            "static const double FLUXCAL_OFFSET_NT[3] = {{ {:.17e}, {:.17e}, {:.17e} }};

",
            o.x, o.y, o.z
        ));
        if let Some((o, t)) = self
            .orthogonality
            .as_ref()
            .and_then(|o| o.temperature.map(|t| (o, t)))
        {
            h.push_str(&thermal_c(o, &t, self.tilt.as_ref())?);
        }
        h.push_str(
            "#endif /* FLUXCAL_CALIBRATION_H */
",
        );
        Ok(h)
    }

    /// The certificate's identifier: the document's own, or (a `fluxcal/1` document) the
    /// content hash of its results.
    #[must_use]
    pub fn certificate_id(&self) -> String {
        self.identification.as_ref().map_or_else(
            || {
                let results = crate::calibration::json::compact(&(&self.orthogonality, &self.tilt));
                crate::calibration::certificate::certificate_id(&results)
            },
            |i| i.certificate_id.clone(),
        )
    }

    /// The calibration's date, `YYYY-MM-DD`: the last sample's, else the issue's, when known.
    #[must_use]
    pub fn calibration_date(&self) -> Option<String> {
        let s = self.session.as_ref()?;
        let t = s.measured_end_utc.as_ref().or(s.issued_utc.as_ref())?;
        t.get(..10).map(str::to_string)
    }

    /// The header's identification macros: the certificate, the sensor, the date and the
    /// temperatures the calibration holds over (the last two where known).
    fn c_identification(&self) -> String {
        let serial = self
            .identification
            .as_ref()
            .and_then(|i| i.sensor.serial.clone())
            .unwrap_or_default();
        let mut h = format!(
            "#define FLUXCAL_CERT_ID \"{}\"\n#define FLUXCAL_SENSOR_SERIAL {}\n",
            self.certificate_id(),
            c_string(&serial)
        );
        if let Some(d) = self.calibration_date() {
            h.push_str(&format!("#define FLUXCAL_CAL_DATE {}\n", c_string(&d)));
        }
        let v = self.validity.as_ref();
        if let Some(t) = v.and_then(|v| v.temperature_min_c) {
            h.push_str(&format!("#define FLUXCAL_VALID_T_MIN_C ({t:.17e})\n"));
        }
        if let Some(t) = v.and_then(|v| v.temperature_max_c) {
            h.push_str(&format!("#define FLUXCAL_VALID_T_MAX_C ({t:.17e})\n"));
        }
        h.push('\n');
        h
    }

    /// Apply the document to raw component columns (nT): `[x, y, z, |B|]` corrected, through
    /// the combined matrix in one pass, without building vectors (what the JS API returns).
    ///
    /// # Errors
    /// [`FitError::BadOption`] for columns of different lengths; as [`CalibrationDocument::apply`].
    pub fn apply_to_columns(
        &self,
        x: &[f64],
        y: &[f64],
        z: &[f64],
    ) -> Result<[Vec<f64>; 4], FitError> {
        crate::input::vectors::check_column_lengths(x, y, z)?;
        self.apply_combined(
            (0..x.len()).map(|i| Vector3::new(x[i], y[i], z[i])),
            x.len(),
        )
    }

    /// [`apply_to_columns`](Self::apply_to_columns) of readings as vectors: the same numbers.
    ///
    /// # Errors
    /// As [`CalibrationDocument::apply`].
    pub fn apply_to_vectors(&self, raw: &[Vector3<f64>]) -> Result<[Vec<f64>; 4], FitError> {
        self.apply_combined(raw.iter().copied(), raw.len())
    }

    /// The combined correction applied to `n` readings: x, y, z and |B|.
    fn apply_combined(
        &self,
        raw: impl Iterator<Item = Vector3<f64>>,
        n: usize,
    ) -> Result<[Vec<f64>; 4], FitError> {
        let (c, o) = self.combined_correction()?;
        let mut out = [
            Vec::with_capacity(n),
            Vec::with_capacity(n),
            Vec::with_capacity(n),
            Vec::with_capacity(n),
        ];
        for v in raw {
            let b = c * (v - o);
            out[0].push(b.x);
            out[1].push(b.y);
            out[2].push(b.z);
            out[3].push(b.norm());
        }
        Ok(out)
    }

    /// Whether the orthogonality section has temperature terms (a correction that depends on
    /// each sample's temperature, see [`CalibrationDocument::apply_at`]).
    #[must_use]
    pub fn has_temperature_terms(&self) -> bool {
        self.orthogonality
            .as_ref()
            .is_some_and(|o| o.temperature.is_some())
    }

    /// Apply the document to raw readings taken at the given temperatures (°C): with
    /// temperature terms each sample is corrected at its own temperature; without temperatures
    /// (`None`) at the terms' T0, as [`CalibrationDocument::apply`].
    ///
    /// # Errors
    /// As [`CalibrationDocument::apply`]; [`FitError::BadOption`] when the temperatures and
    /// the samples differ in number.
    pub fn apply_at(
        &self,
        raw: &[Vector3<f64>],
        temperature_c: Option<&[f64]>,
    ) -> Result<Vec<Vector3<f64>>, FitError> {
        let thermal = self
            .orthogonality
            .as_ref()
            .and_then(|o| o.temperature.map(|t| (o.model(), t)));
        let (Some((model, terms)), Some(temps)) = (thermal, temperature_c) else {
            return self.apply(raw);
        };
        if temps.len() != raw.len() {
            return Err(FitError::BadOption(format!(
                "{} temperatures for {} samples",
                temps.len(),
                raw.len()
            )));
        }
        let tilt = self
            .tilt
            .as_ref()
            .map_or_else(Matrix3::identity, |t| t.angles().correction_matrix());
        raw.iter()
            .zip(temps)
            .map(|(s, &t)| Ok(tilt * terms.correct(&model, s, t)?))
            .collect()
    }

    /// Apply the document to raw readings (nT): orthogonality first, then tilt (with
    /// temperature terms, at their T0).
    ///
    /// # Errors
    /// [`FitError::InvalidModel`] when the orthogonality parameters cannot be inverted.
    pub fn apply(&self, raw: &[Vector3<f64>]) -> Result<Vec<Vector3<f64>>, FitError> {
        let mut b = match &self.orthogonality {
            Some(o) => o.model().correct(raw)?,
            None => raw.to_vec(),
        };
        if let Some(t) = &self.tilt {
            b = t.angles().correct(&b);
        }
        Ok(b)
    }
}

/// A C string literal of text: quotes, backslashes and control characters escaped.
fn c_string(text: &str) -> String {
    let mut out = String::from("\"");
    for c in text.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '?' => out.push_str("\\?"),
            c if c.is_ascii_graphic() || c == ' ' => out.push(c),
            c => {
                let mut b = [0u8; 4];
                for byte in c.encode_utf8(&mut b).bytes() {
                    // (octal, three digits: a following digit cannot extend it)
                    out.push_str(&format!("\\{byte:03o}"));
                }
            }
        }
    }
    out.push('"');
    out
}

/// The C of a correction with temperature terms: constants and `fluxcal_correct`, a function of
/// the sensor temperature. (FLUXCAL_MATRIX and FLUXCAL_OFFSET_NT hold the correction at T0.)
fn thermal_c(
    o: &OrthogonalitySection,
    t: &TemperatureTerms,
    tilt: Option<&TiltSection>,
) -> Result<String, FitError> {
    let a_inv = o
        .model()
        .axis_matrix()?
        .try_inverse()
        .ok_or_else(|| FitError::InvalidModel("the axis matrix is singular".into()))?;
    let tilt = tilt.map_or_else(Matrix3::identity, |t| t.angles().correction_matrix());
    let m = tilt * a_inv;
    let v3 = |v: [f64; 3]| format!("{{ {:.17e}, {:.17e}, {:.17e} }}", v[0], v[1], v[2]);
    let mut c = String::new();
    c.push_str(&format!(
        "/* Temperature terms (T0 = {:.3} C): o(T) = o0 + omega (T - T0), k(T) = k0 (1 + kappa (T - T0));
 * B = FLUXCAL_AXIS_TILT * ((B_raw - o(T)) / k(T)), componentwise division. */
static const double FLUXCAL_T0_C = {:.17e};
static const double FLUXCAL_OFFSET_T0_NT[3] = {};
static const double FLUXCAL_GAIN_T0[3] = {};
static const double FLUXCAL_OMEGA_NT_PER_C[3] = {};
static const double FLUXCAL_KAPPA_PER_C[3] = {};
static const double FLUXCAL_AXIS_TILT[3][3] = {{
",
        t.t0_c,
        t.t0_c,
        v3(o.offsets_nt),
        v3(o.gains),
        v3(t.omega_nt_per_c),
        v3(t.kappa_per_c)
    ));
    for r in 0..3 {
        c.push_str(&format!("    {},\n", v3([m[(r, 0)], m[(r, 1)], m[(r, 2)]])));
    }
    c.push_str(
        "};

/* The corrected field (nT) of a raw reading (nT) taken at temp_c (degrees C). */
static inline void fluxcal_correct(const double raw[3], double temp_c, double out[3])
{
    double v[3];
    double dt = temp_c - FLUXCAL_T0_C;
    for (int j = 0; j < 3; j++)
        v[j] = (raw[j] - (FLUXCAL_OFFSET_T0_NT[j] + FLUXCAL_OMEGA_NT_PER_C[j] * dt))
               / (FLUXCAL_GAIN_T0[j] * (1.0 + FLUXCAL_KAPPA_PER_C[j] * dt));
    for (int r = 0; r < 3; r++)
        out[r] = FLUXCAL_AXIS_TILT[r][0] * v[0] + FLUXCAL_AXIS_TILT[r][1] * v[1]
               + FLUXCAL_AXIS_TILT[r][2] * v[2];
}

",
    );
    Ok(c)
}

// The compass after both corrections (computed in `crate::calibration::deviation`).

/// The heading error a calibration still implies, against azimuth.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct HeadingError {
    /// The azimuths the error is given at, degrees 0..360.
    pub azimuth_deg: Vec<f64>,
    /// 1σ heading error at each azimuth from the parameters' standard errors, degrees.
    pub sigma_deg: Vec<f64>,
    /// RMS of `sigma_deg` over the azimuths, degrees.
    pub rms_deg: f64,
    /// Largest of `sigma_deg`, degrees.
    pub max_deg: f64,
    /// Mean horizontal field of the corrected turn (H), nT.
    pub horizontal_nt: f64,
    /// Mean vertical field of the corrected turn (V), nT.
    pub vertical_nt: f64,
    /// Standard deviation of the corrected turn's horizontal magnitude about its mean, nT.
    pub residual_horizontal_std_nt: f64,
    /// The heading error the residuals imply, `atan(residual_horizontal_std_nt / H)`, degrees.
    pub residual_deg: f64,
}

/// Where the measured headings of a card come from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum MeasuredHeading {
    /// Given as such (a direct call of [`deviation_card`](crate::calibration::deviation::deviation_card)).
    #[default]
    Given,
    /// The azimuth `atan2(By, Bx)`: the references turn the same way.
    Azimuth,
    /// `360° − atan2(By, Bx)`, i.e. `atan2(−By, Bx)`: the references turn the other way (a
    /// compass heading, clockwise, of a sensor with Z down and X forward).
    ReversedAzimuth,
}

/// The classic deviation card: `δ = A + B sin H + C cos H + D sin 2H + E cos 2H`, degrees.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DeviationCard {
    /// A, the constant deviation, degrees.
    pub a_deg: f64,
    /// B, the coefficient of sin H, degrees.
    pub b_deg: f64,
    /// C, the coefficient of cos H, degrees.
    pub c_deg: f64,
    /// D, the coefficient of sin 2H, degrees.
    pub d_deg: f64,
    /// E, the coefficient of cos 2H, degrees.
    pub e_deg: f64,
    /// 1σ standard errors of A, B, C, D, E, degrees.
    pub std_err: [f64; 5],
    /// RMS of the deviations about the fitted curve, degrees.
    pub residual_rms_deg: f64,
    /// Largest |δ − fit| over the reference headings, degrees.
    pub worst_residual_deg: f64,
    /// The card's worst error: the largest |fitted δ| over headings 0..360, degrees.
    pub worst_error_deg: f64,
    /// The heading of the worst error, degrees.
    pub worst_error_heading_deg: f64,
    /// Reference headings fitted.
    pub headings: usize,
    /// Condition number of the normalised normal matrix (see [`DeviationOptions::max_condition`](crate::calibration::deviation::DeviationOptions::max_condition)).
    pub condition_number: f64,
    /// Where the measured headings come from.
    #[serde(default)]
    pub measured_heading: MeasuredHeading,
    /// (heading, fitted deviation) at every `table_step_deg` from 0, degrees.
    pub table: Vec<(f64, f64)>,
}
