//! The calibration document: read (`parseCalibration`), written (`serializeCalibration`,
//! `calibrationCHeader`, `correctionMatrix`) and applied to samples (`applyCalibration`, and
//! `correctedIaga2002` for the corrected samples as an IAGA-2002 file), and the samples'
//! directions for the coverage views (`directions`).

use js_sys::Object;
use wasm_bindgen::prelude::*;

use super::convert::{
    document_error, f64_array, js_error, json_of, rename_keys, samples, set, snake, to_js,
};
use crate::{CalibrationDocument, Vector3};

/// A document from its JSON text, or from a camelCase object. The object's sections may be
/// fit results: their typed-array series are dropped (a `JSON.stringify` replacer) before the
/// document is read.
pub(super) fn document_from_js(doc: JsValue) -> Result<CalibrationDocument, JsValue> {
    if let Some(text) = doc.as_string() {
        return CalibrationDocument::from_json(&text).map_err(|e| document_error(&e));
    }
    let json = json_of(&doc)
        .map_err(|e| js_error(&format!("the calibration document {e}"), "not-json", None))?;
    CalibrationDocument::from_json(&rename_keys(json, &snake).to_string())
        .map_err(|e| document_error(&e))
}

/// The direction of each sample, for coverage views: `{ azimuthDeg (0..360), elevationDeg (−90..90) }`.
///
/// # Errors
/// Columns of different lengths.
#[wasm_bindgen(js_name = directions, unchecked_return_type = "{ azimuthDeg: Float64Array; elevationDeg: Float64Array }")]
pub fn directions(x: &[f64], y: &[f64], z: &[f64]) -> Result<Object, JsValue> {
    directions_object(&samples(x, y, z)?)
}

/// `{ azimuthDeg, elevationDeg }` of each sample.
pub(super) fn directions_object(samples: &[Vector3<f64>]) -> Result<Object, JsValue> {
    let (azimuth, elevation) = crate::directions_deg(samples);
    let obj = Object::new();
    set(&obj, "azimuthDeg", &f64_array(&azimuth))?;
    set(&obj, "elevationDeg", &f64_array(&elevation))?;
    Ok(obj)
}

/// Apply a calibration document (an object as `parseCalibration` returns, or its JSON text)
/// to raw samples (nT), at their temperatures (°C) when the document has temperature terms
/// and they are given: returns `{ x, y, z, total }` corrected, nT.
///
/// # Errors
/// A document of the wrong or a newer format, or parameters that cannot be inverted.
#[wasm_bindgen(js_name = applyCalibration, unchecked_return_type = "Components & { total: Float64Array }")]
pub fn apply_calibration(
    #[wasm_bindgen(unchecked_param_type = "CalibrationDocument | string")] doc: JsValue,
    x: &[f64],
    y: &[f64],
    z: &[f64],
    temperature_c: Option<Vec<f64>>,
) -> Result<Object, JsValue> {
    match temperature_c {
        Some(t) => apply_to(doc, &samples(x, y, z)?, Some(&t)),
        None => {
            let [cx, cy, cz, total] = document_from_js(doc)?
                .apply_to_columns(x, y, z)
                .map_err(|e| js_error(&e.to_string(), e.kind(), None))?;
            corrected_object([&cx, &cy, &cz, &total])
        }
    }
}

/// A document applied to raw samples (nT): at their temperatures (°C) when the document has
/// temperature terms and they are given, else by the combined correction (the numbers
/// `applyCalibration` gives for columns).
pub(super) fn apply_to(
    doc: JsValue,
    raw: &[Vector3<f64>],
    temperature_c: Option<&[f64]>,
) -> Result<Object, JsValue> {
    let doc = document_from_js(doc)?;
    let fail = |e: crate::FitError| js_error(&e.to_string(), e.kind(), None);
    if let (true, Some(t)) = (doc.has_temperature_terms(), temperature_c) {
        let b = doc.apply_at(raw, Some(t)).map_err(fail)?;
        let [cx, cy, cz] = crate::columns_from_vectors(&b);
        let total: Vec<f64> = b.iter().map(|v| v.norm()).collect();
        return corrected_object([&cx, &cy, &cz, &total]);
    }
    let [cx, cy, cz, total] = doc.apply_to_vectors(raw).map_err(fail)?;
    corrected_object([&cx, &cy, &cz, &total])
}

/// A calibration document applied to raw samples (nT) at their times (s since 1970, UTC),
/// at their temperatures (°C) when the document has temperature terms and they are given:
/// the corrected samples as an IAGA-2002 file's text (`Reported XYZF`, F their magnitude),
/// `comment` (e.g. naming the file and the calibration) as its comment lines.
///
/// # Errors
/// A document of the wrong or a newer format, parameters that cannot be inverted, no times
/// (IAGA-2002 needs them), columns of different lengths, a time that is not a date.
#[wasm_bindgen(js_name = correctedIaga2002)]
pub fn corrected_iaga2002(
    #[wasm_bindgen(unchecked_param_type = "CalibrationDocument | string")] doc: JsValue,
    x: &[f64],
    y: &[f64],
    z: &[f64],
    time_s: Option<Vec<f64>>,
    temperature_c: Option<Vec<f64>>,
    comment: Option<String>,
) -> Result<String, JsValue> {
    iaga2002_of(
        doc,
        &samples(x, y, z)?,
        time_s.as_deref(),
        temperature_c.as_deref(),
        comment.as_deref(),
    )
}

