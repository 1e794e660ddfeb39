//! The second of the reducer's three parts: the assembly of a state on the constraints, the
//! dependent positions `u = h(v, t)` by Newton on Phi and the dependent rates from
//! `Phi_u u' = -Phi_v v' - Phi_t`, the independent entries held (physics.md 4.3). It solves
//! with the factors of Phi_u that the partition choice keeps.

use super::cache::{Depends, Stamp};
use super::choice::PartitionChoice;
use super::error::ConstraintError;
use super::stack::{ConstrainedSystem, ConstraintStack};
use model_api::Inputs;

/// The inputs of a state other than q and q': time, driven coordinates, parameters.
#[derive(Debug, Clone, Copy)]
pub struct TimeInputs<'a> {
    pub t: f64,
    pub driven: &'a [[f64; 3]],
    pub params: &'a [f64],
}

impl<'a> TimeInputs<'a> {
    pub fn at<'b>(&self, q: &'b [f64], qd: &'b [f64]) -> Inputs<'b>
    where
        'a: 'b,
    {
        Inputs {
            q,
            qd,
            driven: self.driven,
            t: self.t,
            params: self.params,
        }
    }
}

/// Result of a position assembly.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Assembly {
    pub iterations: usize,
    pub residual_norm: f64,
}

/// How far the tangent predictor may move a dependent coordinate, in units of its
/// characteristic scale: beyond that its second-order error is no longer small against the
/// Newton tolerance's scale of things and the caller's guess is kept (the integrator's trial
/// states move the dependent coordinates by 1e-6 to 1e-3 of their scale).
const PREDICTION_REACH: f64 = 0.1;

/// Divergence test of a Newton iteration. Newton contracts near a solution; from a rough start
/// a step may well be much larger than the last (a four-bar from a guess 1 rad off takes a
/// 69 rad step and still converges), but steps that at least double twice in a row are running
/// away (Newton on `atan z = 1.5` from z = -5 takes steps of 75, 274, 1.3e5, ...): stop then,
/// rather than run to the iteration limit with coordinates that grow without bound.
#[derive(Debug)]
pub(super) struct DivergenceWatch {
    step: f64,
    strikes: usize,
}

impl Default for DivergenceWatch {
    fn default() -> Self {
        DivergenceWatch {
            step: f64::INFINITY,
            strikes: 0,
        }
    }
}

impl DivergenceWatch {
    /// Record the size of a step; true when the steps are running away.
    pub(super) fn diverging(&mut self, step: f64) -> bool {
        self.strikes = if step >= 2.0 * self.step {
            self.strikes + 1
        } else {
            0
        };
        self.step = step;
        self.strikes >= 2
    }
}

/// Newton's tolerances and buffers, sized once for every row active.
pub(super) struct Assembler {
    position_tol: f64,
    max_iterations: usize,
    /// Right-hand sides of the Phi_u solves, in active-row order.
    rhs: Vec<f64>,
    q_backup: Vec<f64>,
    /// The stack's positions when Newton last converged there: the tangent predictor's base.
    converged: Stamp,
    /// [`super::ReducerStats::newton_iterations`].
    pub(crate) newton_iterations: usize,
}

impl Assembler {
    pub(crate) fn new(m: usize, n: usize, position_tol: f64, max_iterations: usize) -> Self {
        Assembler {
            position_tol,
            max_iterations,
            rhs: vec![0.0; m],
            q_backup: vec![0.0; n],
            converged: Stamp::new(Depends::Positions),
            newton_iterations: 0,
        }
    }

    /// Newton with the constraints evaluated at (q, qd): the rates do not change Phi or Phi_q,
    /// and evaluating with the caller's rates lets the velocity assembly reuse the last
    /// evaluation (one constraint evaluation per state). On failure q is left as it was.
    pub(crate) fn positions(
        &mut self,
        sys: &ConstrainedSystem,
        stack: &mut ConstraintStack,
        choice: &mut PartitionChoice,
        q: &mut [f64],
        qd: &[f64],
        at: &TimeInputs,
    ) -> Result<Assembly, ConstraintError> {
        self.q_backup.copy_from_slice(q);
        self.predict_dependent(stack, choice, q, at.t, at.params);
        let result = self.iterate(sys, stack, choice, q, qd, at);
        match result {
            Ok(_) => self.converged.mark(choice.now(stack)),
            Err(_) => q.copy_from_slice(&self.q_backup),
        }
        result
    }

