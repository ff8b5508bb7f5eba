//! Test bodies shared by the native suite (`tests/core.rs`) and the browser suite
//! (`tests/web.rs`, wasm32 in headless Chromium): the same assertions on both targets.
//! Each body panics on failure.
#![allow(dead_code)]

use fluxcal::{
    fit_orthogonality, fit_tilt, leave_one_out, paper, simulate, stats, CalibrationDocument,
    Method, OrthogonalityModel, OrthogonalityModelKind, OrthogonalityOptions, OrthogonalitySection,
    RunKind, SimulationOptions, TiltAngles, TiltOptions, TiltSection, Vector3,
};

fn close(what: &str, got: f64, want: f64, tol: f64) {
    assert!(
        (got - want).abs() <= tol,
        "{what}: got {got}, want {want} ± {tol}"
    );
}

fn magnitudes(b: &[Vector3<f64>]) -> Vec<f64> {
    b.iter().map(|v| v.norm()).collect()
}

/// Table 1, angles model: the paper's X = (0.5974, −0.7875, −0.1035) and |B| 269.8 → 37.5 nT.
pub fn paper_table1_angles_model() {
    let fit = fit_orthogonality(&paper::table1(), &OrthogonalityOptions::default()).unwrap();
    close("alpha_deg", fit.model.alpha_deg, 0.5974, 1e-3);
    close("beta_deg", fit.model.beta_deg, -0.7875, 1e-3);
    close("gamma_deg", fit.model.gamma_deg, -0.1035, 1e-3);
    close("std before", fit.report.before.std_nt, 269.8, 0.05);
    close("std after", fit.report.after.std_nt, 37.5, 0.05);
    close("ptp before", fit.report.before.ptp_nt, 807.6, 0.05);
    close("ptp after", fit.report.after.ptp_nt, 127.8, 0.05);
    assert!(
        fit.report.iterations <= 10,
        "{} iterations",
        fit.report.iterations
    );
    assert!(fit.report.termination.was_successful());
    assert_eq!(fit.report.samples, 20);
    // The paper's own angles give the same spread (its figures are the same minimum).
    let paper_after = stats::Spread::of(&magnitudes(
        &paper::PAPER_ORTHOGONALITY
            .correct(&paper::table1())
            .unwrap(),
    ));
    close("paper's std after", paper_after.std_nt, 37.5, 0.05);
    // And fluxcal tells the user the 3-angle model is absorbing offsets.
    assert!(
        fit.report
            .warnings
            .iter()
            .any(|w| w.contains("absorbing offsets")),
        "{:?}",
        fit.report.warnings
    );
}

/// Table 2: the true minimum of eq. (3) near (0.3128, −0.0937) deg, Bz ptp 389 → ~3 nT.
pub fn paper_table2_tilt_true_minimum() {
    let ortho = fit_orthogonality(&paper::table1(), &OrthogonalityOptions::default()).unwrap();
    for method in [Method::ClosedForm, Method::Lm, Method::PaperCg] {
        let fit = fit_tilt(
            &paper::table2(),
            &TiltOptions {
                orthogonality: Some(ortho.model),
                method,
                ..TiltOptions::default()
            },
        )
        .unwrap();
        close("theta_deg", fit.angles.theta_deg, 0.3128, 1e-3);
        close("phi_deg", fit.angles.phi_deg, -0.0937, 1e-3);
        close("Bz ptp before", fit.report.before.ptp_nt, 389.0, 0.5);
        assert!(fit.report.after.ptp_nt <= 3.5, "{:?}", fit.report.after);
        assert!(fit.report.after.std_nt <= 0.8, "{:?}", fit.report.after);
        assert!(fit.report.termination.was_successful(), "{method:?}");
        if method == Method::Lm {
            assert!(fit.report.iterations <= 10);
        }
        if method == Method::ClosedForm {
            assert_eq!(fit.report.iterations, 0);
            assert_eq!(fit.report.termination, fluxcal::Termination::ClosedForm);
            assert_eq!(fit.report.trace.len(), 1);
        }
        assert!(fit.report.warnings.is_empty(), "{:?}", fit.report.warnings);
    }
    // The paper's reported angles leave about 84 nT peak to peak.
    let b = ortho.model.correct(&paper::table2()).unwrap();
    let bz: Vec<f64> = paper::PAPER_TILT.correct(&b).iter().map(|v| v.z).collect();
    close("paper's Bz ptp", stats::peak_to_peak(&bz), 84.1, 0.5);
}

