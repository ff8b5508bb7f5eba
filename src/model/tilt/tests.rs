use super::*;

/// The survey of a long turn is made in blocks, in parts: its extremes and azimuth gap are
/// one pass's exactly, its sums to rounding. The extremes of |H| and Bz all lie in the second
/// half (samples 1000 on), so that a merge that kept the earlier blocks' would be seen.
#[test]
fn the_turn_survey_in_blocks_equals_one_pass() {
    let samples: Vec<Vector3<f64>> = (0..2000)
        .map(|i| {
            let f = f64::from(i);
            let a = (0.15 * f).to_radians(); // 300° of the turn: a gap of 60°
            let swing = if i >= 1000 { (f / 7.0).sin() } else { 0.0 };
            let h = 20_000.0 + 3000.0 * swing;
            Vector3::new(h * a.cos(), h * a.sin(), 40_000.0 + 3000.0 * swing)
        })
        .collect();
    let c = OrthogonalityModel::angles(0.6, -0.8, -0.1)
        .correction_matrix()
        .unwrap();
    let o = Vector3::new(-30.0, 20.0, 10.0);
    let one = TurnSurvey::of(&samples, None, &c, &o);
    crate::parallel::force_parts(Some(2), 64);
    let two = TurnSurvey::of(&samples, None, &c, &o);
    crate::parallel::force_parts(None, 0);
    assert_eq!(one.horizontal_ptp_nt, two.horizontal_ptp_nt);
    assert_eq!(one.bz_ptp_nt, two.bz_ptp_nt);
    assert_eq!(one.gap, two.gap);
    assert!(one.gap.0 > 59.0 && one.gap.0 < 61.0, "{:?}", one.gap);
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * a.abs().max(1.0);
    assert!(close(one.horizontal_mean_nt, two.horizontal_mean_nt));
    assert!(close(one.total_mean_nt, two.total_mean_nt));
    assert!(close(one.information, two.information));
    assert_eq!(one.moments.n, two.moments.n);
    assert!((one.moments.mean - two.moments.mean).norm() <= 1e-9);
    assert!(
        (one.moments.scatter - two.moments.scatter).norm() <= 1e-9 * one.moments.scatter.norm()
    );
}

/// The survey's sums in lanes (two, and four with AVX2) are those of one sample at a
/// time (the sums to rounding, the extremes and azimuth bins exactly), with a mask that
/// leaves out samples inside groups of lanes, a length that is no multiple of four, and
/// a sample on the vertical (no azimuth).
#[test]
fn the_turn_sums_in_lanes_are_those_of_one_sample_at_a_time() {
    let mut samples: Vec<Vector3<f64>> = (0..1003)
        .map(|i| {
            let a = (0.33 * f64::from(i)).to_radians();
            let h = 20_000.0 + 500.0 * (f64::from(i) / 9.0).sin();
            Vector3::new(h * a.cos(), h * a.sin(), 40_000.0 + 50.0 * a.sin())
        })
        .collect();
    samples[500] = Vector3::new(0.0, 0.0, 45_000.0);
    let mut mask = vec![false; samples.len()];
    for i in [0, 5, 6, 7, 13, 998, 1002] {
        mask[i] = true;
    }
    let c = OrthogonalityModel::angles(0.6, -0.8, -0.1)
        .correction_matrix()
        .unwrap();
    let o = Vector3::new(-30.0, 20.0, 10.0);
    for left_out in [None, Some(&mask[..])] {
        // one sample at a time
        let mut sums = MomentSums::default();
        let mut bins = AzimuthBins::new();
        let (mut h_sum, mut total, mut trig) = (0.0, 0.0, [0.0; 5]);
        let (mut h, mut z) = (Vec::new(), Vec::new());
        for (i, raw) in samples.iter().enumerate() {
            if !crate::solve::robust::is_kept(left_out, i) {
                continue;
            }
            sums.add(raw);
            let v = c * (raw - o);
            let hv = v.xy().norm();
            (h_sum, total) = (h_sum + hv, total + v.norm());
            h.push(hv);
            z.push(v.z);
            if hv > 0.0 {
                let (cos, sin) = (v.x / hv, v.y / hv);
                for (t, x) in trig
                    .iter_mut()
                    .zip([cos, sin, cos * cos, cos * sin, sin * sin])
                {
                    *t += x;
                }
            }
            bins.add_at(AzimuthBins::diamond(v.x, v.y), v.x, v.y);
        }
        let one = sums.finish();
        let extremes = |v: &[f64]| {
            let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
            (lo, v.iter().copied().fold(f64::NEG_INFINITY, f64::max))
        };
        let mut lanes = vec![("two", turn_sums_lanes::<2>(&samples, left_out, &c, &o))];
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2 (checked above).
            lanes.push(("four", unsafe {
                turn_sums_avx2(&samples, left_out, &c, &o)
            }));
        }
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * a.abs().max(1.0);
        for (name, t) in lanes {
            let what = format!("{name} lanes, mask {}", left_out.is_some());
            assert_eq!(t.moments.n, one.n, "{what}");
            assert!((t.moments.mean - one.mean).norm() <= 1e-9, "{what}");
            assert!(
                (t.moments.scatter - one.scatter).norm() <= 1e-9 * one.scatter.norm(),
                "{what}"
            );
            assert!(close(t.h_sum, h_sum) && close(t.total_sum, total), "{what}");
            assert!(
                t.trig.iter().zip(&trig).all(|(a, b)| close(*a, *b)),
                "{what}"
            );
            assert_eq!((t.h_lo, t.h_hi), extremes(&h), "{what}");
            assert_eq!((t.z_lo, t.z_hi), extremes(&z), "{what}");
            assert_eq!(t.bins.lo, bins.lo, "{what}");
            assert_eq!(t.bins.hi, bins.hi, "{what}");
        }
    }
}

