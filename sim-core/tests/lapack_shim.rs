//! The pure-Rust BLAS/LAPACK shim (`synthesis::lapack_shim`, what Clarabel's SDP path links
//! against on wasm32) against the real thing: the system OpenBLAS through the `blas` and
//! `lapack` crates, on random matrices of sizes 1..40 with padded leading dimensions, every
//! `uplo`/`trans` option, and strided vectors. Eigenvectors and singular vectors are compared
//! through reconstruction and orthogonality (their signs are arbitrary). Last, a few SDPs with
//! known optima solved natively by Clarabel (OpenBLAS), the values the wasm build must match.
#![cfg(all(not(target_arch = "wasm32"), feature = "lmi"))]
// The reference routines are `unsafe fn`s of the `blas`/`lapack` crates (FFI to OpenBLAS);
// the adapters keep LAPACK's argument lists.
#![allow(unsafe_code, clippy::too_many_arguments)]

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sim_core::synthesis::lapack_shim as shim;

const TOL: f64 = 1e-10;

fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

/// A column-major array for a `rows x cols` matrix with leading dimension `ld`, random entries
/// in [-1, 1] (the padding rows too, so that writes outside the matrix would show).
fn rand_array(r: &mut ChaCha8Rng, rows: usize, cols: usize, ld: usize) -> Vec<f64> {
    (0..ld * cols.max(1) + rows)
        .map(|_| r.random_range(-1.0..1.0))
        .collect()
}

/// A leading dimension for `rows` rows: sometimes exactly `max(1, rows)`, sometimes padded.
fn rand_ld(r: &mut ChaCha8Rng, rows: usize) -> usize {
    rows.max(1)
        + if r.random_bool(0.5) {
            0
        } else {
            r.random_range(1..5)
        }
}

fn rand_dim(r: &mut ChaCha8Rng) -> usize {
    r.random_range(1..=40)
}

fn i(x: usize) -> i32 {
    i32::try_from(x).expect("small dimension")
}

/// Max abs difference relative to `max(1, max |reference|)`.
fn rel_diff(x: &[f64], reference: &[f64]) -> f64 {
    assert_eq!(x.len(), reference.len());
    let scale = reference.iter().fold(1.0_f64, |m, v| m.max(v.abs()));
    x.iter()
        .zip(reference)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max)
        / scale
}

fn assert_close(what: &str, x: &[f64], reference: &[f64], tol: f64) {
    let d = rel_diff(x, reference);
    assert!(d <= tol, "{what}: relative difference {d:e} > {tol:e}");
}

/// The full symmetric `n x n` matrix (as `a[i][j]`) from the `uplo` triangle of an array.
fn sym_from(a: &[f64], n: usize, lda: usize, upper: bool) -> Vec<Vec<f64>> {
    (0..n)
        .map(|row| {
            (0..n)
                .map(|col| {
                    let (r, c) = if (row <= col) == upper {
                        (row, col)
                    } else {
                        (col, row)
                    };
                    a[r + c * lda]
                })
                .collect()
        })
        .collect()
}

fn max_abs(m: &[Vec<f64>]) -> f64 {
    m.iter().flatten().fold(0.0_f64, |s, v| s.max(v.abs()))
}

/// A random symmetric positive definite array (both triangles filled): `G G' + n I`.
fn spd_array(r: &mut ChaCha8Rng, n: usize, lda: usize) -> Vec<f64> {
    let g = rand_array(r, n, n, n);
    let mut a = rand_array(r, n, n, lda);
    for col in 0..n {
        for row in 0..n {
            let s: f64 = (0..n).map(|l| g[row + l * n] * g[col + l * n]).sum();
            a[row + col * lda] = s + if row == col { n as f64 } else { 0.0 };
        }
    }
    a
}

const TRANS: [u8; 2] = [b'N', b'T'];
const UPLO: [u8; 2] = [b'U', b'L'];

#[test]
fn dgemm_matches_openblas() {
    let mut r = rng(1);
    for case in 0..160 {
        let (ta, tb) = (TRANS[case % 2], TRANS[(case / 2) % 2]);
        let (m, n, k) = (rand_dim(&mut r), rand_dim(&mut r), rand_dim(&mut r));
        let (ra, ca) = if ta == b'N' { (m, k) } else { (k, m) };
        let (rb, cb) = if tb == b'N' { (k, n) } else { (n, k) };
        let (lda, ldb, ldc) = (rand_ld(&mut r, ra), rand_ld(&mut r, rb), rand_ld(&mut r, m));
        let a = rand_array(&mut r, ra, ca, lda);
        let b = rand_array(&mut r, rb, cb, ldb);
        let c0 = rand_array(&mut r, m, n, ldc);
        let alpha = r.random_range(-2.0..2.0);
        let beta = [0.0, 1.0, r.random_range(-2.0..2.0)][case % 3];
        let (mut c1, mut c2) = (c0.clone(), c0.clone());
        let (m, n, k, lda, ldb, ldc) = (i(m), i(n), i(k), i(lda), i(ldb), i(ldc));
        let info = shim::dgemm(ta, tb, m, n, k, alpha, &a, lda, &b, ldb, beta, &mut c1, ldc);
        assert_eq!(info, 0);
        // SAFETY: every array spans its dimensions and leading dimension.
        unsafe { blas::dgemm(ta, tb, m, n, k, alpha, &a, lda, &b, ldb, beta, &mut c2, ldc) };
        assert_close(
            &format!("dgemm {} {} case {case}", ta as char, tb as char),
            &c1,
            &c2,
            TOL,
        );
    }
}

