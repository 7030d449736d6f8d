//! Dense linear-algebra building blocks the control toolkit needs and nalgebra does not offer:
//! balancing, a real Schur form that converges on repeated eigenvalues, quasi-triangular
//! Lyapunov/Stein solvers, eigenvalues without panics. Every routine checks that its input is
//! finite and bounds its iterations.

use nalgebra::{Complex, DMatrix, DVector, linalg::Hessenberg};

use super::ControlError;

/// `2^e` for `|e| <= 1000` (exact; two factors so that neither overflows nor is subnormal).
fn pow2(e: i32) -> f64 {
    let half = e / 2;
    2.0_f64.powi(half) * 2.0_f64.powi(e - half)
}

/// Exponent `e` such that `M / 2^e` has its largest entry in `[0.5, 1)`; 0 for a zero matrix.
/// Scaling by a power of two is exact and keeps the Householder norms of the QR iteration
/// from overflowing for entries near `f64::MAX` (or underflowing near `f64::MIN_POSITIVE`).
fn exponent_of(m: &DMatrix<f64>) -> i32 {
    let amax = m.amax();
    if amax == 0.0 || !amax.is_finite() {
        return 0;
    }
    // frexp from the bits; a subnormal is first lifted by 2^64
    let (x, bias) = if amax < f64::MIN_POSITIVE {
        (amax * pow2(64), -64)
    } else {
        (amax, 0)
    };
    ((x.to_bits() >> 52) & 0x7ff) as i32 - 1022 + bias
}

/// `m / 2^e`, in two exact steps.
fn scaled(m: &DMatrix<f64>, e: i32) -> DMatrix<f64> {
    let (s1, s2) = (pow2(-(e / 2)), pow2(-(e - e / 2)));
    m.map(|v| v * s1 * s2)
}

fn require_finite(m: &DMatrix<f64>, what: &'static str) -> Result<(), ControlError> {
    if m.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(ControlError::NonFinite(what))
    }
}

/// Real Schur form `M = Q T Q'` (T quasi upper triangular with 2x2 blocks for complex pairs
/// only), by Householder Hessenberg reduction and the Francis double-shift QR iteration with
/// exceptional shifts and the Ahues-Tisseur deflation test (LAPACK `dhseqr`/`dlahqr`), which
/// converges on repeated and clustered eigenvalues. Errors: a non-finite entry, no convergence
/// within `30 max(10, n)` iterations per eigenvalue, or a `T` that overflows.
pub(crate) fn schur(m: &DMatrix<f64>) -> Result<(DMatrix<f64>, DMatrix<f64>), ControlError> {
    require_finite(m, "Schur input")?;
    let n = m.nrows();
    if n == 0 {
        return Ok((DMatrix::zeros(0, 0), DMatrix::zeros(0, 0)));
    }
    let e = exponent_of(m);
    let (mut q, mut t) = Hessenberg::new(scaled(m, e)).unpack();
    francis_qr(&mut t, Some(&mut q))?;
    let t = scaled(&t, -e);
    require_finite(&t, "Schur form T (the eigenvalues overflow f64)")?;
    Ok((q, t))
}

/// Eigenvalues of a square matrix (after balancing), in the order the Schur form gives them:
/// a complex pair as `re + i im`, `re - i im`. Errors: a non-finite entry, no convergence,
/// or an eigenvalue beyond the range of `f64` (e.g. entries of 1e308).
pub(crate) fn eigenvalues(m: &DMatrix<f64>) -> Result<Vec<Complex<f64>>, ControlError> {
    require_finite(m, "eigenvalue input")?;
    if m.nrows() == 0 {
        return Ok(Vec::new());
    }
    // Balanced first, on the matrix as given (a global scaling first would flush entries 1e360
    // below the largest to zero), then scaled to entries of order 1 for the QR iteration.
    let balanced = scale_similarity(m, &balance(m));
    let e = exponent_of(&balanced);
    let mut t = Hessenberg::new(scaled(&balanced, e)).unpack_h();
    francis_qr(&mut t, None)?;
    let back = |v: f64| v * pow2(e / 2) * pow2(e - e / 2);
    let out: Vec<Complex<f64>> = quasi_triangular_eigenvalues(&t)
        .into_iter()
        .map(|z| Complex::new(back(z.re), back(z.im)))
        .collect();
    if out.iter().any(|z| !(z.re.is_finite() && z.im.is_finite())) {
        return Err(ControlError::NonFinite(
            "eigenvalues (they overflow f64: the matrix entries are too large)",
        ));
    }
    Ok(out)
}

/// Eigenvalues of a standardised quasi upper triangular matrix (see [`francis_qr`]).
fn quasi_triangular_eigenvalues(t: &DMatrix<f64>) -> Vec<Complex<f64>> {
    let mut out = Vec::with_capacity(t.nrows());
    for (i, size) in blocks(t) {
        if size == 1 {
            out.push(Complex::new(t[(i, i)], 0.0));
        } else {
            // standardised block [a b; c a] with b c < 0
            let re = t[(i, i)];
            let im = t[(i, i + 1)].abs().sqrt() * t[(i + 1, i)].abs().sqrt();
            out.push(Complex::new(re, im));
            out.push(Complex::new(re, -im));
        }
    }
    out
}

