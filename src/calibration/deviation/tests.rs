use super::*;
use crate::calibration::pipeline::{calibrate, CalibrateOptions, CalibrationInput, StepInput};
use crate::model::orthogonality::OrthogonalityModelKind;
use crate::simulate::{simulate, RunKind, SimulationOptions};
use crate::{CalibrationDocument, OrthogonalityModel};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

/// The injected deviation: A..E, degrees.
const TRUE: [f64; 5] = [0.5, -1.2, 0.8, 0.3, -0.4];

fn injected(h: f64) -> f64 {
    design(h).dot(&SVector::from(TRUE))
}

fn within_3_sigma(card: &DeviationCard) {
    let got = [card.a_deg, card.b_deg, card.c_deg, card.d_deg, card.e_deg];
    for k in 0..5 {
        let z = (got[k] - TRUE[k]) / card.std_err[k];
        assert!(
            z.abs() < 3.0,
            "coefficient {k}: {} ± {} against {} ({z:.1} sigma)",
            got[k],
            card.std_err[k],
            TRUE[k]
        );
    }
}

#[test]
fn the_card_recovers_injected_coefficients_within_3_sigma() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let noise = Normal::new(0.0, 0.1).unwrap();
    let reference: Vec<f64> = (0..36).map(|i| f64::from(i) * 10.0 + 3.0).collect();
    // Measured headings counted from 0, near 360 for small headings: the wrap must not split.
    let measured: Vec<f64> = reference
        .iter()
        .map(|&h| (h + injected(h) + noise.sample(&mut rng)).rem_euclid(360.0))
        .collect();
    let card = deviation_card(&measured, &reference).unwrap();
    println!(
        "card: A {:.3} ± {:.3}, B {:.3} ± {:.3}, C {:.3} ± {:.3}, D {:.3} ± {:.3}, E {:.3} ± {:.3}; residual rms {:.3}°, worst residual {:.3}°, worst error {:.3}° at {:.1}°, condition {:.2}",
        card.a_deg, card.std_err[0], card.b_deg, card.std_err[1], card.c_deg, card.std_err[2],
        card.d_deg, card.std_err[3], card.e_deg, card.std_err[4], card.residual_rms_deg,
        card.worst_residual_deg, card.worst_error_deg, card.worst_error_heading_deg,
        card.condition_number
    );
    within_3_sigma(&card);
    assert!((card.residual_rms_deg - 0.1).abs() < 0.03);
    assert!((card.condition_number - 2.0).abs() < 1e-9);
    // The worst error is the largest |curve| over the circle.
    let worst = (0..3600)
        .map(|k| injected(f64::from(k) * 0.1).abs())
        .fold(0.0, f64::max);
    assert!((card.worst_error_deg - worst).abs() < 0.1, "{worst}");
    assert_eq!(card.table.len(), 24);
    assert_eq!(card.table[1].0, 15.0);
    assert!((card.table[6].1 - injected(90.0)).abs() < 0.1);
    assert_eq!(card.measured_heading, MeasuredHeading::Given);
}

#[test]
fn a_constant_near_180_degrees_does_not_split_the_differences() {
    let reference: Vec<f64> = (0..12).map(|i| f64::from(i) * 30.0).collect();
    let measured: Vec<f64> = reference
        .iter()
        .map(|&h| h + 179.5 + injected(h) - TRUE[0])
        .collect();
    let card = deviation_card(&measured, &reference).unwrap();
    assert!(
        (wrap_deg(card.a_deg - 179.5)).abs() < 1e-9,
        "{}",
        card.a_deg
    );
    assert!((card.b_deg - TRUE[1]).abs() < 1e-9 && (card.e_deg - TRUE[4]).abs() < 1e-9);
}

