//! Samples kept in wasm memory (`SampleStore`): a file's samples go from the table reader
//! into the store when it finishes (the reader's own vectors, no second copy), and the fits,
//! `directions` and `applyCalibration` read them where they are, so that a page holds one
//! copy of a million samples instead of columns in JS and a copy per call in wasm. JS gets copies of a column only when it asks.
//!
//! `calibrate` takes a store in place of a step's columns. A JS object cannot lend a Rust
//! struct to a function that receives it inside another object, so the stores' data live in a
//! registry of this (single-threaded) module, named by the store's `storeId`; the
//! `SampleStore` object owns its entry and removes it when it is freed.

use std::cell::{Cell, RefCell};
use std::collections::HashMap;
use std::rc::Rc;

use js_sys::{Object, Reflect};
use wasm_bindgen::prelude::*;

use super::charts::azimuth_degrees_js;
use super::convert::{f64_array, js_error, option_error, set, table_error, table_meta, to_js};
use super::document::{apply_to, directions_object, iaga2002_of};
use super::step::{step_from_columns, StepData};
use crate::input::table::Table;
use crate::Vector3;

thread_local! {
    static STORES: RefCell<HashMap<u32, Rc<StepData>>> = RefCell::new(HashMap::new());
    static NEXT_ID: Cell<u32> = const { Cell::new(1) };
}

/// A table's store keeps at most this many of its rejected lines (the first ones), which
/// `calibrate` carries into the document: a page's file of millions of bad lines would
/// otherwise make every result and saved document that long. `finishStore()`'s
/// `rejectedLines` still lists them all.
pub const MAX_REJECTED_LINES_KEPT: usize = 100_000;

/// The message of a store used after `free()`.
const FREED: &str = "these samples were released (the SampleStore was freed); load them again";

/// Samples (nT) kept in wasm memory, with what is known of their source: the file line of each
/// sample, the rejected lines, the units' source, each sample's time, temperature and heading.
/// Pass it as a step of `calibrate` (`{ orthogonality: store }`); call `free()` when done.
#[wasm_bindgen(js_name = SampleStore)]
pub struct SampleStoreJs {
    id: u32,
}

impl Drop for SampleStoreJs {
    fn drop(&mut self) {
        let _ = STORES.try_with(|s| s.borrow_mut().remove(&self.id));
    }
}

impl SampleStoreJs {
    pub(crate) fn keep(data: StepData) -> Self {
        let id = NEXT_ID.with(|n| {
            let id = n.get();
            n.set(id.wrapping_add(1).max(1));
            id
        });
        STORES.with(|s| s.borrow_mut().insert(id, Rc::new(data)));
        Self { id }
    }

    fn data(&self) -> Result<Rc<StepData>, JsValue> {
        by_id(self.id)
    }

    /// A parsed table's samples (as the reader finished them) in a store, and what
    /// `parseTable` says of the table besides its columns.
    pub(crate) fn from_table(
        table: Table,
        samples: Vec<Vector3<f64>>,
    ) -> Result<(Self, Object), JsValue> {
        let meta = table_meta(&table)?;
        let Table {
            lines,
            mut rejected_lines,
            units_source,
            time_s,
            temperature_c,
            heading_deg,
            ..
        } = table;
        rejected_lines.truncate(MAX_REJECTED_LINES_KEPT);
        let store = Self::keep(StepData {
            samples,
            rejected_lines,
            lines: Some(lines),
            units_source: Some(units_source),
            time_s,
            temperature_c,
            heading_deg,
        });
        Ok((store, meta))
    }
}

fn by_id(id: u32) -> Result<Rc<StepData>, JsValue> {
    STORES
        .with(|s| s.borrow().get(&id).cloned())
        .ok_or_else(|| js_error(FREED, "released", None))
}

/// The step a JS value names when it is a `SampleStore` (it has a numeric `storeId`), else
/// `None`.
pub(crate) fn stored_step(v: &JsValue) -> Result<Option<Rc<StepData>>, JsValue> {
    if !v.is_object() {
        return Ok(None);
    }
    // a freed store's getter throws (its pointer is gone)
    let id = Reflect::get(v, &"storeId".into()).map_err(|_| js_error(FREED, "released", None))?;
    match id.as_f64() {
        Some(id) => by_id(id as u32).map(Some),
        None => Ok(None),
    }
}

