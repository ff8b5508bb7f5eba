use super::*;
use crate::model::orthogonality::{OrthogonalityModel, OrthogonalityModelKind};
use crate::model::tilt::TiltAngles;
use crate::{RunKind, SimulationOptions, TiltOptions};

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(f64::MIN_POSITIVE)
}

fn matrix_rel(a: &Matrix3<f64>, b: &Matrix3<f64>) -> f64 {
    (a - b).amax() / b.amax()
}

fn moments_of_corrected(
    raw: &[Vector3<f64>],
    model: &OrthogonalityModel,
) -> (TurnMoments, TurnMoments) {
    let c = model.correction_matrix().unwrap();
    let o = Vector3::from(model.offsets_nt);
    let direct = TurnMoments::of(&model.correct(raw).unwrap());
    (TurnMoments::of(raw).transformed(&c, &o), direct)
}

#[test]
fn paper_table2_matches_fit_tilt() {
    let ortho = crate::fit_orthogonality(&crate::paper::table1(), &Default::default())
        .unwrap()
        .model;
    let raw = crate::paper::table2();
    let c = ortho.correction_matrix().unwrap();
    let o = Vector3::from(ortho.offsets_nt);
    let closed = tilt_from_moments(&TurnMoments::of(&raw).transformed(&c, &o)).unwrap();
    let lm = crate::fit_tilt(
        &raw,
        &TiltOptions {
            orthogonality: Some(ortho),
            method: crate::Method::Lm,
            ..TiltOptions::default()
        },
    )
    .unwrap();
    println!(
        "closed form: theta {:.7} ± {:.7} deg, phi {:.7} ± {:.7} deg, min var {:.6} nT², Bz {:.4} nT",
        closed.theta_deg(),
        closed.theta_std_err_deg(),
        closed.phi_deg(),
        closed.phi_std_err_deg(),
        closed.min_variance_nt2,
        closed.vertical_nt
    );
    println!(
        "fit_tilt:    theta {:.7} ± {:.7} deg, phi {:.7} ± {:.7} deg, Bz {:.4} nT",
        lm.angles.theta_deg,
        lm.std_err.theta_deg,
        lm.angles.phi_deg,
        lm.std_err.phi_deg,
        lm.vertical_nt
    );
    let agreement = [
        rel(closed.theta_deg(), lm.angles.theta_deg),
        rel(closed.phi_deg(), lm.angles.phi_deg),
        rel(closed.theta_std_err_deg(), lm.std_err.theta_deg),
        rel(closed.phi_std_err_deg(), lm.std_err.phi_deg),
        rel(closed.vertical_nt, lm.vertical_nt),
    ];
    println!(
        "relative differences (theta, phi, se theta, se phi, Bz): {:?}",
        agreement.map(|d| format!("{d:.2e}"))
    );
    assert!((closed.theta_deg() - 0.31280).abs() < 1e-5, "{closed:?}");
    assert!((closed.phi_deg() - -0.09366).abs() < 1e-5, "{closed:?}");
    assert!(agreement.iter().all(|&d| d < 1e-6), "{agreement:?}");
    // The minimum variance is that of the corrected Bz at these angles.
    let angles = TiltAngles {
        theta_deg: closed.theta_deg(),
        phi_deg: closed.phi_deg(),
    };
    let bz: Vec<f64> = angles
        .correct(&ortho.correct(&raw).unwrap())
        .iter()
        .map(|v| v.z)
        .collect();
    let mean = bz.iter().sum::<f64>() / bz.len() as f64;
    let var = bz.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / bz.len() as f64;
    assert!(rel(closed.min_variance_nt2, var) < 1e-6, "{var}");
}

#[test]
fn transformed_moments_are_the_moments_of_the_corrected_samples() {
    let ortho = OrthogonalityModel {
        kind: OrthogonalityModelKind::Full,
        alpha_deg: 0.6,
        beta_deg: -0.8,
        gamma_deg: -0.1,
        gains: [1.02, 0.97, 1.0],
        offsets_nt: [120.0, -40.0, 7.0],
    };
    for raw in [
        crate::paper::table2(),
        crate::simulate(&SimulationOptions {
            run: RunKind::LevelTurn,
            samples: 500,
            orthogonality: ortho,
            tilt: TiltAngles {
                theta_deg: 0.4,
                phi_deg: -0.2,
            },
            ..SimulationOptions::default()
        })
        .unwrap(),
    ] {
        let (via, direct) = moments_of_corrected(&raw, &ortho);
        assert_eq!(via.n, direct.n);
        assert!(
            (via.mean - direct.mean).amax() <= 1e-9 * direct.mean.amax(),
            "{via:?} {direct:?}"
        );
        assert!(
            matrix_rel(&via.scatter, &direct.scatter) <= 1e-9,
            "{via:?} {direct:?}"
        );
    }
}

