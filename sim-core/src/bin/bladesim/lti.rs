//! `bladesim lti`: linear-systems operations on a SYS.json model.
//!
//! `bladesim lti --input SYS.json --op OP` with OP one of `poles`, `bode --freqs-hz 1,2,5
//! [--input-index I --output-index O]`, `norms`, `c2d --dt 0.001 [--method zoh|tustin]`,
//! `lqr`, `care` (the last two read `"q"` and `"r"` from SYS.json).

use std::path::PathBuf;

use anyhow::{Context, bail};
use nalgebra::DMatrix;
use serde_json::json;
use sim_core::lti::{
    Discretization, StateSpace, SysJson, bode, c2d, care, dlqr, h2_norm, hinf_norm, lqr,
};

use crate::Report;

/// The operation of `bladesim lti`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Op {
    /// Poles (eigenvalues of A).
    Poles,
    /// Bode magnitude (dB) and unwrapped phase (degrees) of one channel at `--freqs-hz`.
    Bode,
    /// H2 norm, Hinf norm and the frequency of the Hinf peak.
    Norms,
    /// Discretisation with `--dt` seconds (`--method zoh|tustin`).
    C2d,
    /// LQR gain K and Riccati solution P from the "q" and "r" of SYS.json (dlqr if discrete).
    Lqr,
    /// Stabilising CARE solution X and its relative residual ("q", "r" of SYS.json).
    Care,
}

/// Discretisation method on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum CliMethod {
    /// Zero-order hold.
    Zoh,
    /// Bilinear (Tustin) transform.
    Tustin,
}

/// Arguments of `bladesim lti`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// System file: {"a": [[..]], "b": [[..]], "c": [[..]], "d": [[..]], "dt": null}
    /// (optional "q", "r" for lqr/care).
    #[arg(long, value_name = "SYS.json")]
    pub input: PathBuf,
    /// Operation.
    #[arg(long, value_enum)]
    pub op: Op,
    /// Frequencies in Hz for `bode`, comma separated (e.g. 1,2,5).
    #[arg(long, value_delimiter = ',', num_args = 1.., allow_negative_numbers = true)]
    pub freqs_hz: Vec<f64>,
    /// Input index for `bode` (0-based).
    #[arg(long, default_value_t = 0)]
    pub input_index: usize,
    /// Output index for `bode` (0-based).
    #[arg(long, default_value_t = 0)]
    pub output_index: usize,
    /// Sample time in seconds for `c2d`.
    #[arg(long, allow_negative_numbers = true)]
    pub dt: Option<f64>,
    /// Discretisation method for `c2d`.
    #[arg(long, value_enum, default_value_t = CliMethod::Zoh)]
    pub method: CliMethod,
}

fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| m.row(i).iter().copied().collect())
        .collect()
}

fn weights(
    sys: &SysJson,
    ss: &StateSpace,
    op: &str,
) -> anyhow::Result<(DMatrix<f64>, DMatrix<f64>)> {
    let get = |name: &str, v: &Option<Vec<Vec<f64>>>, n: usize| -> anyhow::Result<DMatrix<f64>> {
        let Some(data) = v else {
            bail!("`{op}` needs the weighting matrix \"{name}\" ({n}x{n}) in SYS.json");
        };
        if data.len() != n || data.iter().any(|r| r.len() != n) {
            bail!(
                "\"{name}\" must be {n}x{n}, got {} rows with {:?} entries",
                data.len(),
                data.iter().map(Vec::len).collect::<Vec<_>>()
            );
        }
        let m = DMatrix::from_fn(n, n, |i, j| data[i][j]);
        if m.iter().any(|x| !x.is_finite()) {
            bail!("\"{name}\" has a non-finite entry");
        }
        Ok(m)
    };
    Ok((
        get("q", &sys.q, ss.nstates())?,
        get("r", &sys.r, ss.ninputs())?,
    ))
}

