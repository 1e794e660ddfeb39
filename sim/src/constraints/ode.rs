//! The constrained equations as first-order ODEs `y = [q; q']` for [`crate::integrate`]: one
//! adaptor, [`ConstrainedOde`], over either [`Formulation`].
//!
//! [`ReducedOde`] (coordinate partitioning): each evaluation keeps the independent entries of
//! `y`, solves the dependent positions and rates from the constraints (Newton warm-started from
//! `y`) and returns `[q'; q'']` from `M~ v'' = Q~`. The dependent entries of `y` only carry the
//! warm start; after each step they are overwritten by the assembled values, so the constraint
//! residual stays at the Newton tolerance. Carrying the full q (rather than v alone) lets the
//! partition change between steps without restarting the integrator.
//!
//! [`AugmentedOde`]: `q''` from the augmented system, and after each step the projection of
//! [`Augmented::project`] (positions by Gauss-Newton, velocities by the chosen metric).

use super::assembly::TimeInputs;
use super::augmented::Augmented;
use super::error::ConstraintError;
use super::reducer::Reducer;
use super::stack::ConstrainedSystem;
use crate::integrate::OdeSystem;

/// A formulation of the constrained equations as [`ConstrainedOde`] drives it.
pub trait Formulation {
    /// The right-hand side assembles the state it is evaluated at (the reduced form), so the
    /// state after a step is known when f was last evaluated there (DOPRI5's first stage is
    /// the last one of the step before).
    const ASSEMBLES_IN_RHS: bool;
    /// q'' at (q, q'), which the reduced form first assembles in place.
    fn accelerations_at(
        &mut self,
        sys: &ConstrainedSystem,
        q: &mut [f64],
        qd: &mut [f64],
        at: &TimeInputs,
    ) -> Result<&[f64], ConstraintError>;
    /// Bring (q, q') onto the constraints after a step. True when f at the result may differ
    /// from f at the step's end, so that the integrator's derivative there is stale.
    fn settle(
        &mut self,
        sys: &ConstrainedSystem,
        q: &mut [f64],
        qd: &mut [f64],
        at: &TimeInputs,
    ) -> Result<bool, ConstraintError>;
}

impl Formulation for Reducer {
    const ASSEMBLES_IN_RHS: bool = true;
    fn accelerations_at(
        &mut self,
        sys: &ConstrainedSystem,
        q: &mut [f64],
        qd: &mut [f64],
        at: &TimeInputs,
    ) -> Result<&[f64], ConstraintError> {
        self.assemble(sys, q, qd, at)?;
        Ok(self.accelerations(sys, &at.at(q, qd))?.qdd.as_slice())
    }
    fn settle(
        &mut self,
        sys: &ConstrainedSystem,
        q: &mut [f64],
        qd: &mut [f64],
        at: &TimeInputs,
    ) -> Result<bool, ConstraintError> {
        let choices = self.partition().choices;
        self.assemble(sys, q, qd, at)?;
        // f depends on y only through its independent entries, which assembly keeps, unless
        // the assembly chose a new partition.
        Ok(self.partition().choices != choices)
    }
}

impl Formulation for Augmented {
    const ASSEMBLES_IN_RHS: bool = false;
    fn accelerations_at(
        &mut self,
        sys: &ConstrainedSystem,
        q: &mut [f64],
        qd: &mut [f64],
        at: &TimeInputs,
    ) -> Result<&[f64], ConstraintError> {
        let (qdd, _) = self.accelerations(sys, &at.at(q, qd))?;
        Ok(qdd.as_slice())
    }
    fn settle(
        &mut self,
        sys: &ConstrainedSystem,
        q: &mut [f64],
        qd: &mut [f64],
        at: &TimeInputs,
    ) -> Result<bool, ConstraintError> {
        if !self.options().project_after_step {
            return Ok(false);
        }
        self.project(sys, q, qd, at)?;
        Ok(true)
    }
}

/// Prescribed motion of the driven coordinates: writes `[value, rate, acceleration]` at `t`.
pub(crate) type DriveFn<'a> = &'a dyn Fn(f64, &mut [[f64; 3]]);

/// The adaptor's inputs: sizes, buffers for q and q', the driven coordinates, the parameters
/// (the model's defaults).
struct Frame<'a> {
    n: usize,
    q: Vec<f64>,
    qd: Vec<f64>,
    driven: Vec<[f64; 3]>,
    params: Vec<f64>,
    drive: Option<DriveFn<'a>>,
}