#[test]
fn push_and_merge_agree_with_one_pass() {
    let raw = crate::paper::table2();
    let whole = TurnMoments::of(&raw);
    let mut pushed = TurnMoments::default();
    for v in &raw {
        pushed.push(*v);
    }
    let merged = TurnMoments::of(&raw[..11]).merge(&TurnMoments::of(&raw[11..]));
    for m in [pushed, merged] {
        assert_eq!(m.n, whole.n);
        assert!((m.mean - whole.mean).amax() <= 1e-12 * whole.mean.amax());
        assert!(matrix_rel(&m.scatter, &whole.scatter) <= 1e-9, "{m:?}");
    }
    assert_eq!(TurnMoments::default().merge(&whole), whole);
}

#[test]
fn synthetic_level_turns_give_back_their_tilt() {
    let ortho = OrthogonalityModel::angles(0.5, -0.7, 0.2);
    let c = ortho.correction_matrix().unwrap();
    let o = Vector3::from(ortho.offsets_nt);
    for (samples, noise_nt, theta_deg, phi_deg, tol_deg) in [
        (8, 0.0, 0.3128, -0.0937, 1e-9),
        (4, 0.0, -0.7, 0.45, 1e-9),
        (8, 0.0, 2.0, -3.0, 1e-9),
        (360, 1.0, 0.25, 0.6, 0.01),
    ] {
        let raw = crate::simulate(&SimulationOptions {
            run: RunKind::LevelTurn,
            samples,
            orthogonality: ortho,
            tilt: TiltAngles { theta_deg, phi_deg },
            noise_nt,
            seed: 7,
            ..SimulationOptions::default()
        })
        .unwrap();
        let fit = tilt_from_moments(&TurnMoments::of(&raw).transformed(&c, &o)).unwrap();
        let what = format!("{samples} samples, noise {noise_nt} nT, ({theta_deg}, {phi_deg})");
        assert!(
            (fit.theta_deg() - theta_deg).abs() < tol_deg,
            "{what}: {fit:?}"
        );
        assert!((fit.phi_deg() - phi_deg).abs() < tol_deg, "{what}: {fit:?}");
        assert!((fit.vertical_nt - 35000.0).abs() < 1.0, "{what}: {fit:?}");
        if noise_nt > 0.0 {
            // Within three standard errors of the truth.
            assert!((fit.theta_deg() - theta_deg).abs() < 3.0 * fit.theta_std_err_deg());
            assert!((fit.phi_deg() - phi_deg).abs() < 3.0 * fit.phi_std_err_deg());
        }
    }
}

#[test]
fn samples_on_a_line_are_refused() {
    let line: Vec<Vector3<f64>> = (0..10)
        .map(|i| Vector3::new(20000.0, 26000.0, 35000.0) * (1.0 + 0.01 * f64::from(i)))
        .collect();
    let point = vec![Vector3::new(20000.0, 26000.0, 35000.0); 10];
    for samples in [line, point] {
        let err = tilt_from_moments(&TurnMoments::of(&samples)).unwrap_err();
        assert_eq!(
            err.to_string(),
            "the closed-form solver diverged after 0 iterations (the samples do not \
             determine the vertical: the two smallest eigenvalues of their covariance are \
             not separated (the samples lie on a line or at one point)); record one full \
             turn of the sensor about its vertical axis on a level base"
        );
    }
    assert!(matches!(
        tilt_from_moments(&TurnMoments::of(&crate::paper::table2()[..3])),
        Err(FitError::TooFewSamples {
            need: 4,
            got: 3,
            ..
        })
    ));
}