/// The paper's CG reaches the same minima and records its trace (Fig. 3).
pub fn paper_cg_reaches_the_minimum_with_a_trace() {
    let lm = fit_orthogonality(&paper::table1(), &OrthogonalityOptions::default()).unwrap();
    let cg = fit_orthogonality(
        &paper::table1(),
        &OrthogonalityOptions {
            method: Method::PaperCg,
            ..OrthogonalityOptions::default()
        },
    )
    .unwrap();
    close("alpha", cg.model.alpha_deg, lm.model.alpha_deg, 1e-4);
    close("beta", cg.model.beta_deg, lm.model.beta_deg, 1e-4);
    close("gamma", cg.model.gamma_deg, lm.model.gamma_deg, 1e-4);
    let trace = &cg.report.trace;
    assert_eq!(trace.len(), cg.report.iterations + 1);
    assert_eq!(trace[0].params, vec![0.0, 0.0, 0.0]);
    close(
        "trace start objective",
        trace[0].objective_nt2,
        269.76f64.powi(2),
        5.0,
    );
    close(
        "trace end objective",
        trace.last().unwrap().objective_nt2,
        cg.report.after.std_nt.powi(2),
        1e-6,
    );
    assert!(cg.report.iterations > 3, "the CG needs several steps");
}

/// The full model on Table 1: |B| std ≤ 1.8 nT and held-out RMS ≤ 4 nT (angles: ~47 nT).
pub fn paper_table1_full_model_and_held_out() {
    let options = OrthogonalityOptions {
        model: OrthogonalityModelKind::Full,
        ..OrthogonalityOptions::default()
    };
    let fit = fit_orthogonality(&paper::table1(), &options).unwrap();
    assert!(fit.report.after.std_nt <= 1.8, "{:?}", fit.report.after);
    assert!(fit.report.iterations <= 10);
    let held = leave_one_out(&paper::table1(), &options).unwrap();
    assert!(held.rms_nt <= 4.0, "held-out RMS {}", held.rms_nt);
    let angles = leave_one_out(&paper::table1(), &OrthogonalityOptions::default()).unwrap();
    close("angles held-out RMS", angles.rms_nt, 47.0, 2.0);
}

fn sensor(kind: OrthogonalityModelKind) -> OrthogonalityModel {
    match kind {
        OrthogonalityModelKind::Angles => OrthogonalityModel::angles(0.6, -0.8, -0.1),
        OrthogonalityModelKind::Full | OrthogonalityModelKind::Auto => OrthogonalityModel {
            kind,
            alpha_deg: 0.6,
            beta_deg: -0.8,
            gamma_deg: -0.1,
            gains: [1.003, 0.996, 1.0],
            offsets_nt: [-330.0, -270.0, 200.0],
        },
    }
}

/// Parameters of a fit as (name, estimate, standard error, truth).
fn ortho_params(
    fit: &fluxcal::OrthogonalityFit,
    truth: &OrthogonalityModel,
    gains: bool,
) -> Vec<(&'static str, f64, f64, f64)> {
    let (m, e) = (&fit.model, &fit.std_err);
    let mut p = vec![
        ("alpha_deg", m.alpha_deg, e.alpha_deg, truth.alpha_deg),
        ("beta_deg", m.beta_deg, e.beta_deg, truth.beta_deg),
        ("gamma_deg", m.gamma_deg, e.gamma_deg, truth.gamma_deg),
    ];
    if gains {
        for i in 0..3 {
            if e.gains[i] > 0.0 {
                p.push((
                    ["kx", "ky", "kz"][i],
                    m.gains[i],
                    e.gains[i],
                    truth.gains[i],
                ));
            }
            p.push((
                ["ox_nt", "oy_nt", "oz_nt"][i],
                m.offsets_nt[i],
                e.offsets_nt[i],
                truth.offsets_nt[i],
            ));
        }
    }
    p
}

