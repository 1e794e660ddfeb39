//! The augmented formulation (index-1 DAE with Baumgarte stabilisation) and the projection of a
//! state onto the constraint manifold, to be called after each integrator step.

use super::dense;
use super::error::ConstraintError;
use super::partition::Chooser;
use super::reducer::{Assembly, TimeInputs};
use super::stack::{ConstrainedSystem, ConstraintStack, MassAndForces};
use model_api::Inputs;
use nalgebra::{DMatrix, DVector};

/// Baumgarte stabilisation: the acceleration equation becomes
/// `Phi_q q'' = gamma - 2 alpha Phi' - beta^2 Phi` with `Phi' = Phi_q q' + Phi_t`.
/// Both zero (the default) is the unstabilised index-1 form.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Baumgarte {
    /// 1/s.
    pub alpha: f64,
    /// 1/s.
    pub beta: f64,
}

/// How [`Augmented::project_velocities`] removes the constraint-violating part of q'.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum VelocityProjection {
    /// Minimise `(q'_new - q')^T M (q'_new - q')`: the kinetic-energy metric.
    #[default]
    MassWeighted,
    /// Minimise `|q'_new - q'|^2`.
    LeastSquares,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AugmentedOptions {
    pub baumgarte: Baumgarte,
    pub velocity_projection: VelocityProjection,
    /// Gauss-Newton position projection stops when `max |Phi_i| <= position_tol`.
    pub position_tol: f64,
    pub max_iterations: usize,
    /// Phi_q is rank deficient when its pivot ratio exceeds this.
    pub singular_condition: f64,
}

impl Default for AugmentedOptions {
    fn default() -> Self {
        AugmentedOptions {
            baumgarte: Baumgarte::default(),
            velocity_projection: VelocityProjection::default(),
            position_tol: 1e-12,
            max_iterations: 20,
            singular_condition: 1e12,
        }
    }
}

/// Workspace of the augmented formulation, sized once per (nq, m).
pub struct Augmented {
    options: AugmentedOptions,
    n: usize,
    m: usize,
    stack: ConstraintStack,
    mf: MassAndForces,
    chooser: Chooser,
    dep_scratch: Vec<usize>,
    ind_scratch: Vec<usize>,
    no_pins: Vec<bool>,
    kkt: DMatrix<f64>,
    kkt_piv: Vec<usize>,
    sol: Vec<f64>,
    gram: DMatrix<f64>,
    mass_l: DMatrix<f64>,
    w: DMatrix<f64>,
    y_m: Vec<f64>,
    col_n: Vec<f64>,
    zeros_n: Vec<f64>,
    qdd: DVector<f64>,
    lambda: DVector<f64>,
}

impl Augmented {
    pub fn new(
        sys: &ConstrainedSystem,
        options: AugmentedOptions,
    ) -> Result<Self, ConstraintError> {
        sys.check()?;
        let n = sys.nq();
        let m = sys.constraint_count();
        if m >= n {
            return Err(ConstraintError::Locked {
                constraints: m,
                coordinates: n,
            });
        }
        Ok(Augmented {
            options,
            n,
            m,
            stack: ConstraintStack::new(sys),
            mf: MassAndForces::new(n),
            chooser: Chooser::new(m, n),
            dep_scratch: vec![0; m],
            ind_scratch: vec![0; n - m],
            no_pins: vec![false; n],
            kkt: DMatrix::zeros(n + m, n + m),
            kkt_piv: vec![0; n + m],
            sol: vec![0.0; n + m],
            gram: DMatrix::zeros(m, m),
            mass_l: DMatrix::zeros(n, n),
            w: DMatrix::zeros(n, m),
            y_m: vec![0.0; m],
            col_n: vec![0.0; n],
            zeros_n: vec![0.0; n],
            qdd: DVector::zeros(n),
            lambda: DVector::zeros(m),
        })
    }

