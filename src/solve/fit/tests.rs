use super::*;
use crate::model::sensor::{MagnitudeModel, OrthogonalityModelKind};
use crate::model::tilt::VerticalModel;
use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt};
use nalgebra::{storage::Owned, DMatrix, DVector, Dyn};

/// The same least-squares problem with a stored N×p Jacobian, for the
/// `levenberg-marquardt` crate: the reference our one-pass solver must agree with.
struct Reference<'a, M: SpreadModel> {
    model: &'a M,
    samples: &'a [Vector3<f64>],
    level: Level<'a>,
    x: DVector<f64>,
}

impl<M: SpreadModel> Reference<'_, M> {
    fn level_value(&self) -> f64 {
        match self.level {
            Level::Free => self.x[self.model.n_params()],
            Level::Fixed(c) => c,
            Level::Series(_) => unreachable!("the reference takes a constant level"),
        }
    }
}

impl<M: SpreadModel> LeastSquaresProblem<f64, Dyn, Dyn> for Reference<'_, M> {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, Dyn>;
    type ParameterStorage = Owned<f64, Dyn>;

    fn set_params(&mut self, x: &DVector<f64>) {
        self.x.copy_from(x);
    }

    fn params(&self) -> DVector<f64> {
        self.x.clone()
    }

    fn residuals(&self) -> Option<DVector<f64>> {
        let n = self.model.n_params();
        let at = self.model.at(&self.x.as_slice()[..n]).ok()?;
        let c = self.level_value();
        Some(DVector::from_iterator(
            self.samples.len(),
            self.samples
                .iter()
                .enumerate()
                .map(|(i, s)| self.model.eval_at(&at, i, s, None) - c),
        ))
    }

    fn jacobian(&self) -> Option<DMatrix<f64>> {
        let n = self.model.n_params();
        let at = self.model.at(&self.x.as_slice()[..n]).ok()?;
        let mut j = DMatrix::zeros(self.samples.len(), self.x.len());
        let mut g = vec![0.0; n];
        for (i, s) in self.samples.iter().enumerate() {
            self.model.eval_at(&at, i, s, Some(&mut g));
            for (k, v) in g.iter().enumerate() {
                j[(i, k)] = *v;
            }
            if self.level == Level::Free {
                j[(i, n)] = -1.0;
            }
        }
        Some(j)
    }
}

fn reference<'a, M: SpreadModel>(
    model: &'a M,
    samples: &'a [Vector3<f64>],
    level: Level<'a>,
    params: &[f64],
) -> Reference<'a, M> {
    let c = mean_value(model, params, samples, None).unwrap();
    let terms: &[f64] = if level == Level::Free { &[c] } else { &[] };
    Reference {
        model,
        samples,
        level,
        x: DVector::from_vec(solver_vector(params, terms)),
    }
}

fn check_jacobian<M: SpreadModel>(model: &M, level: Level<'_>, params: &[f64], what: &str) {
    // Table 1's 20 samples, and 17 to 19 of them: every count of samples left over in the
    // last group of four lanes (and of two).
    let table1 = crate::paper::table1();
    for n in [20, 19, 18, 17] {
        check_jacobian_on(model, level, params, &table1[..n], what);
    }
    #[cfg(target_arch = "x86_64")]
    if !std::arch::is_x86_feature_detected!("avx2") {
        eprintln!("{what}: this CPU has no AVX2: only the two-lane pass was checked");
    }
}

