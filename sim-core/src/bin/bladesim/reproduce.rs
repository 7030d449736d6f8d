//! `bladesim reproduce`.

use crate::Report;

/// Arguments of `bladesim reproduce`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs `bladesim reproduce`.
pub fn run(_args: &Args) -> anyhow::Result<Report> {
    anyhow::bail!("`bladesim reproduce` is not built yet")
}
