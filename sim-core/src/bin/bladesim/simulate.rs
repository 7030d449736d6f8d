//! `bladesim simulate`.

use crate::Report;

/// Arguments of `bladesim simulate`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs `bladesim simulate`.
pub fn run(_args: &Args) -> anyhow::Result<Report> {
    anyhow::bail!("`bladesim simulate` is not built yet")
}
