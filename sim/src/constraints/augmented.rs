//! The augmented formulation (index-1 DAE with Baumgarte stabilisation) and the projection of a
//! state onto the constraint manifold, to be called after each integrator step.
//!
//! The saddle-point system `[[M, Phi_q^T], [Phi_q, 0]] [q''; lambda] = [Q; c]` is solved by its
//! Schur complement rather than an (n + m)^3 LU: with `W = M^-1 Phi_q^T` and `y = M^-1 Q`,
//! `(Phi_q W) lambda = Phi_q y - c` and `q'' = y - W lambda` (one Cholesky of M, n^3 / 6, and
//! one of the m x m complement). The rows are equilibrated first (see [`ScaledJacobian`]):
//! with `D_r Phi_q` in place of Phi_q the multipliers come out as `D_r^-1 lambda`.

use super::assembly::{Assembly, DivergenceWatch, TimeInputs};
use super::dense;
use super::error::ConstraintError;
use super::partition::Chooser;
use super::scaled::ScaledJacobian;
use super::stack::{ConstrainedSystem, ConstraintStack, MassAndForces};
use model_api::Inputs;
use nalgebra::DVector;

/// Baumgarte stabilisation: the acceleration equation becomes
/// `Phi_q q'' = gamma - 2 alpha Phi' - beta^2 Phi` with `Phi' = Phi_q q' + Phi_t`.
/// Both zero (the default) is the unstabilised index-1 form.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Baumgarte {
    /// 1/s.
    pub(crate) alpha: f64,
    /// 1/s.
    pub(crate) beta: f64,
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
    pub(crate) baumgarte: Baumgarte,
    pub(crate) velocity_projection: VelocityProjection,
    /// Gauss-Newton position projection stops when `max |Phi_i| <= position_tol`.
    pub(crate) position_tol: f64,
    pub(crate) max_iterations: usize,
    /// Phi_q is rank deficient when the pivot ratio of its row-equilibrated form exceeds this.
    pub(crate) singular_condition: f64,
    /// [`AugmentedOde`](super::ode::AugmentedOde) projects the state after each step (off:
    /// only the Baumgarte terms hold the constraints).
    pub(crate) project_after_step: bool,
}

