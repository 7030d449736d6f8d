//! `bladesim lti`.

use crate::Report;

/// Arguments of `bladesim lti`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs `bladesim lti`.
pub fn run(_args: &Args) -> anyhow::Result<Report> {
    anyhow::bail!("`bladesim lti` is not built yet")
}
