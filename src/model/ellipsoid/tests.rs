use super::*;
use crate::simulate::{simulate, SimulationOptions};

fn full_truth() -> OrthogonalityModel {
    OrthogonalityModel {
        kind: OrthogonalityModelKind::Full,
        alpha_deg: 0.6,
        beta_deg: -0.8,
        gamma_deg: -0.3,
        gains: [1.003, 0.996, 1.0],
        offsets_nt: [-330.0, -270.0, 200.0],
    }
}

fn readings(truth: OrthogonalityModel, samples: usize, noise_nt: f64) -> Vec<Vector3<f64>> {
    simulate(&SimulationOptions {
        samples,
        orthogonality: truth,
        noise_nt,
        seed: 7,
        ..SimulationOptions::default()
    })
    .unwrap()
}

/// The simulator's field, nT.
fn field_nt() -> f64 {
    Vector3::from(SimulationOptions::default().field_nt).norm()
}

fn assert_model_close(got: &OrthogonalityModel, want: &OrthogonalityModel, tol: f64) {
    let pairs = [
        ("alpha_deg", got.alpha_deg, want.alpha_deg),
        ("beta_deg", got.beta_deg, want.beta_deg),
        ("gamma_deg", got.gamma_deg, want.gamma_deg),
        ("kx", got.gains[0], want.gains[0]),
        ("ky", got.gains[1], want.gains[1]),
        ("kz", got.gains[2], want.gains[2]),
        ("ox_nt", got.offsets_nt[0], want.offsets_nt[0]),
        ("oy_nt", got.offsets_nt[1], want.offsets_nt[1]),
        ("oz_nt", got.offsets_nt[2], want.offsets_nt[2]),
    ];
    for (name, g, w) in pairs {
        assert!((g - w).abs() <= tol, "{name}: got {g}, want {w} ± {tol}");
    }
}

#[test]
fn translation_moves_the_monomials() {
    let w = Vector3::new(3.0, -5.0, 7.0);
    let d = Vector3::new(-11.0, 13.0, 2.0);
    let got = translation(&d) * SVector::<f64, MONOMIALS>::from(monomials(&w));
    let want = monomials(&(w + d));
    for (g, w) in got.iter().zip(want) {
        assert!((g - w).abs() < 1e-12, "{got} against {want:?}");
    }
}

/// The moments in blocks (of 64 samples here) have the same bits in 1, 2, 3 or 7 parts, with
/// and without a mask, and are one pass's to rounding.
#[test]
fn moments_in_blocks_have_the_same_bits_in_any_number_of_parts() {
    let samples = readings(full_truth(), 2001, 1.0);
    let whole = QuadraticMoments::of(&samples);
    let mask: Vec<bool> = (0..samples.len()).map(|i| i % 13 == 5 || i < 70).collect();
    let split = crate::parallel::same_in_any_parts(64, || QuadraticMoments::of(&samples));
    crate::parallel::same_in_any_parts(64, || QuadraticMoments::of_kept(&samples, Some(&mask)));
    assert_eq!(split.count(), whole.count());
    assert_eq!(split.shift_nt(), whole.shift_nt());
    let (a, b) = (split.full_scatter(), whole.full_scatter());
    for i in 0..MONOMIALS {
        for j in 0..MONOMIALS {
            let scale = b[(i, i)].abs().max(b[(j, j)].abs()).sqrt().max(1.0);
            assert!(
                (a[(i, j)] - b[(i, j)]).abs() <= 1e-9 * scale * scale,
                "scatter ({i}, {j}): {} against {}",
                a[(i, j)],
                b[(i, j)]
            );
        }
    }
}