fn ortho_case(
    kind: OrthogonalityModelKind,
    reference: bool,
    seed: u64,
    n: usize,
) -> (fluxcal::OrthogonalityFit, OrthogonalityModel) {
    let mut truth = sensor(kind);
    let field = [20000.0, 26000.0, 35000.0];
    if reference {
        truth.gains[2] = 1.002;
    }
    let raw = simulate(&SimulationOptions {
        run: RunKind::Attitudes,
        samples: n,
        field_nt: field,
        orthogonality: truth,
        noise_nt: 2.0,
        seed,
        ..SimulationOptions::default()
    })
    .unwrap();
    let f = Vector3::from(field).norm();
    let fit = fit_orthogonality(
        &raw,
        &OrthogonalityOptions {
            model: kind,
            reference_field_nt: reference.then_some(f),
            ..OrthogonalityOptions::default()
        },
    )
    .unwrap();
    (fit, truth)
}

/// Synthetic recovery: every estimate within 3 reported standard errors of the truth.
pub fn synthetic_recovery_orthogonality() {
    for (kind, reference) in [
        (OrthogonalityModelKind::Angles, false),
        (OrthogonalityModelKind::Full, false),
        (OrthogonalityModelKind::Full, true),
    ] {
        let (fit, truth) = ortho_case(kind, reference, 7, 200);
        let gains = kind == OrthogonalityModelKind::Full;
        for (name, est, se, t) in ortho_params(&fit, &truth, gains) {
            assert!(se > 0.0 && se.is_finite(), "{kind:?} {name}: se {se}");
            assert!(
                (est - t).abs() <= 3.0 * se,
                "{kind:?} ref={reference} {name}: {est} vs truth {t}, se {se}"
            );
        }
        // The residual is the noise: |B| std near the 2 nT per component.
        assert!(fit.report.after.std_nt < 2.6, "{:?}", fit.report.after);
    }
}

fn tilt_case(seed: u64, n: usize) -> (fluxcal::TiltFit, TiltAngles) {
    let ortho = sensor(OrthogonalityModelKind::Full);
    let truth = TiltAngles {
        theta_deg: 0.31,
        phi_deg: -0.09,
    };
    let raw = simulate(&SimulationOptions {
        run: RunKind::LevelTurn,
        samples: n,
        orthogonality: ortho,
        tilt: truth,
        noise_nt: 2.0,
        seed,
        ..SimulationOptions::default()
    })
    .unwrap();
    let fit = fit_tilt(
        &raw,
        &TiltOptions {
            orthogonality: Some(ortho),
            ..TiltOptions::default()
        },
    )
    .unwrap();
    (fit, truth)
}

/// Synthetic tilt recovery within 3 reported standard errors.
pub fn synthetic_recovery_tilt() {
    let (fit, truth) = tilt_case(11, 60);
    for (name, est, se, t) in [
        (
            "theta",
            fit.angles.theta_deg,
            fit.std_err.theta_deg,
            truth.theta_deg,
        ),
        (
            "phi",
            fit.angles.phi_deg,
            fit.std_err.phi_deg,
            truth.phi_deg,
        ),
    ] {
        assert!(se > 0.0);
        assert!((est - t).abs() <= 3.0 * se, "{name}: {est} vs {t}, se {se}");
    }
}

/// A level turn of `n` evenly spaced positions (or the first `keep` of them), seeded, through
/// the full orthogonality model; the truth is (0.31, −0.09) deg.
fn level_turn(seed: u64, n: usize, keep: usize, noise_nt: f64) -> Vec<Vector3<f64>> {
    let mut raw = simulate(&SimulationOptions {
        run: RunKind::LevelTurn,
        samples: n,
        orthogonality: sensor(OrthogonalityModelKind::Full),
        tilt: TILT_TRUTH,
        noise_nt,
        seed,
        ..SimulationOptions::default()
    })
    .unwrap();
    raw.truncate(keep);
    raw
}

const TILT_TRUTH: TiltAngles = TiltAngles {
    theta_deg: 0.31,
    phi_deg: -0.09,
};