fn check_jacobian_on<M: SpreadModel>(
    model: &M,
    level: Level<'_>,
    params: &[f64],
    samples: &[Vector3<f64>],
    what: &str,
) {
    let mut problem = reference(model, samples, level, params);
    let analytic = problem.jacobian().unwrap();
    let numeric = levenberg_marquardt::differentiate_numerically(&mut problem).unwrap();
    for c in 0..analytic.ncols() {
        let scale = analytic.column(c).amax().max(1e-12);
        let err = (analytic.column(c) - numeric.column(c)).amax() / scale;
        assert!(
            err < 1e-6,
            "{what}: column {c} differs by {err:e} (relative)"
        );
    }
    // And the one-pass sums are JᵀJ and Jᵀr of that Jacobian, in two lanes and in the
    // CPU's own (four with AVX2).
    let jtj = analytic.transpose() * &analytic;
    let r = problem.residuals().unwrap();
    let jtr = analytic.transpose() * &r;
    // ... also summed in blocks in parts on threads, as a long pass is.
    for (two, split) in [
        (true, None),
        (false, None),
        (true, Some(2)),
        (false, Some(7)),
    ] {
        crate::solve::lm::FORCE_TWO_LANES.with(|f| f.set(two));
        crate::parallel::force_parts(split, 8);
        let sums = pass(model, samples, level, problem.x.as_slice(), None).unwrap();
        crate::solve::lm::FORCE_TWO_LANES.with(|f| f.set(false));
        crate::parallel::force_parts(None, 0);
        check_sums(&sums, &jtj, &jtr, what);
        // Σr² and the variance too (the blocks' Σr and Σr² added)
        let n = r.len() as f64;
        let ssr = r.norm_squared();
        let variance = ssr / n - (r.sum() / n).powi(2);
        assert!(
            (sums.ssr - ssr).abs() <= 1e-9 * ssr.max(1e-300),
            "{what}: Σr² {} against {ssr}",
            sums.ssr
        );
        assert!(
            (sums.variance - variance).abs() <= 1e-9 * (ssr / n).max(1e-300),
            "{what}: variance {} against {variance}",
            sums.variance
        );
        // ... and through a left-out mask (a robust refit's), the sums of the kept samples
        // (these models read no per-sample term, so the copy's renumbering is harmless)
        let mask: Vec<bool> = (0..samples.len())
            .map(|i| i % 3 == 1 || i + 1 == samples.len())
            .collect();
        let kept = crate::solve::robust::kept(samples, &mask);
        crate::solve::lm::FORCE_TWO_LANES.with(|f| f.set(two));
        crate::parallel::force_parts(split, 8);
        let masked = pass(model, samples, level, problem.x.as_slice(), Some(&mask)).unwrap();
        crate::solve::lm::FORCE_TWO_LANES.with(|f| f.set(false));
        crate::parallel::force_parts(None, 0);
        let copied = pass(model, &kept, level, problem.x.as_slice(), None).unwrap();
        let near = |a: f64, b: f64| (a - b).abs() <= 1e-9 * a.abs().max(b.abs()).max(1e-9);
        assert_eq!(masked.p, copied.p, "{what}");
        for a in 0..masked.p {
            assert!(
                near(masked.jtr[a], copied.jtr[a]),
                "{what}: masked Jᵀr[{a}]"
            );
            for b in 0..masked.p {
                assert!(
                    near(masked.jtj[a][b], copied.jtj[a][b]),
                    "{what}: masked JᵀJ[{a}][{b}]"
                );
            }
        }
        assert!(
            near(masked.ssr, copied.ssr) && near(masked.variance, copied.variance),
            "{what}: masked Σr², variance"
        );
    }
}

fn check_sums(sums: &crate::solve::lm::Pass, jtj: &DMatrix<f64>, jtr: &DVector<f64>, what: &str) {
    for a in 0..sums.p {
        assert!(
            (sums.jtr[a] - jtr[a]).abs() <= 1e-9 * jtr.amax().max(1.0),
            "{what}: Jᵀr[{a}]"
        );
        for b in 0..sums.p {
            assert!(
                (sums.jtj[a][b] - jtj[(a, b)]).abs() <= 1e-9 * jtj.amax(),
                "{what}: JᵀJ[{a}][{b}]"
            );
        }
    }
}

