//! What a calibration certificate says beside the numbers (format `fluxcal/2`): who and what
//! was calibrated (`identification`), when and where (`session`), against what (`reference`),
//! over which temperatures and fields it holds (`validity`), the frame its angles are in
//! (`frame`), and how it was made (`provenance`).
//!
//! The core has no clock and reads no files: the issued time and the input files' names, sizes
//! and SHA-256 come from the shells, in [`CertificateOptions`] ([`InputFile::of`] hashes the
//! bytes a shell read).

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

/// The sensor calibrated.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Sensor {
    /// Its maker.
    pub make: Option<String>,
    /// Its model.
    pub model: Option<String>,
    /// Its serial number.
    pub serial: Option<String>,
}

/// An input file as the shell read it.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct InputFile {
    /// Its name (as given, without a path the user did not give).
    pub name: String,
    /// Its size, bytes.
    pub bytes: u64,
    /// The SHA-256 of its bytes, lower-case hex.
    pub sha256: String,
}

impl InputFile {
    /// The record of a file's bytes.
    #[must_use]
    pub fn of(name: &str, bytes: &[u8]) -> Self {
        Self {
            name: name.to_string(),
            bytes: bytes.len() as u64,
            sha256: sha256_hex(bytes),
        }
    }
}

/// The SHA-256 of bytes, lower-case hex.
#[must_use]
pub fn sha256_hex(bytes: &[u8]) -> String {
    hex(&Sha256::digest(bytes))
}

fn hex(digest: &[u8]) -> String {
    digest.iter().map(|b| format!("{b:02x}")).collect()
}

/// An input file's record built as its bytes arrive, in slices (a file read in chunks by the
/// CLI, a `File` in slices by the page's worker): the same record as [`InputFile::of`].
#[derive(Clone, Debug, Default)]
pub struct InputHasher {
    hasher: Sha256,
    bytes: u64,
}

impl InputHasher {
    /// The next slice of the file's bytes.
    pub fn update(&mut self, bytes: &[u8]) {
        self.hasher.update(bytes);
        self.bytes += bytes.len() as u64;
    }

    /// The record of the bytes so far, named `name`.
    #[must_use]
    pub fn record(&self, name: &str) -> InputFile {
        InputFile {
            name: name.to_string(),
            bytes: self.bytes,
            sha256: hex(&self.hasher.clone().finalize()),
        }
    }
}

/// What the user and the shell say about the calibration (JS: `certificate: {…}`, camelCase).
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default, rename_all = "camelCase", deny_unknown_fields)]
pub struct CertificateOptions {
    /// The sensor calibrated.
    pub sensor: Sensor,
    /// For whom.
    pub customer: Option<String>,
    /// The laboratory that calibrated it.
    pub laboratory: Option<String>,
    /// Who made the measurements.
    pub operator: Option<String>,
    /// Who authorised the certificate.
    pub authorized_by: Option<String>,
    /// Where the session was made, in words (the site's coordinates are used when absent).
    pub location: Option<String>,
    /// The reference instrument (a proton or Overhauser magnetometer), by name.
    pub reference_instrument: Option<String>,
    /// Its serial number.
    pub reference_serial: Option<String>,
    /// Its own calibration certificate's identifier.
    pub reference_certificate_id: Option<String>,
    /// When the certificate was issued, RFC 3339 UTC (the shell's clock; none in the core).
    pub issued_utc: Option<String>,
    /// The input files, as the shell read them.
    pub inputs: Vec<InputFile>,
}

/// Who and what: the document's `identification`.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Identification {
    /// The first 16 hex digits of the SHA-256 of the document's results (its `orthogonality`
    /// and `tilt` sections as written): the same results give the same identifier.
    pub certificate_id: String,
    /// The sensor calibrated.
    pub sensor: Sensor,
    /// For whom.
    pub customer: Option<String>,
    /// The laboratory.
    pub laboratory: Option<String>,
    /// Who measured.
    pub operator: Option<String>,
    /// Who authorised it.
    pub authorized_by: Option<String>,
}

