//! The browser suite: the shared test bodies of `tests/common` compiled to wasm32 and run in
//! headless Chromium (wasm-bindgen-test), plus the JS-facing API called as JS would call it.
#![cfg(target_arch = "wasm32")]

mod common;

use fluxcal::wasm;
use js_sys::{Float64Array, Reflect};
use wasm_bindgen::{JsCast, JsValue};
use wasm_bindgen_test::*;

wasm_bindgen_test_configure!(run_in_browser);

#[wasm_bindgen_test]
fn paper_table1_angles_model() {
    common::paper_table1_angles_model();
}
#[wasm_bindgen_test]
fn paper_table2_tilt_true_minimum() {
    common::paper_table2_tilt_true_minimum();
}
#[wasm_bindgen_test]
fn paper_cg_reaches_the_minimum_with_a_trace() {
    common::paper_cg_reaches_the_minimum_with_a_trace();
}
#[wasm_bindgen_test]
fn paper_table1_full_model_and_held_out() {
    common::paper_table1_full_model_and_held_out();
}
#[wasm_bindgen_test]
fn synthetic_recovery_orthogonality() {
    common::synthetic_recovery_orthogonality();
}
#[wasm_bindgen_test]
fn synthetic_recovery_tilt() {
    common::synthetic_recovery_tilt();
}
#[wasm_bindgen_test]
fn standard_errors_match_monte_carlo() {
    common::standard_errors_match_monte_carlo();
}
#[wasm_bindgen_test]
fn document_round_trip() {
    common::document_round_trip();
}
#[wasm_bindgen_test]
fn document_refusals() {
    common::document_refusals();
}
#[wasm_bindgen_test]
fn fit_refusals() {
    common::fit_refusals();
}
#[wasm_bindgen_test]
fn simulate_is_seeded() {
    common::simulate_is_seeded();
}

// ---------------------------------------------------------------- the JS API itself

fn get(obj: &JsValue, key: &str) -> JsValue {
    Reflect::get(obj, &JsValue::from_str(key)).unwrap()
}

fn num(obj: &JsValue, key: &str) -> f64 {
    get(obj, key)
        .as_f64()
        .unwrap_or_else(|| panic!("{key} is not a number"))
}

fn array(obj: &JsValue, key: &str) -> Vec<f64> {
    get(obj, key)
        .dyn_into::<Float64Array>()
        .unwrap_or_else(|_| panic!("{key} is not a Float64Array"))
        .to_vec()
}

fn message(e: JsValue) -> String {
    js_sys::Error::from(e).message().into()
}

fn kind(e: &JsValue) -> String {
    get(e, "kind").as_string().unwrap_or_default()
}

fn components(t: &JsValue) -> JsValue {
    let o = js_sys::Object::new();
    for k in ["x", "y", "z"] {
        Reflect::set(&o, &k.into(), &get(t, k)).unwrap();
    }
    o.into()
}

fn options(json: &str) -> JsValue {
    js_sys::JSON::parse(json).unwrap()
}

