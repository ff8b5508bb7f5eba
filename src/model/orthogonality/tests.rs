//! The orthogonality fit's unit tests: the solver's start and fits through a mask.

mod start_tests {
    use super::super::start::{sphere_start, start_model};
    use super::super::*;
    use crate::model::sensor::MagnitudeModel;
    use crate::solve::fit::{run_method, Problem, Solver, SpreadFit};
    use crate::solve::solver::ParamKind;
    use crate::solve::solver::{Level, Method};

    /// LM from a start, on a constant free level: the fit and its iterations.
    fn lm_from(
        samples: &[Vector3<f64>],
        kind: OrthogonalityModelKind,
        start: &OrthogonalityModel,
    ) -> SpreadFit {
        let model = MagnitudeModel::for_kind(kind, false);
        let kinds: Vec<ParamKind> = model.free.iter().map(|p| p.kind()).collect();
        let start = model.params_of(start);
        let options = OrthogonalityOptions::default();
        let solver = Solver {
            method: Method::Lm,
            lm: &options.lm,
            cg: &options.paper_cg,
            max_condition: options.max_condition,
        };
        let problem = Problem {
            model: &model,
            samples,
            left_out: None,
            level: Level::Free,
            start: &start,
            kinds: &kinds,
        };
        run_method(&solver, &problem).unwrap()
    }

    /// The full-model sensor the tests simulate: non-orthogonal, with gains and offsets.
    pub(super) fn full_truth() -> OrthogonalityModel {
        OrthogonalityModel {
            kind: OrthogonalityModelKind::Full,
            alpha_deg: 0.6,
            beta_deg: -0.8,
            gamma_deg: -0.3,
            gains: [1.003, 0.996, 1.0],
            offsets_nt: [-330.0, -270.0, 200.0],
        }
    }

    #[test]
    fn the_algebraic_start_converges_in_two_passes_to_the_same_minimum() {
        let full_truth = full_truth();
        let simulated = |truth: OrthogonalityModel| {
            crate::simulate::simulate(&crate::simulate::SimulationOptions {
                samples: 10_000,
                orthogonality: truth,
                noise_nt: 1.0,
                seed: 3,
                ..crate::simulate::SimulationOptions::default()
            })
            .unwrap()
        };
        let full_data = simulated(full_truth);
        let angles_data = simulated(OrthogonalityModel::angles(0.6, -0.8, -0.3));
        // (model, data, what the two ends may differ by: relative, and in standard errors).
        // The angles model on the full sensor's readings is the wrong model (|B| std 283 nT
        // after it): its minimum is resolved only to what ftol = 1e-12 of Σr² resolves,
        // √(N·ftol) = 1e-4 standard errors, and both ends lie within that.
        let cases = [
            (OrthogonalityModelKind::Full, &full_data, 1e-9, 0.0),
            (OrthogonalityModelKind::Angles, &angles_data, 1e-9, 0.0),
            (OrthogonalityModelKind::Angles, &full_data, 0.0, 1e-4),
        ];
        for (kind, samples, relative, sigmas) in cases {
            let algebraic = start_model(samples, None, kind, None, Method::Lm, false);
            let sphere = sphere_start(samples, kind, None);
            assert_ne!(algebraic, sphere, "{kind:?}: the algebraic fit fell back");
            let new = lm_from(samples, kind, &algebraic);
            let old = lm_from(samples, kind, &sphere);
            eprintln!(
                "{kind:?} ({} truth): {} LM iterations from the sphere start, {} from the algebraic start",
                if std::ptr::eq(samples, &full_data) { "full" } else { "angles" },
                old.iterations,
                new.iterations
            );
            assert!(new.termination.was_successful(), "{:?}", new.termination);
            assert!(
                new.iterations <= 2,
                "{kind:?}: {} iterations from the algebraic start",
                new.iterations
            );
            // The minimum does not move.
            let pairs = new.params.iter().zip(&old.params).zip(&new.std_err);
            for (i, ((a, b), e)) in pairs.enumerate() {
                assert!(
                    (a - b).abs() <= relative * a.abs().max(b.abs()) + sigmas * e,
                    "{kind:?} parameter {i}: {a} from the algebraic start, {b} from the sphere's"
                );
            }
            assert!(
                (new.level - old.level).abs() <= 1e-9 * new.level,
                "{kind:?} level: {} from the algebraic start, {} from the sphere's",
                new.level,
                old.level
            );
        }
    }
}

mod mask_tests {
    use super::super::one_fit::fit_all;
    use super::super::session::session_level;
    use super::super::*;