fn tilt_options(method: Method) -> TiltOptions {
    TiltOptions {
        orthogonality: Some(sensor(OrthogonalityModelKind::Full)),
        method,
        ..TiltOptions::default()
    }
}

fn within_3_sigma(what: &str, fit: &fluxcal::TiltFit) {
    for (name, est, se, t) in [
        (
            "theta",
            fit.angles.theta_deg,
            fit.std_err.theta_deg,
            TILT_TRUTH.theta_deg,
        ),
        (
            "phi",
            fit.angles.phi_deg,
            fit.std_err.phi_deg,
            TILT_TRUTH.phi_deg,
        ),
    ] {
        assert!(se > 0.0 && se.is_finite(), "{what} {name}: se {se}");
        assert!(
            (est - t).abs() <= 3.0 * se,
            "{what} {name}: {est} vs truth {t}, se {se}"
        );
    }
}

/// Turns judged by what they determine: 8 detents 45° apart, the classic 4 positions 90°
/// apart and a 300° sweep are fitted (the coarse ones with a warning); half and quarter turns
/// are refused with the largest gap named.
pub fn tilt_turns_judged_by_what_they_determine() {
    for (what, n, noise_nt) in [
        ("a level turn of 8 detents 45 deg apart", 8, 2.0),
        ("the classic 4-position turn", 4, 2.0),
    ] {
        let raw = level_turn(31, n, n, noise_nt);
        for method in [Method::ClosedForm, Method::Lm] {
            let fit = fit_tilt(&raw, &tilt_options(method)).unwrap();
            println!(
                "{what} ({method:?}): theta {:.5} ± {:.5} deg, phi {:.5} ± {:.5} deg, warnings {:?}",
                fit.angles.theta_deg,
                fit.std_err.theta_deg,
                fit.angles.phi_deg,
                fit.std_err.phi_deg,
                fit.report.warnings
            );
            within_3_sigma(what, &fit);
            let coarse = fit
                .report
                .warnings
                .iter()
                .filter(|w| w.starts_with("the turn has gaps of up to"))
                .collect::<Vec<_>>();
            assert_eq!(coarse.len(), 1, "{what}: {:?}", fit.report.warnings);
        }
    }
    let fit = fit_tilt(
        &level_turn(31, 8, 8, 2.0),
        &tilt_options(Method::ClosedForm),
    )
    .unwrap();
    assert_eq!(
        fit.report.warnings[0],
        "the turn has gaps of up to 45 deg in azimuth; theta and phi are determined, but a denser turn averages out more of the sensor's errors"
    );
    let fit = fit_tilt(
        &level_turn(31, 4, 4, 2.0),
        &tilt_options(Method::ClosedForm),
    )
    .unwrap();
    assert_eq!(
        fit.report.warnings,
        [
            "the turn has gaps of up to 90 deg in azimuth; theta and phi are determined, but a denser turn averages out more of the sensor's errors",
            "only 4 samples in the turn; the standard errors are rough",
        ]
    );
    // A dense turn has no such warning (Table 2: 36 positions 10 deg apart).
    let dense = fit_tilt(
        &level_turn(31, 36, 36, 2.0),
        &tilt_options(Method::ClosedForm),
    )
    .unwrap();
    assert!(
        dense.report.warnings.is_empty(),
        "{:?}",
        dense.report.warnings
    );
    // A 300° sweep (301 of 360 samples 1° apart) determines θ and φ.
    let sweep = fit_tilt(
        &level_turn(32, 360, 301, 2.0),
        &tilt_options(Method::ClosedForm),
    )
    .unwrap();
    within_3_sigma("a 300 deg sweep", &sweep);
    // Half and quarter turns do not.
    for (keep, want) in [
        (181, "the tilt run does not cover a full turn: there is a gap of 180 deg in azimuth between 172 deg and 352 deg, so theta and phi are not determined (turn information 0.07; a full turn has 0.50, at least 0.25 is needed); turn the sensor through a full 360 deg in even steps"),
        (91, "the tilt run does not cover a full turn: there is a gap of 270 deg in azimuth between 172 deg and 82 deg, so theta and phi are not determined (turn information 0.00; a full turn has 0.50, at least 0.25 is needed); turn the sensor through a full 360 deg in even steps"),
    ] {
        let raw = level_turn(32, 360, keep, 2.0);
        for method in [Method::ClosedForm, Method::Lm, Method::PaperCg] {
            let err = fit_tilt(&raw, &tilt_options(method)).unwrap_err();
            assert_eq!(err.kind(), "incomplete-turn");
            assert_eq!(err.to_string(), want, "{keep} samples, {method:?}");
        }
    }
}

