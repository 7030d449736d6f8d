//! Pure-Rust stand-ins for the few BLAS/LAPACK routines that Clarabel's SDP path calls.
//!
//! Clarabel's PSD cone (and its chordal PSD completion) calls `dsyevr`, `dpotrf`, `dpotrs`,
//! `dgesdd`, `dgesvd`, `dgesv`, `dgemm`, `dgemv`, `dsymv`, `dsyrk` and `dsyr2k` through the
//! `blas`/`lapack` crates, i.e. through the Fortran symbols (`dgemm_`, ...) that
//! `blas-sys`/`lapack-sys` declare. On `wasm32-unknown-unknown` no BLAS/LAPACK library can be
//! linked, so those symbols would stay unresolved `env` imports; this module supplies them.
//!
//! Each routine is a safe Rust function on column-major slices with the LAPACK/BLAS semantics
//! that Clarabel relies on (strides `lda`/`ldb`/`incx`, `uplo` `'U'`/`'L'`, `trans`
//! `'N'`/`'T'`, workspace queries with `lwork = -1`). Flags are read case-insensitively as
//! LAPACK's `LSAME` does. A bad or unsupported argument, or a slice too short for the stated
//! dimensions, makes the routine return (or store in `info`) minus the position of that
//! argument in the Fortran argument list, as LAPACK's `INFO = -i` does; nothing here panics.
//! The BLAS routines have no `info` argument in Fortran, so the Rust functions return it.
//! Beyond Clarabel's needs: `dsyevr` computes only `range = 'A'` (Clarabel never asks for
//! `'V'`/`'I'`), `dgesdd` only `jobz = 'S'` and `dgesvd` only `jobu = jobvt = 'S'`.
//!
//! BLAS-3/LAPACK factorizations are unblocked loops (the matrices of this project's LMIs are
//! small); the symmetric eigenproblem and the SVD use nalgebra's `SymmetricEigen` and `SVD`.
//! The exported `extern "C"` symbols exist only on `wasm32` (natively the system OpenBLAS
//! provides them); the Rust functions are always compiled so that native tests compare them
//! with OpenBLAS (`tests/lapack_shim.rs`).

// The routines keep the (long) Fortran argument lists, and the index loops mirror the
// reference BLAS/LAPACK loops on column-major storage.
#![allow(clippy::too_many_arguments, clippy::needless_range_loop)]

use nalgebra::{DMatrix, SVD, SymmetricEigen};

/// `trans` flag: `Some(false)` for `'N'`, `Some(true)` for `'T'` (and `'C'`, the same for
/// real matrices), `None` otherwise.
fn transposed(flag: u8) -> Option<bool> {
    match flag.to_ascii_uppercase() {
        b'N' => Some(false),
        b'T' | b'C' => Some(true),
        _ => None,
    }
}

/// `uplo` flag: `Some(true)` for `'U'`, `Some(false)` for `'L'`, `None` otherwise.
fn upper(flag: u8) -> Option<bool> {
    match flag.to_ascii_uppercase() {
        b'U' => Some(true),
        b'L' => Some(false),
        _ => None,
    }
}

/// A dimension already checked to be non-negative, as `usize`.
fn dim(x: i32) -> usize {
    usize::try_from(x).unwrap_or(0)
}

/// Whether a leading dimension is valid for `rows` rows (`ld >= max(1, rows)`).
fn ld_ok(ld: i32, rows: i32) -> bool {
    ld >= rows.max(1)
}

/// Number of elements a column-major `rows x cols` matrix with leading dimension `ld` spans.
fn mat_len(rows: usize, cols: usize, ld: usize) -> usize {
    if rows == 0 || cols == 0 {
        0
    } else {
        ld * (cols - 1) + rows
    }
}

/// Number of elements a vector of `n` entries with stride `inc` spans.
fn vec_len(n: usize, inc: i32) -> usize {
    if n == 0 {
        0
    } else {
        1 + (n - 1) * inc.unsigned_abs() as usize
    }
}

/// Positions of the `n` entries of a BLAS vector with stride `inc` (a negative stride starts
/// at the far end, as BLAS does).
fn strided(n: usize, inc: i32) -> impl Iterator<Item = usize> {
    let step = inc.unsigned_abs() as usize;
    let start = if inc > 0 {
        0
    } else {
        n.saturating_sub(1) * step
    };
    (0..n).map(move |i| {
        if inc > 0 {
            start + i * step
        } else {
            start - i * step
        }
    })
}

/// `y <- beta * y` with BLAS's convention that `beta = 0` overwrites (clears NaNs).
fn scale(y: &mut [f64], beta: f64) {
    if beta == 0.0 {
        y.fill(0.0);
    } else if beta != 1.0 {
        y.iter_mut().for_each(|v| *v *= beta);
    }
}

/// Dot product of two equally long slices.
fn dot(x: &[f64], y: &[f64]) -> f64 {
    x.iter().zip(y).map(|(a, b)| a * b).sum()
}

/// Scalar argument checks of [`dgemm`] (0 or minus the bad argument's position).
fn dgemm_check(
    transa: u8,
    transb: u8,
    m: i32,
    n: i32,
    k: i32,
    lda: i32,
    ldb: i32,
    ldc: i32,
) -> i32 {
    let Some(ta) = transposed(transa) else {
        return -1;
    };
    let Some(tb) = transposed(transb) else {
        return -2;
    };
    if m < 0 {
        return -3;
    }
    if n < 0 {
        return -4;
    }
    if k < 0 {
        return -5;
    }
    if !ld_ok(lda, if ta { k } else { m }) {
        return -8;
    }
    if !ld_ok(ldb, if tb { n } else { k }) {
        return -10;
    }
    if !ld_ok(ldc, m) {
        return -13;
    }
    0
}

/// BLAS `dgemm`: `C <- alpha op(A) op(B) + beta C` with `op` the identity (`'N'`) or the
/// transpose (`'T'`); Clarabel's dense matrix products. Returns 0, or minus the position of the
/// first bad argument.
pub fn dgemm(
    transa: u8,
    transb: u8,
    m: i32,
    n: i32,
    k: i32,
    alpha: f64,
    a: &[f64],
    lda: i32,
    b: &[f64],
    ldb: i32,
    beta: f64,
    c: &mut [f64],
    ldc: i32,
) -> i32 {
    let code = dgemm_check(transa, transb, m, n, k, lda, ldb, ldc);
    if code != 0 {
        return code;
    }
    let (ta, tb) = (
        transposed(transa) == Some(true),
        transposed(transb) == Some(true),
    );
    let (m, n, k, lda, ldb, ldc) = (dim(m), dim(n), dim(k), dim(lda), dim(ldb), dim(ldc));
    let (ra, ca) = if ta { (k, m) } else { (m, k) };
    let (rb, cb) = if tb { (n, k) } else { (k, n) };
    if a.len() < mat_len(ra, ca, lda) {
        return -7;
    }
    if b.len() < mat_len(rb, cb, ldb) {
        return -9;
    }
    if c.len() < mat_len(m, n, ldc) {
        return -12;
    }
    if m == 0 || n == 0 || ((alpha == 0.0 || k == 0) && beta == 1.0) {
        return 0;
    }
    for j in 0..n {
        let cj = &mut c[j * ldc..j * ldc + m];
        if !ta {
            // C(:,j) = beta C(:,j) + sum_l alpha B'(l,j) A(:,l)
            scale(cj, beta);
            if alpha == 0.0 {
                continue;
            }
            for l in 0..k {
                let blj = if tb { b[j + l * ldb] } else { b[l + j * ldb] };
                if blj != 0.0 {
                    let t = alpha * blj;
                    let al = &a[l * lda..l * lda + m];
                    cj.iter_mut().zip(al).for_each(|(cij, ail)| *cij += t * ail);
                }
            }
        } else {
            // C(i,j) = alpha A(:,i)' B'(:,j) + beta C(i,j)
            for i in 0..m {
                let ai = &a[i * lda..i * lda + k];
                let s = if tb {
                    (0..k).map(|l| ai[l] * b[j + l * ldb]).sum::<f64>()
                } else {
                    dot(ai, &b[j * ldb..j * ldb + k])
                };
                let t = alpha * s;
                cj[i] = if beta == 0.0 { t } else { t + beta * cj[i] };
            }
        }
    }
    0
}

