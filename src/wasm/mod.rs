//! The JavaScript-facing API (wasm-bindgen). It translates between JS values and the core
//! and computes nothing itself: every number comes from the core functions it calls.
//!
//! - Options are the core's option structs, read straight from the JS object (their serde
//!   names are camelCase; a missing key takes its default, an unknown key is refused). The
//!   shell's own keys (`series`, `rejectedLines`) are taken out first.
//! - Bulk samples cross as `Float64Array`; results are plain objects: the `fluxcal/1`
//!   document's fields in camelCase (the one renaming, `convert::to_js`) plus chart
//!   series.
//! - Failures throw a JS `Error` whose message is the core's message, with `kind` (a stable
//!   machine-readable name) and, for the pipeline, `step` ("orthogonality" or "tilt").
//!
//! The functions and classes by group: `read` (`parseTable`, `TableReader`, `parseSerial`), `blob`
//! (`readTableFile`, `hashFile`: a File or Blob read by the wasm itself, web-sys),
//! `fit` (`fitOrthogonality`, `fitTilt`, `calibrate`, `leaveOneOut`, `parseReferenceSeries`),
//! `live` (`LiveFit`, `LiveTilt`), `document` (the calibration document's functions and
//! `directions`), `examples` (`geomagneticField`, `simulate`, `paperTables`), `capture`
//! (`SerialCapture`) and `store` (`SampleStore`). They share `convert` (errors, key renaming,
//! options, values on JS objects), `charts` (chart series and decimated charts) and `step` (a
//! step's samples); these three use no other child.

use wasm_bindgen::prelude::*;

mod blob;
mod capture;
mod charts;
mod convert;
mod document;
mod examples;
mod fit;
mod live;
mod read;
mod step;
mod store;
pub use blob::{hash_file, read_table_file};
pub use document::{
    apply_calibration, calibration_c_header, correction_matrix, directions, parse_calibration,
    serialize_calibration,
};
pub use examples::{geomagnetic_field, paper_tables, simulate};
pub use fit::{calibrate, fit_orthogonality, fit_tilt, leave_one_out, parse_reference_series};
pub use live::{LiveFitJs, LiveTiltJs};
pub use read::{parse_serial_js, parse_table_js, TableReaderJs};
pub use store::SampleStoreJs;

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