/// The closed form, LM and the paper's CG reach the same minimum of eq. (3).
pub fn tilt_methods_agree() {
    let ortho = fit_orthogonality(&paper::table1(), &OrthogonalityOptions::default()).unwrap();
    let table2 = (
        "Table 2",
        paper::table2(),
        TiltOptions {
            orthogonality: Some(ortho.model),
            ..TiltOptions::default()
        },
    );
    let cases = [
        table2,
        (
            "36 positions",
            level_turn(41, 36, 36, 2.0),
            tilt_options(Method::ClosedForm),
        ),
        (
            "8 positions",
            level_turn(42, 8, 8, 2.0),
            tilt_options(Method::ClosedForm),
        ),
        (
            "4 positions",
            level_turn(43, 4, 4, 2.0),
            tilt_options(Method::ClosedForm),
        ),
        (
            "a 300 deg sweep",
            level_turn(44, 360, 301, 2.0),
            tilt_options(Method::ClosedForm),
        ),
    ];
    for (what, raw, options) in cases {
        let run = |method| {
            fit_tilt(
                &raw,
                &TiltOptions {
                    method,
                    ..options.clone()
                },
            )
            .unwrap()
        };
        let (closed, lm, cg_default) = (
            run(Method::ClosedForm),
            run(Method::Lm),
            run(Method::PaperCg),
        );
        // The paper's CG stops at a gradient of 1e-2 nT²/deg by default (about 1e-8 deg from
        // the minimum on Table 2); with a tighter stop it reaches the same minimum.
        let cg = fit_tilt(
            &raw,
            &TiltOptions {
                method: Method::PaperCg,
                paper_cg: fluxcal::PaperCgOptions {
                    epsilon: 1e-7,
                    ..fluxcal::PaperCgOptions::default()
                },
                ..options.clone()
            },
        )
        .unwrap();
        println!(
            "{what}: paper-cg at its default stop − closed ({:.1e}, {:.1e}) deg after {} iterations, {} with the tight stop",
            cg_default.angles.theta_deg - closed.angles.theta_deg,
            cg_default.angles.phi_deg - closed.angles.phi_deg,
            cg_default.report.iterations,
            cg.report.iterations,
        );
        println!(
            "{what}: closed form theta {:.9} ± {:.7} phi {:.9} ± {:.7} deg; lm − closed ({:.1e}, {:.1e}) deg; paper-cg − closed ({:.1e}, {:.1e}) deg",
            closed.angles.theta_deg,
            closed.std_err.theta_deg,
            closed.angles.phi_deg,
            closed.std_err.phi_deg,
            lm.angles.theta_deg - closed.angles.theta_deg,
            lm.angles.phi_deg - closed.angles.phi_deg,
            cg.angles.theta_deg - closed.angles.theta_deg,
            cg.angles.phi_deg - closed.angles.phi_deg,
        );
        let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
        assert!(cg.report.termination.was_successful(), "{what}");
        for other in [&lm, &cg] {
            let m = other.report.method;
            close(
                &format!("{what} {m:?} theta"),
                other.angles.theta_deg,
                closed.angles.theta_deg,
                1e-9,
            );
            close(
                &format!("{what} {m:?} phi"),
                other.angles.phi_deg,
                closed.angles.phi_deg,
                1e-9,
            );
        }
        assert!(
            rel(lm.std_err.theta_deg, closed.std_err.theta_deg) < 1e-6,
            "{what}"
        );
        assert!(
            rel(lm.std_err.phi_deg, closed.std_err.phi_deg) < 1e-6,
            "{what}"
        );
        assert!(
            (lm.correlation.matrix[0][1] - closed.correlation.matrix[0][1]).abs() < 1e-6,
            "{what}"
        );
        assert!(rel(lm.vertical_nt, closed.vertical_nt) < 1e-12, "{what}");
        assert!(
            rel(lm.report.condition_number, closed.report.condition_number) < 1e-6,
            "{what}: {} vs {}",
            lm.report.condition_number,
            closed.report.condition_number
        );
        for (name, a, b) in [
            (
                "before std",
                lm.report.before.std_nt,
                closed.report.before.std_nt,
            ),
            (
                "before ptp",
                lm.report.before.ptp_nt,
                closed.report.before.ptp_nt,
            ),
            (
                "after std",
                lm.report.after.std_nt,
                closed.report.after.std_nt,
            ),
            (
                "after ptp",
                lm.report.after.ptp_nt,
                closed.report.after.ptp_nt,
            ),
        ] {
            assert!(rel(a, b) < 1e-6, "{what} {name}: lm {a}, closed form {b}");
        }
        assert_eq!(lm.report.warnings, closed.report.warnings, "{what}");
    }
}

