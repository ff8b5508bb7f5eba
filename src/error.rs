//! Why a fit refuses to run or to return a result.
//!
//! "Computed but doubtful" is not an error: it is a warning in the fit's report.

/// A fit that could not be computed, with the reason in words a field engineer can act on.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum FitError {
    /// Fewer samples than the model has parameters (plus one, so that a residual is left).
    #[error("fewer samples than parameters: the {model} needs at least {need} samples, got {got}")]
    TooFewSamples {
        /// Which fit ("angles model", "full model", "tilt fit").
        model: &'static str,
        /// The least number of samples accepted.
        need: usize,
        /// The number of samples given.
        got: usize,
    },
    /// A sample has a NaN or infinite component.
    #[error("sample {index} has a non-finite value ({value}); remove it or fix the input")]
    NonFinite {
        /// 1-based index of the sample.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// A sample of (0, 0, 0): a glitch (a reset, a lost reading), not a measurement.
    #[error("sample {index} is (0, 0, 0) nT: a glitch, not a reading; remove it (robust fitting, on by default, leaves such samples out while most samples are readings)")]
    ZeroSample {
        /// 1-based index of the sample.
        index: usize,
    },
    /// A sample with a component no magnetometer reads (beyond the fit's `max_component_nt`).
    #[error("sample {index} has a component of {value:e} nT, not a plausible field (limit {limit:e} nT); check the units")]
    ImplausibleValue {
        /// 1-based index of the sample.
        index: usize,
        /// The offending value, nT.
        value: f64,
        /// The largest magnitude accepted, nT.
        limit: f64,
    },
    /// The orthogonality problem is ill-conditioned: the attitudes do not span enough directions.
    #[error("the attitudes cover too little of the sphere (condition number {condition:.1e}, limit {limit:.1e}); turn the sensor through more directions, including upside down")]
    PoorCoverage {
        /// Condition number of the column-scaled Jacobian at the start.
        condition: f64,
        /// The largest condition number accepted.
        limit: f64,
    },
    /// Parameters the attitudes leave undetermined after the gains they cannot fix were fixed:
    /// their variance is inflated beyond the limit by correlation with the others (all the
    /// attitudes in one plane: the angles cannot be told from the offsets).
    #[error("the attitudes cover too little of the sphere to determine {names} (variance inflated {inflation:.1e}× by correlation with the other parameters, limit {limit:.1e}); turn the sensor through more directions, including upside down")]
    UndeterminedParameters {
        /// The parameters beyond the limit, by name.
        names: String,
        /// The largest of their variance inflations.
        inflation: f64,
        /// The largest variance inflation accepted.
        limit: f64,
    },
    /// Gains the attitudes do not determine (with `fix_undetermined_gains` off).
    #[error("{reason}; turn the sensor through more directions (every axis along the field, upside down too), or let fluxcal fix or hold what they leave undetermined (fixUndeterminedGains)")]
    UndeterminedGains {
        /// Which gains and why, in words.
        reason: String,
    },
    /// The tilt run's Bz varies far more than a small tilt could explain.
    #[error("the tilt run is not a rotation about Z on a level base: Bz varies by {bz_ptp_nt:.0} nT peak to peak while the horizontal field is {horizontal_nt:.0} nT, which would need a tilt of {implied_tilt_deg:.1} deg (limit {limit_deg:.1} deg); level the base and turn the sensor about its vertical axis only")]
    NotAZRotation {
        /// Peak-to-peak of Bz in the run, nT.
        bz_ptp_nt: f64,
        /// Mean horizontal field magnitude, nT.
        horizontal_nt: f64,
        /// Tilt that would explain the Bz variation, degrees.
        implied_tilt_deg: f64,
        /// Largest tilt accepted, degrees.
        limit_deg: f64,
    },
    /// The horizontal magnitude changes too much for a pure rotation about Z.
    #[error("the tilt run is not a rotation about Z: the horizontal field varies by {spread_percent:.1} % (limit {limit_percent:.1} %); keep the sensor on its level base and only turn it")]
    HorizontalFieldVaries {
        /// Peak-to-peak horizontal magnitude relative to its mean, percent.
        spread_percent: f64,
        /// Limit, percent.
        limit_percent: f64,
    },
    /// The azimuths of the tilt run do not determine θ and φ (judged by the turn's information).
    #[error("the tilt run does not cover a full turn: there is a gap of {gap_deg:.0} deg in azimuth between {from_deg:.0} deg and {to_deg:.0} deg, so theta and phi are not determined (turn information {information:.2}; a full turn has 0.50, at least {min_information:.2} is needed); turn the sensor through a full 360 deg in even steps")]
    IncompleteTurn {
        /// Largest azimuth gap, degrees.
        gap_deg: f64,
        /// Azimuth where the gap starts, degrees.
        from_deg: f64,
        /// Azimuth where the gap ends, degrees.
        to_deg: f64,
        /// The smallest eigenvalue of the turn's normalised design (0.5 for an even full turn).
        information: f64,
        /// The smallest information accepted.
        min_information: f64,
    },
    /// The horizontal field is too weak to define azimuths (sensor near vertical field).
    #[error("the horizontal field is only {horizontal_nt:.0} nT, too weak to tell the azimuth; the tilt fit needs a horizontal field (not at a magnetic pole)")]
    WeakHorizontalField {
        /// Mean horizontal field magnitude, nT.
        horizontal_nt: f64,
    },
    /// A reference field that is not a positive finite number.
    #[error("the reference field must be a positive number of nT, got {0}")]
    BadReferenceField(f64),
    /// An option of the solver is out of its range.
    #[error("invalid option: {0}")]
    BadOption(String),
    /// The paper-cg method is only defined for the paper's angle models.
    #[error(
        "the paper-cg method fits the paper's angles only; use --method lm for the full model"
    )]
    PaperCgNeedsAngles,
    /// Model parameters outside the model's domain (e.g. sin²β + sin²γ ≥ 1, a zero gain).
    #[error("the orthogonality parameters are invalid: {0}")]
    InvalidModel(String),
    /// The optimiser left the domain or produced non-finite values.
    #[error("the {method} solver diverged after {iterations} iterations ({detail}); {hint}")]
    Diverged {
        /// Which solver.
        method: &'static str,
        /// Iterations done.
        iterations: usize,
        /// What happened.
        detail: String,
        /// What to try.
        hint: &'static str,
    },
}