#[test]
fn refusals_are_plain_messages() {
    let five = [0.0, 72.0, 144.0, 216.0, 288.0];
    assert_eq!(
        deviation_card(&five, &five).unwrap_err(),
        "a deviation card needs at least 6 reference headings (5 coefficients and a degree of freedom), got 5"
    );
    assert_eq!(
        deviation_card(&five, &five[..4]).unwrap_err(),
        "5 measured headings for 4 reference headings"
    );
    let quarter: Vec<f64> = (0..10).map(|i| f64::from(i) * 10.0).collect();
    let err = deviation_card(&quarter, &quarter).unwrap_err();
    assert!(
        err.starts_with("the reference headings do not spread over the circle (condition number "),
        "{err}"
    );
    assert!(
        err.ends_with(" of the card's normal matrix, at most 10 accepted): take headings all the way round, every 45° or closer"),
        "{err}"
    );
    let reference: Vec<f64> = (0..12).map(|i| f64::from(i) * 30.0).collect();
    let opposite: Vec<f64> = reference.iter().map(|h| 360.0 - h).collect();
    assert_eq!(
        deviation_card(&opposite, &reference).unwrap_err(),
        "the measured headings do not follow the reference headings (agreement 0.00 of their differences, at least 0.5 needed): are the references those of these samples, in the same order?"
    );
    let mut bad = reference.clone();
    bad[2] = f64::NAN;
    assert_eq!(
        deviation_card(&bad, &reference).unwrap_err(),
        "measured heading 3 is not a finite number (NaN)"
    );
}

/// The condition numbers [`DeviationOptions::max_condition`] documents.
#[test]
fn condition_numbers_of_partial_turns() {
    let cond = |sweep: f64, n: usize| {
        let h: Vec<f64> = (0..n).map(|i| sweep * i as f64 / (n - 1) as f64).collect();
        deviation_card_with(
            &h,
            &h,
            &DeviationOptions {
                max_condition: f64::MAX,
                ..DeviationOptions::default()
            },
        )
        .unwrap()
        .condition_number
    };
    let even = |n: usize| {
        let h: Vec<f64> = (0..n).map(|i| 360.0 * i as f64 / n as f64).collect();
        deviation_card(&h, &h).unwrap().condition_number
    };
    let got = [
        even(6),
        even(8),
        cond(300.0, 12),
        cond(270.0, 12),
        cond(240.0, 12),
        cond(180.0, 12),
    ];
    println!("condition numbers: even 6 {:.2}, even 8 {:.2}, 12 over 300° {:.2}, 270° {:.2}, 240° {:.2}, 180° {:.1}", got[0], got[1], got[2], got[3], got[4], got[5]);
    assert!((got[0] - 2.0).abs() < 1e-9 && (got[1] - 2.0).abs() < 1e-9);
    for (g, want) in got[2..].iter().zip([3.16, 6.69, 18.1, 260.0]) {
        assert!((g / want - 1.0).abs() < 0.05, "{got:?}");
    }
}

fn sections(
    o: OrthogonalityModel,
    e: crate::model::orthogonality::OrthogonalityStdErr,
    t: TiltAngles,
    te: crate::model::tilt::TiltStdErr,
) -> (OrthogonalitySection, TiltSection) {
    // A real document's sections, with the parameters and errors replaced.
    let cal = pipeline_calibration(None);
    let mut os = cal.document.orthogonality.unwrap();
    let mut ts = cal.document.tilt.unwrap();
    (os.alpha_deg, os.beta_deg, os.gamma_deg) = (o.alpha_deg, o.beta_deg, o.gamma_deg);
    (os.gains, os.offsets_nt, os.model) = (o.gains, o.offsets_nt, o.kind);
    os.std_err = e;
    (ts.theta_deg, ts.phi_deg, ts.std_err) = (t.theta_deg, t.phi_deg, te);
    (os, ts)
}

