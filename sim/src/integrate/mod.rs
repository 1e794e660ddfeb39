//! Integrators for first-order ODEs `y' = f(t, y)`, behind a small trait of our own: the model
//! does not know which integrator runs it (style.md, diffsol). The caller owns the workspace, so
//! repeated calls allocate nothing.
//!
//! - [`Dopri5`]: adaptive explicit Dormand-Prince 5(4) with error control (Hairer, Norsett and
//!   Wanner, Solving ODE I, section II.4 and II.5; PI step control as in their DOPRI5 code).
//! - [`Rk4`]: classical fixed-step Runge-Kutta of order 4.

// Dense numeric kernels read more clearly with index loops over several arrays at once.
#![allow(clippy::needless_range_loop)]

mod bdf;
mod dopri5;
mod rk4;

pub use bdf::{Bdf, BdfWorkspace, JUMP_MARGIN};
pub use dopri5::{Dopri5, Dopri5Workspace};
pub use rk4::{Rk4, Rk4Workspace};

use std::fmt;

/// A first-order system `y' = f(t, y)` of fixed dimension.
///
/// A failed `rhs` or `after_step` at a trial point of an adaptive integrator ([`Dopri5`], and
/// any implicit one added later) is not the end of the run: the step is rejected and retried
/// shorter, and the failure is reported (as [`IntegrateError::System`], with its time and
/// cause) only if the step size falls below its minimum or the step limit is reached. A
/// failure at the initial state, or anywhere in a fixed-step method ([`Rk4`]), is reported at
/// once.
pub trait OdeSystem {
    type Error: std::error::Error + 'static;
    fn dim(&self) -> usize;
    fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]) -> Result<(), Self::Error>;
    /// Called after each accepted step (e.g. to project onto a constraint manifold). Return
    /// `true` when `y` was changed in a way that changes `f(t, y)`, so that cached derivatives
    /// are recomputed.
    fn after_step(&mut self, _t: f64, _y: &mut [f64]) -> Result<bool, Self::Error> {
        Ok(false)
    }
    /// Marks the components of y that f does not depend on (their Jacobian columns are zero,
    /// and an implicit integrator need not form them): e.g. dependent coordinates that each
    /// evaluation solves again from the independent ones. Default: none.
    fn inactive_components(&self, _mask: &mut [bool]) {}
    /// Weights of the absolute tolerance per component (each starts at 1): the error test is
    /// `|err_i| <= atol w_i + rtol |y_i|`, for components in different units (coordinates and
    /// their rates). Default: all 1.
    fn absolute_tolerance_weights(&self, _weights: &mut [f64]) {}
    /// Called by an implicit integrator ([`Bdf`]) when it accepts a step ending at (t, y).
    /// The last `rhs` call was at t, at the Newton iteration's last iterate, which differs from
    /// `y` only by the final correction: a twentieth of the error tolerance or less after two or
    /// more iterations, the whole correction (within the error tolerance over the order's
    /// error constant) when the first was enough. A system whose next use of (t, y) is an
    /// evaluation (events, outputs) may take that one instead. Default: nothing.
    fn accepted_after_newton(&mut self, _t: f64, _y: &[f64]) {}
    /// The first time after t at which f jumps (a prescribed input's kink, known in advance),
    /// or infinity. [`Bdf`] ends a step [`JUMP_MARGIN`] before it and starts its history
    /// again at first order with the derivative from that margin after it. Default: none.
    fn next_discontinuity(&self, _t: f64) -> f64 {
        f64::INFINITY
    }
    /// Number of event functions (see [`OdeSystem::events`]); 0: none.
    fn event_count(&self) -> usize {
        0
    }
    /// Event functions g(t, y): an event is the onset of g_i <= 0 from g_i > 0 (a contact that
    /// closes). [`Bdf`] locates each onset in time and ends a step there, so that no onset is
    /// stepped over inside a step.
    fn events(&mut self, _t: f64, _y: &[f64], _g: &mut [f64]) -> Result<(), Self::Error> {
        Ok(())
    }
}

