//! Choice of the dependent coordinates u (physics.md 4.3): Gaussian elimination with full
//! (row and column) pivoting on Phi_q. The m columns that become pivots are the dependent
//! coordinates, the others are independent. Largest-entry pivoting keeps Phi_u as far from
//! singular as a greedy choice can (Wehage and Haug 1982).

use nalgebra::DMatrix;

/// Which coordinates are dependent (u) and which independent (v), in ascending order.
#[derive(Debug, Clone, PartialEq)]
pub struct Partition {
    pub dependent: Vec<usize>,
    pub independent: Vec<usize>,
    /// Conditioning measure kappa = ||Phi_q||_1 ||Phi_u^-1||_1 when this partition was chosen.
    pub condition_at_choice: f64,
    /// Time at which it was chosen.
    pub chosen_at: f64,
    /// How many times a partition has been chosen by this reducer (1 after the first choice).
    pub choices: usize,
}

/// Outcome of the pivoted elimination when Phi_q is rank deficient.
pub struct RankDeficiency {
    /// Constraint equations in a linear dependency (indices of rows of Phi_q).
    pub equations: Vec<usize>,
    /// Ratio of the first pivot to the largest remaining entry (infinite at an exact rank loss).
    pub condition: f64,
}

/// Scratch for [`choose`], sized once (m x n elimination matrix and m x m row-operation record).
pub struct Chooser {
    work: DMatrix<f64>,
    ops: DMatrix<f64>,
    row_of: Vec<usize>,
    chosen: Vec<bool>,
}

impl Chooser {
    pub fn new(m: usize, n: usize) -> Self {
        Chooser {
            work: DMatrix::zeros(m, n),
            ops: DMatrix::zeros(m, m),
            row_of: vec![0; m],
            chosen: vec![false; n],
        }
    }

    /// Choose m dependent columns of `phi_q` (m x n) by full pivoting; columns with
    /// `excluded[j]` stay independent. Writes `dependent` and `independent` (ascending).
    /// `rank_tol` is the smallest accepted pivot relative to the first one.
    pub fn choose(
        &mut self,
        phi_q: &DMatrix<f64>,
        excluded: &[bool],
        rank_tol: f64,
        dependent: &mut [usize],
        independent: &mut [usize],
    ) -> Result<(), RankDeficiency> {
        let (m, n) = phi_q.shape();
        self.work.copy_from(phi_q);
        self.ops.fill(0.0);
        for i in 0..m {
            self.ops[(i, i)] = 1.0;
            self.row_of[i] = i;
        }
        self.chosen.iter_mut().for_each(|c| *c = false);
        let mut first_pivot = 0.0;
        for k in 0..m {
            let (mut pi, mut pj, mut best) = (k, usize::MAX, 0.0);
            for j in 0..n {
                if self.chosen[j] || excluded[j] {
                    continue;
                }
                for i in k..m {
                    let v = self.work[(i, j)].abs();
                    if v > best {
                        best = v;
                        pi = i;
                        pj = j;
                    }
                }
            }
            if k == 0 {
                first_pivot = best;
            }
            if pj == usize::MAX || best <= rank_tol * first_pivot || best == 0.0 {
                return Err(self.deficiency(k, first_pivot, best));
            }
            if pi != k {
                self.work.swap_rows(k, pi);
                self.ops.swap_rows(k, pi);
                self.row_of.swap(k, pi);
            }
            self.chosen[pj] = true;
            let p = self.work[(k, pj)];
            for i in k + 1..m {
                let l = self.work[(i, pj)] / p;
                if l != 0.0 {
                    for j in 0..n {
                        let w = self.work[(k, j)];
                        self.work[(i, j)] -= l * w;
                    }
                    for j in 0..m {
                        let w = self.ops[(k, j)];
                        self.ops[(i, j)] -= l * w;
                    }
                }
            }
        }
        let (mut a, mut b) = (0, 0);
        for j in 0..n {
            if self.chosen[j] {
                dependent[a] = j;
                a += 1;
            } else {
                independent[b] = j;
                b += 1;
            }
        }
        Ok(())
    }

    /// Rows k.. of the eliminated matrix are (numerically) zero: row r of the operation record
    /// gives the combination of original equations that vanishes. Cold path: may allocate.
    fn deficiency(&self, k: usize, first_pivot: f64, remaining: f64) -> RankDeficiency {
        let m = self.work.nrows();
        // Pick the remaining row whose combination is the cleanest (smallest residual norm).
        let mut best_row = k;
        let mut best_res = f64::INFINITY;
        for i in k..m {
            let res = self.work.row(i).iter().map(|v| v.abs()).sum::<f64>();
            if res < best_res {
                best_res = res;
                best_row = i;
            }
        }
        let coeffs = self.ops.row(best_row);
        let cmax = coeffs.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        let equations: Vec<usize> = (0..m).filter(|&j| coeffs[j].abs() > 1e-8 * cmax).collect();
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
}