#[wasm_bindgen(js_class = SampleStore)]
impl SampleStoreJs {
    /// Keep samples given in columns (nT) and, optionally, what is known of them:
    /// `extra = { rejectedLines?, lines?, unitsSource?, timeS?, temperatureC?, headingDeg? }`.
    ///
    /// # Errors
    /// Columns of different lengths, or a bad `extra`.
    #[wasm_bindgen(constructor)]
    pub fn new(
        x: js_sys::Float64Array,
        y: js_sys::Float64Array,
        z: js_sys::Float64Array,
        #[wasm_bindgen(unchecked_param_type = "Omit<StepSamples, 'x' | 'y' | 'z'> | undefined")]
        extra: JsValue,
    ) -> Result<SampleStoreJs, JsValue> {
        let step = if extra.is_object() {
            Object::assign(&Object::new(), extra.unchecked_ref())
        } else {
            Object::new()
        };
        set(&step, "x", &x)?;
        set(&step, "y", &y)?;
        set(&step, "z", &z)?;
        Ok(Self::keep(step_from_columns(&step, "SampleStore")?))
    }

    /// The number that names this store's samples in the module (what `calibrate` reads).
    #[wasm_bindgen(getter, js_name = storeId)]
    #[must_use]
    pub fn store_id(&self) -> u32 {
        self.id
    }

    /// How many samples the store holds.
    ///
    /// # Errors
    /// A store whose samples were released.
    #[wasm_bindgen(getter)]
    pub fn count(&self) -> Result<usize, JsValue> {
        Ok(self.data()?.samples.len())
    }