/// The turn's survey (moments, extremes, bins, trigonometric sums), the peak to peak of the
/// corrected Bz and the residuals, in blocks of 64 samples, have the same bits in 1, 2, 3 or 7
/// parts, through a mask or not, in two lanes and in the CPU's own; so does the whole tilt fit,
/// robust trimming on.
#[test]
fn the_turn_passes_have_the_same_bits_in_any_number_of_parts() {
    let sensor = OrthogonalityModel::angles(0.6, -0.8, -0.1);
    let mut turn = crate::simulate::simulate(&crate::simulate::SimulationOptions {
        run: crate::simulate::RunKind::LevelTurn,
        samples: 3001,
        orthogonality: sensor,
        tilt: TiltAngles {
            theta_deg: 0.3,
            phi_deg: -0.2,
        },
        noise_nt: 2.0,
        seed: 3,
        ..crate::simulate::SimulationOptions::default()
    })
    .unwrap();
    for i in [17, 1300, 2999] {
        turn[i].z += 900.0;
    }
    let mask: Vec<bool> = (0..turn.len()).map(|i| i % 5 == 1).collect();
    let c = sensor.correction_matrix().unwrap();
    let o = Vector3::new(-30.0, 20.0, 10.0);
    for two in [false, true] {
        for left_out in [None, Some(&mask[..])] {
            crate::parallel::same_in_any_parts(64, || {
                crate::solve::lm::FORCE_TWO_LANES.with(|f| f.set(two));
                let survey = TurnSurvey::of(&turn, left_out, &c, &o);
                crate::solve::lm::FORCE_TWO_LANES.with(|f| f.set(false));
                survey
            });
            crate::parallel::same_in_any_parts(64, || {
                crate::solve::stats::range_where(&turn, left_out, |b| b.z - 0.01 * b.x)
            });
        }
    }
    let options = TiltOptions {
        orthogonality: Some(sensor),
        ..TiltOptions::default()
    };
    let fit = crate::parallel::same_in_any_parts(64, || fit_tilt(&turn, &options).unwrap());
    assert_eq!(fit.outliers.len(), 3);
}