/// Counters of one `integrate` call.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Stats {
    pub accepted: usize,
    /// Steps rejected by the error test or because a trial point failed (counted in both).
    pub rejected: usize,
    pub evaluations: usize,
    /// Steps rejected because the system could not evaluate a stage or its after-step hook
    /// failed (e.g. a constraint assembly that did not converge at the trial state).
    pub failed_stages: usize,
    /// Jacobians of the right-hand side formed (implicit integrators).
    pub jacobian_evals: usize,
    /// LU factorisations of the iteration matrix (implicit integrators).
    pub lu_factorisations: usize,
    /// Event onsets located (steps ended at an onset).
    pub events: usize,
    /// Steps ended at a jump of f ([`OdeSystem::next_discontinuity`]).
    pub discontinuities: usize,
}

impl Stats {
    /// The counts since `before` (both of one workspace).
    pub fn since(&self, before: &Stats) -> Stats {
        Stats {
            accepted: self.accepted - before.accepted,
            rejected: self.rejected - before.rejected,
            evaluations: self.evaluations - before.evaluations,
            failed_stages: self.failed_stages - before.failed_stages,
            jacobian_evals: self.jacobian_evals - before.jacobian_evals,
            lu_factorisations: self.lu_factorisations - before.lu_factorisations,
            events: self.events - before.events,
            discontinuities: self.discontinuities - before.discontinuities,
        }
    }
    /// Adds another run's counts.
    pub fn add(&mut self, other: &Stats) {
        self.accepted += other.accepted;
        self.rejected += other.rejected;
        self.evaluations += other.evaluations;
        self.failed_stages += other.failed_stages;
        self.jacobian_evals += other.jacobian_evals;
        self.lu_factorisations += other.lu_factorisations;
        self.events += other.events;
        self.discontinuities += other.discontinuities;
    }
}

/// Failure of an integration, with the time it happened.
#[derive(Debug)]
pub enum IntegrateError<E> {
    /// The right-hand side (or the after-step hook) failed.
    System { t: f64, source: E },
    /// The step size fell below the minimum while the error test kept failing.
    StepTooSmall { t: f64, h: f64 },
    /// The step limit of one call was reached.
    MaxSteps { t: f64, steps: usize },
    /// The state or its derivative became non-finite.
    NonFinite { t: f64 },
    /// Inconsistent buffer sizes or options.
    InvalidInput { what: String },
}

impl<E: fmt::Display> fmt::Display for IntegrateError<E> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            IntegrateError::System { t, source } => write!(f, "at t = {t} s: {source}"),
            IntegrateError::StepTooSmall { t, h } => {
                write!(f, "step size {h:.3e} s below the minimum at t = {t} s")
            }
            IntegrateError::MaxSteps { t, steps } => {
                write!(f, "step limit of {steps} reached at t = {t} s")
            }
            IntegrateError::NonFinite { t } => write!(f, "non-finite state at t = {t} s"),
            IntegrateError::InvalidInput { what } => write!(f, "invalid input: {what}"),
        }
    }
}

impl<E: std::error::Error + 'static> std::error::Error for IntegrateError<E> {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            IntegrateError::System { source, .. } => Some(source),
            _ => None,
        }
    }
}

/// An integrator: advances `y` from `t0` to `t1` (landing exactly on `t1`).
pub trait Integrator {
    type Workspace;
    /// A workspace for systems of dimension `dim` (allocate once, reuse).
    fn workspace(&self, dim: usize) -> Self::Workspace;
    fn integrate<S: OdeSystem + ?Sized>(
        &self,
        sys: &mut S,
        t0: f64,
        t1: f64,
        y: &mut [f64],
        ws: &mut Self::Workspace,
    ) -> Result<Stats, IntegrateError<S::Error>>;
}

pub(crate) fn rhs_checked<S: OdeSystem + ?Sized>(
    sys: &mut S,
    t: f64,
    y: &[f64],
    dy: &mut [f64],
    stats: &mut Stats,
) -> Result<(), IntegrateError<S::Error>> {
    stats.evaluations += 1;
    sys.rhs(t, y, dy)
        .map_err(|source| IntegrateError::System { t, source })?;
    if dy.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(IntegrateError::NonFinite { t })
    }
}

#[cfg(test)]
mod tests;
#[cfg(test)]
mod tests_stiff;
