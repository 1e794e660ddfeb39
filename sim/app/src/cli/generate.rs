//! `tram generate FILE [-o OUT] [--stats]`: the generated Rust of a spec, for inspection.
use super::CliError;
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct GenerateArgs {
    /// The model spec file (TOML).
    pub file: PathBuf,
    /// Write the code to this file instead of standard output.
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Print lines and operation counts per generated function (to stderr when the code goes
    /// to stdout), and a warning when the model is past the size where its generated code
    /// compiles slowly or runs slower than the numeric engine (docs/performance.md).
    #[arg(long)]
    pub stats: bool,
}

pub fn run(args: &GenerateArgs) -> Result<(), CliError> {
    let model = super::check::load(&args.file)?;
    super::check::warn(&args.file, &model);
    let generated = codegen::generate(&model, &args.file.display().to_string());
    match &args.output {
        Some(path) => super::write_atomically(path, generated.code.as_bytes())?,
        None => print!("{}", generated.code),
    }
    if args.stats {
        let mut table: String = generated.stats.iter().map(|s| format!("{s}\n")).collect();
        if let Some(w) = codegen::size_warning(&model.name, &generated.stats) {
            table += &format!("warning: {w}\n");
        }
        if args.output.is_some() {
            print!("{table}")
        } else {
            eprint!("{table}")
        }
    }
    Ok(())
}
