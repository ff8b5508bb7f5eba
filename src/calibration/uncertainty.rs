//! GUM uncertainty statements of each step's section: the degrees of freedom, the coverage
//! factor from Student's t, the expanded uncertainty `U = k·u` and the budget of sources.
//!
//! `std_err` in each section stays the standard uncertainty `u` (k = 1): the fit's Type A part
//! and, where they are known, the Type B parts the budget lists, added in quadrature.

use serde::{Deserialize, Serialize};
use statrs::distribution::{ContinuousCDF, StudentsT};

use crate::error::FitError;

/// How a budget entry's values are distributed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Distribution {
    /// Normal, the source's standard uncertainty given as such (Type B).
    Normal,
    /// Student's t with the section's `dof` (the fit's Type A evaluation).
    StudentT,
}

/// How much one parameter moves per unit of a budget entry's source.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Sensitivity {
    /// The parameter's name (`alpha_deg`, `kx`, `ox_nt`, `theta_deg`, …).
    pub parameter: String,
    /// ∂parameter/∂source, in the parameter's unit per the entry's `unit`: the parameter's
    /// standard uncertainty from this source is |coefficient|·u.
    pub coefficient: f64,
}

/// One source of uncertainty of a step's parameters.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BudgetEntry {
    /// What the source is, in words ("fit (Type A)", "reference field", "base levelness", …).
    pub source: String,
    /// The source's standard uncertainty, in `unit`.
    pub u: f64,
    /// The unit of `u` ("nT", "deg", "degC").
    pub unit: String,
    /// How the source's values are distributed.
    pub distribution: Distribution,
    /// The parameters it moves (those with a zero coefficient left out).
    pub sensitivity: Vec<Sensitivity>,
    /// Whether its contributions are in the section's `std_err` (and so in `expanded`).
    pub in_std_err: bool,
    /// What the entry means, where its name does not say it all.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub note: Option<String>,
}

/// The uncertainty statement of a step: `E` is the shape of its `std_err`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Uncertainty<E> {
    /// Degrees of freedom of the fit, ν = N − p: the samples fitted less the parameters,
    /// the level counted (the coverage factor takes ν for the combined uncertainty too, the
    /// conservative choice: Welch–Satterthwaite gives more where Type B sources add).
    pub dof: usize,
    /// k, the two-sided quantile of Student's t for `dof` at `coverage_probability`.
    pub coverage_factor: f64,
    /// The probability the expanded interval is to hold the true value (0.95).
    pub coverage_probability: f64,
    /// U = k·u of each parameter, the shape of `std_err`.
    pub expanded: E,
    /// The sources of the uncertainty.
    pub budget: Vec<BudgetEntry>,
}

/// The coverage factor k for `dof` degrees of freedom at probability `p` (two-sided).
///
/// # Errors
/// [`FitError::BadOption`] when `p` is not within (0, 1) or there are no degrees of freedom.
pub fn coverage_factor(dof: usize, p: f64) -> Result<f64, FitError> {
    if !(p > 0.0 && p < 1.0) {
        return Err(FitError::BadOption(format!(
            "the coverage probability must lie between 0 and 1 (0.95 for 95 %), got {p}"
        )));
    }
    if dof == 0 {
        return Err(FitError::BadOption(
            "no degrees of freedom are left for an uncertainty: the fit has as many parameters as samples"
                .into(),
        ));
    }
    let t = StudentsT::new(0.0, 1.0, dof as f64).map_err(|e| {
        FitError::BadOption(format!("Student's t for {dof} degrees of freedom: {e}"))
    })?;
    Ok(t.inverse_cdf(0.5 + p / 2.0))
}

/// Refuse a levelness that is not a finite, non-negative angle.
///
/// # Errors
/// [`FitError::BadOption`] naming the value.
pub fn check_level_u_deg(level_u_deg: Option<f64>) -> Result<(), FitError> {
    match level_u_deg {
        Some(u) if !(u.is_finite() && u >= 0.0) => Err(FitError::BadOption(format!(
            "levelU_deg (the base's levelness) must be a standard uncertainty in degrees, 0 or more, got {u}"
        ))),
        _ => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coverage_factors_are_students_t() {
        // Tables of Student's t, two-sided 95 %.
        assert!((coverage_factor(1, 0.95).unwrap() - 12.706).abs() < 1e-3);
        assert!((coverage_factor(11, 0.95).unwrap() - 2.201).abs() < 1e-3);
        assert!((coverage_factor(17, 0.95).unwrap() - 2.110).abs() < 1e-3);
        assert!((coverage_factor(1_000_000, 0.95).unwrap() - 1.960).abs() < 1e-3);
        assert_eq!(
            coverage_factor(0, 0.95).unwrap_err().to_string(),
            "invalid option: no degrees of freedom are left for an uncertainty: the fit has as many parameters as samples"
        );
        assert!(coverage_factor(5, 1.0).is_err());
        assert!(check_level_u_deg(Some(-1.0)).is_err() && check_level_u_deg(None).is_ok());
    }
}