#[test]
fn heading_error_of_an_offsets_uncertainty_is_sigma_over_h_times_sine() {
    // Moving the X offset by δ moves Bx by −δ: the azimuth a turns by δ·sin(a)/H.
    let e = crate::model::orthogonality::OrthogonalityStdErr {
        offsets_nt: [10.0, 0.0, 0.0],
        ..Default::default()
    };
    let (o, t) = sections(
        OrthogonalityModel::identity(OrthogonalityModelKind::Full),
        e,
        TiltAngles::default(),
        crate::model::tilt::TiltStdErr::default(),
    );
    let h = 20000.0;
    let turn: Vec<Vector3<f64>> = (0..36)
        .map(|i| {
            let a = f64::from(i * 10).to_radians();
            Vector3::new(h * a.cos(), h * a.sin(), 35000.0)
        })
        .collect();
    let he = heading_error(&o, &t, &turn, &DeviationOptions::default()).unwrap();
    assert_eq!(he.azimuth_deg.len(), 36);
    for (a, s) in he.azimuth_deg.iter().zip(&he.sigma_deg) {
        let want = (10.0 / h * a.to_radians().sin().abs()).to_degrees();
        assert!((s - want).abs() < 1e-6, "at {a}: {s} against {want}");
    }
    assert!((he.max_deg - (10.0 / h).to_degrees()).abs() < 1e-6);
    assert!((he.rms_deg - (10.0 / h).to_degrees() / 2f64.sqrt()).abs() < 1e-6);
    assert!(he.residual_horizontal_std_nt < 1e-9 && he.residual_deg < 1e-9);
    assert!((he.horizontal_nt - h).abs() < 1e-9 && (he.vertical_nt - 35000.0).abs() < 1e-9);
}

#[test]
fn heading_error_of_a_tilt_uncertainty_grows_with_the_dip() {
    // θ tilts X towards Z: the corrected Bx moves by V·δθ, so the heading by V·δθ·sin(a)/H.
    let (o, t) = sections(
        OrthogonalityModel::identity(OrthogonalityModelKind::Angles),
        crate::model::orthogonality::OrthogonalityStdErr::default(),
        TiltAngles::default(),
        crate::model::tilt::TiltStdErr {
            theta_deg: 0.01,
            phi_deg: 0.0,
        },
    );
    let (h, v) = (20000.0, 45000.0);
    let turn: Vec<Vector3<f64>> = (0..8)
        .map(|i| {
            let a = f64::from(i * 45).to_radians();
            Vector3::new(h * a.cos(), h * a.sin(), v)
        })
        .collect();
    let he = heading_error(&o, &t, &turn, &DeviationOptions::default()).unwrap();
    let want = 0.01 * v / h;
    assert!(
        (he.max_deg / want - 1.0).abs() < 1e-3,
        "{} {want}",
        he.max_deg
    );
}

/// The orthogonality step's samples of the pipeline tests: 200 attitudes of `sensor`.
fn attitudes_of(sensor: OrthogonalityModel) -> Vec<Vector3<f64>> {
    simulate(&SimulationOptions {
        samples: 200,
        orthogonality: sensor,
        seed: 3,
        ..SimulationOptions::default()
    })
    .unwrap()
}

