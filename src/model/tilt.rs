//! The horizontal (tilt) correction: the paper's eq. (1) and (2).
//!
//! `O−X1Y1Z1` is the sensor's (tilted) frame and `O−X0Y0Z0` the level one; OX1 lies in
//! the X0OZ0 plane and OY0 in the Y1OZ1 plane; θ is the angle between OX1 and OX0,
//! φ the angle between OY1 and OY0. The sensor reads `B1 = A0·B0` with (eq. 1)
//!
//! ```text
//!      | cos θ          0      −sin θ       |
//! A0 = | −sin φ sin θ   cos φ  −sin φ cos θ |
//!      | cos φ sin θ    sin φ   cos φ cos θ |
//! ```
//!
//! and the correction is `B = A0⁻¹·B1 = A0ᵀ·B1` (eq. 2; `A0` is a rotation).

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

use crate::error::FitError;
use crate::solve::solver::SpreadModel;

/// The two horizontal error angles.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, Default)]
pub struct TiltAngles {
    /// θ: the angle between the sensor's X axis and the level X axis, degrees.
    #[serde(alias = "thetaDeg")]
    pub theta_deg: f64,
    /// φ: the angle between the sensor's Y axis and the level Y axis, degrees.
    #[serde(alias = "phiDeg")]
    pub phi_deg: f64,
}

impl TiltAngles {
    /// The sensor's rotation `A0` of eq. (1).
    #[must_use]
    pub fn sensor_matrix(&self) -> Matrix3<f64> {
        tilt_matrix(self.theta_deg.to_radians(), self.phi_deg.to_radians())
    }

    /// The correction matrix of eq. (2): `A0⁻¹ = A0ᵀ`.
    #[must_use]
    pub fn correction_matrix(&self) -> Matrix3<f64> {
        self.sensor_matrix().transpose()
    }

    /// Cᵀw, where w is the correction's third row (eq. 3's unit vector): Bz after both
    /// corrections of a raw reading b is (Cᵀw)·(b − o), for the orthogonality correction
    /// `C·(b − o)`.
    pub(crate) fn bz_row(&self, c: &Matrix3<f64>) -> Vector3<f64> {
        c.transpose() * self.correction_matrix().row(2).transpose()
    }

    /// Level readings that have been through the orthogonality correction.
    #[must_use]
    pub fn correct(&self, b1: &[Vector3<f64>]) -> Vec<Vector3<f64>> {
        let m = self.correction_matrix();
        b1.iter().map(|b| m * b).collect()
    }

    /// What a tilted sensor reads for level fields `b0` (eq. 1).
    #[must_use]
    pub fn distort(&self, b0: &[Vector3<f64>]) -> Vec<Vector3<f64>> {
        let m = self.sensor_matrix();
        b0.iter().map(|b| m * b).collect()
    }
}

fn tilt_matrix(theta: f64, phi: f64) -> Matrix3<f64> {
    let (st, ct) = theta.sin_cos();
    let (sp, cp) = phi.sin_cos();
    #[rustfmt::skip]
    let a = Matrix3::new(
        ct, 0.0, -st,
        -sp * st, cp, -sp * ct,
        cp * st, sp, cp * ct,
    );
    a
}

/// Bz after the tilt correction, as a function of (θ, φ) in radians: a [`SpreadModel`].
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct VerticalModel;

/// Precomputed sines and cosines of [`VerticalModel`].
pub(crate) struct VerticalAt {
    st: f64,
    ct: f64,
    sp: f64,
    cp: f64,
}

impl SpreadModel for VerticalModel {
    type At = VerticalAt;

    fn n_params(&self) -> usize {
        2
    }

    fn at(&self, params: &[f64]) -> Result<VerticalAt, FitError> {
        let (st, ct) = params[0].sin_cos();
        let (sp, cp) = params[1].sin_cos();
        Ok(VerticalAt { st, ct, sp, cp })
    }

    fn eval(&self, at: &VerticalAt, b: &Vector3<f64>, grad: Option<&mut [f64]>) -> f64 {
        let VerticalAt { st, ct, sp, cp } = *at;
        // Third row of eq. (2).
        let bz = -st * b.x - sp * ct * b.y + cp * ct * b.z;
        if let Some(g) = grad {
            g[0] = -ct * b.x + sp * st * b.y - cp * st * b.z;
            g[1] = -cp * ct * b.y - sp * ct * b.z;
        }
        bz
    }
}

#[cfg(test)]
mod tests;

use crate::input::units::MAX_PLAUSIBLE_NT;
use crate::model::geometry::largest_gap_of;
use crate::model::orthogonality::OrthogonalityModel;
use crate::model::tilt_closed_form::{tilt_from_moments, MomentSums, TurnMoments};
use crate::solve::fit::{
    check_fitted, correlation_warnings, reported_trace, run_method, CheckedValues, Correlation,
    FitReport, Problem, Solver, TraceStep,
};
use crate::solve::lm::{LmSettings, Pass};
use crate::solve::paper_cg::PaperCgOptions;
use crate::solve::solver::{diverged, Level, Method, ParamKind, Termination, MAX_PARAMS};
use crate::solve::stats::Spread;