fn check_spread(what: &str, estimates: &[f64], reported: &[f64]) {
    let spread = stats::sample_std(estimates);
    let mean_se = stats::mean(reported);
    let ratio = mean_se / spread;
    println!(
        "{what}: reported se {mean_se:.3e}, Monte Carlo spread {spread:.3e}, ratio {ratio:.3}"
    );
    assert!(
        (0.7..=1.3).contains(&ratio),
        "{what}: reported se {mean_se:.3e} vs Monte Carlo spread {spread:.3e} (ratio {ratio:.3})"
    );
}

/// The reported standard errors agree with the Monte Carlo spread over 60 seeds within 30 %.
pub fn standard_errors_match_monte_carlo() {
    const SEEDS: u64 = 60;
    for (kind, reference) in [
        (OrthogonalityModelKind::Angles, false),
        (OrthogonalityModelKind::Full, false),
        (OrthogonalityModelKind::Full, true),
    ] {
        let gains = kind == OrthogonalityModelKind::Full;
        let runs: Vec<_> = (0..SEEDS)
            .map(|s| {
                let (fit, truth) = ortho_case(kind, reference, 1000 + s, 100);
                ortho_params(&fit, &truth, gains)
            })
            .collect();
        for k in 0..runs[0].len() {
            let est: Vec<f64> = runs.iter().map(|r| r[k].1).collect();
            let se: Vec<f64> = runs.iter().map(|r| r[k].2).collect();
            check_spread(
                &format!("{kind:?} ref={reference} {}", runs[0][k].0),
                &est,
                &se,
            );
        }
    }
    let runs: Vec<_> = (0..SEEDS).map(|s| tilt_case(2000 + s, 36).0).collect();
    let theta: Vec<f64> = runs.iter().map(|f| f.angles.theta_deg).collect();
    let theta_se: Vec<f64> = runs.iter().map(|f| f.std_err.theta_deg).collect();
    let phi: Vec<f64> = runs.iter().map(|f| f.angles.phi_deg).collect();
    let phi_se: Vec<f64> = runs.iter().map(|f| f.std_err.phi_deg).collect();
    check_spread("tilt theta", &theta, &theta_se);
    check_spread("tilt phi", &phi, &phi_se);
}

