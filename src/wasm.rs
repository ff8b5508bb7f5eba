//! The JavaScript-facing API (wasm-bindgen). It translates between JS values and the core
//! and computes nothing itself: every number comes from the core functions it calls.
//!
//! Bulk samples cross as `Float64Array`; small structured results cross as plain objects
//! with camelCase keys (the `fluxcal/1` document's snake_case fields, renamed). Failures
//! throw a JS `Error` whose message is the core's message.

use js_sys::{Float64Array, Object, Reflect};
use serde::{Deserialize, Serialize};
use serde_json::Value;
use wasm_bindgen::prelude::*;

use crate::serial::{parse_serial_text, SerialOptions};
use crate::table::{parse_table, ColumnSelector, RejectedLine, TableOptions, Units};
use crate::{
    fit_orthogonality as core_fit_orthogonality, fit_tilt as core_fit_tilt,
    leave_one_out as core_leave_one_out, paper, simulate as core_simulate, vectors_from_columns,
    CalibrationDocument, Method, OrthogonalityFit, OrthogonalityModel, OrthogonalityModelKind,
    OrthogonalityOptions, OrthogonalitySection, PaperCgOptions, RunKind, SimulationOptions,
    TiltAngles, TiltFit, TiltOptions, TiltSection, Vector3,
};

#[wasm_bindgen(typescript_custom_section)]
const TS_TYPES: &'static str = include_str!("wasm_types.d.ts");

/// Installs the panic hook once, so that a genuine bug shows its message in the console.
#[wasm_bindgen(start)]
pub fn start() {
    console_error_panic_hook::set_once();
}

/// The crate's version.
#[wasm_bindgen]
#[must_use]
pub fn version() -> String {
    env!("CARGO_PKG_VERSION").to_string()
}

// ---------------------------------------------------------------- translation helpers

fn err(e: impl std::fmt::Display) -> JsError {
    JsError::new(&e.to_string())
}

fn camel(key: &str) -> String {
    let mut out = String::with_capacity(key.len());
    let mut upper = false;
    for c in key.chars() {
        if c == '_' {
            upper = true;
        } else if upper {
            out.extend(c.to_uppercase());
            upper = false;
        } else {
            out.push(c);
        }
    }
    out
}

fn snake(key: &str) -> String {
    let mut out = String::with_capacity(key.len() + 4);
    for c in key.chars() {
        if c.is_ascii_uppercase() {
            out.push('_');
            out.push(c.to_ascii_lowercase());
        } else {
            out.push(c);
        }
    }
    out
}

fn rename_keys(v: Value, f: &dyn Fn(&str) -> String) -> Value {
    match v {
        Value::Object(map) => Value::Object(
            map.into_iter()
                .map(|(k, v)| (f(&k), rename_keys(v, f)))
                .collect(),
        ),
        Value::Array(a) => Value::Array(a.into_iter().map(|v| rename_keys(v, f)).collect()),
        other => other,
    }
}

/// A Rust value as a plain JS object with camelCase keys.
fn to_js<T: Serialize>(value: &T) -> Result<Object, JsError> {
    let json = serde_json::to_value(value).map_err(err)?;
    let js = rename_keys(json, &camel)
        .serialize(&serde_wasm_bindgen::Serializer::json_compatible())
        .map_err(err)?;
    Ok(js.unchecked_into())
}

/// A JS options object (camelCase keys, declared by the `Js*` structs) as a Rust value.
/// Unknown keys, typed arrays among them, are ignored, so a result can be passed as options.
fn from_js<T: for<'de> Deserialize<'de> + Default>(
    value: JsValue,
    what: &str,
) -> Result<T, JsError> {
    if value.is_undefined() || value.is_null() {
        return Ok(T::default());
    }
    serde_wasm_bindgen::from_value(value).map_err(|e| {
        let message = js_sys::Error::from(JsValue::from(e)).message();
        JsError::new(&format!("{what}: {}", String::from(message)))
    })
}

fn set(obj: &Object, key: &str, value: &JsValue) -> Result<(), JsError> {
    Reflect::set(obj, &JsValue::from_str(key), value)
        .map(|_| ())
        .map_err(|_| JsError::new(&format!("cannot set {key}")))
}