/// Settings of [`fit_tilt`]; every threshold has a documented default. In JS and in the CLI's
/// `--set key=value` the keys are camelCase; missing keys take their defaults and an unknown
/// key is refused.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, rename_all = "camelCase", deny_unknown_fields)]
pub struct TiltOptions {
    /// The orthogonality correction applied to the samples first; `None` = none. (The
    /// pipeline, [`crate::calibration::pipeline::calibrate`], sets it from its orthogonality step.)
    pub orthogonality: Option<OrthogonalityModel>,
    /// Which method; default closed-form (the exact minimum of eq. 3 in one pass); lm and
    /// paper-cg (the paper's reference mode) reach the same minimum by iteration.
    pub method: Method,
    /// Largest tilt (degrees) the Bz variation of the run may imply; default 5.
    pub max_tilt_deg: f64,
    /// Largest peak-to-peak variation of the horizontal magnitude, percent of its mean; default 15.
    pub max_horizontal_variation_percent: f64,
    /// Smallest information of the turn accepted: the smallest eigenvalue of
    /// `(1/N)·Σ [1, cos a, sin a]ᵀ·[1, cos a, sin a]` over the samples' azimuths `a`, the
    /// normalised design of `Bz ≈ c + θ·Bx + φ·By`. Any even turn of 3 or more positions has
    /// 0.5; sweeps of 300°, 270° and 240° have 0.36, 0.27 and 0.19, a half turn 0.07, a quarter
    /// turn 0.005; default 0.25.
    pub min_turn_information: f64,
    /// A gap in azimuth wider than this (degrees) is reported as a coarse turn (a warning: the
    /// turn information decides whether θ and φ are determined); default 45.
    pub max_azimuth_gap_deg: f64,
    /// The horizontal field must be at least this share of the total for azimuths to be told
    /// apart; default 0.02.
    pub min_horizontal_fraction: f64,
    /// Largest condition number of the start Jacobian accepted; default 1e6.
    pub max_condition: f64,
    /// Correlations above this are reported as warnings; default 0.95.
    pub max_correlation: f64,
    /// Angles above this (degrees) are reported as unusual; default 1 (the paper's bound).
    pub max_plausible_angle_deg: f64,
    /// A turn of fewer samples is reported as giving rough standard errors; default 9.
    pub min_samples_for_errors: usize,
    /// Components beyond this (nT) are refused as not a plausible field; default 1e9.
    pub max_component_nt: f64,
    /// Robust fitting (outliers left out and listed); on by default.
    pub robust: crate::solve::robust::RobustOptions,
    /// LM tolerances.
    pub lm: LmSettings,
    /// Settings of the paper's CG method.
    pub paper_cg: PaperCgOptions,
    /// The base's levelness: the standard uncertainty of the turn axis against the vertical,
    /// degrees, entered by the user (θ and φ are measured against the turn axis); added to
    /// their standard uncertainties and budget when given; default none (JS `levelU_deg`).
    #[serde(rename = "levelU_deg")]
    pub level_u_deg: Option<f64>,
}

impl Default for TiltOptions {
    fn default() -> Self {
        Self {
            orthogonality: None,
            method: Method::ClosedForm,
            max_tilt_deg: 5.0,
            max_horizontal_variation_percent: 15.0,
            min_turn_information: 0.25,
            max_azimuth_gap_deg: 45.0,
            min_horizontal_fraction: 0.02,
            max_condition: 1e6,
            max_correlation: 0.95,
            max_plausible_angle_deg: 1.0,
            min_samples_for_errors: 9,
            max_component_nt: MAX_PLAUSIBLE_NT,
            robust: crate::solve::robust::RobustOptions::default(),
            lm: LmSettings::default(),
            paper_cg: PaperCgOptions::default(),
            level_u_deg: None,
        }
    }
}

/// 1σ standard errors of [`TiltAngles`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, Default)]
pub struct TiltStdErr {
    /// Of θ, degrees.
    pub theta_deg: f64,
    /// Of φ, degrees.
    pub phi_deg: f64,
}

/// The result of [`fit_tilt`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TiltFit {
    /// The fitted horizontal error angles.
    pub angles: TiltAngles,
    /// Their 1σ standard errors.
    pub std_err: TiltStdErr,
    /// Correlation of θ and φ.
    pub correlation: Correlation,
    /// The level vertical field of the corrected run (mean Bz), nT.
    pub vertical_nt: f64,
    /// Samples the robust fit left out (empty when robust fitting is off).
    pub outliers: Vec<crate::solve::robust::Outlier>,
    /// Iterations, termination, Bz spread before and after, warnings, trace.
    pub report: FitReport,
}

