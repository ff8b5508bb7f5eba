//! **The pipeline and its outputs**: from a session's samples to the calibration document.
//!
//! The one pipeline every shell calls ([`pipeline`]: orthogonality fit → its model applied to
//! the turn → tilt fit → document), the document itself with apply and the C header
//! ([`document`]), corrected samples as IAGA-2002 ([`export`]), the compass after both corrections: heading error and deviation card
//! ([`deviation`]), and what the page's charts draw of a fit ([`chart`]); the GUM uncertainty
//! statements ([`uncertainty`]), the certificate's sections ([`certificate`]) and their filling
//! from a session ([`certify`]).
//!
//! May use every layer below: the base, [`crate::input`], [`crate::solve`], [`crate::model`],
//! [`crate::earth`]. A new export or a new section of the document goes here; the shells
//! (`src/wasm/` with the `wasm` feature, `src/bin/fluxcal/`) only translate it.

pub mod certificate;
pub mod certify;
pub mod chart;
pub mod deviation;
pub mod document;
pub mod export;
pub mod json;
pub mod pipeline;
pub mod uncertainty;