fn f64_array(v: &[f64]) -> JsValue {
    Float64Array::from(v).into()
}

fn set_columns(obj: &Object, prefix: &str, b: &[Vector3<f64>]) -> Result<(), JsError> {
    let [x, y, z] = crate::columns_from_vectors(b);
    let name = |axis: &str| {
        if prefix.is_empty() {
            axis.to_string()
        } else {
            format!("{prefix}{}", axis.to_uppercase())
        }
    };
    set(obj, &name("x"), &f64_array(&x))?;
    set(obj, &name("y"), &f64_array(&y))?;
    set(obj, &name("z"), &f64_array(&z))
}

fn samples(x: &[f64], y: &[f64], z: &[f64]) -> Result<Vec<Vector3<f64>>, JsError> {
    vectors_from_columns(x, y, z).map_err(err)
}

// ---------------------------------------------------------------- parsing

#[derive(Deserialize, Default)]
#[serde(default, rename_all = "camelCase")]
struct JsTableOptions {
    /// Explicit x, y, z columns: header names or 1-based numbers.
    columns: Option<Vec<Value>>,
    units: Option<Units>,
}

fn selector(v: &Value) -> Result<ColumnSelector, JsError> {
    match v {
        Value::Number(n) => n
            .as_u64()
            .map(|i| ColumnSelector::Index(i as usize))
            .ok_or_else(|| {
                JsError::new(&format!(
                    "a column number must be a whole number from 1, got {n}"
                ))
            }),
        Value::String(s) => Ok(ColumnSelector::Name(s.clone())),
        other => Err(JsError::new(&format!(
            "a column is a header name or a 1-based number, got {other}"
        ))),
    }
}

/// Parse the text of a CSV/TSV/whitespace file into components (nT) and rejected lines.
///
/// # Errors
/// The parser's message (empty file, no usable rows, columns not found, …).
#[wasm_bindgen(js_name = parseTable, unchecked_return_type = "ParsedTable")]
pub fn parse_table_js(
    text: &str,
    #[wasm_bindgen(unchecked_param_type = "TableOptions | undefined")] options: JsValue,
) -> Result<Object, JsError> {
    let o: JsTableOptions = from_js(options, "parseTable options")?;
    let columns = match o.columns {
        None => None,
        Some(c) if c.len() == 3 => Some([selector(&c[0])?, selector(&c[1])?, selector(&c[2])?]),
        Some(c) => {
            return Err(JsError::new(&format!(
                "columns needs three entries (x, y, z), got {}",
                c.len()
            )))
        }
    };
    let table = parse_table(
        text,
        &TableOptions {
            columns,
            units: o.units,
        },
    )
    .map_err(err)?;
    let obj = to_js(&serde_json::json!({
        "columns": table.columns,
        "units": table.units,
        "delimiter": table.delimiter,
        "has_header": table.has_header,
        "header_fields": table.header_fields,
        "column_numbers": table.column_numbers,
        "rejected_lines": table.rejected_lines,
    }))?;
    set(&obj, "x", &f64_array(&table.x_nt))?;
    set(&obj, "y", &f64_array(&table.y_nt))?;
    set(&obj, "z", &f64_array(&table.z_nt))?;
    let lines: Vec<f64> = table.lines.iter().map(|&l| l as f64).collect();
    set(&obj, "lines", &f64_array(&lines))?;
    Ok(obj)
}

