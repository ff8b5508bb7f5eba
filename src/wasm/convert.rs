//! The translation helpers the shell's functions share: the core's errors as JS `Error`s, the
//! one key renaming (snake_case ↔ camelCase), JS options objects read as the core's option
//! structs (and the shell's own keys taken out), and values set on JS objects.

use js_sys::{Float64Array, Object, Reflect};
use serde::{Deserialize, Serialize};
use serde_json::Value;
use wasm_bindgen::prelude::*;

use crate::input::table::{RejectedLine, Table};
use crate::{vectors_from_columns, CalibrateError, Vector3};

/// A JS `Error` with the core's message, its `kind` and, when given, its `step`.
pub(super) fn js_error(message: &str, kind: &str, step: Option<&str>) -> JsValue {
    let e = js_sys::Error::new(message);
    let _ = Reflect::set(&e, &"kind".into(), &kind.into());
    if let Some(step) = step {
        let _ = Reflect::set(&e, &"step".into(), &step.into());
    }
    e.into()
}

pub(super) fn option_error(what: &str, e: impl std::fmt::Display) -> JsValue {
    js_error(&format!("{what}: {e}"), "bad-option", None)
}

pub(super) fn fit_error(e: &CalibrateError) -> JsValue {
    js_error(
        &e.to_string(),
        e.kind(),
        e.step().map(|s| s.to_string()).as_deref(),
    )
}