/// Scalar argument checks of [`dgemv`].
fn dgemv_check(trans: u8, m: i32, n: i32, lda: i32, incx: i32, incy: i32) -> i32 {
    if transposed(trans).is_none() {
        return -1;
    }
    if m < 0 {
        return -2;
    }
    if n < 0 {
        return -3;
    }
    if !ld_ok(lda, m) {
        return -6;
    }
    if incx == 0 {
        return -8;
    }
    if incy == 0 {
        return -11;
    }
    0
}

/// BLAS `dgemv`: `y <- alpha op(A) x + beta y` for an `m x n` matrix `A`, with vector strides
/// `incx`/`incy`; Clarabel's dense matrix-vector products. Returns 0 or minus the bad argument.
pub fn dgemv(
    trans: u8,
    m: i32,
    n: i32,
    alpha: f64,
    a: &[f64],
    lda: i32,
    x: &[f64],
    incx: i32,
    beta: f64,
    y: &mut [f64],
    incy: i32,
) -> i32 {
    let code = dgemv_check(trans, m, n, lda, incx, incy);
    if code != 0 {
        return code;
    }
    let t = transposed(trans) == Some(true);
    let (m, n, lda) = (dim(m), dim(n), dim(lda));
    let (lenx, leny) = if t { (m, n) } else { (n, m) };
    if a.len() < mat_len(m, n, lda) {
        return -5;
    }
    if x.len() < vec_len(lenx, incx) {
        return -7;
    }
    if y.len() < vec_len(leny, incy) {
        return -10;
    }
    if m == 0 || n == 0 || (alpha == 0.0 && beta == 1.0) {
        return 0;
    }
    let xs: Vec<f64> = strided(lenx, incx).map(|i| x[i]).collect();
    let mut ys: Vec<f64> = strided(leny, incy).map(|i| y[i]).collect();
    scale(&mut ys, beta);
    if alpha != 0.0 {
        for j in 0..n {
            let aj = &a[j * lda..j * lda + m];
            if t {
                ys[j] += alpha * dot(aj, &xs);
            } else if xs[j] != 0.0 {
                let s = alpha * xs[j];
                ys.iter_mut().zip(aj).for_each(|(yi, aij)| *yi += s * aij);
            }
        }
    }
    for (i, v) in strided(leny, incy).zip(ys) {
        y[i] = v;
    }
    0
}

/// Scalar argument checks of [`dsymv`].
fn dsymv_check(uplo: u8, n: i32, lda: i32, incx: i32, incy: i32) -> i32 {
    if upper(uplo).is_none() {
        return -1;
    }
    if n < 0 {
        return -2;
    }
    if !ld_ok(lda, n) {
        return -5;
    }
    if incx == 0 {
        return -7;
    }
    if incy == 0 {
        return -10;
    }
    0
}

/// BLAS `dsymv`: `y <- alpha A x + beta y` for a symmetric `A` of which only the `uplo`
/// triangle is read; Clarabel's symmetric matrix-vector products. Returns 0 or minus the bad
/// argument.
pub fn dsymv(
    uplo: u8,
    n: i32,
    alpha: f64,
    a: &[f64],
    lda: i32,
    x: &[f64],
    incx: i32,
    beta: f64,
    y: &mut [f64],
    incy: i32,
) -> i32 {
    let code = dsymv_check(uplo, n, lda, incx, incy);
    if code != 0 {
        return code;
    }
    let up = upper(uplo) == Some(true);
    let (n, lda) = (dim(n), dim(lda));
    if a.len() < mat_len(n, n, lda) {
        return -4;
    }
    if x.len() < vec_len(n, incx) {
        return -6;
    }
    if y.len() < vec_len(n, incy) {
        return -9;
    }
    if n == 0 || (alpha == 0.0 && beta == 1.0) {
        return 0;
    }
    let xs: Vec<f64> = strided(n, incx).map(|i| x[i]).collect();
    let mut ys: Vec<f64> = strided(n, incy).map(|i| y[i]).collect();
    scale(&mut ys, beta);
    if alpha != 0.0 {
        for j in 0..n {
            let t1 = alpha * xs[j];
            let mut t2 = 0.0;
            let aj = &a[j * lda..j * lda + n];
            let off = if up { 0..j } else { j + 1..n };
            for i in off {
                ys[i] += t1 * aj[i];
                t2 += aj[i] * xs[i];
            }
            ys[j] += t1 * aj[j] + alpha * t2;
        }
    }
    for (i, v) in strided(n, incy).zip(ys) {
        y[i] = v;
    }
    0
}

/// Scalar argument checks of [`dsyrk`] and [`dsyr2k`] (`ldb` is `None` for `dsyrk`).
fn syrk_check(uplo: u8, trans: u8, n: i32, k: i32, lda: i32, ldb: Option<i32>, ldc: i32) -> i32 {
    if upper(uplo).is_none() {
        return -1;
    }
    let Some(t) = transposed(trans) else {
        return -2;
    };
    if n < 0 {
        return -3;
    }
    if k < 0 {
        return -4;
    }
    let nrowa = if t { k } else { n };
    if !ld_ok(lda, nrowa) {
        return -7;
    }
    match ldb {
        Some(ldb) if !ld_ok(ldb, nrowa) => -9,
        Some(_) if !ld_ok(ldc, n) => -12,
        None if !ld_ok(ldc, n) => -10,
        _ => 0,
    }
}

/// BLAS `dsyrk`: `C <- alpha A A' + beta C` (`'N'`, `A` is `n x k`) or `alpha A' A + beta C`
/// (`'T'`, `A` is `k x n`), updating only the `uplo` triangle of `C`. Returns 0 or minus the bad
/// argument.
pub fn dsyrk(
    uplo: u8,
    trans: u8,
    n: i32,
    k: i32,
    alpha: f64,
    a: &[f64],
    lda: i32,
    beta: f64,
    c: &mut [f64],
    ldc: i32,
) -> i32 {
    let code = syrk_check(uplo, trans, n, k, lda, None, ldc);
    if code != 0 {
        return code;
    }
    let up = upper(uplo) == Some(true);
    let t = transposed(trans) == Some(true);
    let (n, k, lda, ldc) = (dim(n), dim(k), dim(lda), dim(ldc));
    if a.len()
        < if t {
            mat_len(k, n, lda)
        } else {
            mat_len(n, k, lda)
        }
    {
        return -6;
    }
    if c.len() < mat_len(n, n, ldc) {
        return -9;
    }
    if n == 0 || ((alpha == 0.0 || k == 0) && beta == 1.0) {
        return 0;
    }
    for j in 0..n {
        let rows = if up { 0..j + 1 } else { j..n };
        let cj = &mut c[j * ldc..j * ldc + n];
        if !t {
            scale(&mut cj[rows.clone()], beta);
            if alpha == 0.0 {
                continue;
            }
            for l in 0..k {
                let ajl = a[j + l * lda];
                if ajl != 0.0 {
                    let s = alpha * ajl;
                    for i in rows.clone() {
                        cj[i] += s * a[i + l * lda];
                    }
                }
            }
        } else {
            let aj = &a[j * lda..j * lda + k];
            for i in rows {
                let s = alpha * dot(&a[i * lda..i * lda + k], aj);
                cj[i] = if beta == 0.0 { s } else { s + beta * cj[i] };
            }
        }
    }
    0
}

