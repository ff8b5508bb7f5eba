//! Temperature terms of the full model: fitted from the fit without them, and |B| corrected with
//! them.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::error::FitError;
use crate::model::sensor::{MagnitudeModel, OrthoParam, OrthogonalityModel};
use crate::model::thermal::{TemperatureTerms, ThermalModel};
use crate::solve::fit::{run_method, Problem, Solver, SpreadFit};
use crate::solve::projected::{run_held, Directions};
use crate::solve::solver::Level;
use crate::solve::solver::SpreadModel;

/// How many κ the temperature terms fit: one per free gain when they are kx, ky[, kz].
pub(super) fn kappa_axes(model: &MagnitudeModel) -> usize {
    let free_gains: Vec<usize> = model
        .free
        .iter()
        .filter_map(|p| match p {
            OrthoParam::Gain(i) => Some(*i),
            _ => None,
        })
        .collect();
    if free_gains.iter().enumerate().all(|(k, &i)| k == i) {
        free_gains.len()
    } else {
        0
    }
}

/// The fit with temperature terms, started from the fit without them; the terms read from it
/// (`t0_c` is set by the session: `dt` is T − T0 already).
pub(super) fn fit_temperature_terms(
    thermal: &ThermalModel<'_>,
    without: &SpreadFit,
    samples: &[Vector3<f64>],
    left_out: Option<&[bool]>,
    level: Level<'_>,
    solver: &Solver<'_>,
    held: Option<&Directions>,
) -> Result<(SpreadFit, TemperatureTerms), FitError> {
    let kappa_axes = thermal.kappa_axes;
    let mut start = without.params.clone();
    start.extend(std::iter::repeat_n(0.0, 3 + kappa_axes));
    let kinds = thermal.kinds();
    let problem = Problem {
        model: thermal,
        samples,
        left_out,
        level,
        start: &start,
        kinds: &kinds,
    };
    // (the combinations the fit without the terms held stay held; the terms are free)
    let fit = match held {
        Some(d) => run_held(solver, &problem, &d.with_more_free(3 + kappa_axes), &start)?,
        None => run_method(solver, &problem)?,
    };
    let nb = thermal.base.n_params();
    let mut terms = TemperatureTerms::default();
    for j in 0..3 {
        terms.omega_nt_per_c[j] = fit.params[nb + j];
        terms.std_err.omega_nt_per_c[j] = fit.std_err[nb + j];
    }
    for j in 0..kappa_axes {
        terms.kappa_per_c[j] = fit.params[nb + 3 + j];
        terms.std_err.kappa_per_c[j] = fit.std_err[nb + 3 + j];
    }
    Ok((fit, terms))
}

/// |B| of every sample after the correction (with its temperature terms when there are).
pub(super) fn corrected_magnitudes(
    model: &OrthogonalityModel,
    temperature: Option<&TemperatureTerms>,
    samples: &[Vector3<f64>],
    dt: Option<&[f64]>,
) -> Result<Vec<f64>, FitError> {
    match (temperature, dt) {
        (Some(t), Some(dt)) => samples
            .iter()
            .zip(dt)
            .map(|(s, d)| Ok(t.correct(model, s, t.t0_c + d)?.norm()))
            .collect(),
        _ => {
            let inv = model.correction_matrix()?;
            let o = Vector3::from(model.offsets_nt);
            Ok(samples.iter().map(|s| (inv * (s - o)).norm()).collect())
        }
    }
}

/// Whether the full model gets temperature terms.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum TemperatureMode {
    /// When the samples have temperatures (a temperature column) and the model is the full one.
    #[default]
    Auto,
    /// Never.
    Off,
}

impl std::str::FromStr for TemperatureMode {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.to_ascii_lowercase().as_str() {
            "auto" | "on" => Ok(Self::Auto),
            "off" => Ok(Self::Off),
            other => Err(format!(
                "unknown temperature mode \"{other}\"; use auto or off"
            )),
        }
    }
}
