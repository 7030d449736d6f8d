//! Frequency response (python-control `frequency_response`, `bode`).
//!
//! Speed: the state matrix is balanced once ([`FrequencyEvaluator::new`], O(n^3)). If it is
//! diagonalisable with a well-conditioned eigenvector matrix (condition number below 1e4, the
//! usual case for lightly damped modal plants), the response is evaluated in modal form,
//! `G(s) = D + sum_k (C v_k)(w_k' B) / (s - l_k)`, O(n) per frequency; the eigenvectors come from
//! nalgebra's complex Schur form by back substitution. Otherwise the matrix is reduced to upper
//! Hessenberg form `H = Q' A Q` and each frequency costs one O(n^2) complex Hessenberg solve
//! `(s I - H) X = Q' B` (Gaussian elimination with partial pivoting between neighbouring rows).
//! Never an O(n^3) LU per frequency.

use nalgebra::{Complex, DMatrix, linalg::Hessenberg, linalg::Schur};

use super::linalg::{balance, scale_columns, scale_rows, scale_similarity};
use super::{ControlError, StateSpace};

/// Largest eigenvector condition number for which the modal form is used.
const MODAL_COND_MAX: f64 = 1e4;

/// Most states for which the modal form is tried: its complex Schur form costs about 25 n^3
/// complex operations, more than the Hessenberg path's n^2 per frequency over the few thousand
/// frequencies a check evaluates once n is large (a 200-state custom controller in its loop:
/// the check took 0.58 s natively, most of it in this Schur form).
const MODAL_MAX_STATES: usize = 120;

/// Modal form: poles and the transformed input/output matrices.
#[derive(Debug, Clone)]
struct Modal {
    lambda: Vec<Complex<f64>>,
    /// `V^-1 B` (n x m).
    b: DMatrix<Complex<f64>>,
    /// `C V` (p x n).
    c: DMatrix<Complex<f64>>,
}

/// A system prepared for fast repeated evaluation of its frequency response.
#[derive(Debug, Clone)]
pub struct FrequencyEvaluator {
    /// Upper Hessenberg form of the balanced state matrix (row-major, n x n).
    h: Vec<f64>,
    /// `Q' B` (column-major, n x m).
    b: DMatrix<f64>,
    /// `C Q` (p x n).
    c: DMatrix<f64>,
    d: DMatrix<f64>,
    dt: Option<f64>,
    n: usize,
    modal: Option<Modal>,
}

/// Modal decomposition of the balanced `(a, b, c)` when well conditioned.
fn modal_form(a: &DMatrix<f64>, b: &DMatrix<f64>, c: &DMatrix<f64>) -> Option<Modal> {
    let n = a.nrows();
    let ac = a.map(|v| Complex::new(v, 0.0));
    let (q, t) = Schur::try_new(ac, f64::EPSILON, 100_000)?.unpack();
    // must be truly triangular
    for i in 1..n {
        if t[(i, i - 1)].norm() != 0.0 {
            return None;
        }
    }
    let lambda: Vec<Complex<f64>> = (0..n).map(|i| t[(i, i)]).collect();
    let scale = t.norm().max(f64::MIN_POSITIVE);
    // eigenvectors of T: (T - l_k I) y = 0, y_k = 1, y_j = 0 for j > k
    let mut y = DMatrix::<Complex<f64>>::zeros(n, n);
    for k in 0..n {
        y[(k, k)] = Complex::new(1.0, 0.0);
        for i in (0..k).rev() {
            let mut acc = t[(i, k)];
            for j in i + 1..k {
                acc += t[(i, j)] * y[(j, k)];
            }
            let mut den = t[(i, i)] - lambda[k];
            if den.norm() < 1e-14 * scale {
                // (nearly) repeated eigenvalue: modal form would be ill-conditioned
                den = Complex::new(1e-14 * scale, 0.0);
            }
            y[(i, k)] = -acc / den;
        }
        let nk = y.column(k).norm();
        y.column_mut(k).unscale_mut(nk);
    }
    let v = q * y;
    let vinv = v.clone().try_inverse()?;
    let cond = v.norm() * vinv.norm() / n as f64;
    if !(cond.is_finite() && cond < MODAL_COND_MAX) {
        return None;
    }
    let bc = b.map(|x| Complex::new(x, 0.0));
    let cc = c.map(|x| Complex::new(x, 0.0));
    Some(Modal {
        lambda,
        b: &vinv * bc,
        c: cc * v,
    })
}