/// Why a calibration document cannot be read or used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum DocumentError {
    /// Not JSON at all, or truncated.
    #[error("the calibration document is not valid JSON: {0}")]
    NotJson(String),
    /// JSON without a "format" field.
    #[error("this is not a fluxcal calibration document: it has no \"format\" field")]
    NoFormat,
    /// A later version of the format.
    #[error("the calibration document is format {found}, newer than this fluxcal reads ({supported}); update fluxcal")]
    NewerFormat {
        /// The format the document declares.
        found: String,
        /// The format this build reads.
        supported: &'static str,
    },
    /// Some other format string.
    #[error("the calibration document's format is \"{found}\", not {supported}")]
    UnknownFormat {
        /// The format the document declares.
        found: String,
        /// The format this build reads.
        supported: &'static str,
    },
    /// The right format but a missing or mistyped field.
    #[error("the calibration document has a bad field: {0}")]
    BadField(String),
    /// Neither section present.
    #[error("the calibration document holds neither an orthogonality nor a tilt correction")]
    Empty,
    /// Parameters that cannot be applied.
    #[error("the calibration document cannot be applied: {0}")]
    Invalid(#[from] FitError),
}

impl FitError {
    /// A machine-readable name of the error, for programs that act on it (JS: `error.kind`).
    #[must_use]
    pub fn kind(&self) -> &'static str {
        match self {
            FitError::TooFewSamples { .. } => "too-few-samples",
            FitError::NonFinite { .. } => "non-finite",
            FitError::ZeroSample { .. } => "zero-sample",
            FitError::ImplausibleValue { .. } => "implausible-value",
            FitError::PoorCoverage { .. } | FitError::UndeterminedParameters { .. } => {
                "poor-coverage"
            }
            FitError::UndeterminedGains { .. } => "undetermined-gains",
            FitError::NotAZRotation { .. } => "not-a-z-rotation",
            FitError::HorizontalFieldVaries { .. } => "horizontal-field-varies",
            FitError::IncompleteTurn { .. } => "incomplete-turn",
            FitError::WeakHorizontalField { .. } => "weak-horizontal-field",
            FitError::BadReferenceField(_) => "bad-reference-field",
            FitError::BadOption(_) => "bad-option",
            FitError::PaperCgNeedsAngles => "paper-cg-needs-angles",
            FitError::InvalidModel(_) => "invalid-model",
            FitError::Diverged { .. } => "diverged",
        }
    }
}

impl DocumentError {
    /// A machine-readable name of the error, for programs that act on it (JS: `error.kind`).
    #[must_use]
    pub fn kind(&self) -> &'static str {
        match self {
            DocumentError::NotJson(_) => "not-json",
            DocumentError::NoFormat => "no-format",
            DocumentError::NewerFormat { .. } => "newer-format",
            DocumentError::UnknownFormat { .. } => "unknown-format",
            DocumentError::BadField(_) => "bad-field",
            DocumentError::Empty => "empty-document",
            DocumentError::Invalid(_) => "invalid-document",
        }
    }
}

/// Longest cell or line text quoted back in a message, in characters.
pub(crate) const MAX_QUOTED_CHARS: usize = 40;

