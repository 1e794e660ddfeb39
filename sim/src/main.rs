//! `tram`: symbolic-to-code multibody dynamics of rail vehicles.
use clap::{Parser, Subcommand};
use sim::cli;

#[derive(Parser)]
#[command(name = "tram", version, about = "Symbolic-to-code multibody dynamics of rail vehicles")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Wheel-rail contact calculator: Hertz ellipse, Kalker coefficients, creep forces.
    Contact(cli::contact::ContactArgs),
}

fn main() {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Contact(args) => cli::contact::run(args),
    };
    if let Err(e) = result {
        eprintln!("error: {e}");
        std::process::exit(e.code);
    }
}
