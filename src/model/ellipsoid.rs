//! The orthogonality fit from sufficient statistics: the classic algebraic ellipsoid fit.
//!
//! A sensor that reads `B1 = K·A·B + o` in a constant field `|B| = F` puts its readings on the
//! ellipsoid `(B1 − o)ᵀ·N·(B1 − o) = F²` with `N = (K·A)⁻ᵀ·(K·A)⁻¹`. In the quadratic monomials
//! `φ(u) = (x², y², z², 2xy, 2xz, 2yz, 2x, 2y, 2z, 1)` of a reading taken about a shift point
//! `s` (`u = B1 − s`) a quadric `uᵀ·M·u + 2·bᵀ·u + c = 0` is `φ(u)·p = 0` with
//! `p = (M₁₁, M₂₂, M₃₃, M₁₂, M₁₃, M₂₃, b₁, b₂, b₃, c)`. The algebraic fit minimises
//! `Σ (φ·p)² = pᵀ·S·p`, `S = Σ φ·φᵀ` the 10×10 scatter, which one pass accumulates
//! ([`QuadraticMoments`]); no sample is read again, so a live display can refit at every sample
//! ([`LiveOrthogonality`]).
//!
//! The level of `p` is fixed as follows (one choice per model, both documented here):
//! - **with offsets** (the full model): `‖M‖_F = 1`, the Frobenius norm, unchanged by rotations
//!   and translations of the readings, so the fit depends neither on the shift point nor on the
//!   axes. For a given `M` the best `(b, c)` is a linear least-squares solution,
//!   `p₂ = −S₂₂⁻¹·S₂₁·p₁`; what is left, `p₁ᵀ·(S₁₁ − S₁₂·S₂₂⁻¹·S₂₁)·p₁`, is minimised on
//!   `‖M‖_F = 1` by the eigenvector of the smallest eigenvalue of that 6×6 Schur complement (a
//!   symmetric eigenproblem; exact, eigenvalue 0, for noise-free readings). Li & Griffiths'
//!   constraint `4J − I² = 1` would guarantee an ellipsoid for any data at the price of an
//!   unsymmetric eigenproblem; a magnetometer's readings lie near a sphere, and an estimate that
//!   is not an ellipsoid is refused (`None`), so the caller falls back to the sphere fit.
//! - **without offsets** (the paper's angles model): the centre is the origin and the origin is
//!   well inside the surface, so the level can be fixed at 1: `uᵀ·M·u = 1` in least squares, a
//!   6×6 linear system.
//!
//! The ellipsoid is then factored into this crate's model. With `P = (K·A)·(K·A)ᵀ`, the inverse
//! of `N`, `P_ii = k_i²` (the rows of `A` are unit vectors) and `P_ij/√(P_ii·P_jj) = e_i·e_j`; for
//! the rows of `A` (`e_x = (cos α, 0, −sin α)`, `e_y = (sin γ, √(1 − sin²β − sin²γ), sin β)`,
//! `e_z = (0, 0, 1)`) that is `e_x·e_z = −sin α`, `e_y·e_z = sin β` and
//! `e_x·e_y = cos α·sin γ − sin α·sin β`: α, β, γ in closed form. The scale of `N` is the level
//! `F²`: fixed by `kz = 1` (the full model without a reference), `K = I` (the angles model; the
//! geometric mean of the three diagonal entries) or a known field (all three gains absolute).
//!
//! An algebraic fit is not the geometric minimum of the variance of |B| (its residual is
//! `|B|² − F²`, not `|B| − F`): it is the start of the one-pass Levenberg–Marquardt fit, which
//! then needs one or two passes, and it is what a refit costs when the samples are not kept.

use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

use crate::model::sensor::OrthoParam;
use crate::model::sensor::{OrthogonalityModel, OrthogonalityModelKind};
use crate::solve::solver::ParamKind;

/// The number of quadratic monomials, `φ = (x², y², z², 2xy, 2xz, 2yz, 2x, 2y, 2z, 1)`.
const MONOMIALS: usize = 10;

/// The fewest samples an ellipsoid with a free centre is fitted to: 9 (its coefficients are
/// 10, up to a scale).
pub const MIN_SAMPLES_WITH_OFFSETS: usize = 9;

