//! Field sessions with known truth, made like field data: glitches and outliers, thin
//! coverage, wrong units. Each is a row of the "field-grade accuracy" table: what a correct fit
//! reaches on the same samples, checked against the truth within the reported uncertainty.
#![cfg(not(target_arch = "wasm32"))]

use fluxcal::table::{parse_table, TableOptions};
use fluxcal::{
    calibrate, fit_orthogonality, simulate, CalibrateOptions, CalibrationInput, OrthogonalityModel,
    OrthogonalityModelKind, OrthogonalityOptions, RobustOptions, RunKind, SimulationOptions,
    StepInput, Vector3,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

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

fn full() -> OrthogonalityOptions {
    OrthogonalityOptions {
        model: OrthogonalityModelKind::Full,
        ..OrthogonalityOptions::default()
    }
}

/// Every parameter within `k` standard errors of the truth (fixed ones equal to it).
fn within(fit: &fluxcal::OrthogonalityFit, truth: &OrthogonalityModel, k: f64) {
    let m = &fit.model;
    let e = &fit.std_err;
    let mut pairs = vec![
        ("alpha", m.alpha_deg, truth.alpha_deg, e.alpha_deg),
        ("beta", m.beta_deg, truth.beta_deg, e.beta_deg),
        ("gamma", m.gamma_deg, truth.gamma_deg, e.gamma_deg),
    ];
    for i in 0..3 {
        pairs.push(("gain", m.gains[i], truth.gains[i], e.gains[i]));
        pairs.push((
            "offset",
            m.offsets_nt[i],
            truth.offsets_nt[i],
            e.offsets_nt[i],
        ));
    }
    for (name, got, want, sigma) in pairs {
        if sigma == 0.0 {
            continue;
        }
        assert!(
            (got - want).abs() <= k * sigma,
            "{name}: {got} is {:.1} sigma from {want} (sigma {sigma})",
            (got - want).abs() / sigma
        );
    }
}

fn session(samples: usize, noise_nt: f64, seed: u64) -> Vec<Vector3<f64>> {
    simulate(&SimulationOptions {
        run: RunKind::Attitudes,
        samples,
        orthogonality: sensor(),
        noise_nt,
        seed,
        ..SimulationOptions::default()
    })
    .unwrap()
}

#[test]
fn spikes_and_zeros_in_four_percent_of_the_samples_do_not_move_the_result() {
    let clean = session(500, 0.3, 11);
    let mut raw = clean.clone();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut bad = Vec::new();
    while bad.len() < 20 {
        let i = rng.random_range(0..raw.len());
        if bad.contains(&i) {
            continue;
        }
        bad.push(i);
        if bad.len() % 2 == 0 {
            raw[i] = Vector3::zeros(); // a sensor reset
        } else {
            let axis = rng.random_range(0..3);
            raw[i][axis] +=
                rng.random_range(2_000.0..30_000.0) * if rng.random() { 1.0 } else { -1.0 };
        }
    }
    bad.sort_unstable();
    let fit = fit_orthogonality(&raw, &full()).unwrap();
    let found: Vec<usize> = fit.outliers.iter().map(|o| o.sample - 1).collect();
    assert_eq!(found, bad, "every glitch, and only those, left out");
    within(&fit, &sensor(), 3.0);
    // The same as the fit of the clean session, to well within its uncertainty.
    let reference = fit_orthogonality(&clean, &full()).unwrap();
    assert!(
        (fit.model.alpha_deg - reference.model.alpha_deg).abs() < 0.3 * reference.std_err.alpha_deg
    );
    assert!(fit
        .report
        .warnings
        .iter()
        .any(|w| w.starts_with("20 of 500 samples were left out as outliers")));
    // The angles model does not diverge on them either.
    let angles = fit_orthogonality(&raw, &OrthogonalityOptions::default()).unwrap();
    assert!(angles.outliers.len() >= 10, "{}", angles.outliers.len());
}

#[test]
fn one_zeroed_sample_in_501() {
    let mut raw = session(501, 0.3, 21);
    raw[250] = Vector3::zeros();
    let fit = fit_orthogonality(&raw, &full()).unwrap();
    assert_eq!(fit.outliers.len(), 1);
    assert_eq!(fit.outliers[0].sample, 251);
    within(&fit, &sensor(), 3.0);
    // Without robust fitting the glitch is refused by name, never fitted.
    let off = OrthogonalityOptions {
        robust: RobustOptions {
            enabled: false,
            ..RobustOptions::default()
        },
        ..full()
    };
    assert_eq!(
        fit_orthogonality(&raw, &off).unwrap_err().to_string(),
        "sample 251 is (0, 0, 0) nT: a glitch, not a reading; remove it (robust fitting, on by default, leaves such samples out while most samples are readings)"
    );
}

#[test]
fn clean_data_loses_no_sample_and_the_paper_is_unchanged() {
    for seed in 0..20 {
        let fit = fit_orthogonality(&session(400, 1.0, 100 + seed), &full()).unwrap();
        assert!(fit.outliers.is_empty(), "seed {seed}: {:?}", fit.outliers);
    }
    let paper =
        fit_orthogonality(&fluxcal::paper::table1(), &OrthogonalityOptions::default()).unwrap();
    assert!(paper.outliers.is_empty());
    assert!((paper.model.alpha_deg - 0.5974).abs() < 1e-3);
}

/// A turn about Z with the field within ±1° of the sensor's XY plane: Z hardly varies, so the
/// common scale of kx and ky against Z is undetermined, but their ratio is not.
#[test]
fn a_turn_about_z_fixes_only_the_common_scale_of_the_gains() {
    let truth = sensor();
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let ideal: Vec<Vector3<f64>> = (0..600)
        .map(|i| {
            let a = i as f64 * 0.61;
            let e = rng.random_range(-1.0f64..1.0).to_radians();
            Vector3::new(e.cos() * a.cos(), e.cos() * a.sin(), e.sin()) * 48_000.0
        })
        .collect();
    let mut raw = truth.distort(&ideal).unwrap();
    for v in &mut raw {
        for c in v.iter_mut() {
            *c += 0.3 * rng.random_range(-1.7..1.7);
        }
    }
    let fit = fit_orthogonality(&raw, &full()).unwrap();
    // kx sets the scale; ky is fitted relative to it, and kz is Z's own (the reference).
    assert_eq!(fit.model.gains[0], 1.0);
    assert_eq!(fit.std_err.gains[0], 0.0);
    let ratio = fit.model.gains[1] / fit.model.gains[0];
    let truth_ratio = truth.gains[1] / truth.gains[0];
    assert!(
        (ratio - truth_ratio).abs() < 4.0 * fit.std_err.gains[1] + 1e-4,
        "ky/kx {ratio} ± {}, truth {truth_ratio}",
        fit.std_err.gains[1]
    );
    assert!(fit.std_err.gains[1] > 0.0);
    let w = fit
        .report
        .warnings
        .iter()
        .find(|w| w.contains("do not determine"))
        .expect("a warning that the common scale is fixed");
    assert!(
        w.starts_with(
            "the attitudes do not determine the common scale of kx and ky: the field's vertical component hardly changed (the sensor's Z varied by only 1.0 % of |B|: a turn about Z), so their scale against Z cannot be told from Z's offset and the field's level; kx is fixed at 1 and ky fitted relative to it (the turn determines ky/kx)"
        ),
        "{w}"
    );
    assert!(w.contains("the gains named are fixed at 1"), "{w}");
    // Refused instead, when asked.
    let refuse = OrthogonalityOptions {
        fix_undetermined_gains: false,
        ..full()
    };
    let e = fit_orthogonality(&raw, &refuse).unwrap_err();
    assert_eq!(e.kind(), "undetermined-gains");
}

/// The level turn: kx 1, ky 0.984, two turns about Z with a 2° wobble, 15 nT noise.
fn wobbly_level_turn(seed: u64) -> (OrthogonalityModel, Vec<Vector3<f64>>) {
    let truth = OrthogonalityModel {
        kind: OrthogonalityModelKind::Full,
        alpha_deg: 0.3,
        beta_deg: -0.4,
        gamma_deg: 0.2,
        gains: [1.0, 0.984, 1.0],
        offsets_nt: [1500.0, -2500.0, 800.0],
    };
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (h, v) = (22_000.0, 43_000.0);
    let phase = rng.random_range(0.0..360.0f64);
    let ideal: Vec<Vector3<f64>> = (0..720)
        .map(|i| {
            let psi = (phase + i as f64).to_radians();
            // the base rocks by up to 2° about an axis that turns slowly
            let tilt = (2.0 * (i as f64 / 97.0).sin()).to_radians();
            let about = (i as f64 / 53.0).cos() * std::f64::consts::PI;
            let b = nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), -psi)
                * Vector3::new(h, 0.0, v);
            let axis = nalgebra::Unit::new_normalize(Vector3::new(about.cos(), about.sin(), 0.0));
            nalgebra::Rotation3::from_axis_angle(&axis, tilt) * b
        })
        .collect();
    let mut raw = truth.distort(&ideal).unwrap();
    for b in &mut raw {
        for c in b.iter_mut() {
            let e: f64 = rng.sample(rand_distr::StandardNormal);
            *c += 15.0 * e;
        }
    }
    (truth, raw)
}

