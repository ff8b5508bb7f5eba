//! One model fitted to the kept samples: its start, the gains the attitudes leave undetermined, the
//! solver, the temperature terms, the standard errors and the warnings.

use nalgebra::Vector3;

use super::gains::{
    barely_determined, carried_by_gains, common_scale_gauge, fixed_gains_sentence, flat_axes,
    gains_to_fix, held_combinations_reason, undetermined_gains_reason,
};
use super::start::start_model;
use super::temperature::{
    corrected_magnitudes, fit_temperature_terms, kappa_axes, TemperatureMode,
};
use super::{OrthogonalityFit, OrthogonalityOptions};
use crate::error::{significant, FitError};
use crate::model::sensor::{
    MagnitudeModel, OrthoParam, OrthogonalityModel, OrthogonalityModelKind, OrthogonalityStdErr,
};
use crate::model::thermal::ThermalModel;
use crate::solve::fit::{
    check_fitted, correlation_warnings, reported_trace, run_method, CheckedValues, Correlation,
    FitReport, Problem, Solver, SpreadFit,
};
use crate::solve::projected::{near_null_directions, run_held};
use crate::solve::solver::SpreadModel;
use crate::solve::solver::{Level, LevelSeries, Method, ParamKind};
use crate::solve::stats::{Spread, SpreadSums};