/// BLAS `dsyr2k`: `C <- alpha (A B' + B A') + beta C` (`'N'`, `A`, `B` are `n x k`) or
/// `alpha (A' B + B' A) + beta C` (`'T'`), updating only the `uplo` triangle of `C`; Clarabel's
/// PSD-cone scaling updates. Returns 0 or minus the bad argument.
pub fn dsyr2k(
    uplo: u8,
    trans: u8,
    n: i32,
    k: i32,
    alpha: f64,
    a: &[f64],
    lda: i32,
    b: &[f64],
    ldb: i32,
    beta: f64,
    c: &mut [f64],
    ldc: i32,
) -> i32 {
    let code = syrk_check(uplo, trans, n, k, lda, Some(ldb), ldc);
    if code != 0 {
        return code;
    }
    let up = upper(uplo) == Some(true);
    let t = transposed(trans) == Some(true);
    let (n, k, lda, ldb, ldc) = (dim(n), dim(k), dim(lda), dim(ldb), dim(ldc));
    let (r, cols) = if t { (k, n) } else { (n, k) };
    if a.len() < mat_len(r, cols, lda) {
        return -6;
    }
    if b.len() < mat_len(r, cols, ldb) {
        return -8;
    }
    if c.len() < mat_len(n, n, ldc) {
        return -11;
    }
    if n == 0 || ((alpha == 0.0 || k == 0) && beta == 1.0) {
        return 0;
    }
    for j in 0..n {
        let rows = if up { 0..j + 1 } else { j..n };
        let cj = &mut c[j * ldc..j * ldc + n];
        if !t {
            scale(&mut cj[rows.clone()], beta);
            if alpha == 0.0 {
                continue;
            }
            for l in 0..k {
                let (ajl, bjl) = (a[j + l * lda], b[j + l * ldb]);
                if ajl != 0.0 || bjl != 0.0 {
                    let (s1, s2) = (alpha * bjl, alpha * ajl);
                    for i in rows.clone() {
                        cj[i] += a[i + l * lda] * s1 + b[i + l * ldb] * s2;
                    }
                }
            }
        } else {
            let (aj, bj) = (&a[j * lda..j * lda + k], &b[j * ldb..j * ldb + k]);
            for i in rows {
                let s1 = dot(&a[i * lda..i * lda + k], bj);
                let s2 = dot(&b[i * ldb..i * ldb + k], aj);
                let s = alpha * s1 + alpha * s2;
                cj[i] = if beta == 0.0 { s } else { s + beta * cj[i] };
            }
        }
    }
    0
}

/// Scalar argument checks of [`dpotrf`].
fn dpotrf_check(uplo: u8, n: i32, lda: i32) -> i32 {
    if upper(uplo).is_none() {
        -1
    } else if n < 0 {
        -2
    } else if !ld_ok(lda, n) {
        -4
    } else {
        0
    }
}

/// LAPACK `dpotrf`: Cholesky factor of a symmetric positive definite `A` in place, `A = U'U`
/// (`'U'`) or `A = L L'` (`'L'`), touching only that triangle; Clarabel's PSD-cone Cholesky.
/// `info = k > 0` if the leading minor of order `k` is not positive definite.
pub fn dpotrf(uplo: u8, n: i32, a: &mut [f64], lda: i32, info: &mut i32) {
    *info = dpotrf_check(uplo, n, lda);
    if *info != 0 {
        return;
    }
    let up = upper(uplo) == Some(true);
    let (n, lda) = (dim(n), dim(lda));
    if a.len() < mat_len(n, n, lda) {
        *info = -3;
        return;
    }
    for j in 0..n {
        if up {
            // column j of U above the diagonal is final once rows 0..j are known
            let (done, rest) = a.split_at_mut(j * lda);
            let uj = &mut rest[..n];
            for i in 0..j {
                let ui = &done[i * lda..i * lda + i];
                uj[i] = (uj[i] - dot(ui, &uj[..i])) / done[i + i * lda];
            }
            let ajj = uj[j] - dot(&uj[..j], &uj[..j]);
            if ajj <= 0.0 || ajj.is_nan() {
                uj[j] = ajj;
                *info = i32::try_from(j + 1).unwrap_or(i32::MAX);
                return;
            }
            uj[j] = ajj.sqrt();
        } else {
            // left-looking: subtract the known columns 0..j, then scale
            for l in 0..j {
                let ljl = a[j + l * lda];
                if ljl != 0.0 {
                    for i in j..n {
                        a[i + j * lda] -= a[i + l * lda] * ljl;
                    }
                }
            }
            let ajj = a[j + j * lda];
            if ajj <= 0.0 || ajj.is_nan() {
                *info = i32::try_from(j + 1).unwrap_or(i32::MAX);
                return;
            }
            let ljj = ajj.sqrt();
            a[j + j * lda] = ljj;
            for i in j + 1..n {
                a[i + j * lda] /= ljj;
            }
        }
    }
}

/// Scalar argument checks of [`dpotrs`].
fn dpotrs_check(uplo: u8, n: i32, nrhs: i32, lda: i32, ldb: i32) -> i32 {
    if upper(uplo).is_none() {
        -1
    } else if n < 0 {
        -2
    } else if nrhs < 0 {
        -3
    } else if !ld_ok(lda, n) {
        -5
    } else if !ld_ok(ldb, n) {
        -7
    } else {
        0
    }
}

/// LAPACK `dpotrs`: solves `A X = B` in place in `B` with the Cholesky factor from [`dpotrf`]
/// (same `uplo`); Clarabel's solves with the PSD-cone Cholesky factors.
pub fn dpotrs(
    uplo: u8,
    n: i32,
    nrhs: i32,
    a: &[f64],
    lda: i32,
    b: &mut [f64],
    ldb: i32,
    info: &mut i32,
) {
    *info = dpotrs_check(uplo, n, nrhs, lda, ldb);
    if *info != 0 {
        return;
    }
    let up = upper(uplo) == Some(true);
    let (n, nrhs, lda, ldb) = (dim(n), dim(nrhs), dim(lda), dim(ldb));
    if a.len() < mat_len(n, n, lda) {
        *info = -4;
        return;
    }
    if b.len() < mat_len(n, nrhs, ldb) {
        *info = -6;
        return;
    }
    for r in 0..nrhs {
        let x = &mut b[r * ldb..r * ldb + n];
        if up {
            // U' y = b (forward), then U x = y (backward)
            for i in 0..n {
                let ui = &a[i * lda..i * lda + i];
                x[i] = (x[i] - dot(ui, &x[..i])) / a[i + i * lda];
            }
            for i in (0..n).rev() {
                x[i] /= a[i + i * lda];
                let xi = x[i];
                for l in 0..i {
                    x[l] -= a[l + i * lda] * xi;
                }
            }
        } else {
            // L y = b (forward), then L' x = y (backward)
            for j in 0..n {
                x[j] /= a[j + j * lda];
                let xj = x[j];
                for i in j + 1..n {
                    x[i] -= a[i + j * lda] * xj;
                }
            }
            for i in (0..n).rev() {
                let li = &a[i * lda + i + 1..i * lda + n];
                x[i] = (x[i] - dot(li, &x[i + 1..])) / a[i + i * lda];
            }
        }
    }
}

