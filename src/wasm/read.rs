//! Reading samples: a table file's text (`parseTable`), a file streamed in slices
//! (`TableReader`) and the text of a serial port (`parseSerial`).

use js_sys::Object;
use wasm_bindgen::prelude::*;

use super::convert::{f64_array, js_error, options, set, table_error, table_meta, to_js};
use super::live::live_estimate;
use super::store;
use crate::input::serial::{parse_serial_text, SerialOptions};
use crate::input::table::{parse_table, Table, TableOptions};

fn table_result(table: &Table) -> Result<Object, JsValue> {
    let obj = table_meta(table)?;
    for (key, column) in [
        ("timeS", &table.time_s),
        ("temperatureC", &table.temperature_c),
        ("headingDeg", &table.heading_deg),
    ] {
        let value = column.as_deref().map_or(JsValue::NULL, f64_array);
        set(&obj, key, &value)?;
    }
    set(&obj, "x", &f64_array(&table.x_nt))?;
    set(&obj, "y", &f64_array(&table.y_nt))?;
    set(&obj, "z", &f64_array(&table.z_nt))?;
    let lines: Vec<f64> = table.lines.iter().map(|&l| l as f64).collect();
    set(&obj, "lines", &f64_array(&lines))?;
    Ok(obj)
}

/// Parse the text of a CSV/TSV/whitespace file into components (nT) and rejected lines.
///
/// # Errors
/// The parser's message (empty file, no usable rows, columns not found, …), with its `kind`.
#[wasm_bindgen(js_name = parseTable, unchecked_return_type = "ParsedTable")]
pub fn parse_table_js(
    text: &str,
    #[wasm_bindgen(unchecked_param_type = "TableOptions | undefined")] options_js: JsValue,
) -> Result<Object, JsValue> {
    let o: TableOptions = options(options_js, "parseTable options")?;
    table_result(&parse_table(text, &o).map_err(|e| table_error(&e))?)
}

/// The core's streaming table reader: `push` a file's bytes in slices of any size (a slice
/// may end inside a line or a character), then `finish()` for what `parseTable` returns.
#[wasm_bindgen(js_name = TableReader)]
pub struct TableReaderJs {
    inner: Option<crate::input::table::TableReader>,
    /// The live estimate of the samples read so far, fed when `estimate` is called.
    live: crate::LiveOrthogonality,
    live_fed: usize,
    /// The bytes' size and SHA-256, as they arrive (the certificate's record of the input).
    hash: crate::calibration::certificate::InputHasher,
}

impl TableReaderJs {
    /// The next bytes, into the SHA-256 of the input too when `hash` (`readTableFile` leaves
    /// the hash to another worker, on another core, when it can).
    pub(super) fn push_bytes(&mut self, bytes: &[u8], hash: bool) {
        if let Some(r) = &mut self.inner {
            r.push(bytes);
            if hash {
                self.hash.update(bytes);
            }
        }
    }
}

#[wasm_bindgen(js_class = TableReader)]
impl TableReaderJs {
    /// A reader with the table options (`{ columns?, units?, time?, temperature?, heading? }`).
    ///
    /// # Errors
    /// Bad options.
    #[wasm_bindgen(constructor)]
    pub fn new(
        #[wasm_bindgen(unchecked_param_type = "TableOptions | undefined")] options_js: JsValue,
    ) -> Result<TableReaderJs, JsValue> {
        let o: TableOptions = options(options_js, "TableReader options")?;
        Ok(TableReaderJs {
            inner: Some(crate::input::table::TableReader::new(o)),
            live: crate::LiveOrthogonality::new(),
            live_fed: 0,
            hash: Default::default(),
        })
    }