impl FrequencyEvaluator {
    /// Balances `A`, reduces it to Hessenberg form and transforms `B` and `C` accordingly.
    pub fn new(sys: &StateSpace) -> Result<Self, ControlError> {
        let n = sys.nstates();
        let mut modal = None;
        let (h, b, c) = if n == 0 {
            (DMatrix::zeros(0, 0), sys.b.clone(), sys.c.clone())
        } else {
            let d = balance(&sys.a);
            let ab = scale_similarity(&sys.a, &d);
            let bb = scale_rows(&sys.b, &d);
            let cb = scale_columns(&sys.c, &d);
            if n <= MODAL_MAX_STATES {
                modal = modal_form(&ab, &bb, &cb);
            }
            let hess = Hessenberg::new(ab);
            let (q, h) = hess.unpack();
            (h, q.transpose() * bb, cb * q)
        };
        if h.iter().any(|v| !v.is_finite()) {
            return Err(ControlError::NonFinite("Hessenberg form of A"));
        }
        let mut hr = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                // exact zeros below the first subdiagonal
                hr[i * n + j] = if i > j + 1 { 0.0 } else { h[(i, j)] };
            }
        }
        Ok(Self {
            h: hr,
            b,
            c,
            d: sys.d.clone(),
            dt: sys.dt,
            n,
            modal,
        })
    }

    fn s_of(&self, omega_rad_s: f64) -> Complex<f64> {
        match self.dt {
            None => Complex::new(0.0, omega_rad_s),
            Some(dt) => Complex::from_polar(1.0, omega_rad_s * dt),
        }
    }

    /// Solves `(s I - H) X = Q'B[:, cols]`; returns X column-major (n x cols.len()).
    fn solve(&self, s: Complex<f64>, cols: &[usize]) -> Vec<Complex<f64>> {
        let n = self.n;
        let k = cols.len();
        let mut m: Vec<Complex<f64>> = self.h.iter().map(|&v| Complex::new(-v, 0.0)).collect();
        for i in 0..n {
            m[i * n + i] += s;
        }
        // rhs row-major n x k
        let mut x = vec![Complex::new(0.0, 0.0); n * k];
        for i in 0..n {
            for (c, &col) in cols.iter().enumerate() {
                x[i * k + c] = Complex::new(self.b[(i, col)], 0.0);
            }
        }
        for r in 0..n.saturating_sub(1) {
            if m[(r + 1) * n + r].norm_sqr() > m[r * n + r].norm_sqr() {
                for j in r..n {
                    m.swap(r * n + j, (r + 1) * n + j);
                }
                for c in 0..k {
                    x.swap(r * k + c, (r + 1) * k + c);
                }
            }
            let piv = m[r * n + r];
            let sub = m[(r + 1) * n + r];
            if sub.re == 0.0 && sub.im == 0.0 {
                continue;
            }
            let l = sub / piv;
            let (top, bottom) = m.split_at_mut((r + 1) * n);
            let row_r = &top[r * n..r * n + n];
            let row_next = &mut bottom[..n];
            for j in r + 1..n {
                row_next[j] -= l * row_r[j];
            }
            row_next[r] = Complex::new(0.0, 0.0);
            for c in 0..k {
                let v = x[r * k + c];
                x[(r + 1) * k + c] -= l * v;
            }
        }
        for r in (0..n).rev() {
            let piv = m[r * n + r];
            for c in 0..k {
                let mut acc = x[r * k + c];
                for j in r + 1..n {
                    acc -= m[r * n + j] * x[j * k + c];
                }
                x[r * k + c] = acc / piv;
            }
        }
        x
    }

    /// The frequency response `G(jw)` (continuous) or `G(e^{jw dt})` (discrete), p x m, at
    /// `omega_rad_s`. At a pole the entries are not finite.
    pub fn response(&self, omega_rad_s: f64) -> DMatrix<Complex<f64>> {
        let m = self.b.ncols();
        let p = self.c.nrows();
        if let Some(md) = &self.modal {
            let s = self.s_of(omega_rad_s);
            let inv: Vec<Complex<f64>> = md.lambda.iter().map(|l| (s - l).inv()).collect();
            return DMatrix::from_fn(p, m, |i, j| {
                let mut acc = Complex::new(self.d[(i, j)], 0.0);
                for (k, ik) in inv.iter().enumerate() {
                    acc += md.c[(i, k)] * md.b[(k, j)] * ik;
                }
                acc
            });
        }
        let cols: Vec<usize> = (0..m).collect();
        let x = self.solve(self.s_of(omega_rad_s), &cols);
        DMatrix::from_fn(p, m, |i, j| {
            let mut acc = Complex::new(self.d[(i, j)], 0.0);
            for r in 0..self.n {
                acc += x[r * m + j] * self.c[(i, r)];
            }
            acc
        })
    }

    /// One entry of the frequency response, from `input` to `output` (indices must be in
    /// range; see [`bode`] for a checked interface).
    pub fn response_siso(&self, omega_rad_s: f64, input: usize, output: usize) -> Complex<f64> {
        if let Some(md) = &self.modal {
            let s = self.s_of(omega_rad_s);
            let mut acc = Complex::new(self.d[(output, input)], 0.0);
            for (k, l) in md.lambda.iter().enumerate() {
                acc += md.c[(output, k)] * md.b[(k, input)] / (s - l);
            }
            return acc;
        }
        let x = self.solve(self.s_of(omega_rad_s), &[input]);
        let mut acc = Complex::new(self.d[(output, input)], 0.0);
        for (r, xr) in x.iter().enumerate() {
            acc += xr * self.c[(output, r)];
        }
        acc
    }

    /// `true` when the modal (O(n) per frequency) form is used, `false` for the Hessenberg one.
    pub fn is_modal(&self) -> bool {
        self.modal.is_some()
    }

    /// Number of inputs.
    pub fn ninputs(&self) -> usize {
        self.b.ncols()
    }

    /// Number of outputs.
    pub fn noutputs(&self) -> usize {
        self.c.nrows()
    }
}