/// The fit of the samples `left_out` does not mark (every one for `None`), with a moving
/// level when given. A mask is for the lm method (`series` and `dt` are then the whole
/// run's, indexed as the samples): the kept samples are fitted where they are, no copy.
pub(super) fn fit_all(
    samples: &[Vector3<f64>],
    left_out: Option<&[bool]>,
    checked: Option<CheckedValues>,
    series: Option<&LevelSeries>,
    dt: Option<&[f64]>,
    options: &OrthogonalityOptions,
) -> Result<OrthogonalityFit, FitError> {
    let reference = match options.reference_field_nt {
        Some(f) if !(f.is_finite() && f > 0.0) => return Err(FitError::BadReferenceField(f)),
        other => other,
    };
    if options.method == Method::PaperCg && options.model == OrthogonalityModelKind::Full {
        return Err(FitError::PaperCgNeedsAngles);
    }
    if options.method == Method::ClosedForm {
        return Err(FitError::BadOption(
            crate::solve::solver::CLOSED_FORM_TILT_ONLY.into(),
        ));
    }
    // The gains are absolute when the level is known: a reference field, or an absolute series.
    let absolute = reference.is_some() || series.is_some_and(|s| s.terms == 0);
    let model = MagnitudeModel::for_kind(options.model, absolute);
    let level = match (series, reference) {
        (Some(s), _) => Level::Series(s),
        (None, Some(f)) => Level::Fixed(f),
        (None, None) => Level::Free,
    };
    let n_params = model.n_params() + level.free_terms();
    // (with a mask, the values were checked before the robust rounds)
    let kept = check_fitted(
        samples,
        left_out,
        checked,
        options.model.describe(),
        n_params,
        options.max_component_nt,
    )?;
    // (the mean of the kept samples' reference readings: what the copy of them would give)
    let reference = reference.or_else(|| {
        series.filter(|s| s.terms == 0).map(|s| {
            let (sum, count) = s
                .known
                .iter()
                .enumerate()
                .filter(|&(i, _)| crate::solve::robust::is_kept(left_out, i))
                .fold((0.0, 0usize), |(sum, count), (_, k)| (sum + k, count + 1));
            sum / count.max(1) as f64
        })
    });
    let keep = |i: usize| crate::solve::robust::is_kept(left_out, i);
    // Coverage, parameter by parameter (below): which axes hardly vary.
    let flat = flat_axes(samples, left_out, options.min_axis_variation);
    let start_point = start_model(
        samples,
        left_out,
        options.model,
        reference,
        options.method,
        flat.flat[2],
    );
    let solver = Solver {
        method: options.method,
        lm: &options.lm,
        cg: &options.paper_cg,
        max_condition: options.max_condition,
    };
    // (the model's start and the kind of each free parameter)
    let setup = |model: &MagnitudeModel| -> (Vec<f64>, Vec<ParamKind>) {
        (
            model.params_of(&start_point),
            model.free.iter().map(|p| p.kind()).collect(),
        )
    };
    // Coverage, parameter by parameter: gains the attitudes do not determine are fixed at 1
    // (or the fit refused), never reported with a standard error the data cannot back. An
    // axis whose reading hardly varies cannot have its scale told from its offset and the
    // field's level (a turn about that axis, or the field kept in the plane across it).
    let mut model = model;
    let mut coverage_warning = None;
    let to_fix = gains_to_fix(&model, &flat);
    // (the gain a flat Z fixes as the common scale of the others, which are relative to it)
    let gauge = common_scale_gauge(&model, &flat);
    if !to_fix.is_empty() {
        let why = undetermined_gains_reason(&model, &to_fix, &flat);
        if !options.fix_undetermined_gains {
            return Err(FitError::UndeterminedGains { reason: why });
        }
        model = model.without(&to_fix);
        coverage_warning = Some(fixed_gains_sentence(&why));
    }
    let (start, mut kinds) = setup(&model);
    let problem = Problem {
        model: &model,
        samples,
        left_out,
        level,
        start: &start,
        kinds: &kinds,
    };
    let mut fit = run_method(&solver, &problem)?;
    // Then the combinations of the gains the attitudes leave undetermined (their common scale
    // on a turn about a tilted axis, or a gain the offsets and angles mimic): held at the
    // values at the nominal gains (1), and everything else fitted (`crate::solve::projected`), so that a
    // gain the samples do determine stays free. A combination of the angles and offsets (a
    // tilt of X toward Z acts as an offset of X when Z hardly changes) is not held: the
    // samples do determine it, with the large standard error reported (held, its parameters'
    // errors would no longer be honest). Not in the paper's CG, its reference mode.
    let mut directions = None;
    // (an information with a non-finite number holds nothing: the checks below refuse it)
    if options.method == Method::Lm && fit.information.iter().all(|v| v.is_finite()) {
        // (for two parameters the eigenvalue is 1 − |ρ|, half the inverse of their variance
        // inflation 1/(1 − ρ²): the same limit as the inflation's)
        let min_information = 0.5 / options.max_variance_inflation;
        let found = near_null_directions(&fit.information, min_information, |w| {
            carried_by_gains(&model, w)
        });
        if !found.near_null.is_empty() {
            if !options.fix_undetermined_gains {
                return Err(FitError::UndeterminedGains {
                    reason: held_combinations_reason(
                        &model,
                        &found.near_null,
                        samples,
                        left_out,
                        false,
                    ),
                });
            }
            let why = held_combinations_reason(&model, &found.near_null, samples, left_out, true);
            // (held at the nominal gains, 1: the fit without them held wanders along them)
            let nominal: Vec<f64> = model
                .free
                .iter()
                .zip(&fit.params)
                .map(|(p, &v)| if p.kind() == ParamKind::Gain { 1.0 } else { v })
                .collect();
            let origin = found.held_at(&fit.params, &nominal);
            fit = run_held(&solver, &problem, &found, &origin)?;
            coverage_warning = Some(match coverage_warning {
                Some(flat) => format!("{flat}; then {why}"),
                None => why,
            });
            directions = Some(found);
        }
    }
    // A parameter no combination of the others leaves room for, once the gains' are held (a
    // turn with no wobble at all: the angles cannot be told from the offsets), refuses the fit.
    let undetermined = |v: f64| v.is_nan() || v > options.max_parameter_inflation;
    let worst: Vec<&str> = model
        .free
        .iter()
        .zip(&fit.inflation)
        .filter(|&(_, &v)| undetermined(v))
        .map(|(p, _)| p.name())
        .collect();
    if !worst.is_empty() {
        return Err(FitError::UndeterminedParameters {
            names: worst.join(", "),
            inflation: fit
                .inflation
                .iter()
                .map(|&v| if v.is_nan() { f64::INFINITY } else { v })
                .fold(0.0, f64::max),
            limit: options.max_parameter_inflation,
        });
    }
    if let Some(barely) = barely_determined(&model, &fit, options) {
        coverage_warning = Some(match coverage_warning {
            Some(w) => format!("{w}; {barely}"),
            None => barely,
        });
    }
    // Temperature terms, when the samples have temperatures and the model is the full one:
    // started from the fit without them.
    let mut temperature = None;
    let mut names: Vec<&str> = model.free.iter().map(|p| p.name()).collect();
    if let (Some(dt), OrthogonalityModelKind::Full, TemperatureMode::Auto) =
        (dt, options.model, options.temperature)
    {
        let thermal = ThermalModel {
            base: model.clone(),
            dt,
            kappa_axes: kappa_axes(&model),
        };
        let (t_fit, terms) = fit_temperature_terms(
            &thermal,
            &fit,
            samples,
            left_out,
            level,
            &solver,
            directions.as_ref(),
        )?;
        fit = t_fit;
        kinds = thermal.kinds();
        names.extend(thermal.thermal_names());
        temperature = Some(terms);
    }
    let nb = model.n_params();
    let fitted = model.model_at(&fit.params[..nb]);
    // With a moving level the spreads are about it: |B| minus what is known of the level
    // before, the residual after.
    let known = |i: usize| series.map_or(0.0, |s| s.at(i, &[]));
    let moving = |i: usize| series.map_or(0.0, |s| s.at(i, &fit.level_terms));
    let before = match series {
        None => flat.norm,
        Some(_) => Spread::of_iter(
            samples
                .iter()
                .enumerate()
                .filter(|&(i, _)| keep(i))
                .map(|(i, s)| s.norm() - known(i)),
        ),
    };
    let after = if temperature.is_none() && series.is_none() {
        // The corrected |B| straight into the sums: no copy of 8 bytes a sample.
        let (inv, o) = (
            fitted.correction_matrix()?,
            Vector3::from(fitted.offsets_nt),
        );
        let [after] = SpreadSums::of_items_where(samples, keep, |s| [(inv * (s - o)).norm()]);
        after.spread()
    } else {
        let corrected = corrected_magnitudes(&fitted, temperature.as_ref(), samples, dt)?;
        Spread::of_iter(
            corrected
                .iter()
                .enumerate()
                .filter(|&(i, _)| keep(i))
                .map(|(i, m)| m - moving(i)),
        )
    };
    let frame = GainFrame { absolute, gauge };
    let mut warnings = fit_warnings(&fitted, &fit, &names, kept, n_params, frame, options);
    warnings.extend(coverage_warning);
    if after.std_nt > options.little_improvement_ratio * before.std_nt && before.std_nt > 0.0 {
        warnings.push(format!(
            "the correction improves |B| little (std {} -> {} nT); the spread may come from something the model lacks, or the field was not constant",
            significant(before.std_nt, 4),
            significant(after.std_nt, 4)
        ));
    }
    if options.model == OrthogonalityModelKind::Angles && options.compare_with_full {
        warnings.extend(full_model_comparison(
            samples,
            left_out,
            checked,
            series,
            after.std_nt,
            options,
        ));
    }
    Ok(OrthogonalityFit {
        model: fitted,
        temperature,
        std_err: std_err_of(&model.free, &fit.std_err),
        correlation: Correlation {
            parameters: names.iter().map(|s| (*s).to_string()).collect(),
            matrix: fit.correlation,
        },
        field_nt: fit.level,
        field_u_nt: None,
        outliers: Vec::new(),
        level_terms: fit.level_terms.clone(),
        residual_trend: None,
        model_choice: None,
        sample_levels_nt: None,
        report: FitReport {
            method: options.method,
            samples: kept,
            iterations: fit.iterations,
            termination: fit.termination,
            before,
            after,
            condition_number: fit.condition,
            warnings,
            trace: reported_trace(&fit.trace, &kinds),
        },
    })
}