/// The level turn's free parameters are honest: over seeded sessions they lie within 3σ of the
/// truth (at most 1 % of them beyond, none beyond 4.5σ), and their spread over the seeds is
/// the reported σ within 30 %.
#[test]
fn a_wobbly_level_turn_gives_honest_standard_errors() {
    const SEEDS: u64 = 60;
    // (error, σ) per parameter and seed
    let mut errors: Vec<Vec<(f64, f64)>> = vec![Vec::new(); 6];
    let mut names = [""; 6];
    for seed in 0..SEEDS {
        let (truth, raw) = wobbly_level_turn(1000 + seed);
        let fit = fit_orthogonality(&raw, &full()).unwrap();
        assert_eq!(fit.model.gains[0], 1.0, "seed {seed}: kx sets the scale");
        let m = &fit.model;
        let e = &fit.std_err;
        let rows = [
            ("alpha_deg", m.alpha_deg - truth.alpha_deg, e.alpha_deg),
            ("beta_deg", m.beta_deg - truth.beta_deg, e.beta_deg),
            ("gamma_deg", m.gamma_deg - truth.gamma_deg, e.gamma_deg),
            (
                "ky/kx",
                m.gains[1] / m.gains[0] - truth.gains[1] / truth.gains[0],
                e.gains[1],
            ),
            (
                "ox_nt",
                m.offsets_nt[0] - truth.offsets_nt[0],
                e.offsets_nt[0],
            ),
            (
                "oy_nt",
                m.offsets_nt[1] - truth.offsets_nt[1],
                e.offsets_nt[1],
            ),
        ];
        for (k, (name, err, sigma)) in rows.into_iter().enumerate() {
            assert!(
                sigma > 0.0 && err.abs() < 4.5 * sigma,
                "seed {seed}: {name} off by {err} with σ {sigma}"
            );
            names[k] = name;
            errors[k].push((err, sigma));
        }
        if seed == 0 {
            let ratio = m.gains[1] / m.gains[0];
            assert!((ratio - 0.984).abs() < 0.004, "ky/kx {ratio}");
        }
    }
    // Within 3σ: 99.7 % of Gaussian errors; of these 360, at most 1 % beyond.
    let beyond = errors
        .iter()
        .flatten()
        .filter(|(err, sigma)| err.abs() > 3.0 * sigma)
        .count();
    assert!(beyond <= 4, "{beyond} of 360 errors beyond 3σ");
    for (name, e) in names.iter().zip(&errors) {
        let n = e.len() as f64;
        let mean = e.iter().map(|(x, _)| x).sum::<f64>() / n;
        let spread = (e.iter().map(|(x, _)| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
        let reported = (e.iter().map(|(_, s)| s * s).sum::<f64>() / n).sqrt();
        println!(
            "{name}: spread over seeds {spread:.4e}, reported σ (rms) {reported:.4e}, ratio {:.2}",
            reported / spread
        );
        assert!(
            (reported / spread - 1.0).abs() < 0.3,
            "{name}: reported σ {reported} against the spread over seeds {spread}"
        );
    }
}

/// On the level turn the |B| spread is the spread of a least-squares fit with one gain fixed
/// (the levenberg-marquardt crate on |B| − F, kx = kz = 1), within 10 %.
#[test]
fn a_wobbly_level_turn_reaches_the_spread_of_a_one_gain_fixed_least_squares_fit() {
    use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt};
    use nalgebra::{DMatrix, DVector, Dyn, Owned};
    let (truth, raw) = wobbly_level_turn(7);
    let fit = fit_orthogonality(&raw, &full()).unwrap();
    /// (α, β, γ, ky, ox, oy, oz, F) with kx = kz = 1.
    struct OneGainFixed<'a> {
        raw: &'a [Vector3<f64>],
        p: DVector<f64>,
    }
    impl OneGainFixed<'_> {
        fn residuals_at(&self, p: &DVector<f64>) -> Option<DVector<f64>> {
            let m = OrthogonalityModel {
                kind: OrthogonalityModelKind::Full,
                alpha_deg: p[0],
                beta_deg: p[1],
                gamma_deg: p[2],
                gains: [1.0, p[3], 1.0],
                offsets_nt: [p[4], p[5], p[6]],
            };
            let c = m.correction_matrix().ok()?;
            let o = Vector3::new(p[4], p[5], p[6]);
            Some(DVector::from_iterator(
                self.raw.len(),
                self.raw.iter().map(|s| (c * (s - o)).norm() - p[7]),
            ))
        }
    }
    impl LeastSquaresProblem<f64, Dyn, Dyn> for OneGainFixed<'_> {
        type ResidualStorage = Owned<f64, Dyn>;
        type JacobianStorage = Owned<f64, Dyn, Dyn>;
        type ParameterStorage = Owned<f64, Dyn>;
        fn set_params(&mut self, x: &DVector<f64>) {
            self.p.copy_from(x);
        }
        fn params(&self) -> DVector<f64> {
            self.p.clone()
        }
        fn residuals(&self) -> Option<DVector<f64>> {
            self.residuals_at(&self.p)
        }
        fn jacobian(&self) -> Option<DMatrix<f64>> {
            let steps = [1e-5, 1e-5, 1e-5, 1e-8, 1e-3, 1e-3, 1e-3, 1e-3];
            let mut j = DMatrix::zeros(self.raw.len(), 8);
            for (k, h) in steps.iter().enumerate() {
                let (mut plus, mut minus) = (self.p.clone(), self.p.clone());
                plus[k] += h;
                minus[k] -= h;
                let d = (self.residuals_at(&plus)? - self.residuals_at(&minus)?) / (2.0 * h);
                j.set_column(k, &d);
            }
            Some(j)
        }
    }
    let start = DVector::from_vec(vec![0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 48_000.0]);
    let (solved, report) = LevenbergMarquardt::new().minimize(OneGainFixed {
        raw: &raw,
        p: start,
    });
    assert!(report.termination.was_successful(), "{report:?}");
    let r = solved.residuals().unwrap();
    let n = r.len() as f64;
    let mean = r.sum() / n;
    let reference_std = (r.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    let ours = fit.report.after.std_nt;
    println!(
        "|B| std: fluxcal {ours:.2} nT, one-gain-fixed least squares {reference_std:.2} nT; ky/kx {:.5} (truth {:.5}), reference ky {:.5}",
        fit.model.gains[1] / fit.model.gains[0],
        truth.gains[1],
        solved.p[3]
    );
    assert!(
        ours <= 1.1 * reference_std,
        "fluxcal {ours} against {reference_std}"
    );
    assert!((fit.model.gains[1] / fit.model.gains[0] - truth.gains[1]).abs() < 0.004);
}