    /// The refit through the left-out mask (the robust rounds' route for LM: no copy) equals
    /// the fit of a copy of the kept samples, whatever the model, a moving level, temperature
    /// terms, or the blocks' parts.
    #[test]
    fn a_refit_through_the_mask_is_the_fit_of_the_kept_samples() {
        let truth = super::start_tests::full_truth();
        let samples = crate::simulate::simulate(&crate::simulate::SimulationOptions {
            samples: 3001,
            orthogonality: truth,
            noise_nt: 1.0,
            seed: 5,
            ..crate::simulate::SimulationOptions::default()
        })
        .unwrap();
        let mask: Vec<bool> = (0..samples.len())
            .map(|i| i % 97 == 3 || i == 2999)
            .collect();
        let kept = crate::solve::robust::kept(&samples, &mask);
        let time: Vec<f64> = (0..samples.len()).map(|i| 0.5 * i as f64).collect();
        // a temperature that rises and falls (not with the time)
        let temperature: Vec<f64> = (0..samples.len())
            .map(|i| 20.0 + 5.0 * (i as f64 * 0.01).sin())
            .collect();
        let t0 = temperature.iter().sum::<f64>() / temperature.len() as f64;
        let dt: Vec<f64> = temperature.iter().map(|t| t - t0).collect();
        // an absolute reference series (the field's level, read by a scalar magnetometer)
        let reference: Vec<f64> = (0..samples.len())
            .map(|i| 48_000.0 + 3.0 * (i as f64 * 0.003).sin())
            .collect();
        let close = |a: f64, b: f64, what: &str, case: &str| {
            assert!(
                (a - b).abs() <= 1e-8 * a.abs().max(b.abs()).max(1e-9),
                "{case}: {what}: {a} through the mask, {b} on the copy"
            );
        };
        for split in [None, Some(2), Some(7)] {
            crate::parallel::force_parts(split, 64);
            // (what, model, a drift term, temperature terms, a reference series, the
            // comparison with the full model: the angles model's default)
            let cases = [
                ("angles", OrthogonalityModelKind::Angles, [false; 4]),
                (
                    "angles, compared",
                    OrthogonalityModelKind::Angles,
                    [false, false, false, true],
                ),
                ("full", OrthogonalityModelKind::Full, [false; 4]),
                (
                    "full, drift term",
                    OrthogonalityModelKind::Full,
                    [true, false, false, false],
                ),
                (
                    "full, temperature",
                    OrthogonalityModelKind::Full,
                    [false, true, false, false],
                ),
                (
                    "full, reference",
                    OrthogonalityModelKind::Full,
                    [false, false, true, false],
                ),
            ];
            for (case, model, [drift, thermal, referenced, compared]) in cases {
                let options = OrthogonalityOptions {
                    model,
                    drift_order: usize::from(drift),
                    compare_with_full: compared,
                    ..OrthogonalityOptions::default()
                };
                let session = Session {
                    time_s: (drift || referenced).then_some(&time[..]),
                    reference_nt: referenced.then_some(&reference[..]),
                    ..Session::default()
                };
                let series = session_level(samples.len(), &session, &options).unwrap();
                let d = thermal.then_some(&dt[..]);
                let masked =
                    fit_all(&samples, Some(&mask), None, series.as_ref(), d, &options).unwrap();
                let kept_dt = d.map(|d| crate::solve::robust::kept(d, &mask));
                let kept_series = series.as_ref().map(|s| s.subset(&mask));
                let copied = fit_all(
                    &kept,
                    None,
                    None,
                    kept_series.as_ref(),
                    kept_dt.as_deref(),
                    &options,
                )
                .unwrap();
                let case = format!("{case}, split {split:?}");
                assert_eq!(masked.report.samples, kept.len(), "{case}");
                assert_eq!(masked.report.samples, copied.report.samples, "{case}");
                assert_eq!(masked.report.iterations, copied.report.iterations, "{case}");
                assert_eq!(masked.report.warnings, copied.report.warnings, "{case}");
                let (a, b) = (&masked.model, &copied.model);
                for (what, x, y) in [
                    ("alpha", a.alpha_deg, b.alpha_deg),
                    ("beta", a.beta_deg, b.beta_deg),
                    ("gamma", a.gamma_deg, b.gamma_deg),
                    ("gain x", a.gains[0], b.gains[0]),
                    ("offset y", a.offsets_nt[1], b.offsets_nt[1]),
                    ("field", masked.field_nt, copied.field_nt),
                    (
                        "alpha sigma",
                        masked.std_err.alpha_deg,
                        copied.std_err.alpha_deg,
                    ),
                    (
                        "after",
                        masked.report.after.std_nt,
                        copied.report.after.std_nt,
                    ),
                    (
                        "before",
                        masked.report.before.std_nt,
                        copied.report.before.std_nt,
                    ),
                    (
                        "condition",
                        masked.report.condition_number,
                        copied.report.condition_number,
                    ),
                ] {
                    close(x, y, what, &case);
                }
                assert_eq!(masked.level_terms.len(), copied.level_terms.len(), "{case}");
                for (x, y) in masked.level_terms.iter().zip(&copied.level_terms) {
                    close(*x, *y, "level term", &case);
                }
                assert_eq!(masked.temperature.is_some(), thermal, "{case}");
                if let (Some(p), Some(q)) = (&masked.temperature, &copied.temperature) {
                    close(p.omega_nt_per_c[0], q.omega_nt_per_c[0], "omega x", &case);
                    close(
                        p.std_err.omega_nt_per_c[2],
                        q.std_err.omega_nt_per_c[2],
                        "omega z sigma",
                        &case,
                    );
                }
            }
            crate::parallel::force_parts(None, 0);
        }
        // the paper's CG is not run through a mask
        let cg = OrthogonalityOptions {
            method: Method::PaperCg,
            ..OrthogonalityOptions::default()
        };
        assert!(fit_all(&samples, Some(&mask), None, None, None, &cg).is_err());
    }
}

