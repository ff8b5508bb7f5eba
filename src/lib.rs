//! # fluxcal
//!
//! Calibration of triaxial fluxgate magnetometers: the orthogonality (non-orthogonal
//! axes) correction, then the horizontal (tilt) correction, after Yan, Xiao & Zhang,
//! *Horizontal Calibration to Triaxial Fluxgate Magnetometer* (2005).
//!
//! ## Conventions
//! Fields are nT, angles are degrees in every interface (and say so: `alpha_deg`, `std_nt`).
//!
//! **Orthogonality.** Z is the reference axis. In the ideal orthogonal frame the sensor's
//! axes are `e_z = (0, 0, 1)`, `e_x = (cos α, 0, −sin α)` and
//! `e_y = (sin γ, √(1 − sin²β − sin²γ), sin β)`; `A` has rows e_x, e_y, e_z. The sensor
//! reads `B1 = K·A·B + o` (`K = diag(kx, ky, kz)`, offsets `o` in nT) and the correction
//! is `B = A⁻¹·K⁻¹·(B1 − o)`.
//! - *angles* model (the paper's): `K = I`, `o = 0`; objective the variance of |B| over
//!   samples at arbitrary attitudes in a constant field.
//! - *full* model: gains and offsets too. Without a reference field `kz = 1` (gains are
//!   relative to Z); with a reference total field F all three gains are fitted so that |B| = F.
//!
//! **Tilt.** The paper's eq. (1): `B1 = A0·B0`, θ between OX1 and OX0, φ between OY1 and OY0,
//! ```text
//!      | cos θ          0      −sin θ       |
//! A0 = | −sin φ sin θ   cos φ  −sin φ cos θ |
//!      | cos φ sin θ    sin φ   cos φ cos θ |
//! ```
//! corrected by eq. (2), `B = A0ᵀ·B1`; objective eq. (3), the variance of the corrected Bz
//! over one turn about Z on a level base, of data already through the orthogonality correction.
//!
//! **In the field** ([`pipeline::calibrate`]): robust fitting leaves glitches out
//! ([`robust`]); the level of |B| may move in time, `c_i = F_ref(t_i)` (a scalar reference
//! series) or a polynomial drift (`solver::LevelSeries`); the full model may have temperature
//! terms, `o(T) = o0 + ω(T − T0)`, `k(T) = k0(1 + κ(T − T0))` ([`thermal`]); gains the
//! attitudes do not determine are fixed and said so; the site is checked against WMM2025
//! ([`geomag`]); a turn with reference headings gives a deviation card ([`deviation`]).
//!
//! ## Example
//! ```
//! use fluxcal::{fit_orthogonality, fit_tilt, paper, OrthogonalityOptions, TiltOptions};
//!
//! let ortho = fit_orthogonality(&paper::table1(), &OrthogonalityOptions::default()).unwrap();
//! assert!((ortho.model.alpha_deg - 0.5974).abs() < 1e-3);
//! let tilt = fit_tilt(
//!     &paper::table2(),
//!     &TiltOptions { orthogonality: Some(ortho.model), ..TiltOptions::default() },
//! )
//! .unwrap();
//! assert!(tilt.report.after.ptp_nt < 4.0);
//! ```
//!
//! ## The layers
//! Each folder is a layer; a layer uses only those listed before it (`tests/layers.rs` holds
//! the crate to that). Data flows one way: bytes → samples → orthogonality fit → corrected
//! samples → tilt fit → calibration document → charts and exports.
//!
//! | layer | what it is |
//! |---|---|
//! | the base: [`error`], [`options`], [`parallel`] | refusals, options by name, passes in blocks and parts |
//! | [`input`] | reading bytes: tables, serial streams, column names, units |
//! | [`solve`] | solving and statistics: LM, the paper's CG, robust refits, spreads |
//! | [`model`] | the sensor's models and their fits: orthogonality, tilt, temperature |
//! | [`paper`], [`simulate`](mod@simulate) | the paper's data, and seeded sessions from a known sensor |
//! | [`earth`] | the Earth's field and references: WMM2025, reference series |
//! | [`calibration`] | the pipeline and its outputs: document, deviation card, charts |
//! | shells: `src/wasm/` (feature `wasm`), `src/bin/fluxcal/` | translate, compute nothing |
//!
//! The core is plain Rust (no I/O, no wasm); the shells are thin. The modules keep their
//! older paths too (`fluxcal::table`, `fluxcal::pipeline`, …), re-exported below.

// The base: what every layer may use.
pub mod error;
pub mod options;
pub mod parallel;

pub mod input;

pub mod solve;

pub mod model;

pub mod paper;
pub mod simulate;

pub mod earth;

pub mod calibration;

#[cfg(feature = "wasm")]
pub mod wasm;

// Every module at its older path (`fluxcal::table`, `fluxcal::orthogonality`, …).
#[doc(no_inline)]
pub use calibration::{certificate, chart, deviation, document, export, pipeline, uncertainty};
#[doc(no_inline)]
pub use earth::{geomag, reference};
#[doc(no_inline)]
pub use input::{serial, table, units};
#[doc(no_inline)]
pub use model::{geometry, orthogonality, sensor, thermal, tilt};
#[doc(no_inline)]
pub use solve::{fit, lm, paper_cg, robust, solver, stats};

// The core API.
pub use calibration::deviation::{
    deviation_card, heading_error, DeviationCard, DeviationOptions, HeadingError, MeasuredHeading,
};
pub use calibration::document::{CalibrationDocument, OrthogonalitySection, TiltSection, FORMAT};
pub use calibration::pipeline::{
    calibrate, CalibrateError, CalibrateOptions, Calibration, CalibrationInput, Step, StepInput,
};
pub use earth::geomag::{field_at, GeomagError, ModelField, ModelUncertainty, Site};
pub use error::{DocumentError, FitError};
pub use input::vectors::{columns_from_vectors, vectors_from_columns};
pub use model::ellipsoid::{Ellipsoid, LiveOrthogonality, QuadraticMoments};
pub use model::geometry::{azimuths_deg, directions_deg, largest_azimuth_gap_deg};
pub use model::orthogonality::{
    fit_orthogonality, leave_one_out, HeldOut, OrthogonalityFit, OrthogonalityModel,
    OrthogonalityModelKind, OrthogonalityOptions, OrthogonalitySeries, OrthogonalityStdErr,
};
pub use model::tilt::{fit_tilt, TiltAngles, TiltFit, TiltOptions, TiltSeries, TiltStdErr};
pub use model::tilt_closed_form::{LiveTilt, LiveTiltEstimate};
pub use nalgebra::Vector3;
pub use simulate::{simulate, RunKind, SimulationOptions};
pub use solve::fit::{Correlation, FitReport, TraceStep};
pub use solve::lm::LmSettings;
pub use solve::paper_cg::PaperCgOptions;
pub use solve::robust::{Outlier, RobustOptions};
pub use solve::solver::{Method, Termination};
pub use solve::stats::Spread;
