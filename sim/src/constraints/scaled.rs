//! The Jacobian of the active constraint rows in units-free form, and the factors of its
//! dependent block Phi_u.
//!
//! Rows mix metres, radians and lever arms, and a runtime row may be written along a direction
//! of any length. Every measure of conditioning and every rank decision is therefore taken on
//! `A = D_r Phi_q D_c` with `D_r = diag(1 / max_j |Phi_q,ij c_j|)` and `D_c = diag(c)`, where c are the coordinates' characteristic scales (1 unless set: the change of each
//! coordinate, in its own units, that counts as one unit of motion; see
//! `Reducer::set_coordinate_scales`). Row equilibration makes every row's largest entry
//! 1, so the result does not depend on the units or the length of a row. The columns are scaled
//! by fixed lengths, not equilibrated from the data: a coordinate that barely moves a row (a yaw
//! angle in a tread-gap row at straight running) would be blown up to an entry of 1 by column
//! equilibration and become an attractive, and terrible, dependent coordinate.
//!
//! With `A_u = D_r Phi_u D_cu`: `Phi_u x = b` is `x = D_cu A_u^-1 D_r b`, and `Phi_u^T x = b` is
//! `x = D_r A_u^-T D_cu b`.

use super::dense;
use nalgebra::DMatrix;

/// The scaled Jacobian of the active rows (buffers sized for all rows).
pub(crate) struct ScaledJacobian {
    /// Active rows and coordinates.
    pub(crate) m: usize,
    pub(crate) n: usize,
    /// Active rows as indices into the full constraint stack, ascending.
    pub(crate) rows: Vec<usize>,
    /// `m x n` column-major.
    pub(crate) a: Vec<f64>,
    /// D_r, one per active row.
    pub(crate) row_scale: Vec<f64>,
    /// D_c, one per coordinate.
    pub(crate) col_scale: Vec<f64>,
    /// `||A||_1`.
    pub(crate) norm1: f64,
}

impl ScaledJacobian {
    /// Every row of `m_all` active, unit coordinate lengths.
    pub(crate) fn new(m_all: usize, n: usize) -> Self {
        ScaledJacobian {
            m: m_all,
            n,
            rows: (0..m_all).collect(),
            a: vec![0.0; m_all * n],
            row_scale: vec![1.0; m_all],
            col_scale: vec![1.0; n],
            norm1: 0.0,
        }
    }

    /// Keep the rows with `active[i]` (length: all rows). Allocates nothing.
    pub(crate) fn set_active(&mut self, active: &[bool]) {
        self.rows.clear();
        self.rows.extend((0..active.len()).filter(|&i| active[i]));
        self.m = self.rows.len();
    }

    /// Scale the active rows of `phi_q` (all rows x n) into `a`. Both passes run down
    /// `phi_q`'s columns (it is column-major), a row's largest scaled entry accumulated in its
    /// scale's slot.
    pub(crate) fn load(&mut self, phi_q: &DMatrix<f64>) {
        let (m, n) = (self.m, self.n);
        if m == 0 {
            self.norm1 = 0.0;
            return;
        }
        let columns = phi_q.as_slice().chunks_exact(phi_q.nrows());
        let row_scale = &mut self.row_scale[..m];
        row_scale.fill(0.0);
        for (col, &s) in columns.clone().zip(&self.col_scale[..n]) {
            for (big, &r) in row_scale.iter_mut().zip(&self.rows) {
                *big = big.max((col[r] * s).abs());
            }
        }
        for big in row_scale.iter_mut() {
            // a zero row stays zero (and is reported as rank deficient by the chooser)
            *big = if *big > 0.0 && big.is_finite() {
                1.0 / *big
            } else {
                1.0
            };
        }
        for ((col, &s), a) in columns
            .zip(&self.col_scale[..n])
            .zip(self.a.chunks_exact_mut(m))
        {
            for ((a, &r), &rs) in a.iter_mut().zip(&self.rows).zip(&*row_scale) {
                *a = rs * col[r] * s;
            }
        }
        self.norm1 = dense::norm1(&self.a, m, n);
    }
}