mod advice_tests {
    use super::super::one_fit::{gain_advice, GainFrame};

    /// A gain far from 1 names what can cause it: without a reference the gains are relative
    /// to Z's, so units and the reference field are never named.
    #[test]
    fn a_gain_far_from_1_names_the_axis_and_only_the_causes_the_model_allows() {
        assert_eq!(
            gain_advice(&[1.0, 1.25, 1.0], GainFrame { absolute: false, gauge: None }, 0.2),
            ["gain ky = 1.2500 is far from 1: the Y axis reads 25 % more than Z for the same field (the gains are relative to Z's, kz = 1); a different range setting or another kind of sensor on that axis?"]
        );
        assert!(gain_advice(
            &[1.1, 0.9, 1.0],
            GainFrame {
                absolute: false,
                gauge: None
            },
            0.2
        )
        .is_empty());
        assert_eq!(
            gain_advice(&[1.3, 1.32, 1.29], GainFrame { absolute: true, gauge: None }, 0.2),
            ["all three gains are far from 1 (kx 1.3000, ky 1.3200, kz 1.2900): the sensor reads 30 % more than the reference field on every axis; check the reference field and the units"]
        );
        assert_eq!(
            gain_advice(&[1.0, 0.7, 1.02], GainFrame { absolute: true, gauge: None }, 0.2),
            ["gain ky = 0.7000 is far from 1: the Y axis reads 30 % less than the reference field implies; a different range setting or another kind of sensor on that axis?"]
        );
        // A level turn: kx is fixed as the common scale, and ky is relative to it.
        assert_eq!(
            gain_advice(&[1.0, 1.25, 1.0], GainFrame { absolute: false, gauge: Some(0) }, 0.2),
            ["gain ky = 1.2500 is far from 1: the Y axis reads 25 % more than X for the same field (kx is fixed at 1 as the common scale of X and Y); a different range setting or another kind of sensor on that axis?"]
        );
    }
}

/// The orthogonality fit of the full model with robust trimming on (its checks, start, LM
/// passes, medians and masks), in blocks of 64 samples, has the same bits in 1, 2, 3 or 7
/// parts; so does the angles model's fit compared with the full one.
#[test]
fn the_orthogonality_fit_has_the_same_bits_in_any_number_of_parts() {
    use super::*;
    let mut samples = crate::simulate::simulate(&crate::simulate::SimulationOptions {
        samples: 3001,
        orthogonality: OrthogonalityModel {
            kind: OrthogonalityModelKind::Full,
            alpha_deg: 0.6,
            beta_deg: -0.8,
            gamma_deg: -0.1,
            gains: [1.003, 0.996, 1.0],
            offsets_nt: [-330.0, -270.0, 200.0],
        },
        noise_nt: 2.0,
        seed: 5,
        ..crate::simulate::SimulationOptions::default()
    })
    .unwrap();
    for i in [3, 1500, 2900] {
        samples[i].x += 700.0;
    }
    for (model, compare_with_full) in [
        (OrthogonalityModelKind::Full, false),
        (OrthogonalityModelKind::Angles, true),
    ] {
        let options = OrthogonalityOptions {
            model,
            compare_with_full,
            ..OrthogonalityOptions::default()
        };
        let fit = crate::parallel::same_in_any_parts(64, || {
            fit_orthogonality(&samples, &options).unwrap()
        });
        // (the angles model does not fit this sensor's gains and offsets: no outliers stand
        // out of its residuals)
        if model == OrthogonalityModelKind::Full {
            assert_eq!(fit.outliers.len(), 3);
        }
    }
}