/// Parse text that arrived from a serial port: `previousRemainder` (the unfinished line of the
/// last call) plus `chunk`. Returns the new samples (nT), the new remainder and rejected lines.
///
/// # Errors
/// Bad options only; bad lines are returned as rejected lines.
#[wasm_bindgen(js_name = parseSerial, unchecked_return_type = "SerialChunk")]
pub fn parse_serial_js(
    previous_remainder: &str,
    chunk: &str,
    #[wasm_bindgen(unchecked_param_type = "SerialOptions | undefined")] options: JsValue,
    first_line_number: Option<u32>,
) -> Result<Object, JsError> {
    #[derive(Deserialize, Default)]
    #[serde(default, rename_all = "camelCase")]
    struct JsSerialOptions {
        format: Option<crate::serial::LineFormat>,
        units: Option<Units>,
        motioncal_columns: Option<[usize; 3]>,
        max_line_len: Option<usize>,
    }
    let o: JsSerialOptions = from_js(options, "parseSerial options")?;
    let mut opts = SerialOptions::default();
    if let Some(f) = o.format {
        opts.format = f;
    }
    if let Some(u) = o.units {
        opts.units = u;
    }
    if let Some(c) = o.motioncal_columns {
        opts.motioncal_columns = c;
    }
    if let Some(m) = o.max_line_len {
        opts.max_line_len = m;
    }
    let out = parse_serial_text(
        previous_remainder,
        chunk,
        &opts,
        first_line_number.unwrap_or(1) as usize,
    );
    let obj = to_js(&serde_json::json!({
        "remainder": out.remainder,
        "rejected_lines": out.rejected_lines,
        "detected": out.detected,
        "next_line_number": out.next_line_number,
    }))?;
    set(&obj, "x", &f64_array(&out.x_nt))?;
    set(&obj, "y", &f64_array(&out.y_nt))?;
    set(&obj, "z", &f64_array(&out.z_nt))?;
    let t: Vec<f64> = out.t.iter().map(|t| t.unwrap_or(f64::NAN)).collect();
    set(&obj, "t", &f64_array(&t))?;
    Ok(obj)
}

// ---------------------------------------------------------------- fitting

#[derive(Deserialize, Default)]
#[serde(default, rename_all = "camelCase")]
struct JsCgOptions {
    step: Option<Vec<f64>>,
    decay: Option<Vec<f64>>,
    epsilon: Option<f64>,
    max_iterations: Option<usize>,
    start_deg: Option<Vec<f64>>,
}

impl JsCgOptions {
    fn apply(self, mut o: PaperCgOptions) -> PaperCgOptions {
        if let Some(s) = self.step {
            o.step = s;
        }
        if let Some(d) = self.decay {
            o.decay = d;
        }
        if let Some(e) = self.epsilon {
            o.epsilon = e;
        }
        if let Some(m) = self.max_iterations {
            o.max_iterations = m;
        }
        if self.start_deg.is_some() {
            o.start_deg = self.start_deg;
        }
        o
    }
}

#[derive(Deserialize, Default)]
#[serde(default, rename_all = "camelCase")]
struct JsOrthogonalityOptions {
    model: Option<OrthogonalityModelKind>,
    method: Option<Method>,
    reference_field_nt: Option<f64>,
    max_condition: Option<f64>,
    paper_cg: JsCgOptions,
    /// Rejected lines of the file the samples came from, carried into the result.
    rejected_lines: Vec<RejectedLine>,
    /// `false` leaves out the per-sample chart series (default true).
    series: Option<bool>,
}

impl JsOrthogonalityOptions {
    fn core(self) -> (OrthogonalityOptions, Vec<RejectedLine>) {
        let mut o = OrthogonalityOptions::default();
        if let Some(m) = self.model {
            o.model = m;
        }
        if let Some(m) = self.method {
            o.method = m;
        }
        o.reference_field_nt = self.reference_field_nt;
        if let Some(c) = self.max_condition {
            o.max_condition = c;
        }
        o.paper_cg = self.paper_cg.apply(PaperCgOptions::for_orthogonality());
        (o, self.rejected_lines)
    }
}

/// The parameters of an orthogonality correction as JS passes them (any object with these keys,
/// e.g. a `fitOrthogonality` result or a document's `orthogonality`).
#[derive(Deserialize)]
#[serde(rename_all = "camelCase")]
struct JsOrthogonalityModel {
    #[serde(default)]
    model: OrthogonalityModelKind,
    alpha_deg: f64,
    beta_deg: f64,
    gamma_deg: f64,
    #[serde(default = "unit_gains")]
    gains: [f64; 3],
    #[serde(default)]
    offsets_nt: [f64; 3],
}

#[derive(Deserialize)]
#[serde(rename_all = "camelCase")]
struct JsTiltAngles {
    theta_deg: f64,
    phi_deg: f64,
}

fn unit_gains() -> [f64; 3] {
    [1.0; 3]
}