/// The bins of [`largest_gap_of`] filled during a pass: the diamond angle (monotonic in the
/// azimuth) of each corrected sample picks one of `AZIMUTH_BINS` bins, which keeps its two
/// extreme samples; the largest gap lies between extremes of neighbouring occupied bins.
struct AzimuthBins {
    lo: Vec<(f64, [f64; 2])>,
    hi: Vec<(f64, [f64; 2])>,
}

/// As in [`largest_gap_of`], so that its own binning of the extremes keeps them all.
const AZIMUTH_BINS: usize = 1024;

impl AzimuthBins {
    fn new() -> Self {
        Self {
            lo: vec![(f64::INFINITY, [0.0; 2]); AZIMUTH_BINS],
            hi: vec![(f64::NEG_INFINITY, [0.0; 2]); AZIMUTH_BINS],
        }
    }

    /// The diamond angle of (x, y), 0..4, monotonic in the azimuth; NaN at the origin.
    #[inline]
    fn diamond(x: f64, y: f64) -> f64 {
        let p = y / (x.abs() + y.abs());
        if x < 0.0 {
            2.0 - p
        } else if y < 0.0 {
            4.0 + p
        } else {
            p
        }
    }

    /// A sample at (x, y), whose diamond angle is `d` (passed over when not finite).
    #[inline]
    fn add_at(&mut self, d: f64, x: f64, y: f64) {
        if !d.is_finite() {
            return;
        }
        let k = ((d / 4.0 * AZIMUTH_BINS as f64) as usize).min(AZIMUTH_BINS - 1);
        if d < self.lo[k].0 {
            self.lo[k] = (d, [x, y]);
        }
        if d > self.hi[k].0 {
            self.hi[k] = (d, [x, y]);
        }
    }

    /// These bins and those of the samples after them, as if added in one pass.
    fn then(&mut self, later: &AzimuthBins) {
        for (mine, theirs) in self.lo.iter_mut().zip(&later.lo) {
            if theirs.0 < mine.0 {
                *mine = *theirs;
            }
        }
        for (mine, theirs) in self.hi.iter_mut().zip(&later.hi) {
            if theirs.0 > mine.0 {
                *mine = *theirs;
            }
        }
    }

    /// The largest gap: (gap, from, to), degrees.
    fn largest_gap(&self) -> (f64, f64, f64) {
        let extremes: Vec<Vector3<f64>> = self
            .lo
            .iter()
            .zip(&self.hi)
            .filter(|(lo, hi)| lo.0 <= hi.0)
            .flat_map(|(lo, hi)| [lo.1, hi.1])
            .map(|[x, y]| Vector3::new(x, y, 0.0))
            .collect();
        largest_gap_of(&extremes)
    }
}

/// What one pass over a turn gives its checks and the closed form: the moments of the samples
/// as given, and the figures of the corrected samples `c·(b − offset)` the checks judge.
#[cfg_attr(test, derive(Debug))]
struct TurnSurvey {
    /// Moments of the samples as given (raw readings), nT, nT².
    moments: TurnMoments,
    /// Mean horizontal magnitude of the corrected samples, nT.
    horizontal_mean_nt: f64,
    /// Peak to peak of their horizontal magnitude, nT.
    horizontal_ptp_nt: f64,
    /// Their mean magnitude, nT.
    total_mean_nt: f64,
    /// Peak to peak of their Bz, nT.
    bz_ptp_nt: f64,
    /// The turn information (see [`TiltOptions::min_turn_information`]).
    information: f64,
    /// Their largest gap in azimuth: (gap, from, to), degrees.
    gap: (f64, f64, f64),
}

/// A survey's sums over a block of a turn (the blocks are merged in order, see
/// [`crate::parallel`]).
struct TurnSums {
    moments: TurnMoments,
    bins: AzimuthBins,
    h_sum: f64,
    h_lo: f64,
    h_hi: f64,
    z_lo: f64,
    z_hi: f64,
    total_sum: f64,
    /// Sums of cos a, sin a, cos² a, cos a sin a, sin² a.
    trig: [f64; 5],
}

impl TurnSums {
    /// The sums of the samples that `left_out` (as long as `samples`) does not mark, in lanes
    /// of four samples with AVX2, else two (wasm's simd128): `lanes`, chosen at run time once
    /// per pass (every block in the same lanes).
    fn of(
        samples: &[Vector3<f64>],
        left_out: Option<&[bool]>,
        c: &Matrix3<f64>,
        offset: &Vector3<f64>,
        lanes: crate::solve::lm::Lanes,
    ) -> Self {
        match lanes {
            // SAFETY: `Lanes::FourAvx2` is only made on a CPU with AVX2 (`Lanes::of_cpu`).
            #[cfg(target_arch = "x86_64")]
            crate::solve::lm::Lanes::FourAvx2 => unsafe {
                turn_sums_avx2(samples, left_out, c, offset)
            },
            crate::solve::lm::Lanes::Two => turn_sums_lanes::<2>(samples, left_out, c, offset),
        }
    }

