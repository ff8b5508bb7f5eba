//! The heading error the document reports, held to a Monte Carlo: seeded sessions of a known
//! full-model sensor, each calibrated by the one pipeline; at 36 azimuths a level field is put
//! through the true sensor and corrected back with the fitted document, and the rms of the true
//! heading errors over the sessions is compared with the rms of the σ the documents report.
#![cfg(not(target_arch = "wasm32"))]

use fluxcal::{
    calibrate, simulate, CalibrateOptions, CalibrationDocument, CalibrationInput,
    OrthogonalityModel, OrthogonalityModelKind, OrthogonalityOptions, RunKind, SimulationOptions,
    Site, StepInput, TiltAngles, Vector3,
};

/// Sessions per case: enough for the rms of the true errors to be known within about 7 %
/// (36 azimuths of 100 sessions, strongly correlated along the azimuth).
const SESSIONS: u64 = 100;
/// Noise of each component, nT.
const NOISE_NT: f64 = 5.0;
/// Samples of the level turn.
const TURN_SAMPLES: usize = 36;

fn sensor() -> OrthogonalityModel {
    OrthogonalityModel {
        kind: OrthogonalityModelKind::Full,
        alpha_deg: 0.22,
        beta_deg: -0.31,
        gamma_deg: 0.12,
        gains: [1.015, 0.992, 1.0],
        offsets_nt: [120.0, -85.0, 40.0],
    }
}

fn tilt() -> TiltAngles {
    TiltAngles {
        theta_deg: 0.3,
        phi_deg: -0.1,
    }
}

/// How the attitudes of the orthogonality step are taken.
#[derive(Clone, Copy)]
enum Case {
    /// 60 attitudes over the whole sphere, gains relative to Z.
    Sphere,
    /// 20 attitudes with the field in one hemisphere of the sensor (Z positive): the
    /// parameters are strongly correlated.
    Hemisphere,
    /// The same 20, with the field model's total field as the reference (all three gains).
    HemisphereWmm,
}

fn site() -> Site {
    Site::new(39.9, 116.4, 0.05).unwrap()
}

const DATE: &str = "2026-07-02";

/// One session's document.
fn session(case: Case, field_nt: [f64; 3], seed: u64) -> CalibrationDocument {
    let (attitudes, hemisphere) = match case {
        Case::Sphere => (60, false),
        Case::Hemisphere | Case::HemisphereWmm => (20, true),
    };
    // The field at each attitude in the sensor's ideal frame, then through the true sensor.
    let ideal = simulate(&SimulationOptions {
        run: RunKind::Attitudes,
        samples: attitudes,
        field_nt,
        noise_nt: 0.0,
        seed: 2 * seed,
        ..SimulationOptions::default()
    })
    .unwrap();
    let ideal: Vec<Vector3<f64>> = ideal
        .into_iter()
        .map(|b| if hemisphere && b.z < 0.0 { -b } else { b })
        .collect();
    let mut raw = sensor().distort(&ideal).unwrap();
    let noise = simulate(&SimulationOptions {
        run: RunKind::Attitudes,
        samples: attitudes,
        field_nt: [0.0; 3],
        noise_nt: NOISE_NT,
        seed: 2 * seed + 1,
        ..SimulationOptions::default()
    })
    .unwrap();
    for (r, e) in raw.iter_mut().zip(&noise) {
        *r += e;
    }
    let turn = simulate(&SimulationOptions {
        run: RunKind::LevelTurn,
        samples: TURN_SAMPLES,
        field_nt,
        orthogonality: sensor(),
        tilt: tilt(),
        noise_nt: NOISE_NT,
        seed: 1_000_000 + seed,
    })
    .unwrap();
    let wmm = matches!(case, Case::HemisphereWmm);
    calibrate(
        &CalibrationInput {
            orthogonality: Some(StepInput::new(&raw)),
            tilt: Some(StepInput::new(&turn)),
            ..CalibrationInput::default()
        },
        &CalibrateOptions {
            orthogonality: OrthogonalityOptions {
                model: OrthogonalityModelKind::Full,
                ..OrthogonalityOptions::default()
            },
            site: wmm.then(site),
            date: wmm.then(|| DATE.to_string()),
            field_model_reference: wmm,
            ..CalibrateOptions::default()
        },
    )
    .unwrap()
    .document
}

