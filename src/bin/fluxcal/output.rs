//! The printed summaries: skipped lines, the fits, the compass figures, the site check.

use std::path::Path;

use fluxcal::error::{round_to_uncertainty, significant};
use fluxcal::table::RejectedLine;
use fluxcal::{
    CalibrationDocument, MeasuredHeading, OrthogonalityFit, OrthogonalityModelKind,
    OrthogonalitySection, TiltFit, TiltSection,
};

pub fn print_rejected(path: &Path, rejected: &[RejectedLine]) {
    for r in rejected {
        eprintln!(
            "fluxcal: {} line {}: skipped: {}",
            path.display(),
            r.line,
            r.reason
        );
    }
}

/// A parameter's line: its value and u to GUM 7.2.6's rounding (u to two significant digits,
/// the value to the same place), and U with its coverage factor where the document has one.
fn parameter_line(name: &str, value: f64, u: f64, k: Option<f64>) {
    if u == 0.0 {
        println!("  {name:<10} {:>12}   (fixed)", significant(value, 7));
        return;
    }
    let (v, us) = round_to_uncertainty(value, u);
    match k {
        Some(k) => {
            let (_, big) = round_to_uncertainty(value, k * u);
            println!("  {name:<10} {v:>12}   u {us:<10} U {big} (k = {k:.2}, ≈95 %)");
        }
        None => println!("  {name:<10} {v:>12}   u {us}"),
    }
}

/// The orthogonality fit and its section (the standard uncertainties u with k = 1, and the
/// expanded U = k·u).
pub fn print_ortho(fit: &OrthogonalityFit, section: &OrthogonalitySection) {
    let m = &fit.model;
    let e = &section.std_err;
    let k = section.uncertainty.as_ref().map(|u| u.coverage_factor);
    let r = &fit.report;
    println!(
        "orthogonality ({} model, {}, {} samples)",
        match m.kind {
            OrthogonalityModelKind::Angles => "angles",
            OrthogonalityModelKind::Full => "full",
            OrthogonalityModelKind::Auto => "auto",
        },
        r.method.name(),
        r.samples
    );
    println!("  u: standard uncertainty (k = 1); U = k·u, the expanded uncertainty");
    parameter_line("alpha_deg", m.alpha_deg, e.alpha_deg, k);
    parameter_line("beta_deg", m.beta_deg, e.beta_deg, k);
    parameter_line("gamma_deg", m.gamma_deg, e.gamma_deg, k);
    if m.kind == OrthogonalityModelKind::Full {
        for (i, axis) in ["x", "y", "z"].iter().enumerate() {
            parameter_line(&format!("k{axis}"), m.gains[i], e.gains[i], k);
        }
        for (i, axis) in ["x", "y", "z"].iter().enumerate() {
            parameter_line(&format!("o{axis}_nt"), m.offsets_nt[i], e.offsets_nt[i], k);
        }
    }
    // Without a reference the corrected |B| is in the Z axis's units (kz = 1).
    let units = if section.reference_field_nt.is_some() || section.reference_series.is_some() {
        "nT"
    } else {
        "nT in Z-axis units (kz = 1)"
    };
    println!(
        "  |B| std    {:>9} nT -> {} {units}",
        significant(r.before.std_nt, 4),
        significant(r.after.std_nt, 4)
    );
    println!(
        "  |B| ptp    {:>9} nT -> {} {units}",
        significant(r.before.ptp_nt, 4),
        significant(r.after.ptp_nt, 4)
    );
    if let Some(h) = section.held_out_rms_nt {
        println!("  held-out |B| error RMS (leave-one-out) {h:.2} nT");
    }
    println!("  {} iterations, {}", r.iterations, r.termination);
    for w in &r.warnings {
        println!("  warning: {w}");
    }
}