#[test]
fn pushing_one_by_one_equals_of_and_merging_halves_equals_the_whole() {
    let samples = readings(full_truth(), 2000, 1.0);
    let mut live = LiveOrthogonality::new();
    for s in &samples {
        live.push(s.x, s.y, s.z);
    }
    let whole = QuadraticMoments::of(&samples);
    assert_eq!(live.moments(), &whole);
    assert_eq!(live.count(), 2000);
    // Two halves, each about its own first reading, merged: the same scatter about the first.
    let mut merged = QuadraticMoments::of(&samples[..700]);
    merged.merge(&QuadraticMoments::of(&samples[700..]));
    assert_eq!(merged.count(), whole.count());
    assert_eq!(merged.shift_nt(), whole.shift_nt());
    let (a, b) = (merged.full_scatter(), whole.full_scatter());
    for i in 0..MONOMIALS {
        for j in 0..MONOMIALS {
            let scale = (a[(i, i)] * a[(j, j)]).sqrt();
            assert!(
                (a[(i, j)] - b[(i, j)]).abs() <= 1e-12 * scale,
                "({i}, {j}): {} against {}",
                a[(i, j)],
                b[(i, j)]
            );
        }
    }
    // Into nothing, and nothing into something.
    let mut empty = QuadraticMoments::new();
    empty.merge(&whole);
    assert_eq!(empty, whole);
    let mut same = whole.clone();
    same.merge(&QuadraticMoments::new());
    assert_eq!(same, whole);
}

#[test]
fn noise_free_estimates_are_the_truth() {
    let truth = full_truth();
    let mut live = LiveOrthogonality::new();
    for s in readings(truth, 500, 0.0) {
        live.push(s.x, s.y, s.z);
    }
    let (model, field) = live.estimate(true).unwrap();
    assert_model_close(&model, &truth, 1e-6);
    assert!((field - field_nt()).abs() < 1e-6, "{field}");

    let angles = OrthogonalityModel::angles(0.6, -0.8, -0.3);
    let mut live = LiveOrthogonality::new();
    for s in readings(angles, 500, 0.0) {
        live.push(s.x, s.y, s.z);
    }
    let (model, field) = live.estimate(false).unwrap();
    assert_model_close(&model, &angles, 1e-6);
    assert!((field - field_nt()).abs() < 1e-6, "{field}");
}

#[test]
fn the_fit_does_not_depend_on_the_shift_point() {
    let truth = full_truth();
    let samples = readings(truth, 3000, 1.0);
    let first = QuadraticMoments::of(&samples).algebraic_fit(true).unwrap();
    let mut about = QuadraticMoments::about(Vector3::new(-300.0, -250.0, 180.0));
    for s in &samples {
        about.push(s);
    }
    let centred = about.algebraic_fit(true).unwrap();
    assert_model_close(&first.model, &centred.model, 1e-8);
    // And it is near the truth: within a few of the fit's standard errors at 1 nT noise.
    assert_model_close(&first.model, &truth, 0.05);
}

#[test]
fn absolute_gains_from_a_known_field() {
    let truth = OrthogonalityModel {
        gains: [1.003, 0.996, 1.002],
        ..full_truth()
    };
    let e = QuadraticMoments::of(&readings(truth, 500, 0.0))
        .algebraic_fit(true)
        .unwrap();
    let model = e.with_reference(field_nt()).unwrap();
    assert_model_close(&model, &truth, 1e-6);
    assert!(e.with_reference(-1.0).is_none());
}

#[test]
fn too_few_or_degenerate_readings_give_none() {
    let samples = readings(full_truth(), 8, 0.0);
    assert!(QuadraticMoments::of(&samples).algebraic_fit(true).is_none());
    assert!(QuadraticMoments::of(&samples[..5])
        .algebraic_fit(false)
        .is_none());
    assert!(QuadraticMoments::new().algebraic_fit(false).is_none());
    // Readings on a circle (a turn about Z on a level base) do not determine an ellipsoid.
    let circle: Vec<Vector3<f64>> = (0..100)
        .map(|i| {
            let t = f64::from(i) * 0.0628;
            Vector3::new(30000.0 * t.cos(), 30000.0 * t.sin(), 40000.0)
        })
        .collect();
    assert!(QuadraticMoments::of(&circle).algebraic_fit(true).is_none());
    let mut live = LiveOrthogonality::new();
    live.push(f64::NAN, 1.0, 2.0);
    assert_eq!((live.count(), live.rejected()), (0, 1));
}

