//! `bladesim aero`.

use crate::Report;

/// Arguments of `bladesim aero`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs `bladesim aero`.
pub fn run(_args: &Args) -> anyhow::Result<Report> {
    anyhow::bail!("`bladesim aero` is not built yet")
}