    /// These sums and those of the samples after them: the extremes and bins as one pass
    /// would find them (on a tie the earlier sample stays), the sums to rounding.
    fn then(mut self, later: TurnSums) -> Self {
        self.moments = self.moments.merge(&later.moments);
        self.bins.then(&later.bins);
        self.h_sum += later.h_sum;
        self.h_lo = self.h_lo.min(later.h_lo);
        self.h_hi = self.h_hi.max(later.h_hi);
        self.z_lo = self.z_lo.min(later.z_lo);
        self.z_hi = self.z_hi.max(later.z_hi);
        self.total_sum += later.total_sum;
        for (a, b) in self.trig.iter_mut().zip(later.trig) {
            *a += b;
        }
        self
    }
}

/// [`turn_sums_lanes`] in four lanes, compiled for AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn turn_sums_avx2(
    samples: &[Vector3<f64>],
    left_out: Option<&[bool]>,
    c: &Matrix3<f64>,
    offset: &Vector3<f64>,
) -> TurnSums {
    turn_sums_lanes::<4>(samples, left_out, c, offset)
}

/// [`TurnSums::of`] summing `L` samples at a time, each sum in `L` lanes (`[f64; L]`: sample
/// `i` goes to lane `i mod L`) that the compiler can keep in one SIMD register, without a
/// branch per sample; the lanes are added at the end, so only the order of the sums differs
/// from one sample at a time. The azimuth bins are filled in order, one sample at a time. A
/// group of `L` with a sample left out (or the last, short one) is summed one sample at a time
/// into the lanes.
#[inline(always)]
fn turn_sums_lanes<const L: usize>(
    samples: &[Vector3<f64>],
    left_out: Option<&[bool]>,
    c: &Matrix3<f64>,
    offset: &Vector3<f64>,
) -> TurnSums {
    let mut bins = AzimuthBins::new();
    // The moments' shift: the first sample summed (as `MomentSums::add` takes it).
    let Some(shift) = (0..samples.len())
        .find(|&i| crate::solve::robust::is_kept(left_out, i))
        .map(|i| samples[i])
    else {
        return TurnSums {
            moments: MomentSums::default().finish(),
            bins,
            h_sum: 0.0,
            h_lo: f64::INFINITY,
            h_hi: f64::NEG_INFINITY,
            z_lo: f64::INFINITY,
            z_hi: f64::NEG_INFINITY,
            total_sum: 0.0,
            trig: [0.0; 5],
        };
    };
    let m: [[f64; 3]; 3] = [0, 1, 2].map(|r| [c[(r, 0)], c[(r, 1)], c[(r, 2)]]);
    let o = [offset.x, offset.y, offset.z];
    let mut count = 0usize;
    let mut s = [[0.0; L]; 3];
    let mut products = [[0.0; L]; 6];
    let (mut h_sum, mut total_sum) = ([0.0; L], [0.0; L]);
    let mut trig = [[0.0; L]; 5];
    let (mut h_lo, mut h_hi) = ([f64::INFINITY; L], [f64::NEG_INFINITY; L]);
    let (mut z_lo, mut z_hi) = ([f64::INFINITY; L], [f64::NEG_INFINITY; L]);
    // One sample into lane j; its corrected horizontal components and diamond angle, for the
    // bins.
    let mut add = |j: usize, b: &Vector3<f64>| -> (f64, f64, f64) {
        let d = [b.x - shift.x, b.y - shift.y, b.z - shift.z];
        for (a, s) in s.iter_mut().enumerate() {
            s[j] += d[a];
        }
        let pairs = [(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)];
        for (p, &(a, k)) in products.iter_mut().zip(&pairs) {
            p[j] += d[a] * d[k];
        }
        let r = [b.x - o[0], b.y - o[1], b.z - o[2]];
        let v = m.map(|row| row[0] * r[0] + row[1] * r[1] + row[2] * r[2]);
        let h2 = v[0] * v[0] + v[1] * v[1];
        let h = h2.sqrt();
        h_sum[j] += h;
        h_lo[j] = if h < h_lo[j] { h } else { h_lo[j] };
        h_hi[j] = if h > h_hi[j] { h } else { h_hi[j] };
        total_sum[j] += (h2 + v[2] * v[2]).sqrt();
        z_lo[j] = if v[2] < z_lo[j] { v[2] } else { z_lo[j] };
        z_hi[j] = if v[2] > z_hi[j] { v[2] } else { z_hi[j] };
        // (a sample on the vertical has no azimuth: it adds nothing to the trig sums)
        let inv_h = if h > 0.0 { 1.0 / h } else { 0.0 };
        let (cos, sin) = (v[0] * inv_h, v[1] * inv_h);
        for (t, value) in trig
            .iter_mut()
            .zip([cos, sin, cos * cos, cos * sin, sin * sin])
        {
            t[j] += value;
        }
        (v[0], v[1], AzimuthBins::diamond(v[0], v[1]))
    };
    let mut at = [(0.0, 0.0, 0.0); L];
    for (k, group) in samples.chunks(L).enumerate() {
        let whole = group.len() == L
            && left_out.is_none_or(|o| o[k * L..k * L + L].iter().all(|&out| !out));
        if whole {
            for (j, b) in group.iter().enumerate() {
                at[j] = add(j, b);
            }
            count += L;
            for &(x, y, d) in &at {
                bins.add_at(d, x, y);
            }
        } else {
            for (j, b) in group.iter().enumerate() {
                if crate::solve::robust::is_kept(left_out, k * L + j) {
                    let (x, y, d) = add(j, b);
                    count += 1;
                    bins.add_at(d, x, y);
                }
            }
        }
    }
    let sum = |v: [f64; L]| v.iter().sum::<f64>();
    let low = |v: [f64; L]| v.iter().copied().fold(f64::INFINITY, f64::min);
    let high = |v: [f64; L]| v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let [sx, sy, sz] = s.map(sum);
    TurnSums {
        moments: MomentSums::from_sums(count, shift, Vector3::new(sx, sy, sz), products.map(sum))
            .finish(),
        bins,
        h_sum: sum(h_sum),
        h_lo: low(h_lo),
        h_hi: high(h_hi),
        z_lo: low(z_lo),
        z_hi: high(z_hi),
        total_sum: sum(total_sum),
        trig: trig.map(sum),
    }
}