/// Scalar argument checks of [`dgesv`].
fn dgesv_check(n: i32, nrhs: i32, lda: i32, ldb: i32) -> i32 {
    if n < 0 {
        -1
    } else if nrhs < 0 {
        -2
    } else if !ld_ok(lda, n) {
        -4
    } else if !ld_ok(ldb, n) {
        -7
    } else {
        0
    }
}

/// LAPACK `dgesv`: LU factorization with partial pivoting `A = P L U` (in place in `A`, pivots
/// 1-based in `ipiv`) and the solve of `A X = B` in place in `B`; Clarabel's dense LU solve.
/// `info = i > 0` if `U(i,i)` is exactly zero (then `B` is left unsolved, as in LAPACK).
pub fn dgesv(
    n: i32,
    nrhs: i32,
    a: &mut [f64],
    lda: i32,
    ipiv: &mut [i32],
    b: &mut [f64],
    ldb: i32,
    info: &mut i32,
) {
    *info = dgesv_check(n, nrhs, lda, ldb);
    if *info != 0 {
        return;
    }
    let (n, nrhs, lda, ldb) = (dim(n), dim(nrhs), dim(lda), dim(ldb));
    if a.len() < mat_len(n, n, lda) {
        *info = -3;
        return;
    }
    if ipiv.len() < n {
        *info = -5;
        return;
    }
    if b.len() < mat_len(n, nrhs, ldb) {
        *info = -6;
        return;
    }
    // dgetf2: right-looking elimination with the first largest pivot (IDAMAX)
    for j in 0..n {
        let mut p = j;
        let mut big = a[j + j * lda].abs();
        for i in j + 1..n {
            let v = a[i + j * lda].abs();
            if v > big {
                big = v;
                p = i;
            }
        }
        ipiv[j] = i32::try_from(p + 1).unwrap_or(i32::MAX);
        if a[p + j * lda] != 0.0 {
            if p != j {
                for c in 0..n {
                    a.swap(j + c * lda, p + c * lda);
                }
            }
            let piv = a[j + j * lda];
            if piv.abs() >= f64::MIN_POSITIVE {
                let r = 1.0 / piv;
                for i in j + 1..n {
                    a[i + j * lda] *= r;
                }
            } else {
                for i in j + 1..n {
                    a[i + j * lda] /= piv;
                }
            }
        } else if *info == 0 {
            *info = i32::try_from(j + 1).unwrap_or(i32::MAX);
        }
        for c in j + 1..n {
            let t = a[j + c * lda];
            if t != 0.0 {
                for i in j + 1..n {
                    a[i + c * lda] -= a[i + j * lda] * t;
                }
            }
        }
    }
    if *info != 0 {
        return;
    }
    // dgetrs: row interchanges, then L (unit) forward and U backward substitution
    for r in 0..nrhs {
        let x = &mut b[r * ldb..r * ldb + n];
        for i in 0..n {
            let p = dim(ipiv[i] - 1);
            if p != i && p < n {
                x.swap(i, p);
            }
        }
        for j in 0..n {
            let xj = x[j];
            if xj != 0.0 {
                for i in j + 1..n {
                    x[i] -= a[i + j * lda] * xj;
                }
            }
        }
        for j in (0..n).rev() {
            x[j] /= a[j + j * lda];
            let xj = x[j];
            if xj != 0.0 {
                for i in 0..j {
                    x[i] -= a[i + j * lda] * xj;
                }
            }
        }
    }
}

/// Minimum (and, for this implementation, optimal) `lwork` and `liwork` of [`dsyevr`].
fn dsyevr_work(n: i32) -> (i32, i32) {
    (n.saturating_mul(26).max(1), n.saturating_mul(10).max(1))
}

/// Scalar argument checks of [`dsyevr`] (only `range = 'A'` is supported: `'V'`/`'I'` give -2).
fn dsyevr_check(
    jobz: u8,
    range: u8,
    uplo: u8,
    n: i32,
    lda: i32,
    ldz: i32,
    lwork: i32,
    liwork: i32,
) -> i32 {
    let wantz = match jobz.to_ascii_uppercase() {
        b'V' => true,
        b'N' => false,
        _ => return -1,
    };
    if !range.eq_ignore_ascii_case(&b'A') {
        return -2;
    }
    if upper(uplo).is_none() {
        return -3;
    }
    if n < 0 {
        return -4;
    }
    if !ld_ok(lda, n) {
        return -6;
    }
    if ldz < 1 || (wantz && ldz < n) {
        return -15;
    }
    let query = lwork == -1 || liwork == -1;
    let (lwmin, liwmin) = dsyevr_work(n);
    if lwork < lwmin && !query {
        return -18;
    }
    if liwork < liwmin && !query {
        return -20;
    }
    0
}

/// LAPACK `dsyevr` for `range = 'A'`: all eigenvalues of the symmetric `A` (its `uplo`
/// triangle) in ascending order in `w`, and with `jobz = 'V'` orthonormal eigenvectors in the
/// columns of `Z`; Clarabel's PSD-cone projections and step lengths. Computed with nalgebra's
/// `SymmetricEigen`; `A` is left unchanged, `vl`, `vu`, `il`, `iu`, `abstol` are unused and
/// `lwork = -1` or `liwork = -1` is a workspace query (sizes in `work[0]`, `iwork[0]`).
pub fn dsyevr(
    jobz: u8,
    range: u8,
    uplo: u8,
    n: i32,
    a: &mut [f64],
    lda: i32,
    _vl: f64,
    _vu: f64,
    _il: i32,
    _iu: i32,
    _abstol: f64,
    m: &mut i32,
    w: &mut [f64],
    z: &mut [f64],
    ldz: i32,
    isuppz: &mut [i32],
    work: &mut [f64],
    lwork: i32,
    iwork: &mut [i32],
    liwork: i32,
    info: &mut i32,
) {
    *info = dsyevr_check(jobz, range, uplo, n, lda, ldz, lwork, liwork);
    if *info != 0 {
        return;
    }
    let wantz = jobz.eq_ignore_ascii_case(&b'V');
    let up = upper(uplo) == Some(true);
    let (lwmin, liwmin) = dsyevr_work(n);
    let (Some(work0), Some(iwork0)) = (work.first_mut(), iwork.first_mut()) else {
        *info = if work.is_empty() { -17 } else { -19 };
        return;
    };
    *work0 = f64::from(lwmin);
    *iwork0 = liwmin;
    if lwork == -1 || liwork == -1 {
        return;
    }
    *m = 0;
    let (nn, lda, ldz) = (dim(n), dim(lda), dim(ldz));
    if a.len() < mat_len(nn, nn, lda) {
        *info = -5;
        return;
    }
    if w.len() < nn {
        *info = -13;
        return;
    }
    if wantz && z.len() < mat_len(nn, nn, ldz) {
        *info = -14;
        return;
    }
    if wantz && isuppz.len() < 2 * nn {
        *info = -16;
        return;
    }
    if nn == 0 {
        return;
    }
    let full = DMatrix::from_fn(nn, nn, |i, j| {
        let (r, c) = if (i <= j) == up { (i, j) } else { (j, i) };
        a[r + c * lda]
    });
    if full.iter().any(|v| !v.is_finite()) {
        // NaN/Inf in, NaN out (nalgebra's iteration would not converge).
        w[..nn].fill(f64::NAN);
        if wantz {
            for j in 0..nn {
                z[j * ldz..j * ldz + nn].fill(f64::NAN);
                isuppz[2 * j] = 1;
                isuppz[2 * j + 1] = n;
            }
        }
        *m = n;
        return;
    }
    let Some(eig) = SymmetricEigen::try_new(full, f64::EPSILON, 100 * nn.max(10)) else {
        *info = 1;
        return;
    };
    let mut order: Vec<usize> = (0..nn).collect();
    order.sort_by(|&p, &q| eig.eigenvalues[p].total_cmp(&eig.eigenvalues[q]));
    for (j, &p) in order.iter().enumerate() {
        w[j] = eig.eigenvalues[p];
        if wantz {
            let v = eig.eigenvectors.column(p);
            let zj = &mut z[j * ldz..j * ldz + nn];
            zj.iter_mut().zip(v.iter()).for_each(|(zi, vi)| *zi = *vi);
            let first = zj.iter().position(|v| *v != 0.0).unwrap_or(0);
            let last = zj.iter().rposition(|v| *v != 0.0).unwrap_or(nn - 1);
            isuppz[2 * j] = i32::try_from(first + 1).unwrap_or(n);
            isuppz[2 * j + 1] = i32::try_from(last + 1).unwrap_or(n);
        }
    }
    *m = n;
}