#[test]
fn dgemv_matches_openblas_with_strides() {
    let mut r = rng(2);
    let incs: [i32; 4] = [1, 2, -1, -3];
    for case in 0..160 {
        let t = TRANS[case % 2];
        let (incx, incy) = (incs[(case / 2) % 4], incs[(case / 8) % 4]);
        let (m, n) = (rand_dim(&mut r), rand_dim(&mut r));
        let lda = rand_ld(&mut r, m);
        let (lx, ly) = if t == b'N' { (n, m) } else { (m, n) };
        let a = rand_array(&mut r, m, n, lda);
        let x: Vec<f64> = (0..lx * incx.unsigned_abs() as usize)
            .map(|_| r.random())
            .collect();
        let y0: Vec<f64> = (0..ly * incy.unsigned_abs() as usize)
            .map(|_| r.random())
            .collect();
        let alpha = r.random_range(-2.0..2.0);
        let beta = [0.0, 1.0, -0.7][case % 3];
        let (mut y1, mut y2) = (y0.clone(), y0.clone());
        let (m, n, lda) = (i(m), i(n), i(lda));
        assert_eq!(
            shim::dgemv(t, m, n, alpha, &a, lda, &x, incx, beta, &mut y1, incy),
            0
        );
        // SAFETY: the arrays span the matrix and the strided vectors.
        unsafe { blas::dgemv(t, m, n, alpha, &a, lda, &x, incx, beta, &mut y2, incy) };
        assert_close(&format!("dgemv {} case {case}", t as char), &y1, &y2, TOL);
    }
}

#[test]
fn dsymv_matches_openblas_with_strides() {
    let mut r = rng(3);
    let incs: [i32; 3] = [1, 3, -2];
    for case in 0..120 {
        let ul = UPLO[case % 2];
        let (incx, incy) = (incs[(case / 2) % 3], incs[(case / 6) % 3]);
        let n = rand_dim(&mut r);
        let lda = rand_ld(&mut r, n);
        let a = rand_array(&mut r, n, n, lda);
        let x: Vec<f64> = (0..n * incx.unsigned_abs() as usize)
            .map(|_| r.random())
            .collect();
        let y0: Vec<f64> = (0..n * incy.unsigned_abs() as usize)
            .map(|_| r.random())
            .collect();
        let (alpha, beta) = (r.random_range(-2.0..2.0), [0.0, 1.0, 0.3][case % 3]);
        let (mut y1, mut y2) = (y0.clone(), y0.clone());
        let (n, lda) = (i(n), i(lda));
        assert_eq!(
            shim::dsymv(ul, n, alpha, &a, lda, &x, incx, beta, &mut y1, incy),
            0
        );
        // SAFETY: the arrays span the matrix and the strided vectors.
        unsafe { blas::dsymv(ul, n, alpha, &a, lda, &x, incx, beta, &mut y2, incy) };
        assert_close(&format!("dsymv {} case {case}", ul as char), &y1, &y2, TOL);
    }
}

#[test]
fn dsyrk_and_dsyr2k_match_openblas() {
    let mut r = rng(4);
    for case in 0..160 {
        let (ul, t) = (UPLO[case % 2], TRANS[(case / 2) % 2]);
        let (n, k) = (rand_dim(&mut r), rand_dim(&mut r));
        let (ra, ca) = if t == b'N' { (n, k) } else { (k, n) };
        let (lda, ldb, ldc) = (rand_ld(&mut r, ra), rand_ld(&mut r, ra), rand_ld(&mut r, n));
        let a = rand_array(&mut r, ra, ca, lda);
        let b = rand_array(&mut r, ra, ca, ldb);
        let c0 = rand_array(&mut r, n, n, ldc);
        let alpha = r.random_range(-2.0..2.0);
        let beta = [0.0, 1.0, 1.7][case % 3];
        let (n, k, lda, ldb, ldc) = (i(n), i(k), i(lda), i(ldb), i(ldc));
        let what = format!("{} {} case {case}", ul as char, t as char);

        let (mut c1, mut c2) = (c0.clone(), c0.clone());
        assert_eq!(
            shim::dsyrk(ul, t, n, k, alpha, &a, lda, beta, &mut c1, ldc),
            0
        );
        // SAFETY: the arrays span their dimensions and leading dimensions.
        unsafe { blas::dsyrk(ul, t, n, k, alpha, &a, lda, beta, &mut c2, ldc) };
        assert_close(&format!("dsyrk {what}"), &c1, &c2, TOL);

        let (mut c1, mut c2) = (c0.clone(), c0);
        let info = shim::dsyr2k(ul, t, n, k, alpha, &a, lda, &b, ldb, beta, &mut c1, ldc);
        assert_eq!(info, 0);
        // SAFETY: the arrays span their dimensions and leading dimensions.
        unsafe { blas::dsyr2k(ul, t, n, k, alpha, &a, lda, &b, ldb, beta, &mut c2, ldc) };
        assert_close(&format!("dsyr2k {what}"), &c1, &c2, TOL);
    }
}