/// Both steps simulated, the turn with reference headings whose compass deviation is
/// [`TRUE`], and reference noise of `noise_deg`.
fn pipeline_calibration(noise_deg: Option<f64>) -> crate::calibration::pipeline::Calibration {
    let sensor = OrthogonalityModel::angles(0.6, -0.8, -0.1);
    let tilt = TiltAngles {
        theta_deg: 0.3,
        phi_deg: -0.2,
    };
    let ortho = attitudes_of(sensor);
    let turn_options = SimulationOptions {
        run: RunKind::LevelTurn,
        samples: 72,
        orthogonality: sensor,
        tilt,
        seed: 4,
        ..SimulationOptions::default()
    };
    let turn = simulate(&turn_options).unwrap();
    // The same turn, level and noise-free: the true azimuth of each sample.
    let level = simulate(&SimulationOptions {
        orthogonality: OrthogonalityModel::identity(OrthogonalityModelKind::Angles),
        tilt: TiltAngles::default(),
        noise_nt: 0.0,
        ..turn_options
    })
    .unwrap();
    // The sensor turns against its azimuth (the field stays, the sensor turns): its heading
    // is 360° − azimuth. The reference H the compass reads as H + δ(H): solved by iteration.
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let noise = Normal::new(0.0, noise_deg.unwrap_or(0.0)).unwrap();
    let reference: Vec<f64> = crate::model::geometry::azimuths_deg(&level)
        .iter()
        .map(|a| {
            let m = 360.0 - a;
            let mut h = m;
            for _ in 0..20 {
                h = m - injected(h);
            }
            (h + noise.sample(&mut rng)).rem_euclid(360.0)
        })
        .collect();
    calibrate(
        &CalibrationInput {
            orthogonality: Some(StepInput::new(&ortho)),
            tilt: Some(StepInput {
                heading_deg: noise_deg.map(|_| &reference[..]),
                ..StepInput::new(&turn)
            }),
            ..CalibrationInput::default()
        },
        &CalibrateOptions::default(),
    )
    .unwrap()
}

#[test]
fn the_pipeline_puts_the_card_and_the_heading_error_in_the_document() {
    let cal = pipeline_calibration(Some(0.2));
    let doc = &cal.document;
    let card = doc.deviation.as_ref().expect("a deviation card");
    let he = doc.heading_error.as_ref().expect("a heading error");
    println!(
        "pipeline card: A {:.3} ± {:.3}, B {:.3} ± {:.3}, C {:.3} ± {:.3}, D {:.3} ± {:.3}, E {:.3} ± {:.3}; residual rms {:.3}°, worst error {:.3}° at {:.1}°",
        card.a_deg, card.std_err[0], card.b_deg, card.std_err[1], card.c_deg, card.std_err[2],
        card.d_deg, card.std_err[3], card.e_deg, card.std_err[4], card.residual_rms_deg,
        card.worst_error_deg, card.worst_error_heading_deg
    );
    println!(
        "heading error: rms {:.4}°, max {:.4}° from the standard errors; {:.4}° from the residuals (H {:.0} nT, spread {:.2} nT)",
        he.rms_deg, he.max_deg, he.residual_deg, he.horizontal_nt, he.residual_horizontal_std_nt
    );
    assert_eq!(card.measured_heading, MeasuredHeading::ReversedAzimuth);
    assert_eq!(card.headings, 72);
    within_3_sigma(card);
    assert!((card.residual_rms_deg - 0.2).abs() < 0.05);
    assert_eq!(he.azimuth_deg.len(), 36);
    assert!(he.max_deg > 0.0 && he.max_deg < 0.05, "{}", he.max_deg);
    assert!(he.residual_deg > 0.0 && he.residual_deg < 0.01);
    // The document round-trips through its JSON, card and heading error included.
    let json = doc.to_json();
    assert!(json.contains("\"deviation\"") && json.contains("\"heading_error\""));
    assert!(json.contains("\"measured_heading\": \"reversed-azimuth\""));
    assert_eq!(&CalibrationDocument::from_json(&json).unwrap(), doc);
    // Without headings: the heading error, no card, and neither key in the file.
    let plain = pipeline_calibration(None);
    assert!(plain.document.deviation.is_none() && plain.document.heading_error.is_some());
    let value: serde_json::Value = serde_json::from_str(&plain.document.to_json()).unwrap();
    assert!(value.get("deviation").is_none());
}

