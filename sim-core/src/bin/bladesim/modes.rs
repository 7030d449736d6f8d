//! `bladesim modes`.

use crate::Report;

/// Arguments of `bladesim modes`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs `bladesim modes`.
pub fn run(_args: &Args) -> anyhow::Result<Report> {
    anyhow::bail!("`bladesim modes` is not built yet")
}