impl From<JsOrthogonalityModel> for OrthogonalityModel {
    fn from(m: JsOrthogonalityModel) -> Self {
        OrthogonalityModel {
            kind: m.model,
            alpha_deg: m.alpha_deg,
            beta_deg: m.beta_deg,
            gamma_deg: m.gamma_deg,
            gains: m.gains,
            offsets_nt: m.offsets_nt,
        }
    }
}

#[derive(Deserialize, Default)]
#[serde(default, rename_all = "camelCase")]
struct JsTiltOptions {
    orthogonality: Option<JsOrthogonalityModel>,
    method: Option<Method>,
    max_tilt_deg: Option<f64>,
    max_azimuth_gap_deg: Option<f64>,
    max_horizontal_variation_percent: Option<f64>,
    paper_cg: JsCgOptions,
    rejected_lines: Vec<RejectedLine>,
    /// `false` leaves out the per-sample chart series (default true).
    series: Option<bool>,
}

impl JsTiltOptions {
    fn core(self) -> (TiltOptions, Vec<RejectedLine>) {
        let mut o = TiltOptions {
            orthogonality: self.orthogonality.map(Into::into),
            ..TiltOptions::default()
        };
        if let Some(m) = self.method {
            o.method = m;
        }
        if let Some(v) = self.max_tilt_deg {
            o.max_tilt_deg = v;
        }
        if let Some(v) = self.max_azimuth_gap_deg {
            o.max_azimuth_gap_deg = v;
        }
        if let Some(v) = self.max_horizontal_variation_percent {
            o.max_horizontal_variation_percent = v;
        }
        o.paper_cg = self.paper_cg.apply(PaperCgOptions::for_tilt());
        (o, self.rejected_lines)
    }
}

fn orthogonality_result(
    fit: &OrthogonalityFit,
    reference: Option<f64>,
    rejected: Vec<RejectedLine>,
    raw: Option<&[Vector3<f64>]>,
) -> Result<Object, JsError> {
    let section = OrthogonalitySection::from_fit(fit, reference, rejected);
    let mut json = serde_json::to_value(&section).map_err(err)?;
    json["trace"] = serde_json::to_value(&fit.report.trace).map_err(err)?;
    let obj = to_js(&json)?;
    let Some(raw) = raw else { return Ok(obj) };
    let series = fit.model.series(raw, fit.field_nt).map_err(err)?;
    set(
        &obj,
        "magnitudeBeforeNt",
        &f64_array(&series.magnitude_before_nt),
    )?;
    set(
        &obj,
        "magnitudeAfterNt",
        &f64_array(&series.magnitude_after_nt),
    )?;
    set(&obj, "residualNt", &f64_array(&series.residual_nt))?;
    set_columns(&obj, "corrected", &series.corrected)?;
    Ok(obj)
}

fn tilt_result(
    fit: &TiltFit,
    orthogonality: Option<&OrthogonalityModel>,
    rejected: Vec<RejectedLine>,
    raw: Option<&[Vector3<f64>]>,
) -> Result<Object, JsError> {
    let section = TiltSection::from_fit(fit, rejected);
    let mut json = serde_json::to_value(&section).map_err(err)?;
    json["trace"] = serde_json::to_value(&fit.report.trace).map_err(err)?;
    let obj = to_js(&json)?;
    let Some(raw) = raw else { return Ok(obj) };
    let series = fit
        .angles
        .series(orthogonality, raw, fit.vertical_nt)
        .map_err(err)?;
    set(&obj, "azimuthDeg", &f64_array(&series.azimuth_deg))?;
    set(&obj, "bzBeforeNt", &f64_array(&series.bz_before_nt))?;
    set(&obj, "bzAfterNt", &f64_array(&series.bz_after_nt))?;
    set(&obj, "residualNt", &f64_array(&series.residual_nt))?;
    set_columns(&obj, "corrected", &series.corrected)?;
    Ok(obj)
}