/// Runs `bladesim lti`.
pub fn run(args: &Args) -> anyhow::Result<Report> {
    let path = args.input.display().to_string();
    let text =
        std::fs::read_to_string(&args.input).with_context(|| format!("cannot read {path}"))?;
    let sys_json: SysJson = sim_core::validate::json::from_str(&text)
        .with_context(|| format!("{path} is not a valid SYS.json"))?;
    let sys = sys_json
        .to_state_space()
        .with_context(|| format!("{path}: invalid system"))?;
    match args.op {
        Op::Poles => {
            let p = sys.poles()?;
            let re: Vec<f64> = p.iter().map(|z| z.re).collect();
            let im: Vec<f64> = p.iter().map(|z| z.im).collect();
            let mut text = format!("{} poles{}:\n", p.len(), domain(&sys));
            for z in &p {
                text.push_str(&format!("  {:+.9e} {:+.9e}j\n", z.re, z.im));
            }
            text.push_str(if sys.is_stable() {
                "stable"
            } else {
                "NOT stable"
            });
            Ok(Report {
                json: json!({"poles_re": re, "poles_im": im}),
                text,
            })
        }
        Op::Bode => {
            if args.freqs_hz.is_empty() {
                bail!("`bode` needs --freqs-hz, e.g. --freqs-hz 1,2,5");
            }
            let b = bode(&sys, &args.freqs_hz, args.input_index, args.output_index)?;
            if let Some(k) = (0..b.freq_hz.len())
                .find(|&k| !(b.mag_db[k].is_finite() && b.phase_deg[k].is_finite()))
            {
                bail!(
                    "bode: the response at {} Hz is not finite (a pole on the jw axis there, or \
                     entries of A, B, C, D too large for f64)",
                    b.freq_hz[k]
                );
            }
            let mut text = format!(
                "Bode, input {} ({}) to output {} ({}):\n  freq_hz        mag_db      phase_deg\n",
                args.input_index,
                sys.input_names[args.input_index],
                args.output_index,
                sys.output_names[args.output_index]
            );
            for k in 0..b.freq_hz.len() {
                text.push_str(&format!(
                    "  {:<12.6} {:>12.6} {:>12.6}\n",
                    b.freq_hz[k], b.mag_db[k], b.phase_deg[k]
                ));
            }
            Ok(Report {
                json: json!({"freq_hz": b.freq_hz, "mag_db": b.mag_db, "phase_deg": b.phase_deg}),
                text,
            })
        }
        Op::Norms => {
            let h2 = h2_norm(&sys)?;
            let (hinf, w) = hinf_norm(&sys)?;
            if !hinf.is_finite() || h2.is_nan() {
                bail!(
                    "norms: the H2 norm ({h2}) or the Hinf norm ({hinf}) is not finite: the \
                     entries of A, B, C, D are too large for f64"
                );
            }
            let peak_hz = w / (2.0 * std::f64::consts::PI);
            let h2v = if h2.is_finite() {
                json!(h2)
            } else {
                serde_json::Value::Null
            };
            let text = format!(
                "H2 norm   {}\nHinf norm {hinf:.10e} at {peak_hz:.6} Hz",
                if h2.is_finite() {
                    format!("{h2:.10e}")
                } else {
                    "infinite (D != 0)".into()
                }
            );
            Ok(Report {
                json: json!({"h2": h2v, "hinf": hinf, "hinf_peak_hz": peak_hz}),
                text,
            })
        }
        Op::C2d => {
            let Some(dt) = args.dt else {
                bail!("`c2d` needs --dt (sample time in seconds), e.g. --dt 0.001");
            };
            let method = match args.method {
                CliMethod::Zoh => Discretization::Zoh,
                CliMethod::Tustin => Discretization::Tustin,
            };
            let d = c2d(&sys, dt, method)?;
            let v = serde_json::to_value(d.to_json())?;
            Ok(Report::from_json(v))
        }
        Op::Lqr => {
            let (q, r) = weights(&sys_json, &sys, "lqr")?;
            let sol = match sys.dt {
                None => lqr(&sys.a, &sys.b, &q, &r, None)?,
                Some(_) => dlqr(&sys.a, &sys.b, &q, &r, None)?,
            };
            let text = format!(
                "{} gain K (u = -K x):\n{}Riccati solution P:\n{}relative residual {:.2e}",
                if sys.dt.is_some() {
                    "discrete LQR"
                } else {
                    "LQR"
                },
                sol.gain,
                sol.x,
                sol.residual
            );
            Ok(Report {
                json: json!({"k": rows(&sol.gain), "p": rows(&sol.x)}),
                text,
            })
        }
        Op::Care => {
            if sys.dt.is_some() {
                bail!(
                    "`care` needs a continuous system (\"dt\": null); this one is discrete (use `lqr`, which solves the DARE)"
                );
            }
            let (q, r) = weights(&sys_json, &sys, "care")?;
            let sol = care(&sys.a, &sys.b, &q, &r, None)?;
            let text = format!(
                "stabilising CARE solution X:\n{}relative residual {:.2e}",
                sol.x, sol.residual
            );
            Ok(Report {
                json: json!({"x": rows(&sol.x), "residual": sol.residual}),
                text,
            })
        }
    }
}

fn domain(sys: &StateSpace) -> String {
    match sys.dt {
        None => " (continuous)".into(),
        Some(dt) => format!(" (discrete, dt = {dt} s)"),
    }
}