/// LU factors of `A_u` (the dependent columns of the scaled Jacobian) and its conditioning
/// measure `kappa = ||A||_1 est ||A_u^-1||_1`.
pub(crate) struct FactoredPhiU {
    m: usize,
    lu: Vec<f64>,
    piv: Vec<usize>,
    x: Vec<f64>,
    y: Vec<f64>,
    pub(crate) condition: f64,
    /// The A_u of the last estimate of `||A_u^-1||_1` (column-major), its order, and the
    /// estimate: nearby factorisations bound theirs from it (see [`FactoredPhiU::factor`]).
    reference: Vec<f64>,
    reference_order: Option<usize>,
    reference_inverse_norm: f64,
}

/// A factorisation whose A_u is within this fraction of `1 / ||A_u0^-1||` of the last estimated
/// one, A_u0, takes the perturbation bound `||A_u^-1|| <= ||A_u0^-1|| / (1 - ||A_u0^-1|| ||E||)`,
/// E = A_u - A_u0, instead of an estimate of its own: at most 11 % above the reference's, where
/// the partition's rules act on factors of 10 and more. The estimate costs more than the LU
/// factorisation itself, and consecutive evaluations move A_u by 1e-6 or less.
const CONDITION_REUSE: f64 = 0.1;

impl FactoredPhiU {
    pub(crate) fn new(m_all: usize) -> Self {
        FactoredPhiU {
            m: 0,
            lu: vec![0.0; m_all * m_all],
            piv: vec![0; m_all],
            x: vec![0.0; m_all],
            y: vec![0.0; m_all],
            condition: f64::INFINITY,
            reference: vec![0.0; m_all * m_all],
            reference_order: None,
            reference_inverse_norm: f64::INFINITY,
        }
    }

    /// Factor the columns `dependent` of `jac`; returns kappa (infinite at an exactly zero
    /// pivot).
    ///
    /// The norm is that of the whole A, not of A_u: cond(A_u) alone is blind to an A_u that
    /// shrinks against A_v (a 1 x 1 A_u always has condition 1), while what matters is the size
    /// of `Phi_u^-1 Phi_v` and of the Newton steps. The estimator gives a lower bound of
    /// `||A_u^-1||_1`, so kappa is an estimate of cond_1, not a bound.
    ///
    /// Near the A_u of the last estimate the bound of [`CONDITION_REUSE`] takes its place.
    pub(crate) fn factor(&mut self, jac: &ScaledJacobian, dependent: &[usize]) -> f64 {
        let m = jac.m;
        self.m = m;
        // ||A_u - A_u0||_1, the largest column sum (the bound holds for any two matrices of one
        // order; other rows or columns than the reference's are simply far from it)
        let same_order = self.reference_order == Some(m);
        let mut change = 0.0f64;
        for (c, &j) in dependent.iter().enumerate() {
            let column = &jac.a[j * m..(j + 1) * m];
            if same_order {
                let reference = &self.reference[c * m..(c + 1) * m];
                let sum: f64 = column
                    .iter()
                    .zip(reference)
                    .map(|(a, b)| (a - b).abs())
                    .sum();
                change = change.max(sum);
            }
            self.lu[c * m..(c + 1) * m].copy_from_slice(column);
        }
        let lu = &mut self.lu[..m * m];
        self.condition = if dense::lu_factor(lu, m, &mut self.piv).is_err() {
            f64::INFINITY
        } else {
            let inv0 = self.reference_inverse_norm;
            let inv = if same_order && inv0 * change <= CONDITION_REUSE {
                inv0 / (1.0 - inv0 * change)
            } else {
                let inv = dense::inverse_norm1_estimate(lu, m, &self.piv, &mut self.x, &mut self.y);
                self.remember(jac, dependent, inv);
                inv
            };
            let c = jac.norm1 * inv;
            if c.is_finite() { c } else { f64::INFINITY }
        };
        self.condition
    }

    /// A_u and its estimated `||A_u^-1||_1` as the reference of the next factorisations.
    fn remember(&mut self, jac: &ScaledJacobian, dependent: &[usize], inverse_norm: f64) {
        let m = jac.m;
        for (c, &j) in dependent.iter().enumerate() {
            self.reference[c * m..(c + 1) * m].copy_from_slice(&jac.a[j * m..(j + 1) * m]);
        }
        self.reference_order = Some(m);
        self.reference_inverse_norm = inverse_norm;
    }