/// Economy SVD `A = U diag(s) VT` shared by [`dgesdd`] and [`dgesvd`] (after their argument
/// checks): singular values descending in `s`, `U` is `m x min(m,n)`, `VT` is `min(m,n) x n`.
/// Returns LAPACK's `info` (-4 for NaN/Inf in `A`, as `dgesdd` does; 1 if not converged).
fn svd_thin(
    m: usize,
    n: usize,
    a: &[f64],
    lda: usize,
    s: &mut [f64],
    u: &mut [f64],
    ldu: usize,
    vt: &mut [f64],
    ldvt: usize,
) -> i32 {
    let mn = m.min(n);
    if mn == 0 {
        return 0;
    }
    let mat = DMatrix::from_fn(m, n, |i, j| a[i + j * lda]);
    if mat.iter().any(|v| !v.is_finite()) {
        return -4;
    }
    let Some(svd) = SVD::try_new_unordered(mat, true, true, f64::EPSILON, 6 * mn * mn + 1000)
    else {
        return 1;
    };
    let (Some(su), Some(svt)) = (&svd.u, &svd.v_t) else {
        return 1;
    };
    let mut order: Vec<usize> = (0..mn).collect();
    order.sort_by(|&p, &q| svd.singular_values[q].total_cmp(&svd.singular_values[p]));
    for (k, &p) in order.iter().enumerate() {
        s[k] = svd.singular_values[p];
        for i in 0..m {
            u[i + k * ldu] = su[(i, p)];
        }
        for j in 0..n {
            vt[k + j * ldvt] = svt[(p, j)];
        }
    }
    0
}

/// Minimum (and, for this implementation, optimal) `lwork` of [`dgesdd`] with `jobz = 'S'`
/// (LAPACK's documented `4 mn^2 + 7 mn`).
fn dgesdd_work(m: i32, n: i32) -> i32 {
    let mn = m.min(n).max(0);
    mn.saturating_mul(mn)
        .saturating_mul(4)
        .saturating_add(mn.saturating_mul(7))
        .max(1)
}

/// Scalar argument checks of [`dgesdd`] (only `jobz = 'S'`; `'A'`, `'O'`, `'N'` give -1).
fn dgesdd_check(jobz: u8, m: i32, n: i32, lda: i32, ldu: i32, ldvt: i32, lwork: i32) -> i32 {
    if !jobz.eq_ignore_ascii_case(&b'S') {
        -1
    } else if m < 0 {
        -2
    } else if n < 0 {
        -3
    } else if !ld_ok(lda, m) {
        -5
    } else if !ld_ok(ldu, m) {
        -8
    } else if !ld_ok(ldvt, m.min(n)) {
        -10
    } else if lwork != -1 && lwork < dgesdd_work(m, n) {
        -12
    } else {
        0
    }
}

/// LAPACK `dgesdd` with `jobz = 'S'`: economy SVD of the `m x n` matrix `A`, singular values
/// descending in `s`, `U` (`m x min(m,n)`) and `VT` (`min(m,n) x n`); Clarabel's rank-revealing
/// solves in the chordal PSD completion. Computed with nalgebra's `SVD`; `A` is left unchanged,
/// `iwork` is unused and `lwork = -1` is a workspace query.
pub fn dgesdd(
    jobz: u8,
    m: i32,
    n: i32,
    a: &mut [f64],
    lda: i32,
    s: &mut [f64],
    u: &mut [f64],
    ldu: i32,
    vt: &mut [f64],
    ldvt: i32,
    work: &mut [f64],
    lwork: i32,
    _iwork: &mut [i32],
    info: &mut i32,
) {
    *info = dgesdd_check(jobz, m, n, lda, ldu, ldvt, lwork);
    if *info != 0 {
        return;
    }
    let Some(work0) = work.first_mut() else {
        *info = -11;
        return;
    };
    *work0 = f64::from(dgesdd_work(m, n));
    if lwork == -1 {
        return;
    }
    let (m, n, lda, ldu, ldvt) = (dim(m), dim(n), dim(lda), dim(ldu), dim(ldvt));
    let mn = m.min(n);
    *info = if a.len() < mat_len(m, n, lda) {
        -4
    } else if s.len() < mn {
        -6
    } else if u.len() < mat_len(m, mn, ldu) {
        -7
    } else if vt.len() < mat_len(mn, n, ldvt) {
        -9
    } else {
        svd_thin(m, n, a, lda, s, u, ldu, vt, ldvt)
    };
}

/// Minimum (and, for this implementation, optimal) `lwork` of [`dgesvd`]
/// (`max(1, 3 mn + max(m, n), 5 mn)`).
fn dgesvd_work(m: i32, n: i32) -> i32 {
    let (mn, mx) = (m.min(n).max(0), m.max(n).max(0));
    mn.saturating_mul(3)
        .saturating_add(mx)
        .max(mn.saturating_mul(5))
        .max(1)
}

/// Scalar argument checks of [`dgesvd`] (only `jobu = jobvt = 'S'`).
fn dgesvd_check(
    jobu: u8,
    jobvt: u8,
    m: i32,
    n: i32,
    lda: i32,
    ldu: i32,
    ldvt: i32,
    lwork: i32,
) -> i32 {
    if !jobu.eq_ignore_ascii_case(&b'S') {
        -1
    } else if !jobvt.eq_ignore_ascii_case(&b'S') {
        -2
    } else if m < 0 {
        -3
    } else if n < 0 {
        -4
    } else if !ld_ok(lda, m) {
        -6
    } else if !ld_ok(ldu, m) {
        -9
    } else if !ld_ok(ldvt, m.min(n)) {
        -11
    } else if lwork != -1 && lwork < dgesvd_work(m, n) {
        -13
    } else {
        0
    }
}