/// The true heading error of a document at azimuth `a` (degrees): a level field at that
/// azimuth through the true sensor (tilt, then orthogonality), corrected by the document.
fn true_error_deg(doc: &CalibrationDocument, field_nt: [f64; 3], a_deg: f64) -> f64 {
    let h = field_nt[0].hypot(field_nt[1]);
    let (s, c) = a_deg.to_radians().sin_cos();
    let level = Vector3::new(h * c, h * s, field_nt[2]);
    let raw = sensor().distort(&tilt().distort(&[level])).unwrap();
    let b = doc.apply(&raw).unwrap()[0];
    fluxcal::deviation::wrap_deg(b.y.atan2(b.x).to_degrees() - a_deg)
}

/// (reported σ rms, true error rms) over the sessions and the 36 azimuths, degrees.
fn spread(case: Case, field_nt: [f64; 3]) -> (f64, f64) {
    let (mut reported, mut truth, mut n) = (0.0, 0.0, 0usize);
    for seed in 0..SESSIONS {
        let doc = session(case, field_nt, seed);
        let he = doc.heading_error.as_ref().expect("a heading error");
        for (a, s) in he.azimuth_deg.iter().zip(&he.sigma_deg) {
            let e = true_error_deg(&doc, field_nt, *a);
            reported += s * s;
            truth += e * e;
            n += 1;
        }
    }
    let n = n as f64;
    ((reported / n).sqrt(), (truth / n).sqrt())
}

#[test]
fn the_reported_heading_error_matches_the_monte_carlo_spread() {
    let model = fluxcal::field_at(&site(), fluxcal::geomag::decimal_year(DATE).unwrap()).unwrap();
    let cases = [
        (
            "60 attitudes over the sphere",
            Case::Sphere,
            [20000.0, 26000.0, 35000.0],
        ),
        (
            "20 attitudes in one hemisphere (correlated parameters)",
            Case::Hemisphere,
            [20000.0, 26000.0, 35000.0],
        ),
        (
            "the same with the field model as the reference",
            Case::HemisphereWmm,
            [model.x_nt, model.y_nt, model.z_nt],
        ),
    ];
    eprintln!(
        "| case ({SESSIONS} seeded sessions, noise {NOISE_NT} nT) | reported heading σ (rms) | true error (rms) | ratio |"
    );
    eprintln!("|---|---|---|---|");
    let mut ratios = Vec::new();
    for (name, case, field) in cases {
        let (reported, truth) = spread(case, field);
        let ratio = reported / truth;
        eprintln!("| {name} | {reported:.4}° | {truth:.4}° | {ratio:.2} |");
        ratios.push((name, ratio));
    }
    for (name, ratio) in ratios {
        assert!(
            (0.8..=1.25).contains(&ratio),
            "{name}: reported against true heading spread {ratio:.2}"
        );
    }
}

/// One session's document with a numeric reference field of uncertainty `u_nt`.
fn referenced(u_nt: Option<f64>) -> CalibrationDocument {
    let field = [20000.0, 26000.0, 35000.0];
    let raw = simulate(&SimulationOptions {
        samples: 60,
        field_nt: field,
        orthogonality: sensor(),
        noise_nt: NOISE_NT,
        seed: 9,
        ..SimulationOptions::default()
    })
    .unwrap();
    let turn = simulate(&SimulationOptions {
        run: RunKind::LevelTurn,
        samples: TURN_SAMPLES,
        field_nt: field,
        orthogonality: sensor(),
        tilt: tilt(),
        noise_nt: NOISE_NT,
        seed: 10,
    })
    .unwrap();
    calibrate(
        &CalibrationInput {
            orthogonality: Some(StepInput::new(&raw)),
            tilt: Some(StepInput::new(&turn)),
            ..CalibrationInput::default()
        },
        &CalibrateOptions {
            orthogonality: OrthogonalityOptions {
                model: OrthogonalityModelKind::Full,
                reference_field_nt: Some(Vector3::from(field).norm()),
                reference_field_u_nt: u_nt,
                ..OrthogonalityOptions::default()
            },
            ..CalibrateOptions::default()
        },
    )
    .unwrap()
    .document
}