/// A CSV's text read by the table reader and through the pipeline's orthogonality step, as
/// the CLI and the page read a file: the step's section of the document.
fn orthogonality_of_csv(
    csv: &str,
    table: &TableOptions,
    options: &CalibrateOptions,
) -> fluxcal::OrthogonalitySection {
    let table = parse_table(csv, table).unwrap();
    let samples = table.vectors();
    calibrate(
        &CalibrationInput {
            orthogonality: Some(StepInput {
                samples: &samples,
                rejected_lines: &table.rejected_lines,
                lines: Some(&table.lines),
                units_source: Some(table.units_source),
                ..StepInput::default()
            }),
            ..CalibrationInput::default()
        },
        options,
    )
    .unwrap()
    .document
    .orthogonality
    .unwrap()
}

#[test]
fn a_recording_in_gauss_with_a_bare_header_is_warned_about() {
    let raw = session(200, 0.3, 7);
    let mut csv = String::from("x,y,z\n");
    for v in &raw {
        csv.push_str(&format!("{},{},{}\n", v.x / 1e5, v.y / 1e5, v.z / 1e5));
    }
    let warnings =
        &orthogonality_of_csv(&csv, &TableOptions::default(), &CalibrateOptions::default())
            .warnings;
    // With a reference field the fit's level is the reference's, whatever the file's unit:
    // the units are judged from the readings themselves.
    let referenced = CalibrateOptions {
        orthogonality: OrthogonalityOptions {
            reference_field_nt: Some(48_000.0),
            ..full()
        },
        ..CalibrateOptions::default()
    };
    let with_reference = orthogonality_of_csv(&csv, &TableOptions::default(), &referenced);
    assert!(
        with_reference
            .warnings
            .iter()
            .any(|w| w.starts_with("values look like gauss (|B| ≈ 0.4")),
        "{:?}",
        with_reference.warnings
    );
    assert!(
        warnings
            .iter()
            .any(|w| w.starts_with("values look like gauss (|B| ≈ 0.4")
                && w.contains("set units to G")),
        "{warnings:?}"
    );
}

/// Units are judged from the fitted field: a µT recording whose hard iron (223 µT on x)
/// dwarfs its 37.5 µT field has raw magnitudes that look like milligauss (≈ 230).
#[test]
fn units_are_judged_from_the_fitted_field_not_the_raw_magnitudes() {
    let truth = OrthogonalityModel {
        offsets_nt: [223_000.0, -41_000.0, 12_000.0],
        ..sensor()
    };
    let raw = simulate(&SimulationOptions {
        run: RunKind::Attitudes,
        samples: 300,
        field_nt: [20_000.0, 5_000.0, 31_000.0],
        orthogonality: truth,
        noise_nt: 20.0,
        seed: 9,
        ..SimulationOptions::default()
    })
    .unwrap();
    let warnings_of = |scale: f64| {
        let mut csv = String::from("x,y,z\n");
        for v in &raw {
            csv.push_str(&format!(
                "{},{},{}\n",
                v.x / scale,
                v.y / scale,
                v.z / scale
            ));
        }
        // auto, as every shell's default: the full model takes the hard iron out
        let options = CalibrateOptions {
            orthogonality: OrthogonalityOptions {
                model: OrthogonalityModelKind::Auto,
                ..OrthogonalityOptions::default()
            },
            ..CalibrateOptions::default()
        };
        orthogonality_of_csv(&csv, &TableOptions::default(), &options).warnings
    };
    let raw_median = {
        let mut m: Vec<f64> = raw.iter().map(|v| v.norm() / 1000.0).collect();
        m.sort_by(f64::total_cmp);
        m[m.len() / 2]
    };
    assert!(
        (100.0..700.0).contains(&raw_median),
        "raw |B| {raw_median} µT: milligauss-like"
    );
    let w = warnings_of(1000.0);
    assert!(
        w.iter()
            .any(|w| w.starts_with("values look like microtesla (|B| ≈ 37.")
                && w.contains("set units to uT")),
        "{w:?}"
    );
    assert!(!w.iter().any(|w| w.contains("milligauss")), "{w:?}");
    // The same session in nT: an Earth's field, no units warning.
    let w = warnings_of(1.0);
    assert!(!w.iter().any(|w| w.contains("values look like")), "{w:?}");
}