#[wasm_bindgen_test]
fn js_api_fits_the_paper_tables() {
    let tables = wasm::paper_tables().unwrap();
    let t1 = get(&tables, "table1");
    let t2 = get(&tables, "table2");
    let ortho = wasm::fit_orthogonality(
        &array(&t1, "x"),
        &array(&t1, "y"),
        &array(&t1, "z"),
        JsValue::UNDEFINED,
    )
    .unwrap();
    assert!((num(&ortho, "alphaDeg") - 0.5974).abs() < 1e-3);
    assert!((num(&get(&ortho, "after"), "stdNt") - 37.5).abs() < 0.05);
    assert_eq!(array(&ortho, "magnitudeAfterNt").len(), 20);
    assert!(get(&ortho, "trace").is_array());
    let tilt_options = js_sys::Object::new();
    Reflect::set(&tilt_options, &"orthogonality".into(), &ortho).unwrap();
    let tilt = wasm::fit_tilt(
        &array(&t2, "x"),
        &array(&t2, "y"),
        &array(&t2, "z"),
        tilt_options.into(),
    )
    .unwrap();
    assert!((num(&tilt, "thetaDeg") - 0.3128).abs() < 1e-3);
    assert!((num(&tilt, "phiDeg") + 0.0937).abs() < 1e-3);
    assert_eq!(array(&tilt, "azimuthDeg").len(), 30);
    let bz = array(&tilt, "bzAfterNt");
    let ptp =
        bz.iter().cloned().fold(f64::MIN, f64::max) - bz.iter().cloned().fold(f64::MAX, f64::min);
    assert!(ptp < 3.5);

    let input = js_sys::Object::new();
    Reflect::set(&input, &"orthogonality".into(), &components(&t1)).unwrap();
    Reflect::set(&input, &"tilt".into(), &components(&t2)).unwrap();
    let both = wasm::calibrate(
        input.into(),
        options(r#"{"orthogonality": {"model": "full"}}"#),
    )
    .unwrap();
    let doc = get(&both, "document");
    let text = wasm::serialize_calibration(doc.clone()).unwrap();
    assert!(text.contains("\"format\": \"fluxcal/2\""));
    assert!(text.contains("\"alpha_deg\""), "the file is snake_case");
    let back = wasm::parse_calibration(&text).unwrap();
    assert_eq!(
        num(&get(&back, "tilt"), "thetaDeg"),
        num(&get(&doc, "tilt"), "thetaDeg")
    );
    let applied = wasm::apply_calibration(
        back.into(),
        &array(&t2, "x"),
        &array(&t2, "y"),
        &array(&t2, "z"),
        None,
    )
    .unwrap();
    // One combined matrix against the two steps in turn: equal to rounding.
    let (applied_z, fitted_z) = (
        array(&applied, "z"),
        array(&get(&both, "tilt"), "correctedZ"),
    );
    assert_eq!(applied_z.len(), fitted_z.len());
    for (a, b) in applied_z.iter().zip(&fitted_z) {
        assert!((a - b).abs() < 1e-9, "{a} vs {b}");
    }
}

#[wasm_bindgen_test]
fn js_api_parses_files_and_serial_lines() {
    let t = wasm::parse_table_js(
        "time,Bx [uT],By [uT],Bz [uT]\n0,20,26,35\n1,oops,26,35\n",
        JsValue::UNDEFINED,
    )
    .unwrap();
    assert_eq!(array(&t, "x"), vec![20000.0]);
    assert_eq!(get(&t, "units").as_string().unwrap(), "uT");
    let rejected = js_sys::Array::from(&get(&t, "rejectedLines"));
    assert_eq!(rejected.length(), 1);
    assert_eq!(num(&rejected.get(0), "line"), 3.0);
    assert_eq!(
        get(&rejected.get(0), "reason").as_string().unwrap(),
        "column 2 (\"Bx [uT]\") is \"oops\", not a number"
    );

    let first = wasm::parse_serial_js("", "X:1 Y:2 Z:3\nX:4 Y:", JsValue::UNDEFINED, None).unwrap();
    assert_eq!(array(&first, "x"), vec![1.0]);
    let rest = get(&first, "remainder").as_string().unwrap();
    assert_eq!(rest, "X:4 Y:");
    let second = wasm::parse_serial_js(
        &rest,
        "5 Z:6\n",
        options(r#"{"format": "key-value"}"#),
        Some(2),
    )
    .unwrap();
    assert_eq!(array(&second, "y"), vec![5.0]);
    assert_eq!(get(&second, "detected").as_string().unwrap(), "key-value");
}

#[wasm_bindgen_test]
fn js_api_errors_are_the_cores_messages() {
    let few = [1.0, 2.0, 3.0];
    let e = message(wasm::fit_orthogonality(&few, &few, &few, JsValue::UNDEFINED).unwrap_err());
    assert_eq!(
        e,
        "fewer samples than parameters: the angles model needs at least 5 samples, got 3"
    );
    let e =
        message(wasm::fit_orthogonality(&few, &few, &few[..2], JsValue::UNDEFINED).unwrap_err());
    assert_eq!(
        e,
        "invalid option: the x, y and z columns differ in length (3, 3, 2)"
    );
    let e = message(wasm::parse_calibration(r#"{"format": "fluxcal/3"}"#).unwrap_err());
    assert_eq!(e, "the calibration document is format fluxcal/3, newer than this fluxcal reads (fluxcal/2); update fluxcal");
    let e = message(wasm::parse_table_js("", JsValue::UNDEFINED).unwrap_err());
    assert_eq!(e, "the file is empty");
    let e = message(
        wasm::fit_orthogonality(&few, &few, &few, options(r#"{"model": "elliptic"}"#)).unwrap_err(),
    );
    assert!(
        e.starts_with("fitOrthogonality options: unknown variant `elliptic`"),
        "{e}"
    );
    // An unknown key is refused by its name; every error has a kind.
    let err =
        wasm::fit_orthogonality(&few, &few, &few, options(r#"{"maxConditon": 1}"#)).unwrap_err();
    assert!(
        message(err.clone()).starts_with("fitOrthogonality options: unknown field `maxConditon`"),
        "{}",
        message(err.clone())
    );
    assert_eq!(kind(&err), "bad-option");
    let err = wasm::fit_orthogonality(&few, &few, &few, JsValue::UNDEFINED).unwrap_err();
    assert_eq!(kind(&err), "too-few-samples");
    assert_eq!(
        kind(&wasm::parse_table_js("", JsValue::UNDEFINED).unwrap_err()),
        "empty"
    );
}

#[wasm_bindgen_test]
fn js_api_reaches_every_option_and_the_pipeline_labels_its_steps() {
    let tables = wasm::paper_tables().unwrap();
    let t1 = get(&tables, "table1");
    let t2 = get(&tables, "table2");
    // compareWithFull: false leaves out the full-model comparison's warning.
    let quiet = wasm::fit_orthogonality(
        &array(&t1, "x"),
        &array(&t1, "y"),
        &array(&t1, "z"),
        options(r#"{"compareWithFull": false, "lm": {"maxIterations": 50}, "series": false}"#),
    )
    .unwrap();
    assert_eq!(js_sys::Array::from(&get(&quiet, "warnings")).length(), 0);
    assert!(get(&quiet, "magnitudeAfterNt").is_undefined());
    // maxCondition of the tilt fit: a limit below the turn's conditioning refuses it.
    let err = wasm::fit_tilt(
        &array(&t2, "x"),
        &array(&t2, "y"),
        &array(&t2, "z"),
        options(r#"{"maxCondition": 1.0}"#),
    )
    .unwrap_err();
    assert_eq!(kind(&err), "poor-coverage");
    // The tilt step alone through the pipeline, and a refusal labelled with its step.
    let input = js_sys::Object::new();
    Reflect::set(&input, &"tilt".into(), &components(&t1)).unwrap();
    let err = wasm::calibrate(input.into(), JsValue::UNDEFINED).unwrap_err();
    assert_eq!(get(&err, "step").as_string().unwrap(), "tilt");
    assert!(message(err).starts_with("tilt step: the tilt run is not a rotation about Z"));
    let input = js_sys::Object::new();
    Reflect::set(&input, &"tilt".into(), &components(&t2)).unwrap();
    let only = wasm::calibrate(input.into(), JsValue::UNDEFINED).unwrap();
    assert!(get(&only, "orthogonality").is_null());
    assert!(get(&get(&only, "document"), "orthogonality").is_null());
    assert!(num(&get(&only, "tilt"), "thetaDeg").is_finite());
}

#[wasm_bindgen_test]
fn js_api_table_reader_takes_a_file_in_slices() {
    let text = "# log\r\nbx [uT],by [uT],bz [uT]\r\n20,26,35\r\n21,2é,35\n22,27,36";
    let bytes = text.as_bytes();
    for cut in [1, 6, 7, 30, 40, bytes.len() - 1] {
        let mut r = wasm::TableReaderJs::new(JsValue::UNDEFINED).unwrap();
        r.push(&bytes[..cut]);
        r.push(&bytes[cut..]);
        let t = r.finish().unwrap();
        assert_eq!(array(&t, "x"), vec![20000.0, 22000.0], "cut at {cut}");
        assert_eq!(array(&t, "lines"), vec![3.0, 5.0], "cut at {cut}");
        assert!(r.finish().is_err());
    }
}

#[wasm_bindgen_test]
fn js_api_simulate_then_fit() {
    let raw = wasm::simulate(options(
        r#"{"samples": 200, "noiseNt": 1, "seed": 3, "orthogonality": {"model": "full", "alphaDeg": 0.8, "betaDeg": -0.3, "gammaDeg": 0.2, "gains": [1.01, 0.99, 1], "offsetsNt": [100, -50, 30]}}"#,
    ))
    .unwrap();
    let fit = wasm::fit_orthogonality(
        &array(&raw, "x"),
        &array(&raw, "y"),
        &array(&raw, "z"),
        options(r#"{"model": "full"}"#),
    )
    .unwrap();
    let se = get(&fit, "stdErr");
    for (k, truth) in [("alphaDeg", 0.8), ("betaDeg", -0.3), ("gammaDeg", 0.2)] {
        assert!((num(&fit, k) - truth).abs() < 3.0 * num(&se, k), "{k}");
    }
}