#[test]
fn blas_beta_zero_overwrites_nan_and_alpha_zero_only_scales() {
    let a = [1.0, 2.0, 3.0, 4.0];
    let mut c = [f64::NAN; 4];
    assert_eq!(
        shim::dgemm(b'N', b'T', 2, 2, 2, 1.0, &a, 2, &a, 2, 0.0, &mut c, 2),
        0
    );
    assert_eq!(c, [10.0, 14.0, 14.0, 20.0]);
    let mut y = [f64::NAN, 5.0];
    assert_eq!(
        shim::dgemv(b'N', 2, 2, 0.0, &a, 2, &[1.0, 1.0], 1, 0.0, &mut y, 1),
        0
    );
    assert_eq!(y, [0.0, 0.0]);
    let mut c = [1.0, 2.0, 3.0, 4.0];
    assert_eq!(shim::dsyrk(b'U', b'N', 2, 2, 0.0, &a, 2, 2.0, &mut c, 2), 0);
    assert_eq!(
        c,
        [2.0, 2.0, 6.0, 8.0],
        "upper triangle scaled, lower untouched"
    );
}

#[test]
fn dpotrf_and_dpotrs_match_openblas() {
    let mut r = rng(5);
    for case in 0..120 {
        let ul = UPLO[case % 2];
        let n = rand_dim(&mut r);
        let nrhs = r.random_range(1..6);
        let (lda, ldb) = (rand_ld(&mut r, n), rand_ld(&mut r, n));
        let a0 = spd_array(&mut r, n, lda);
        let b0 = rand_array(&mut r, n, nrhs, ldb);
        let (n, nrhs, lda, ldb) = (i(n), i(nrhs), i(lda), i(ldb));
        let what = format!("{} case {case}", ul as char);

        let (mut a1, mut a2) = (a0.clone(), a0.clone());
        let (mut info1, mut info2) = (-99, -99);
        shim::dpotrf(ul, n, &mut a1, lda, &mut info1);
        // SAFETY: `a2` spans `lda x n`.
        unsafe { lapack::dpotrf(ul, n, &mut a2, lda, &mut info2) };
        assert_eq!((info1, info2), (0, 0), "dpotrf {what}");
        assert_close(&format!("dpotrf {what}"), &a1, &a2, TOL);

        let (mut b1, mut b2) = (b0.clone(), b0.clone());
        shim::dpotrs(ul, n, nrhs, &a1, lda, &mut b1, ldb, &mut info1);
        // SAFETY: the arrays span their dimensions and leading dimensions.
        unsafe { lapack::dpotrs(ul, n, nrhs, &a2, lda, &mut b2, ldb, &mut info2) };
        assert_eq!((info1, info2), (0, 0), "dpotrs {what}");
        assert_close(&format!("dpotrs {what}"), &b1, &b2, TOL);
    }
}

#[test]
fn dpotrf_reports_the_first_non_positive_minor_like_openblas() {
    let mut r = rng(6);
    for case in 0..40 {
        let ul = UPLO[case % 2];
        let n = r.random_range(2..=30);
        let lda = rand_ld(&mut r, n);
        let mut a0 = spd_array(&mut r, n, lda);
        // make the leading minor of order p indefinite
        let p = r.random_range(1..=n);
        a0[(p - 1) + (p - 1) * lda] = -1e3;
        let (mut a1, mut a2) = (a0.clone(), a0);
        let (mut info1, mut info2) = (0, 0);
        shim::dpotrf(ul, i(n), &mut a1, i(lda), &mut info1);
        // SAFETY: `a2` spans `lda x n`.
        unsafe { lapack::dpotrf(ul, i(n), &mut a2, i(lda), &mut info2) };
        assert_eq!(info1, info2, "case {case}");
        assert_eq!(info1, i(p));
    }
}

/// Runs `body` on a thread with a large stack: OpenBLAS's threaded `dgetrf` (inside its
/// `dgesv`) keeps big buffers on the stack and overflows a test thread's default 2 MiB.
fn with_big_stack(body: fn()) {
    std::thread::Builder::new()
        .stack_size(64 << 20)
        .spawn(body)
        .expect("spawn")
        .join()
        .expect("test body");
}

#[test]
fn dgesv_matches_openblas() {
    with_big_stack(dgesv_cases);
}