impl TurnSurvey {
    /// The survey of the turn's samples that `left_out` does not mark (all of them for none).
    fn of(
        samples: &[Vector3<f64>],
        left_out: Option<&[bool]>,
        c: &Matrix3<f64>,
        offset: &Vector3<f64>,
    ) -> Self {
        // decided here, once, for every block (on this thread: a test may force two lanes)
        let lanes = crate::solve::lm::Lanes::of_cpu();
        let block = |block: &[Vector3<f64>], at: usize| {
            let left_out = left_out.map(|o| &o[at..at + block.len()]);
            TurnSums::of(block, left_out, c, offset, lanes)
        };
        let t = crate::parallel::fold_blocks(samples, block, TurnSums::then);
        let [sc, ss, scc, scs, sss] = t.trig;
        let count = t.moments.n;
        let n = count.max(1) as f64;
        #[rustfmt::skip]
        let design = Matrix3::new(
            n,  sc,  ss,
            sc, scc, scs,
            ss, scs, sss,
        ) / n;
        let information = design
            .symmetric_eigenvalues()
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min);
        let spread = |lo: f64, hi: f64| if count == 0 { 0.0 } else { hi - lo };
        Self {
            moments: t.moments,
            horizontal_mean_nt: t.h_sum / n,
            horizontal_ptp_nt: spread(t.h_lo, t.h_hi),
            total_mean_nt: t.total_sum / n,
            bz_ptp_nt: spread(t.z_lo, t.z_hi),
            information,
            gap: t.bins.largest_gap(),
        }
    }
}

/// Refuse a run that is not one level turn about Z, or whose azimuths do not determine θ and
/// φ; the warnings about a turn that is accepted.
fn check_turn(s: &TurnSurvey, options: &TiltOptions) -> Result<Vec<String>, FitError> {
    let h = s.horizontal_mean_nt;
    if h.is_nan() || h <= options.min_horizontal_fraction * s.total_mean_nt {
        return Err(FitError::WeakHorizontalField { horizontal_nt: h });
    }
    let h_var = 100.0 * s.horizontal_ptp_nt / h;
    if h_var > options.max_horizontal_variation_percent {
        return Err(FitError::HorizontalFieldVaries {
            spread_percent: h_var,
            limit_percent: options.max_horizontal_variation_percent,
        });
    }
    let implied = (s.bz_ptp_nt / (2.0 * h)).min(1.0).asin().to_degrees();
    if implied > options.max_tilt_deg {
        return Err(FitError::NotAZRotation {
            bz_ptp_nt: s.bz_ptp_nt,
            horizontal_nt: h,
            implied_tilt_deg: implied,
            limit_deg: options.max_tilt_deg,
        });
    }
    let (gap, from, to) = s.gap;
    if s.information.is_nan() || s.information < options.min_turn_information {
        return Err(FitError::IncompleteTurn {
            gap_deg: gap,
            from_deg: from,
            to_deg: to,
            information: s.information,
            min_information: options.min_turn_information,
        });
    }
    let mut warnings = Vec::new();
    if gap > options.max_azimuth_gap_deg {
        warnings.push(format!(
            "the turn has gaps of up to {gap:.0} deg in azimuth; theta and phi are determined, but a denser turn averages out more of the sensor's errors"
        ));
    }
    Ok(warnings)
}