/// The solver's standard errors (internal units) in reported units, by parameter.
pub(super) fn std_err_of(free: &[OrthoParam], std_err: &[f64]) -> OrthogonalityStdErr {
    let mut out = OrthogonalityStdErr::default();
    for (p, e) in free.iter().zip(std_err) {
        let e = e * p.kind().to_reported();
        match *p {
            OrthoParam::Alpha => out.alpha_deg = e,
            OrthoParam::Beta => out.beta_deg = e,
            OrthoParam::Gamma => out.gamma_deg = e,
            OrthoParam::Gain(i) => out.gains[i] = e,
            OrthoParam::Offset(i) => out.offsets_nt[i] = e,
        }
    }
    out
}

/// Doubts about a fitted model: the solver's stop, implausible angles and gains, correlated
/// parameters, too few samples.
pub(super) fn fit_warnings(
    fitted: &OrthogonalityModel,
    fit: &SpreadFit,
    names: &[&str],
    samples: usize,
    n_params: usize,
    frame: GainFrame,
    options: &OrthogonalityOptions,
) -> Vec<String> {
    let mut warnings = Vec::new();
    if !fit.termination.was_successful() {
        warnings.push(format!(
            "the {} solver {}; the result may not be the minimum",
            options.method.name(),
            fit.termination
        ));
    }
    for (name, value) in [
        ("alpha", fitted.alpha_deg),
        ("beta", fitted.beta_deg),
        ("gamma", fitted.gamma_deg),
    ] {
        if value.abs() > options.max_plausible_angle_deg {
            warnings.push(format!(
                "{name} = {value:.3} deg is larger than a fluxgate's usual non-orthogonality (< {} deg); check the axis assignment and each axis's sign",
                options.max_plausible_angle_deg
            ));
        }
    }
    warnings.extend(gain_advice(
        &fitted.gains,
        frame,
        options.max_gain_deviation,
    ));
    warnings.extend(correlation_warnings(
        names,
        &fit.correlation,
        options.max_correlation,
    ));
    if samples < options.min_samples_per_parameter * n_params {
        warnings.push(format!(
            "only {samples} samples for {n_params} parameters; the standard errors are rough"
        ));
    }
    warnings
}