fn dgesv_cases() {
    let mut r = rng(7);
    for case in 0..100 {
        let n = rand_dim(&mut r);
        let nrhs = r.random_range(1..6);
        let (lda, ldb) = (rand_ld(&mut r, n), rand_ld(&mut r, n));
        let a0 = rand_array(&mut r, n, n, lda);
        let b0 = rand_array(&mut r, n, nrhs, ldb);
        let (mut a1, mut a2, mut b1, mut b2) = (a0.clone(), a0, b0.clone(), b0);
        let (mut p1, mut p2) = (vec![0; n], vec![0; n]);
        let (mut info1, mut info2) = (-99, -99);
        let (n, nrhs, lda, ldb) = (i(n), i(nrhs), i(lda), i(ldb));
        shim::dgesv(n, nrhs, &mut a1, lda, &mut p1, &mut b1, ldb, &mut info1);
        // SAFETY: the arrays span their dimensions and leading dimensions.
        unsafe { lapack::dgesv(n, nrhs, &mut a2, lda, &mut p2, &mut b2, ldb, &mut info2) };
        assert_eq!((info1, info2), (0, 0), "case {case}");
        assert_eq!(p1, p2, "pivots, case {case}");
        assert_close(&format!("dgesv LU case {case}"), &a1, &a2, 1e-9);
        assert_close(&format!("dgesv X case {case}"), &b1, &b2, 1e-9);
    }
    // exactly singular: a zero column gives the same positive info
    let mut r = rng(8);
    for col in 0..5 {
        let n = 5;
        let mut a0 = rand_array(&mut r, n, n, n);
        a0[col * n..col * n + n].fill(0.0);
        let (mut a1, mut a2, mut b1, mut b2) = (a0.clone(), a0, vec![1.0; n], vec![1.0; n]);
        let (mut p1, mut p2) = (vec![0; n], vec![0; n]);
        let (mut info1, mut info2) = (0, 0);
        shim::dgesv(5, 1, &mut a1, 5, &mut p1, &mut b1, 5, &mut info1);
        // SAFETY: 5 x 5 matrix, 5 x 1 right-hand side, 5 pivots.
        unsafe { lapack::dgesv(5, 1, &mut a2, 5, &mut p2, &mut b2, 5, &mut info2) };
        assert_eq!(info1, info2);
        assert!(info1 > 0);
    }
}

/// `dsyevr` as Clarabel calls it: a workspace query, then the computation with the returned
/// sizes. Returns `(w, z, info)` (`z` with leading dimension `n`).
type Syevr = fn(
    u8,
    u8,
    u8,
    i32,
    &mut [f64],
    i32,
    &mut i32,
    &mut [f64],
    &mut [f64],
    i32,
    &mut [i32],
    &mut [f64],
    i32,
    &mut [i32],
    i32,
    &mut i32,
);

fn run_syevr(
    f: Syevr,
    jobz: u8,
    uplo: u8,
    n: usize,
    a: &[f64],
    lda: usize,
) -> (Vec<f64>, Vec<f64>, i32) {
    let mut a = a.to_vec();
    let (mut m, mut info) = (0, 0);
    let mut w = vec![0.0; n];
    let mut z = vec![0.0; if jobz == b'V' { n * n } else { 1 }];
    let mut isuppz = vec![0; 2 * n];
    let (mut work, mut iwork) = (vec![1.0], vec![1]);
    let (mut lwork, mut liwork) = (-1, -1);
    for pass in 0..2 {
        f(
            jobz,
            uplo,
            b'A',
            i(n),
            &mut a,
            i(lda),
            &mut m,
            &mut w,
            &mut z,
            i(n),
            &mut isuppz,
            &mut work,
            lwork,
            &mut iwork,
            liwork,
            &mut info,
        );
        if info != 0 {
            return (w, z, info);
        }
        if pass == 0 {
            lwork = work[0] as i32;
            liwork = iwork[0];
            work.resize(usize::try_from(lwork).expect("lwork"), 0.0);
            iwork.resize(usize::try_from(liwork).expect("liwork"), 0);
        }
    }
    assert_eq!(m, i(n));
    (w, z, info)
}

// Argument order of `Syevr` is (jobz, uplo, range, ...) to keep the call above short.
fn shim_syevr(
    jobz: u8,
    uplo: u8,
    range: u8,
    n: i32,
    a: &mut [f64],
    lda: i32,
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
    shim::dsyevr(
        jobz, range, uplo, n, a, lda, 0.0, 0.0, 0, 0, -1.0, m, w, z, ldz, isuppz, work, lwork,
        iwork, liwork, info,
    );
}

fn openblas_syevr(
    jobz: u8,
    uplo: u8,
    range: u8,
    n: i32,
    a: &mut [f64],
    lda: i32,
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
    // SAFETY: the arrays have the sizes LAPACK documents for these arguments.
    unsafe {
        lapack::dsyevr(
            jobz, range, uplo, n, a, lda, 0.0, 0.0, 0, 0, -1.0, m, w, z, ldz, isuppz, work, lwork,
            iwork, liwork, info,
        );
    }
}

