//! Coordinate partitioning (physics.md 4.3): [`Reducer`] composes its three parts, each with
//! its own state,
//!
//! - the partition choice ([`super::choice`]): which coordinates are dependent, re-chosen when
//!   the conditioning of Phi_u degrades; it keeps the scaled Jacobian and Phi_u's factors;
//! - the assembly ([`super::assembly`]): positions `u = h(v, t)` by Newton on Phi, dependent
//!   rates from `Phi_u u' = -Phi_v v' - Phi_t`;
//! - the reduction ([`super::reduction`]): `M~ v'' = Q~`, q'' and the multipliers,
//!
//! around the evaluated constraints they share. What each part keeps between calls, and when it
//! is current, is stamped by one mechanism ([`super::cache`]).

use super::assembly::{Assembler, Assembly, TimeInputs};
use super::choice::PartitionChoice;
use super::error::ConstraintError;
use super::partition::Partition;
use super::reduction::{Reduced, Reduction};
use super::stack::{ConstrainedSystem, ConstraintStack};
use model_api::Inputs;

/// Tolerances and bounds of the reduction (see docs/constraints.md).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReducerOptions {
    /// Newton on Phi stops when `max |Phi_i| <= position_tol` (constraint units, m or rad).
    pub(crate) position_tol: f64,
    /// Newton iteration limit.
    pub(crate) max_iterations: usize,
    /// Look for a better u when the conditioning measure kappa = ||A||_1 est ||A_u^-1||_1 of
    /// the scaled Jacobian A (docs/constraints.md) exceeds this factor times its value at the
    /// last choice ...
    pub(crate) repartition_growth: f64,
    /// ... or exceeds this absolute bound, whichever is smaller. When the best partition is
    /// already above this bound, only the growth factor applies (no search on every call).
    pub(crate) repartition_condition: f64,
    /// A Phi_u with kappa above this when it is chosen or confirmed (or a full-pivoting pivot
    /// ratio below its inverse) is a singular configuration.
    pub(crate) singular_condition: f64,
}

impl ReducerOptions {
    /// Every bound must be a positive number (and the growth factor above 1).
    pub(crate) fn check(&self) -> Result<(), ConstraintError> {
        let o = self;
        let positive = |x: f64| x.is_finite() && x > 0.0;
        if positive(o.position_tol)
            && o.max_iterations > 0
            && o.repartition_growth > 1.0
            && positive(o.repartition_condition)
            && positive(o.singular_condition)
        {
            Ok(())
        } else {
            Err(ConstraintError::InvalidInput {
                what: format!("reducer options out of range: {o:?}"),
            })
        }
    }
}

impl Default for ReducerOptions {
    fn default() -> Self {
        ReducerOptions {
            position_tol: 1e-12,
            max_iterations: 20,
            // Measured on the pendulum swing (docs/constraints.md): growth 1e3 let the energy drift
            // to 2e-8 at rtol 1e-12, growth 10 to 3e-12 with fewer evaluations.
            repartition_growth: 10.0,
            repartition_condition: 1e6,
            singular_condition: 1e12,
        }
    }
}

/// Counters, for tests and diagnostics.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ReducerStats {
    pub(crate) newton_iterations: usize,
    /// Changes of partition forced by degrading conditioning (not the first choice).
    pub repartitions: usize,
    /// Searches for a better partition (each one pivoted elimination of the scaled Jacobian);
    /// a search that finds the current partition best changes nothing.
    pub(crate) searches: usize,
    /// Reduced mass matrices formed and factored (P^T M P, B, T, M~, Cholesky): one per new
    /// configuration, none for a change of the rates alone.
    pub(crate) mass_reductions: usize,
}