/// The tilt fit and its section: θ and φ against the turn axis.
pub fn print_tilt(fit: &TiltFit, section: &TiltSection) {
    let r = &fit.report;
    let e = &section.std_err;
    let k = section.uncertainty.as_ref().map(|u| u.coverage_factor);
    println!("tilt ({}, {} samples)", r.method.name(), r.samples);
    println!("  θ and φ against the turn axis; u: standard uncertainty (k = 1)");
    parameter_line("theta_deg", fit.angles.theta_deg, e.theta_deg, k);
    parameter_line("phi_deg", fit.angles.phi_deg, e.phi_deg, k);
    println!(
        "  Bz std     {:>9} nT -> {} nT",
        significant(r.before.std_nt, 4),
        significant(r.after.std_nt, 4)
    );
    println!(
        "  Bz ptp     {:>9} nT -> {} nT",
        significant(r.before.ptp_nt, 4),
        significant(r.after.ptp_nt, 4)
    );
    println!("  {} iterations, {}", r.iterations, r.termination);
    for w in &r.warnings {
        println!("  warning: {w}");
    }
}

/// The heading error and the deviation card, when the document has them.
pub fn print_compass(doc: &CalibrationDocument) {
    if let Some(h) = &doc.heading_error {
        let every = match h.azimuth_deg.as_slice() {
            [a, b, ..] => format!(" (azimuths every {}°)", b - a),
            _ => String::new(),
        };
        println!("heading error after both corrections");
        println!(
            "  from the standard errors  rms {:.4}°, max {:.4}°{every}",
            h.rms_deg, h.max_deg
        );
        println!(
            "  from the residuals        {:.4}° (horizontal field std {:.2} nT of {:.0} nT)",
            h.residual_deg, h.residual_horizontal_std_nt, h.horizontal_nt
        );
    }
    let Some(c) = &doc.deviation else { return };
    let measured = match c.measured_heading {
        MeasuredHeading::Given => "as given",
        MeasuredHeading::Azimuth => "atan2(By, Bx)",
        MeasuredHeading::ReversedAzimuth => "360° − atan2(By, Bx)",
    };
    println!(
        "deviation card ({} reference headings; measured heading {measured}; δ = measured − reference)",
        c.headings
    );
    let e = &c.std_err;
    println!(
        "  A {:+.3} ± {:.3}°   B {:+.3} ± {:.3}°   C {:+.3} ± {:.3}°   D {:+.3} ± {:.3}°   E {:+.3} ± {:.3}°",
        c.a_deg, e[0], c.b_deg, e[1], c.c_deg, e[2], c.d_deg, e[3], c.e_deg, e[4]
    );
    println!(
        "  worst error {:.3}° at heading {:.1}°; residual rms {:.3}°, worst residual {:.3}°",
        c.worst_error_deg, c.worst_error_heading_deg, c.residual_rms_deg, c.worst_residual_deg
    );
    for row in c.table.chunks(8) {
        let cells: Vec<String> = row
            .iter()
            .map(|(h, d)| format!("{h:>5.0}° {d:+6.2}"))
            .collect();
        println!("  {}", cells.join(" "));
    }
}

pub fn print_site_check(doc: &CalibrationDocument) {
    let Some(c) = &doc.site_check else { return };
    let m = &c.model;
    println!(
        "site check against {} at {:.4}, {:.4}, {} km (decimal year {:.2})",
        m.model, m.site.lat_deg, m.site.lon_deg, m.site.alt_km, m.date_decimal_year
    );
    if let Some(i) = c.measured_inclination_deg {
        println!(
            "  inclination measured {:.3}°, model {:.3} ± {:.2}°",
            i, m.inclination_deg, m.uncertainty.inclination_deg
        );
    }
    if let Some(f) = c.measured_f_nt {
        println!(
            "  total field measured {f:.1} nT, model {:.1} ± {:.0} nT",
            m.f_nt, m.uncertainty.f_nt
        );
    }
    for n in &c.notes {
        println!("  {}{n}", if c.flagged { "warning: " } else { "" });
    }
}