/// Raw counts (a QMC5883L-like 12 000 counts per gauss, 8.33 nT per count) without their
/// scale are warned about, with the way to give it; with the scale they are read in nT.
#[test]
fn raw_counts_are_warned_about_and_read_with_their_scale() {
    let raw = session(300, 3.0, 31);
    let nt_per_count = 1e5 / 12_000.0;
    let mut csv = String::from("x,y,z\n");
    for v in &raw {
        let c = v.map(|x| (x / nt_per_count).round());
        csv.push_str(&format!("{},{},{}\n", c.x, c.y, c.z));
    }
    let fit =
        |options: &TableOptions| orthogonality_of_csv(&csv, options, &CalibrateOptions::default());
    let counts = fit(&TableOptions::default());
    let w = counts
        .warnings
        .iter()
        .find(|w| w.starts_with("the values are whole numbers and |B| ≈ "))
        .unwrap_or_else(|| panic!("{:?}", counts.warnings));
    assert!(w.contains("raw sensor counts? Give their scale, nT per count of x, y and z from the sensor's datasheet (--scale-nt-per-count X,Y,Z; scaleNtPerCount in JS)"), "{w}");
    let scaled = fit(&TableOptions {
        scale_nt_per_count: Some([nt_per_count; 3]),
        ..TableOptions::default()
    });
    assert!(
        !scaled.warnings.iter().any(|w| w.contains("whole numbers")),
        "{:?}",
        scaled.warnings
    );
    let truth = Vector3::from(SimulationOptions::default().field_nt).norm();
    assert!(
        (scaled.field_nt - truth).abs() < 0.01 * truth,
        "{} against {truth}",
        scaled.field_nt
    );
    // A scale that is not three positive numbers is refused in words.
    let e = parse_table(
        &csv,
        &TableOptions {
            scale_nt_per_count: Some([8.3, 0.0, 8.3]),
            ..TableOptions::default()
        },
    )
    .unwrap_err();
    assert_eq!(
        e.to_string(),
        "the scale of raw counts must be three positive numbers, nT per count of x, y and z; got [8.3, 0.0, 8.3]"
    );
    // Units beside a scale: the scale replaces them, so one of the two is asked for.
    let e = parse_table(
        &csv,
        &TableOptions {
            scale_nt_per_count: Some([nt_per_count; 3]),
            units: Some(fluxcal::table::Units::MicroTesla),
            ..TableOptions::default()
        },
    )
    .unwrap_err();
    assert_eq!(
        e.to_string(),
        "the scale of raw counts replaces the units, and units uT were given too; give one of them"
    );
}

/// A 40-minute session at 1 Hz in a field drifting by 36 nT (a diurnal variation), 0.3 nT
/// noise, with a scalar reference beside the sensor.
fn drifting_session() -> (Vec<Vector3<f64>>, Vec<f64>, Vec<f64>) {
    let n = 2400;
    let ideal = simulate(&SimulationOptions {
        run: RunKind::Attitudes,
        samples: n,
        noise_nt: 0.0,
        seed: 41,
        ..SimulationOptions::default()
    })
    .unwrap();
    let f0 = ideal[0].norm();
    let time: Vec<f64> = (0..n).map(|i| 1_000.0 + i as f64).collect();
    // 36 nT over the session, smoothly (a slice of a diurnal curve).
    let field: Vec<f64> = time
        .iter()
        .map(|t| f0 + 36.0 * ((t - 1_000.0) / 2_400.0) + 4.0 * ((t - 1_000.0) / 600.0).sin())
        .collect();
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let truth = sensor();
    let raw: Vec<Vector3<f64>> = ideal
        .iter()
        .zip(&field)
        .map(|(b, f)| {
            let v = truth.distort(&[b * (f / f0)]).unwrap()[0];
            v + Vector3::new(
                0.3 * normal(&mut rng),
                0.3 * normal(&mut rng),
                0.3 * normal(&mut rng),
            )
        })
        .collect();
    (raw, time, field)
}

fn normal(rng: &mut ChaCha8Rng) -> f64 {
    rand_distr::Distribution::sample(&rand_distr::StandardNormal, rng)
}

#[test]
fn a_drifting_field_is_warned_about_and_a_reference_series_takes_it_out() {
    use fluxcal::orthogonality::{fit_orthogonality_in_session, ReferenceMode, Session};
    let (raw, time, field) = drifting_session();
    // Without a reference: the drift is named, with its size.
    let plain = fit_orthogonality_in_session(
        &raw,
        &Session {
            time_s: Some(&time),
            reference_nt: None,
            temperature_c: None,
        },
        &full(),
    )
    .unwrap();
    let w = plain
        .report
        .warnings
        .iter()
        .find(|w| w.contains("drifted"))
        .expect("a drift warning");
    assert!(
        w.starts_with(
            "the field or the sensor drifted during the session: the |B| residuals change by +3"
        ),
        "{w}"
    );
    assert!(w.contains("nT/min"), "{w}");
    // With the reference series, absolute: the residual against F_ref(t) is the noise, and
    // every parameter (all three gains) is recovered.
    let absolute = fit_orthogonality_in_session(
        &raw,
        &Session {
            time_s: Some(&time),
            reference_nt: Some(&field),
            temperature_c: None,
        },
        &full(),
    )
    .unwrap();
    assert!(
        absolute.report.after.std_nt < 3.0,
        "{:?}",
        absolute.report.after
    );
    let rms = fluxcal::stats::rms(
        &absolute
            .model
            .series(&raw, 0.0)
            .unwrap()
            .magnitude_after_nt
            .iter()
            .zip(&field)
            .map(|(b, f)| b - f)
            .collect::<Vec<_>>(),
    );
    println!(
        "drifting session: \"{w}\"; with the reference series, |B| residual against it {rms:.3} nT"
    );
    assert!(rms < 0.45, "residual against the reference {rms} nT");
    // The chart's residual is against the moving level too.
    let chart = absolute.chart_series(&raw, None).unwrap();
    let chart_rms = fluxcal::stats::rms(&chart.residual_nt);
    assert!(chart_rms < 0.45, "chart residual {chart_rms} nT");
    within(&absolute, &sensor(), 3.0);
    assert!(!absolute
        .report
        .warnings
        .iter()
        .any(|w| w.contains("drifted")));
    // Variation mode (a station nearby): gains relative to Z, the drift removed.
    let variation = fit_orthogonality_in_session(
        &raw,
        &Session {
            time_s: Some(&time),
            reference_nt: Some(&field),
            temperature_c: None,
        },
        &OrthogonalityOptions {
            reference_mode: ReferenceMode::Variation,
            ..full()
        },
    )
    .unwrap();
    within(&variation, &sensor(), 3.0);
    // A drift term instead (no reference): most of the drift is taken out.
    let drift = fit_orthogonality_in_session(
        &raw,
        &Session {
            time_s: Some(&time),
            reference_nt: None,
            temperature_c: None,
        },
        &OrthogonalityOptions {
            drift_order: 3,
            ..full()
        },
    )
    .unwrap();
    assert!(
        drift.report.after.std_nt < plain.report.after.std_nt / 3.0,
        "{} vs {}",
        drift.report.after.std_nt,
        plain.report.after.std_nt
    );
    within(&drift, &sensor(), 3.0);
}

