//! Subcommands of the `safecell` binary that have their own file, and the
//! argument parsers they share.

use std::path::PathBuf;

use safecell::robot::PackageMap;
use safecell::scenario::{ScenarioError, check_override};

pub mod kin;
pub mod sweep;
pub mod view;

/// A mistake in how the command was called (exit status 2, like clap's own).
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct UsageError(pub String);

/// `--set KEY=VALUE`: the form is checked here, so that a malformed one is
/// a usage error; the key and value are checked against the scenario.
pub fn parse_set(arg: &str) -> Result<String, String> {
    match check_override(arg) {
        Ok(()) => Ok(arg.to_string()),
        // clap names the option and the value: give the reason only.
        Err(ScenarioError::Override { reason, .. }) => Err(reason),
        Err(other) => Err(other.to_string()),
    }
}

/// `--package-path NAME=DIR`.
pub fn parse_package_path(arg: &str) -> Result<(String, PathBuf), String> {
    // clap shows the value itself.
    PackageMap::parse_entry(arg).map_err(|_| "expected NAME=DIR, both non-empty, e.g. my_robot=./urdf".to_string())
}

/// A count that must be at least 1 (`--runs`).
pub fn parse_count(arg: &str) -> Result<u64, String> {
    match arg.trim().parse::<u64>() {
        Ok(0) => Err("must be at least 1".into()),
        Ok(n) => Ok(n),
        Err(_) => Err("expected a whole number >= 1".into()),
    }
}

/// An image file to write: safecell writes PNG, so the name must say so.
pub fn parse_png_path(arg: &str) -> Result<PathBuf, String> {
    let path = PathBuf::from(arg);
    match path.extension().and_then(|e| e.to_str()) {
        Some(e) if e.eq_ignore_ascii_case("png") => Ok(path),
        _ => Err("images are written as PNG: give a file name ending in .png".into()),
    }
}

/// `1 run`, `2 runs`: a count and its noun (English plural in -s).
pub fn count(n: impl Into<u64>, noun: &str) -> String {
    let n = n.into();
    if n == 1 { format!("1 {noun}") } else { format!("{n} {noun}s") }
}