#[test]
fn dsyevr_matches_openblas() {
    let mut r = rng(9);
    for case in 0..120 {
        let (ul, jobz) = (UPLO[case % 2], [b'N', b'V'][(case / 2) % 2]);
        let n = if case < 8 {
            case / 4 + 1
        } else {
            rand_dim(&mut r)
        };
        let lda = rand_ld(&mut r, n);
        let mut a = rand_array(&mut r, n, n, lda);
        if case % 5 == 0 {
            // repeated eigenvalues: a diagonal block of equal entries
            for c in 0..n {
                for row in 0..n {
                    a[row + c * lda] = if row == c {
                        0.5
                    } else if row < n / 2 && c < n / 2 {
                        0.0
                    } else {
                        a[row + c * lda] * 0.1
                    };
                }
            }
        }
        let what = format!("{} {} n={n} case {case}", jobz as char, ul as char);
        let (w1, z1, info1) = run_syevr(shim_syevr, jobz, ul, n, &a, lda);
        let (w2, _, info2) = run_syevr(openblas_syevr, jobz, ul, n, &a, lda);
        assert_eq!((info1, info2), (0, 0), "{what}");
        let full = sym_from(&a, n, lda, ul == b'U');
        let scale = max_abs(&full).max(1.0);
        assert!(w1.windows(2).all(|p| p[0] <= p[1]), "{what}: ascending");
        let dw = w1
            .iter()
            .zip(&w2)
            .map(|(p, q)| (p - q).abs())
            .fold(0.0, f64::max);
        assert!(dw <= TOL * scale, "{what}: eigenvalues differ by {dw:e}");
        if jobz == b'V' {
            for row in 0..n {
                for col in 0..n {
                    let rec: f64 = (0..n)
                        .map(|l| z1[row + l * n] * w1[l] * z1[col + l * n])
                        .sum();
                    let orth: f64 = (0..n).map(|l| z1[l + row * n] * z1[l + col * n]).sum();
                    let d = (rec - full[row][col]).abs();
                    assert!(
                        d <= TOL * scale,
                        "{what}: A - Z W Z' = {d:e} at ({row},{col})"
                    );
                    let e = (orth - if row == col { 1.0 } else { 0.0 }).abs();
                    assert!(e <= TOL, "{what}: Z'Z - I = {e:e} at ({row},{col})");
                }
            }
        }
    }
}

/// Economy SVD via `dgesdd` (`dd = true`) or `dgesvd` with Clarabel's query-then-compute
/// sequence; returns `(s, u, vt, info)` with `ldu = m`, `ldvt = min(m, n)`.
fn run_svd(
    use_shim: bool,
    dd: bool,
    m: usize,
    n: usize,
    a: &[f64],
    lda: usize,
) -> (Vec<f64>, Vec<f64>, Vec<f64>, i32) {
    let mn = m.min(n);
    let mut a = a.to_vec();
    let (mut s, mut u, mut vt) = (vec![0.0; mn], vec![0.0; m * mn], vec![0.0; mn * n]);
    let mut work = vec![1.0];
    let mut iwork = vec![0; 8 * mn];
    let (mut lwork, mut info) = (-1, 0);
    let (m, n, lda, ldu, ldvt) = (i(m), i(n), i(lda), i(m), i(mn));
    for pass in 0..2 {
        match (use_shim, dd) {
            (true, true) => shim::dgesdd(
                b'S', m, n, &mut a, lda, &mut s, &mut u, ldu, &mut vt, ldvt, &mut work, lwork,
                &mut iwork, &mut info,
            ),
            (true, false) => shim::dgesvd(
                b'S', b'S', m, n, &mut a, lda, &mut s, &mut u, ldu, &mut vt, ldvt, &mut work,
                lwork, &mut info,
            ),
            // SAFETY: the arrays have the sizes LAPACK documents for jobz = 'S'.
            (false, true) => unsafe {
                lapack::dgesdd(
                    b'S', m, n, &mut a, lda, &mut s, &mut u, ldu, &mut vt, ldvt, &mut work, lwork,
                    &mut iwork, &mut info,
                )
            },
            // SAFETY: the arrays have the sizes LAPACK documents for jobu = jobvt = 'S'.
            (false, false) => unsafe {
                lapack::dgesvd(
                    b'S', b'S', m, n, &mut a, lda, &mut s, &mut u, ldu, &mut vt, ldvt, &mut work,
                    lwork, &mut info,
                )
            },
        }
        if info != 0 {
            break;
        }
        if pass == 0 {
            lwork = work[0] as i32;
            work.resize(usize::try_from(lwork).expect("lwork"), 0.0);
        }
    }
    (s, u, vt, info)
}

