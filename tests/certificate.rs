//! The `fluxcal/2` certificate: the coverage of the expanded uncertainties over seeded sessions,
//! `fluxcal/1` and `fluxcal/2` round trips, and the C header's identification, compiled.

use fluxcal::orthogonality::{OrthogonalityModel, OrthogonalityModelKind, TemperatureMode};
use fluxcal::{
    calibrate, simulate, CalibrateOptions, CalibrationDocument, CalibrationInput,
    OrthogonalityOptions, RobustOptions, RunKind, SimulationOptions, StepInput, TiltAngles,
    TiltOptions,
};

const TRUE_ORTHO: [f64; 3] = [0.3, -0.2, 0.1];
const TRUE_TILT: [f64; 2] = [0.2, -0.1];

/// One seeded session of each step; whether U of α, β, γ, θ, φ holds the truth.
fn session(seed: u64) -> [bool; 5] {
    let truth = OrthogonalityModel {
        alpha_deg: TRUE_ORTHO[0],
        beta_deg: TRUE_ORTHO[1],
        gamma_deg: TRUE_ORTHO[2],
        ..OrthogonalityModel::identity(OrthogonalityModelKind::Angles)
    };
    let attitudes = simulate(&SimulationOptions {
        samples: 24,
        orthogonality: truth,
        noise_nt: 5.0,
        seed,
        ..SimulationOptions::default()
    })
    .unwrap();
    let turn = simulate(&SimulationOptions {
        run: RunKind::LevelTurn,
        samples: 12,
        tilt: TiltAngles {
            theta_deg: TRUE_TILT[0],
            phi_deg: TRUE_TILT[1],
        },
        noise_nt: 5.0,
        seed: seed + 1_000_000,
        ..SimulationOptions::default()
    })
    .unwrap();
    let off = RobustOptions {
        enabled: false,
        ..RobustOptions::default()
    };
    let options = CalibrateOptions {
        orthogonality: OrthogonalityOptions {
            model: OrthogonalityModelKind::Angles,
            compare_with_full: false,
            temperature: TemperatureMode::Off,
            robust: off.clone(),
            ..OrthogonalityOptions::default()
        },
        tilt: TiltOptions {
            robust: off,
            ..TiltOptions::default()
        },
        ..CalibrateOptions::default()
    };
    let o = calibrate(
        &CalibrationInput {
            orthogonality: Some(StepInput::new(&attitudes)),
            ..CalibrationInput::default()
        },
        &options,
    )
    .unwrap()
    .document
    .orthogonality
    .unwrap();
    // The tilt step alone, on a turn that needs no orthogonality correction: its own statement.
    let t = calibrate(
        &CalibrationInput {
            tilt: Some(StepInput::new(&turn)),
            ..CalibrationInput::default()
        },
        &options,
    )
    .unwrap()
    .document
    .tilt
    .unwrap();
    let (ou, tu) = (o.uncertainty.unwrap(), t.uncertainty.unwrap());
    assert_eq!((ou.dof, tu.dof), (24 - 4, 12 - 3));
    let e = (ou.expanded, tu.expanded);
    [
        (o.alpha_deg - TRUE_ORTHO[0]).abs() <= e.0.alpha_deg,
        (o.beta_deg - TRUE_ORTHO[1]).abs() <= e.0.beta_deg,
        (o.gamma_deg - TRUE_ORTHO[2]).abs() <= e.0.gamma_deg,
        (t.theta_deg - TRUE_TILT[0]).abs() <= e.1.theta_deg,
        (t.phi_deg - TRUE_TILT[1]).abs() <= e.1.phi_deg,
    ]
}