    pub fn options(&self) -> &AugmentedOptions {
        &self.options
    }
    pub fn set_baumgarte(&mut self, b: Baumgarte) {
        self.options.baumgarte = b;
    }
    pub fn constraints(&self) -> &ConstraintStack {
        &self.stack
    }

    /// Rank check of the evaluated Phi_q (cold path builds the error).
    fn check_rank(&mut self, t: f64) -> Result<(), ConstraintError> {
        let tol = 1.0 / self.options.singular_condition;
        self.chooser
            .choose(
                &self.stack.phi_q,
                &self.no_pins,
                tol,
                &mut self.dep_scratch,
                &mut self.ind_scratch,
            )
            .map_err(|d| ConstraintError::Singular {
                t,
                equations: d.equations,
                condition: d.condition,
            })
    }

    /// Solve `[[M, Phi_q^T], [Phi_q, 0]] [q''; lambda] = [Q - bias; gamma - 2 alpha Phi' - beta^2 Phi]`.
    /// Returns `(q'', lambda)`.
    pub fn accelerations(
        &mut self,
        sys: &ConstrainedSystem,
        x: &Inputs,
    ) -> Result<(&DVector<f64>, &DVector<f64>), ConstraintError> {
        let (n, m, t) = (self.n, self.m, x.t);
        self.stack.evaluate(sys, x)?;
        self.mf.evaluate(sys.model, x)?;
        self.check_rank(t)?;
        let Baumgarte { alpha, beta } = self.options.baumgarte;
        self.kkt.fill(0.0);
        for j in 0..n {
            for i in 0..n {
                self.kkt[(i, j)] = self.mf.mass[(i, j)];
            }
            self.sol[j] = self.mf.rhs[j];
        }
        for i in 0..m {
            let mut rate = self.stack.phi_t[i];
            for j in 0..n {
                let a = self.stack.phi_q[(i, j)];
                self.kkt[(n + i, j)] = a;
                self.kkt[(j, n + i)] = a;
                rate += a * x.qd[j];
            }
            self.sol[n + i] =
                self.stack.gamma[i] - 2.0 * alpha * rate - beta * beta * self.stack.phi[i];
        }
        if let Err(pivot) = dense::lu_factor(&mut self.kkt, &mut self.kkt_piv) {
            // a zero pivot in the constraint block is a singular Phi_q, not a bad mass matrix
            return Err(if pivot < n {
                ConstraintError::MassNotPositiveDefinite { t, pivot }
            } else {
                ConstraintError::Singular {
                    t,
                    equations: vec![pivot - n],
                    condition: f64::INFINITY,
                }
            });
        }
        dense::lu_solve(&self.kkt, &self.kkt_piv, &mut self.sol);
        for j in 0..n {
            self.qdd[j] = self.sol[j];
        }
        for i in 0..m {
            self.lambda[i] = self.sol[n + i];
        }
        if !self.sol.iter().all(|v| v.is_finite()) {
            return Err(ConstraintError::NonFinite {
                t,
                what: "augmented accelerations",
            });
        }
        Ok((&self.qdd, &self.lambda))
    }

    /// Factor `G = Phi_q Phi_q^T` (or `Phi_q W` with `W` already in `self.w`) into `self.gram`.
    fn factor_gram(&mut self, t: f64, weighted: bool) -> Result<(), ConstraintError> {
        let (n, m) = (self.n, self.m);
        for i in 0..m {
            for j in 0..=i {
                let mut s = 0.0;
                for c in 0..n {
                    let wc = if weighted {
                        self.w[(c, j)]
                    } else {
                        self.stack.phi_q[(j, c)]
                    };
                    s += self.stack.phi_q[(i, c)] * wc;
                }
                self.gram[(i, j)] = s;
                self.gram[(j, i)] = s;
            }
        }
        if dense::cholesky(&mut self.gram).is_err() {
            self.check_rank(t)?;
            return Err(ConstraintError::Singular {
                t,
                equations: (0..m).collect(),
                condition: f64::INFINITY,
            });
        }
        Ok(())
    }