/// A calibration document survives JSON and applying it equals applying the fits.
pub fn document_round_trip() {
    let o = fit_orthogonality(
        &paper::table1(),
        &OrthogonalityOptions {
            model: OrthogonalityModelKind::Full,
            ..OrthogonalityOptions::default()
        },
    )
    .unwrap();
    let t = fit_tilt(
        &paper::table2(),
        &TiltOptions {
            orthogonality: Some(o.model),
            ..TiltOptions::default()
        },
    )
    .unwrap();
    let rejected = vec![fluxcal::table::RejectedLine {
        line: 7,
        reason: "column 2 (\"by\") is \"abc\", not a number".into(),
    }];
    let doc = CalibrationDocument::new(
        Some(OrthogonalitySection::from_fit(&o, None, rejected)),
        Some(TiltSection::from_fit(&t, vec![])),
    );
    let json = doc.to_json();
    let back = CalibrationDocument::from_json(&json).unwrap();
    assert_eq!(back, doc);
    let value: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(value["format"], "fluxcal/2");
    for key in [
        "model",
        "alpha_deg",
        "beta_deg",
        "gamma_deg",
        "gains",
        "offsets_nt",
        "std_err",
        "samples",
        "rejected_lines",
        "before",
        "after",
        "iterations",
        "termination",
        "warnings",
    ] {
        assert!(
            value["orthogonality"].get(key).is_some(),
            "orthogonality.{key}"
        );
    }
    for key in [
        "theta_deg",
        "phi_deg",
        "std_err",
        "samples",
        "rejected_lines",
        "before",
        "after",
        "iterations",
        "termination",
        "warnings",
    ] {
        assert!(value["tilt"].get(key).is_some(), "tilt.{key}");
    }
    assert_eq!(
        value["orthogonality"]["before"]["std_nt"],
        o.report.before.std_nt
    );
    let applied = back.apply(&paper::table2()).unwrap();
    let direct = t
        .angles
        .correct(&o.model.correct(&paper::table2()).unwrap());
    for (a, b) in applied.iter().zip(&direct) {
        assert!((a - b).norm() < 1e-9);
    }
    // The firmware form: one matrix and the offsets give the same corrected field.
    let (c, o) = back.combined_correction().unwrap();
    for (raw, a) in paper::table2().iter().zip(&applied) {
        assert!((c * (raw - o) - a).norm() < 1e-9);
    }
    let [x, y, z] = fluxcal::columns_from_vectors(&paper::table2());
    let [cx, cy, cz, total] = back.apply_to_columns(&x, &y, &z).unwrap();
    for (i, a) in applied.iter().enumerate() {
        assert!((Vector3::new(cx[i], cy[i], cz[i]) - a).norm() < 1e-9);
        assert!((total[i] - a.norm()).abs() < 1e-9);
    }
    let header = back.c_header().unwrap();
    assert!(header.contains("static const double FLUXCAL_MATRIX[3][3] = {"));
    assert!(header.contains(&format!("{:.17e}", c[(0, 0)])));
    assert!(header.contains(&format!("{:.17e}", o.x)));
}

