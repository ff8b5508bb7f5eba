use fluxcal::*;
fn main() {
    let t1 = paper::table1();
    let t2 = paper::table2();
    for method in [Method::Lm, Method::PaperCg] {
        let o = fit_orthogonality(
            &t1,
            &OrthogonalityOptions {
                method,
                ..Default::default()
            },
        )
        .unwrap();
        println!(
            "{:?} {:?} se {:?} it {} {:?} before {:?} after {:?} cond {:.1} warn {:?}",
            method,
            o.model,
            o.std_err,
            o.report.iterations,
            o.report.termination,
            o.report.before,
            o.report.after,
            o.report.condition_number,
            o.report.warnings
        );
        let t = fit_tilt(
            &t2,
            &TiltOptions {
                orthogonality: Some(o.model),
                method,
                ..Default::default()
            },
        )
        .unwrap();
        println!(
            "  tilt {:?} se {:?} it {} {:?} before {:?} after {:?} warn {:?}",
            t.angles,
            t.std_err,
            t.report.iterations,
            t.report.termination,
            t.report.before,
            t.report.after,
            t.report.warnings
        );
    }
    let f = fit_orthogonality(
        &t1,
        &OrthogonalityOptions {
            model: OrthogonalityModelKind::Full,
            ..Default::default()
        },
    )
    .unwrap();
    println!(
        "full {:?} it {} after {:?} warn {:?} cond {}",
        f.model, f.report.iterations, f.report.after, f.report.warnings, f.report.condition_number
    );
    let h = leave_one_out(
        &t1,
        &OrthogonalityOptions {
            model: OrthogonalityModelKind::Full,
            ..Default::default()
        },
    )
    .unwrap();
    let ha = leave_one_out(&t1, &OrthogonalityOptions::default()).unwrap();
    println!("loo full {} angles {}", h.rms_nt, ha.rms_nt);
}