/// What either way of solving gives [`fit_tilt`].
struct Solution {
    angles: TiltAngles,
    std_err: TiltStdErr,
    /// Correlation of θ and φ.
    correlation: f64,
    vertical_nt: f64,
    iterations: usize,
    termination: Termination,
    condition: f64,
    before: Spread,
    after: Spread,
    trace: Vec<TraceStep>,
}

const KINDS: [ParamKind; 2] = [ParamKind::Angle; 2];

/// The condition number LM reports at its start (θ = φ = 0, the level at the mean Bz), from the
/// moments of the corrected samples: there the Jacobian's rows are `(−Bx, −By, −1)`.
fn start_condition(m: &TurnMoments) -> f64 {
    let n = m.n as f64;
    let (sum_x, sum_y) = (n * m.mean.x, n * m.mean.y);
    let second = |a: usize, b: usize| m.scatter[(a, b)] + n * m.mean[a] * m.mean[b];
    let mut jtj = [[0.0; MAX_PARAMS]; MAX_PARAMS];
    jtj[0][..3].copy_from_slice(&[second(0, 0), second(0, 1), sum_x]);
    jtj[1][..3].copy_from_slice(&[second(0, 1), second(1, 1), sum_y]);
    jtj[2][..2].copy_from_slice(&[sum_x, sum_y]);
    jtj[2][2] = n;
    Pass {
        p: 3,
        jtj,
        jtr: [0.0; MAX_PARAMS],
        ssr: 0.0,
        variance: 0.0,
    }
    .condition_number()
}

/// Eq. (3) in closed form from the survey's moments, transformed by the orthogonality
/// correction; one more pass over the raw samples for the peak to peak of Bz after.
fn solve_closed_form(
    samples: &[Vector3<f64>],
    left_out: Option<&[bool]>,
    survey: &TurnSurvey,
    c: &Matrix3<f64>,
    offset: &Vector3<f64>,
    max_condition: f64,
) -> Result<Solution, FitError> {
    let m = survey.moments.transformed(c, offset);
    let condition = start_condition(&m);
    if condition.is_nan() || condition > max_condition {
        return Err(FitError::PoorCoverage {
            condition,
            limit: max_condition,
        });
    }
    let cf = tilt_from_moments(&m)?;
    let angles = TiltAngles {
        theta_deg: cf.theta_deg(),
        phi_deg: cf.phi_deg(),
    };
    let std_err = TiltStdErr {
        theta_deg: cf.theta_std_err_deg(),
        phi_deg: cf.phi_std_err_deg(),
    };
    let numbers = [
        angles.theta_deg,
        angles.phi_deg,
        std_err.theta_deg,
        std_err.phi_deg,
        cf.correlation,
        cf.vertical_nt,
        cf.min_variance_nt2,
    ];
    if numbers.iter().any(|v| !v.is_finite())
        || angles.theta_deg.abs() >= 90.0
        || angles.phi_deg.abs() >= 90.0
    {
        return Err(diverged(
            Method::ClosedForm.name(),
            0,
            "the angles or their standard errors are not finite numbers within ±90 deg",
        ));
    }
    // Bz after both corrections is w·C·(b − o) = (Cᵀw)·b − (Cᵀw)·o.
    let wc = angles.bz_row(c);
    let (lo, hi) = crate::solve::stats::range_where(samples, left_out, |b| wc.dot(b));
    Ok(Solution {
        angles,
        std_err,
        correlation: cf.correlation,
        vertical_nt: cf.vertical_nt,
        iterations: 0,
        termination: Termination::ClosedForm,
        condition,
        before: Spread {
            std_nt: (m.scatter[(2, 2)] / m.n.max(1) as f64).max(0.0).sqrt(),
            ptp_nt: survey.bz_ptp_nt,
        },
        after: Spread {
            std_nt: cf.min_variance_nt2.sqrt(),
            ptp_nt: hi - lo,
        },
        trace: reported_trace(
            &[(cf.min_variance_nt2, vec![cf.theta_rad, cf.phi_rad])],
            &KINDS,
        ),
    })
}