#[test]
fn the_site_check_compares_the_measured_field_with_wmm2025() {
    use fluxcal::{field_at, Site, TiltAngles};
    let site = Site::new(39.9, 116.4, 0.05).unwrap();
    let model = field_at(&site, fluxcal::geomag::decimal_year("2026-07-02").unwrap()).unwrap();
    let level = [model.x_nt, model.y_nt, model.z_nt];
    let run = |field_nt: [f64; 3], kind: RunKind, samples: usize| {
        simulate(&SimulationOptions {
            run: kind,
            samples,
            field_nt,
            orthogonality: sensor(),
            tilt: TiltAngles {
                theta_deg: 0.3,
                phi_deg: -0.1,
            },
            noise_nt: 0.3,
            seed: 77,
        })
        .unwrap()
    };
    let calibrate_at = |field_nt: [f64; 3], field_model_reference: bool| {
        let attitudes = run(field_nt, RunKind::Attitudes, 400);
        let turn = run(field_nt, RunKind::LevelTurn, 72);
        calibrate(
            &CalibrationInput {
                orthogonality: Some(StepInput::new(&attitudes)),
                tilt: Some(StepInput::new(&turn)),
                prior_orthogonality: None,
                reference_series: None,
            },
            &CalibrateOptions {
                orthogonality: full(),
                site: Some(site),
                date: Some("2026-07-02".into()),
                field_model_reference,
                ..CalibrateOptions::default()
            },
        )
        .unwrap()
    };
    // A clean site: the measured inclination and field agree with the model.
    let clean = calibrate_at(level, false);
    let check = clean.document.site_check.as_ref().unwrap();
    assert!(!check.flagged, "{:?}", check.notes);
    assert!(
        check.inclination_difference_deg.unwrap().abs() < 0.05,
        "{check:?}"
    );
    // A magnetic object nearby bends the field by 2° and adds 400 nT: flagged, in words.
    let h = level[0].hypot(level[1]);
    let incl = level[2].atan2(h) + 2f64.to_radians();
    let f = model.f_nt + 400.0;
    let bent = [
        f * incl.cos() * level[0] / h,
        f * incl.cos() * level[1] / h,
        f * incl.sin(),
    ];
    let anomaly = calibrate_at(bent, false);
    let check = anomaly.document.site_check.as_ref().unwrap();
    assert!(check.flagged);
    assert!(
        check
            .notes
            .iter()
            .any(|n| n.contains("differs from WMM2025's") && n.contains("magnetic object")),
        "{:?}",
        check.notes
    );
    // The model's F as the reference field: all three gains fitted, its uncertainty carried.
    let referenced = calibrate_at(level, true);
    let o = referenced.document.orthogonality.as_ref().unwrap();
    assert_eq!(o.reference_field_nt, Some(model.f_nt));
    assert!(
        o.std_err.gains[2] > 0.0025,
        "σ(kz) {} carries the model's 0.3 %",
        o.std_err.gains[2]
    );
    assert!(o
        .warnings
        .iter()
        .any(|w| w.starts_with("the reference field is WMM2025's total field at the site")));
    // The total field is then the model's own: not checked, the inclination still is.
    let check = referenced.document.site_check.as_ref().unwrap();
    assert!(!check.f_independent && check.f_difference_nt.is_none());
    assert!(check.inclination_difference_deg.is_some());
    assert!(
        check
            .notes
            .iter()
            .any(|n| n.starts_with("the total field is not checked")),
        "{:?}",
        check.notes
    );
    assert!(clean.document.site_check.as_ref().unwrap().f_independent);
}

/// 3 h at 1 sample / 2 s, warming from 5 to 25 °C; offsets 5–12 nT/°C, gains 25–40 ppm/°C.
fn warming_session(
    n: usize,
) -> (
    Vec<Vector3<f64>>,
    Vec<f64>,
    f64,
    fluxcal::thermal::TemperatureTerms,
) {
    use fluxcal::thermal::TemperatureTerms;
    let ideal = simulate(&SimulationOptions {
        run: RunKind::Attitudes,
        samples: n,
        noise_nt: 0.0,
        seed: 61,
        ..SimulationOptions::default()
    })
    .unwrap();
    let temp: Vec<f64> = (0..n)
        .map(|i| 5.0 + 20.0 * (i as f64 / n as f64).sqrt())
        .collect();
    let t0 = temp.iter().sum::<f64>() / n as f64;
    let truth = sensor();
    let terms = TemperatureTerms {
        t0_c: t0,
        omega_nt_per_c: [5.0, -12.0, 8.0],
        kappa_per_c: [25e-6, -40e-6, 0.0],
        ..TemperatureTerms::default()
    };
    let mut rng = ChaCha8Rng::seed_from_u64(13);
    let raw: Vec<Vector3<f64>> = ideal
        .iter()
        .zip(&temp)
        .map(|(b, t)| {
            let dt = t - t0;
            let a = truth.axis_matrix().unwrap() * b;
            let mut v = Vector3::zeros();
            for j in 0..3 {
                let k = truth.gains[j] * (1.0 + terms.kappa_per_c[j] * dt);
                v[j] = k * a[j]
                    + truth.offsets_nt[j]
                    + terms.omega_nt_per_c[j] * dt
                    + 0.3 * normal(&mut rng);
            }
            v
        })
        .collect();
    (raw, temp, t0, terms)
}

#[test]
fn a_warming_sensor_gets_temperature_terms() {
    use fluxcal::orthogonality::{fit_orthogonality_in_session, Session, TemperatureMode};
    let (raw, temp, t0, terms) = warming_session(5400);
    let truth = sensor();
    let session = Session {
        temperature_c: Some(&temp),
        ..Session::default()
    };
    let without = fit_orthogonality_in_session(
        &raw,
        &session,
        &OrthogonalityOptions {
            temperature: TemperatureMode::Off,
            ..full()
        },
    )
    .unwrap();
    let with = fit_orthogonality_in_session(&raw, &session, &full()).unwrap();
    println!(
        "warming sensor: |B| std {:.2} nT without temperature terms, {:.3} nT with",
        without.report.after.std_nt, with.report.after.std_nt
    );
    assert!(
        without.report.after.std_nt > 20.0,
        "{}",
        without.report.after.std_nt
    );
    assert!(
        with.report.after.std_nt < 0.4,
        "{}",
        with.report.after.std_nt
    );
    let t = with.temperature.expect("temperature terms");
    assert!((t.t0_c - t0).abs() < 1e-9);
    for j in 0..3 {
        let e = t.std_err.omega_nt_per_c[j];
        assert!(
            (t.omega_nt_per_c[j] - terms.omega_nt_per_c[j]).abs() <= 3.0 * e,
            "omega {j}: {} ± {e}",
            t.omega_nt_per_c[j]
        );
    }
    for j in 0..2 {
        let e = t.std_err.kappa_per_c[j];
        assert!(
            (t.kappa_per_c[j] - terms.kappa_per_c[j]).abs() <= 3.0 * e,
            "kappa {j}: {} ± {e}",
            t.kappa_per_c[j]
        );
    }
    assert_eq!(
        t.kappa_per_c[2], 0.0,
        "kappa_z is 0 unless all gains are fitted"
    );
    within(&with, &truth, 3.0);
}