#[test]
fn the_expanded_uncertainty_covers_the_truth_95_percent_of_the_time() {
    const SESSIONS: u64 = 400;
    let mut held = [0u32; 5];
    for seed in 0..SESSIONS {
        for (h, ok) in held.iter_mut().zip(session(seed)) {
            *h += u32::from(ok);
        }
    }
    let names = ["alpha", "beta", "gamma", "theta", "phi"];
    for (name, h) in names.iter().zip(held) {
        let coverage = f64::from(h) / SESSIONS as f64;
        eprintln!(
            "coverage of U (k from Student's t, 95 %) for {name}: {:.1} % over {SESSIONS} sessions",
            100.0 * coverage
        );
        assert!((0.92..=0.98).contains(&coverage), "{name}: {coverage}");
    }
}

#[test]
fn a_fluxcal_1_document_still_reads_applies_and_exports() {
    let text = include_str!("data/fluxcal1_paper.json");
    let doc = CalibrationDocument::from_json(text).unwrap();
    assert_eq!(doc.format, "fluxcal/1");
    assert!(
        doc.identification.is_none() && doc.orthogonality.as_ref().unwrap().uncertainty.is_none()
    );
    // It round-trips as itself.
    assert_eq!(CalibrationDocument::from_json(&doc.to_json()).unwrap(), doc);
    // Applied, it gives what the fluxcal/1 build wrote.
    let raw = fluxcal::paper::table2();
    let applied = doc.apply(&raw).unwrap();
    let expected = include_str!("data/fluxcal1_paper_apply_table2.csv");
    assert_eq!(expected.lines().count() - 1, applied.len());
    for (line, b) in expected.lines().skip(1).zip(&applied) {
        let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        for j in 0..3 {
            assert!((v[j] - b[j]).abs() < 1e-9, "{line} vs {b:?}");
        }
    }
    let header = doc.c_header().unwrap();
    assert!(header.contains("(format fluxcal/1)") && header.contains("#define FLUXCAL_CERT_ID \""));
}

#[test]
fn a_fluxcal_2_document_round_trips_with_its_certificate() {
    let (t1, t2) = (fluxcal::paper::table1(), fluxcal::paper::table2());
    let mut options = CalibrateOptions::default();
    options.tilt.level_u_deg = Some(0.01);
    options.certificate.sensor.serial = Some("FG-17 \"#0042\"".into());
    options.certificate.issued_utc = Some("2026-03-02T08:00:00Z".into());
    options.certificate.inputs = vec![fluxcal::certificate::InputFile::of("t1.csv", b"abc")];
    let cal = calibrate(
        &CalibrationInput {
            orthogonality: Some(StepInput::new(&t1)),
            tilt: Some(StepInput::new(&t2)),
            ..CalibrationInput::default()
        },
        &options,
    )
    .unwrap();
    let doc = cal.document;
    assert_eq!(doc.format, "fluxcal/2");
    let back = CalibrationDocument::from_json(&doc.to_json()).unwrap();
    assert_eq!(back, doc);
    let t = doc.tilt.as_ref().unwrap();
    let u = t.uncertainty.as_ref().unwrap();
    assert_eq!(u.budget.len(), 2);
    assert_eq!(u.budget[1].source, "base levelness");
    let type_a = cal.tilt.as_ref().unwrap().std_err.theta_deg;
    assert!((t.std_err.theta_deg - type_a.hypot(0.01)).abs() < 1e-15);
    assert!((u.expanded.theta_deg - u.coverage_factor * t.std_err.theta_deg).abs() < 1e-15);
    let o = doc
        .orthogonality
        .as_ref()
        .unwrap()
        .uncertainty
        .as_ref()
        .unwrap();
    // (the core's default model is the paper's angles: 3 angles and the level)
    assert_eq!(o.dof, 20 - 4);
    assert_eq!(format!("{:.2}", o.coverage_factor), "2.12");
    assert_eq!(doc.frame.as_ref().unwrap().tilt_reference, "turn axis");
    let id = doc.identification.as_ref().unwrap();
    assert_eq!(id.certificate_id.len(), 16);
    assert_eq!(doc.certificate_id(), id.certificate_id);
    // another serial, the same results: another certificate
    let mut other = options.clone();
    other.certificate.sensor.serial = Some("FG-17 #0043".into());
    let again = calibrate(
        &CalibrationInput {
            orthogonality: Some(StepInput::new(&t1)),
            tilt: Some(StepInput::new(&t2)),
            ..CalibrationInput::default()
        },
        &other,
    )
    .unwrap();
    assert_ne!(
        again.document.identification.unwrap().certificate_id,
        id.certificate_id
    );
    assert_eq!(doc.calibration_date().as_deref(), Some("2026-03-02"));
    let p = doc.provenance.as_ref().unwrap();
    assert_eq!(p.inputs[0].sha256.len(), 64);
    assert_eq!(p.options["tilt"]["levelU_deg"], 0.01);
    // The header: the identification macros, and it compiles with -Wall -Wextra.
    let header = doc.c_header().unwrap();
    assert!(header.contains(&format!(
        "#define FLUXCAL_CERT_ID \"{}\"",
        id.certificate_id
    )));
    assert!(header.contains("#define FLUXCAL_SENSOR_SERIAL \"FG-17 \\\"#0042\\\"\""));
    assert!(header.contains("#define FLUXCAL_CAL_DATE \"2026-03-02\""));
    compile_header(&header, "");
}

