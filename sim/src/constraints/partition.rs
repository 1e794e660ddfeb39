//! Choice of the dependent coordinates u (physics.md 4.3): Gaussian elimination with full
//! (row and column) pivoting on the scaled Jacobian ([`ScaledJacobian`]). The m columns that
//! become pivots are the dependent coordinates, the others are independent. Largest-entry
//! pivoting keeps Phi_u as far from singular as a greedy choice can (Wehage and Haug 1982).

use super::scaled::ScaledJacobian;

/// Which coordinates are dependent (u) and which independent (v), in ascending order.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Partition {
    pub(crate) dependent: Vec<usize>,
    pub(crate) independent: Vec<usize>,
    /// Conditioning measure kappa (docs/constraints.md) when this partition was chosen, or when
    /// the chooser last confirmed it as the best one.
    pub(crate) condition_at_choice: f64,
    /// Time at which it was chosen (or last confirmed).
    pub(crate) chosen_at: f64,
    /// How many times a partition has been chosen by this reducer (1 after the first choice);
    /// a confirmation of the current one is not a choice.
    pub(crate) choices: usize,
}

/// Outcome of the pivoted elimination when the Jacobian is rank deficient.
pub(crate) struct RankDeficiency {
    /// Constraint equations in a linear dependency (indices of rows of the matrix given).
    pub(crate) equations: Vec<usize>,
    /// Ratio of the first pivot to the largest remaining entry (infinite at an exact rank loss).
    pub(crate) condition: f64,
}

/// Scratch for [`Chooser::choose`], sized once for the largest matrix (m x n elimination
/// matrix and m x m row-operation record, column-major).
pub(crate) struct Chooser {
    work: Vec<f64>,
    ops: Vec<f64>,
    chosen: Vec<bool>,
}

impl Chooser {
    pub(crate) fn new(m: usize, n: usize) -> Self {
        Chooser {
            work: vec![0.0; m * n],
            ops: vec![0.0; m * m],
            chosen: vec![false; n],
        }
    }

    /// Choose `m` dependent columns of the scaled Jacobian (m x n) by full pivoting; columns
    /// with `excluded[j]` stay independent. Writes `dependent` and `independent` (ascending).
    /// `rank_tol` is the smallest accepted pivot relative to the first one; the rows are
    /// equilibrated, so this ratio does not depend on their units. The equations of a
    /// [`RankDeficiency`] are positions among the active rows.
    pub(crate) fn choose(
        &mut self,
        jac: &ScaledJacobian,
        excluded: &[bool],
        rank_tol: f64,
        dependent: &mut Vec<usize>,
        independent: &mut Vec<usize>,
    ) -> Result<(), RankDeficiency> {
        let (m, n) = (jac.m, jac.n);
        let (w, ops) = (&mut self.work[..m * n], &mut self.ops[..m * m]);
        w.copy_from_slice(&jac.a[..m * n]);
        ops.fill(0.0);
        for i in 0..m {
            ops[i + i * m] = 1.0;
        }
        self.chosen.iter_mut().for_each(|c| *c = false);
        let mut first_pivot = 0.0;
        for k in 0..m {
            let (mut pi, mut pj, mut best) = (k, usize::MAX, 0.0);
            for j in (0..n).filter(|&j| !self.chosen[j] && !excluded[j]) {
                for (i, v) in w[j * m + k..(j + 1) * m].iter().enumerate() {
                    if v.abs() > best {
                        best = v.abs();
                        pi = k + i;
                        pj = j;
                    }
                }
            }
            if k == 0 {
                first_pivot = best;
            }
            if pj == usize::MAX || best <= rank_tol * first_pivot || best == 0.0 {
                return Err(deficiency(w, ops, m, k, first_pivot, best));
            }
            if pi != k {
                for j in 0..n {
                    w.swap(j * m + k, j * m + pi);
                }
                for j in 0..m {
                    ops.swap(j * m + k, j * m + pi);
                }
            }
            self.chosen[pj] = true;
            let p = w[pj * m + k];
            for i in k + 1..m {
                let l = w[pj * m + i] / p;
                if l != 0.0 {
                    for j in 0..n {
                        let v = w[j * m + k];
                        w[j * m + i] -= l * v;
                    }
                    for j in 0..m {
                        let v = ops[j * m + k];
                        ops[j * m + i] -= l * v;
                    }
                }
            }
        }
        dependent.clear();
        independent.clear();
        for j in 0..n {
            if self.chosen[j] {
                dependent.push(j);
            } else {
                independent.push(j);
            }
        }
        Ok(())
    }
}