/// Francis double-shift QR on an upper Hessenberg `h` (LAPACK `dlahqr` with `wantt`, `ilo =
/// 1`, `ihi = n`): `h` becomes the real Schur form, each 2x2 block standardised (`dlanv2`:
/// equal diagonal, complex eigenvalues; a real pair is split), and `z <- z Q`. Exceptional
/// shifts every 10 iterations without deflation break the cycles the plain Francis shift falls
/// into on repeated eigenvalues. At most `30 max(10, n)` iterations per deflation.
fn francis_qr(h: &mut DMatrix<f64>, mut z: Option<&mut DMatrix<f64>>) -> Result<(), ControlError> {
    const EXCEPTIONAL_EVERY: usize = 10;
    const DAT1: f64 = 0.75;
    const DAT2: f64 = -0.4375;
    let n = h.nrows();
    for j in 0..n {
        for i in j + 2..n {
            h[(i, j)] = 0.0;
        }
    }
    if n < 2 {
        return Ok(());
    }
    let ulp = f64::EPSILON;
    let smlnum = f64::MIN_POSITIVE * (n as f64 / ulp);
    let itmax = 30 * n.max(10);
    let mut kdefl = 0usize;
    // active block rows/columns l..=i
    let mut i = n - 1;
    loop {
        let mut l = 0usize;
        let mut split = false;
        for _its in 0..=itmax {
            // a single small subdiagonal element
            let mut k = i;
            while k > l {
                let sub = h[(k, k - 1)].abs();
                if sub <= smlnum {
                    break;
                }
                let mut tst = h[(k - 1, k - 1)].abs() + h[(k, k)].abs();
                if tst == 0.0 {
                    if k >= 2 {
                        tst += h[(k - 1, k - 2)].abs();
                    }
                    if k + 1 < n {
                        tst += h[(k + 1, k)].abs();
                    }
                }
                if sub <= ulp * tst {
                    let sup = h[(k - 1, k)].abs();
                    let (ab, ba) = (sub.max(sup), sub.min(sup));
                    let diff = (h[(k - 1, k - 1)] - h[(k, k)]).abs();
                    let hkk = h[(k, k)].abs();
                    let (aa, bb) = (hkk.max(diff), hkk.min(diff));
                    let s = aa + ab;
                    if ba * (ab / s) <= smlnum.max(ulp * (bb * (aa / s))) {
                        break;
                    }
                }
                k -= 1;
            }
            l = k;
            if l > 0 {
                h[(l, l - 1)] = 0.0;
            }
            if l + 1 >= i {
                split = true;
                break;
            }
            kdefl += 1;
            // shifts: exceptional every 10 (alternating ends) or Francis' double shift
            let (h11, h12, h21, h22) = if kdefl.is_multiple_of(2 * EXCEPTIONAL_EVERY) {
                let s = h[(i, i - 1)].abs() + h[(i - 1, i - 2)].abs();
                let a = DAT1 * s + h[(i, i)];
                (a, DAT2 * s, s, a)
            } else if kdefl.is_multiple_of(EXCEPTIONAL_EVERY) {
                let s = h[(l + 1, l)].abs() + h[(l + 2, l + 1)].abs();
                let a = DAT1 * s + h[(l, l)];
                (a, DAT2 * s, s, a)
            } else {
                (h[(i - 1, i - 1)], h[(i - 1, i)], h[(i, i - 1)], h[(i, i)])
            };
            let s = h11.abs() + h12.abs() + h21.abs() + h22.abs();
            let (rt1r, rt1i, rt2r, rt2i) = if s == 0.0 {
                (0.0, 0.0, 0.0, 0.0)
            } else {
                let (h11, h12, h21, h22) = (h11 / s, h12 / s, h21 / s, h22 / s);
                let tr = (h11 + h22) / 2.0;
                let det = (h11 - tr) * (h22 - tr) - h12 * h21;
                let rtdisc = det.abs().sqrt();
                if det >= 0.0 {
                    (tr * s, rtdisc * s, tr * s, -rtdisc * s)
                } else {
                    // real shifts: use the one closer to h22, twice
                    let (r1, r2) = (tr + rtdisc, tr - rtdisc);
                    let r = if (r1 - h22).abs() <= (r2 - h22).abs() {
                        r1 * s
                    } else {
                        r2 * s
                    };
                    (r, 0.0, r, 0.0)
                }
            };
            // two consecutive small subdiagonal elements: where the bulge starts
            let mut m = i - 2;
            let mut v = [0.0_f64; 3];
            loop {
                let s = (h[(m, m)] - rt2r).abs() + rt2i.abs() + h[(m + 1, m)].abs();
                let h21s = h[(m + 1, m)] / s;
                v[0] = h21s * h[(m, m + 1)] + (h[(m, m)] - rt1r) * ((h[(m, m)] - rt2r) / s)
                    - rt1i * (rt2i / s);
                v[1] = h21s * (h[(m, m)] + h[(m + 1, m + 1)] - rt1r - rt2r);
                v[2] = h21s * h[(m + 2, m + 1)];
                let s = v[0].abs() + v[1].abs() + v[2].abs();
                for x in &mut v {
                    *x /= s;
                }
                if m == l {
                    break;
                }
                let h00 = h[(m, m - 1)].abs() * (v[1].abs() + v[2].abs());
                let h01 = ulp
                    * v[0].abs()
                    * (h[(m - 1, m - 1)].abs() + h[(m, m)].abs() + h[(m + 1, m + 1)].abs());
                if h00 <= h01 {
                    break;
                }
                m -= 1;
            }
            // double-shift QR step: chase the bulge from row m down to row i
            for k in m..i {
                let nr = 3.min(i - k + 1);
                if k > m {
                    for (r, x) in v.iter_mut().enumerate().take(nr) {
                        *x = h[(k + r, k - 1)];
                    }
                }
                let t1 = householder(&mut v[..nr]);
                if k > m {
                    h[(k, k - 1)] = v[0];
                    h[(k + 1, k - 1)] = 0.0;
                    if k + 1 < i {
                        h[(k + 2, k - 1)] = 0.0;
                    }
                } else if m > l {
                    h[(k, k - 1)] *= 1.0 - t1;
                }
                let (v2, t2) = (v[1], t1 * v[1]);
                let (v3, t3) = if nr == 3 {
                    (v[2], t1 * v[2])
                } else {
                    (0.0, 0.0)
                };
                let reflect = |x: &mut DMatrix<f64>, rows: bool, range: std::ops::Range<usize>| {
                    for j in range {
                        let at = |r: usize| if rows { (k + r, j) } else { (j, k + r) };
                        let mut sum = x[at(0)] + v2 * x[at(1)];
                        if nr == 3 {
                            sum += v3 * x[at(2)];
                        }
                        x[at(0)] -= sum * t1;
                        x[at(1)] -= sum * t2;
                        if nr == 3 {
                            x[at(2)] -= sum * t3;
                        }
                    }
                };
                reflect(h, true, k..n);
                reflect(h, false, 0..(k + 3).min(i) + 1);
                if let Some(z) = z.as_deref_mut() {
                    reflect(z, false, 0..n);
                }
            }
        }
        if !split {
            return Err(ControlError::NotConverged(format!(
                "real Schur (QR) iteration: eigenvalue {} of {n} not found in {itmax} iterations",
                i + 1
            )));
        }
        if l + 1 == i {
            // a 2x2 block has split off: standardise it and rotate the rest of H and Z
            let (blk, cs, sn) =
                standardize_2x2(h[(i - 1, i - 1)], h[(i - 1, i)], h[(i, i - 1)], h[(i, i)]);
            h[(i - 1, i - 1)] = blk[0];
            h[(i - 1, i)] = blk[1];
            h[(i, i - 1)] = blk[2];
            h[(i, i)] = blk[3];
            let rot = |x: &mut DMatrix<f64>, p: (usize, usize), q: (usize, usize)| {
                let (a, b) = (x[p], x[q]);
                x[p] = cs * a + sn * b;
                x[q] = cs * b - sn * a;
            };
            for j in i + 1..n {
                rot(h, (i - 1, j), (i, j));
            }
            for j in 0..i - 1 {
                rot(h, (j, i - 1), (j, i));
            }
            if let Some(z) = z.as_deref_mut() {
                for j in 0..n {
                    rot(z, (j, i - 1), (j, i));
                }
            }
        }
        kdefl = 0;
        if l == 0 {
            return Ok(());
        }
        i = l - 1;
        if i == 0 {
            return Ok(());
        }
    }
}