/// Compile the header with a main that uses its identification (where a C compiler is).
pub fn compile_header(header: &str, extra: &str) {
    let Some(cc) = ["cc", "gcc"].into_iter().find(|cc| {
        std::process::Command::new(cc)
            .arg("--version")
            .output()
            .is_ok()
    }) else {
        return;
    };
    let dir = std::env::temp_dir().join(format!("fluxcal-cert-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("cal.h"), header).unwrap();
    let main = format!(
        "#include <stdio.h>\n#include \"cal.h\"\nint main(void) {{\n printf(\"%s %s %s %g\\n\", FLUXCAL_CERT_ID, FLUXCAL_SENSOR_SERIAL, FLUXCAL_CAL_DATE, FLUXCAL_MATRIX[0][0] + FLUXCAL_OFFSET_NT[0]);\n{extra} return 0;\n}}\n"
    );
    std::fs::write(dir.join("main.c"), main).unwrap();
    let out = std::process::Command::new(cc)
        .args(["-std=c99", "-Wall", "-Wextra", "-Werror", "-o"])
        .arg(dir.join("main"))
        .arg(dir.join("main.c"))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "the header does not compile: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// The budget adds up to the standard uncertainty it explains: with a reference field and its
/// u, each gain's Type A part and the reference's part make its std_err (the reference's common
/// scale is in the budget once), and a fixed gain carries nothing of the reference.
#[test]
fn the_budget_of_a_gain_adds_up_to_its_standard_uncertainty() {
    let t1 = fluxcal::paper::table1();
    let mut options = CalibrateOptions::default();
    options.orthogonality.model = OrthogonalityModelKind::Full;
    options.orthogonality.reference_field_nt = Some(49_240.0);
    options.orthogonality.reference_field_u_nt = Some(25.0);
    let cal = calibrate(
        &CalibrationInput {
            orthogonality: Some(StepInput::new(&t1)),
            ..CalibrationInput::default()
        },
        &options,
    )
    .unwrap();
    let o = cal.document.orthogonality.unwrap();
    let budget = &o.uncertainty.as_ref().unwrap().budget;
    let part = |source: &str, parameter: &str| -> f64 {
        budget
            .iter()
            .filter(|e| e.source == source)
            .flat_map(|e| {
                e.sensitivity
                    .iter()
                    .filter(|s| s.parameter == parameter)
                    .map(move |s| s.coefficient * e.u)
            })
            .sum()
    };
    for (i, name) in ["kx", "ky", "kz"].into_iter().enumerate() {
        let (a, r) = (part("fit (Type A)", name), part("reference field", name));
        let u = o.std_err.gains[i];
        assert!(u > 0.0 && r > 0.0, "{name}: u {u}, reference part {r}");
        assert!(
            (a.hypot(r) - u).abs() < 1e-6 * u,
            "{name}: Type A {a} and reference {r} make {} against u {u}",
            a.hypot(r)
        );
    }
}