/// Rows k.. of the eliminated matrix are (numerically) zero: row r of the operation record
/// gives the combination of original equations that vanishes. Cold path: allocates.
fn deficiency(
    w: &[f64],
    ops: &[f64],
    m: usize,
    k: usize,
    first_pivot: f64,
    remaining: f64,
) -> RankDeficiency {
    let n = w.len() / m.max(1);
    // Pick the remaining row whose combination is the cleanest (smallest residual norm).
    let row_norm = |i: usize| (0..n).map(|j| w[j * m + i].abs()).sum::<f64>();
    let best_row = (k..m)
        .min_by(|&a, &b| row_norm(a).total_cmp(&row_norm(b)))
        .unwrap_or(k);
    let coeff = |j: usize| ops[j * m + best_row];
    let cmax = (0..m).fold(0.0f64, |a, j| a.max(coeff(j).abs()));
    let equations: Vec<usize> = (0..m).filter(|&j| coeff(j).abs() > 1e-8 * cmax).collect();
    let condition = if remaining > 0.0 {
        first_pivot / remaining
    } else {
        f64::INFINITY
    };
    RankDeficiency {
        equations,
        condition,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;

    /// The equations of a rank loss are read from the record of row operations, row swaps
    /// included: the third equation is twice the second, whose largest entry is the first pivot
    /// (so rows 0 and 1 swap); the vanishing combination is e2 - e1, equations 1 and 2, not 0.
    #[test]
    fn a_rank_loss_names_its_equations_through_a_row_swap() {
        #[rustfmt::skip]
        let phi_q = DMatrix::from_row_slice(3, 4, &[
            0.2, 0.3, 1.0, 0.0,
            1.0, 0.5, 0.0, 0.2,
            2.0, 1.0, 0.0, 0.4,
        ]);
        let mut jac = ScaledJacobian::new(3, 4);
        jac.load(&phi_q);
        let mut chooser = Chooser::new(3, 4);
        let (mut dependent, mut independent) = (Vec::new(), Vec::new());
        let Err(loss) = chooser.choose(&jac, &[false; 4], 1e-10, &mut dependent, &mut independent)
        else {
            panic!("the rank is 2");
        };
        assert_eq!(loss.equations, vec![1, 2]);
        assert_eq!(loss.condition, f64::INFINITY);
        // Without the third equation: full rank, pivots in columns 0 (first) and 2.
        let mut jac = ScaledJacobian::new(2, 4);
        jac.load(&phi_q.rows(0, 2).into_owned());
        chooser
            .choose(&jac, &[false; 4], 1e-10, &mut dependent, &mut independent)
            .unwrap_or_else(|_| panic!("full rank"));
        assert_eq!(
            (dependent.as_slice(), independent.as_slice()),
            (&[0, 2][..], &[1, 3][..])
        );
        // Column 0 excluded: row 0's 1.0 in column 2 first, then row 1's 0.5 in column 1.
        chooser
            .choose(
                &jac,
                &[true, false, false, false],
                1e-10,
                &mut dependent,
                &mut independent,
            )
            .unwrap_or_else(|_| panic!("full rank"));
        assert_eq!(
            (dependent.as_slice(), independent.as_slice()),
            (&[1, 2][..], &[0, 3][..])
        );
    }
}
