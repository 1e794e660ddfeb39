//! `tram generate FILE [-o OUT] [--stats]`: the generated Rust of a spec, for inspection.
use super::CliError;
use codegen::GENERATED_HEADER;
use std::path::{Path, PathBuf};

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
    /// Write over an existing file that does not hold generated code.
    #[arg(long)]
    pub force: bool,
}

pub fn run(args: &GenerateArgs) -> Result<(), CliError> {
    if let Some(path) = &args.output {
        refuse_to_overwrite(&args.file, path, args.force)?;
    }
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

/// The output may replace generated code, never the spec itself nor (without `--force`) any
/// other file.
fn refuse_to_overwrite(spec: &Path, output: &Path, force: bool) -> Result<(), CliError> {
    if let (Ok(a), Ok(b)) = (spec.canonicalize(), output.canonicalize())
        && a == b
    {
        return Err(CliError::input(format!(
            "-o {} is the spec itself: the generated code would replace it",
            output.display()
        )));
    }
    let generated = |text: &[u8]| text.starts_with(GENERATED_HEADER.as_bytes());
    match std::fs::read(output) {
        Ok(text) if !generated(&text) && !force => Err(CliError::input(format!(
            "{} exists and does not hold generated code (it does not begin with `{GENERATED_HEADER}`): not written over without --force",
            output.display()
        ))),
        _ => Ok(()),
    }
}
