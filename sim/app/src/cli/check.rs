//! `tram check FILE`: validate a spec file (exit 0 with a summary, 2 with diagnostics).
use super::CliError;
use std::path::{Path, PathBuf};

#[derive(Debug, clap::Args)]
pub struct CheckArgs {
    /// The model spec file (TOML).
    pub file: PathBuf,
}

pub fn run(args: &CheckArgs) -> Result<(), CliError> {
    let model = load(&args.file)?;
    warn(&args.file, &model);
    let free = model.free_coordinates().len();
    let driven = model.driven_coordinates().len();
    let runtime = model.parameters.iter().filter(|p| p.runtime).count();
    println!(
        "{}: ok: model `{}`, {} bodies, {} DOF ({} coordinates, {} driven, {} constraint equations), {} parameters ({} runtime)",
        args.file.display(),
        model.name,
        model.bodies.len(),
        free.saturating_sub(model.constraint_equations()),
        free,
        driven,
        model.constraint_equations(),
        model.parameters.len(),
        runtime
    );
    if !model.build {
        println!(
            "{}: left out of the default build ([model] build = false): not compiled into `generated`; \
             evaluate it with `tram eval FILE --engine numeric`, or build it with TRAM_MODELS={}",
            args.file.display(),
            model.name
        );
    }
    Ok(())
}

/// Loads and validates a spec file; diagnostics become an input error (exit 2).
pub fn load(path: &Path) -> Result<model_spec::Model, CliError> {
    model_spec::load(path).map_err(|d| CliError::diagnostics(d.to_string()))
}

/// Prints the spec's warnings (valid, but likely mistakes) to stderr.
pub fn warn(path: &Path, model: &model_spec::Model) {
    for w in model.warnings() {
        eprintln!("{}: warning: {w}", path.display());
    }
}