#[test]
fn analytic_jacobians_match_finite_differences() {
    let angles = MagnitudeModel::for_kind(OrthogonalityModelKind::Angles, false);
    let p = [0.01, -0.013, -0.002];
    check_jacobian(&angles, Level::Free, &p, "angles");
    check_jacobian(&angles, Level::Fixed(49000.0), &p, "angles, reference");
    let full = MagnitudeModel::for_kind(OrthogonalityModelKind::Full, false);
    let p = [0.01, -0.013, -0.002, 1.01, 0.99, -300.0, 250.0, 120.0];
    check_jacobian(&full, Level::Free, &p, "full");
    let full_ref = MagnitudeModel::for_kind(OrthogonalityModelKind::Full, true);
    let p = [
        0.01, -0.013, -0.002, 1.01, 0.99, 1.003, -300.0, 250.0, 120.0,
    ];
    check_jacobian(&full_ref, Level::Fixed(49000.0), &p, "full, reference");
    // A turn about Z fixes kx alone: ky is then the first free gain (and with a reference, ky
    // and kz are; or kx and kz), so a gain's column must be its own axis's, not its place's.
    use crate::model::sensor::OrthoParam;
    let ky_free = full.without(&[OrthoParam::Gain(0)]);
    let p = [0.01, -0.013, -0.002, 0.99, -300.0, 250.0, 120.0];
    check_jacobian(&ky_free, Level::Free, &p, "full, kx fixed");
    for fixed in [0, 1] {
        let two_free = full_ref.without(&[OrthoParam::Gain(fixed)]);
        let p = [0.01, -0.013, -0.002, 0.99, 1.003, -300.0, 250.0, 120.0];
        check_jacobian(
            &two_free,
            Level::Fixed(49000.0),
            &p,
            "full, reference, one gain fixed",
        );
    }
    check_jacobian(&VerticalModel, Level::Free, &[0.005, -0.002], "tilt");
}

/// One pass's normal equations (`JᵀJ`, `Jᵀr`, `Σr²`, the variance), summed in blocks (of 64
/// samples here), have the same bits in 1, 2, 3 or 7 parts: for the narrow and the wide
/// models, a free and a fixed level, through a mask or not, in two lanes and in the CPU's own;
/// and so does the mean of the model's value (the free level's start).
#[test]
fn the_normal_equations_have_the_same_bits_in_any_number_of_parts() {
    let samples = crate::simulate::simulate(&crate::simulate::SimulationOptions {
        samples: 3001,
        noise_nt: 2.0,
        ..crate::simulate::SimulationOptions::default()
    })
    .unwrap();
    let mask: Vec<bool> = (0..samples.len())
        .map(|i| i % 7 == 2 || (500..620).contains(&i))
        .collect();
    let angles = MagnitudeModel::for_kind(OrthogonalityModelKind::Angles, false);
    let full = MagnitudeModel::for_kind(OrthogonalityModelKind::Full, false);
    let p_angles = [0.01, -0.013, -0.002, 49_000.0];
    let p_full = [
        0.01, -0.013, -0.002, 1.01, 0.99, -300.0, 250.0, 120.0, 49_000.0,
    ];
    for two in [false, true] {
        for left_out in [None, Some(&mask[..])] {
            for (model, x) in [(&angles, &p_angles[..]), (&full, &p_full[..])] {
                let n = model.n_params();
                for level in [Level::Free, Level::Fixed(49_000.0)] {
                    crate::parallel::same_in_any_parts(64, || {
                        crate::solve::lm::FORCE_TWO_LANES.with(|f| f.set(two));
                        let sums = pass(model, &samples, level, x, left_out).unwrap();
                        crate::solve::lm::FORCE_TWO_LANES.with(|f| f.set(false));
                        sums
                    });
                }
                crate::parallel::same_in_any_parts(64, || {
                    mean_value(model, &x[..n], &samples, left_out).unwrap()
                });
            }
        }
    }
    // the values' check, a fault in a later block
    let mut faulty = samples.clone();
    faulty[2000].y = f64::NAN;
    faulty[2500] = Vector3::zeros();
    let fine = crate::parallel::same_in_any_parts(64, || check_samples(&samples, "m", 2, 1e6));
    assert!(fine.is_ok(), "{fine:?}");
    let nan = crate::parallel::same_in_any_parts(64, || check_samples(&faulty, "m", 2, 1e6));
    assert!(
        matches!(nan, Err(FitError::NonFinite { index: 2001, .. })),
        "{nan:?}"
    );
}

fn agree_with_minpack<M: SpreadModel>(
    model: &M,
    samples: &[Vector3<f64>],
    level: Level<'_>,
    start: &[f64],
    what: &str,
) {
    let solver = Solver {
        method: Method::Lm,
        lm: &LmSettings::default(),
        cg: &PaperCgOptions::default(),
        max_condition: 1e6,
    };
    let kinds = vec![ParamKind::Offset; start.len()];
    let ours = run_method(
        &solver,
        &Problem {
            model,
            samples,
            left_out: None,
            level,
            start,
            kinds: &kinds,
        },
    )
    .unwrap();
    let (theirs, report) =
        LevenbergMarquardt::new().minimize(reference(model, samples, level, start));
    assert!(
        report.termination.was_successful(),
        "{what}: {:?}",
        report.termination
    );
    for (k, (a, b)) in ours.params.iter().zip(theirs.x.iter()).enumerate() {
        assert!(
            (a - b).abs() <= 1e-9 * b.abs().max(1.0),
            "{what}: parameter {k}: ours {a}, MINPACK {b}"
        );
    }
}