    /// The live estimate (as `LiveFit.estimate`) of the samples read so far: a file's estimate
    /// as it streams in. Each sample is added to the moments once, at the first call after it
    /// was read.
    ///
    /// # Errors
    /// None in practice (the result is plain numbers).
    #[wasm_bindgen(unchecked_return_type = "LiveEstimate | null")]
    pub fn estimate(&mut self, full: bool) -> Result<JsValue, JsValue> {
        if let Some(r) = &self.inner {
            let new = r.samples_nt_from(self.live_fed);
            self.live.push_samples(new);
            self.live_fed += new.len();
        }
        live_estimate(&self.live, full)
    }

    /// The file's whole size in bytes (`File.size`), before its first bytes: room for its
    /// samples is then reserved from the bytes per line of the first ones (and topped up when
    /// it fills), instead of growing by doubling copies that wasm memory never gives back.
    #[wasm_bindgen(js_name = expectBytes)]
    pub fn expect_bytes(&mut self, total_bytes: f64) {
        if let Some(r) = &mut self.inner {
            if total_bytes.is_finite() && total_bytes > 0.0 {
                // a whole number of bytes below 2^53 (File.size), so the cast is exact
                #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
                r.expect_bytes(total_bytes as u64);
            }
        }
    }

    /// Read the next bytes of the file.
    pub fn push(&mut self, bytes: &[u8]) {
        self.push_bytes(bytes, true);
    }

    /// The certificate's record of the bytes pushed so far, named `name`: `{ name, bytes,
    /// sha256 }` (the `certificate.inputs` entry of `calibrate`'s options).
    ///
    /// # Errors
    /// Never in practice (a record is plain data).
    pub fn input(&self, name: &str) -> Result<Object, JsValue> {
        super::convert::to_js(&self.hash.record(name))
    }

    /// Samples read so far.
    #[wasm_bindgen(getter)]
    #[must_use]
    pub fn samples(&self) -> usize {
        self.inner
            .as_ref()
            .map_or(0, crate::input::table::TableReader::samples)
    }

    /// Lines read so far.
    #[wasm_bindgen(getter)]
    #[must_use]
    pub fn lines(&self) -> usize {
        self.inner
            .as_ref()
            .map_or(0, crate::input::table::TableReader::lines)
    }

    /// The end of the file: the parsed table (as `parseTable` returns it).
    ///
    /// # Errors
    /// The parser's refusal with its `kind`, or a second `finish`.
    #[wasm_bindgen(unchecked_return_type = "ParsedTable")]
    pub fn finish(&mut self) -> Result<Object, JsValue> {
        let r = self
            .inner
            .take()
            .ok_or_else(|| js_error("this TableReader has finished already", "finished", None))?;
        table_result(&r.finish().map_err(|e| table_error(&e))?)
    }

    /// The end of the file, its samples kept in wasm memory: `{ store, count, …parseTable's
    /// fields but its per-sample columns }`. The `SampleStore` goes to `calibrate` as a step;
    /// its `column()` gives copies. No column is copied out to JS.
    ///
    /// # Errors
    /// As `finish`.
    #[wasm_bindgen(js_name = finishStore, unchecked_return_type = "StoredTable")]
    pub fn finish_store(&mut self) -> Result<Object, JsValue> {
        let r = self
            .inner
            .take()
            .ok_or_else(|| js_error("this TableReader has finished already", "finished", None))?;
        store::finish_into_store(r.finish_vectors())
    }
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
    #[wasm_bindgen(unchecked_param_type = "SerialOptions | undefined")] options_js: JsValue,
    first_line_number: Option<u32>,
) -> Result<Object, JsValue> {
    let opts: SerialOptions = options(options_js, "parseSerial options")?;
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
    let or_nan =
        |v: &[Option<f64>]| -> Vec<f64> { v.iter().map(|t| t.unwrap_or(f64::NAN)).collect() };
    set(&obj, "t", &f64_array(&or_nan(&out.t)))?;
    set(
        &obj,
        "temperatureC",
        &f64_array(&or_nan(&out.temperature_c)),
    )?;
    Ok(obj)
}