/// LAPACK `dgesvd` with `jobu = jobvt = 'S'`: the same economy SVD as [`dgesdd`] (Clarabel's
/// alternative QR-iteration SVD path). `A` is left unchanged (NaN/Inf in `A` give `info = -4`
/// here) and `lwork = -1` is a workspace query.
pub fn dgesvd(
    jobu: u8,
    jobvt: u8,
    m: i32,
    n: i32,
    a: &mut [f64],
    lda: i32,
    s: &mut [f64],
    u: &mut [f64],
    ldu: i32,
    vt: &mut [f64],
    ldvt: i32,
    work: &mut [f64],
    lwork: i32,
    info: &mut i32,
) {
    *info = dgesvd_check(jobu, jobvt, m, n, lda, ldu, ldvt, lwork);
    if *info != 0 {
        return;
    }
    let Some(work0) = work.first_mut() else {
        *info = -12;
        return;
    };
    *work0 = f64::from(dgesvd_work(m, n));
    if lwork == -1 {
        return;
    }
    let (m, n, lda, ldu, ldvt) = (dim(m), dim(n), dim(lda), dim(ldu), dim(ldvt));
    let mn = m.min(n);
    *info = if a.len() < mat_len(m, n, lda) {
        -5
    } else if s.len() < mn {
        -7
    } else if u.len() < mat_len(m, mn, ldu) {
        -8
    } else if vt.len() < mat_len(mn, n, ldvt) {
        -10
    } else {
        svd_thin(m, n, a, lda, s, u, ldu, vt, ldvt)
    };
}

/// The Fortran-ABI symbols (`dgemm_`, ..., signatures as `blas-sys` 0.7 / `lapack-sys` 0.14
/// declare them) that Clarabel's `blas`/`lapack` calls resolve to on `wasm32`.
///
/// Each wrapper reads the scalar arguments, runs the routine's scalar checks, and only if they
/// pass builds slices of exactly the extent the routine may touch (so an invalid `lda` never
/// leads to an oversized slice), then calls the Rust routine above.
#[cfg(all(target_arch = "wasm32", feature = "lmi"))]
#[allow(unsafe_code)]
pub mod ffi {
    use core::ffi::{c_char, c_int};

    use super::*;

    /// A shared slice of `len` elements at `p`; empty if `len == 0` or `p` is null (the routine
    /// then reports the array argument as too short instead of reading through null).
    ///
    /// # Safety
    /// If `len > 0` and `p` is not null, `p` must be valid for `len` reads for `'a`, and not
    /// written through another pointer meanwhile.
    unsafe fn slice<'a, T>(p: *const T, len: usize) -> &'a [T] {
        if len == 0 || p.is_null() {
            &[]
        } else {
            // SAFETY: guaranteed by the caller (see the function's contract).
            unsafe { core::slice::from_raw_parts(p, len) }
        }
    }

    /// A mutable slice of `len` elements at `p`; empty if `len == 0` or `p` is null.
    ///
    /// # Safety
    /// If `len > 0` and `p` is not null, `p` must be valid for `len` reads and writes for `'a`
    /// and not be accessed through any other pointer meanwhile.
    unsafe fn slice_mut<'a, T>(p: *mut T, len: usize) -> &'a mut [T] {
        if len == 0 || p.is_null() {
            &mut []
        } else {
            // SAFETY: guaranteed by the caller (see the function's contract).
            unsafe { core::slice::from_raw_parts_mut(p, len) }
        }
    }

    /// A Fortran `CHARACTER*1` flag as a byte.
    fn flag(c: c_char) -> u8 {
        c as u8
    }

    /// BLAS `dgemm_` (Fortran ABI) for [`dgemm`]; bad arguments make it return without effect.
    ///
    /// # Safety
    /// All pointers must be valid as the Fortran BLAS requires: scalars readable, `a`, `b`
    /// spanning the matrices given by the dimensions and leading dimensions, `c` writable and
    /// not overlapping `a` or `b`.
    #[unsafe(no_mangle)]
    pub unsafe extern "C" fn dgemm_(
        transa: *const c_char,
        transb: *const c_char,
        m: *const c_int,
        n: *const c_int,
        k: *const c_int,
        alpha: *const f64,
        a: *const f64,
        lda: *const c_int,
        b: *const f64,
        ldb: *const c_int,
        beta: *const f64,
        c: *mut f64,
        ldc: *const c_int,
    ) {
        // SAFETY: the scalar arguments are valid pointers (the Fortran calling convention,
        // see this function's contract).
        let (ta, tb, m, n, k, alpha, lda, ldb, beta, ldc) = unsafe {
            (
                flag(*transa),
                flag(*transb),
                *m,
                *n,
                *k,
                *alpha,
                *lda,
                *ldb,
                *beta,
                *ldc,
            )
        };
        if dgemm_check(ta, tb, m, n, k, lda, ldb, ldc) != 0 {
            return;
        }
        let (ra, ca) = if transposed(ta) == Some(true) {
            (k, m)
        } else {
            (m, k)
        };
        let (rb, cb) = if transposed(tb) == Some(true) {
            (n, k)
        } else {
            (k, n)
        };
        // SAFETY: the dimensions passed the checks, so these are exactly the extents the
        // caller's arrays have by the BLAS contract; `c` does not overlap `a` or `b`.
        let (a, b, c) = unsafe {
            (
                slice(a, mat_len(dim(ra), dim(ca), dim(lda))),
                slice(b, mat_len(dim(rb), dim(cb), dim(ldb))),
                slice_mut(c, mat_len(dim(m), dim(n), dim(ldc))),
            )
        };
        dgemm(ta, tb, m, n, k, alpha, a, lda, b, ldb, beta, c, ldc);
    }

    /// BLAS `dgemv_` (Fortran ABI) for [`dgemv`]; bad arguments make it return without effect.
    ///
    /// # Safety
    /// All pointers must be valid as the Fortran BLAS requires (`y` writable, not overlapping
    /// `a` or `x`).
    #[unsafe(no_mangle)]
    pub unsafe extern "C" fn dgemv_(
        trans: *const c_char,
        m: *const c_int,
        n: *const c_int,
        alpha: *const f64,
        a: *const f64,
        lda: *const c_int,
        x: *const f64,
        incx: *const c_int,
        beta: *const f64,
        y: *mut f64,
        incy: *const c_int,
    ) {
        // SAFETY: scalar arguments are valid pointers (Fortran calling convention).
        let (t, m, n, alpha, lda, incx, beta, incy) =
            unsafe { (flag(*trans), *m, *n, *alpha, *lda, *incx, *beta, *incy) };
        if dgemv_check(t, m, n, lda, incx, incy) != 0 {
            return;
        }
        let (lenx, leny) = if transposed(t) == Some(true) {
            (m, n)
        } else {
            (n, m)
        };
        // SAFETY: checked dimensions give the extents of the caller's arrays (BLAS contract);
        // `y` does not overlap `a` or `x`.
        let (a, x, y) = unsafe {
            (
                slice(a, mat_len(dim(m), dim(n), dim(lda))),
                slice(x, vec_len(dim(lenx), incx)),
                slice_mut(y, vec_len(dim(leny), incy)),
            )
        };
        dgemv(t, m, n, alpha, a, lda, x, incx, beta, y, incy);
    }