#[test]
fn a_reference_fields_uncertainty_is_one_common_scale_that_turns_no_heading() {
    let (plain, scaled) = (referenced(None), referenced(Some(25.0)));
    let (po, so) = (
        plain.orthogonality.as_ref().unwrap(),
        scaled.orthogonality.as_ref().unwrap(),
    );
    // The same fit: the uncertainty changes only what is said of it.
    assert_eq!(po.gains, so.gains);
    assert_eq!(po.offsets_nt, so.offsets_nt);
    assert_eq!(po.std_err.offsets_nt, so.std_err.offsets_nt);
    assert_eq!((po.field_u_nt, so.field_u_nt), (None, Some(25.0)));
    let s = 25.0 / po.field_nt;
    for i in 0..3 {
        let want = po.std_err.gains[i].hypot(s * po.gains[i]);
        assert!((so.std_err.gains[i] / want - 1.0).abs() < 1e-12);
    }
    // The correlations stay a correlation matrix, and the gains move together.
    let c = &so.correlation;
    let kx = c.parameters.iter().position(|p| p == "kx").unwrap();
    let ky = c.parameters.iter().position(|p| p == "ky").unwrap();
    let pc = &po.correlation;
    assert!(c.matrix[kx][ky] > pc.matrix[kx][ky] && c.matrix[kx][ky] > 0.9);
    for (a, row) in c.matrix.iter().enumerate() {
        assert!((row[a] - 1.0).abs() < 1e-12);
        for (b, r) in row.iter().enumerate() {
            assert!(r.abs() <= 1.0 + 1e-12 && (r - c.matrix[b][a]).abs() < 1e-12);
        }
    }
    // The heading error does not move.
    let (ph, sh) = (
        plain.heading_error.as_ref().unwrap(),
        scaled.heading_error.as_ref().unwrap(),
    );
    eprintln!(
        "heading σ rms without u {:.5}°, with u = 25 nT {:.5}°; σ(kx) {:.2e} -> {:.2e}",
        ph.rms_deg, sh.rms_deg, po.std_err.gains[0], so.std_err.gains[0]
    );
    assert!((sh.rms_deg / ph.rms_deg - 1.0).abs() < 0.05);
}

#[test]
fn a_reference_fields_uncertainty_is_refused_in_plain_words() {
    let field = [20000.0, 26000.0, 35000.0];
    let raw = simulate(&SimulationOptions {
        samples: 60,
        field_nt: field,
        seed: 9,
        ..SimulationOptions::default()
    })
    .unwrap();
    let fit = |reference, u| {
        fluxcal::fit_orthogonality(
            &raw,
            &OrthogonalityOptions {
                reference_field_nt: reference,
                reference_field_u_nt: Some(u),
                ..OrthogonalityOptions::default()
            },
        )
        .unwrap_err()
        .to_string()
    };
    assert_eq!(
        fit(None, 0.5),
        "invalid option: a reference field's uncertainty (0.5 nT) needs a numeric reference field (referenceFieldNt) to be the uncertainty of"
    );
    assert_eq!(
        fit(Some(49400.0), -1.0),
        "invalid option: the reference field's uncertainty (referenceFieldUNt) must be a finite number of nT, at least 0, got -1"
    );
    // The JS key's short form is the same option.
    let o: OrthogonalityOptions =
        serde_json::from_str(r#"{"referenceFieldNt": 49400, "referenceFieldU": 0.5}"#).unwrap();
    assert_eq!(o.reference_field_u_nt, Some(0.5));
}