/// When and where: the document's `session`.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct SessionInfo {
    /// The first sample's time, RFC 3339 UTC; `None` without a time column, or when the times
    /// are not dates (a time column counting seconds from the start of the run, whose values
    /// lie before 2000-01-01 as Unix time, has no date to tell).
    pub measured_start_utc: Option<String>,
    /// The last sample's time, RFC 3339 UTC; as `measured_start_utc`.
    pub measured_end_utc: Option<String>,
    /// When the certificate was issued, RFC 3339 UTC (from the shell).
    pub issued_utc: Option<String>,
    /// Where, in words or as the site's coordinates.
    pub location: Option<String>,
}

/// What the reference was.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum ReferenceKind {
    /// A total field entered as a number (a scalar magnetometer's reading).
    #[serde(rename = "scalar magnetometer")]
    ScalarMagnetometer,
    /// The field model's total field at the site and date.
    #[serde(rename = "field model")]
    FieldModel,
    /// A scalar reference series at the samples' times.
    #[serde(rename = "series")]
    Series,
}

/// Against what: the document's `reference`, when the fit was held to one.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ReferenceInfo {
    /// What the reference was.
    pub kind: ReferenceKind,
    /// The instrument (or the field model's name).
    pub instrument: Option<String>,
    /// Its serial number.
    pub serial: Option<String>,
    /// Its calibration certificate's identifier.
    pub certificate_id: Option<String>,
    /// Its standard uncertainty, nT, when known.
    pub u_nt: Option<f64>,
}

/// Over what the samples ranged: the document's `validity`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Validity {
    /// The lowest sensor temperature of the samples, °C (with a temperature column).
    pub temperature_min_c: Option<f64>,
    /// The highest, °C.
    pub temperature_max_c: Option<f64>,
    /// The smallest corrected |B| of the samples, nT.
    pub field_min_nt: Option<f64>,
    /// The largest corrected |B| of the samples, nT.
    pub field_max_nt: Option<f64>,
}

/// The frame the angles are in: the document's `frame`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Frame {
    /// What θ and φ are measured against: "turn axis" (the axis the base turned about).
    pub tilt_reference: String,
    /// The base's levelness, the standard uncertainty of the turn axis against the vertical,
    /// degrees (entered by the user; `None` when not given).
    pub level_u_deg: Option<f64>,
}

/// How it was made: the document's `provenance`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Provenance {
    /// "fluxcal".
    pub software: String,
    /// Its version.
    pub version: String,
    /// The git commit it was built from, when the build knew it (`FLUXCAL_GIT_COMMIT`).
    pub git_commit: Option<String>,
    /// Every option as used (the pipeline's, the certificate's own left out: they are above).
    /// Read back, a whole number beyond ±2⁵³ is a float (a JS writer's `1e16` comes back as
    /// `10000000000000000`, which JS could not hold as an integer).
    #[serde(deserialize_with = "options_as_read")]
    pub options: serde_json::Value,
    /// The input files.
    pub inputs: Vec<InputFile>,
}

fn options_as_read<'de, D: serde::Deserializer<'de>>(d: D) -> Result<serde_json::Value, D::Error> {
    Ok(plain_numbers(serde_json::Value::deserialize(d)?))
}

/// `value` with every whole number beyond ±2⁵³ as a float.
fn plain_numbers(value: serde_json::Value) -> serde_json::Value {
    use serde_json::Value;
    const SAFE: u64 = 1 << 53;
    match value {
        Value::Number(n)
            if n.as_u64().is_some_and(|u| u > SAFE)
                || n.as_i64().is_some_and(|i| i.unsigned_abs() > SAFE) =>
        {
            n.as_f64()
                .and_then(serde_json::Number::from_f64)
                .map_or(Value::Number(n), Value::Number)
        }
        Value::Array(a) => Value::Array(a.into_iter().map(plain_numbers).collect()),
        Value::Object(o) => {
            Value::Object(o.into_iter().map(|(k, v)| (k, plain_numbers(v))).collect())
        }
        other => other,
    }
}