    /// `Phi_u x = b` in place: `b` in active-row order (constraint units), `x` in the order of
    /// `dependent` (coordinate units).
    pub(crate) fn solve(&self, jac: &ScaledJacobian, dependent: &[usize], b: &mut [f64]) {
        let m = self.m;
        for (v, s) in b[..m].iter_mut().zip(&jac.row_scale) {
            *v *= s;
        }
        dense::lu_solve(&self.lu[..m * m], m, &self.piv, b);
        for (v, &j) in b[..m].iter_mut().zip(dependent) {
            *v *= jac.col_scale[j];
        }
    }

    /// `Phi_u^T x = b` in place: `b` in the order of `dependent`, `x` in active-row order.
    pub(crate) fn solve_transpose(&self, jac: &ScaledJacobian, dependent: &[usize], b: &mut [f64]) {
        let m = self.m;
        for (v, &j) in b[..m].iter_mut().zip(dependent) {
            *v *= jac.col_scale[j];
        }
        dense::lu_solve_transpose(&self.lu[..m * m], m, &self.piv, b);
        for (v, s) in b[..m].iter_mut().zip(&jac.row_scale) {
            *v *= s;
        }
    }

    /// Cold path: the active rows (as stack rows) in a near linear dependency, from a near left
    /// null vector of A_u (two steps of inverse iteration on A_u^T). All rows when the factors
    /// are unusable.
    pub(crate) fn dependent_rows(&self, jac: &ScaledJacobian) -> Vec<usize> {
        let m = self.m;
        if !self.condition.is_finite() {
            return jac.rows.clone();
        }
        let mut w: Vec<f64> = (0..m).map(|i| 1.0 + 0.1 * i as f64).collect();
        for _ in 0..2 {
            dense::lu_solve_transpose(&self.lu[..m * m], m, &self.piv, &mut w);
            let s = w.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            w.iter_mut().for_each(|v| *v /= s);
        }
        (0..m)
            .filter(|&i| w[i].abs() > 1e-6)
            .map(|i| jac.rows[i])
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 3 x 3 scaled Jacobian with every column dependent.
    fn jacobian(a: [f64; 9]) -> ScaledJacobian {
        let mut jac = ScaledJacobian::new(3, 3);
        jac.a.copy_from_slice(&a);
        jac.norm1 = dense::norm1(&jac.a, 3, 3);
        jac
    }

    fn fresh_condition(jac: &ScaledJacobian) -> f64 {
        FactoredPhiU::new(3).factor(jac, &[0, 1, 2])
    }

    #[test]
    fn a_nearby_factorisation_bounds_its_condition_from_the_last_estimate() {
        let a = [1.0, 0.2, -0.3, 0.1, 0.8, 0.4, -0.5, 0.3, 0.6];
        let mut phi_u = FactoredPhiU::new(3);
        let reference = phi_u.factor(&jacobian(a), &[0, 1, 2]);
        assert_eq!(reference, fresh_condition(&jacobian(a)));

        let mut nearby = a;
        nearby[4] += 1e-7;
        let near = jacobian(nearby);
        let bounded = phi_u.factor(&near, &[0, 1, 2]);
        let estimated = fresh_condition(&near);
        // the bound, not an estimate: ||A|| ||A_u0^-1|| / (1 - ||A_u0^-1|| ||E||), E one entry
        let inverse0 = reference / jacobian(a).norm1;
        let change = (nearby[4] - a[4]).abs();
        let bound = near.norm1 * inverse0 / (1.0 - inverse0 * change);
        assert!(
            (bounded - bound).abs() <= 1e-12 * bound,
            "{bounded} {bound}"
        );
        assert!(bounded >= estimated, "{bounded} {estimated}");
        assert!(bounded < 1.001 * estimated, "{bounded} {estimated}");
        // the factors are those of the new matrix all the same
        let mut x = [1.0, 2.0, 3.0];
        phi_u.solve(&near, &[0, 1, 2], &mut x);
        let ax: Vec<f64> = (0..3)
            .map(|i| (0..3).map(|j| nearby[j * 3 + i] * x[j]).sum())
            .collect();
        for (i, v) in ax.iter().enumerate() {
            assert!((v - (i + 1) as f64).abs() < 1e-12, "{ax:?}");
        }

        // far from the reference, or over other columns: estimated again
        let mut far = a;
        far[0] = 0.05;
        let far = jacobian(far);
        assert_eq!(phi_u.factor(&far, &[0, 1, 2]), fresh_condition(&far));
        let swapped = phi_u.factor(&far, &[1, 0, 2]);
        assert_eq!(swapped, FactoredPhiU::new(3).factor(&far, &[1, 0, 2]));
    }
}