#[test]
fn apply_and_the_c_header_honour_the_temperature_terms() {
    use fluxcal::orthogonality::{fit_orthogonality_in_session, Session};
    use fluxcal::{CalibrationDocument, OrthogonalitySection};
    let (raw, temp, _, _) = warming_session(1500);
    let fit = fit_orthogonality_in_session(
        &raw,
        &Session {
            temperature_c: Some(&temp),
            ..Session::default()
        },
        &full(),
    )
    .unwrap();
    let doc = CalibrationDocument::new(
        Some(OrthogonalitySection::from_fit(&fit, None, vec![])),
        None,
    );
    let json = doc.to_json();
    assert!(
        json.contains("\"omega_nt_per_c\"") && json.contains("\"t0_c\""),
        "{json}"
    );
    let back = CalibrationDocument::from_json(&json).unwrap();
    let corrected = back.apply_at(&raw, Some(&temp)).unwrap();
    let spread = fluxcal::Spread::of(&corrected.iter().map(|b| b.norm()).collect::<Vec<_>>());
    assert!(spread.std_nt < 0.4, "{spread:?}");
    // The chart series (made one sample at a time) are the document's correction at each
    // sample's temperature, to the bit, and their residuals are about the fitted level.
    let chart = fit.chart_series(&raw, Some(&temp)).unwrap();
    assert_eq!(chart.corrected, corrected);
    for (i, s) in raw.iter().enumerate() {
        assert_eq!(chart.magnitude_before_nt[i], s.norm());
        assert_eq!(chart.magnitude_after_nt[i], corrected[i].norm());
        assert_eq!(chart.residual_nt[i], corrected[i].norm() - fit.field_nt);
    }
    assert!(fit.chart_series(&raw, Some(&temp[1..])).is_err());
    // The C header's fluxcal_correct gives the same, compiled and run (where a C compiler is).
    let Ok(cc) = which_cc() else { return };
    let dir = std::env::temp_dir().join(format!("fluxcal-cheader-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("cal.h"), back.c_header().unwrap()).unwrap();
    let mut main =
        String::from("#include <stdio.h>\n#include \"cal.h\"\nint main(void) {\n double out[3];\n");
    for (s, t) in raw.iter().zip(&temp).take(5) {
        main.push_str(&format!(
            " {{ const double r[3] = {{ {:.17e}, {:.17e}, {:.17e} }}; fluxcal_correct(r, {:.17e}, out); printf(\"%.17e %.17e %.17e\\n\", out[0], out[1], out[2]); }}\n",
            s.x, s.y, s.z, t
        ));
    }
    main.push_str(" return 0;\n}\n");
    std::fs::write(dir.join("main.c"), main).unwrap();
    let exe = dir.join("main");
    let ok = std::process::Command::new(&cc)
        .args(["-std=c99", "-O1", "-Wall", "-Wextra", "-o"])
        .arg(&exe)
        .arg(dir.join("main.c"))
        .status()
        .unwrap();
    assert!(ok.success(), "the header does not compile");
    let out = String::from_utf8(std::process::Command::new(&exe).output().unwrap().stdout).unwrap();
    for (line, b) in out.lines().zip(&corrected) {
        let v: Vec<f64> = line.split(' ').map(|x| x.parse().unwrap()).collect();
        for j in 0..3 {
            assert!((v[j] - b[j]).abs() < 1e-6, "{line} vs {b:?}");
        }
    }
    std::fs::remove_dir_all(&dir).ok();
}

fn which_cc() -> Result<String, ()> {
    for cc in ["cc", "gcc"] {
        if std::process::Command::new(cc)
            .arg("--version")
            .output()
            .is_ok()
        {
            return Ok(cc.to_string());
        }
    }
    Err(())
}

#[test]
fn model_auto_chooses_by_held_out_error_and_records_what_it_compared() {
    use fluxcal::orthogonality::{fit_orthogonality_in_session, Session};
    let auto = OrthogonalityOptions {
        model: OrthogonalityModelKind::Auto,
        ..OrthogonalityOptions::default()
    };
    // The paper's Table 1: the full model's held-out error is far lower.
    let fit = fit_orthogonality(&fluxcal::paper::table1(), &auto).unwrap();
    let choice = fit.model_choice.as_ref().unwrap();
    assert_eq!(choice.chosen, "full");
    assert_eq!(fit.model.kind, OrthogonalityModelKind::Full);
    assert_eq!(choice.compared.len(), 2);
    println!("{}", fit.report.warnings.last().unwrap());
    // A warming sensor: the full model with temperature terms.
    let (raw, temp, _, _) = warming_session(2000);
    let fit = fit_orthogonality_in_session(
        &raw,
        &Session {
            temperature_c: Some(&temp),
            ..Session::default()
        },
        &auto,
    )
    .unwrap();
    assert_eq!(
        fit.model_choice.as_ref().unwrap().chosen,
        "full+temperature"
    );
    assert!(fit.temperature.is_some());
    println!("{}", fit.report.warnings.last().unwrap());
    // A sensor with no gains or offsets: the simpler angles model (a near tie goes to it).
    let clean = simulate(&SimulationOptions {
        samples: 300,
        orthogonality: OrthogonalityModel::angles(0.3, -0.2, 0.1),
        noise_nt: 0.5,
        seed: 4,
        ..SimulationOptions::default()
    })
    .unwrap();
    let fit = fit_orthogonality(&clean, &auto).unwrap();
    assert_eq!(fit.model_choice.unwrap().chosen, "angles");
}

#[test]
fn glitches_in_a_level_turn_are_left_out() {
    use fluxcal::{fit_tilt, TiltAngles, TiltOptions};
    let tilt = TiltAngles {
        theta_deg: 0.31,
        phi_deg: -0.09,
    };
    let mut raw = simulate(&SimulationOptions {
        run: RunKind::LevelTurn,
        samples: 360,
        tilt,
        noise_nt: 0.5,
        seed: 8,
        ..SimulationOptions::default()
    })
    .unwrap();
    raw[10] = Vector3::zeros();
    raw[100].x += 9000.0;
    raw[200].z -= 400.0;
    let fit = fit_tilt(&raw, &TiltOptions::default()).unwrap();
    let left_out: Vec<usize> = fit.outliers.iter().map(|o| o.sample).collect();
    assert_eq!(left_out, vec![11, 101, 201]);
    for (got, want, e) in [
        (fit.angles.theta_deg, tilt.theta_deg, fit.std_err.theta_deg),
        (fit.angles.phi_deg, tilt.phi_deg, fit.std_err.phi_deg),
    ] {
        assert!((got - want).abs() < 3.0 * e, "{got} vs {want} ± {e}");
    }
}

/// The reported standard errors of the new models against the Monte Carlo spread of their
/// estimates over seeds (as tests/common does for the others).
#[test]
fn monte_carlo_standard_errors_of_temperature_terms_and_a_reference_series() {
    use fluxcal::orthogonality::{fit_orthogonality_in_session, Session};
    use fluxcal::stats::{mean, sample_std};
    const SEEDS: u64 = 30;
    let truth = sensor();
    let mut omega_x = Vec::new();
    let mut omega_x_se = Vec::new();
    let mut kx_ref = Vec::new();
    let mut kx_ref_se = Vec::new();
    let mut kz_ref = Vec::new();
    let mut kz_ref_se = Vec::new();
    for seed in 0..SEEDS {
        let n = 800;
        let ideal = simulate(&SimulationOptions {
            run: RunKind::Attitudes,
            samples: n,
            noise_nt: 0.0,
            seed: 1000 + seed,
            ..SimulationOptions::default()
        })
        .unwrap();
        let f0 = ideal[0].norm();
        let mut rng = ChaCha8Rng::seed_from_u64(2000 + seed);
        let temp: Vec<f64> = (0..n).map(|i| 10.0 + 10.0 * i as f64 / n as f64).collect();
        let t0 = temp.iter().sum::<f64>() / n as f64;
        let omega = [6.0, -4.0, 3.0];
        let raw: Vec<Vector3<f64>> = ideal
            .iter()
            .zip(&temp)
            .map(|(b, t)| {
                let a = truth.axis_matrix().unwrap() * b;
                let mut v = Vector3::zeros();
                for j in 0..3 {
                    v[j] = truth.gains[j] * a[j]
                        + truth.offsets_nt[j]
                        + omega[j] * (t - t0)
                        + 1.0 * normal(&mut rng);
                }
                v
            })
            .collect();
        let fit = fit_orthogonality_in_session(
            &raw,
            &Session {
                temperature_c: Some(&temp),
                ..Session::default()
            },
            &full(),
        )
        .unwrap();
        let t = fit.temperature.unwrap();
        omega_x.push(t.omega_nt_per_c[0]);
        omega_x_se.push(t.std_err.omega_nt_per_c[0]);
        // The same sensor without temperature effects, against an absolute reference field.
        let plain = truth.distort(&ideal).unwrap();
        let noisy: Vec<Vector3<f64>> = plain
            .iter()
            .map(|v| v + Vector3::new(normal(&mut rng), normal(&mut rng), normal(&mut rng)))
            .collect();
        let reference = vec![f0; n];
        let fit = fit_orthogonality_in_session(
            &noisy,
            &Session {
                time_s: None,
                reference_nt: Some(&reference),
                temperature_c: None,
            },
            &full(),
        )
        .unwrap();
        kx_ref.push(fit.model.gains[0]);
        kx_ref_se.push(fit.std_err.gains[0]);
        kz_ref.push(fit.model.gains[2]);
        kz_ref_se.push(fit.std_err.gains[2]);
    }
    for (name, est, se) in [
        ("omega_x", &omega_x, &omega_x_se),
        ("kx (reference)", &kx_ref, &kx_ref_se),
        ("kz (reference)", &kz_ref, &kz_ref_se),
    ] {
        let ratio = mean(se) / sample_std(est);
        println!("Monte Carlo {name}: reported sigma / spread over {SEEDS} seeds = {ratio:.2}");
        assert!((0.7..1.4).contains(&ratio), "{name}: {ratio}");
    }
}

#[test]
fn model_auto_judges_a_drift_term_at_the_held_out_samples_times() {
    use fluxcal::orthogonality::{fit_orthogonality_in_session, Session};
    let (raw, time, _) = drifting_session();
    let session = Session {
        time_s: Some(&time),
        ..Session::default()
    };
    let held_out_full = |drift_order: usize| {
        let fit = fit_orthogonality_in_session(
            &raw,
            &session,
            &OrthogonalityOptions {
                model: OrthogonalityModelKind::Auto,
                drift_order,
                ..OrthogonalityOptions::default()
            },
        )
        .unwrap();
        let choice = fit.model_choice.unwrap();
        assert_eq!(choice.chosen, "full", "{choice:?}");
        choice
            .compared
            .iter()
            .find(|c| c.model == "full")
            .and_then(|c| c.held_out_rms_nt)
            .unwrap()
    };
    let (plain, with_drift) = (held_out_full(0), held_out_full(3));
    println!("held-out |B| error of the full model: {plain:.2} nT plain, {with_drift:.2} nT with a cubic drift");
    // The drift polynomial is evaluated at each held-out sample's time, not replaced by its
    // constant term (which left the whole drift in the held-out error).
    assert!(with_drift < 0.4 * plain, "{with_drift} vs {plain}");
    assert!(with_drift < 1.5, "{with_drift}");
}

#[test]
fn temperature_terms_on_a_temperature_that_follows_the_time_are_warned_about() {
    use fluxcal::orthogonality::{fit_orthogonality_in_session, Session};
    let (raw, temp, _, _) = warming_session(2000);
    let time: Vec<f64> = (0..raw.len()).map(|i| 2.0 * i as f64).collect();
    let warns = |session: &Session<'_>| {
        fit_orthogonality_in_session(&raw, session, &full())
            .unwrap()
            .report
            .warnings
            .into_iter()
            .find(|w| w.contains("cannot be told apart from a drift"))
    };
    let w = warns(&Session {
        time_s: Some(&time),
        temperature_c: Some(&temp),
        reference_nt: None,
    })
    .expect("a warning: the sensor warmed steadily through the session");
    println!("{w}");
    assert!(
        w.starts_with("the temperature rose steadily with time (correlation +0.9"),
        "{w}"
    );
    // With a drift term fitted as well, the two are named together.
    let with_drift = fit_orthogonality_in_session(
        &raw,
        &Session {
            time_s: Some(&time),
            temperature_c: Some(&temp),
            reference_nt: None,
        },
        &OrthogonalityOptions {
            drift_order: 1,
            ..full()
        },
    )
    .unwrap();
    let w = with_drift
        .report
        .warnings
        .iter()
        .find(|w| {
            w.contains("the drift term (order 1) and the temperature terms cannot be told apart")
        })
        .expect("a warning that the drift and temperature terms share the trend");
    assert!(
        w.contains("give a reference series (--reference-series FILE) to separate them"),
        "{w}"
    );
    // A reference series tells a drift of the field from the sensor's temperature.
    let f = SimulationOptions::default().field_nt;
    let field = vec![Vector3::from(f).norm(); raw.len()];
    assert!(warns(&Session {
        time_s: Some(&time),
        temperature_c: Some(&temp),
        reference_nt: Some(&field),
    })
    .is_none());
    // Without times nothing can be said; with a temperature that rises and falls, no warning.
    assert!(warns(&Session {
        temperature_c: Some(&temp),
        ..Session::default()
    })
    .is_none());
    let cycling: Vec<f64> = (0..raw.len())
        .map(|i| 15.0 + 10.0 * (i as f64 / 150.0).sin())
        .collect();
    let fit = fit_orthogonality_in_session(
        &raw,
        &Session {
            time_s: Some(&time),
            temperature_c: Some(&cycling),
            reference_nt: None,
        },
        &full(),
    )
    .unwrap();
    assert!(fit.temperature.is_some());
    assert!(!fit
        .report
        .warnings
        .iter()
        .any(|w| w.contains("cannot be told apart from a drift")));
}

/// Robust trimming is unit-free: a session with glitches written in gauss and read as G, or its
/// numbers read as nT, leaves out the same samples and gives the same parameters (the offsets
/// scaled by 10⁵), to 1e-9 relative.
#[test]
fn the_same_session_read_in_gauss_or_as_nt_leaves_out_the_same_samples() {
    let mut raw = session(400, 2.0, 23);
    for (k, i) in [7usize, 55, 120, 191, 260, 333].iter().enumerate() {
        raw[*i].x += if k % 2 == 0 { 400.0 } else { -250.0 };
    }
    let mut csv = String::from("x,y,z\n");
    for v in &raw {
        csv.push_str(&format!(
            "{:e},{:e},{:e}\n",
            v.x / 1e5,
            v.y / 1e5,
            v.z / 1e5
        ));
    }
    let read = |units: fluxcal::table::Units| {
        let options = TableOptions {
            units: Some(units),
            ..TableOptions::default()
        };
        parse_table(&csv, &options).unwrap().vectors()
    };
    let (gauss, as_nt) = (
        read(fluxcal::table::Units::Gauss),
        read(fluxcal::table::Units::NanoTesla),
    );
    let rel = |a: f64, b: f64| (a - b).abs() / a.abs().max(b.abs()).max(1e-300);
    for kind in [OrthogonalityModelKind::Full, OrthogonalityModelKind::Angles] {
        let options = OrthogonalityOptions {
            model: kind,
            ..OrthogonalityOptions::default()
        };
        let g = fit_orthogonality(&gauss, &options).unwrap();
        let n = fit_orthogonality(&as_nt, &options).unwrap();
        let samples =
            |f: &fluxcal::OrthogonalityFit| f.outliers.iter().map(|o| o.sample).collect::<Vec<_>>();
        assert_eq!(samples(&g), samples(&n), "{kind:?}");
        if kind == OrthogonalityModelKind::Full {
            assert_eq!(samples(&g), [8, 56, 121, 192, 261, 334]);
        }
        for (a, b) in [
            (g.model.alpha_deg, n.model.alpha_deg),
            (g.model.beta_deg, n.model.beta_deg),
            (g.model.gamma_deg, n.model.gamma_deg),
        ] {
            assert!(rel(a, b) < 1e-9, "{kind:?}: {a} in G, {b} as nT");
        }
        for k in 0..3 {
            assert!(
                rel(g.model.gains[k], n.model.gains[k]) < 1e-9,
                "{kind:?} gain {k}"
            );
            let (a, b) = (g.model.offsets_nt[k], 1e5 * n.model.offsets_nt[k]);
            assert!(
                rel(a, b) < 1e-9 || a.abs() < 1e-6,
                "{kind:?} offset {k}: {a}, {b}"
            );
        }
    }
}

/// `model: auto` with a reference field on a sensor whose gains are all 1 % high: the angles
/// model, which cannot scale, has a held-out error of hundreds of nT and the full model wins.
#[test]
fn auto_with_a_reference_field_chooses_the_model_that_fits_the_gains() {
    let field = SimulationOptions::default().field_nt;
    let truth = OrthogonalityModel {
        gains: [1.01, 1.01, 1.01],
        offsets_nt: [0.0; 3],
        ..sensor()
    };
    let raw = simulate(&SimulationOptions {
        run: RunKind::Attitudes,
        samples: 300,
        orthogonality: truth,
        noise_nt: 1.0,
        seed: 41,
        ..SimulationOptions::default()
    })
    .unwrap();
    let fit = fit_orthogonality(
        &raw,
        &OrthogonalityOptions {
            model: OrthogonalityModelKind::Auto,
            reference_field_nt: Some(Vector3::from(field).norm()),
            ..OrthogonalityOptions::default()
        },
    )
    .unwrap();
    let choice = fit.model_choice.expect("auto says what it compared");
    let angles = choice
        .compared
        .iter()
        .find(|c| c.model == "angles")
        .and_then(|c| c.held_out_rms_nt)
        .unwrap();
    assert!(
        angles > 100.0,
        "the angles model's held-out error {angles} nT"
    );
    assert_eq!(choice.chosen, "full", "{choice:?}");
}

/// The general rule finds what the flat-axis rule names: with that rule off, the level turn's
/// common scale of kx and ky is a near-null combination of the gains, held at the start; the
/// fit's ratio ky/kx is the truth's within 0.004 and its |B| spread that of kx fixed as the
/// gauge within 10 % (the figure). (The exact gauge stays the rule's: the held
/// direction is the scale only to first order, so the held gains are 1.17 and not 1.)
#[test]
fn a_level_turns_common_scale_is_found_as_a_near_null_combination_of_the_gains() {
    let (truth, raw) = wobbly_level_turn(7);
    let by_rule = fit_orthogonality(&raw, &full()).unwrap();
    let general = fit_orthogonality(
        &raw,
        &OrthogonalityOptions {
            min_axis_variation: 0.0,
            ..full()
        },
    )
    .unwrap();
    let warnings = general.report.warnings.join(" ");
    assert!(
        warnings.contains("the attitudes do not determine one combination of the gains (k"),
        "{warnings}"
    );
    let ratio = general.model.gains[1] / general.model.gains[0];
    assert!((ratio - truth.gains[1]).abs() < 0.004, "ky/kx {ratio}");
    let (a, b) = (by_rule.report.after.std_nt, general.report.after.std_nt);
    assert!(
        (a - b).abs() < 0.1 * a,
        "|B| std {a} nT by the rule, {b} nT held"
    );
}

/// A step whose temperature column is shorter than its samples, through the library's
/// `calibrate` (the CLI and the page check lengths first): a refusal in words, never a panic
/// (the certificate's corrected-|B| range, made a block at a time, slices the column).
#[test]
fn a_short_temperature_column_is_no_panic() {
    let samples = simulate(&SimulationOptions {
        samples: 300,
        seed: 3,
        ..SimulationOptions::default()
    })
    .unwrap();
    let temperatures = vec![20.0; 200];
    let got = calibrate(
        &CalibrationInput {
            orthogonality: Some(StepInput {
                samples: &samples,
                temperature_c: Some(&temperatures),
                ..StepInput::default()
            }),
            ..CalibrationInput::default()
        },
        &CalibrateOptions::default(),
    );
    let e = got.expect_err("a temperature column of the wrong length is refused");
    assert_eq!(
        e.to_string(),
        "orthogonality step: invalid option: the temperature has 200 values for 300 samples"
    );
}