    /// BLAS `dsymv_` (Fortran ABI) for [`dsymv`]; bad arguments make it return without effect.
    ///
    /// # Safety
    /// All pointers must be valid as the Fortran BLAS requires (`y` writable, not overlapping
    /// `a` or `x`).
    #[unsafe(no_mangle)]
    pub unsafe extern "C" fn dsymv_(
        uplo: *const c_char,
        n: *const c_int,
        alpha: *const f64,
        a: *const f64,
        lda: *const c_int,
        x: *const f64,
        incx: *const c_int,
        beta: *const f64,
        y: *mut f64,
        incy: *const c_int,
    ) {
        // SAFETY: scalar arguments are valid pointers (Fortran calling convention).
        let (ul, n, alpha, lda, incx, beta, incy) =
            unsafe { (flag(*uplo), *n, *alpha, *lda, *incx, *beta, *incy) };
        if dsymv_check(ul, n, lda, incx, incy) != 0 {
            return;
        }
        // SAFETY: checked dimensions give the extents of the caller's arrays (BLAS contract);
        // `y` does not overlap `a` or `x`.
        let (a, x, y) = unsafe {
            (
                slice(a, mat_len(dim(n), dim(n), dim(lda))),
                slice(x, vec_len(dim(n), incx)),
                slice_mut(y, vec_len(dim(n), incy)),
            )
        };
        dsymv(ul, n, alpha, a, lda, x, incx, beta, y, incy);
    }

    /// BLAS `dsyrk_` (Fortran ABI) for [`dsyrk`]; bad arguments make it return without effect.
    ///
    /// # Safety
    /// All pointers must be valid as the Fortran BLAS requires (`c` writable, not overlapping
    /// `a`).
    #[unsafe(no_mangle)]
    pub unsafe extern "C" fn dsyrk_(
        uplo: *const c_char,
        trans: *const c_char,
        n: *const c_int,
        k: *const c_int,
        alpha: *const f64,
        a: *const f64,
        lda: *const c_int,
        beta: *const f64,
        c: *mut f64,
        ldc: *const c_int,
    ) {
        // SAFETY: scalar arguments are valid pointers (Fortran calling convention).
        let (ul, t, n, k, alpha, lda, beta, ldc) =
            unsafe { (flag(*uplo), flag(*trans), *n, *k, *alpha, *lda, *beta, *ldc) };
        if syrk_check(ul, t, n, k, lda, None, ldc) != 0 {
            return;
        }
        let (r, cols) = if transposed(t) == Some(true) {
            (k, n)
        } else {
            (n, k)
        };
        // SAFETY: checked dimensions give the extents of the caller's arrays (BLAS contract);
        // `c` does not overlap `a`.
        let (a, c) = unsafe {
            (
                slice(a, mat_len(dim(r), dim(cols), dim(lda))),
                slice_mut(c, mat_len(dim(n), dim(n), dim(ldc))),
            )
        };
        dsyrk(ul, t, n, k, alpha, a, lda, beta, c, ldc);
    }

    /// BLAS `dsyr2k_` (Fortran ABI) for [`dsyr2k`]; bad arguments make it return without
    /// effect.
    ///
    /// # Safety
    /// All pointers must be valid as the Fortran BLAS requires (`c` writable, not overlapping
    /// `a` or `b`).
    #[unsafe(no_mangle)]
    pub unsafe extern "C" fn dsyr2k_(
        uplo: *const c_char,
        trans: *const c_char,
        n: *const c_int,
        k: *const c_int,
        alpha: *const f64,
        a: *const f64,
        lda: *const c_int,
        b: *const f64,
        ldb: *const c_int,
        beta: *const f64,
        c: *mut f64,
        ldc: *const c_int,
    ) {
        // SAFETY: scalar arguments are valid pointers (Fortran calling convention).
        let (ul, t, n, k, alpha, lda, ldb, beta, ldc) = unsafe {
            (
                flag(*uplo),
                flag(*trans),
                *n,
                *k,
                *alpha,
                *lda,
                *ldb,
                *beta,
                *ldc,
            )
        };
        if syrk_check(ul, t, n, k, lda, Some(ldb), ldc) != 0 {
            return;
        }
        let (r, cols) = if transposed(t) == Some(true) {
            (k, n)
        } else {
            (n, k)
        };
        // SAFETY: checked dimensions give the extents of the caller's arrays (BLAS contract);
        // `c` does not overlap `a` or `b`.
        let (a, b, c) = unsafe {
            (
                slice(a, mat_len(dim(r), dim(cols), dim(lda))),
                slice(b, mat_len(dim(r), dim(cols), dim(ldb))),
                slice_mut(c, mat_len(dim(n), dim(n), dim(ldc))),
            )
        };
        dsyr2k(ul, t, n, k, alpha, a, lda, b, ldb, beta, c, ldc);
    }

    /// LAPACK `dpotrf_` (Fortran ABI) for [`dpotrf`].
    ///
    /// # Safety
    /// All pointers must be valid as the Fortran LAPACK requires (`a` an `lda x n` array,
    /// `info` writable).
    #[unsafe(no_mangle)]
    pub unsafe extern "C" fn dpotrf_(
        uplo: *const c_char,
        n: *const c_int,
        a: *mut f64,
        lda: *const c_int,
        info: *mut c_int,
    ) {
        // SAFETY: scalar arguments and `info` are valid pointers (Fortran calling convention).
        let (ul, n, lda, info) = unsafe { (flag(*uplo), *n, *lda, &mut *info) };
        *info = dpotrf_check(ul, n, lda);
        if *info != 0 {
            return;
        }
        // SAFETY: checked dimensions give the extent of the caller's array (LAPACK contract).
        let a = unsafe { slice_mut(a, mat_len(dim(n), dim(n), dim(lda))) };
        dpotrf(ul, n, a, lda, info);
    }

    /// LAPACK `dpotrs_` (Fortran ABI) for [`dpotrs`].
    ///
    /// # Safety
    /// All pointers must be valid as the Fortran LAPACK requires (`b` writable, not
    /// overlapping `a`; `info` writable).
    #[unsafe(no_mangle)]
    pub unsafe extern "C" fn dpotrs_(
        uplo: *const c_char,
        n: *const c_int,
        nrhs: *const c_int,
        a: *const f64,
        lda: *const c_int,
        b: *mut f64,
        ldb: *const c_int,
        info: *mut c_int,
    ) {
        // SAFETY: scalar arguments and `info` are valid pointers (Fortran calling convention).
        let (ul, n, nrhs, lda, ldb, info) =
            unsafe { (flag(*uplo), *n, *nrhs, *lda, *ldb, &mut *info) };
        *info = dpotrs_check(ul, n, nrhs, lda, ldb);
        if *info != 0 {
            return;
        }
        // SAFETY: checked dimensions give the extents of the caller's arrays (LAPACK
        // contract); `b` does not overlap `a`.
        let (a, b) = unsafe {
            (
                slice(a, mat_len(dim(n), dim(n), dim(lda))),
                slice_mut(b, mat_len(dim(n), dim(nrhs), dim(ldb))),
            )
        };
        dpotrs(ul, n, nrhs, a, lda, b, ldb, info);
    }

    /// LAPACK `dgesv_` (Fortran ABI) for [`dgesv`].
    ///
    /// # Safety
    /// All pointers must be valid as the Fortran LAPACK requires (`a`, `ipiv`, `b` writable and
    /// not overlapping; `info` writable).
    #[unsafe(no_mangle)]
    pub unsafe extern "C" fn dgesv_(
        n: *const c_int,
        nrhs: *const c_int,
        a: *mut f64,
        lda: *const c_int,
        ipiv: *mut c_int,
        b: *mut f64,
        ldb: *const c_int,
        info: *mut c_int,
    ) {
        // SAFETY: scalar arguments and `info` are valid pointers (Fortran calling convention).
        let (n, nrhs, lda, ldb, info) = unsafe { (*n, *nrhs, *lda, *ldb, &mut *info) };
        *info = dgesv_check(n, nrhs, lda, ldb);
        if *info != 0 {
            return;
        }
        // SAFETY: checked dimensions give the extents of the caller's arrays (LAPACK
        // contract); the three arrays do not overlap.
        let (a, ipiv, b) = unsafe {
            (
                slice_mut(a, mat_len(dim(n), dim(n), dim(lda))),
                slice_mut(ipiv, dim(n)),
                slice_mut(b, mat_len(dim(n), dim(nrhs), dim(ldb))),
            )
        };
        dgesv(n, nrhs, a, lda, ipiv, b, ldb, info);
    }

