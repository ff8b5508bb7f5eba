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
//! The core is plain Rust (no I/O, no wasm); `src/wasm.rs` and `src/bin/fluxcal.rs` are thin shells.

pub mod chart;
mod columns;
pub mod deviation;
pub mod document;
pub(crate) mod ellipsoid;
pub mod error;
pub mod fit;
pub mod geomag;
pub mod geometry;
pub mod lm;
pub mod options;
pub mod orthogonality;
pub mod paper;
pub mod paper_cg;
pub mod parallel;
pub mod pipeline;
pub mod reference;
pub mod robust;
pub mod sensor;
pub mod serial;
pub mod simulate;
pub mod solver;
pub mod stats;
pub mod table;
pub mod thermal;
pub mod tilt;
pub(crate) mod tilt_closed_form;
pub mod units;
#[cfg(feature = "wasm")]
pub mod wasm;

pub use deviation::{
    deviation_card, heading_error, DeviationCard, DeviationOptions, HeadingError, MeasuredHeading,
};
pub use document::{CalibrationDocument, OrthogonalitySection, TiltSection, FORMAT};
pub use ellipsoid::{Ellipsoid, LiveOrthogonality, QuadraticMoments};
pub use error::{DocumentError, FitError};
pub use fit::{Correlation, FitReport, TraceStep};
pub use geomag::{field_at, GeomagError, ModelField, ModelUncertainty, Site};
pub use geometry::{azimuths_deg, directions_deg, largest_azimuth_gap_deg};
pub use lm::LmSettings;
pub use nalgebra::Vector3;
pub use orthogonality::{
    fit_orthogonality, leave_one_out, HeldOut, OrthogonalityFit, OrthogonalityModel,
    OrthogonalityModelKind, OrthogonalityOptions, OrthogonalitySeries, OrthogonalityStdErr,
};
pub use paper_cg::PaperCgOptions;
pub use pipeline::{
    calibrate, CalibrateError, CalibrateOptions, Calibration, CalibrationInput, Step, StepInput,
};
pub use robust::{Outlier, RobustOptions};
pub use simulate::{simulate, RunKind, SimulationOptions};
pub use solver::{Method, Termination};
pub use stats::Spread;
pub use tilt::{fit_tilt, TiltAngles, TiltFit, TiltOptions, TiltSeries, TiltStdErr};
pub use tilt_closed_form::{LiveTilt, LiveTiltEstimate};

/// Zip three component columns (nT) into vectors.
///
/// # Errors
/// [`FitError::BadOption`] when the columns differ in length.
pub fn vectors_from_columns(
    x: &[f64],
    y: &[f64],
    z: &[f64],
) -> Result<Vec<Vector3<f64>>, FitError> {
    check_column_lengths(x, y, z)?;
    Ok(x.iter()
        .zip(y)
        .zip(z)
        .map(|((x, y), z)| Vector3::new(*x, *y, *z))
        .collect())
}

/// Refuse component columns of different lengths.
pub(crate) fn check_column_lengths(x: &[f64], y: &[f64], z: &[f64]) -> Result<(), FitError> {
    if x.len() != y.len() || x.len() != z.len() {
        return Err(FitError::BadOption(format!(
            "the x, y and z columns differ in length ({}, {}, {})",
            x.len(),
            y.len(),
            z.len()
        )));
    }
    Ok(())
}

/// Split vectors into three component columns (nT).
#[must_use]
pub fn columns_from_vectors(b: &[Vector3<f64>]) -> [Vec<f64>; 3] {
    [
        b.iter().map(|v| v.x).collect(),
        b.iter().map(|v| v.y).collect(),
        b.iter().map(|v| v.z).collect(),
    ]
}