/// The fewest samples a centred ellipsoid (the angles model) is fitted to: 6.
pub const MIN_SAMPLES_CENTRED: usize = 6;

type Scatter = SMatrix<f64, MONOMIALS, MONOMIALS>;

/// The quadratic monomials of `u` (the moments are summed as [`products`]; this is their
/// definition, which [`MONOMIAL_POWERS`] is checked against).
#[cfg(test)]
fn monomials(u: &Vector3<f64>) -> [f64; MONOMIALS] {
    let (x, y, z) = (u.x, u.y, u.z);
    [
        x * x,
        y * y,
        z * z,
        2.0 * x * y,
        2.0 * x * z,
        2.0 * y * z,
        2.0 * x,
        2.0 * y,
        2.0 * z,
        1.0,
    ]
}

/// Each quadratic monomial `φ = (x², y², z², 2xy, 2xz, 2yz, 2x, 2y, 2z, 1)` as `c·x^i·y^j·z^k`:
/// `([i, j, k], c)`.
const MONOMIAL_POWERS: [([usize; 3], f64); MONOMIALS] = [
    ([2, 0, 0], 1.0),
    ([0, 2, 0], 1.0),
    ([0, 0, 2], 1.0),
    ([1, 1, 0], 2.0),
    ([1, 0, 1], 2.0),
    ([0, 1, 1], 2.0),
    ([1, 0, 0], 2.0),
    ([0, 1, 0], 2.0),
    ([0, 0, 1], 2.0),
    ([0, 0, 0], 1.0),
];

/// The products `x^i·y^j·z^k` with `i + j + k ≤ 4`.
const PRODUCTS: usize = 35;

/// Where [`products`] puts `x^i·y^j·z^k`: degree by degree (0 to 4), and within a degree by
/// falling `i`, then falling `j`.
fn product_index([i, j, k]: [usize; 3]) -> usize {
    let d = i + j + k;
    // (the products of lower degree: C(d + 2, 3))
    let before = d * (d + 1) * (d + 2) / 6;
    // within degree d: i = d first (one), then i = d − 1 (two: j = 1, 0), …
    let r = d - i;
    before + r * (r + 1) / 2 + (r - j)
}

/// The 35 products `x^i·y^j·z^k`, `i + j + k ≤ 4`, of `u`, in [`product_index`]'s order.
#[inline]
fn products(u: &Vector3<f64>) -> [f64; PRODUCTS] {
    let (x, y, z) = (u.x, u.y, u.z);
    let (xx, yy, zz, xy, xz, yz) = (x * x, y * y, z * z, x * y, x * z, y * z);
    [
        1.0,
        x,
        y,
        z,
        xx,
        xy,
        xz,
        yy,
        yz,
        zz,
        xx * x,
        xx * y,
        xx * z,
        xy * y,
        xy * z,
        xz * z,
        yy * y,
        yy * z,
        yz * z,
        zz * z,
        xx * xx,
        xx * xy,
        xx * xz,
        xx * yy,
        xx * yz,
        xx * zz,
        xy * yy,
        xy * yz,
        xy * zz,
        xz * zz,
        yy * yy,
        yy * yz,
        yy * zz,
        yz * zz,
        zz * zz,
    ]
}

/// `T(d)` with `φ(w + d) = T(d)·φ(w)`: how the monomials change when the shift point moves.
fn translation(d: &Vector3<f64>) -> Scatter {
    let (x, y, z) = (d.x, d.y, d.z);
    let mut t = Scatter::identity();
    // Squares: (w + d)_x² = w_x² + d_x·(2w_x) + d_x².
    for (i, di) in [x, y, z].into_iter().enumerate() {
        t[(i, 6 + i)] = di;
        t[(i, 9)] = di * di;
        // Linear terms: 2(w + d)_i = 2w_i + 2d_i.
        t[(6 + i, 9)] = 2.0 * di;
    }
    // Products: 2(w + d)_i(w + d)_j = 2w_i·w_j + d_j·(2w_i) + d_i·(2w_j) + 2d_i·d_j.
    for (row, i, j) in [(3, 0, 1), (4, 0, 2), (5, 1, 2)] {
        t[(row, 6 + i)] = d[j];
        t[(row, 6 + j)] = d[i];
        t[(row, 9)] = 2.0 * d[i] * d[j];
    }
    t
}