#[test]
fn one_pass_lm_agrees_with_minpack() {
    let t1 = crate::paper::table1();
    let angles = MagnitudeModel::for_kind(OrthogonalityModelKind::Angles, false);
    agree_with_minpack(&angles, &t1, Level::Free, &[0.0; 3], "angles, Table 1");
    let full = MagnitudeModel::for_kind(OrthogonalityModelKind::Full, false);
    agree_with_minpack(
        &full,
        &t1,
        Level::Free,
        &[0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0],
        "full, Table 1",
    );
    let full_ref = MagnitudeModel::for_kind(OrthogonalityModelKind::Full, true);
    agree_with_minpack(
        &full_ref,
        &t1,
        Level::Fixed(49390.0),
        &[0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0],
        "full with reference, Table 1",
    );
    agree_with_minpack(
        &VerticalModel,
        &crate::paper::table2(),
        Level::Free,
        &[0.0, 0.0],
        "tilt, Table 2",
    );
}

/// The one-pass survey refuses what the sample-by-sample checks refuse, with the same
/// error and the first sample at fault, an infinite limit included.
#[test]
fn the_value_checks_name_the_first_sample_at_fault() {
    let ok = Vector3::new(1.0, 2.0, 3.0);
    for (bad, limit) in [
        (Vector3::new(f64::NAN, 0.0, 1.0), 1e6),
        (Vector3::new(0.0, f64::NEG_INFINITY, 1.0), 1e6),
        (Vector3::new(0.0, f64::INFINITY, 1.0), f64::INFINITY),
        (Vector3::new(0.0, 1.0, 2e6), 1e6),
    ] {
        let samples = [ok, ok, bad, ok, bad];
        let err = check_values(&samples, limit).unwrap_err();
        let index = match err {
            FitError::NonFinite { index, .. } | FitError::ImplausibleValue { index, .. } => index,
            other => panic!("{other:?}"),
        };
        assert_eq!(index, 3, "{bad:?}");
    }
    assert!(check_values(&[ok; 4], f64::INFINITY).is_ok());
    let zero = check_samples(&[ok, ok, Vector3::zeros(), ok, ok], "m", 2, 1e6);
    assert!(
        matches!(zero, Err(FitError::ZeroSample { index: 3 })),
        "{zero:?}"
    );
    // The same when the survey is made in blocks in parts (a long run's) and the fault is
    // in a later part (samples 9 to 16, the second of three).
    crate::parallel::force_parts(Some(3), 8);
    let mut long = vec![ok; 20];
    long[14] = Vector3::new(f64::NAN, 0.0, 1.0);
    let nan = check_values(&long, 1e6);
    long[14] = Vector3::zeros();
    let zero = check_samples(&long, "m", 2, 1e6);
    let fine = check_samples(&[ok; 20], "m", 2, 1e6);
    crate::parallel::force_parts(None, 0);
    assert!(
        matches!(nan, Err(FitError::NonFinite { index: 15, .. })),
        "{nan:?}"
    );
    assert!(
        matches!(zero, Err(FitError::ZeroSample { index: 15 })),
        "{zero:?}"
    );
    assert!(fine.is_ok());
}

#[test]
fn condition_number_sees_a_degenerate_problem() {
    let samples = crate::paper::table2();
    // A level turn determines the tilt well...
    let good = pass(
        &VerticalModel,
        &samples,
        Level::Free,
        &[0.0, 0.0, 35000.0],
        None,
    )
    .unwrap();
    assert!(good.condition_number() < 2.0, "{}", good.condition_number());
    // ...but not the full orthogonality model (no attitude has Z horizontal).
    let full = MagnitudeModel::for_kind(OrthogonalityModelKind::Full, false);
    let bad = pass(
        &full,
        &samples,
        Level::Free,
        &[0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 49000.0],
        None,
    )
    .unwrap();
    assert!(bad.condition_number() > 1e5, "{}", bad.condition_number());
}
