//! Helpers of the integration tests that run the built `tram` program.
#![allow(dead_code)] // each test crate uses its own part

use std::path::PathBuf;
use std::process::{Command, Output};

/// Runs `tram` with `args` and waits for it.
pub fn tram(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tram"))
        .args(args)
        .output()
        .expect("tram runs")
}

/// A fresh (removed) folder for a test's results, unique to the suite, the test and the
/// process, under the system's temporary directory.
pub fn out_dir(suite: &str, name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("tram-{suite}-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}