impl Provenance {
    /// This build's provenance with the options as used.
    #[must_use]
    pub fn of_this_build(options: serde_json::Value, inputs: Vec<InputFile>) -> Self {
        Self {
            software: "fluxcal".into(),
            version: env!("CARGO_PKG_VERSION").into(),
            git_commit: option_env!("FLUXCAL_GIT_COMMIT")
                .filter(|c| !c.is_empty())
                .map(str::to_string),
            options,
            inputs,
        }
    }
}

/// The earliest time a time column's values are taken as Unix time (2000-01-01T00:00:00Z), s.
pub const EARLIEST_DATED_TIME_S: f64 = 946_684_800.0;

/// The first and last of times as RFC 3339 UTC, when they are dates (see
/// [`SessionInfo::measured_start_utc`]).
#[must_use]
pub fn measured_span_utc(times: &[f64]) -> (Option<String>, Option<String>) {
    let (lo, hi) = times
        .iter()
        .filter(|t| t.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &t| {
            (lo.min(t), hi.max(t))
        });
    if lo.is_finite() && lo >= EARLIEST_DATED_TIME_S {
        let f = crate::input::columns::format_iso8601;
        (Some(f(lo)), Some(f(hi)))
    } else {
        (None, None)
    }
}

/// A time (s since the Unix epoch) as RFC 3339 UTC, `2026-03-01T12:00:00Z` (to the ms).
#[must_use]
pub fn rfc3339_utc(unix_s: f64) -> String {
    crate::input::columns::format_iso8601(unix_s)
}

/// The smallest and largest finite values, when there are any.
#[must_use]
pub fn range_of(values: impl IntoIterator<Item = f64>) -> Option<(f64, f64)> {
    let (lo, hi) = values
        .into_iter()
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    lo.is_finite().then_some((lo, hi))
}

/// The identifier of a certificate: the first 16 hex digits of the SHA-256 of its content's
/// JSON text (the results, and for a `fluxcal/2` document the identification, the time of
/// issue and the inputs' records).
#[must_use]
pub fn certificate_id(results_json: &str) -> String {
    sha256_hex(results_json.as_bytes())[..16].to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hashes_spans_and_ranges() {
        // FIPS 180-2's "abc".
        assert_eq!(
            sha256_hex(b"abc"),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
        );
        assert_eq!(InputFile::of("a.csv", b"abc").bytes, 3);
        assert_eq!(
            measured_span_utc(&[1_772_366_400.0, 1_772_366_460.5]),
            (
                Some("2026-03-01T12:00:00Z".into()),
                Some("2026-03-01T12:01:00.5Z".into())
            )
        );
        assert_eq!(measured_span_utc(&[0.0, 60.0]), (None, None));
        assert_eq!(range_of([3.0, f64::NAN, -1.0]), Some((-1.0, 3.0)));
        assert_eq!(range_of([]), None);
    }
}

#[cfg(test)]
mod provenance_tests {
    use super::Provenance;

    #[test]
    fn options_read_back_hold_no_whole_number_js_cannot() {
        // JSON.stringify(1e16) is "10000000000000000": read back, it must stay a number JS holds
        let p: Provenance = serde_json::from_str(
            r#"{"software":"fluxcal","version":"0","git_commit":null,"inputs":[],
                "options":{"lm":{"maxDamping":10000000000000000,"maxIterations":100},"list":[-10000000000000000]}}"#,
        )
        .unwrap();
        assert!(p.options["lm"]["maxDamping"].is_f64());
        assert_eq!(p.options["lm"]["maxDamping"].as_f64(), Some(1e16));
        assert!(p.options["list"][0].is_f64());
        assert_eq!(p.options["lm"]["maxIterations"].as_u64(), Some(100));
    }
}
