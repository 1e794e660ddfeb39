//! `tram plot DIR`: draws the plots again from a result folder written by `tram run` (the
//! comparisons into DIR/plots, each bogie's overview into DIR/<model>).
use super::CliError;
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct PlotArgs {
    /// A result folder of `tram run` (with one subfolder per bogie).
    pub dir: PathBuf,
    /// Bogies to plot (comma-separated); default: every bogie folder in DIR.
    #[arg(long, value_delimiter = ',')]
    pub model: Vec<String>,
}

pub fn run(args: &PlotArgs) -> Result<(), CliError> {
    if !args.dir.is_dir() {
        return Err(CliError::input(format!(
            "{} is not a folder",
            args.dir.display()
        )));
    }
    let models = if args.model.is_empty() {
        crate::plots::result_folders(&args.dir).map_err(|e| CliError::input(e.to_string()))?
    } else {
        args.model.clone()
    };
    if models.is_empty() {
        return Err(CliError::input(format!(
            "{} has no bogie result folders (DIR/<model>/summary.json and wheels.csv)",
            args.dir.display()
        )));
    }
    for m in &models {
        let dir = args.dir.join(m);
        if !dir.join("summary.json").is_file() || !dir.join("wheels.csv").is_file() {
            return Err(CliError::input(format!(
                "{} is not a bogie result folder (no summary.json or wheels.csv)",
                dir.display()
            )));
        }
    }
    let written =
        crate::plots::draw(&args.dir, &models).map_err(|e| CliError::failure(e.to_string()))?;
    if written.is_empty() {
        return Err(CliError::input(format!(
            "nothing to plot in {}: no bogie's histories have two samples (a run that failed at its start)",
            args.dir.display()
        )));
    }
    for path in &written {
        println!("{}", path.display());
    }
    Ok(())
}