/// For the angles model: a warning when the full model brings |B| far lower.
pub(super) fn full_model_comparison(
    samples: &[Vector3<f64>],
    left_out: Option<&[bool]>,
    checked: Option<CheckedValues>,
    series: Option<&LevelSeries>,
    angles_std_nt: f64,
    options: &OrthogonalityOptions,
) -> Option<String> {
    let full_options = OrthogonalityOptions {
        model: OrthogonalityModelKind::Full,
        method: Method::Lm,
        compare_with_full: false,
        ..options.clone()
    };
    // The full model fitted to the same samples as the angles model (the kept ones of a robust
    // round, through its mask), about the same level (a reference series' or a drift's), without
    // rounds of its own: the two fits' after spreads are then alike on every path. (No
    // temperature terms: the angles model has none.)
    let full = fit_all(samples, left_out, checked, series, None, &full_options).ok()?;
    (full.report.after.std_nt < options.full_model_better_ratio * angles_std_nt).then(|| {
        format!(
            "the full model (gains and offsets) brings |B| std to {} nT against {} nT here: the angles model is absorbing offsets or gains it does not model",
            significant(full.report.after.std_nt, 4),
            significant(angles_std_nt, 4)
        )
    })
}

/// What the fitted gains are relative to.
#[derive(Clone, Copy, Debug)]
pub(super) struct GainFrame {
    /// Absolute gains (a reference field or an absolute series), else relative to Z's.
    pub(super) absolute: bool,
    /// The gain a flat Z fixed as the common scale of the others (0, 1 = kx, ky), if any.
    pub(super) gauge: Option<usize>,
}

/// What a gain far from 1 says, in the model's terms. Without a reference field the gains are
/// relative to Z's (kz = 1): units and the reference cannot change a ratio, so a gain far from
/// 1 is that axis's sensitivity against Z's (a range setting, another kind of sensor). With a
/// reference the gains are absolute: all three off alike is the units or the reference field;
/// one off alone is again that axis's sensitivity.
pub(super) fn gain_advice(gains: &[f64; 3], frame: GainFrame, max_deviation: f64) -> Vec<String> {
    let GainFrame { absolute, gauge } = frame;
    let far = |g: f64| (g - 1.0).abs() > max_deviation;
    let axes = ["X", "Y", "Z"];
    let names = ["kx", "ky", "kz"];
    let differs = |g: f64| {
        let percent = 100.0 * (g - 1.0).abs();
        format!("{percent:.0} % {}", if g > 1.0 { "more" } else { "less" })
    };
    if absolute
        && gauge.is_none()
        && gains.iter().all(|&g| far(g))
        && gains.iter().all(|&g| (g > 1.0) == (gains[0] > 1.0))
    {
        let mean = gains.iter().sum::<f64>() / 3.0;
        return vec![format!(
            "all three gains are far from 1 (kx {:.4}, ky {:.4}, kz {:.4}): the sensor reads {} than the reference field on every axis; check the reference field and the units",
            gains[0],
            gains[1],
            gains[2],
            differs(mean)
        )];
    }
    (0..3)
        .filter(|&i| far(gains[i]) && (absolute || i < 2) && Some(i) != gauge)
        .map(|i| {
            let against = match gauge {
                // a level turn: the other gains are relative to the one fixed as their scale
                Some(g) if i < 2 => format!(
                    "than {} for the same field ({} is fixed at 1 as the common scale of X and Y)",
                    axes[g], names[g]
                ),
                _ if absolute => "than the reference field implies".to_string(),
                _ => "than Z for the same field (the gains are relative to Z's, kz = 1)".to_string(),
            };
            format!(
                "gain {} = {:.4} is far from 1: the {} axis reads {} {against}; a different range setting or another kind of sensor on that axis?",
                names[i],
                gains[i],
                axes[i],
                differs(gains[i])
            )
        })
        .collect()
}