/// Fit the orthogonality correction to samples (nT) at arbitrary attitudes.
///
/// # Errors
/// The core's refusal (too few samples, poor coverage, non-finite values, …).
#[wasm_bindgen(js_name = fitOrthogonality, unchecked_return_type = "OrthogonalityResult")]
pub fn fit_orthogonality(
    x: &[f64],
    y: &[f64],
    z: &[f64],
    #[wasm_bindgen(unchecked_param_type = "OrthogonalityOptions | undefined")] options: JsValue,
) -> Result<Object, JsError> {
    let raw = samples(x, y, z)?;
    let js: JsOrthogonalityOptions = from_js(options, "fitOrthogonality options")?;
    let series = js.series.unwrap_or(true);
    let (options, rejected) = js.core();
    let fit = core_fit_orthogonality(&raw, &options).map_err(err)?;
    orthogonality_result(
        &fit,
        options.reference_field_nt,
        rejected,
        series.then_some(&raw[..]),
    )
}

/// Fit the tilt correction to one level turn about Z (raw samples, nT); `options.orthogonality`
/// is applied first.
///
/// # Errors
/// The core's refusal (not a rotation about Z, not a full turn, …).
#[wasm_bindgen(js_name = fitTilt, unchecked_return_type = "TiltResult")]
pub fn fit_tilt(
    x: &[f64],
    y: &[f64],
    z: &[f64],
    #[wasm_bindgen(unchecked_param_type = "TiltOptions | undefined")] options: JsValue,
) -> Result<Object, JsError> {
    let raw = samples(x, y, z)?;
    let js: JsTiltOptions = from_js(options, "fitTilt options")?;
    let series = js.series.unwrap_or(true);
    let (options, rejected) = js.core();
    let fit = core_fit_tilt(&raw, &options).map_err(err)?;
    tilt_result(
        &fit,
        options.orthogonality.as_ref(),
        rejected,
        series.then_some(&raw[..]),
    )
}

/// Both steps: orthogonality on the first samples, tilt on the second (with the first's
/// correction applied). Returns `{ document, orthogonality, tilt }`.
///
/// # Errors
/// The first refusal of either step.
#[wasm_bindgen(js_name = calibrate, unchecked_return_type = "CalibrationResult")]
#[allow(clippy::too_many_arguments)]
pub fn calibrate(
    ortho_x: &[f64],
    ortho_y: &[f64],
    ortho_z: &[f64],
    tilt_x: &[f64],
    tilt_y: &[f64],
    tilt_z: &[f64],
    #[wasm_bindgen(unchecked_param_type = "CalibrateOptions | undefined")] options: JsValue,
) -> Result<Object, JsError> {
    #[derive(Deserialize, Default)]
    #[serde(default, rename_all = "camelCase")]
    struct JsCalibrateOptions {
        orthogonality: JsOrthogonalityOptions,
        tilt: JsTiltOptions,
    }
    let o: JsCalibrateOptions = from_js(options, "calibrate options")?;
    let raw_o = samples(ortho_x, ortho_y, ortho_z)?;
    let raw_t = samples(tilt_x, tilt_y, tilt_z)?;
    let (oopts, orej) = o.orthogonality.core();
    let ofit = core_fit_orthogonality(&raw_o, &oopts)
        .map_err(|e| JsError::new(&format!("orthogonality step: {e}")))?;
    let (mut topts, trej) = o.tilt.core();
    topts.orthogonality = Some(ofit.model);
    let tfit =
        core_fit_tilt(&raw_t, &topts).map_err(|e| JsError::new(&format!("tilt step: {e}")))?;
    let doc = CalibrationDocument::new(
        Some(OrthogonalitySection::from_fit(
            &ofit,
            oopts.reference_field_nt,
            orej.clone(),
        )),
        Some(TiltSection::from_fit(&tfit, trej.clone())),
    );
    let obj = Object::new();
    set(&obj, "document", &to_js(&doc)?.into())?;
    set(
        &obj,
        "orthogonality",
        &orthogonality_result(&ofit, oopts.reference_field_nt, orej, Some(&raw_o))?.into(),
    )?;
    set(
        &obj,
        "tilt",
        &tilt_result(&tfit, Some(&ofit.model), trej, Some(&raw_t))?.into(),
    )?;
    Ok(obj)
}