impl Default for AugmentedOptions {
    fn default() -> Self {
        AugmentedOptions {
            baumgarte: Baumgarte::default(),
            velocity_projection: VelocityProjection::default(),
            position_tol: 1e-12,
            max_iterations: 20,
            singular_condition: 1e12,
            project_after_step: true,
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
    jac: ScaledJacobian,
    chooser: Chooser,
    dep_scratch: Vec<usize>,
    ind_scratch: Vec<usize>,
    no_pins: Vec<bool>,
    /// Rows of `D_r Phi_q`, contiguous (n x m column-major: column i is row i).
    rows_t: Vec<f64>,
    /// Cholesky factor of M, `W = M^-1 (D_r Phi_q)^T` (n x m), and the complement (m x m).
    mass_l: Vec<f64>,
    w: Vec<f64>,
    schur: Vec<f64>,
    y_n: Vec<f64>,
    y_m: Vec<f64>,
    q_backup: Vec<f64>,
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
            jac: ScaledJacobian::new(m, n),
            chooser: Chooser::new(m, n),
            dep_scratch: Vec::with_capacity(n),
            ind_scratch: Vec::with_capacity(n),
            no_pins: vec![false; n],
            rows_t: vec![0.0; n * m],
            mass_l: vec![0.0; n * n],
            w: vec![0.0; n * m],
            schur: vec![0.0; m * m],
            y_n: vec![0.0; n],
            y_m: vec![0.0; m],
            q_backup: vec![0.0; n],
            zeros_n: vec![0.0; n],
            qdd: DVector::zeros(n),
            lambda: DVector::zeros(m),
        })
    }

    pub(crate) fn options(&self) -> &AugmentedOptions {
        &self.options
    }
    pub fn constraints(&self) -> &ConstraintStack {
        &self.stack
    }

    /// Equilibrate the evaluated Phi_q and check its rank (cold path builds the error).
    fn scale_and_check_rank(&mut self, t: f64) -> Result<(), ConstraintError> {
        let (n, m) = (self.n, self.m);
        self.jac.load(&self.stack.phi_q);
        for i in 0..m {
            for j in 0..n {
                self.rows_t[i * n + j] = self.jac.a[j * m + i];
            }
        }
        let tol = 1.0 / self.options.singular_condition;
        self.chooser
            .choose(
                &self.jac,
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

    /// Cholesky of the evaluated M into `mass_l`.
    fn factor_mass(&mut self, t: f64) -> Result<(), ConstraintError> {
        self.mass_l.copy_from_slice(self.mf.mass.as_slice());
        dense::cholesky(&mut self.mass_l, self.n)
            .map_err(|pivot| ConstraintError::MassNotPositiveDefinite { t, pivot })
    }

    /// `W = M^-1 (D_r Phi_q)^T` (with `weighted`, else `W = (D_r Phi_q)^T`) and the Cholesky
    /// factor of `G = D_r Phi_q W` into `schur`.
    fn factor_complement(&mut self, t: f64, weighted: bool) -> Result<(), ConstraintError> {
        let (n, m) = (self.n, self.m);
        self.w.copy_from_slice(&self.rows_t);
        if weighted {
            for i in 0..m {
                dense::cholesky_solve(&self.mass_l, n, &mut self.w[i * n..(i + 1) * n]);
            }
        }
        for l in 0..m {
            for i in l..m {
                self.schur[l * m + i] = dense::dot(
                    &self.rows_t[i * n..(i + 1) * n],
                    &self.w[l * n..(l + 1) * n],
                );
            }
        }
        dense::cholesky(&mut self.schur, m).map_err(|row| ConstraintError::Singular {
            t,
            equations: (0..m).filter(|&i| i >= row).collect(),
            condition: f64::INFINITY,
        })
    }

    /// Solve `[[M, Phi_q^T], [Phi_q, 0]] [q''; lambda] = [Q - bias; gamma - 2 alpha Phi' - beta^2 Phi]`
    /// by the Schur complement. Returns `(q'', lambda)`.
    pub fn accelerations(
        &mut self,
        sys: &ConstrainedSystem,
        x: &Inputs,
    ) -> Result<(&DVector<f64>, &DVector<f64>), ConstraintError> {
        let (n, m, t) = (self.n, self.m, x.t);
        self.stack.evaluate(sys, x)?;
        self.mf.evaluate(sys.model, x)?;
        self.scale_and_check_rank(t)?;
        self.factor_mass(t)?;
        self.factor_complement(t, true)?;
        let Baumgarte { alpha, beta } = self.options.baumgarte;
        // y = M^-1 Q
        self.y_n.copy_from_slice(self.mf.rhs.as_slice());
        dense::cholesky_solve(&self.mass_l, n, &mut self.y_n);
        let st = &self.stack;
        for i in 0..m {
            let rate = st.phi_t[i] + (0..n).map(|j| st.phi_q[(i, j)] * x.qd[j]).sum::<f64>();
            let c = st.gamma[i] - 2.0 * alpha * rate - beta * beta * st.phi[i];
            // scaled rows: (D_r Phi_q) y - D_r c
            self.y_m[i] =
                dense::dot(&self.rows_t[i * n..(i + 1) * n], &self.y_n) - self.jac.row_scale[i] * c;
        }
        dense::cholesky_solve(&self.schur, m, &mut self.y_m);
        // q'' = y - W lambda_scaled, lambda = D_r lambda_scaled
        for i in 0..m {
            dense::axpy_neg(&mut self.y_n, self.y_m[i], &self.w[i * n..(i + 1) * n]);
            self.lambda[i] = self.jac.row_scale[i] * self.y_m[i];
        }
        self.qdd.copy_from_slice(&self.y_n);
        if !self
            .qdd
            .iter()
            .chain(self.lambda.iter())
            .all(|v| v.is_finite())
        {
            return Err(ConstraintError::NonFinite {
                t,
                what: "augmented accelerations",
            });
        }
        Ok((&self.qdd, &self.lambda))
    }

    /// Gauss-Newton minimum-norm correction of q onto `Phi(q, t) = 0`:
    /// `q <- q - Phi_q^T (Phi_q Phi_q^T)^-1 Phi`, repeated to `position_tol` (row-scaled, which
    /// leaves the correction unchanged). On failure q is left as it was.
    pub(crate) fn project_positions(
        &mut self,
        sys: &ConstrainedSystem,
        q: &mut [f64],
        at: &TimeInputs,
    ) -> Result<Assembly, ConstraintError> {
        self.q_backup.copy_from_slice(q);
        let result = self.gauss_newton(sys, q, at);
        if result.is_err() {
            q.copy_from_slice(&self.q_backup);
        }
        result
    }

    fn gauss_newton(
        &mut self,
        sys: &ConstrainedSystem,
        q: &mut [f64],
        at: &TimeInputs,
    ) -> Result<Assembly, ConstraintError> {
        let (n, m, t) = (self.n, self.m, at.t);
        let mut watch = DivergenceWatch::default();
        for it in 0..=self.options.max_iterations {
            self.stack
                .evaluate_to_velocity(sys, &at.at(&*q, &self.zeros_n))?;
            let residual = self.stack.phi.amax();
            if residual <= self.options.position_tol {
                return Ok(Assembly {
                    iterations: it,
                    residual_norm: residual,
                });
            }
            if it == self.options.max_iterations {
                return Err(ConstraintError::not_converged(t, residual, it));
            }
            self.scale_and_check_rank(t)?;
            self.factor_complement(t, false)?;
            for i in 0..m {
                self.y_m[i] = self.jac.row_scale[i] * self.stack.phi[i];
            }
            dense::cholesky_solve(&self.schur, m, &mut self.y_m);
            let mut step = 0.0f64;
            for j in 0..n {
                let s: f64 = (0..m).map(|i| self.rows_t[i * n + j] * self.y_m[i]).sum();
                q[j] -= s;
                step = step.max(s.abs());
            }
            if watch.diverging(step) || !q.iter().all(|v| v.is_finite()) {
                return Err(ConstraintError::diverged(t, residual, it + 1));
            }
        }
        unreachable!("the loop returns at its last iteration")
    }

    /// Project q' onto `Phi_q q' + Phi_t = 0` (metric from [`AugmentedOptions::velocity_projection`]).
    pub(crate) fn project_velocities(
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
            self.factor_mass(t)?;
        }
        self.scale_and_check_rank(t)?;
        self.factor_complement(t, weighted)?;
        for i in 0..m {
            let rate = self.stack.phi_t[i]
                + (0..n)
                    .map(|j| self.stack.phi_q[(i, j)] * qd[j])
                    .sum::<f64>();
            self.y_m[i] = self.jac.row_scale[i] * rate;
        }
        dense::cholesky_solve(&self.schur, m, &mut self.y_m);
        for i in 0..m {
            dense::axpy_neg(qd, self.y_m[i], &self.w[i * n..(i + 1) * n]);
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