#[test]
fn dgesdd_and_dgesvd_match_openblas() {
    let mut r = rng(10);
    for case in 0..120 {
        let dd = case % 2 == 0;
        let (m, n) = if case < 6 {
            (case / 2 + 1, case / 2 + 1)
        } else {
            (rand_dim(&mut r), rand_dim(&mut r))
        };
        let lda = rand_ld(&mut r, m);
        let mut a = rand_array(&mut r, m, n, lda);
        if case % 7 == 0 && n > 2 {
            // rank deficient: column 1 repeats column 0 (as in Clarabel's PSD completion)
            for row in 0..m {
                a[row + lda] = a[row];
            }
        }
        let mn = m.min(n);
        let what = format!(
            "{} {m}x{n} case {case}",
            if dd { "dgesdd" } else { "dgesvd" }
        );
        let (s1, u1, vt1, info1) = run_svd(true, dd, m, n, &a, lda);
        let (s2, _, _, info2) = run_svd(false, dd, m, n, &a, lda);
        assert_eq!((info1, info2), (0, 0), "{what}");
        assert!(
            s1.windows(2).all(|p| p[0] >= p[1]) && s1.iter().all(|v| *v >= 0.0),
            "{what}: order"
        );
        let scale = s2[0].max(1.0);
        let ds = s1
            .iter()
            .zip(&s2)
            .map(|(p, q)| (p - q).abs())
            .fold(0.0, f64::max);
        assert!(
            ds <= TOL * scale,
            "{what}: singular values differ by {ds:e}"
        );
        for row in 0..m {
            for col in 0..n {
                let rec: f64 = (0..mn)
                    .map(|l| u1[row + l * m] * s1[l] * vt1[l + col * mn])
                    .sum();
                let d = (rec - a[row + col * lda]).abs();
                assert!(
                    d <= TOL * scale,
                    "{what}: A - U S VT = {d:e} at ({row},{col})"
                );
            }
        }
        for p in 0..mn {
            for q in 0..mn {
                let uu: f64 = (0..m).map(|l| u1[l + p * m] * u1[l + q * m]).sum();
                let vv: f64 = (0..n).map(|l| vt1[p + l * mn] * vt1[q + l * mn]).sum();
                let id = if p == q { 1.0 } else { 0.0 };
                assert!(
                    (uu - id).abs() <= TOL && (vv - id).abs() <= TOL,
                    "{what}: orthogonality at ({p},{q})"
                );
            }
        }
    }
}

#[test]
fn workspace_queries_give_at_least_lapacks_documented_minimum() {
    for (m, n) in [(1, 1), (4, 4), (7, 3), (3, 9), (40, 40)] {
        let mn = m.min(n);
        let (mut work, mut info) = (vec![0.0], 0);
        shim::dgesdd(
            b'S',
            m,
            n,
            &mut [],
            m,
            &mut [],
            &mut [],
            m,
            &mut [],
            mn,
            &mut work,
            -1,
            &mut [],
            &mut info,
        );
        assert_eq!(info, 0);
        assert!(work[0] >= f64::from(4 * mn * mn + 7 * mn));
        shim::dgesvd(
            b'S',
            b'S',
            m,
            n,
            &mut [],
            m,
            &mut [],
            &mut [],
            m,
            &mut [],
            mn,
            &mut work,
            -1,
            &mut info,
        );
        assert_eq!(info, 0);
        assert!(work[0] >= f64::from((3 * mn + m.max(n)).max(5 * mn)));
        let (mut iwork, mut mm) = (vec![0], 0);
        shim::dsyevr(
            b'V',
            b'A',
            b'U',
            n,
            &mut [],
            n,
            0.0,
            0.0,
            0,
            0,
            -1.0,
            &mut mm,
            &mut [],
            &mut [],
            n,
            &mut [],
            &mut work,
            -1,
            &mut iwork,
            -1,
            &mut info,
        );
        assert_eq!(info, 0);
        assert_eq!((work[0], iwork[0]), (f64::from(26 * n), 10 * n));
        // too small a workspace is refused as LAPACK does
        shim::dsyevr(
            b'V',
            b'A',
            b'U',
            n,
            &mut [],
            n,
            0.0,
            0.0,
            0,
            0,
            -1.0,
            &mut mm,
            &mut [],
            &mut [],
            n,
            &mut [],
            &mut work,
            26 * n - 1,
            &mut iwork,
            10 * n,
            &mut info,
        );
        assert_eq!(info, -18);
    }
}

