//! Small dense kernels that work in place on preallocated buffers (nalgebra's decompositions
//! consume or clone their input, which would allocate in the per-step path).
//!
//! Matrices are nalgebra `DMatrix` (column-major); every routine touches only the leading
//! `n x n` block given by the matrix's own size.

use nalgebra::DMatrix;

/// LU factorisation with partial (row) pivoting, in place: `P A = L U`, unit-diagonal L below the
/// diagonal, U on and above. `piv[k]` is the row swapped with row k at step k.
/// Returns `Err(k)` at the first exactly zero pivot.
pub fn lu_factor(a: &mut DMatrix<f64>, piv: &mut [usize]) -> Result<(), usize> {
    let n = a.nrows();
    debug_assert_eq!(a.ncols(), n);
    for k in 0..n {
        let mut p = k;
        let mut best = a[(k, k)].abs();
        for i in k + 1..n {
            let v = a[(i, k)].abs();
            if v > best {
                best = v;
                p = i;
            }
        }
        piv[k] = p;
        if best == 0.0 || !best.is_finite() {
            return Err(k);
        }
        if p != k {
            a.swap_rows(k, p);
        }
        let d = a[(k, k)];
        for i in k + 1..n {
            a[(i, k)] /= d;
        }
        for j in k + 1..n {
            let akj = a[(k, j)];
            if akj != 0.0 {
                for i in k + 1..n {
                    let l = a[(i, k)];
                    a[(i, j)] -= l * akj;
                }
            }
        }
    }
    Ok(())
}

/// Solve `A x = b` in place with the factors of [`lu_factor`].
pub fn lu_solve(lu: &DMatrix<f64>, piv: &[usize], b: &mut [f64]) {
    let n = lu.nrows();
    for k in 0..n {
        b.swap(k, piv[k]);
    }
    for j in 0..n {
        let bj = b[j];
        if bj != 0.0 {
            for i in j + 1..n {
                b[i] -= lu[(i, j)] * bj;
            }
        }
    }
    for j in (0..n).rev() {
        b[j] /= lu[(j, j)];
        let bj = b[j];
        for i in 0..j {
            b[i] -= lu[(i, j)] * bj;
        }
    }
}

/// Solve `A^T x = b` in place with the factors of [`lu_factor`].
pub fn lu_solve_transpose(lu: &DMatrix<f64>, piv: &[usize], b: &mut [f64]) {
    let n = lu.nrows();
    // A^T = U^T L^T P: solve U^T w = b, then L^T z = w, then x = P^T z.
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= lu[(k, i)] * b[k];
        }
        b[i] = s / lu[(i, i)];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s -= lu[(k, i)] * b[k];
        }
        b[i] = s;
    }
    for k in (0..n).rev() {
        b.swap(k, piv[k]);
    }
}