/// Frequency response at the angular frequencies `omegas_rad_s` (python-control
/// `frequency_response(sys, omega)`): one p x m complex matrix per frequency.
pub fn frequency_response(
    sys: &StateSpace,
    omegas_rad_s: &[f64],
) -> Result<Vec<DMatrix<Complex<f64>>>, ControlError> {
    check_freqs(omegas_rad_s, "omega (rad/s)")?;
    let ev = FrequencyEvaluator::new(sys)?;
    let out: Vec<_> = omegas_rad_s.iter().map(|&w| ev.response(w)).collect();
    if let Some(i) = out
        .iter()
        .position(|g| g.iter().any(|v| !(v.re.is_finite() && v.im.is_finite())))
    {
        return Err(ControlError::Argument(format!(
            "frequency {} rad/s coincides with a pole of the system",
            omegas_rad_s[i]
        )));
    }
    Ok(out)
}

fn check_freqs(f: &[f64], what: &str) -> Result<(), ControlError> {
    if let Some(v) = f.iter().find(|v| !(v.is_finite() && **v >= 0.0)) {
        return Err(ControlError::Argument(format!(
            "{what} = {v}: frequencies must be finite and >= 0"
        )));
    }
    Ok(())
}

/// Bode data of one input-output channel.
#[derive(Debug, Clone, PartialEq)]
pub struct Bode {
    /// Frequencies in Hz.
    pub freq_hz: Vec<f64>,
    /// Magnitude `20 log10 |G|` in dB.
    pub mag_db: Vec<f64>,
    /// Phase in degrees, unwrapped (consecutive values differ by less than 180 degrees; the
    /// first value lies in (-180, 180]).
    pub phase_deg: Vec<f64>,
}