/// Eq. (3) by LM or the paper's CG over the corrected samples.
fn solve_iteratively(
    samples: &[Vector3<f64>],
    left_out: Option<&[bool]>,
    c: &Matrix3<f64>,
    offset: &Vector3<f64>,
    options: &TiltOptions,
) -> Result<Solution, FitError> {
    let b: Vec<Vector3<f64>> = crate::solve::robust::kept_iter(samples, left_out)
        .map(|v| c * (v - offset))
        .collect();
    let solver = Solver {
        method: options.method,
        lm: &options.lm,
        cg: &options.paper_cg,
        max_condition: options.max_condition,
    };
    let problem = Problem {
        model: &VerticalModel,
        samples: &b,
        left_out: None,
        level: Level::Free,
        start: &[0.0, 0.0],
        kinds: &KINDS,
    };
    let fit = run_method(&solver, &problem)?;
    let angles = TiltAngles {
        theta_deg: fit.params[0].to_degrees(),
        phi_deg: fit.params[1].to_degrees(),
    };
    let bz_row = angles.correction_matrix().row(2).into_owned();
    Ok(Solution {
        angles,
        std_err: TiltStdErr {
            theta_deg: fit.std_err[0].to_degrees(),
            phi_deg: fit.std_err[1].to_degrees(),
        },
        correlation: fit.correlation[0][1],
        vertical_nt: fit.level,
        iterations: fit.iterations,
        termination: fit.termination,
        condition: fit.condition,
        before: Spread::of_iter(b.iter().map(|v| v.z)),
        after: Spread::of_iter(b.iter().map(|v| (bz_row * v)[0])),
        trace: reported_trace(&fit.trace, &KINDS),
    })
}

/// Fit the horizontal error angles to one turn about Z on a level base (eq. 3).
///
/// The samples are raw readings (nT); `options.orthogonality` is applied to them first. One
/// pass over them gives the checks of the turn and the moments; by default
/// ([`Method::ClosedForm`]) the minimum is the eigenvector of the smallest eigenvalue of the
/// corrected samples' covariance (`tilt_closed_form`); LM and the paper's CG start
/// from the linear solution of `Bz1 ≈ c + θ·Bx1 + φ·By1` and iterate.
///
/// # Errors
/// [`FitError::NonFinite`], [`FitError::TooFewSamples`], [`FitError::WeakHorizontalField`],
/// [`FitError::HorizontalFieldVaries`], [`FitError::NotAZRotation`], [`FitError::IncompleteTurn`],
/// [`FitError::PoorCoverage`], [`FitError::Diverged`], [`FitError::InvalidModel`].
pub fn fit_tilt(samples: &[Vector3<f64>], options: &TiltOptions) -> Result<TiltFit, FitError> {
    if !options.robust.enabled {
        return fit_tilt_all(samples, None, None, options);
    }
    let checked = crate::solve::fit::check_values(samples, options.max_component_nt)?;
    let trimmed = crate::solve::robust::trimmed_fit(
        samples,
        &options.robust,
        |s| s.norm(),
        // the samples read through the mask: no copy of them
        |left_out| fit_tilt_all(samples, left_out, Some(checked), options),
        |fit| {
            let (c, o) = OrthogonalityModel::affine_of(options.orthogonality.as_ref())?;
            // Bz after both corrections minus the level: (Cᵀw)·b − ((Cᵀw)·o + level)
            let wc = fit.angles.bz_row(&c);
            let level = wc.dot(&o) + fit.vertical_nt;
            Ok(crate::parallel::map_in_parts(samples, |s| {
                wc.dot(s) - level
            }))
        },
    )?;
    let mut fit = trimmed.fit;
    fit.report.warnings.extend(trimmed.warnings);
    fit.report
        .warnings
        .extend(crate::solve::robust::outlier_sentence(
            &trimmed.outliers,
            samples.len(),
            trimmed.spread_nt,
            &options.robust,
        ));
    fit.outliers = trimmed.outliers;
    Ok(fit)
}

