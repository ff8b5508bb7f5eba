//! The fits: each step alone (`fitOrthogonality`, `fitTilt`), the pipeline (`calibrate`), the
//! leave-one-out errors (`leaveOneOut`) and the reference series it may take
//! (`parseReferenceSeries`).

use std::rc::Rc;

use js_sys::{Object, Reflect};
use serde::Deserialize;
use wasm_bindgen::prelude::*;

use super::charts::{set_charts, set_series};
use super::convert::{
    f64_array, fit_error, js_error, json_of, option_error, options, rename_keys, samples, set,
    shell_keys, snake, step_error, to_js, without_position,
};
use super::step::{step_from_columns, StepData};
use super::store;
use crate::{
    calibrate as core_calibrate, leave_one_out as core_leave_one_out, CalibrateOptions,
    CalibrationInput, OrthogonalityFit, OrthogonalityModel, OrthogonalityOptions,
    OrthogonalitySection, StepInput, TiltAngles, TiltFit, TiltOptions, Vector3,
};

fn orthogonality_result(
    section: &OrthogonalitySection,
    fit: &OrthogonalityFit,
    raw: Option<&[Vector3<f64>]>,
    temperature_c: Option<&[f64]>,
) -> Result<Object, JsValue> {
    let mut json = serde_json::to_value(section).map_err(|e| option_error("result", e))?;
    json["trace"] =
        serde_json::to_value(&fit.report.trace).map_err(|e| option_error("result", e))?;
    let obj = to_js(&json)?;
    let Some(raw) = raw else { return Ok(obj) };
    let value = fit
        .chart_values(raw, temperature_c)
        .map_err(|e| js_error(&e.to_string(), e.kind(), None))?;
    set_series(&obj, OrthogonalityFit::CHART_VALUES, raw.len(), |i| {
        value(i).map_err(|e| js_error(&e.to_string(), e.kind(), None))
    })?;
    Ok(obj)
}

fn tilt_result(
    section: &crate::TiltSection,
    fit: &TiltFit,
    orthogonality: Option<&OrthogonalityModel>,
    raw: Option<&[Vector3<f64>]>,
) -> Result<Object, JsValue> {
    let mut json = serde_json::to_value(section).map_err(|e| option_error("result", e))?;
    json["trace"] =
        serde_json::to_value(&fit.report.trace).map_err(|e| option_error("result", e))?;
    let obj = to_js(&json)?;
    let Some(raw) = raw else { return Ok(obj) };
    let value = fit
        .angles
        .chart_values(orthogonality, raw, fit.vertical_nt)
        .map_err(|e| js_error(&e.to_string(), e.kind(), None))?;
    set_series(&obj, TiltAngles::CHART_VALUES, raw.len(), |i| Ok(value(i)))?;
    Ok(obj)
}

/// Fit the orthogonality correction to samples (nT) at arbitrary attitudes: the pipeline with
/// that step alone.
///
/// # Errors
/// The core's refusal (too few samples, poor coverage, non-finite values, …) with its `kind`.
#[wasm_bindgen(js_name = fitOrthogonality, unchecked_return_type = "OrthogonalityResult")]
pub fn fit_orthogonality(
    x: &[f64],
    y: &[f64],
    z: &[f64],
    #[wasm_bindgen(unchecked_param_type = "OrthogonalityOptions | undefined")] options_js: JsValue,
) -> Result<Object, JsValue> {
    let raw = samples(x, y, z)?;
    let shell = shell_keys(&options_js, "fitOrthogonality options")?;
    let o: OrthogonalityOptions = options(shell.rest, "fitOrthogonality options")?;
    let cal = core_calibrate(
        &CalibrationInput {
            orthogonality: Some(StepInput {
                rejected_lines: &shell.rejected_lines,
                ..StepInput::new(&raw)
            }),
            ..CalibrationInput::default()
        },
        &CalibrateOptions {
            orthogonality: o,
            ..CalibrateOptions::default()
        },
    )
    .map_err(|e| step_error(&e))?;
    let (Some(section), Some(fit)) = (&cal.document.orthogonality, &cal.orthogonality) else {
        return Err(js_error("no orthogonality result", "internal", None));
    };
    let obj = orthogonality_result(section, fit, shell.series.then_some(&raw[..]), None)?;
    if let Some(columns) = shell.chart_columns {
        let input = crate::calibration::chart::ChartInput {
            raw: &raw,
            temperature_c: None,
            time_s: None,
        };
        set_charts(columns, Some((&obj, fit, input)), None)?;
    }
    Ok(obj)
}