/// Samples corrected with `doc` (at their temperatures, when given) as an IAGA-2002 file's text.
pub(super) fn iaga2002_of(
    doc: JsValue,
    samples: &[Vector3<f64>],
    time_s: Option<&[f64]>,
    temperature_c: Option<&[f64]>,
    comment: Option<&str>,
) -> Result<String, JsValue> {
    let doc = document_from_js(doc)?;
    let b = doc
        .apply_at(samples, temperature_c)
        .map_err(|e| js_error(&e.to_string(), e.kind(), None))?;
    let [cx, cy, cz] = crate::columns_from_vectors(&b);
    crate::calibration::export::iaga2002(&cx, &cy, &cz, time_s, comment.unwrap_or_default())
        .map_err(|e| js_error(&e.to_string(), e.kind(), None))
}

/// `{ x, y, z, total }`, nT.
fn corrected_object(columns: [&[f64]; 4]) -> Result<Object, JsValue> {
    let obj = Object::new();
    for (key, c) in ["x", "y", "z", "total"].into_iter().zip(columns) {
        set(&obj, key, &f64_array(c))?;
    }
    Ok(obj)
}

/// The `fluxcal/2` JSON text of a calibration document (a `fluxcal/1` one keeps its format) (camelCase object in, snake_case file out).
///
/// # Errors
/// A document of the wrong or a newer format, or bad fields.
#[wasm_bindgen(js_name = serializeCalibration)]
pub fn serialize_calibration(
    #[wasm_bindgen(unchecked_param_type = "CalibrationDocument")] doc: JsValue,
) -> Result<String, JsValue> {
    Ok(document_from_js(doc)?.to_json())
}

/// A C header for firmware: `B = FLUXCAL_MATRIX·(B_raw − FLUXCAL_OFFSET_NT)`.
///
/// # Errors
/// A document of the wrong or a newer format, or parameters that cannot be inverted.
#[wasm_bindgen(js_name = calibrationCHeader)]
pub fn calibration_c_header(
    #[wasm_bindgen(unchecked_param_type = "CalibrationDocument | string")] doc: JsValue,
) -> Result<String, JsValue> {
    document_from_js(doc)?
        .c_header()
        .map_err(|e| js_error(&e.to_string(), e.kind(), None))
}

/// The whole correction as `B = matrix·(B_raw − offsetsNt)`: `{ matrix (row-major), offsetsNt }`.
///
/// # Errors
/// A document of the wrong or a newer format, or parameters that cannot be inverted.
#[wasm_bindgen(js_name = correctionMatrix, unchecked_return_type = "{ matrix: number[][]; offsetsNt: number[] }")]
pub fn correction_matrix(
    #[wasm_bindgen(unchecked_param_type = "CalibrationDocument | string")] doc: JsValue,
) -> Result<Object, JsValue> {
    let (c, o) = document_from_js(doc)?
        .combined_correction()
        .map_err(|e| js_error(&e.to_string(), e.kind(), None))?;
    let rows: Vec<[f64; 3]> = (0..3).map(|r| [c[(r, 0)], c[(r, 1)], c[(r, 2)]]).collect();
    to_js(&serde_json::json!({ "matrix": rows, "offsets_nt": [o.x, o.y, o.z] }))
}

/// Read a `fluxcal/1` or `fluxcal/2` calibration document's JSON text.
///
/// # Errors
/// Not JSON, not a fluxcal document, a newer format, or bad fields.
#[wasm_bindgen(js_name = parseCalibration, unchecked_return_type = "CalibrationDocument")]
pub fn parse_calibration(text: &str) -> Result<Object, JsValue> {
    to_js(&CalibrationDocument::from_json(text).map_err(|e| document_error(&e))?)
}

/// A value and its standard uncertainty as printed (GUM 7.2.6): `[value, u]`, u to two
/// significant digits and the value to the same decimal place (the CLI's rule).
#[wasm_bindgen(js_name = roundToUncertainty, unchecked_return_type = "[string, string]")]
#[must_use]
pub fn round_to_uncertainty(value: f64, u: f64) -> js_sys::Array {
    let (v, u) = crate::error::round_to_uncertainty(value, u);
    js_sys::Array::of2(&JsValue::from_str(&v), &JsValue::from_str(&u))
}

/// The SHA-256 of a file's bytes, lower-case hex (a certificate's `inputs[].sha256`).
#[wasm_bindgen(js_name = sha256Hex)]
#[must_use]
pub fn sha256_hex(bytes: &[u8]) -> String {
    crate::calibration::certificate::sha256_hex(bytes)
}
