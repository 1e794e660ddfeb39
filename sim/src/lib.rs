//! The runtime: track geometry, wheel-rail contact, constraint reduction, integration, the
//! vehicles, scenarios and runs. It knows nothing of files, plots or the command line: the
//! `tram` program (`sim/app/`) uses it through this crate's public API. Comments cite the
//! physics as `physics.md N.N`: the sections of docs/physics.md.
pub mod constraints;
pub mod contact;
pub mod integrate;
pub mod loads;
pub mod run;
pub mod scenario;
pub mod track;
pub mod vehicle;
