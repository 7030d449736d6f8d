//! `bladesim plant`.

use crate::Report;

/// Arguments of `bladesim plant`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs `bladesim plant`.
pub fn run(_args: &Args) -> anyhow::Result<Report> {
    anyhow::bail!("`bladesim plant` is not built yet")
}
