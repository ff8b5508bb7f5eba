//! The gains the attitudes do not determine (a flat axis), and those the other parameters mimic.

use nalgebra::Vector3;

use super::OrthogonalityOptions;
use crate::model::sensor::{MagnitudeModel, OrthoParam};
use crate::solve::fit::SpreadFit;
use crate::solve::projected::NearNullDirection;
use crate::solve::stats::{Spread, SpreadSums};

/// The axes (0, 1, 2 = X, Y, Z) whose raw readings vary by less than `min_variation` of the
/// mean |B|, with the variation of each axis.
pub(super) fn flat_axes(
    samples: &[Vector3<f64>],
    left_out: Option<&[bool]>,
    min_variation: f64,
) -> FlatAxes {
    // One pass (the passes over 10⁶ samples are bound by memory): each axis and |B1|.
    let keep = |i: usize| crate::solve::robust::is_kept(left_out, i);
    let sums = SpreadSums::of_items_where(samples, keep, |s| [s.x, s.y, s.z, s.norm()]);
    let [x, y, z, norm] = sums.map(SpreadSums::mean_and_spread);
    let field = norm.0;
    let variation = [x, y, z].map(|(_, s)| s.std_nt / field.max(f64::MIN_POSITIVE));
    FlatAxes {
        flat: variation.map(|v| v.is_nan() || v < min_variation),
        variation,
        norm: norm.1,
    }
}

/// What [`flat_axes`] finds.
pub(super) struct FlatAxes {
    /// The axes whose readings vary by less than the minimum variation.
    pub(super) flat: [bool; 3],
    /// Each axis's standard deviation over the mean |B1|.
    pub(super) variation: [f64; 3],
    /// The spread of the raw |B1|, nT.
    pub(super) norm: Spread,
}

/// The free gains a flat axis leaves undetermined, and no more: a flat axis's own gain; and
/// when Z (the reference of the gains) is flat, one more, the *common scale* of the other free
/// gains. A level turn about Z leaves only that scale undetermined (|B| is the same for every
/// sample whatever it is), while the turn's ellipse determines their ratio (ky/kx): one gain of
/// the pair is fixed at 1 (the gauge) and the others are fitted relative to it.
pub(super) fn gains_to_fix(model: &MagnitudeModel, flat: &FlatAxes) -> Vec<OrthoParam> {
    let free = |i: usize| model.free.contains(&OrthoParam::Gain(i));
    let mut fix: Vec<OrthoParam> = (0..3)
        .filter(|&i| flat.flat[i] && free(i))
        .map(OrthoParam::Gain)
        .collect();
    if let Some(gauge) = common_scale_gauge(model, flat) {
        fix.push(OrthoParam::Gain(gauge));
    }
    fix.sort_by_key(|p| match p {
        OrthoParam::Gain(i) => *i,
        _ => 3,
    });
    fix
}

/// With a flat Z, the gain fixed to set the common scale of the free gains of the varying axes
/// (X's, else Y's); the other is fitted relative to it.
pub(super) fn common_scale_gauge(model: &MagnitudeModel, flat: &FlatAxes) -> Option<usize> {
    if !flat.flat[2] {
        return None;
    }
    (0..2).find(|&i| !flat.flat[i] && model.free.contains(&OrthoParam::Gain(i)))
}

pub(super) fn names_of(params: &[OrthoParam]) -> String {
    params
        .iter()
        .map(|p| p.name())
        .collect::<Vec<_>>()
        .join(", ")
}

/// Why `to_fix` ([`gains_to_fix`]) is fixed, naming the combination the attitudes leave
/// undetermined.
pub(super) fn undetermined_gains_reason(
    model: &MagnitudeModel,
    to_fix: &[OrthoParam],
    flat: &FlatAxes,
) -> String {
    let varied = |j: usize| {
        format!(
            "{} varied by only {:.1} % of |B|",
            ["X", "Y", "Z"][j],
            100.0 * flat.variation[j]
        )
    };
    let mut parts = Vec::new();
    let own: Vec<usize> = (0..3)
        .filter(|&j| flat.flat[j] && to_fix.contains(&OrthoParam::Gain(j)))
        .collect();
    if !own.is_empty() {
        let gains: Vec<OrthoParam> = own.iter().map(|&j| OrthoParam::Gain(j)).collect();
        let axes: Vec<String> = own.iter().map(|&j| varied(j)).collect();
        parts.push(format!(
            "the gain{} {}: the sensor's {} (a turn about that axis, or the field kept in the plane across it), so {} scale cannot be told from {} offset and the field's level",
            if own.len() > 1 { "s" } else { "" },
            names_of(&gains),
            axes.join(" and "),
            if own.len() > 1 { "their" } else { "its" },
            if own.len() > 1 { "their" } else { "its" },
        ));
    }
    if let Some(gauge) = common_scale_gauge(model, flat) {
        let shared: Vec<OrthoParam> = (0..2)
            .filter(|&i| !flat.flat[i] && model.free.contains(&OrthoParam::Gain(i)))
            .map(OrthoParam::Gain)
            .collect();
        let others: Vec<OrthoParam> = shared
            .iter()
            .copied()
            .filter(|p| *p != OrthoParam::Gain(gauge))
            .collect();
        let fixed = OrthoParam::Gain(gauge).name();
        parts.push(if others.is_empty() {
            format!(
                "the gain {fixed}: the field's vertical component hardly changed (the sensor's {}: a turn about Z), so the scale against Z cannot be told from Z's offset and the field's level",
                varied(2)
            )
        } else {
            format!(
                "the common scale of {}: the field's vertical component hardly changed (the sensor's {}: a turn about Z), so their scale against Z cannot be told from Z's offset and the field's level; {fixed} is fixed at 1 and {} fitted relative to it (the turn determines {})",
                names_of(&shared).replace(", ", " and "),
                varied(2),
                names_of(&others),
                others
                    .iter()
                    .map(|p| format!("{}/{fixed}", p.name()))
                    .collect::<Vec<_>>()
                    .join(", "),
            )
        });
    }
    format!("the attitudes do not determine {}", parts.join("; nor "))
}