/// `cargo test --release --lib tilt_closed_form -- --ignored --nocapture`
#[test]
#[ignore = "timing, not a check"]
fn closed_form_against_fit_tilt_at_a_million_samples() {
    use std::time::Instant;
    let ortho = OrthogonalityModel::angles(0.5974, -0.7875, -0.1035);
    let raw = crate::simulate(&SimulationOptions {
        run: RunKind::LevelTurn,
        samples: 1_000_000,
        orthogonality: ortho,
        tilt: TiltAngles {
            theta_deg: 0.3,
            phi_deg: -0.1,
        },
        ..SimulationOptions::default()
    })
    .unwrap();
    let options = TiltOptions {
        orthogonality: Some(ortho),
        method: crate::Method::Lm,
        ..TiltOptions::default()
    };
    let best_of = |f: &dyn Fn()| {
        (0..3)
            .map(|_| {
                let t = Instant::now();
                f();
                t.elapsed().as_secs_f64()
            })
            .fold(f64::INFINITY, f64::min)
    };
    let c = ortho.correction_matrix().unwrap();
    let o = Vector3::from(ortho.offsets_nt);
    let closed = best_of(&|| {
        let m = TurnMoments::of(std::hint::black_box(&raw)).transformed(&c, &o);
        std::hint::black_box(tilt_from_moments(&m).unwrap());
    });
    let lm = best_of(&|| {
        std::hint::black_box(crate::fit_tilt(std::hint::black_box(&raw), &options).unwrap());
    });
    println!(
        "10^6 samples: fit_tilt takes {:.1} times as long as the closed form",
        lm / closed
    );
}

/// A simulated level turn of `samples` through `ortho`'s axes, θ 0.3°, φ −0.1°, 1 nT noise.
fn simulated_turn(
    ortho: crate::OrthogonalityModel,
    samples: usize,
    seed: u64,
) -> Vec<Vector3<f64>> {
    use crate::simulate::{simulate, RunKind, SimulationOptions};
    simulate(&SimulationOptions {
        run: RunKind::LevelTurn,
        samples,
        orthogonality: ortho,
        tilt: crate::model::tilt::TiltAngles {
            theta_deg: 0.3,
            phi_deg: -0.1,
        },
        noise_nt: 1.0,
        seed,
        ..SimulationOptions::default()
    })
    .unwrap()
}

#[test]
fn the_live_tilt_is_the_tilt_fit_of_the_same_turn() {
    use crate::model::tilt::{fit_tilt, TiltOptions};
    let ortho = crate::OrthogonalityModel::angles(0.6, -0.8, -0.1);
    let raw = simulated_turn(ortho, 360, 5);
    let mut live = LiveTilt::new();
    for v in &raw {
        live.push(v.x, v.y, v.z);
    }
    live.push(f64::NAN, 0.0, 0.0);
    assert_eq!((live.count(), live.rejected()), (360, 1));
    let e = live.estimate(Some(&ortho)).unwrap();
    let fit = fit_tilt(&ortho.correct(&raw).unwrap(), &TiltOptions::default()).unwrap();
    assert!((e.theta_deg - fit.angles.theta_deg).abs() < 1e-9, "{e:?}");
    assert!((e.phi_deg - fit.angles.phi_deg).abs() < 1e-9);
    assert!((e.theta_std_err_deg / fit.std_err.theta_deg - 1.0).abs() < 1e-6);
    assert!(
        (e.bz_std_nt / fit.report.after.std_nt - 1.0).abs() < 1e-6,
        "{e:?}"
    );
    assert!(LiveTilt::new().estimate(None).is_err());
}

/// A long turn's survey is made in blocks, in parts on threads: the same fit as one pass,
/// the extremes, the azimuth gap and the warnings exactly, the sums to rounding.
#[test]
fn the_tilt_fit_in_blocks_equals_one_pass() {
    use crate::model::tilt::{fit_tilt, TiltOptions};
    let ortho = crate::OrthogonalityModel::angles(0.6, -0.8, -0.1);
    // 2500 of the 3000 samples of a whole turn: 300° of it, the gap of 60° found from the
    // blocks' bins
    let mut raw = simulated_turn(ortho, 3000, 9);
    raw.truncate(2500);
    let options = TiltOptions {
        orthogonality: Some(ortho),
        ..TiltOptions::default()
    };
    let one = fit_tilt(&raw, &options).unwrap();
    crate::parallel::force_parts(Some(2), 64);
    let two = fit_tilt(&raw, &options);
    crate::parallel::force_parts(None, 0);
    let two = two.unwrap();
    assert!((one.angles.theta_deg - two.angles.theta_deg).abs() < 1e-12);
    assert!((one.angles.phi_deg - two.angles.phi_deg).abs() < 1e-12);
    assert!((one.std_err.theta_deg / two.std_err.theta_deg - 1.0).abs() < 1e-9);
    assert_eq!(one.report.before.ptp_nt, two.report.before.ptp_nt);
    assert_eq!(one.report.warnings, two.report.warnings);
    assert_eq!(one.outliers, two.outliers);
    assert!(
        one.report.warnings.iter().any(|w| w.contains("gap")),
        "{:?}",
        one.report.warnings
    );
}