/// Leave-one-out held-out |B| errors (nT) of an orthogonality model on samples (nT).
///
/// # Errors
/// Any refusal of the fit on a subset.
#[wasm_bindgen(js_name = leaveOneOut, unchecked_return_type = "HeldOut")]
pub fn leave_one_out(
    x: &[f64],
    y: &[f64],
    z: &[f64],
    #[wasm_bindgen(unchecked_param_type = "OrthogonalityOptions | undefined")] options: JsValue,
) -> Result<Object, JsError> {
    let raw = samples(x, y, z)?;
    let (options, _) = from_js::<JsOrthogonalityOptions>(options, "leaveOneOut options")?.core();
    let held = core_leave_one_out(&raw, &options).map_err(err)?;
    let obj = to_js(&serde_json::json!({ "rms_nt": held.rms_nt }))?;
    set(&obj, "errorsNt", &f64_array(&held.errors_nt))?;
    Ok(obj)
}

// ---------------------------------------------------------------- documents

/// A document from its JSON text, or from a camelCase object. The object's sections may be
/// fit results: their typed-array series are dropped (a `JSON.stringify` replacer) before the
/// document is read, so `{ format, orthogonality: fitOrthogonality(…), tilt: null }` works.
fn document_from_js(doc: JsValue) -> Result<CalibrationDocument, JsError> {
    if let Some(text) = doc.as_string() {
        return CalibrationDocument::from_json(&text).map_err(err);
    }
    let drop_series =
        Closure::<dyn Fn(JsValue, JsValue) -> JsValue>::new(|_key: JsValue, value: JsValue| {
            if js_sys::ArrayBuffer::is_view(&value) {
                JsValue::UNDEFINED
            } else {
                value
            }
        });
    let text = js_sys::JSON::stringify_with_replacer(&doc, drop_series.as_ref().unchecked_ref())
        .map_err(|_| JsError::new("the calibration document cannot be read as JSON"))?;
    let json: Value = serde_json::from_str(&String::from(text)).map_err(err)?;
    CalibrationDocument::from_json(&rename_keys(json, &snake).to_string()).map_err(err)
}

/// The direction of each sample, for coverage views: `{ azimuthDeg (0..360), elevationDeg (−90..90) }`.
///
/// # Errors
/// Columns of different lengths.
#[wasm_bindgen(js_name = directions, unchecked_return_type = "{ azimuthDeg: Float64Array; elevationDeg: Float64Array }")]
pub fn directions(x: &[f64], y: &[f64], z: &[f64]) -> Result<Object, JsError> {
    let (azimuth, elevation) = crate::directions_deg(&samples(x, y, z)?);
    let obj = Object::new();
    set(&obj, "azimuthDeg", &f64_array(&azimuth))?;
    set(&obj, "elevationDeg", &f64_array(&elevation))?;
    Ok(obj)
}

/// Apply a calibration document (an object as `parseCalibration` returns, or its JSON text)
/// to raw samples (nT): returns `{ x, y, z, total }` corrected, nT.
///
/// # Errors
/// A document of the wrong or a newer format, or parameters that cannot be inverted.
#[wasm_bindgen(js_name = applyCalibration, unchecked_return_type = "Components & { total: Float64Array }")]
pub fn apply_calibration(
    #[wasm_bindgen(unchecked_param_type = "CalibrationDocument | string")] doc: JsValue,
    x: &[f64],
    y: &[f64],
    z: &[f64],
) -> Result<Object, JsError> {
    let [cx, cy, cz, total] = document_from_js(doc)?
        .apply_to_columns(x, y, z)
        .map_err(err)?;
    let obj = Object::new();
    set(&obj, "x", &f64_array(&cx))?;
    set(&obj, "y", &f64_array(&cy))?;
    set(&obj, "z", &f64_array(&cz))?;
    set(&obj, "total", &f64_array(&total))?;
    Ok(obj)
}

/// The `fluxcal/1` JSON text of a calibration document (camelCase object in, snake_case file out).
///
/// # Errors
/// A document of the wrong or a newer format, or bad fields.
#[wasm_bindgen(js_name = serializeCalibration)]
pub fn serialize_calibration(
    #[wasm_bindgen(unchecked_param_type = "CalibrationDocument")] doc: JsValue,
) -> Result<String, JsError> {
    Ok(document_from_js(doc)?.to_json())
}