/// Bode magnitude and unwrapped phase from input `input` to output `output` at `freqs_hz`
/// (python-control `bode(sys, omega=2 pi f)` for one channel).
pub fn bode(
    sys: &StateSpace,
    freqs_hz: &[f64],
    input: usize,
    output: usize,
) -> Result<Bode, ControlError> {
    check_freqs(freqs_hz, "frequency (Hz)")?;
    if input >= sys.ninputs() {
        return Err(ControlError::Argument(format!(
            "input index {input} out of range 0..{}",
            sys.ninputs()
        )));
    }
    if output >= sys.noutputs() {
        return Err(ControlError::Argument(format!(
            "output index {output} out of range 0..{}",
            sys.noutputs()
        )));
    }
    let ev = FrequencyEvaluator::new(sys)?;
    let mut mag_db = Vec::with_capacity(freqs_hz.len());
    let mut phase_deg = Vec::with_capacity(freqs_hz.len());
    for &f in freqs_hz {
        let g = ev.response_siso(2.0 * std::f64::consts::PI * f, input, output);
        if !(g.re.is_finite() && g.im.is_finite()) {
            return Err(ControlError::Argument(format!(
                "frequency {f} Hz coincides with a pole of the system"
            )));
        }
        mag_db.push(20.0 * g.norm().log10());
        phase_deg.push(g.arg().to_degrees());
    }
    unwrap_deg(&mut phase_deg);
    Ok(Bode {
        freq_hz: freqs_hz.to_vec(),
        mag_db,
        phase_deg,
    })
}