/// The scatter of the quadratic monomials of readings, accumulated in one pass about a shift
/// point (the first reading unless a centre is given: the readings' differences from it stay
/// within the surface's diameter whatever the offsets, so the sums keep their precision).
#[derive(Clone, Debug, PartialEq)]
pub struct QuadraticMoments {
    /// The point the readings are taken about, nT; `None` until the first reading.
    shift_nt: Option<Vector3<f64>>,
    /// `Σ φ(u)·φ(u)ᵀ`, `u = B1 − shift` (nT⁴ … 1); the upper triangle is accumulated.
    scatter: Scatter,
    /// Readings accumulated.
    count: usize,
}

impl Default for QuadraticMoments {
    fn default() -> Self {
        Self::new()
    }
}

impl QuadraticMoments {
    /// No readings yet; the first one pushed becomes the shift point.
    #[must_use]
    pub fn new() -> Self {
        Self {
            shift_nt: None,
            scatter: Scatter::zeros(),
            count: 0,
        }
    }

    /// No readings yet, taken about a given centre (nT), e.g. a previous fit's offsets.
    #[must_use]
    pub fn about(centre_nt: Vector3<f64>) -> Self {
        Self {
            shift_nt: Some(centre_nt),
            ..Self::new()
        }
    }

    /// The moments of readings (nT), in one pass about the first.
    #[must_use]
    pub fn of(samples: &[Vector3<f64>]) -> Self {
        Self::of_kept(samples, None)
    }

    /// [`QuadraticMoments::of`] the readings `left_out` does not mark (all for `None`).
    #[must_use]
    pub fn of_kept(samples: &[Vector3<f64>], left_out: Option<&[bool]>) -> Self {
        let each = |part: &[Vector3<f64>], offset: usize| {
            let mut m = Self::new();
            m.push_kept(part, left_out.map(|l| &l[offset..offset + part.len()]));
            m
        };
        // Each block about its own first reading, merged in block order: the same bits in
        // any number of parts, the same scatter as one block to rounding.
        crate::parallel::fold_blocks(samples, each, |mut earlier, later| {
            earlier.merge(&later);
            earlier
        })
    }

    /// Add the readings `left_out` (one flag per reading) does not mark, all for `None`: the
    /// sums of [`push`](Self::push) of each in turn, to rounding, about half the work. Every
    /// product of two of the 10 monomials is a power-of-two multiple of one of the 35 products
    /// `x^i·y^j·z^k`, `i + j + k ≤ 4`: those 35 are summed (30 multiplications and 35 additions
    /// a reading, against 55 and 55), and the scatter is made from their sums at the end.
    pub fn push_kept(&mut self, samples: &[Vector3<f64>], left_out: Option<&[bool]>) {
        let Some(first) = samples
            .iter()
            .enumerate()
            .find(|&(i, _)| left_out.is_none_or(|l| !l[i]))
            .map(|(_, s)| *s)
        else {
            return;
        };
        let shift = *self.shift_nt.get_or_insert(first);
        let mut sums = [0.0f64; PRODUCTS];
        let mut added = 0;
        for (i, s) in samples.iter().enumerate() {
            if left_out.is_some_and(|l| l[i]) {
                continue;
            }
            let p = products(&(s - shift));
            for (sum, v) in sums.iter_mut().zip(p) {
                *sum += v;
            }
            added += 1;
        }
        for (a, &(ea, ca)) in MONOMIAL_POWERS.iter().enumerate() {
            for (b, &(eb, cb)) in MONOMIAL_POWERS.iter().enumerate().skip(a) {
                let e = [ea[0] + eb[0], ea[1] + eb[1], ea[2] + eb[2]];
                self.scatter[(a, b)] += ca * cb * sums[product_index(e)];
            }
        }
        self.count += added;
    }

    /// Add one reading (nT): O(1). Readings pushed one by one into new moments give the same
    /// bits as [`push_kept`](Self::push_kept) of them all at once (each product's factor is a
    /// power of two, so it moves no rounding).
    #[inline]
    pub fn push(&mut self, sample: &Vector3<f64>) {
        self.push_kept(std::slice::from_ref(sample), None);
    }