/// A C header for firmware: `B = FLUXCAL_MATRIX·(B_raw − FLUXCAL_OFFSET_NT)`.
///
/// # Errors
/// A document of the wrong or a newer format, or parameters that cannot be inverted.
#[wasm_bindgen(js_name = calibrationCHeader)]
pub fn calibration_c_header(
    #[wasm_bindgen(unchecked_param_type = "CalibrationDocument | string")] doc: JsValue,
) -> Result<String, JsError> {
    document_from_js(doc)?.c_header().map_err(err)
}

/// The whole correction as `B = matrix·(B_raw − offsetsNt)`: `{ matrix (row-major), offsetsNt }`.
///
/// # Errors
/// A document of the wrong or a newer format, or parameters that cannot be inverted.
#[wasm_bindgen(js_name = correctionMatrix, unchecked_return_type = "{ matrix: number[][]; offsetsNt: number[] }")]
pub fn correction_matrix(
    #[wasm_bindgen(unchecked_param_type = "CalibrationDocument | string")] doc: JsValue,
) -> Result<Object, JsError> {
    let (c, o) = document_from_js(doc)?.combined_correction().map_err(err)?;
    let rows: Vec<[f64; 3]> = (0..3).map(|r| [c[(r, 0)], c[(r, 1)], c[(r, 2)]]).collect();
    to_js(&serde_json::json!({ "matrix": rows, "offsets_nt": [o.x, o.y, o.z] }))
}

/// Read a `fluxcal/1` calibration document's JSON text.
///
/// # Errors
/// Not JSON, not a fluxcal document, a newer format, or bad fields.
#[wasm_bindgen(js_name = parseCalibration, unchecked_return_type = "CalibrationDocument")]
pub fn parse_calibration(text: &str) -> Result<Object, JsError> {
    to_js(&CalibrationDocument::from_json(text).map_err(err)?)
}

// ---------------------------------------------------------------- synthetic and paper data

/// Seeded synthetic raw readings (nT): `{ x, y, z }`.
///
/// # Errors
/// Options out of range.
#[wasm_bindgen(js_name = simulate, unchecked_return_type = "Components")]
pub fn simulate(
    #[wasm_bindgen(unchecked_param_type = "SimulateOptions | undefined")] options: JsValue,
) -> Result<Object, JsError> {
    #[derive(Deserialize, Default)]
    #[serde(default, rename_all = "camelCase")]
    struct JsSimulateOptions {
        run: Option<RunKind>,
        samples: Option<usize>,
        field_nt: Option<[f64; 3]>,
        orthogonality: Option<JsOrthogonalityModel>,
        tilt: Option<JsTiltAngles>,
        noise_nt: Option<f64>,
        seed: Option<u64>,
    }
    let o: JsSimulateOptions = from_js(options, "simulate options")?;
    let d = SimulationOptions::default();
    let orthogonality = o.orthogonality.map_or(d.orthogonality, Into::into);
    let raw = core_simulate(&SimulationOptions {
        run: o.run.unwrap_or(d.run),
        samples: o.samples.unwrap_or(d.samples),
        field_nt: o.field_nt.unwrap_or(d.field_nt),
        orthogonality,
        tilt: o.tilt.map_or(d.tilt, |t| TiltAngles {
            theta_deg: t.theta_deg,
            phi_deg: t.phi_deg,
        }),
        noise_nt: o.noise_nt.unwrap_or(d.noise_nt),
        seed: o.seed.unwrap_or(d.seed),
    })
    .map_err(err)?;
    let obj = Object::new();
    set_columns(&obj, "", &raw)?;
    Ok(obj)
}

/// The paper's Tables 1 and 2 (nT) and the figures it reports.
///
/// # Errors
/// None in practice (the tables are embedded).
#[wasm_bindgen(js_name = paperTables, unchecked_return_type = "PaperTables")]
pub fn paper_tables() -> Result<Object, JsError> {
    let obj = to_js(&serde_json::json!({
        "paper_orthogonality": paper::PAPER_ORTHOGONALITY,
        "paper_tilt": paper::PAPER_TILT,
        "table1_csv": paper::TABLE1_CSV,
        "table2_csv": paper::TABLE2_CSV,
    }))?;
    for (key, table) in [("table1", paper::table1()), ("table2", paper::table2())] {
        let t = Object::new();
        set_columns(&t, "", &table)?;
        set(&obj, key, &t.into())?;
    }
    Ok(obj)
}