pub(super) fn fixed_gains_sentence(why: &str) -> String {
    format!(
        "{why}; the gains named are fixed at 1 (standard error 0 = fixed). Turn the sensor so that every axis also points along the field (upside down too), and fit again"
    )
}

/// A near-null combination is held when the gains carry at least this share of its squared
/// weights (in the scaled parameters).
const HELD_GAIN_SHARE: f64 = 0.5;

/// Whether the combination `weights` (of `model.free`, scaled) is carried by the gains.
pub(super) fn carried_by_gains(model: &MagnitudeModel, weights: &[f64]) -> bool {
    let gains: f64 = model
        .free
        .iter()
        .zip(weights)
        .filter(|(p, _)| matches!(p, OrthoParam::Gain(_)))
        .map(|(_, w)| w * w)
        .sum();
    let all: f64 = weights.iter().map(|w| w * w).sum();
    gains >= HELD_GAIN_SHARE * all && all > 0.0
}

/// A combination's parameters are named when their weight is at least this share of its
/// largest (in the scaled parameters).
const NAMED_WEIGHT: f64 = 0.3;

/// Why the near-null combinations ([`crate::solve::projected`]) are held (`held`), or why the
/// fit is refused (not `held`: `fixUndeterminedGains` off), naming each one's main parameters
/// and the directions the attitudes least covered.
pub(super) fn held_combinations_reason(
    model: &MagnitudeModel,
    near_null: &[NearNullDirection],
    samples: &[Vector3<f64>],
    left_out: Option<&[bool]>,
    held: bool,
) -> String {
    let (axis, rms_deg) = match left_out {
        Some(m) => {
            crate::model::geometry::weakest_direction(&crate::solve::robust::kept(samples, m))
        }
        None => crate::model::geometry::weakest_direction(samples),
    };
    let combinations: Vec<String> = near_null
        .iter()
        .map(|d| {
            let names: Vec<&str> = d
                .main_parameters(NAMED_WEIGHT)
                .into_iter()
                .map(|k| model.free[k].name())
                .collect();
            match names.as_slice() {
                [one] => format!("{one} alone"),
                [rest @ .., last] => format!("{} with {last}", rest.join(", ")),
                [] => "none".to_string(),
            }
        })
        .collect();
    let n = combinations.len();
    let what = if n == 1 {
        "one combination".to_string()
    } else {
        format!("{n} combinations")
    };
    let covered = format!(
        "the directions least covered are near the sensor's {} axis, {rms_deg:.1} deg RMS from the plane across it",
        crate::model::geometry::describe_axis(&axis),
    );
    let list = combinations.join("; ");
    if held {
        format!(
            "the attitudes do not determine {what} of the gains ({list}): the samples change |B| alike along {}, so {} held at {} for gains of 1 and everything else fitted, with standard errors for what the samples do determine ({covered}; turning the sensor through more directions would separate them)",
            if n == 1 { "it" } else { "each" },
            if n == 1 { "it is" } else { "they are" },
            if n == 1 { "its value" } else { "their values" },
        )
    } else {
        format!("the attitudes do not determine {what} of the gains ({list}): the samples change |B| alike along {} ({covered})", if n == 1 { "it" } else { "each" })
    }
}

/// The sentence naming the parameters the attitudes barely determine, if any.
pub(super) fn barely_determined(
    model: &MagnitudeModel,
    fit: &SpreadFit,
    options: &OrthogonalityOptions,
) -> Option<String> {
    let barely: Vec<String> = model
        .free
        .iter()
        .zip(&fit.inflation)
        .filter(|(_, &v)| v.is_nan() || v > options.max_variance_inflation)
        .map(|(p, v)| format!("{} ({v:.0}×)", p.name()))
        .collect();
    let subject = match barely.len() {
        0 => return None,
        1 => format!("{} is", barely[0]),
        _ => format!("{} are", barely.join(", ")),
    };
    Some(format!(
        "{subject} barely determined by these attitudes (variance inflated by correlation with the other parameters): the standard errors are large, and turning the sensor through more directions would tighten them"
    ))
}