    /// Add the readings of `other` (taken about any shift point) to these.
    pub fn merge(&mut self, other: &QuadraticMoments) {
        let Some(theirs) = other.shift_nt else {
            return;
        };
        let Some(ours) = self.shift_nt.filter(|_| self.count > 0) else {
            *self = other.clone();
            return;
        };
        // Their u' = B1 − theirs; ours u = u' + (theirs − ours): φ(u) = T·φ(u').
        let t = translation(&(theirs - ours));
        let moved = t * other.full_scatter() * t.transpose();
        for a in 0..MONOMIALS {
            for b in a..MONOMIALS {
                self.scatter[(a, b)] += moved[(a, b)];
            }
        }
        self.count += other.count;
    }

    /// Readings accumulated.
    #[must_use]
    pub fn count(&self) -> usize {
        self.count
    }

    /// The shift point, nT (`None` before the first reading).
    #[must_use]
    pub fn shift_nt(&self) -> Option<Vector3<f64>> {
        self.shift_nt
    }

    /// The symmetric scatter about the shift point.
    fn full_scatter(&self) -> Scatter {
        let mut s = self.scatter;
        for a in 0..MONOMIALS {
            for b in 0..a {
                s[(a, b)] = s[(b, a)];
            }
        }
        s
    }

    /// The algebraic ellipsoid through the readings, factored into the orthogonality model:
    /// with a free centre (`with_offsets`, the full model, `kz = 1`) or centred at the origin
    /// (the paper's angles model, unit gains). `None` when there are too few readings
    /// (`MIN_SAMPLES_WITH_OFFSETS`, `MIN_SAMPLES_CENTRED`), the system is singular (the
    /// readings cover too little), the quadric is not an ellipsoid, or the factored parameters
    /// are outside the model's domain (sin²β + sin²γ ≥ 1, a gain not positive).
    #[must_use]
    pub fn algebraic_fit(&self, with_offsets: bool) -> Option<Ellipsoid> {
        let shift = self.shift_nt?;
        let (centre, shape) = if with_offsets {
            if self.count < MIN_SAMPLES_WITH_OFFSETS {
                return None;
            }
            let (o, shape) = free_centre_fit(&self.full_scatter())?;
            (shift + o, shape)
        } else {
            if self.count < MIN_SAMPLES_CENTRED {
                return None;
            }
            // About the origin: u = (B1 − shift) + shift.
            let t = translation(&shift);
            (
                Vector3::zeros(),
                centred_fit(&(t * self.full_scatter() * t.transpose()))?,
            )
        };
        Ellipsoid::new(centre, shape, with_offsets)
    }
}

/// The standard errors of a live estimate and the residual spread, from the moments alone.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct LiveStdErr {
    /// Of α, β, γ, the gains and the offsets (zero for what the model does not fit: the gains
    /// and offsets of the angles model, kz of the full model).
    pub model: crate::model::sensor::OrthogonalityStdErr,
    /// Of the level |B|, nT.
    pub field_nt: f64,
    /// The RMS |B| residual about the level, nT (`|B|² − F²` over `2F`, the algebraic residual
    /// in field units).
    pub residual_std_nt: f64,
}

/// The parameters a live estimate fits: α, β, γ, and for the full model (kz = 1) kx, ky and
/// the offsets.
fn live_parameters(full: bool) -> Vec<OrthoParam> {
    let mut free = vec![OrthoParam::Alpha, OrthoParam::Beta, OrthoParam::Gamma];
    if full {
        free.extend([
            OrthoParam::Gain(0),
            OrthoParam::Gain(1),
            OrthoParam::Offset(0),
            OrthoParam::Offset(1),
            OrthoParam::Offset(2),
        ]);
    }
    free
}

/// The coefficients `p` (see the module's doc) of `|W·(u + d)|² − F²`, `u` a reading about the
/// shift point, `d = shift − o`, `W` the model's correction: zero on the model's surface.
fn quadric_of(
    model: &OrthogonalityModel,
    field_nt: f64,
    shift: &Vector3<f64>,
) -> Option<[f64; MONOMIALS]> {
    let w = model.correction_matrix().ok()?;
    let n = w.transpose() * w;
    let d = shift - Vector3::from(model.offsets_nt);
    let nd = n * d;
    Some([
        n[(0, 0)],
        n[(1, 1)],
        n[(2, 2)],
        n[(0, 1)],
        n[(0, 2)],
        n[(1, 2)],
        nd.x,
        nd.y,
        nd.z,
        d.dot(&nd) - field_nt * field_nt,
    ])
}