/// Fit the tilt correction to one level turn about Z (raw samples, nT); `options.orthogonality`
/// is applied first. The pipeline with that step alone.
///
/// # Errors
/// The core's refusal (not a rotation about Z, not a full turn, …) with its `kind`.
#[wasm_bindgen(js_name = fitTilt, unchecked_return_type = "TiltResult")]
pub fn fit_tilt(
    x: &[f64],
    y: &[f64],
    z: &[f64],
    #[wasm_bindgen(unchecked_param_type = "TiltOptions | undefined")] options_js: JsValue,
) -> Result<Object, JsValue> {
    let raw = samples(x, y, z)?;
    let shell = shell_keys(&options_js, "fitTilt options")?;
    let t: TiltOptions = options(shell.rest, "fitTilt options")?;
    let ortho = t.orthogonality;
    let cal = core_calibrate(
        &CalibrationInput {
            tilt: Some(StepInput {
                rejected_lines: &shell.rejected_lines,
                ..StepInput::new(&raw)
            }),
            ..CalibrationInput::default()
        },
        &CalibrateOptions {
            tilt: t,
            ..CalibrateOptions::default()
        },
    )
    .map_err(|e| step_error(&e))?;
    let (Some(section), Some(fit)) = (&cal.document.tilt, &cal.tilt) else {
        return Err(js_error("no tilt result", "internal", None));
    };
    let obj = tilt_result(
        section,
        fit,
        ortho.as_ref(),
        shell.series.then_some(&raw[..]),
    )?;
    if let Some(columns) = shell.chart_columns {
        let input = crate::calibration::chart::ChartInput {
            raw: &raw,
            temperature_c: None,
            time_s: None,
        };
        set_charts(columns, None, Some((&obj, fit, ortho.as_ref(), input)))?;
    }
    Ok(obj)
}

/// `input[key]`: a [`SampleStore`](store::SampleStoreJs) (its samples are read where they
/// are) or a step in columns (read into wasm memory for this call).
fn step_of(input: &JsValue, key: &str) -> Result<Option<Rc<StepData>>, JsValue> {
    let v = Reflect::get(input, &key.into()).unwrap_or(JsValue::UNDEFINED);
    if v.is_undefined() || v.is_null() {
        return Ok(None);
    }
    if let Some(stored) = store::stored_step(&v)? {
        return Ok(Some(stored));
    }
    step_from_columns(&v, &format!("calibrate {key}")).map(|d| Some(Rc::new(d)))
}