/// Elementary reflector (LAPACK `dlarfg`): on return `v = [beta, w...]` with
/// `(I - tau [1; w][1; w]') x = [beta; 0]` for the input `x = v`; returns `tau` (0: identity).
fn householder(v: &mut [f64]) -> f64 {
    let alpha = v[0];
    let xnorm = v[1..].iter().fold(0.0_f64, |acc, x| acc.hypot(*x));
    if xnorm == 0.0 {
        return 0.0;
    }
    let beta = -alpha.hypot(xnorm).copysign(alpha);
    let tau = (beta - alpha) / beta;
    let scale = 1.0 / (alpha - beta);
    for x in &mut v[1..] {
        *x *= scale;
    }
    v[0] = beta;
    tau
}

/// Schur factorisation of a real 2x2 block (LAPACK `dlanv2`): returns `[a, b, c, d]` of
/// `[cs sn; -sn cs] [A B; C D] [cs -sn; sn cs]`, either upper triangular (real eigenvalues) or
/// with `a = d` and `b c < 0` (a complex pair), and the rotation `(cs, sn)`.
fn standardize_2x2(a: f64, b: f64, c: f64, d: f64) -> ([f64; 4], f64, f64) {
    const MULTPL: f64 = 4.0;
    let eps = f64::EPSILON;
    let sign = |x: f64, y: f64| x.abs().copysign(y);
    let (mut a, mut b, mut c, mut d) = (a, b, c, d);
    let (mut cs, mut sn) = (1.0, 0.0);
    if c == 0.0 {
    } else if b == 0.0 {
        // swap rows and columns
        cs = 0.0;
        sn = 1.0;
        std::mem::swap(&mut a, &mut d);
        b = -c;
        c = 0.0;
    } else if a - d == 0.0 && b.signum() != c.signum() {
    } else {
        let temp = a - d;
        let p = 0.5 * temp;
        let bcmax = b.abs().max(c.abs());
        let bcmis = b.abs().min(c.abs()) * b.signum() * c.signum();
        let scale = p.abs().max(bcmax);
        let zz = (p / scale) * p + (bcmax / scale) * bcmis;
        if zz >= MULTPL * eps {
            // real eigenvalues
            let zz = p + sign(scale.sqrt() * zz.sqrt(), p);
            a = d + zz;
            d -= (bcmax / zz) * bcmis;
            let tau = c.hypot(zz);
            cs = zz / tau;
            sn = c / tau;
            b -= c;
            c = 0.0;
        } else {
            // complex or nearly equal real eigenvalues: make the diagonal equal
            let sigma = b + c;
            let sc = temp.abs().max(sigma.abs());
            if sc > 0.0 {
                let (ts, ss) = (temp / sc, sigma / sc);
                let tau = ss.hypot(ts);
                cs = (0.5 * (1.0 + ss.abs() / tau)).sqrt();
                sn = -(0.5 * ts / (tau * cs)) * sign(1.0, sigma);
            }
            let aa = a * cs + b * sn;
            let bb = -a * sn + b * cs;
            let cc = c * cs + d * sn;
            let dd = -c * sn + d * cs;
            a = aa * cs + cc * sn;
            b = bb * cs + dd * sn;
            c = -aa * sn + cc * cs;
            d = -bb * sn + dd * cs;
            let mid = 0.5 * (a + d);
            a = mid;
            d = mid;
            if c != 0.0 {
                if b != 0.0 {
                    if b.signum() == c.signum() {
                        // real eigenvalues after all: reduce to upper triangular
                        let sab = b.abs().sqrt();
                        let sac = c.abs().sqrt();
                        let pp = sign(sab * sac, c);
                        let tau = 1.0 / (b + c).abs().sqrt();
                        a = mid + pp;
                        d = mid - pp;
                        b -= c;
                        c = 0.0;
                        let cs1 = sab * tau;
                        let sn1 = sac * tau;
                        let t = cs * cs1 - sn * sn1;
                        sn = cs * sn1 + sn * cs1;
                        cs = t;
                    }
                } else {
                    b = -c;
                    c = 0.0;
                    let t = cs;
                    cs = -sn;
                    sn = t;
                }
            }
        }
    }
    ([a, b, c, d], cs, sn)
}