#[test]
fn live_standard_errors_are_the_full_fits_and_shrink_as_readings_arrive() {
    use crate::model::orthogonality::{fit_orthogonality, OrthogonalityOptions};
    use crate::solve::robust::RobustOptions;
    for (kind, truth) in [
        (OrthogonalityModelKind::Full, full_truth()),
        (
            OrthogonalityModelKind::Angles,
            OrthogonalityModel::angles(0.6, -0.8, -0.3),
        ),
    ] {
        let full = kind == OrthogonalityModelKind::Full;
        let samples = readings(truth, 2000, 2.0);
        let moments = QuadraticMoments::of(&samples);
        let e = moments.algebraic_fit(full).unwrap();
        let live = moments.standard_errors(&e.model, e.field_nt).unwrap();
        let fit = fit_orthogonality(
            &samples,
            &OrthogonalityOptions {
                model: kind,
                robust: RobustOptions {
                    enabled: false,
                    ..RobustOptions::default()
                },
                ..OrthogonalityOptions::default()
            },
        )
        .unwrap();
        let (a, b) = (live.model, fit.std_err);
        let mut pairs = vec![
            ("alpha", a.alpha_deg, b.alpha_deg),
            ("beta", a.beta_deg, b.beta_deg),
            ("gamma", a.gamma_deg, b.gamma_deg),
        ];
        if full {
            pairs.extend([
                ("kx", a.gains[0], b.gains[0]),
                ("ky", a.gains[1], b.gains[1]),
                ("ox", a.offsets_nt[0], b.offsets_nt[0]),
                ("oy", a.offsets_nt[1], b.offsets_nt[1]),
                ("oz", a.offsets_nt[2], b.offsets_nt[2]),
            ]);
        }
        for (name, live_se, fit_se) in pairs {
            assert!(
                fit_se > 0.0 && (live_se / fit_se - 1.0).abs() < 0.05,
                "{kind:?} {name}: live {live_se}, full fit {fit_se}"
            );
        }
        // The residual spread: the simulated |B| noise (2 nT per component).
        let r = fit.report.after.std_nt;
        assert!(
            (live.residual_std_nt / r - 1.0).abs() < 0.05,
            "residual {} vs {r}",
            live.residual_std_nt
        );
        // A quarter of the readings: about twice the standard error.
        let q = QuadraticMoments::of(&samples[..500]);
        let eq = q.algebraic_fit(full).unwrap();
        let lq = q.standard_errors(&eq.model, eq.field_nt).unwrap();
        let ratio = lq.model.alpha_deg / live.model.alpha_deg;
        assert!((1.6..2.5).contains(&ratio), "{kind:?}: σ(α) ratio {ratio}");
    }
    // Monte Carlo: the spread of the live estimate over 200 sessions is its reported σ.
    let (mut alphas, mut offsets, mut sigma_alpha, mut sigma_ox) = (vec![], vec![], 0.0, 0.0);
    for seed in 0..200 {
        let samples = simulate(&SimulationOptions {
            samples: 300,
            orthogonality: full_truth(),
            noise_nt: 2.0,
            seed: 1000 + seed,
            ..SimulationOptions::default()
        })
        .unwrap();
        let m = QuadraticMoments::of(&samples);
        let e = m.algebraic_fit(true).unwrap();
        let se = m.standard_errors(&e.model, e.field_nt).unwrap();
        alphas.push(e.model.alpha_deg);
        offsets.push(e.model.offsets_nt[0]);
        sigma_alpha += se.model.alpha_deg / 200.0;
        sigma_ox += se.model.offsets_nt[0] / 200.0;
    }
    for (name, spread, sigma) in [
        (
            "alpha",
            crate::solve::stats::sample_std(&alphas),
            sigma_alpha,
        ),
        ("ox", crate::solve::stats::sample_std(&offsets), sigma_ox),
    ] {
        assert!(
            (spread / sigma - 1.0).abs() < 0.15,
            "{name}: Monte Carlo spread {spread}, reported σ {sigma}"
        );
    }
    // No more readings than parameters: none.
    let few = QuadraticMoments::of(&readings(full_truth(), 9, 0.0));
    let e = QuadraticMoments::of(&readings(full_truth(), 500, 0.0))
        .algebraic_fit(true)
        .unwrap();
    assert!(few.standard_errors(&e.model, e.field_nt).is_none());
}