/// The tilt fit of the samples `left_out` does not mark: every sample for `None`; with a mask
/// (a robust round's), no copy of them is made. A robust round gives what the check of the
/// values found (`checked`), which is not made again.
fn fit_tilt_all(
    samples: &[Vector3<f64>],
    left_out: Option<&[bool]>,
    checked: Option<CheckedValues>,
    options: &TiltOptions,
) -> Result<TiltFit, FitError> {
    let count = check_fitted(
        samples,
        left_out,
        checked,
        "tilt fit",
        3,
        options.max_component_nt,
    )?;
    let (c, offset) = OrthogonalityModel::affine_of(options.orthogonality.as_ref())?;
    let survey = TurnSurvey::of(samples, left_out, &c, &offset);
    let mut warnings = check_turn(&survey, options)?;
    let fit = match options.method {
        Method::ClosedForm => solve_closed_form(
            samples,
            left_out,
            &survey,
            &c,
            &offset,
            options.max_condition,
        )?,
        Method::Lm | Method::PaperCg => solve_iteratively(samples, left_out, &c, &offset, options)?,
    };
    let angles = fit.angles;
    if !fit.termination.was_successful() {
        warnings.push(format!(
            "the {} solver {}; the result may not be the minimum",
            options.method.name(),
            fit.termination
        ));
    }
    for (name, value) in [("theta", angles.theta_deg), ("phi", angles.phi_deg)] {
        if value.abs() > options.max_plausible_angle_deg {
            warnings.push(format!(
                "{name} = {value:.3} deg is larger than the usual horizontal error (< {} deg); check that the base was level",
                options.max_plausible_angle_deg
            ));
        }
    }
    let correlation = vec![vec![1.0, fit.correlation], vec![fit.correlation, 1.0]];
    warnings.extend(correlation_warnings(
        &["theta_deg", "phi_deg"],
        &correlation,
        options.max_correlation,
    ));
    if count < options.min_samples_for_errors {
        warnings.push(format!(
            "only {count} samples in the turn; the standard errors are rough"
        ));
    }
    Ok(TiltFit {
        angles,
        std_err: fit.std_err,
        correlation: Correlation {
            parameters: vec!["theta_deg".into(), "phi_deg".into()],
            matrix: correlation,
        },
        vertical_nt: fit.vertical_nt,
        outliers: Vec::new(),
        report: FitReport {
            method: options.method,
            samples: count,
            iterations: fit.iterations,
            termination: fit.termination,
            before: fit.before,
            after: fit.after,
            condition_number: fit.condition,
            warnings,
            trace: fit.trace,
        },
    })
}

/// What a chart of the tilt step needs (the paper's Fig. 4), per sample.
#[derive(Clone, Debug, PartialEq)]
pub struct TiltSeries {
    /// Azimuth of each sample after the orthogonality correction, degrees 0..360.
    pub azimuth_deg: Vec<f64>,
    /// Bz after the orthogonality correction, before the tilt correction, nT.
    pub bz_before_nt: Vec<f64>,
    /// Bz after both corrections, nT.
    pub bz_after_nt: Vec<f64>,
    /// The fit's residuals, Bz after both corrections minus the fitted vertical field, nT.
    pub residual_nt: Vec<f64>,
    /// The fully corrected components, nT.
    pub corrected: Vec<Vector3<f64>>,
}

impl TiltAngles {
    /// Azimuths, Bz before and after, the residuals about `vertical_nt` (the fit's
    /// [`TiltFit::vertical_nt`]) and the corrected samples, for charts. `raw` are raw
    /// readings; `orthogonality` is applied first when given.
    ///
    /// # Errors
    /// As [`OrthogonalityModel::correct`].
    pub fn series(
        &self,
        orthogonality: Option<&OrthogonalityModel>,
        raw: &[Vector3<f64>],
        vertical_nt: f64,
    ) -> Result<TiltSeries, FitError> {
        let value = self.chart_values(orthogonality, raw, vertical_nt)?;
        let n = raw.len();
        let mut series = TiltSeries {
            azimuth_deg: Vec::with_capacity(n),
            bz_before_nt: Vec::with_capacity(n),
            bz_after_nt: Vec::with_capacity(n),
            residual_nt: Vec::with_capacity(n),
            corrected: Vec::with_capacity(n),
        };
        for i in 0..n {
            let [azimuth, before, after, residual, x, y, z] = value(i);
            series.azimuth_deg.push(azimuth);
            series.bz_before_nt.push(before);
            series.bz_after_nt.push(after);
            series.residual_nt.push(residual);
            series.corrected.push(Vector3::new(x, y, z));
        }
        Ok(series)
    }

    /// [`TiltAngles::series`] one sample at a time, for a shell that copies the series out
    /// without holding them: the values of sample `i` (0-based) in the order
    /// [`TiltAngles::CHART_VALUES`] names.
    ///
    /// # Errors
    /// As [`OrthogonalityModel::correction_matrix`].
    pub fn chart_values<'a>(
        &self,
        orthogonality: Option<&OrthogonalityModel>,
        raw: &'a [Vector3<f64>],
        vertical_nt: f64,
    ) -> Result<impl Fn(usize) -> [f64; 7] + 'a, FitError> {
        let (c, o) = OrthogonalityModel::affine_of(orthogonality)?;
        let tilt = self.correction_matrix();
        Ok(move |i: usize| {
            let b = c * (raw[i] - o);
            let v = tilt * b;
            [
                crate::model::geometry::azimuth_deg(&b),
                b.z,
                v.z,
                v.z - vertical_nt,
                v.x,
                v.y,
                v.z,
            ]
        })
    }

    /// The names of [`TiltAngles::chart_values`]'s values, as the JS API calls them.
    pub const CHART_VALUES: [&'static str; 7] = [
        "azimuthDeg",
        "bzBeforeNt",
        "bzAfterNt",
        "residualNt",
        "correctedX",
        "correctedY",
        "correctedZ",
    ];
}