#[test]
fn bad_arguments_give_minus_their_position_and_never_panic() {
    let a = vec![1.0; 16];
    let mut c = vec![0.0; 16];
    assert_eq!(
        shim::dgemm(b'X', b'N', 2, 2, 2, 1.0, &a, 2, &a, 2, 0.0, &mut c, 2),
        -1
    );
    assert_eq!(
        shim::dgemm(b'N', b'?', 2, 2, 2, 1.0, &a, 2, &a, 2, 0.0, &mut c, 2),
        -2
    );
    assert_eq!(
        shim::dgemm(b'N', b'N', -1, 2, 2, 1.0, &a, 2, &a, 2, 0.0, &mut c, 2),
        -3
    );
    assert_eq!(
        shim::dgemm(b'N', b'N', 3, 2, 2, 1.0, &a, 2, &a, 2, 0.0, &mut c, 3),
        -8
    );
    assert_eq!(
        shim::dgemm(b'N', b'T', 2, 3, 2, 1.0, &a, 2, &a, 2, 0.0, &mut c, 2),
        -10
    );
    assert_eq!(
        shim::dgemm(b'N', b'N', 2, 2, 2, 1.0, &a, 2, &a, 2, 0.0, &mut c, 1),
        -13
    );
    assert_eq!(
        shim::dgemm(b'N', b'N', 4, 4, 4, 1.0, &a[..15], 4, &a, 4, 0.0, &mut c, 4),
        -7
    );
    assert_eq!(
        shim::dgemv(b'N', 2, 2, 1.0, &a, 2, &a, 0, 0.0, &mut c, 1),
        -8
    );
    assert_eq!(
        shim::dgemv(b'T', 2, 2, 1.0, &a, 2, &a, 1, 0.0, &mut c, 0),
        -11
    );
    assert_eq!(
        shim::dgemv(b'N', 4, 4, 1.0, &a, 4, &a, 6, 0.0, &mut c, 1),
        -7
    );
    assert_eq!(shim::dsymv(b'X', 2, 1.0, &a, 2, &a, 1, 0.0, &mut c, 1), -1);
    assert_eq!(shim::dsymv(b'U', 3, 1.0, &a, 2, &a, 1, 0.0, &mut c, 1), -5);
    assert_eq!(
        shim::dsyrk(b'U', b'X', 2, 2, 1.0, &a, 2, 0.0, &mut c, 2),
        -2
    );
    assert_eq!(
        shim::dsyrk(b'L', b'N', 2, 2, 1.0, &a, 2, 0.0, &mut c, 1),
        -10
    );
    assert_eq!(
        shim::dsyr2k(b'U', b'N', 2, 2, 1.0, &a, 2, &a, 1, 0.0, &mut c, 2),
        -9
    );
    assert_eq!(
        shim::dsyr2k(b'U', b'N', 2, 2, 1.0, &a, 2, &a, 2, 0.0, &mut c, 1),
        -12
    );
    let mut info = 0;
    let mut a2 = a.clone();
    shim::dpotrf(b'Q', 2, &mut a2, 2, &mut info);
    assert_eq!(info, -1);
    shim::dpotrf(b'U', 5, &mut a2, 5, &mut info);
    assert_eq!(info, -3, "16 elements do not hold 5 x 5");
    shim::dpotrs(b'L', 2, -1, &a, 2, &mut c, 2, &mut info);
    assert_eq!(info, -3);
    shim::dpotrs(b'L', 2, 1, &a, 2, &mut c, 1, &mut info);
    assert_eq!(info, -7);
    shim::dgesv(2, 1, &mut a2, 1, &mut [0; 2], &mut c, 2, &mut info);
    assert_eq!(info, -4);
    shim::dgesv(2, 1, &mut a2, 2, &mut [0; 1], &mut c, 2, &mut info);
    assert_eq!(info, -5);
    let (mut m, mut w, mut z) = (0, vec![0.0; 4], vec![0.0; 16]);
    let (mut isuppz, mut work, mut iwork) = (vec![0; 8], vec![0.0; 104], vec![0; 40]);
    for (jobz, range, uplo, want) in [
        (b'X', b'A', b'U', -1),
        (b'V', b'I', b'U', -2),
        (b'V', b'V', b'U', -2),
        (b'N', b'A', b'Z', -3),
    ] {
        shim::dsyevr(
            jobz,
            range,
            uplo,
            4,
            &mut a2,
            4,
            0.0,
            1.0,
            1,
            2,
            -1.0,
            &mut m,
            &mut w,
            &mut z,
            4,
            &mut isuppz,
            &mut work,
            104,
            &mut iwork,
            40,
            &mut info,
        );
        assert_eq!(info, want);
    }
    shim::dsyevr(
        b'V',
        b'A',
        b'U',
        4,
        &mut a2,
        4,
        0.0,
        0.0,
        0,
        0,
        -1.0,
        &mut m,
        &mut w,
        &mut z,
        3,
        &mut isuppz,
        &mut work,
        104,
        &mut iwork,
        40,
        &mut info,
    );
    assert_eq!(info, -15);
    shim::dsyevr(
        b'V',
        b'A',
        b'U',
        4,
        &mut a2,
        4,
        0.0,
        0.0,
        0,
        0,
        -1.0,
        &mut m,
        &mut w[..3],
        &mut z,
        4,
        &mut isuppz,
        &mut work,
        104,
        &mut iwork,
        40,
        &mut info,
    );
    assert_eq!(info, -13);
    let (mut s, mut u, mut vt) = (vec![0.0; 4], vec![0.0; 16], vec![0.0; 16]);
    for jobz in [b'A', b'O', b'N', b'x'] {
        shim::dgesdd(
            jobz,
            4,
            4,
            &mut a2,
            4,
            &mut s,
            &mut u,
            4,
            &mut vt,
            4,
            &mut work,
            104,
            &mut [0; 32],
            &mut info,
        );
        assert_eq!(info, -1);
    }
    shim::dgesdd(
        b'S',
        4,
        4,
        &mut a2,
        4,
        &mut s,
        &mut u,
        4,
        &mut vt,
        4,
        &mut work,
        10,
        &mut [0; 32],
        &mut info,
    );
    assert_eq!(info, -12);
    shim::dgesvd(
        b'S', b'A', 4, 4, &mut a2, 4, &mut s, &mut u, 4, &mut vt, 4, &mut work, 104, &mut info,
    );
    assert_eq!(info, -2);
    shim::dgesvd(
        b'S', b'S', 4, 4, &mut a2, 4, &mut s, &mut u, 3, &mut vt, 4, &mut work, 104, &mut info,
    );
    assert_eq!(info, -9);
    // NaN input: the eigen solver returns NaNs (no hang, no panic); the SVD reports -4
    let mut nan = vec![1.0; 16];
    nan[5] = f64::NAN;
    shim::dsyevr(
        b'V',
        b'A',
        b'U',
        4,
        &mut nan,
        4,
        0.0,
        0.0,
        0,
        0,
        -1.0,
        &mut m,
        &mut w,
        &mut z,
        4,
        &mut isuppz,
        &mut work,
        104,
        &mut iwork,
        40,
        &mut info,
    );
    assert_eq!(info, 0);
    assert!(w.iter().all(|v| v.is_nan()));
    shim::dgesdd(
        b'S',
        4,
        4,
        &mut nan,
        4,
        &mut s,
        &mut u,
        4,
        &mut vt,
        4,
        &mut work,
        104,
        &mut [0; 32],
        &mut info,
    );
    assert_eq!(info, -4);
}