/// `x * 2^e` in two halves, exact for powers of two, so a result that fits is not lost to a
/// factor that would overflow (0 stays 0).
pub(crate) fn times_pow2(x: f64, e: i32) -> f64 {
    if x == 0.0 {
        return 0.0;
    }
    let half = e / 2;
    x * 2f64.powi(half) * 2f64.powi(e - half)
}

/// `log2` of the 1-norm of `values` without overflow or underflow (each is scaled by the
/// largest one's power of two first); `None` when they are all zero.
fn log2_norm1(values: impl Iterator<Item = f64> + Clone) -> Option<f64> {
    let amax = values.clone().fold(0.0f64, |a, v| a.max(v.abs()));
    if amax == 0.0 || !amax.is_finite() {
        return None;
    }
    let e = amax.log2().floor() as i32;
    let sum: f64 = values.map(|v| times_pow2(v.abs(), -e)).sum();
    Some(sum.log2() + f64::from(e))
}

/// The exponent of a power of two (the factors [`balance`] returns).
fn exponent_of_pow2(d: f64) -> i32 {
    ((d.to_bits() >> 52) & 0x7ff) as i32 - 1023
}

/// Diagonal balancing of a square matrix (Parlett-Reinsch, powers of 2, no permutations, as
/// LAPACK `dgebal` with job 'S'): returns `d` such that `diag(d)^-1 M diag(d)` has rows and
/// columns of similar norms. Powers of two keep the scaling exact, and the norms are compared
/// as logarithms, so entries from 1e-300 to 1e300 in one matrix are balanced without overflow
/// or underflow (as LAPACK holds a similarity scaling of 1e+-240). Bounded: at most 100
/// sweeps, factors within `2^+-1000`; a matrix with a non-finite entry is left unscaled (`d =
/// 1`), and the callers report it.
pub(crate) fn balance(m: &DMatrix<f64>) -> DVector<f64> {
    const K_MAX: i32 = 1000;
    let n = m.nrows();
    let mut k = vec![0i32; n];
    if m.iter().any(|v| !v.is_finite()) || n == 0 {
        return DVector::from_element(n, 1.0);
    }
    let mut b = m.clone();
    for _sweep in 0..100 {
        let mut converged = true;
        for i in 0..n {
            let col = (0..n).filter(|&j| j != i).map(|j| b[(j, i)]);
            let row = (0..n).filter(|&j| j != i).map(|j| b[(i, j)]);
            let (Some(lc), Some(lr)) = (log2_norm1(col), log2_norm1(row)) else {
                continue;
            };
            // The power of two that brings the column and row norms within a factor 2.
            let (mut c, mut r, mut step) = (lc, lr, 0i32);
            while c < r - 1.0 && k[i] + step < K_MAX {
                (c, r, step) = (c + 1.0, r - 1.0, step + 1);
            }
            while c >= r + 1.0 && k[i] + step > -K_MAX {
                (c, r, step) = (c - 1.0, r + 1.0, step - 1);
            }
            // Taken when the sum of the two norms falls below 0.95 of what it was.
            let top = lc.max(lr);
            let before = (lc - top).exp2() + (lr - top).exp2();
            let after = (c - top).exp2() + (r - top).exp2();
            if step != 0 && after < 0.95 * before {
                converged = false;
                k[i] += step;
                for j in (0..n).filter(|&j| j != i) {
                    b[(i, j)] = times_pow2(b[(i, j)], -step);
                    b[(j, i)] = times_pow2(b[(j, i)], step);
                }
            }
        }
        if converged {
            break;
        }
    }
    DVector::from_iterator(n, k.into_iter().map(pow2))
}