    /// Whether the samples have a time, a temperature, a heading column.
    ///
    /// # Errors
    /// A store whose samples were released.
    #[wasm_bindgen(
        getter,
        unchecked_return_type = "{ timeS: boolean; temperatureC: boolean; headingDeg: boolean; lines: boolean }"
    )]
    pub fn has(&self) -> Result<Object, JsValue> {
        let d = self.data()?;
        let obj = Object::new();
        set(&obj, "timeS", &d.time_s.is_some().into())?;
        set(&obj, "temperatureC", &d.temperature_c.is_some().into())?;
        set(&obj, "headingDeg", &d.heading_deg.is_some().into())?;
        set(&obj, "lines", &d.lines.is_some().into())?;
        Ok(obj)
    }

    /// A copy of one column, samples `start` to `end` (default all): `"x"`, `"y"`, `"z"` (nT),
    /// `"lines"`, `"timeS"`, `"temperatureC"`, `"headingDeg"`; `null` for a column the samples
    /// do not have.
    ///
    /// # Errors
    /// An unknown column name, or a store whose samples were released.
    #[wasm_bindgen(unchecked_return_type = "Float64Array | null")]
    pub fn column(
        &self,
        name: &str,
        start: Option<usize>,
        end: Option<usize>,
    ) -> Result<JsValue, JsValue> {
        let d = self.data()?;
        let n = d.samples.len();
        let end = end.unwrap_or(n).min(n);
        let start = start.unwrap_or(0).min(end);
        let part = &d.samples[start..end];
        let floats = |c: &Option<Vec<f64>>| c.as_ref().map(|c| f64_array(&c[start..end]));
        let value = match name {
            "x" | "y" | "z" => {
                let axis = usize::from(name == "y") + 2 * usize::from(name == "z");
                Some(f64_array(&part.iter().map(|v| v[axis]).collect::<Vec<_>>()))
            }
            "lines" => d
                .lines
                .as_ref()
                .map(|l| f64_array(&l[start..end].iter().map(|&v| v as f64).collect::<Vec<_>>())),
            "timeS" => floats(&d.time_s),
            "temperatureC" => floats(&d.temperature_c),
            "headingDeg" => floats(&d.heading_deg),
            other => {
                return Err(option_error(
                    "SampleStore.column",
                    format!(
                        "no column {other:?} (x, y, z, lines, timeS, temperatureC, headingDeg)"
                    ),
                ))
            }
        };
        Ok(value.unwrap_or(JsValue::NULL))
    }

    /// The rejected lines of the samples' file.
    ///
    /// # Errors
    /// A store whose samples were released.
    #[wasm_bindgen(js_name = rejectedLines, unchecked_return_type = "RejectedLine[]")]
    pub fn rejected_lines(&self) -> Result<JsValue, JsValue> {
        Ok(to_js(&self.data()?.rejected_lines)?.into())
    }

    /// The direction of each sample, as `directions` returns it.
    ///
    /// # Errors
    /// A store whose samples were released.
    #[wasm_bindgen(
        unchecked_return_type = "{ azimuthDeg: Float64Array; elevationDeg: Float64Array }"
    )]
    pub fn directions(&self) -> Result<Object, JsValue> {
        directions_object(&self.data()?.samples)
    }

    /// The coverage views' bins of the samples' directions (`geometry::coverage_bins`):
    /// `{ grid: Uint32Array(180 × 120), azimuthDegrees: Uint8Array(360) }`, so that the page
    /// draws a million samples' coverage without a per-sample series.
    ///
    /// # Errors
    /// A store whose samples were released.
    #[wasm_bindgen(js_name = coverageBins, unchecked_return_type = "{ grid: Uint32Array; azimuthDegrees: Uint8Array }")]
    pub fn coverage_bins(&self) -> Result<Object, JsValue> {
        let c = crate::model::geometry::coverage_bins(&self.data()?.samples);
        let obj = Object::new();
        set(
            &obj,
            "grid",
            &js_sys::Uint32Array::from(&c.counts[..]).into(),
        )?;
        set(
            &obj,
            "azimuthDegrees",
            &azimuth_degrees_js(&c.azimuth_degrees).into(),
        )?;
        Ok(obj)
    }

    /// `applyCalibration` of a document to these samples, `start` to `end` (default all, as
    /// [`SampleStoreJs::column`] takes them: a long run can be corrected a range at a time),
    /// at their temperatures when the document has temperature terms and the samples have a
    /// temperature column.
    ///
    /// # Errors
    /// As `applyCalibration`.
    #[wasm_bindgen(js_name = applyCalibration, unchecked_return_type = "Components & { total: Float64Array }")]
    pub fn apply_calibration(
        &self,
        #[wasm_bindgen(unchecked_param_type = "CalibrationDocument | string")] doc: JsValue,
        start: Option<usize>,
        end: Option<usize>,
    ) -> Result<Object, JsValue> {
        let d = self.data()?;
        let n = d.samples.len();
        let end = end.unwrap_or(n).min(n);
        let start = start.unwrap_or(0).min(end);
        let temperature = d.temperature_c.as_deref().map(|t| &t[start..end]);
        apply_to(doc, &d.samples[start..end], temperature)
    }

    /// The samples corrected with `doc` (at their temperatures, when they have them) as an
    /// IAGA-2002 file's text (as `correctedIaga2002`), without copying a column out of wasm.
    ///
    /// # Errors
    /// As `correctedIaga2002`: a bad document, no times (IAGA-2002 needs them), a time that is
    /// not a date.
    #[wasm_bindgen(js_name = correctedIaga2002)]
    pub fn corrected_iaga2002(
        &self,
        #[wasm_bindgen(unchecked_param_type = "CalibrationDocument | string")] doc: JsValue,
        comment: Option<String>,
    ) -> Result<String, JsValue> {
        let d = self.data()?;
        iaga2002_of(
            doc,
            &d.samples,
            d.time_s.as_deref(),
            d.temperature_c.as_deref(),
            comment.as_deref(),
        )
    }
}

/// How many samples a stored table's `first` shows.
const FIRST_SAMPLES: usize = 5;

/// The end of a `TableReader`: the table's samples in a store, `{ store, count, hasTime,
/// hasTemperature, hasHeading, first, …parseTable's fields but its per-sample columns }`, where
/// `first` holds the columns of the first samples (for a preview).
pub(crate) fn finish_into_store(
    table: Result<(Table, Vec<Vector3<f64>>), crate::input::table::TableError>,
) -> Result<Object, JsValue> {
    let (table, samples) = table.map_err(|e| table_error(&e))?;
    let (store, meta) = SampleStoreJs::from_table(table, samples)?;
    let d = store.data()?;
    set(&meta, "count", &d.samples.len().into())?;
    set(&meta, "hasTime", &d.time_s.is_some().into())?;
    set(&meta, "hasTemperature", &d.temperature_c.is_some().into())?;
    set(&meta, "hasHeading", &d.heading_deg.is_some().into())?;
    let first = Object::new();
    let k = Some(FIRST_SAMPLES);
    for name in [
        "lines",
        "x",
        "y",
        "z",
        "timeS",
        "temperatureC",
        "headingDeg",
    ] {
        set(&first, name, &store.column(name, None, k)?)?;
    }
    set(&meta, "first", &first)?;
    set(&meta, "store", &store.into())?;
    Ok(meta)
}