/// At most `max` characters of `s` (cut on a character boundary), `…` if cut.
pub(crate) fn quote_limited(s: &str, max: usize) -> String {
    match s.char_indices().nth(max) {
        Some((i, _)) => format!("{}…", &s[..i]),
        None => s.to_string(),
    }
}

/// `v` to `digits` significant digits, as a person writes a measured figure: `269.8`, `37.51`,
/// `0.01780`; never more decimals than the figure's size gives, never fewer digits than asked
/// (a fixed `{:.2}` made a gauss file read as nT "0.02 nT -> 0.01 nT"). Zero is `0`; a value
/// that is not finite is written as Rust writes it.
#[must_use]
pub fn significant(v: f64, digits: usize) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let digits = digits.max(1);
    if v.abs() < 1e-6 {
        // (hundreds of zeros help nobody: the exponent form)
        return format!("{v:.prec$e}", prec = digits - 1);
    }
    let magnitude = v.abs().log10().floor() as i64;
    let decimals = (digits as i64 - 1 - magnitude).max(0) as usize;
    let s = format!("{v:.decimals$}");
    // Rounding can carry into a new leading digit (9.9996 -> "10.000", 0.099996 -> "0.10000"):
    // one decimal fewer then.
    let rounded: f64 = s.parse().unwrap_or(v);
    if decimals > 0 && rounded != 0.0 && rounded.abs().log10().floor() as i64 > magnitude {
        format!("{v:.prec$}", prec = decimals - 1)
    } else {
        s
    }
}

/// A value and its standard uncertainty as printed (GUM 7.2.6): `u` to two significant
/// digits, the value to the same decimal place (`(0.034757, 0.013809)` → `("0.035", "0.014")`,
/// `(-334.22, 8.36)` → `("-334.2", "8.4")`, `(49376.2, 123.4)` → `("49380", "120")`). A `u`
/// that is 0 or not finite leaves the value to 6 significant digits and `u` as it is.
#[must_use]
pub fn round_to_uncertainty(value: f64, u: f64) -> (String, String) {
    if !(u.is_finite() && u > 0.0 && value.is_finite()) {
        return (significant(value, 6), format!("{u}"));
    }
    let mut exponent = u.log10().floor() as i32;
    // (u rounded to two digits can carry into a third: 0.0996 -> 0.10)
    if (u / 10f64.powi(exponent - 1)).round() >= 100.0 {
        exponent += 1;
    }
    let decimals = 1 - exponent;
    if decimals >= 0 {
        let d = decimals as usize;
        let v = format!("{value:.d$}");
        // (no "-0.0")
        let v = if v
            .trim_start_matches('-')
            .chars()
            .all(|c| c == '0' || c == '.')
        {
            v.trim_start_matches('-').to_string()
        } else {
            v
        };
        (v, format!("{u:.d$}"))
    } else {
        let step = 10f64.powi(-decimals);
        let r = |x: f64| {
            let v = (x / step).round() * step;
            format!("{}", if v == 0.0 { 0.0 } else { v })
        };
        (r(value), r(u))
    }
}

#[cfg(test)]
mod tests {
    use super::{round_to_uncertainty, significant};

    #[test]
    fn values_are_rounded_to_their_uncertainty() {
        let r = |v, u| {
            let (a, b) = round_to_uncertainty(v, u);
            format!("{a} {b}")
        };
        assert_eq!(r(0.034_757, 0.013_809), "0.035 0.014");
        assert_eq!(r(-334.22, 8.36), "-334.2 8.4");
        assert_eq!(r(49_376.2, 123.4), "49380 120");
        assert_eq!(r(0.312_39, 0.000_36), "0.31239 0.00036");
        assert_eq!(r(1.234, 0.0996), "1.23 0.10");
        assert_eq!(r(-0.0001, 0.5), "0.00 0.50");
        assert_eq!(r(1.0, 0.0), "1.00000 0");
    }

    #[test]
    fn figures_keep_the_digits_their_size_gives() {
        assert_eq!(significant(269.76, 4), "269.8");
        assert_eq!(significant(37.5123, 4), "37.51");
        assert_eq!(significant(1.7329, 4), "1.733");
        assert_eq!(significant(0.017804, 4), "0.01780");
        assert_eq!(significant(-0.0001234, 3), "-0.000123");
        assert_eq!(significant(48_123.4, 4), "48123");
        assert_eq!(significant(9.9996, 4), "10.00");
        assert_eq!(significant(999.95, 4), "1000");
        assert_eq!(significant(0.00099999, 4), "0.001000");
        assert_eq!(significant(0.099996, 4), "0.1000");
        assert_eq!(significant(-0.00099999, 3), "-0.00100");
        assert_eq!(significant(1e-320, 4), "1.000e-320");
        assert_eq!(significant(0.0, 4), "0");
        assert_eq!(significant(f64::NAN, 4), "NaN");
    }
}
