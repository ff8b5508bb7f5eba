//! The option groups several commands share (clap), and the core's options built from them.

use std::path::PathBuf;

use clap::Args;
use fluxcal::certificate::InputFile;
use fluxcal::geomag::Site;
use fluxcal::orthogonality::{ReferenceMode, TemperatureMode};
use fluxcal::table::Units;
use fluxcal::RobustOptions;
use fluxcal::{
    CalibrateOptions, Method, OrthogonalityModelKind, OrthogonalityOptions, PaperCgOptions,
};

use crate::Failure;

#[derive(Args)]
pub struct OrthoArgs {
    /// Orthogonality model: angles (the paper's), full (angles, gains, offsets; with temperature
    /// terms when the file has a temperature column), or auto (the default: chosen by held-out
    /// error, as on the page).
    #[arg(long, default_value = "auto")]
    pub model: OrthogonalityModelKind,
    /// Optimiser: lm or paper-cg (the paper's reference mode). In `calibrate`, paper-cg runs in
    /// both steps; otherwise the tilt step uses its own default (the closed form).
    #[arg(long, default_value = "lm")]
    pub method: Method,
    /// A known total field: nT (e.g. from a proton magnetometer), or "wmm" for the field
    /// model's at --site and --date; the full model then fits all three gains.
    #[arg(long, value_name = "NT|wmm")]
    pub reference_field: Option<String>,
    /// The standard uncertainty (1σ) of a numeric --reference-field, nT (e.g. 0.5): one common
    /// scale of the three gains, in their standard errors and correlations, never a heading.
    #[arg(long, value_name = "NT")]
    pub reference_field_u: Option<f64>,
    #[command(flatten)]
    pub robust: RobustArgs,
    /// A polynomial drift of the level in time of this order (needs a time column); 0 = none.
    #[arg(long, default_value_t = 0)]
    pub drift_order: usize,
    /// A scalar reference series (a proton/Overhauser magnetometer beside the sensor, or an
    /// observatory's F): a file with a time column and a total-field column (nT).
    #[arg(long, value_name = "FILE")]
    pub reference_series: Option<PathBuf>,
    /// How the reference series is used: absolute (it measures the field at the sensor; all
    /// three gains fitted) or variation (a station nearby; its variation removed).
    #[arg(long, default_value = "absolute")]
    pub reference_mode: ReferenceMode,
    /// Temperature terms when the file has a temperature column (full model): auto or off.
    #[arg(long, default_value = "auto")]
    pub temperature: TemperatureMode,
    #[command(flatten)]
    pub cg: CgArgs,
}

#[derive(Args)]
pub struct SiteArgs {
    /// Where the session was made, LAT,LON[,ALT_KM] (degrees; km above the WGS84 ellipsoid):
    /// the measured inclination and field are checked against WMM2025 there.
    #[arg(long, value_name = "LAT,LON[,ALT_KM]", allow_hyphen_values = true)]
    pub site: Option<Site>,
    /// The session's date, YYYY-MM-DD (or a decimal year), for the field model.
    #[arg(long)]
    pub date: Option<String>,
}

impl SiteArgs {
    /// The site, the date and whether the field model is the reference, into the options.
    pub fn apply(&self, o: &mut CalibrateOptions, reference: Option<&str>) {
        o.site = self.site;
        o.date.clone_from(&self.date);
        o.field_model_reference = reference.is_some_and(|r| r.eq_ignore_ascii_case("wmm"));
    }
}

/// What the certificate says of the sensor, the people and the reference, and the base's
/// levelness (the input files' names, sizes and SHA-256 and the issued time are added).
#[derive(Args)]
pub struct CertArgs {
    /// The sensor's maker.
    #[arg(long)]
    pub sensor_make: Option<String>,
    /// The sensor's model.
    #[arg(long)]
    pub sensor_model: Option<String>,
    /// The sensor's serial number.
    #[arg(long)]
    pub sensor_serial: Option<String>,
    /// For whom the sensor was calibrated.
    #[arg(long)]
    pub customer: Option<String>,
    /// The calibrating laboratory.
    #[arg(long)]
    pub laboratory: Option<String>,
    /// Who made the measurements.
    #[arg(long)]
    pub operator: Option<String>,
    /// Who authorised the certificate.
    #[arg(long)]
    pub authorized_by: Option<String>,
    /// Where the session was made, in words.
    #[arg(long)]
    pub location: Option<String>,
    /// The reference instrument (a proton or Overhauser magnetometer).
    #[arg(long)]
    pub reference_instrument: Option<String>,
    /// The reference instrument's serial number.
    #[arg(long)]
    pub reference_serial: Option<String>,
    /// The reference instrument's calibration certificate.
    #[arg(long)]
    pub reference_certificate: Option<String>,
    /// The base's levelness: the standard uncertainty of the turn axis against the vertical,
    /// degrees (the tilt option levelU_deg), added to θ's and φ's uncertainty.
    #[arg(long, value_name = "DEG")]
    pub level_u_deg: Option<f64>,
}