impl<'a> Frame<'a> {
    fn new(sys: &ConstrainedSystem) -> Self {
        let info = sys.model.info();
        Frame {
            n: info.nq(),
            q: vec![0.0; info.nq()],
            qd: vec![0.0; info.nq()],
            driven: vec![[0.0; 3]; info.driven.len()],
            params: info.default_parameters(),
            drive: None,
        }
    }
    /// Loads `y = [q; q']` at `t` and runs `f` on q, q' and the time inputs.
    fn with<R>(
        &mut self,
        t: f64,
        y: &[f64],
        f: impl FnOnce(&mut [f64], &mut [f64], &TimeInputs) -> R,
    ) -> R {
        self.q.copy_from_slice(&y[..self.n]);
        self.qd.copy_from_slice(&y[self.n..]);
        if let Some(d) = self.drive {
            d(t, &mut self.driven);
        }
        let Frame {
            q,
            qd,
            driven,
            params,
            ..
        } = self;
        f(q, qd, &TimeInputs { t, driven, params })
    }
    /// Writes q and q' back into `y`.
    fn store(&self, y: &mut [f64]) {
        y[..self.n].copy_from_slice(&self.q);
        y[self.n..].copy_from_slice(&self.qd);
    }
}

/// The last right-hand side's input and its assembled state: DOPRI5 evaluates f at the new
/// point (FSAL) right before `after_step` assembles that same point, so the assembly is known.
struct LastAssembly {
    valid: bool,
    t: f64,
    y_in: Vec<f64>,
    y_out: Vec<f64>,
}

/// A constrained system as an ODE over `y = [q; q']` (length 2 nq), in either formulation.
pub struct ConstrainedOde<'a, F> {
    pub sys: ConstrainedSystem<'a>,
    pub formulation: F,
    frame: Frame<'a>,
    last: LastAssembly,
}

/// Coordinate partitioning.
pub type ReducedOde<'a> = ConstrainedOde<'a, Reducer>;
/// The augmented form, projected after each step (unless
/// [`super::AugmentedOptions::project_after_step`] is off).
pub type AugmentedOde<'a> = ConstrainedOde<'a, Augmented>;

impl<'a, F: Formulation> ConstrainedOde<'a, F> {
    pub fn new(sys: ConstrainedSystem<'a>, formulation: F) -> Self {
        let frame = Frame::new(&sys);
        let dim = 2 * frame.n;
        ConstrainedOde {
            sys,
            formulation,
            frame,
            last: LastAssembly {
                valid: false,
                t: 0.0,
                y_in: vec![0.0; dim],
                y_out: vec![0.0; dim],
            },
        }
    }
    #[cfg(test)]
    pub(crate) fn set_drive(&mut self, drive: DriveFn<'a>) {
        self.frame.drive = Some(drive);
    }

    /// Bring `y` onto the constraints at `t` in place, as after a step: call before the first.
    pub fn assemble(&mut self, t: f64, y: &mut [f64]) -> Result<(), ConstraintError> {
        self.settle(t, y).map(|_| ())
    }

    fn settle(&mut self, t: f64, y: &mut [f64]) -> Result<bool, ConstraintError> {
        let (sys, formulation) = (&self.sys, &mut self.formulation);
        let stale = self
            .frame
            .with(t, y, |q, qd, at| formulation.settle(sys, q, qd, at))?;
        self.frame.store(y);
        Ok(stale)
    }
}

impl<F: Formulation> OdeSystem for ConstrainedOde<'_, F> {
    type Error = ConstraintError;
    fn dim(&self) -> usize {
        2 * self.frame.n
    }
    fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]) -> Result<(), ConstraintError> {
        let (sys, formulation, n) = (&self.sys, &mut self.formulation, self.frame.n);
        self.last.valid = false;
        self.frame.with(t, y, |q, qd, at| {
            let qdd = formulation.accelerations_at(sys, q, qd, at)?;
            dydt[..n].copy_from_slice(qd);
            dydt[n..].copy_from_slice(qdd);
            Ok(())
        })?;
        if F::ASSEMBLES_IN_RHS {
            self.last.y_in.copy_from_slice(y);
            self.frame.store(&mut self.last.y_out);
            (self.last.valid, self.last.t) = (true, t);
        }
        Ok(())
    }
    fn after_step(&mut self, t: f64, y: &mut [f64]) -> Result<bool, ConstraintError> {
        if self.last.valid && self.last.t == t && self.last.y_in == y {
            // the state f was last evaluated at: its assembly is already known, and f at the
            // assembled state is the derivative just computed
            y.copy_from_slice(&self.last.y_out);
            return Ok(false);
        }
        self.settle(t, y)
    }
}