    /// Gauss-Newton minimum-norm correction of q onto `Phi(q, t) = 0`:
    /// `q <- q - Phi_q^T (Phi_q Phi_q^T)^-1 Phi`, repeated to `position_tol`.
    pub fn project_positions(
        &mut self,
        sys: &ConstrainedSystem,
        q: &mut [f64],
        at: &TimeInputs,
    ) -> Result<Assembly, ConstraintError> {
        let (n, m, t) = (self.n, self.m, at.t);
        let mut residual = f64::INFINITY;
        for it in 0..=self.options.max_iterations {
            self.stack.evaluate(sys, &at.at(&*q, &self.zeros_n))?;
            residual = self.stack.phi.amax();
            if residual <= self.options.position_tol {
                return Ok(Assembly {
                    iterations: it,
                    residual_norm: residual,
                });
            }
            if it == self.options.max_iterations {
                break;
            }
            self.factor_gram(t, false)?;
            self.y_m.copy_from_slice(self.stack.phi.as_slice());
            dense::cholesky_solve(&self.gram, &mut self.y_m);
            for j in 0..n {
                let mut s = 0.0;
                for i in 0..m {
                    s += self.stack.phi_q[(i, j)] * self.y_m[i];
                }
                q[j] -= s;
            }
            if !q.iter().all(|v| v.is_finite()) {
                break;
            }
        }
        Err(ConstraintError::not_converged(
            t,
            residual,
            self.options.max_iterations,
        ))
    }

    /// Project q' onto `Phi_q q' + Phi_t = 0` (metric from [`AugmentedOptions::velocity_projection`]).
    pub fn project_velocities(
        &mut self,
        sys: &ConstrainedSystem,
        q: &[f64],
        qd: &mut [f64],
        at: &TimeInputs,
    ) -> Result<(), ConstraintError> {
        let (n, m, t) = (self.n, self.m, at.t);
        let x = at.at(q, &*qd);
        self.stack.evaluate(sys, &x)?;
        let weighted = self.options.velocity_projection == VelocityProjection::MassWeighted;
        if weighted {
            self.mf.evaluate(sys.model, &x)?;
            self.mass_l.copy_from(&self.mf.mass);
            if let Err(pivot) = dense::cholesky(&mut self.mass_l) {
                return Err(ConstraintError::MassNotPositiveDefinite { t, pivot });
            }
            // W = M^-1 Phi_q^T.
            for i in 0..m {
                for j in 0..n {
                    self.col_n[j] = self.stack.phi_q[(i, j)];
                }
                dense::cholesky_solve(&self.mass_l, &mut self.col_n);
                for j in 0..n {
                    self.w[(j, i)] = self.col_n[j];
                }
            }
        }
        self.factor_gram(t, weighted)?;
        for i in 0..m {
            let mut s = self.stack.phi_t[i];
            for j in 0..n {
                s += self.stack.phi_q[(i, j)] * qd[j];
            }
            self.y_m[i] = s;
        }
        dense::cholesky_solve(&self.gram, &mut self.y_m);
        for j in 0..n {
            let mut s = 0.0;
            for i in 0..m {
                let wji = if weighted {
                    self.w[(j, i)]
                } else {
                    self.stack.phi_q[(i, j)]
                };
                s += wji * self.y_m[i];
            }
            qd[j] -= s;
        }
        Ok(())
    }

    /// Positions, then velocities: the step to call after each integrator step.
    pub fn project(
        &mut self,
        sys: &ConstrainedSystem,
        q: &mut [f64],
        qd: &mut [f64],
        at: &TimeInputs,
    ) -> Result<Assembly, ConstraintError> {
        let a = self.project_positions(sys, q, at)?;
        self.project_velocities(sys, q, qd, at)?;
        Ok(a)
    }
}