/// `diag(d)^-1 M diag(d)` for the powers of two of [`balance`], exact and without an
/// overflowing intermediate.
pub(crate) fn scale_similarity(m: &DMatrix<f64>, d: &DVector<f64>) -> DMatrix<f64> {
    let k: Vec<i32> = d.iter().map(|v| exponent_of_pow2(*v)).collect();
    DMatrix::from_fn(m.nrows(), m.ncols(), |i, j| {
        times_pow2(m[(i, j)], k[j] - k[i])
    })
}

/// `diag(d)^-1 B` for the powers of two of [`balance`].
pub(crate) fn scale_rows(b: &DMatrix<f64>, d: &DVector<f64>) -> DMatrix<f64> {
    DMatrix::from_fn(b.nrows(), b.ncols(), |i, j| {
        times_pow2(b[(i, j)], -exponent_of_pow2(d[i]))
    })
}

/// `C diag(d)` for the powers of two of [`balance`].
pub(crate) fn scale_columns(c: &DMatrix<f64>, d: &DVector<f64>) -> DMatrix<f64> {
    DMatrix::from_fn(c.nrows(), c.ncols(), |i, j| {
        times_pow2(c[(i, j)], exponent_of_pow2(d[j]))
    })
}

/// Diagonal blocks (start, size) of a quasi upper triangular matrix.
fn blocks(t: &DMatrix<f64>) -> Vec<(usize, usize)> {
    let n = t.nrows();
    let mut out = Vec::new();
    let mut i = 0;
    while i < n {
        if i + 1 < n && t[(i + 1, i)] != 0.0 {
            out.push((i, 2));
            i += 2;
        } else {
            out.push((i, 1));
            i += 1;
        }
    }
    out
}

/// Solves the small Kronecker system `M vec(Y) = vec(R)` (at most 4 x 4).
fn small_solve(
    m: DMatrix<f64>,
    r: &DMatrix<f64>,
    what: &str,
) -> Result<DMatrix<f64>, ControlError> {
    let (p, q) = r.shape();
    let rhs = DVector::from_iterator(p * q, r.iter().copied());
    let sol = m
        .full_piv_lu()
        .solve(&rhs)
        .filter(|s| s.iter().all(|v| v.is_finite()))
        .ok_or_else(|| ControlError::Singular(what.to_owned()))?;
    Ok(DMatrix::from_column_slice(p, q, sol.as_slice()))
}