impl CertArgs {
    /// Into the options, with the input files' records and the time now as the issued time.
    pub fn apply(&self, o: &mut CalibrateOptions, inputs: Vec<InputFile>) {
        let c = &mut o.certificate;
        c.sensor.make.clone_from(&self.sensor_make);
        c.sensor.model.clone_from(&self.sensor_model);
        c.sensor.serial.clone_from(&self.sensor_serial);
        c.customer.clone_from(&self.customer);
        c.laboratory.clone_from(&self.laboratory);
        c.operator.clone_from(&self.operator);
        c.authorized_by.clone_from(&self.authorized_by);
        c.location.clone_from(&self.location);
        c.reference_instrument
            .clone_from(&self.reference_instrument);
        c.reference_serial.clone_from(&self.reference_serial);
        c.reference_certificate_id
            .clone_from(&self.reference_certificate);
        c.issued_utc = Some(crate::io::now_utc());
        c.inputs = inputs;
        if self.level_u_deg.is_some() {
            o.tilt.level_u_deg = self.level_u_deg;
        }
    }
}

#[derive(Args)]
pub struct RobustArgs {
    /// Robust fitting (outliers left out and listed): on (default) or off. In `calibrate`,
    /// both steps.
    #[arg(long, default_value = "on", value_parser = ["on", "off"])]
    pub robust: String,
}

impl RobustArgs {
    pub fn options(&self) -> RobustOptions {
        RobustOptions {
            enabled: self.robust == "on",
            ..RobustOptions::default()
        }
    }
}

#[derive(Args)]
pub struct CgArgs {
    /// paper-cg step scales a,b[,…] (deg²/nT²), one or one per parameter.
    #[arg(long, value_delimiter = ',')]
    pub cg_step: Option<Vec<f64>>,
    /// paper-cg step decays ρ1,ρ2[,…], one or one per parameter.
    #[arg(long, value_delimiter = ',')]
    pub cg_decay: Option<Vec<f64>>,
    /// paper-cg stopping tolerance on the gradient norm, nT²/deg.
    #[arg(long)]
    pub cg_epsilon: Option<f64>,
    /// paper-cg iteration limit.
    #[arg(long)]
    pub cg_max_iterations: Option<usize>,
}

impl CgArgs {
    pub fn apply(&self, mut o: PaperCgOptions) -> PaperCgOptions {
        if let Some(s) = &self.cg_step {
            o.step = Some(s.clone());
        }
        if let Some(d) = &self.cg_decay {
            o.decay.clone_from(d);
        }
        if let Some(e) = self.cg_epsilon {
            o.epsilon = e;
        }
        if let Some(m) = self.cg_max_iterations {
            o.max_iterations = m;
        }
        o
    }
}

#[derive(Args)]
pub struct InputArgs {
    /// Units of the file: nT, uT, mG or G (default: from the header, else nT).
    #[arg(long)]
    pub units: Option<Units>,
    /// The x, y, z columns by header name or 1-based number, e.g. bx,by,bz or 2,3,4.
    #[arg(long, value_delimiter = ',')]
    pub columns: Option<Vec<String>>,
    /// Raw counts: nT per count of x, y and z, e.g. 91.74,91.74,102.04 (replaces --units).
    #[arg(long, value_delimiter = ',', value_name = "X,Y,Z")]
    pub scale_nt_per_count: Option<Vec<f64>>,
}

pub fn ortho_options(a: &OrthoArgs) -> Result<OrthogonalityOptions, Failure> {
    let reference_field_nt = match a.reference_field.as_deref() {
        None => None,
        Some(r) if r.eq_ignore_ascii_case("wmm") => None, // the pipeline takes the model's F
        Some(r) => Some(r.trim().parse::<f64>().map_err(|_| {
            Failure(format!(
                "--reference-field is a number of nT or \"wmm\", got \"{r}\""
            ))
        })?),
    };
    Ok(OrthogonalityOptions {
        model: a.model,
        method: a.method,
        reference_field_nt,
        reference_field_u_nt: a.reference_field_u,
        robust: a.robust.options(),
        drift_order: a.drift_order,
        reference_mode: a.reference_mode,
        temperature: a.temperature,
        paper_cg: a.cg.apply(PaperCgOptions::default()),
        ..OrthogonalityOptions::default()
    })
}

pub fn apply_settings<T: serde::Serialize + serde::de::DeserializeOwned>(
    options: T,
    settings: &[String],
) -> Result<T, Failure> {
    fluxcal::options::apply_settings(options, settings).map_err(Failure)
}
