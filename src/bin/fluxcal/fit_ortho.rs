//! `fluxcal fit-ortho`: the orthogonality correction from samples at arbitrary attitudes.

use std::path::PathBuf;

use clap::Args;
use fluxcal::{calibrate, CalibrateOptions, CalibrationInput};

use crate::args::{apply_settings, ortho_options, CertArgs, InputArgs, OrthoArgs, SiteArgs};
use crate::io::{in_file, read_reference, read_table_recorded, step_of};
use crate::output::{print_ortho, print_rejected, print_site_check};
use crate::Failure;

/// The arguments of `fluxcal fit-ortho`.
#[derive(Args)]
pub struct FitOrthoArgs {
    /// CSV/TSV/whitespace file of raw readings.
    file: PathBuf,
    #[command(flatten)]
    ortho: OrthoArgs,
    #[command(flatten)]
    input: InputArgs,
    #[command(flatten)]
    site: SiteArgs,
    #[command(flatten)]
    cert: CertArgs,
    /// Also compute the leave-one-out held-out |B| error (N extra fits).
    #[arg(long)]
    held_out: bool,
    /// Set any orthogonality option by its name, e.g. maxCondition=1e7 or lm.maxIterations=50 (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    settings: Vec<String>,
    /// Print the fluxcal/2 calibration document instead of a summary.
    #[arg(long)]
    json: bool,
}

pub fn run(args: FitOrthoArgs) -> Result<(), Failure> {
    let FitOrthoArgs {
        file,
        ortho,
        input,
        site,
        cert,
        held_out,
        settings,
        json,
    } = args;
    let (table, samples, record) = read_table_recorded(&file, &input)?;
    let rejected = table.rejected_lines.clone();
    let mut options = CalibrateOptions {
        orthogonality: apply_settings(ortho_options(&ortho)?, &settings)?,
        held_out,
        ..CalibrateOptions::default()
    };
    site.apply(&mut options, ortho.reference_field.as_deref());
    cert.apply(&mut options, vec![record]);
    let reference = read_reference(ortho.reference_series.as_deref())?;
    let step = step_of(&table, &samples);
    let cal = calibrate(
        &CalibrationInput {
            orthogonality: Some(step),
            reference_series: reference.as_ref(),
            ..CalibrationInput::default()
        },
        &options,
    )
    .map_err(|e| in_file(&file, e.reason()))?;
    if json {
        println!("{}", cal.document.to_json());
    } else if let (Some(fit), Some(section)) = (&cal.orthogonality, &cal.document.orthogonality) {
        print_rejected(&file, &rejected);
        print_ortho(fit, section);
        print_site_check(&cal.document);
    }
    Ok(())
}