/// Solves `T Y + Y T' = F` for quasi upper triangular `T` (Bartels-Stewart back substitution).
pub(crate) fn tri_lyap(t: &DMatrix<f64>, f: &DMatrix<f64>) -> Result<DMatrix<f64>, ControlError> {
    let n = t.nrows();
    let bl = blocks(t);
    let mut y = DMatrix::<f64>::zeros(n, n);
    for &(j0, bj) in bl.iter().rev() {
        let tjj = t.view((j0, j0), (bj, bj)).clone_owned();
        // F_{:,J} - sum_{L>J} Y_{:,L} T_{J,L}'
        let mut col = f.columns(j0, bj).clone_owned();
        if j0 + bj < n {
            let yl = y.columns(j0 + bj, n - j0 - bj);
            let tjl = t.view((j0, j0 + bj), (bj, n - j0 - bj));
            col -= yl * tjl.transpose();
        }
        for &(i0, bi) in bl.iter().rev() {
            let tii = t.view((i0, i0), (bi, bi)).clone_owned();
            let mut rhs = col.rows(i0, bi).clone_owned();
            if i0 + bi < n {
                let tik = t.view((i0, i0 + bi), (bi, n - i0 - bi));
                let ykj = y.view((i0 + bi, j0), (n - i0 - bi, bj));
                rhs -= tik * ykj;
            }
            let m = DMatrix::identity(bj, bj).kronecker(&tii)
                + tjj.kronecker(&DMatrix::identity(bi, bi));
            let yij = small_solve(
                m,
                &rhs,
                "Lyapunov equation: A has eigenvalues with l_i + l_j = 0",
            )?;
            y.view_mut((i0, j0), (bi, bj)).copy_from(&yij);
        }
    }
    Ok(y)
}

/// Solves `T Y T' - Y = F` for quasi upper triangular `T` (Stein equation, O(n^3)).
pub(crate) fn tri_stein(t: &DMatrix<f64>, f: &DMatrix<f64>) -> Result<DMatrix<f64>, ControlError> {
    let n = t.nrows();
    let bl = blocks(t);
    let mut y = DMatrix::<f64>::zeros(n, n);
    for &(j0, bj) in bl.iter().rev() {
        let tjj = t.view((j0, j0), (bj, bj)).clone_owned();
        // R_J = sum_{L>J} Y_{:,L} T_{J,L}',  rhs0 = F_{:,J} - T R_J
        let mut col = f.columns(j0, bj).clone_owned();
        if j0 + bj < n {
            let yl = y.columns(j0 + bj, n - j0 - bj);
            let tjl = t.view((j0, j0 + bj), (bj, n - j0 - bj));
            let rj = yl * tjl.transpose();
            col -= t * rj;
        }
        // V_K = Y_KJ T_JJ' for computed row blocks
        let mut v = DMatrix::<f64>::zeros(n, bj);
        for &(i0, bi) in bl.iter().rev() {
            let tii = t.view((i0, i0), (bi, bi)).clone_owned();
            let mut rhs = col.rows(i0, bi).clone_owned();
            if i0 + bi < n {
                let tik = t.view((i0, i0 + bi), (bi, n - i0 - bi));
                let vk = v.rows(i0 + bi, n - i0 - bi);
                rhs -= tik * vk;
            }
            let m = tjj.kronecker(&tii) - DMatrix::identity(bi * bj, bi * bj);
            let yij = small_solve(
                m,
                &rhs,
                "Stein equation: A has eigenvalues with l_i l_j = 1",
            )?;
            v.rows_mut(i0, bi).copy_from(&(&yij * tjj.transpose()));
            y.view_mut((i0, j0), (bi, bj)).copy_from(&yij);
        }
    }
    Ok(y)
}

/// `(M + M') / 2`.
pub(crate) fn symmetrize(m: &DMatrix<f64>) -> DMatrix<f64> {
    (m + m.transpose()) * 0.5
}

/// Checks that a matrix is square of size `n` and finite.
pub(crate) fn check_square(
    name: &'static str,
    m: &DMatrix<f64>,
    n: usize,
) -> Result<(), ControlError> {
    if m.nrows() != n || m.ncols() != n {
        return Err(ControlError::Dimension(format!(
            "{name} is {}x{}, must be {n}x{n}",
            m.nrows(),
            m.ncols()
        )));
    }
    if m.iter().any(|v| !v.is_finite()) {
        return Err(ControlError::NonFinite(name));
    }
    Ok(())
}

/// Checks a matrix shape and finiteness.
pub(crate) fn check_shape(
    name: &'static str,
    m: &DMatrix<f64>,
    rows: usize,
    cols: usize,
) -> Result<(), ControlError> {
    if m.nrows() != rows || m.ncols() != cols {
        return Err(ControlError::Dimension(format!(
            "{name} is {}x{}, must be {rows}x{cols}",
            m.nrows(),
            m.ncols()
        )));
    }
    if m.iter().any(|v| !v.is_finite()) {
        return Err(ControlError::NonFinite(name));
    }
    Ok(())
}