#[test]
fn a_card_the_turn_cannot_give_is_a_warning_not_a_failure() {
    let (t1, t2) = (crate::paper::table1(), crate::paper::table2());
    let headings = [0.0; 30];
    let cal = calibrate(
        &CalibrationInput {
            orthogonality: Some(StepInput::new(&t1)),
            tilt: Some(StepInput {
                heading_deg: Some(&headings[..29]),
                ..StepInput::new(&t2)
            }),
            ..CalibrationInput::default()
        },
        &CalibrateOptions::default(),
    )
    .unwrap();
    assert!(cal.document.deviation.is_none());
    let warning = "no deviation card: 29 reference headings for 30 samples";
    assert!(cal
        .document
        .tilt
        .unwrap()
        .warnings
        .iter()
        .any(|w| w == warning));
    assert!(cal
        .tilt
        .unwrap()
        .report
        .warnings
        .iter()
        .any(|w| w == warning));
}

#[test]
fn the_heading_error_from_the_raw_turn_equals_that_of_the_corrected_turn() {
    // A turn with a spike the tilt fit leaves out: the pipeline's heading error comes from the
    // raw samples in one pass (outliers skipped) without headings, from the corrected turn with
    // them; both must equal heading_error of the corrected turn without the outlier. Run in
    // one block and in blocks in 2 and 7 parts.
    let sensor = OrthogonalityModel::angles(0.6, -0.8, -0.1);
    let mut turn = crate::simulate::test_turn(sensor);
    turn[100].x += 4000.0;
    let ortho = attitudes_of(sensor);
    let headings: Vec<f64> = crate::model::geometry::azimuths_deg(&turn)
        .iter()
        .map(|a| 360.0 - a)
        .collect();
    for split in [None, Some(2), Some(7)] {
        crate::parallel::force_parts(split, 64);
        let run = |with_headings: bool| {
            calibrate(
                &CalibrationInput {
                    orthogonality: Some(StepInput::new(&ortho)),
                    tilt: Some(StepInput {
                        heading_deg: with_headings.then_some(&headings[..]),
                        ..StepInput::new(&turn)
                    }),
                    ..CalibrationInput::default()
                },
                &CalibrateOptions::default(),
            )
            .unwrap()
        };
        let (plain, carded) = (run(false), run(true));
        let doc = &plain.document;
        assert_eq!(plain.tilt.as_ref().unwrap().outliers.len(), 1);
        let corrected: Vec<Vector3<f64>> = doc
            .apply(&turn)
            .unwrap()
            .into_iter()
            .enumerate()
            .filter(|&(i, _)| i != 100)
            .map(|(_, b)| b)
            .collect();
        let want = heading_error(
            doc.orthogonality.as_ref().unwrap(),
            doc.tilt.as_ref().unwrap(),
            &corrected,
            &DeviationOptions::default(),
        )
        .unwrap();
        // The levels by plain sums, as the module's doc defines them: means, and the sample
        // standard deviation (n − 1) of the horizontal magnitude.
        let n = corrected.len() as f64;
        let h: Vec<f64> = corrected.iter().map(|b| b.x.hypot(b.y)).collect();
        let h_mean = h.iter().sum::<f64>() / n;
        let v_mean = corrected.iter().map(|b| b.z).sum::<f64>() / n;
        let h_std = (h.iter().map(|x| (x - h_mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
        assert!((want.horizontal_nt - h_mean).abs() < 1e-9 * h_mean);
        assert!((want.vertical_nt - v_mean).abs() < 1e-9 * v_mean.abs());
        assert!((want.residual_horizontal_std_nt - h_std).abs() < 1e-9 * h_std);
        for got in [&plain, &carded].map(|c| c.document.heading_error.clone().unwrap()) {
            let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * b.abs().max(1e-300);
            assert!(
                close(got.horizontal_nt, want.horizontal_nt),
                "{got:?} {want:?}"
            );
            assert!(close(got.vertical_nt, want.vertical_nt), "{got:?} {want:?}");
            assert!(
                close(
                    got.residual_horizontal_std_nt,
                    want.residual_horizontal_std_nt
                ),
                "{got:?} {want:?}"
            );
            assert!(close(got.rms_deg, want.rms_deg), "{got:?} {want:?}");
        }
        crate::parallel::force_parts(None, 0);
    }
}