/// A robust round's refit reads the turn through its mask: the same fit as the samples
/// kept, copied and fitted without robust trimming (to rounding: the blocks cut the copy
/// elsewhere), in one block and in blocks in 2 and 7 parts; its sample count is the kept ones'.
#[test]
fn a_refit_through_the_mask_is_the_fit_of_the_kept_samples() {
    let mut turn = crate::simulate::test_turn(OrthogonalityModel::angles(0.6, -0.8, -0.1));
    let spikes = [17, 300, 555];
    for &i in &spikes {
        turn[i].z += 900.0;
    }
    let kept: Vec<Vector3<f64>> = (0..turn.len())
        .filter(|i| !spikes.contains(i))
        .map(|i| turn[i])
        .collect();
    let mut plain = TiltOptions::default();
    plain.robust.enabled = false;
    for split in [None, Some(2), Some(7)] {
        crate::parallel::force_parts(split, 64);
        for method in [Method::ClosedForm, Method::Lm] {
            let options = TiltOptions {
                method,
                ..TiltOptions::default()
            };
            let robust = fit_tilt(&turn, &options).unwrap();
            let want = fit_tilt(
                &kept,
                &TiltOptions {
                    method,
                    ..plain.clone()
                },
            )
            .unwrap();
            let found: Vec<usize> = robust.outliers.iter().map(|o| o.sample - 1).collect();
            assert_eq!(found, spikes, "{method:?} {split:?}");
            assert_eq!(robust.report.samples, kept.len());
            let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * b.abs().max(1e-12);
            assert!(close(robust.angles.theta_deg, want.angles.theta_deg));
            assert!(close(robust.angles.phi_deg, want.angles.phi_deg));
            // σ and the spread after come from the smallest eigenvalue, (2 nT)² beside
            // (3·10⁴ nT)²: the order of the sums moves them by ~10⁻⁸ of themselves
            let near = |a: f64, b: f64| (a - b).abs() <= 1e-6 * b.abs();
            assert!(near(robust.std_err.theta_deg, want.std_err.theta_deg));
            assert!(close(robust.vertical_nt, want.vertical_nt));
            assert!(near(robust.report.after.std_nt, want.report.after.std_nt));
            assert!(close(robust.report.after.ptp_nt, want.report.after.ptp_nt));
            assert!(close(
                robust.report.before.ptp_nt,
                want.report.before.ptp_nt
            ));
        }
        crate::parallel::force_parts(None, 0);
    }
    // The survey through the mask, with a correction, equals the kept copy's.
    let mask: Vec<bool> = (0..turn.len()).map(|i| spikes.contains(&i)).collect();
    let c = OrthogonalityModel::angles(0.6, -0.8, -0.1)
        .correction_matrix()
        .unwrap();
    let o = Vector3::new(-30.0, 20.0, 10.0);
    let masked = TurnSurvey::of(&turn, Some(&mask), &c, &o);
    let copied = TurnSurvey::of(&kept, None, &c, &o);
    assert_eq!(masked.moments.n, kept.len());
    assert_eq!(masked.horizontal_ptp_nt, copied.horizontal_ptp_nt);
    assert_eq!(masked.bz_ptp_nt, copied.bz_ptp_nt);
    assert_eq!(masked.gap, copied.gap);
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs().max(1.0);
    assert!(close(masked.horizontal_mean_nt, copied.horizontal_mean_nt));
    assert!(close(masked.total_mean_nt, copied.total_mean_nt));
    assert!(close(masked.information, copied.information));
    // Too few kept samples are refused with the kept count.
    let few: Vec<bool> = (0..turn.len()).map(|i| i >= 3).collect();
    let e = fit_tilt_all(&turn, Some(&few), None, &plain).unwrap_err();
    assert!(
        matches!(
            e,
            FitError::TooFewSamples {
                need: 4,
                got: 3,
                ..
            }
        ),
        "{e:?}"
    );
    // A kept sample that is all zeros is refused with its number in the whole run.
    let mut left_out = vec![false; turn.len()];
    left_out[3] = true;
    turn[5] = Vector3::zeros();
    let e = fit_tilt_all(&turn, Some(&left_out), None, &plain).unwrap_err();
    assert!(matches!(e, FitError::ZeroSample { index: 6 }), "{e:?}");
}

/// The chart series, made one sample at a time, are the corrections applied to the whole
/// turn, to the bit, with and without an orthogonality model.
#[test]
fn the_chart_series_are_the_corrections_of_each_sample() {
    let raw = crate::paper::table2();
    let t = TiltAngles {
        theta_deg: 0.31,
        phi_deg: -0.09,
    };
    let mut m = OrthogonalityModel::angles(0.6, -0.8, -0.1);
    m.offsets_nt = [-30.0, 20.0, 10.0];
    for model in [None, Some(&m)] {
        let b = model.map_or_else(|| raw.clone(), |m| m.correct(&raw).unwrap());
        let series = t.series(model, &raw, 35_000.0).unwrap();
        assert_eq!(series.corrected, t.correct(&b));
        assert_eq!(series.azimuth_deg, crate::model::geometry::azimuths_deg(&b));
        for (i, b) in b.iter().enumerate() {
            let v = series.corrected[i];
            assert_eq!(series.bz_before_nt[i], b.z);
            assert_eq!(series.bz_after_nt[i], v.z);
            assert_eq!(series.residual_nt[i], v.z - 35_000.0);
        }
    }
}

#[test]
fn paper_worked_example_of_eq_1() {
    // The paper: B0 = (20000, 26000, 35000) nT gives (19816, 26000, 35104) for θ = 0.3°,
    // and (20000, 25816, 35136) for φ = 0.3°.
    let b0 = [Vector3::new(20000.0, 26000.0, 35000.0)];
    let r = TiltAngles {
        theta_deg: 0.3,
        phi_deg: 0.0,
    }
    .distort(&b0)[0];
    assert_eq!(
        (r.x.round(), r.y.round(), r.z.round()),
        (19816.0, 26000.0, 35104.0)
    );
    let r = TiltAngles {
        theta_deg: 0.0,
        phi_deg: 0.3,
    }
    .distort(&b0)[0];
    assert_eq!(
        (r.x.round(), r.y.round(), r.z.round()),
        (20000.0, 25816.0, 35136.0)
    );
}

#[test]
fn eq_2_is_the_inverse_of_eq_1() {
    let t = TiltAngles {
        theta_deg: 0.7,
        phi_deg: -0.4,
    };
    let p = t.correction_matrix() * t.sensor_matrix();
    assert!((p - Matrix3::identity()).norm() < 1e-15);
}