/// Unwraps a phase sequence in degrees in place (consecutive values differ by less than 180).
pub fn unwrap_deg(p: &mut [f64]) {
    for i in 1..p.len() {
        let mut d = p[i] - p[i - 1];
        d -= 360.0 * (d / 360.0).round();
        p[i] = p[i - 1] + d;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn second_order_closed_form() {
        // G = w^2 / (s^2 + 2 z w s + w^2)
        let (w, z) = (10.0, 0.1);
        let sys = StateSpace::new(
            DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -w * w, -2.0 * z * w]),
            DMatrix::from_row_slice(2, 1, &[0.0, w * w]),
            DMatrix::from_row_slice(1, 2, &[1.0, 0.0]),
            DMatrix::zeros(1, 1),
            None,
        )
        .unwrap();
        let freqs: Vec<f64> = (0..200).map(|i| 0.01 * 1.05f64.powi(i)).collect();
        let bd = bode(&sys, &freqs, 0, 0).unwrap();
        for (k, f) in freqs.iter().enumerate() {
            let s = Complex::new(0.0, 2.0 * std::f64::consts::PI * f);
            let g = Complex::new(w * w, 0.0) / (s * s + s * (2.0 * z * w) + w * w);
            assert!((bd.mag_db[k] - 20.0 * g.norm().log10()).abs() < 1e-10);
            // unwrapped phase runs from 0 to -180
            let ph = g.arg().to_degrees();
            assert!(
                (bd.phase_deg[k] - ph).abs() < 1e-9,
                "{} vs {ph}",
                bd.phase_deg[k]
            );
        }
        // at resonance: |G| = 1/(2 zeta), phase -90
        let r = bode(&sys, &[w / (2.0 * std::f64::consts::PI)], 0, 0).unwrap();
        assert!((r.mag_db[0] - 20.0 * (1.0 / (2.0 * z)).log10()).abs() < 1e-12);
        assert!((r.phase_deg[0] + 90.0).abs() < 1e-10);
    }

    #[test]
    fn defective_system_uses_hessenberg_path() {
        // Jordan block: 1/(s+1)^3, not diagonalisable
        let a = DMatrix::from_row_slice(3, 3, &[-1.0, 1.0, 0.0, 0.0, -1.0, 1.0, 0.0, 0.0, -1.0]);
        let sys = StateSpace::new(
            a,
            DMatrix::from_row_slice(3, 1, &[0.0, 0.0, 1.0]),
            DMatrix::from_row_slice(1, 3, &[1.0, 0.0, 0.0]),
            DMatrix::zeros(1, 1),
            None,
        )
        .unwrap();
        let ev = FrequencyEvaluator::new(&sys).unwrap();
        assert!(!ev.is_modal());
        for w in [0.0, 0.3, 1.0, 7.0] {
            let s = Complex::new(1.0, w);
            let g = (s * s * s).inv();
            assert!((ev.response_siso(w, 0, 0) - g).norm() < 1e-13 * g.norm());
        }
    }

    #[test]
    fn modal_and_hessenberg_paths_agree() {
        let sys = StateSpace::new(
            DMatrix::from_row_slice(
                4,
                4,
                &[
                    0.0, 1.0, 0.0, 0.0, -4e4, -2.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, -1e6,
                    -10.0,
                ],
            ),
            DMatrix::from_row_slice(4, 1, &[0.0, 4.0, 0.0, -4.0]),
            DMatrix::from_row_slice(1, 4, &[2.0, 0.0, 2.0, 0.0]),
            DMatrix::zeros(1, 1),
            None,
        )
        .unwrap();
        let ev = FrequencyEvaluator::new(&sys).unwrap();
        assert!(ev.is_modal());
        let mut hess = ev.clone();
        hess.modal = None;
        for w in [1.0, 199.0, 200.0, 201.0, 999.0, 1000.0, 5000.0] {
            let (g1, g2) = (ev.response_siso(w, 0, 0), hess.response_siso(w, 0, 0));
            assert!((g1 - g2).norm() < 1e-11 * g2.norm(), "{w}: {g1} vs {g2}");
        }
    }

    #[test]
    fn unwrap_removes_jumps() {
        let mut p = vec![170.0, -175.0, -150.0, 179.0];
        unwrap_deg(&mut p);
        assert_eq!(p, vec![170.0, 185.0, 210.0, 179.0]);
    }

    #[test]
    fn mimo_response_matches_direct_solve() {
        let a = DMatrix::from_fn(6, 6, |i, j| {
            (((i * 5 + j * 3) % 7) as f64 - 3.0) / 2.0 - if i == j { 4.0 } else { 0.0 }
        });
        let b = DMatrix::from_fn(6, 2, |i, j| (i + j) as f64 * 0.3 - 0.5);
        let c = DMatrix::from_fn(3, 6, |i, j| ((i * j) % 4) as f64 - 1.0);
        let d = DMatrix::from_fn(3, 2, |i, j| (i + 2 * j) as f64 * 0.1);
        let sys = StateSpace::new(a.clone(), b.clone(), c.clone(), d.clone(), None).unwrap();
        let w = 1.7;
        let g = &frequency_response(&sys, &[w]).unwrap()[0];
        let ac = a.map(|v| Complex::new(-v, 0.0))
            + DMatrix::from_diagonal_element(6, 6, Complex::new(0.0, w));
        let x = ac.lu().solve(&b.map(|v| Complex::new(v, 0.0))).unwrap();
        let direct = c.map(|v| Complex::new(v, 0.0)) * x + d.map(|v| Complex::new(v, 0.0));
        assert!((g - &direct).norm() < 1e-12 * direct.norm());
    }
}