impl QuadraticMoments {
    /// The standard errors of `model` with level `field_nt` (an estimate of these readings,
    /// e.g. [`QuadraticMoments::algebraic_fit`]'s), from the moments alone: each reading's
    /// residual `(|W·(B1 − o)|² − F²)/(2F)` is `φ·p(θ)/(2F)`, so its Jacobian is `φᵀ·∂p/∂θ/(2F)`
    /// and `JᵀJ = (∂p/∂θ)ᵀ·S·(∂p/∂θ)/(4F²)`; the residual variance is `pᵀ·S·p/(4F²)/(n − k)`.
    /// The parameters are the model's (α, β, γ; with offsets also kx, ky and the offsets) and
    /// the level. To first order in the noise these are the geometric fit's standard errors.
    /// `None` with no more readings than parameters or a singular information matrix.
    #[must_use]
    pub fn standard_errors(&self, model: &OrthogonalityModel, field_nt: f64) -> Option<LiveStdErr> {
        let shift = self.shift_nt?;
        let full = model.kind == OrthogonalityModelKind::Full;
        // θ: the model's parameters (live_parameters), then F (nT), with their difference steps.
        let mut steps: Vec<f64> = live_parameters(full)
            .iter()
            .map(|p| match p.kind() {
                ParamKind::Angle => 1e-4,
                ParamKind::Gain => 1e-6,
                ParamKind::Offset => 1e-2,
            })
            .collect();
        steps.push(1e-2);
        let k = steps.len();
        if self.count <= k {
            return None;
        }
        let at = |theta: &[f64]| -> Option<[f64; MONOMIALS]> {
            let mut m = *model;
            m.alpha_deg = theta[0];
            m.beta_deg = theta[1];
            m.gamma_deg = theta[2];
            if full {
                m.gains[0] = theta[3];
                m.gains[1] = theta[4];
                m.offsets_nt = [theta[5], theta[6], theta[7]];
            }
            quadric_of(&m, theta[k - 1], &shift)
        };
        let mut theta = vec![model.alpha_deg, model.beta_deg, model.gamma_deg];
        if full {
            theta.extend_from_slice(&[model.gains[0], model.gains[1]]);
            theta.extend_from_slice(&model.offsets_nt);
        }
        theta.push(field_nt);
        // In the scaled readings φ(u)·p = φ(u/L)·(D⁻¹·p).
        let (d, scaled) = scaled_scatter(&self.full_scatter())?;
        let unscale = |p: [f64; MONOMIALS]| SVector::<f64, MONOMIALS>::from_fn(|i, _| p[i] / d[i]);
        let p0 = unscale(at(&theta)?);
        let mut jac = nalgebra::DMatrix::<f64>::zeros(MONOMIALS, k);
        for (j, h) in steps.iter().enumerate() {
            let (mut up, mut down) = (theta.clone(), theta.clone());
            up[j] += h;
            down[j] -= h;
            let dp = (unscale(at(&up)?) - unscale(at(&down)?)) / (2.0 * h);
            jac.set_column(j, &dp);
        }
        let s = nalgebra::DMatrix::from_fn(MONOMIALS, MONOMIALS, |a, b| scaled[(a, b)]);
        let four_f2 = 4.0 * field_nt * field_nt;
        let information = jac.transpose() * &s * &jac / four_f2;
        let residual_sq = (p0.transpose() * scaled * p0)[(0, 0)].max(0.0) / four_f2;
        let variance = residual_sq / (self.count - k) as f64;
        let covariance = information.cholesky()?.inverse() * variance;
        let se: Vec<f64> = (0..k).map(|j| covariance[(j, j)].max(0.0).sqrt()).collect();
        se.iter().all(|v| v.is_finite()).then(|| LiveStdErr {
            model: crate::model::sensor::OrthogonalityStdErr {
                alpha_deg: se[0],
                beta_deg: se[1],
                gamma_deg: se[2],
                gains: if full { [se[3], se[4], 0.0] } else { [0.0; 3] },
                offsets_nt: if full {
                    [se[5], se[6], se[7]]
                } else {
                    [0.0; 3]
                },
            },
            field_nt: se[k - 1],
            residual_std_nt: (residual_sq / self.count as f64).sqrt(),
        })
    }
}