/// Workspace of the coordinate-partitioning reduction, sized once per (nq, m) for every row
/// active ("Data" of the Model/Data split; the [`ConstrainedSystem`] is the model). Rows can be
/// switched off and on ([`Reducer::set_active_rows`]) without allocation. The per-step path
/// allocates nothing.
pub struct Reducer {
    /// The constraint rows at the last evaluated state.
    stack: ConstraintStack,
    choice: PartitionChoice,
    assembly: Assembler,
    reduction: Reduction,
    /// The rates a position assembly evaluates with.
    zero_rates: Vec<f64>,
}

impl Reducer {
    pub fn new(sys: &ConstrainedSystem, options: ReducerOptions) -> Result<Self, ConstraintError> {
        sys.check()?;
        options.check()?;
        let n = sys.nq();
        let m = sys.constraint_count();
        if m >= n {
            return Err(ConstraintError::Locked {
                constraints: m,
                coordinates: n,
            });
        }
        Ok(Reducer {
            stack: ConstraintStack::new(sys),
            choice: PartitionChoice::new(m, n, &options),
            assembly: Assembler::new(m, n, options.position_tol, options.max_iterations),
            reduction: Reduction::new(m, n),
            zero_rates: vec![0.0; n],
        })
    }

    pub(crate) fn partition(&self) -> &Partition {
        self.choice.partition()
    }
    pub fn independent(&self) -> &[usize] {
        &self.partition().independent
    }
    pub fn dependent(&self) -> &[usize] {
        &self.partition().dependent
    }
    pub fn stats(&self) -> ReducerStats {
        ReducerStats {
            newton_iterations: self.assembly.newton_iterations,
            repartitions: self.choice.repartitions,
            searches: self.choice.searches,
            mass_reductions: self.reduction.mass_reductions,
        }
    }
    /// The last outputs of [`Reducer::accelerations`].
    pub fn reduced(&self) -> &Reduced {
        self.reduction.reduced()
    }
    /// The constraint rows (all of them, active or not) at the last evaluated state.
    pub fn constraints(&self) -> &ConstraintStack {
        &self.stack
    }
    /// The constraint rows (and the sensors they read) at `x`, kept for the reduction there
    /// ([`Reducer::accelerations`] at the same `x` evaluates nothing again).
    pub(crate) fn evaluate_constraints(
        &mut self,
        sys: &ConstrainedSystem,
        x: &Inputs,
    ) -> Result<&ConstraintStack, ConstraintError> {
        self.stack.evaluate(sys, x)?;
        Ok(&self.stack)
    }

    /// Keep these coordinates independent in every future choice (e.g. a driven crank angle).
    /// Forces a new choice at the next call. More pins than free coordinates is an input error.
    pub fn pin_independent(&mut self, coords: &[usize]) -> Result<(), ConstraintError> {
        self.choice.pin_independent(coords)
    }

    /// Impose a partition (independent coordinates, k of them). It is kept while its Phi_u stays
    /// within the bounds and replaced automatically afterwards, like a chosen one.
    pub fn set_partition(&mut self, independent: &[usize]) -> Result<(), ConstraintError> {
        self.choice.set_partition(independent)
    }

    /// Switch constraint rows on and off (`active[i]` for every row, model rows then runtime
    /// rows): a lifted wheel's tread row, a flange row that is not in contact. The buffers were
    /// sized for all rows, so this allocates nothing. An inactive row is still evaluated (the
    /// stack evaluates whole constraints) but takes no part in the reduction, and its
    /// multiplier is 0. Forces a new choice of u at the next call.
    pub fn set_active_rows(&mut self, active: &[bool]) -> Result<(), ConstraintError> {
        let old = self.choice.rows();
        if self.choice.set_active_rows(active)? {
            self.reduction.resize(old, self.choice.rows());
        }
        Ok(())
    }

    #[cfg(test)]
    /// Characteristic scales of the coordinates: the change of each, in its own units, that
    /// counts as one unit of motion (default 1: a metre, a radian; 1000 for an angle in
    /// milliradians; 1 / L for an angle whose lever arm L turns its rows' metres into radians).
    /// They scale the columns of the Jacobian for the conditioning measure and the choice of u
    /// (docs/constraints.md), so that these do not depend on the coordinates' units.
    pub(crate) fn set_coordinate_scales(&mut self, lengths: &[f64]) -> Result<(), ConstraintError> {
        self.choice.set_coordinate_scales(lengths)
    }

