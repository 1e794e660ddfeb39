//! `tram contact`: the wheel-rail contact calculator (to be written).
use super::CliError;

#[derive(Debug, clap::Args)]
pub struct ContactArgs {}

pub fn run(_args: &ContactArgs) -> Result<(), CliError> {
    Err(CliError::failure("tram contact is not written yet"))
}
