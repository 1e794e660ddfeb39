//! The dense kernels shared by the runtime (`sim::constraints::dense`) and the default
//! [`crate::Dynamics::forward_dynamics`]: in place, on preallocated buffers, no allocation.
//!
//! Matrices are column-major slices (`a[i + j * n]`) of a given order n; a symmetric matrix
//! stored row-major is the same slice. The inner loops run over contiguous column segments
//! (axpy and dot forms), which the compiler vectorises and checks once per segment.

/// `y -= alpha x` over equal-length segments.
#[inline]
pub fn axpy_neg(y: &mut [f64], alpha: f64, x: &[f64]) {
    for (yi, xi) in y.iter_mut().zip(x) {
        *yi -= alpha * xi;
    }
}

/// `x . y` over equal-length segments.
#[inline]
pub fn dot(x: &[f64], y: &[f64]) -> f64 {
    x.iter().zip(y).map(|(a, b)| a * b).sum()
}

/// Two distinct columns of a column-major matrix of order `rows`: (column `j` mutable, column
/// `k` shared), `k < j`.
#[inline]
pub fn columns(a: &mut [f64], rows: usize, j: usize, k: usize) -> (&mut [f64], &[f64]) {
    let (head, tail) = a.split_at_mut(j * rows);
    (&mut tail[..rows], &head[k * rows..(k + 1) * rows])
}

/// Cholesky factorisation of the n x n matrix `a` in place, reading and writing only the lower
/// triangle (L); the strict upper triangle is neither read nor changed. Returns `Err(k)` at the
/// first non-positive (or non-finite) pivot.
pub fn cholesky(a: &mut [f64], n: usize) -> Result<(), usize> {
    for j in 0..n {
        let d = a[j * n + j];
        if d <= 0.0 || !d.is_finite() {
            return Err(j);
        }
        let d = d.sqrt();
        a[j * n + j] = d;
        for v in &mut a[j * n + j + 1..(j + 1) * n] {
            *v /= d;
        }
        // right-looking update of the trailing lower triangle, one column at a time
        for c in j + 1..n {
            let (cc, cj) = columns(a, n, c, j);
            let l = cj[c];
            if l != 0.0 {
                axpy_neg(&mut cc[c..], l, &cj[c..]);
            }
        }
    }
    Ok(())
}

/// Solve `A x = b` in place with the factor of [`cholesky`].
pub fn cholesky_solve(l: &[f64], n: usize, b: &mut [f64]) {
    let b = &mut b[..n];
    for j in 0..n {
        b[j] /= l[j * n + j];
        let bj = b[j];
        axpy_neg(&mut b[j + 1..], bj, &l[j * n + j + 1..(j + 1) * n]);
    }
    for i in (0..n).rev() {
        let s = b[i] - dot(&l[i * n + i + 1..(i + 1) * n], &b[i + 1..]);
        b[i] = s / l[i * n + i];
    }
}