/// A step's error without the step's name (`fitOrthogonality` and `fitTilt` fit one step).
pub(super) fn step_error(e: &CalibrateError) -> JsValue {
    js_error(
        &e.reason(),
        e.kind(),
        e.step().map(|s| s.to_string()).as_deref(),
    )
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

pub(super) fn snake(key: &str) -> String {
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

pub(super) fn rename_keys(v: Value, f: &dyn Fn(&str) -> String) -> Value {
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

/// A result (the document's snake_case fields) as a plain JS object with camelCase keys: the
/// one place where names are converted, for the document's JS view.
pub(super) fn to_js<T: Serialize>(value: &T) -> Result<Object, JsValue> {
    let json = serde_json::to_value(value).map_err(|e| option_error("result", e))?;
    let js = rename_keys(json, &camel)
        .serialize(&serde_wasm_bindgen::Serializer::json_compatible())
        .map_err(|e| option_error("result", e))?;
    Ok(js.unchecked_into())
}

/// A JS value as JSON, typed arrays (a fit result's chart series) left out.
pub(super) fn json_of(value: &JsValue) -> Result<Value, String> {
    serde_json::from_str(&json_text_of(value)?).map_err(|e| e.to_string())
}

/// A JS value as JSON text, typed arrays left out.
fn json_text_of(value: &JsValue) -> Result<String, String> {
    let drop_series =
        Closure::<dyn Fn(JsValue, JsValue) -> JsValue>::new(|_key: JsValue, value: JsValue| {
            if js_sys::ArrayBuffer::is_view(&value) {
                JsValue::UNDEFINED
            } else {
                value
            }
        });
    let text = js_sys::JSON::stringify_with_replacer(value, drop_series.as_ref().unchecked_ref())
        .map_err(|_| "cannot be read as JSON".to_string())?;
    Ok(String::from(text))
}

/// serde_json's message without its " at line 1 column 7" (JS gave an object, not text).
pub(super) fn without_position(e: &serde_json::Error) -> String {
    let m = e.to_string();
    match m.find(" at line ") {
        Some(i) => m[..i].to_string(),
        None => m,
    }
}

/// A JS options object as a core option struct (camelCase keys, defaults, unknown keys
/// refused). Read through JSON text, which refuses an unknown key (serde-wasm-bindgen reads only
/// the keys it knows and would let a misspelt one pass silently); from the text itself, not a
/// `Value`, as documents are, so that each option type's Deserialize is compiled once.
pub(super) fn options<T: for<'de> Deserialize<'de> + Default>(
    value: JsValue,
    what: &str,
) -> Result<T, JsValue> {
    if value.is_undefined() || value.is_null() {
        return Ok(T::default());
    }
    let text = json_text_of(&value).map_err(|e| option_error(what, e))?;
    serde_json::from_str(&text).map_err(|e| option_error(what, without_position(&e)))
}

/// The shell's own keys of an options object, and a copy of it without them.
pub(super) struct ShellKeys {
    /// `series: false` leaves out the per-sample chart series (default true).
    pub(super) series: bool,
    /// `chartColumns: N`: the charts' data, decimated to N pixel columns in wasm
    /// ([`crate::chart`]), in place of the per-sample series.
    pub(super) chart_columns: Option<usize>,
    /// `rejectedLines`: the source file's rejected lines, carried into the document.
    pub(super) rejected_lines: Vec<RejectedLine>,
    pub(super) rest: JsValue,
}

pub(super) fn shell_keys(value: &JsValue, what: &str) -> Result<ShellKeys, JsValue> {
    if !value.is_object() {
        return Ok(ShellKeys {
            series: true,
            chart_columns: None,
            rejected_lines: Vec::new(),
            rest: value.clone(),
        });
    }
    let copy = Object::assign(&Object::new(), value.unchecked_ref());
    let get = |k: &str| Reflect::get(&copy, &k.into()).unwrap_or(JsValue::UNDEFINED);
    let chart_columns = match get("chartColumns") {
        v if v.is_undefined() || v.is_null() => None,
        v => Some(
            v.as_f64()
                .filter(|c| c.fract() == 0.0 && (1.0..=f64::from(MAX_CHART_COLUMNS)).contains(c))
                // (a whole number from 1 to MAX_CHART_COLUMNS)
                .map(|c| c as usize)
                .ok_or_else(|| {
                    option_error(
                        what,
                        format!(
                            "chartColumns must be a whole number of pixel columns from 1 to {MAX_CHART_COLUMNS}, not {}",
                            v.as_f64()
                                .map(|f| f.to_string())
                                .or_else(|| v.as_string().map(|t| format!("\"{t}\"")))
                                .unwrap_or_else(|| v.js_typeof().as_string().unwrap_or_default())
                        ),
                    )
                })?,
        ),
    };
    // the charts' data replace the per-sample series
    let series = chart_columns.is_none() && get("series").as_bool().unwrap_or(true);
    let rejected_lines: Vec<RejectedLine> =
        optional_field(&copy, "rejectedLines", what)?.unwrap_or_default();
    for k in ["series", "chartColumns", "rejectedLines"] {
        let _ = Reflect::delete_property(&copy, &k.into());
    }
    Ok(ShellKeys {
        series,
        chart_columns,
        rejected_lines,
        rest: copy.into(),
    })
}

pub(super) fn set(obj: &Object, key: &str, value: &JsValue) -> Result<(), JsValue> {
    Reflect::set(obj, &JsValue::from_str(key), value).map(|_| ())
}

pub(super) fn f64_array(v: &[f64]) -> JsValue {
    Float64Array::from(v).into()
}

/// The components of `b` as three `Float64Array`s, one column at a time (a million samples
/// need 8 MB of wasm memory for the copy out, not 24).
pub(super) fn set_columns(obj: &Object, prefix: &str, b: &[Vector3<f64>]) -> Result<(), JsValue> {
    for (axis, name) in ["x", "y", "z"].into_iter().enumerate() {
        let key = if prefix.is_empty() {
            name.to_string()
        } else {
            format!("{prefix}{}", name.to_uppercase())
        };
        let column: Vec<f64> = b.iter().map(|v| v[axis]).collect();
        set(obj, &key, &f64_array(&column))?;
    }
    Ok(())
}

/// The widest chart `chartColumns` may ask for, pixel columns.
const MAX_CHART_COLUMNS: u32 = 16384;

pub(super) fn samples(x: &[f64], y: &[f64], z: &[f64]) -> Result<Vec<Vector3<f64>>, JsValue> {
    vectors_from_columns(x, y, z).map_err(|e| js_error(&e.to_string(), e.kind(), None))
}

/// What `parseTable` says of a table besides its per-sample columns.
pub(super) fn table_meta(table: &Table) -> Result<Object, JsValue> {
    to_js(&serde_json::json!({
        "columns": table.columns,
        "units": table.units,
        "units_source": table.units_source,
        "delimiter": table.delimiter,
        "has_header": table.has_header,
        "header_fields": table.header_fields,
        "column_numbers": table.column_numbers,
        "fields_per_row": table.fields_per_row,
        "rejected_lines": table.rejected_lines,
        "time_column": table.time_column,
        "temperature_column": table.temperature_column,
        "heading_column": table.heading_column,
    }))
}

pub(super) fn table_error(e: &crate::input::table::TableError) -> JsValue {
    js_error(&e.to_string(), e.kind(), None)
}

/// `obj[key]` read by serde, or `None` when it is `undefined` or `null`; a bad value is
/// refused with `what` and serde's message.
pub(super) fn optional_field<T: for<'de> Deserialize<'de>>(
    obj: &JsValue,
    key: &str,
    what: &str,
) -> Result<Option<T>, JsValue> {
    optional_value(
        Reflect::get(obj, &key.into()).unwrap_or(JsValue::UNDEFINED),
        what,
    )
}

fn optional_value<T: for<'de> Deserialize<'de>>(
    v: JsValue,
    what: &str,
) -> Result<Option<T>, JsValue> {
    if v.is_undefined() || v.is_null() {
        return Ok(None);
    }
    serde_wasm_bindgen::from_value(v)
        .map(Some)
        .map_err(|e| option_error(what, e))
}

/// An optional per-sample column of a JS object: a `Float64Array` (copied in bulk) or an
/// array of numbers; `undefined` and `null` are none.
pub(super) fn f64_field(obj: &JsValue, key: &str, what: &str) -> Result<Option<Vec<f64>>, JsValue> {
    let v = Reflect::get(obj, &key.into()).unwrap_or(JsValue::UNDEFINED);
    if let Some(a) = v.dyn_ref::<Float64Array>() {
        return Ok(Some(a.to_vec()));
    }
    optional_value(v, &format!("{what} {key}"))
}

pub(super) fn document_error(e: &crate::DocumentError) -> JsValue {
    js_error(&e.to_string(), e.kind(), None)
}