/// Documents of another format, newer format, or broken JSON are refused with their reason.
pub fn document_refusals() {
    let cases = [
        (r#"{"format": "fluxcal/3", "orthogonality": null, "tilt": null}"#,
         "the calibration document is format fluxcal/3, newer than this fluxcal reads (fluxcal/2); update fluxcal"),
        (r#"{"orthogonality": null}"#,
         "this is not a fluxcal calibration document: it has no \"format\" field"),
        (r#"{"format": "magcal", "tilt": null}"#,
         "the calibration document's format is \"magcal\", not fluxcal/2"),
        (r#"{"format": "fluxcal/1", "orthogonality": null, "tilt": null}"#,
         "the calibration document holds neither an orthogonality nor a tilt correction"),
    ];
    for (text, want) in cases {
        assert_eq!(
            CalibrationDocument::from_json(text)
                .unwrap_err()
                .to_string(),
            want
        );
    }
    let truncated =
        CalibrationDocument::from_json(r#"{"format": "fluxcal/1", "tilt": {"theta_deg": 0.3"#)
            .unwrap_err()
            .to_string();
    assert!(
        truncated.starts_with("the calibration document is not valid JSON: EOF while parsing"),
        "{truncated}"
    );
    let bad =
        CalibrationDocument::from_json(r#"{"format": "fluxcal/1", "tilt": {"theta_deg": "x"}}"#)
            .unwrap_err()
            .to_string();
    assert!(
        bad.starts_with("the calibration document has a bad field: invalid type: string \"x\""),
        "{bad}"
    );
}

/// Bad inputs to the fits are refused with reasons a field engineer understands.
pub fn fit_refusals() {
    let t1 = paper::table1();
    let few = &t1[..3];
    assert_eq!(
        fit_orthogonality(few, &OrthogonalityOptions::default())
            .unwrap_err()
            .to_string(),
        "fewer samples than parameters: the angles model needs at least 5 samples, got 3"
    );
    let full = OrthogonalityOptions {
        model: OrthogonalityModelKind::Full,
        ..OrthogonalityOptions::default()
    };
    assert_eq!(
        fit_orthogonality(&t1[..8], &full).unwrap_err().to_string(),
        "fewer samples than parameters: the full model needs at least 10 samples, got 8"
    );
    let mut nan = t1.clone();
    nan[4].y = f64::NAN;
    assert_eq!(
        fit_orthogonality(&nan, &OrthogonalityOptions::default())
            .unwrap_err()
            .to_string(),
        "sample 5 has a non-finite value (NaN); remove it or fix the input"
    );
    // All attitudes in one plane (the sensor only turned about Z): once kx is fixed as the
    // common scale, the angles still cannot be told from the offsets.
    let flat = paper::table2();
    let err = fit_orthogonality(&flat, &full).unwrap_err().to_string();
    assert!(
        err.starts_with("the attitudes cover too little of the sphere to determine alpha_deg, beta_deg, ox_nt, oy_nt, oz_nt (variance inflated "),
        "{err}"
    );
    // The same point repeated: nothing to fit.
    let same = vec![t1[0]; 30];
    let err = fit_orthogonality(&same, &OrthogonalityOptions::default())
        .unwrap_err()
        .to_string();
    assert!(
        err.starts_with("the attitudes cover too little of the sphere"),
        "{err}"
    );
    assert_eq!(
        fit_orthogonality(
            &t1,
            &OrthogonalityOptions {
                reference_field_nt: Some(-5.0),
                ..OrthogonalityOptions::default()
            }
        )
        .unwrap_err()
        .to_string(),
        "the reference field must be a positive number of nT, got -5"
    );
    assert_eq!(
        fit_orthogonality(
            &t1,
            &OrthogonalityOptions {
                method: Method::PaperCg,
                ..full.clone()
            }
        )
        .unwrap_err()
        .to_string(),
        "the paper-cg method fits the paper's angles only; use --method lm for the full model"
    );

    assert_eq!(
        fit_orthogonality(
            &t1,
            &OrthogonalityOptions {
                method: Method::ClosedForm,
                ..OrthogonalityOptions::default()
            }
        )
        .unwrap_err()
        .to_string(),
        "invalid option: the closed-form method solves the tilt fit only; use --method lm or paper-cg for the orthogonality fit"
    );

    // Tilt: half a turn, a tumbling run, too few samples.
    let half: Vec<_> = paper::table2().into_iter().take(14).collect();
    assert_eq!(
        fit_tilt(&half, &TiltOptions::default())
            .unwrap_err()
            .to_string(),
        "the tilt run does not cover a full turn: there is a gap of 179 deg in azimuth between 159 deg and 338 deg, so theta and phi are not determined (turn information 0.08; a full turn has 0.50, at least 0.25 is needed); turn the sensor through a full 360 deg in even steps"
    );
    let err = fit_tilt(&t1, &TiltOptions::default())
        .unwrap_err()
        .to_string();
    assert!(
        err.starts_with("the tilt run is not a rotation about Z"),
        "{err}"
    );
    assert_eq!(
        fit_tilt(&paper::table2()[..3], &TiltOptions::default())
            .unwrap_err()
            .to_string(),
        "fewer samples than parameters: the tilt fit needs at least 4 samples, got 3"
    );
}

/// The real Earth-field check of the conventions: the worked example of eq. (1).
pub fn simulate_is_seeded() {
    let a = simulate(&SimulationOptions::default()).unwrap();
    let b = simulate(&SimulationOptions::default()).unwrap();
    assert_eq!(a, b);
    let c = simulate(&SimulationOptions {
        seed: 2,
        ..SimulationOptions::default()
    })
    .unwrap();
    assert_ne!(a, c);
    // An ideal noiseless sensor gives |B| equal to the field everywhere.
    let ideal = simulate(&SimulationOptions {
        noise_nt: 0.0,
        ..SimulationOptions::default()
    })
    .unwrap();
    for b in ideal {
        close(
            "|B|",
            b.norm(),
            Vector3::new(20000.0, 26000.0, 35000.0).norm(),
            1e-6,
        );
    }
}
