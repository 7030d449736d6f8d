//! `bladesim design`.

use crate::Report;

/// Arguments of `bladesim design`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs `bladesim design`.
pub fn run(_args: &Args) -> anyhow::Result<Report> {
    anyhow::bail!("`bladesim design` is not built yet")
}