/// The pipeline: `input = { orthogonality?: {x, y, z, rejectedLines?}, tilt?: {…},
/// priorOrthogonality?: a document's orthogonality section }`, either step or both. Returns
/// `{ document, orthogonality, tilt }` (a step not given is null).
///
/// # Errors
/// No step given, or a step's refusal: the message starts with the step's name, and the
/// `Error` has `kind` and `step`.
#[wasm_bindgen(js_name = calibrate, unchecked_return_type = "CalibrationResult")]
pub fn calibrate(
    #[wasm_bindgen(unchecked_param_type = "CalibrationInput")] input: JsValue,
    #[wasm_bindgen(unchecked_param_type = "CalibrateOptions | undefined")] options_js: JsValue,
) -> Result<Object, JsValue> {
    if !input.is_object() {
        return Err(js_error(
            "calibrate needs { orthogonality?: {x, y, z}, tilt?: {x, y, z} }",
            "bad-option",
            None,
        ));
    }
    let ortho = step_of(&input, "orthogonality")?;
    let turn = step_of(&input, "tilt")?;
    let prior_js = Reflect::get(&input, &"priorOrthogonality".into()).unwrap_or(JsValue::UNDEFINED);
    let prior: Option<OrthogonalitySection> = if prior_js.is_undefined() || prior_js.is_null() {
        None
    } else {
        let json = json_of(&prior_js).map_err(|e| option_error("priorOrthogonality", e))?;
        Some(
            // (read from text, as documents and options are: one Deserialize of each type)
            serde_json::from_str(&rename_keys(json, &snake).to_string())
                .map_err(|e| option_error("priorOrthogonality", without_position(&e)))?,
        )
    };
    let reference_js =
        Reflect::get(&input, &"referenceSeries".into()).unwrap_or(JsValue::UNDEFINED);
    let reference = if reference_js.is_undefined() || reference_js.is_null() {
        None
    } else {
        #[derive(Deserialize)]
        #[serde(rename_all = "camelCase")]
        struct JsReference {
            time_s: Vec<f64>,
            total_nt: Vec<f64>,
        }
        let r: JsReference = serde_wasm_bindgen::from_value(reference_js)
            .map_err(|e| option_error("referenceSeries", e))?;
        Some(
            crate::earth::reference::ReferenceSeries::new(r.time_s, r.total_nt).map_err(|e| {
                js_error(&format!("reference series: {e}"), "reference-series", None)
            })?,
        )
    };
    let shell = shell_keys(&options_js, "calibrate options")?;
    let o: CalibrateOptions = options(shell.rest, "calibrate options")?;
    let cal = core_calibrate(
        &CalibrationInput {
            orthogonality: ortho.as_deref().map(StepData::input),
            tilt: turn.as_deref().map(StepData::input),
            prior_orthogonality: prior.as_ref(),
            reference_series: reference.as_ref(),
        },
        &o,
    )
    .map_err(|e| fit_error(&e))?;
    let series = shell.series;
    let obj = Object::new();
    set(&obj, "document", &to_js(&cal.document)?.into())?;
    let ortho_js = match (&cal.document.orthogonality, &cal.orthogonality, &ortho) {
        (Some(section), Some(fit), Some(d)) => Some((
            orthogonality_result(
                section,
                fit,
                series.then_some(&d.samples[..]),
                d.temperature_c.as_deref(),
            )?,
            fit,
            d,
        )),
        _ => None,
    };
    // the correction the turn was fitted through: the fitted or prior section's, else the one
    // the tilt options name
    let applied = cal
        .document
        .orthogonality
        .as_ref()
        .map(OrthogonalitySection::model)
        .or(o.tilt.orthogonality);
    let tilt_js = match (&cal.document.tilt, &cal.tilt, &turn) {
        (Some(section), Some(fit), Some(d)) => Some((
            tilt_result(
                section,
                fit,
                applied.as_ref(),
                series.then_some(&d.samples[..]),
            )?,
            fit,
            d,
        )),
        _ => None,
    };
    if let Some(columns) = shell.chart_columns {
        set_charts(
            columns,
            ortho_js
                .as_ref()
                .map(|(js, fit, d)| (js, *fit, d.chart_input())),
            tilt_js
                .as_ref()
                .map(|(js, fit, d)| (js, *fit, applied.as_ref(), d.chart_input())),
        )?;
    }
    let or_null = |v: Option<Object>| v.map_or(JsValue::NULL, JsValue::from);
    set(&obj, "orthogonality", &or_null(ortho_js.map(|v| v.0)))?;
    set(&obj, "tilt", &or_null(tilt_js.map(|v| v.0)))?;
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
    #[wasm_bindgen(unchecked_param_type = "OrthogonalityOptions | undefined")] options_js: JsValue,
) -> Result<Object, JsValue> {
    let raw = samples(x, y, z)?;
    let shell = shell_keys(&options_js, "leaveOneOut options")?;
    let o: OrthogonalityOptions = options(shell.rest, "leaveOneOut options")?;
    let held =
        core_leave_one_out(&raw, &o).map_err(|e| js_error(&e.to_string(), e.kind(), None))?;
    let obj = to_js(&serde_json::json!({ "rms_nt": held.rms_nt }))?;
    set(&obj, "errorsNt", &f64_array(&held.errors_nt))?;
    Ok(obj)
}

/// Read a reference series file's text (a time column and a total-field column, nT):
/// `{ timeS, totalNt, rejectedLines, span: { startS, endS, cadenceS, values } }`; pass
/// `{ timeS, totalNt }` as `calibrate`'s `input.referenceSeries`.
///
/// # Errors
/// No header with both columns, too few usable rows, times that do not increase.
#[wasm_bindgen(js_name = parseReferenceSeries, unchecked_return_type = "ParsedReferenceSeries")]
pub fn parse_reference_series(text: &str) -> Result<Object, JsValue> {
    let (series, rejected) = crate::earth::reference::ReferenceSeries::parse(text)
        .map_err(|e| js_error(&format!("reference series: {e}"), "reference-series", None))?;
    let summary = series.summary(crate::model::orthogonality::ReferenceMode::Absolute);
    let obj = to_js(&serde_json::json!({
        "rejected_lines": rejected,
        "span": { "start_s": summary.start_s, "end_s": summary.end_s, "cadence_s": summary.cadence_s, "values": summary.values },
    }))?;
    set(&obj, "timeS", &f64_array(series.time_s()))?;
    set(&obj, "totalNt", &f64_array(series.total_nt()))?;
    Ok(obj)
}