/// 1-norm of a matrix of any shape (largest column sum of absolute values).
pub fn norm1(a: &DMatrix<f64>) -> f64 {
    a.column_iter()
        .map(|c| c.iter().map(|v| v.abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// Estimate of `||A^-1||_1` from the LU factors: Hager's method as refined by Higham
/// (Higham 2002, Algorithm 15.4 without the parallel restarts), at most 5 iterations and two
/// solves each. `x` and `y` are scratch vectors of length n.
pub fn inverse_norm1_estimate(
    lu: &DMatrix<f64>,
    piv: &[usize],
    x: &mut [f64],
    y: &mut [f64],
) -> f64 {
    let n = lu.nrows();
    if n == 0 {
        return 0.0;
    }
    let nf = n as f64;
    x.iter_mut().for_each(|v| *v = 1.0 / nf);
    let mut est = 0.0;
    let mut last_j = usize::MAX;
    for iter in 0..5 {
        y.copy_from_slice(x);
        lu_solve(lu, piv, y);
        // the estimate is a lower bound of the norm: keep the largest seen
        est = y.iter().map(|v| v.abs()).sum::<f64>().max(est);
        for (xi, yi) in x.iter_mut().zip(y.iter()) {
            *xi = if *yi >= 0.0 { 1.0 } else { -1.0 };
        }
        lu_solve_transpose(lu, piv, x);
        let (mut j, mut zmax) = (0, 0.0);
        for (i, v) in x.iter().enumerate() {
            if v.abs() > zmax {
                zmax = v.abs();
                j = i;
            }
        }
        // z^T x_prev with x_prev = e_last (or the uniform start): stop when no further ascent.
        let ztx = if iter == 0 {
            x.iter().sum::<f64>() / nf
        } else {
            x[last_j]
        };
        if iter > 0 && (zmax <= ztx || j == last_j) {
            break;
        }
        last_j = j;
        x.iter_mut().for_each(|v| *v = 0.0);
        x[j] = 1.0;
    }
    // Higham's extra test vector guards against the estimator's known bad cases.
    for (i, v) in x.iter_mut().enumerate() {
        let s = if i % 2 == 0 { 1.0 } else { -1.0 };
        *v = s * (1.0 + i as f64 / (nf - 1.0).max(1.0));
    }
    lu_solve(lu, piv, x);
    let alt = 2.0 * x.iter().map(|v| v.abs()).sum::<f64>() / (3.0 * nf);
    est.max(alt)
}

/// Cholesky factorisation in place (lower triangle holds L, upper triangle is left untouched).
/// Returns `Err(k)` at the first non-positive pivot.
pub fn cholesky(a: &mut DMatrix<f64>) -> Result<(), usize> {
    let n = a.nrows();
    for j in 0..n {
        let mut d = a[(j, j)];
        for k in 0..j {
            d -= a[(j, k)] * a[(j, k)];
        }
        if d <= 0.0 || !d.is_finite() {
            return Err(j);
        }
        let d = d.sqrt();
        a[(j, j)] = d;
        for i in j + 1..n {
            let mut s = a[(i, j)];
            for k in 0..j {
                s -= a[(i, k)] * a[(j, k)];
            }
            a[(i, j)] = s / d;
        }
    }
    Ok(())
}

/// Solve `A x = b` in place with the factor of [`cholesky`].
pub fn cholesky_solve(l: &DMatrix<f64>, b: &mut [f64]) {
    let n = l.nrows();
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= l[(i, k)] * b[k];
        }
        b[i] = s / l[(i, i)];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s -= l[(k, i)] * b[k];
        }
        b[i] = s / l[(i, i)];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn test_matrix() -> DMatrix<f64> {
        DMatrix::from_row_slice(
            4,
            4,
            &[
                2.0, 1.0, 0.5, 0.0, //
                0.3, -4.0, 1.0, 2.0, //
                1.0, 0.0, 3.0, -1.0, //
                0.0, 2.5, -1.0, 1.5,
            ],
        )
    }

    #[test]
    fn lu_solves_and_transposed_solves() {
        let a = test_matrix();
        let mut lu = a.clone();
        let mut piv = [0; 4];
        lu_factor(&mut lu, &mut piv).unwrap();
        let x = [1.0, -2.0, 0.5, 3.0];
        let b = &a * nalgebra::DVector::from_row_slice(&x);
        let mut s = b.as_slice().to_vec();
        lu_solve(&lu, &piv, &mut s);
        let bt = a.transpose() * nalgebra::DVector::from_row_slice(&x);
        let mut st = bt.as_slice().to_vec();
        lu_solve_transpose(&lu, &piv, &mut st);
        for i in 0..4 {
            assert!((s[i] - x[i]).abs() < 1e-13);
            assert!((st[i] - x[i]).abs() < 1e-13);
        }
    }

    #[test]
    fn condition_estimate_matches_exact_1norm_condition() {
        let a = test_matrix();
        let inv = a.clone().try_inverse().unwrap();
        let exact = norm1(&a) * norm1(&inv);
        let mut lu = a.clone();
        let mut piv = [0; 4];
        lu_factor(&mut lu, &mut piv).unwrap();
        let (mut x, mut y) = ([0.0; 4], [0.0; 4]);
        let est = norm1(&a) * inverse_norm1_estimate(&lu, &piv, &mut x, &mut y);
        // The estimator is a lower bound, exact on small well-behaved matrices.
        assert!(
            (est - exact).abs() <= 1e-12 * exact,
            "est {est} exact {exact}"
        );
    }

    #[test]
    fn cholesky_solves_spd() {
        let a = test_matrix();
        let spd = a.transpose() * &a + DMatrix::identity(4, 4);
        let mut l = spd.clone();
        cholesky(&mut l).unwrap();
        let x = [0.1, 0.2, -0.3, 0.4];
        let b = &spd * nalgebra::DVector::from_row_slice(&x);
        let mut s = b.as_slice().to_vec();
        cholesky_solve(&l, &mut s);
        for i in 0..4 {
            assert!((s[i] - x[i]).abs() < 1e-13);
        }
    }
}