/// Inverse via LU, with a singularity check on the reciprocal condition estimate.
pub(crate) fn inverse(m: &DMatrix<f64>, what: &str) -> Result<DMatrix<f64>, ControlError> {
    let inv = m
        .clone()
        .try_inverse()
        .filter(|x| x.iter().all(|v| v.is_finite()))
        .ok_or_else(|| ControlError::Singular(what.to_owned()))?;
    let cond = m.norm() * inv.norm();
    if cond.is_nan() || cond >= 1e15 {
        return Err(ControlError::Singular(format!(
            "{what} (condition number {cond:.1e})"
        )));
    }
    Ok(inv)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `-1` on the diagonal and `off` elsewhere: eigenvalues `-1 - off` (n - 1 times) and
    /// `-1 + (n - 1) off` (the clustered case: plain Francis shifts cycle on it).
    fn clustered(n: usize, off: f64) -> DMatrix<f64> {
        DMatrix::from_fn(n, n, |i, j| if i == j { -1.0 } else { off })
    }

    fn sorted_re(ev: &[Complex<f64>]) -> Vec<f64> {
        let mut re: Vec<f64> = ev.iter().map(|z| z.re).collect();
        re.sort_by(f64::total_cmp);
        re
    }

    fn schur_residual(m: &DMatrix<f64>) -> (f64, f64) {
        let (q, t) = schur(m).unwrap();
        let n = m.nrows();
        let rec = (&q * &t * q.transpose() - m).norm() / m.norm().max(f64::MIN_POSITIVE);
        let orth = (q.transpose() * &q - DMatrix::identity(n, n)).norm();
        (rec, orth)
    }

    #[test]
    fn clustered_symmetric_eigenvalues_converge() {
        for n in [10, 30, 50, 100, 200] {
            let m = clustered(n, 0.01);
            let ev = eigenvalues(&m).unwrap_or_else(|e| panic!("n = {n}: {e}"));
            assert_eq!(ev.len(), n);
            let re = sorted_re(&ev);
            for r in &re[..n - 1] {
                assert!((r + 1.01).abs() < 1e-12, "n = {n}: {r}");
            }
            assert!((re[n - 1] - (-1.0 + 0.01 * (n - 1) as f64)).abs() < 1e-12);
            assert!(ev.iter().all(|z| z.im.abs() < 1e-12));
            let (rec, orth) = schur_residual(&m);
            assert!(rec < 1e-13 && orth < 1e-12, "n = {n}: {rec:e} {orth:e}");
        }
    }

    #[test]
    fn repeated_and_defective_eigenvalues_converge() {
        // identity, zero, a Jordan block, a companion matrix of (s + 1)^6, a rotation
        let jordan = DMatrix::from_fn(8, 8, |i, j| {
            if i == j {
                -2.0
            } else if j == i + 1 {
                1.0
            } else {
                0.0
            }
        });
        // (s + 1)^6 = s^6 + 6 s^5 + 15 s^4 + 20 s^3 + 15 s^2 + 6 s + 1
        let coeffs = [6.0, 15.0, 20.0, 15.0, 6.0, 1.0];
        let companion = DMatrix::from_fn(6, 6, |i, j| {
            if i == 0 {
                -coeffs[j]
            } else if i == j + 1 {
                1.0
            } else {
                0.0
            }
        });
        let rotation =
            DMatrix::from_row_slice(3, 3, &[0.0, 1.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0, 1.0]);
        for (name, m, expect_re, tol) in [
            ("identity", DMatrix::identity(12, 12), 1.0, 1e-15),
            ("zero", DMatrix::zeros(7, 7), 0.0, 0.0),
            ("jordan", jordan, -2.0, 1e-12),
            ("companion", companion, -1.0, 1e-2),
        ] {
            let ev = eigenvalues(&m).unwrap_or_else(|e| panic!("{name}: {e}"));
            assert_eq!(ev.len(), m.nrows());
            for z in &ev {
                assert!((z.re - expect_re).abs() <= tol, "{name}: {z}");
            }
            let (rec, orth) = schur_residual(&m);
            assert!(rec < 1e-13 && orth < 1e-12, "{name}: {rec:e} {orth:e}");
        }
        let ev = eigenvalues(&rotation).unwrap();
        let mut im: Vec<f64> = ev.iter().map(|z| z.im).collect();
        im.sort_by(f64::total_cmp);
        assert!((im[0] + 1.0).abs() < 1e-15 && im[1] == 0.0 && (im[2] - 1.0).abs() < 1e-15);
    }

    #[test]
    fn agrees_with_nalgebra_on_generic_matrices() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(17);
        for n in [1, 2, 3, 5, 8, 13, 21] {
            let m = DMatrix::from_fn(n, n, |_, _| rng.random_range(-1.0..1.0));
            let ours = eigenvalues(&m).unwrap();
            let theirs = m.complex_eigenvalues();
            // each of ours is close to one of theirs (generic matrices: distinct eigenvalues)
            for z in &ours {
                let dist = theirs
                    .iter()
                    .map(|w| (w - z).norm())
                    .fold(f64::INFINITY, f64::min);
                assert!(dist < 1e-10, "n = {n}: {z} not in nalgebra's eigenvalues");
            }
            let sum: Complex<f64> = ours.iter().sum();
            assert!((sum.re - m.trace()).abs() < 1e-12 && sum.im.abs() < 1e-12);
            let (rec, orth) = schur_residual(&m);
            assert!(rec < 1e-13 && orth < 1e-12, "n = {n}: {rec:e} {orth:e}");
            // complex pairs come as standardised 2x2 blocks: equal diagonal, b c < 0
            let (_, t) = schur(&m).unwrap();
            for (i, size) in blocks(&t) {
                if size == 2 {
                    assert_eq!(t[(i, i)], t[(i + 1, i + 1)]);
                    assert!(t[(i, i + 1)] * t[(i + 1, i)] < 0.0);
                }
            }
        }
    }

    #[test]
    fn huge_and_tiny_entries_give_finite_results_or_an_error() {
        // entries of 1e308: the eigenvalues themselves overflow -> an error, never NaN
        let big = DMatrix::from_element(10, 10, 1e308);
        let err = eigenvalues(&big).unwrap_err();
        assert!(matches!(err, ControlError::NonFinite(_)), "{err}");
        assert!(schur(&big).is_err());
        // a diagonal of 1e308 is representable: found exactly
        let diag = DMatrix::from_diagonal(&DVector::from_vec(vec![1e308, -1e308, 5e307]));
        let re = sorted_re(&eigenvalues(&diag).unwrap());
        assert_eq!(re, vec![-1e308, 5e307, 1e308]);
        // 1e300 entries (the norms of the old QR overflowed): finite and scaled right
        let m = clustered(6, 0.01) * 1e300;
        let re = sorted_re(&eigenvalues(&m).unwrap());
        assert!((re[0] / 1e300 + 1.01).abs() < 1e-12);
        // tiny entries: scaled up and back
        let m = clustered(6, 0.01) * 1e-310;
        let re = sorted_re(&eigenvalues(&m).unwrap());
        assert!((re[0] / 1e-310 + 1.01).abs() < 1e-3, "{}", re[0]);
    }

    #[test]
    fn poles_survive_a_similarity_scaling_to_1e_240() {
        // issue 28 item 3: S^-1 M S with S = diag(1e-90 .. 1e90) (entries to 1e+-180) lost two
        // poles to 0; LAPACK holds to entries of 1e+-240.
        let n = 7;
        let mut x: u64 = 7;
        let mut rnd = || {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (x >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let m = DMatrix::from_fn(n, n, |i, j| rnd() + if i == j { -3.0 } else { 0.0 });
        let sorted = |mut v: Vec<Complex<f64>>| {
            v.sort_by(|a, b| a.re.total_cmp(&b.re).then(a.im.total_cmp(&b.im)));
            v
        };
        let want = sorted(eigenvalues(&m).unwrap());
        assert!(want.iter().all(|z| z.re < 0.0), "M is stable");
        // S = diag(10^(-k/2) .. 10^(k/2)): entries of S^-1 M S from 1e-k to 1e+k.
        for k in [120.0, 180.0, 240.0] {
            let ms = DMatrix::from_fn(n, n, |i, j| {
                m[(i, j)] * 10f64.powf(k * (j as f64 - i as f64) / (n - 1) as f64)
            });
            let got = sorted(eigenvalues(&ms).unwrap());
            for (g, w) in got.iter().zip(&want) {
                assert!((g - w).norm() < 1e-9 * w.norm(), "1e+-{k}: {g} vs {w}");
            }
        }
    }

    #[test]
    fn non_finite_input_is_an_error_and_balance_terminates() {
        for bad in [f64::INFINITY, f64::NEG_INFINITY, f64::NAN] {
            let mut m = clustered(4, 0.5);
            m[(1, 2)] = bad;
            assert!(matches!(eigenvalues(&m), Err(ControlError::NonFinite(_))));
            assert!(matches!(schur(&m), Err(ControlError::NonFinite(_))));
            // the old balance looped forever on an infinite row sum
            assert_eq!(balance(&m), DVector::from_element(4, 1.0));
        }
        // finite entries whose row sums overflow f64 (1e308 + 1e308): bounded, finite scaling
        let mut m = DMatrix::from_element(5, 5, 1e308);
        m[(0, 4)] = 1e-300;
        let d = balance(&m);
        assert!(d.iter().all(|v| v.is_finite() && *v > 0.0));
        // a wildly graded matrix: the scaling stays within 2^+-1000
        let g = DMatrix::from_fn(6, 6, |i, j| 10f64.powi(60 * (i as i32 - j as i32)));
        let d = balance(&g);
        assert!(d.iter().all(|v| (pow2(-1000)..=pow2(1000)).contains(v)));
        assert!(d.iter().any(|v| *v != 1.0), "graded matrix is balanced");
    }

    #[test]
    fn pow2_and_exponent_are_exact() {
        assert_eq!(pow2(0), 1.0);
        assert_eq!(pow2(1000), 2f64.powi(1000));
        assert_eq!(pow2(-1000), 2f64.powi(-500) * 2f64.powi(-500));
        for v in [
            1.0,
            0.75,
            3.0,
            1e308,
            f64::MAX,
            1e-310,
            5e-324,
            f64::MIN_POSITIVE,
        ] {
            let e = exponent_of(&DMatrix::from_element(1, 1, v));
            let f = scaled(&DMatrix::from_element(1, 1, v), e)[(0, 0)];
            assert!((0.5..1.0).contains(&f), "{v}: e = {e}, f = {f}");
        }
    }
}