/// The scatter of the readings scaled by their RMS distance `L` from the shift point, so that
/// its blocks are of one magnitude: `φ(u/L) = D·φ(u)`, `D = diag(L⁻² ×6, L⁻¹ ×3, 1)`; returns
/// `D` and `D·S·D`. `None` without readings or with all of them at the shift point.
fn scaled_scatter(s: &Scatter) -> Option<(SVector<f64, MONOMIALS>, Scatter)> {
    let n = s[(9, 9)];
    let l = ((s[(0, 9)] + s[(1, 9)] + s[(2, 9)]) / n).sqrt();
    if !(l.is_finite() && l > 0.0) {
        return None;
    }
    let d = SVector::<f64, MONOMIALS>::from_fn(|i, _| match i {
        0..=5 => l.powi(-2),
        6..=8 => 1.0 / l,
        _ => 1.0,
    });
    let scaled = Scatter::from_fn(|a, b| s[(a, b)] * d[a] * d[b]);
    Some((d, scaled))
}

/// The coefficients `p` of the smallest `pᵀ·S·p` with `‖M‖_F = 1`, as `(centre, shape)` about
/// the shift point: `(u − o)ᵀ·shape·(u − o) = 1` on the surface.
fn free_centre_fit(s: &Scatter) -> Option<(Vector3<f64>, Matrix3<f64>)> {
    let (d, scaled) = scaled_scatter(s)?;
    let s11: SMatrix<f64, 6, 6> = scaled.fixed_view::<6, 6>(0, 0).into();
    let s12: SMatrix<f64, 6, 4> = scaled.fixed_view::<6, 4>(0, 6).into();
    let s22: SMatrix<f64, 4, 4> = scaled.fixed_view::<4, 4>(6, 6).into();
    let s22_chol = s22.cholesky()?;
    // The best (b, c) for given M: p₂ = −S₂₂⁻¹·S₂₁·p₁.
    let elim = s22_chol.solve(&s12.transpose());
    let reduced = s11 - s12 * elim;
    // ‖M‖_F² = p₁ᵀ·W·p₁, W = diag(1, 1, 1, 2, 2, 2); with q = W^½·p₁ the problem is symmetric.
    let w_half = SVector::<f64, 6>::from_fn(|i, _| if i < 3 { 1.0 } else { 2f64.sqrt() });
    let r = SMatrix::<f64, 6, 6>::from_fn(|a, b| {
        let v = 0.5 * (reduced[(a, b)] + reduced[(b, a)]);
        v / (w_half[a] * w_half[b])
    });
    let eig = r.symmetric_eigen();
    let (k, _) = eig
        .eigenvalues
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(b.1))?;
    let q = eig.eigenvectors.column(k);
    let p1 = SVector::<f64, 6>::from_fn(|i, _| q[i] / w_half[i]);
    let p2 = -(elim * p1);
    // Back to nT: p = D·p'.
    let mut p = [0.0; MONOMIALS];
    for (i, v) in p.iter_mut().enumerate() {
        *v = d[i] * if i < 6 { p1[i] } else { p2[i - 6] };
    }
    let mut m = quadratic_form(&p);
    let mut b = Vector3::new(p[6], p[7], p[8]);
    let mut c = p[9];
    // The eigenvector's sign is arbitrary: an ellipsoid has a positive trace.
    if m.trace() < 0.0 {
        m = -m;
        b = -b;
        c = -c;
    }
    let o = -(m.cholesky()?.solve(&b));
    // (u − o)ᵀ·M·(u − o) = oᵀ·M·o − c.
    let rho = o.dot(&(m * o)) - c;
    (rho > 0.0 && rho.is_finite()).then(|| (o, m / rho))
}

/// The least-squares `uᵀ·M·u = 1` from the scatter about the origin.
fn centred_fit(s: &Scatter) -> Option<Matrix3<f64>> {
    let n = s[(9, 9)];
    let l2 = (s[(0, 9)] + s[(1, 9)] + s[(2, 9)]) / n;
    if !(l2.is_finite() && l2 > 0.0) {
        return None;
    }
    // In readings scaled by L: ψ(u/L) = ψ(u)/L², the same system with entries of order 1.
    let g = SMatrix::<f64, 6, 6>::from_fn(|a, b| s[(a, b)] / (l2 * l2));
    let h = SVector::<f64, 6>::from_fn(|a, _| s[(a, 9)] / l2);
    let m_scaled = g.cholesky()?.solve(&h);
    let mut p = [0.0; MONOMIALS];
    for (i, v) in p.iter_mut().take(6).enumerate() {
        *v = m_scaled[i] / l2;
    }
    Some(quadratic_form(&p))
}