    /// Solve Phi(q, t) = 0 for the dependent coordinates by Newton iteration, the independent
    /// ones held fixed (u = h(v, t)). `q` is the starting guess and the result; on failure it
    /// is left as it was.
    pub fn assemble_positions(
        &mut self,
        sys: &ConstrainedSystem,
        q: &mut [f64],
        at: &TimeInputs,
    ) -> Result<Assembly, ConstraintError> {
        self.reduction.discard_state();
        let (stack, choice) = (&mut self.stack, &mut self.choice);
        self.assembly
            .positions(sys, stack, choice, q, &self.zero_rates, at)
    }

    #[cfg(test)]
    /// Dependent rates from `Phi_u u' = -Phi_v v' - Phi_t`, the independent rates held fixed.
    pub(crate) fn assemble_velocities(
        &mut self,
        sys: &ConstrainedSystem,
        q: &[f64],
        qd: &mut [f64],
        at: &TimeInputs,
    ) -> Result<(), ConstraintError> {
        self.reduction.discard_state();
        let (stack, choice) = (&mut self.stack, &mut self.choice);
        self.assembly.velocities(sys, stack, choice, q, qd, at)
    }

    /// Both assemblies: positions, then velocities. The Newton iterations evaluate the
    /// constraints with the given rates, so the velocity assembly reuses the last evaluation.
    /// On failure q is left as it was.
    pub fn assemble(
        &mut self,
        sys: &ConstrainedSystem,
        q: &mut [f64],
        qd: &mut [f64],
        at: &TimeInputs,
    ) -> Result<Assembly, ConstraintError> {
        self.reduction.discard_state();
        let (stack, choice) = (&mut self.stack, &mut self.choice);
        let a = self.assembly.positions(sys, stack, choice, q, qd, at)?;
        self.assembly.velocities(sys, stack, choice, q, qd, at)?;
        Ok(a)
    }

    /// Accelerations at an assembled state: M~ v'' = Q~ (physics.md 4.3), u'' from gamma and the
    /// multipliers from the u-rows, `Phi_u^T lambda = Q_u - M_uu u'' - M_uv v''`.
    pub fn accelerations(
        &mut self,
        sys: &ConstrainedSystem,
        x: &Inputs,
    ) -> Result<&Reduced, ConstraintError> {
        let (stack, choice) = (&mut self.stack, &mut self.choice);
        self.reduction.prepare(sys, stack, choice, x)?;
        self.reduction.solve_unloaded(choice, x.t)
    }

    /// [`Reducer::accelerations`] with `extra` generalised forces added to Q: external loads
    /// the model does not hold, such as wheel-rail contact forces mapped as J^T F.
    pub(crate) fn accelerations_with(
        &mut self,
        sys: &ConstrainedSystem,
        x: &Inputs,
        extra: &[f64],
    ) -> Result<&Reduced, ConstraintError> {
        let (stack, choice) = (&mut self.stack, &mut self.choice);
        self.reduction.prepare(sys, stack, choice, x)?;
        self.reduction.resolve_with(stack, choice, x.t, extra)
    }

    /// Solve the last state's equations again for other `extra` forces. M, Phi, the partition
    /// and every factorisation depend on the state only and are kept, so this costs O(n m + k^2)
    /// rather than a new reduction: what a loop between contact forces and multipliers needs.
    /// Call after [`Reducer::accelerations`] or [`Reducer::accelerations_with`].
    pub(crate) fn resolve_with(
        &mut self,
        t: f64,
        extra: &[f64],
    ) -> Result<&Reduced, ConstraintError> {
        self.reduction
            .resolve_with(&self.stack, &self.choice, t, extra)
    }
}
