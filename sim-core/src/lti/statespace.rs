//! The state-space model `x' = A x + B u, y = C x + D u` (continuous) or
//! `x[k+1] = A x[k] + B u[k]` (discrete with sample time `dt`).

use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

use super::ControlError;

/// A linear time-invariant system in state-space form, continuous (`dt == None`) or discrete
/// with sample time `dt` seconds, with names for its inputs, outputs and states.
#[derive(Debug, Clone, PartialEq)]
pub struct StateSpace {
    /// State matrix (n x n).
    pub a: DMatrix<f64>,
    /// Input matrix (n x m).
    pub b: DMatrix<f64>,
    /// Output matrix (p x n).
    pub c: DMatrix<f64>,
    /// Feedthrough matrix (p x m).
    pub d: DMatrix<f64>,
    /// Sample time in seconds for a discrete system, `None` for a continuous one.
    pub dt: Option<f64>,
    /// One name per input (defaults `u0`, `u1`, ...).
    pub input_names: Vec<String>,
    /// One name per output (defaults `y0`, `y1`, ...).
    pub output_names: Vec<String>,
    /// One name per state (defaults `x0`, `x1`, ...).
    pub state_names: Vec<String>,
}

fn default_names(prefix: &str, n: usize) -> Vec<String> {
    (0..n).map(|i| format!("{prefix}{i}")).collect()
}

impl StateSpace {
    /// Builds a system after checking that the dimensions fit, every entry is finite and a
    /// discrete sample time is positive. Names default to `u0.., y0.., x0..`.
    pub fn new(
        a: DMatrix<f64>,
        b: DMatrix<f64>,
        c: DMatrix<f64>,
        d: DMatrix<f64>,
        dt: Option<f64>,
    ) -> Result<Self, ControlError> {
        let n = a.nrows();
        if a.ncols() != n {
            return Err(ControlError::Dimension(format!(
                "A is {}x{}, must be square",
                n,
                a.ncols()
            )));
        }
        let m = b.ncols();
        let p = c.nrows();
        if b.nrows() != n {
            return Err(ControlError::Dimension(format!(
                "B has {} rows, A has {n}",
                b.nrows()
            )));
        }
        if c.ncols() != n {
            return Err(ControlError::Dimension(format!(
                "C has {} columns, A has {n}",
                c.ncols()
            )));
        }
        if d.nrows() != p || d.ncols() != m {
            return Err(ControlError::Dimension(format!(
                "D is {}x{}, must be {p}x{m} (outputs x inputs)",
                d.nrows(),
                d.ncols()
            )));
        }
        for (name, mat) in [("A", &a), ("B", &b), ("C", &c), ("D", &d)] {
            if mat.iter().any(|v| !v.is_finite()) {
                return Err(ControlError::NonFinite(name));
            }
        }
        if let Some(ts) = dt
            && !(ts.is_finite() && ts > 0.0)
        {
            return Err(ControlError::Argument(format!(
                "sample time dt = {ts} s must be positive"
            )));
        }
        Ok(Self {
            a,
            b,
            c,
            d,
            dt,
            input_names: default_names("u", m),
            output_names: default_names("y", p),
            state_names: default_names("x", n),
        })
    }

    /// Replaces the input, output and state names (each list must have the right length).
    pub fn with_names(
        mut self,
        inputs: &[&str],
        outputs: &[&str],
        states: &[&str],
    ) -> Result<Self, ControlError> {
        if inputs.len() != self.ninputs()
            || outputs.len() != self.noutputs()
            || states.len() != self.nstates()
        {
            return Err(ControlError::Dimension(format!(
                "names: {} inputs, {} outputs, {} states given for a {}-input, {}-output, {}-state system",
                inputs.len(),
                outputs.len(),
                states.len(),
                self.ninputs(),
                self.noutputs(),
                self.nstates()
            )));
        }
        self.input_names = inputs.iter().map(|s| (*s).to_owned()).collect();
        self.output_names = outputs.iter().map(|s| (*s).to_owned()).collect();
        self.state_names = states.iter().map(|s| (*s).to_owned()).collect();
        Ok(self)
    }

    /// A continuous SISO static gain `y = k u` (no states), python-control `ss([], [], [], k)`.
    pub fn gain(k: f64) -> Self {
        Self {
            a: DMatrix::zeros(0, 0),
            b: DMatrix::zeros(0, 1),
            c: DMatrix::zeros(1, 0),
            d: DMatrix::from_element(1, 1, k),
            dt: None,
            input_names: default_names("u", 1),
            output_names: default_names("y", 1),
            state_names: Vec::new(),
        }
    }

    /// Number of states.
    pub fn nstates(&self) -> usize {
        self.a.nrows()
    }

    /// Number of inputs.
    pub fn ninputs(&self) -> usize {
        self.b.ncols()
    }

    /// Number of outputs.
    pub fn noutputs(&self) -> usize {
        self.c.nrows()
    }

    /// `true` for a discrete-time system.
    pub fn is_discrete(&self) -> bool {
        self.dt.is_some()
    }

    /// The system in the JSON exchange format of `bladesim lti`.
    pub fn to_json(&self) -> SysJson {
        SysJson {
            a: rows(&self.a),
            b: rows(&self.b),
            c: rows(&self.c),
            d: rows(&self.d),
            dt: self.dt,
            q: None,
            r: None,
            inputs: Some(self.input_names.clone()),
            outputs: Some(self.output_names.clone()),
            state_names: Some(self.state_names.clone()),
        }
    }
}

fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| m.row(i).iter().copied().collect())
        .collect()
}