    /// LAPACK `dsyevr_` (Fortran ABI) for [`dsyevr`].
    ///
    /// # Safety
    /// All pointers must be valid as the Fortran LAPACK requires: scalars readable; `a`, `w`,
    /// `work`, `iwork` (at least one element each) and, with `jobz = 'V'`, `z` and `isuppz`
    /// spanning their documented sizes; output arrays writable and not overlapping.
    #[unsafe(no_mangle)]
    pub unsafe extern "C" fn dsyevr_(
        jobz: *const c_char,
        range: *const c_char,
        uplo: *const c_char,
        n: *const c_int,
        a: *mut f64,
        lda: *const c_int,
        vl: *const f64,
        vu: *const f64,
        il: *const c_int,
        iu: *const c_int,
        abstol: *const f64,
        m: *mut c_int,
        w: *mut f64,
        z: *mut f64,
        ldz: *const c_int,
        isuppz: *mut c_int,
        work: *mut f64,
        lwork: *const c_int,
        iwork: *mut c_int,
        liwork: *const c_int,
        info: *mut c_int,
    ) {
        // SAFETY: scalar arguments, `m` and `info` are valid pointers (Fortran calling
        // convention).
        let (jz, rg, ul, n, lda, vl, vu, il, iu, abstol, ldz, lwork, liwork, m, info) = unsafe {
            (
                flag(*jobz),
                flag(*range),
                flag(*uplo),
                *n,
                *lda,
                *vl,
                *vu,
                *il,
                *iu,
                *abstol,
                *ldz,
                *lwork,
                *liwork,
                &mut *m,
                &mut *info,
            )
        };
        *info = dsyevr_check(jz, rg, ul, n, lda, ldz, lwork, liwork);
        if *info != 0 {
            return;
        }
        let nn = dim(n);
        let wantz = jz.eq_ignore_ascii_case(&b'V');
        // Only work[0] and iwork[0] are used (always present: LAPACK requires max(1, lwork)).
        // SAFETY: checked dimensions give the extents of the caller's arrays (LAPACK
        // contract); `z` and `isuppz` are only referenced with jobz = 'V'; arrays do not
        // overlap.
        let (a, w, z, isuppz, work, iwork) = unsafe {
            (
                slice_mut(a, mat_len(nn, nn, dim(lda))),
                slice_mut(w, nn),
                slice_mut(z, if wantz { mat_len(nn, nn, dim(ldz)) } else { 0 }),
                slice_mut(isuppz, if wantz { 2 * nn } else { 0 }),
                slice_mut(work, 1),
                slice_mut(iwork, 1),
            )
        };
        dsyevr(
            jz, rg, ul, n, a, lda, vl, vu, il, iu, abstol, m, w, z, ldz, isuppz, work, lwork,
            iwork, liwork, info,
        );
    }

    /// LAPACK `dgesdd_` (Fortran ABI) for [`dgesdd`] (`iwork` is not referenced).
    ///
    /// # Safety
    /// All pointers must be valid as the Fortran LAPACK requires (`a`, `s`, `u`, `vt`, `work`
    /// spanning their documented sizes, outputs writable and not overlapping; `info`
    /// writable).
    #[unsafe(no_mangle)]
    pub unsafe extern "C" fn dgesdd_(
        jobz: *const c_char,
        m: *const c_int,
        n: *const c_int,
        a: *mut f64,
        lda: *const c_int,
        s: *mut f64,
        u: *mut f64,
        ldu: *const c_int,
        vt: *mut f64,
        ldvt: *const c_int,
        work: *mut f64,
        lwork: *const c_int,
        _iwork: *mut c_int,
        info: *mut c_int,
    ) {
        // SAFETY: scalar arguments and `info` are valid pointers (Fortran calling convention).
        let (jz, m, n, lda, ldu, ldvt, lwork, info) =
            unsafe { (flag(*jobz), *m, *n, *lda, *ldu, *ldvt, *lwork, &mut *info) };
        *info = dgesdd_check(jz, m, n, lda, ldu, ldvt, lwork);
        if *info != 0 {
            return;
        }
        let (mu, nu) = (dim(m), dim(n));
        let mn = mu.min(nu);
        let query = lwork == -1;
        // SAFETY: checked dimensions give the extents of the caller's arrays (LAPACK
        // contract); on a workspace query only work[0] is referenced; arrays do not overlap.
        let (a, s, u, vt, work) = unsafe {
            (
                slice_mut(a, if query { 0 } else { mat_len(mu, nu, dim(lda)) }),
                slice_mut(s, if query { 0 } else { mn }),
                slice_mut(u, if query { 0 } else { mat_len(mu, mn, dim(ldu)) }),
                slice_mut(vt, if query { 0 } else { mat_len(mn, nu, dim(ldvt)) }),
                slice_mut(work, 1),
            )
        };
        dgesdd(
            jz,
            m,
            n,
            a,
            lda,
            s,
            u,
            ldu,
            vt,
            ldvt,
            work,
            lwork,
            &mut [],
            info,
        );
    }

    /// LAPACK `dgesvd_` (Fortran ABI) for [`dgesvd`].
    ///
    /// # Safety
    /// All pointers must be valid as the Fortran LAPACK requires (`a`, `s`, `u`, `vt`, `work`
    /// spanning their documented sizes, outputs writable and not overlapping; `info`
    /// writable).
    #[unsafe(no_mangle)]
    pub unsafe extern "C" fn dgesvd_(
        jobu: *const c_char,
        jobvt: *const c_char,
        m: *const c_int,
        n: *const c_int,
        a: *mut f64,
        lda: *const c_int,
        s: *mut f64,
        u: *mut f64,
        ldu: *const c_int,
        vt: *mut f64,
        ldvt: *const c_int,
        work: *mut f64,
        lwork: *const c_int,
        info: *mut c_int,
    ) {
        // SAFETY: scalar arguments and `info` are valid pointers (Fortran calling convention).
        let (ju, jv, m, n, lda, ldu, ldvt, lwork, info) = unsafe {
            (
                flag(*jobu),
                flag(*jobvt),
                *m,
                *n,
                *lda,
                *ldu,
                *ldvt,
                *lwork,
                &mut *info,
            )
        };
        *info = dgesvd_check(ju, jv, m, n, lda, ldu, ldvt, lwork);
        if *info != 0 {
            return;
        }
        let (mu, nu) = (dim(m), dim(n));
        let mn = mu.min(nu);
        let query = lwork == -1;
        // SAFETY: checked dimensions give the extents of the caller's arrays (LAPACK
        // contract); on a workspace query only work[0] is referenced; arrays do not overlap.
        let (a, s, u, vt, work) = unsafe {
            (
                slice_mut(a, if query { 0 } else { mat_len(mu, nu, dim(lda)) }),
                slice_mut(s, if query { 0 } else { mn }),
                slice_mut(u, if query { 0 } else { mat_len(mu, mn, dim(ldu)) }),
                slice_mut(vt, if query { 0 } else { mat_len(mn, nu, dim(ldvt)) }),
                slice_mut(work, 1),
            )
        };
        dgesvd(ju, jv, m, n, a, lda, s, u, ldu, vt, ldvt, work, lwork, info);
    }
}
