//! The runtime: track geometry, wheel-rail contact, constraint reduction, integration, and the
//! `tram` command-line program's subcommands.
pub mod cli;
pub mod constraints;
pub mod contact;
pub mod integrate;
pub mod loads;
pub mod output;
pub mod plots;
pub mod run;
pub mod scenario;
pub mod sweep;
pub mod track;
pub mod vehicle;