/// Builds a matrix from rows; `cols` is used when there are no rows (e.g. a 0 x m `C`).
pub(crate) fn from_rows(
    name: &str,
    data: &[Vec<f64>],
    cols: usize,
) -> Result<DMatrix<f64>, ControlError> {
    let ncols = data.first().map_or(cols, Vec::len);
    if let Some((i, r)) = data.iter().enumerate().find(|(_, r)| r.len() != ncols) {
        return Err(ControlError::Dimension(format!(
            "{name}: row {i} has {} entries, row 0 has {ncols}",
            r.len()
        )));
    }
    Ok(DMatrix::from_fn(data.len(), ncols, |i, j| data[i][j]))
}

/// JSON exchange format of a system: `{"a": [[..]], "b": [[..]], "c": [[..]], "d": [[..]],
/// "dt": null}`, optionally with weighting matrices `q`, `r` (for `lqr`/`care`) and names.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SysJson {
    /// State matrix rows.
    pub a: Vec<Vec<f64>>,
    /// Input matrix rows.
    pub b: Vec<Vec<f64>>,
    /// Output matrix rows.
    pub c: Vec<Vec<f64>>,
    /// Feedthrough matrix rows.
    pub d: Vec<Vec<f64>>,
    /// Sample time in seconds, `null` for continuous time.
    #[serde(default)]
    pub dt: Option<f64>,
    /// State weight for `lqr`/`care`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub q: Option<Vec<Vec<f64>>>,
    /// Input weight for `lqr`/`care`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub r: Option<Vec<Vec<f64>>>,
    /// Input names.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inputs: Option<Vec<String>>,
    /// Output names.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub outputs: Option<Vec<String>>,
    /// State names.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub state_names: Option<Vec<String>>,
}

impl SysJson {
    /// Converts to a [`StateSpace`], checking every dimension.
    pub fn to_state_space(&self) -> Result<StateSpace, ControlError> {
        let a = from_rows("a", &self.a, 0)?;
        let n = a.nrows();
        // A static gain has no states: its inputs and outputs are D's columns and rows.
        let (d_rows, d_cols) = (self.d.len(), self.d.first().map_or(0, Vec::len));
        let b = if n == 0 && self.b.is_empty() {
            DMatrix::zeros(0, d_cols)
        } else {
            from_rows("b", &self.b, 0)?
        };
        let c = if n == 0 && self.c.is_empty() {
            DMatrix::zeros(d_rows, 0)
        } else {
            from_rows("c", &self.c, n)?
        };
        let d = from_rows("d", &self.d, b.ncols())?;
        let mut sys = StateSpace::new(a, b, c, d, self.dt)?;
        if let Some(names) = &self.inputs {
            if names.len() == sys.ninputs() {
                sys.input_names.clone_from(names);
            } else {
                return Err(ControlError::Dimension(format!(
                    "{} input names for {} inputs",
                    names.len(),
                    sys.ninputs()
                )));
            }
        }
        if let Some(names) = &self.outputs {
            if names.len() == sys.noutputs() {
                sys.output_names.clone_from(names);
            } else {
                return Err(ControlError::Dimension(format!(
                    "{} output names for {} outputs",
                    names.len(),
                    sys.noutputs()
                )));
            }
        }
        if let Some(names) = &self.state_names {
            if names.len() == sys.nstates() {
                sys.state_names.clone_from(names);
            } else {
                return Err(ControlError::Dimension(format!(
                    "{} state names for {} states",
                    names.len(),
                    sys.nstates()
                )));
            }
        }
        Ok(sys)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_static_gain_is_a_zero_state_sys_json() {
        let j: SysJson =
            serde_json::from_str(r#"{"a": [], "b": [], "c": [], "d": [[-50]], "dt": null}"#)
                .expect("parses");
        let sys = j.to_state_space().expect("a 0-state system");
        assert_eq!((sys.nstates(), sys.ninputs(), sys.noutputs()), (0, 1, 1));
        assert_eq!(sys.d[(0, 0)], -50.0);
        // Still checked: a D that does not fit the given B is refused.
        let bad: SysJson =
            serde_json::from_str(r#"{"a": [[-1]], "b": [[1]], "c": [[1]], "d": [[1, 2]]}"#)
                .expect("parses");
        assert!(bad.to_state_space().is_err());
    }

    #[test]
    fn rejects_mismatched_dimensions() {
        let err = StateSpace::new(
            DMatrix::zeros(2, 2),
            DMatrix::zeros(3, 1),
            DMatrix::zeros(1, 2),
            DMatrix::zeros(1, 1),
            None,
        )
        .unwrap_err();
        assert!(matches!(err, ControlError::Dimension(_)), "{err}");
    }

    #[test]
    fn json_round_trip() {
        let json = r#"{"a": [[0, 1], [-4, -0.4]], "b": [[0], [1]], "c": [[1, 0]], "d": [[0]], "dt": null}"#;
        let sys: SysJson = serde_json::from_str(json).expect("valid json");
        let ss = sys.to_state_space().expect("valid system");
        assert_eq!(ss.nstates(), 2);
        assert_eq!(ss.a[(1, 0)], -4.0);
        let back = ss.to_json().to_state_space().expect("round trip");
        assert_eq!(back, ss);
    }

    #[test]
    fn rejects_ragged_rows_and_bad_dt() {
        let sys: SysJson = serde_json::from_str(
            r#"{"a": [[0, 1], [2]], "b": [[0], [1]], "c": [[1, 0]], "d": [[0]]}"#,
        )
        .expect("json");
        assert!(sys.to_state_space().is_err());
        let sys: SysJson =
            serde_json::from_str(r#"{"a": [[0]], "b": [[1]], "c": [[1]], "d": [[0]], "dt": -1}"#)
                .expect("json");
        assert!(matches!(
            sys.to_state_space(),
            Err(ControlError::Argument(_))
        ));
    }
}