#[test]
fn moments_of_many_readings_at_once_are_those_pushed_one_by_one() {
    let samples = readings(full_truth(), 3000, 2.0);
    let left_out: Vec<bool> = (0..samples.len()).map(|i| i % 7 == 3 || i < 2).collect();
    let mut one_by_one = QuadraticMoments::new();
    for (s, &out) in samples.iter().zip(&left_out) {
        if !out {
            one_by_one.push(s);
        }
    }
    let mut at_once = QuadraticMoments::new();
    at_once.push_kept(&samples[..1000], Some(&left_out[..1000]));
    at_once.push_kept(&samples[1000..], Some(&left_out[1000..]));
    assert_eq!(at_once.count(), one_by_one.count());
    assert_eq!(at_once.shift_nt, one_by_one.shift_nt);
    // the 35 products' sums give every one of the 55 sums, to rounding
    for a in 0..MONOMIALS {
        for b in a..MONOMIALS {
            let (p, q) = (at_once.scatter[(a, b)], one_by_one.scatter[(a, b)]);
            assert!(
                (p - q).abs() <= 1e-12 * q.abs().max(1.0),
                "({a}, {b}): {p} vs {q}"
            );
        }
    }
    // every reading left out: nothing added, no shift point taken
    let mut none = QuadraticMoments::new();
    none.push_kept(&samples[..5], Some(&[true; 5]));
    assert_eq!((none.count(), none.shift_nt), (0, None));
}

#[test]
fn the_35_products_are_each_at_their_own_place() {
    let u = Vector3::new(1.3, -0.7, 2.1);
    let p = products(&u);
    let mut seen = [false; PRODUCTS];
    for d in 0..=4usize {
        for i in (0..=d).rev() {
            for j in (0..=d - i).rev() {
                let k = d - i - j;
                let at = product_index([i, j, k]);
                assert!(!seen[at], "two products at {at}");
                seen[at] = true;
                let want = u.x.powi(i as i32) * u.y.powi(j as i32) * u.z.powi(k as i32);
                assert!(
                    (p[at] - want).abs() <= 1e-12 * want.abs().max(1.0),
                    "x^{i} y^{j} z^{k}: {} vs {want}",
                    p[at]
                );
            }
        }
    }
    assert!(seen.iter().all(|&s| s));
    // the monomials' powers and factors are the monomials'
    let phi = monomials(&u);
    for (a, &([i, j, k], c)) in MONOMIAL_POWERS.iter().enumerate() {
        let want = c * p[product_index([i, j, k])];
        assert!(
            (phi[a] - want).abs() <= 1e-12 * want.abs().max(1.0),
            "φ{a}: {} vs {want}",
            phi[a]
        );
    }
}

#[test]
fn live_readings_pushed_at_once_are_those_pushed_one_by_one() {
    let mut samples = readings(full_truth(), 500, 1.0);
    samples[17] = Vector3::new(f64::NAN, 1.0, 2.0);
    let (mut one, mut all) = (LiveOrthogonality::new(), LiveOrthogonality::new());
    for s in &samples {
        one.push(s.x, s.y, s.z);
    }
    all.push_samples(&samples);
    // into new moments: the same bits, the bad reading counted, not added
    assert_eq!(all.moments(), one.moments());
    assert_eq!((all.rejected(), all.count()), (1, 499));
}