    /// Newton's starting point from the last evaluated state (q0, t0) along the constraint
    /// manifold's tangent: `Phi_u du = -(Phi_v dv + Phi_t dt)` with that state's factorised
    /// Jacobian. Its error is second order in the step, so the integrator's nearby trial states
    /// (corrector iterates, Jacobian columns) start converged or one correction away. Only from
    /// a state Newton converged to whose factorisation is at hand (as after an acceleration
    /// solve there: the integrator's case), and only over a short reach
    /// (a tangent stretched further may be worse than the caller's guess).
    fn predict_dependent(
        &mut self,
        stack: &ConstraintStack,
        choice: &PartitionChoice,
        q: &mut [f64],
        t: f64,
        params: &[f64],
    ) {
        if !self.converged.is_current(choice.now(stack)) || !choice.factors_current(stack) {
            return;
        }
        let Some((q0, t0)) = stack.evaluated_positions(params) else {
            return;
        };
        let (jac, partition, dt) = (choice.jac(), choice.partition(), t - t0);
        let ma = jac.m;
        for (v, &r) in self.rhs[..ma].iter_mut().zip(&jac.rows) {
            let mut s = -stack.phi_t[r] * dt;
            for &j in &partition.independent {
                s -= stack.phi_q[(r, j)] * (q[j] - q0[j]);
            }
            *v = s;
        }
        choice.solve(&mut self.rhs);
        let dep = &partition.dependent;
        let reach = dep
            .iter()
            .zip(&self.rhs[..ma])
            .fold(0.0f64, |a, (&j, du)| a.max((du / jac.col_scale[j]).abs()));
        if reach <= PREDICTION_REACH {
            for (du, &j) in self.rhs[..ma].iter().zip(dep) {
                q[j] = q0[j] + du;
            }
        }
    }

    fn iterate(
        &mut self,
        sys: &ConstrainedSystem,
        stack: &mut ConstraintStack,
        choice: &mut PartitionChoice,
        q: &mut [f64],
        qd: &[f64],
        at: &TimeInputs,
    ) -> Result<Assembly, ConstraintError> {
        let t = at.t;
        let mut watch = DivergenceWatch::default();
        for it in 0..=self.max_iterations {
            stack.evaluate_to_velocity(sys, &at.at(&*q, qd))?;
            let residual = residual(stack, choice);
            if residual <= self.position_tol {
                return Ok(Assembly {
                    iterations: it,
                    residual_norm: residual,
                });
            }
            if it == self.max_iterations {
                return Err(ConstraintError::not_converged(t, residual, it));
            }
            if it == 0 {
                choice.refresh(stack, t)?;
            } else {
                choice.factored(stack, t)?;
            }
            let step = self.step(stack, choice, q);
            self.newton_iterations += 1;
            if watch.diverging(step) || !q.iter().all(|v| v.is_finite()) {
                return Err(ConstraintError::diverged(t, residual, it + 1));
            }
        }
        unreachable!("the loop returns at its last iteration")
    }

    /// One Newton correction `Phi_u du = -Phi` applied to q; returns its size in units of the
    /// coordinates' characteristic lengths.
    fn step(&mut self, stack: &ConstraintStack, choice: &PartitionChoice, q: &mut [f64]) -> f64 {
        let jac = choice.jac();
        let ma = jac.m;
        for (v, &r) in self.rhs[..ma].iter_mut().zip(&jac.rows) {
            *v = -stack.phi[r];
        }
        choice.solve(&mut self.rhs);
        let mut step = 0.0f64;
        for (du, &j) in self.rhs[..ma].iter().zip(&choice.partition().dependent) {
            q[j] += du;
            step = step.max((du / jac.col_scale[j]).abs());
        }
        step
    }

    /// Dependent rates from `Phi_u u' = -Phi_v v' - Phi_t`, the independent rates held fixed.
    pub(crate) fn velocities(
        &mut self,
        sys: &ConstrainedSystem,
        stack: &mut ConstraintStack,
        choice: &mut PartitionChoice,
        q: &[f64],
        qd: &mut [f64],
        at: &TimeInputs,
    ) -> Result<(), ConstraintError> {
        stack.evaluate_to_velocity(sys, &at.at(q, qd))?;
        choice.refresh(stack, at.t)?;
        let (jac, partition) = (choice.jac(), choice.partition());
        let ma = jac.m;
        for (v, &r) in self.rhs[..ma].iter_mut().zip(&jac.rows) {
            let mut s = -stack.phi_t[r];
            for &j in &partition.independent {
                s -= stack.phi_q[(r, j)] * qd[j];
            }
            *v = s;
        }
        choice.solve(&mut self.rhs);
        for (v, &j) in self.rhs[..ma].iter().zip(&partition.dependent) {
            qd[j] = *v;
        }
        Ok(())
    }
}

/// max |Phi_i| over the active rows.
fn residual(stack: &ConstraintStack, choice: &PartitionChoice) -> f64 {
    let phi = &stack.phi;
    choice
        .jac()
        .rows
        .iter()
        .fold(0.0f64, |a, &r| a.max(phi[r].abs()))
}