/// The symmetric `M` of coefficients `p` (the first six).
fn quadratic_form(p: &[f64; MONOMIALS]) -> Matrix3<f64> {
    #[rustfmt::skip]
    let m = Matrix3::new(
        p[0], p[3], p[4],
        p[3], p[1], p[5],
        p[4], p[5], p[2],
    );
    m
}

/// An ellipsoid of readings and the orthogonality model it factors into.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ellipsoid {
    /// The centre: the offsets `o`, nT (zero for the angles model).
    pub centre_nt: Vector3<f64>,
    /// `Q` with `(B1 − o)ᵀ·Q·(B1 − o) = 1` on the surface, nT⁻²; `Q = N/F²`.
    pub shape_per_nt2: Matrix3<f64>,
    /// The model it factors into, with relative gains: `kz = 1` (full) or unit gains (angles).
    pub model: OrthogonalityModel,
    /// The level F of |B| after that model's correction, nT.
    pub field_nt: f64,
}

impl Ellipsoid {
    /// Factor `shape` into α, β, γ and gains (see the module's doc); `None` outside the model's
    /// domain.
    fn new(
        centre_nt: Vector3<f64>,
        shape_per_nt2: Matrix3<f64>,
        with_offsets: bool,
    ) -> Option<Self> {
        // The shape must be positive definite (an ellipsoid, not a hyperboloid).
        shape_per_nt2.cholesky()?;
        let p = shape_per_nt2.try_inverse()?;
        let diag = [p[(0, 0)], p[(1, 1)], p[(2, 2)]];
        if diag.iter().any(|v| !(v.is_finite() && *v > 0.0)) {
            return None;
        }
        let (kind, field_sq, gains) = if with_offsets {
            // P = Q⁻¹ = F²·(K·A)·(K·A)ᵀ, so P_ii = F²·k_i², and kz = 1 makes P_zz = F².
            let f2 = diag[2];
            (
                OrthogonalityModelKind::Full,
                f2,
                diag.map(|v| (v / f2).sqrt()),
            )
        } else {
            // K = I: each P_ii is F²; their geometric mean.
            (
                OrthogonalityModelKind::Angles,
                (diag[0] * diag[1] * diag[2]).cbrt(),
                [1.0; 3],
            )
        };
        let (alpha, beta, gamma) = angles_of(&p)?;
        let model = OrthogonalityModel {
            kind,
            alpha_deg: alpha.to_degrees(),
            beta_deg: beta.to_degrees(),
            gamma_deg: gamma.to_degrees(),
            gains,
            offsets_nt: if with_offsets {
                centre_nt.into()
            } else {
                [0.0; 3]
            },
        };
        let field_nt = field_sq.sqrt();
        valid(&model, field_nt).then_some(Self {
            centre_nt,
            shape_per_nt2,
            model,
            field_nt,
        })
    }

    /// The model with all three gains absolute, for a known total field (nT): `k_i = √P_ii / F`.
    /// `None` for a field that is not positive or gains outside the domain.
    #[must_use]
    pub fn with_reference(&self, field_nt: f64) -> Option<OrthogonalityModel> {
        let p = self.shape_per_nt2.try_inverse()?;
        let mut model = self.model;
        model.gains = [p[(0, 0)], p[(1, 1)], p[(2, 2)]].map(|v| v.sqrt() / field_nt);
        (field_nt > 0.0 && valid(&model, field_nt)).then_some(model)
    }
}

/// α, β, γ (radians) from `P = F²·(K·A)·(K·A)ᵀ` (any positive scale): its correlations are the
/// dot products of A's rows.
fn angles_of(p: &Matrix3<f64>) -> Option<(f64, f64, f64)> {
    let corr = |i: usize, j: usize| p[(i, j)] / (p[(i, i)] * p[(j, j)]).sqrt();
    let alpha = (-corr(0, 2)).asin();
    let beta = corr(1, 2).asin();
    let (sa, ca) = alpha.sin_cos();
    let sin_gamma = (corr(0, 1) + sa * beta.sin()) / ca;
    let gamma = sin_gamma.asin();
    [alpha, beta, gamma]
        .iter()
        .all(|v| v.is_finite())
        .then_some((alpha, beta, gamma))
}