/// The `n x n` tridiagonal matrix with 2 on the diagonal and -1 beside it; its smallest
/// eigenvalue is `2 - 2 cos(pi / (n + 1))`.
fn tridiagonal(n: usize) -> Vec<Vec<f64>> {
    (0..n)
        .map(|r| {
            (0..n)
                .map(|c| {
                    if r == c {
                        2.0
                    } else if r.abs_diff(c) == 1 {
                        -1.0
                    } else {
                        0.0
                    }
                })
                .collect()
        })
        .collect()
}

/// Position of `(r, c)`, `r <= c`, in Clarabel's PSD-triangle vector (upper triangle by
/// columns).
fn tri_index(r: usize, c: usize) -> usize {
    c * (c + 1) / 2 + r
}

fn solve(
    p: &CscMatrix<f64>,
    q: &[f64],
    a: &CscMatrix<f64>,
    b: &[f64],
    cones: &[SupportedConeT<f64>],
) -> f64 {
    let settings = DefaultSettings {
        verbose: false,
        ..DefaultSettings::default()
    };
    let mut solver = DefaultSolver::new(p, q, a, b, cones, settings).expect("valid problem");
    solver.solve();
    assert_eq!(solver.solution.status, SolverStatus::Solved);
    solver.solution.obj_val
}

/// min <C, X> s.t. trace X = 1, X PSD (a dense n x n PSD cone): the optimum is lambda_min(C).
fn min_eig_primal(n: usize) -> f64 {
    let cm = tridiagonal(n);
    let nv = n * (n + 1) / 2;
    let mut q = vec![0.0; nv];
    let mut rows = vec![vec![0.0; nv]; nv + 1];
    for c in 0..n {
        for r in 0..=c {
            q[tri_index(r, c)] = if r == c {
                cm[r][c]
            } else {
                2f64.sqrt() * cm[r][c]
            };
        }
        rows[nv][tri_index(c, c)] = 1.0;
    }
    for (k, row) in rows.iter_mut().enumerate().take(nv) {
        row[k] = -1.0;
    }
    let mut b = vec![0.0; nv];
    b.push(1.0);
    let cones = [
        SupportedConeT::PSDTriangleConeT(n),
        SupportedConeT::ZeroConeT(1),
    ];
    solve(
        &CscMatrix::zeros((nv, nv)),
        &q,
        &CscMatrix::from(&rows),
        &b,
        &cones,
    )
}

/// max y s.t. C - y I PSD (a tridiagonal sparsity pattern, which Clarabel's chordal
/// decomposition splits): the optimum is lambda_min(C).
fn min_eig_dual(n: usize) -> f64 {
    let cm = tridiagonal(n);
    let nv = n * (n + 1) / 2;
    let mut rows = vec![vec![0.0; 1]; nv];
    let mut b = vec![0.0; nv];
    for c in 0..n {
        for r in 0..=c {
            b[tri_index(r, c)] = if r == c {
                cm[r][c]
            } else {
                2f64.sqrt() * cm[r][c]
            };
        }
        rows[tri_index(c, c)][0] = 1.0;
    }
    let cones = [SupportedConeT::PSDTriangleConeT(n)];
    -solve(
        &CscMatrix::zeros((1, 1)),
        &[-1.0],
        &CscMatrix::from(&rows),
        &b,
        &cones,
    )
}

#[test]
fn clarabel_sdp_reaches_the_known_optimum_natively() {
    let exact = |n: usize| 2.0 - 2.0 * (std::f64::consts::PI / (n as f64 + 1.0)).cos();
    for (name, n, value) in [
        ("primal6", 6, min_eig_primal(6)),
        ("primal12", 12, min_eig_primal(12)),
        ("dual8", 8, min_eig_dual(8)),
        ("dual30", 30, min_eig_dual(30)),
    ] {
        println!("{name}: {value:.15} (exact {:.15})", exact(n));
        assert!(
            (value - exact(n)).abs() < 1e-6,
            "{name}: {value} vs {}",
            exact(n)
        );
    }
}