/// Whether a model is inside its domain (sin²β + sin²γ < 1, positive finite gains and offsets)
/// with a positive finite level.
fn valid(model: &OrthogonalityModel, field_nt: f64) -> bool {
    model.axis_matrix().is_ok()
        && model.gains.iter().all(|g| g.is_finite() && *g > 0.0)
        && model.offsets_nt.iter().all(|o| o.is_finite())
        && field_nt.is_finite()
        && field_nt > 0.0
}

/// The orthogonality estimate of a stream of readings, refitted from its moments at any time:
/// O(1) memory and O(1) work per reading, whatever the length of the stream. The estimate is the
/// algebraic fit (what a refit costs without re-reading the samples), not the geometric minimum
/// [`crate::fit_orthogonality`] reaches from it.
#[derive(Clone, Debug, Default)]
pub struct LiveOrthogonality {
    /// The moments of the readings accumulated.
    moments: QuadraticMoments,
    /// Readings refused because a component was not finite (they would spoil every later
    /// estimate).
    rejected: usize,
}

impl LiveOrthogonality {
    /// No readings yet.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// Add one reading (components in nT). A reading with a component that is not finite is
    /// not accumulated and is counted in [`LiveOrthogonality::rejected`].
    pub fn push(&mut self, x_nt: f64, y_nt: f64, z_nt: f64) {
        if x_nt.is_finite() && y_nt.is_finite() && z_nt.is_finite() {
            self.moments.push(&Vector3::new(x_nt, y_nt, z_nt));
        } else {
            self.rejected += 1;
        }
    }

    /// [`push`](Self::push) of each reading, at once (a file's new samples as it streams in):
    /// the same sums to rounding (into new moments, the same bits), about half the work.
    pub fn push_samples(&mut self, samples: &[Vector3<f64>]) {
        let bad = |s: &Vector3<f64>| !(s.x.is_finite() && s.y.is_finite() && s.z.is_finite());
        if samples.iter().any(bad) {
            let left_out: Vec<bool> = samples.iter().map(bad).collect();
            self.rejected += left_out.iter().filter(|&&b| b).count();
            self.moments.push_kept(samples, Some(&left_out));
        } else {
            self.moments.push_kept(samples, None);
        }
    }

    /// Readings accumulated.
    #[must_use]
    pub fn count(&self) -> usize {
        self.moments.count()
    }

    /// Readings refused (a component not finite).
    #[must_use]
    pub fn rejected(&self) -> usize {
        self.rejected
    }

    /// The moments accumulated so far.
    #[must_use]
    pub fn moments(&self) -> &QuadraticMoments {
        &self.moments
    }

    /// The algebraic estimate of the full model (`full`: angles, gains kx ky with kz = 1,
    /// offsets) or of the paper's angles model, with the level |B| (nT); `None` as for
    /// [`QuadraticMoments::algebraic_fit`].
    #[must_use]
    pub fn estimate(&self, full: bool) -> Option<(OrthogonalityModel, f64)> {
        self.moments
            .algebraic_fit(full)
            .map(|e| (e.model, e.field_nt))
    }

    /// The names of the parameters [`LiveOrthogonality::estimate`] fits (as in a fit's
    /// correlation: `alpha_deg` … `oz_nt`).
    #[must_use]
    pub fn parameter_names(full: bool) -> Vec<&'static str> {
        live_parameters(full)
            .into_iter()
            .map(OrthoParam::name)
            .collect()
    }

    /// [`LiveOrthogonality::estimate`] with its standard errors and residual spread
    /// ([`QuadraticMoments::standard_errors`]; `None` in the second place while they are not
    /// determined).
    #[must_use]
    pub fn estimate_with_errors(
        &self,
        full: bool,
    ) -> Option<(OrthogonalityModel, f64, Option<LiveStdErr>)> {
        let (model, field_nt) = self.estimate(full)?;
        Some((
            model,
            field_nt,
            self.moments.standard_errors(&model, field_nt),
        ))
    }
}

#[cfg(test)]
mod tests;
