//! Coordinate partitioning (physics.md 4.3): dependent coordinates u from a pivoted elimination
//! of Phi_q, positions by Newton on Phi, velocities and accelerations from the constraint
//! equations, and the reduced equations M~ v'' = Q~ with the multipliers from the u-rows.
//! Every conditioning measure and rank decision is taken on the units-free Jacobian of
//! [`ScaledJacobian`].

use super::dense;
use super::error::ConstraintError;
use super::partition::{Chooser, Partition};
use super::scaled::{FactoredPhiU, ScaledJacobian};
use super::stack::{ConstrainedSystem, ConstraintStack, MassAndForces};
use model_api::Inputs;
use nalgebra::{DMatrix, DVector};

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

/// Tolerances and bounds of the reduction (see docs/constraints.md).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReducerOptions {
    /// Newton on Phi stops when `max |Phi_i| <= position_tol` (constraint units, m or rad).
    pub position_tol: f64,
    /// Newton iteration limit.
    pub max_iterations: usize,
    /// Look for a better u when the conditioning measure kappa = ||A||_1 est ||A_u^-1||_1 of
    /// the scaled Jacobian A (docs/constraints.md) exceeds this factor times its value at the
    /// last choice ...
    pub repartition_growth: f64,
    /// ... or exceeds this absolute bound, whichever is smaller. When the best partition is
    /// already above this bound, only the growth factor applies (no search on every call).
    pub repartition_condition: f64,
    /// A Phi_u with kappa above this when it is chosen or confirmed (or a full-pivoting pivot
    /// ratio below its inverse) is a singular configuration.
    pub singular_condition: f64,
}

impl ReducerOptions {
    /// Every bound must be a positive number (and the growth factor above 1).
    pub fn check(&self) -> Result<(), ConstraintError> {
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

/// How far the tangent predictor may move a dependent coordinate, in units of its
/// characteristic scale: beyond that its second-order error is no longer small against the
/// Newton tolerance's scale of things and the caller's guess is kept (the integrator's trial
/// states move the dependent coordinates by 1e-6 to 1e-3 of their scale).
const PREDICTION_REACH: f64 = 0.1;

/// Result of a position assembly.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Assembly {
    pub iterations: usize,
    pub residual_norm: f64,
}

/// Outputs of [`Reducer::accelerations`] (buffers owned by the reducer, overwritten each call).
/// With k = nq - (active rows): `m_reduced` is k x k and `q_reduced` has k entries.
#[derive(Debug, Clone)]
pub struct Reduced {
    /// q'' in the model's coordinate order.
    pub qdd: DVector<f64>,
    /// Multipliers, one per constraint row (model rows, then runtime rows), with
    /// `M q'' + Phi_q^T lambda = Q - bias`; zero for an inactive row. For a row
    /// `d . (p - p0)` the force the constraint applies at p is `-lambda d`, so
    /// `lambda = -d . F / |d|^2` (docs/constraints.md).
    pub lambda: DVector<f64>,
    /// M~ (k x k) over the independent coordinates.
    pub m_reduced: DMatrix<f64>,
    /// Q~ (k).
    pub q_reduced: DVector<f64>,
    /// Conditioning measure kappa = ||A||_1 est ||A_u^-1||_1 of the scaled Jacobian at this
    /// state (docs/constraints.md).
    pub condition: f64,
}

/// Counters, for tests and diagnostics.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ReducerStats {
    pub newton_iterations: usize,
    /// Changes of partition forced by degrading conditioning (not the first choice).
    pub repartitions: usize,
    /// Searches for a better partition (each one pivoted elimination of the scaled Jacobian);
    /// a search that finds the current partition best changes nothing.
    pub searches: usize,
    /// Reduced mass matrices formed and factored (P^T M P, B, T, M~, Cholesky): one per new
    /// configuration, none for a change of the rates alone.
    pub mass_reductions: usize,
}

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

/// Workspace of the coordinate-partitioning reduction, sized once per (nq, m) for every row
/// active ("Data" of the Model/Data split; the [`ConstrainedSystem`] is the model). Rows can be
/// switched off and on ([`Reducer::set_active_rows`]) without allocation. The per-step path
/// allocates nothing.
pub struct Reducer {
    options: ReducerOptions,
    n: usize,
    stack: ConstraintStack,
    mf: MassAndForces,
    /// Which rows take part, and a counter of changes to the rows or the coordinate scales.
    active: Vec<bool>,
    layout: u64,
    jac: ScaledJacobian,
    jac_key: Option<(u64, u64)>,
    partition: Partition,
    /// None: no partition yet (or a new choice forced); Some(false): user-set, condition not
    /// measured yet.
    measured: Option<bool>,
    pinned: Vec<bool>,
    chooser: Chooser,
    /// Factors of Phi_u and what they were made from: (Phi_q generation, layout, choices).
    phi_u: FactoredPhiU,
    lu_key: Option<(u64, u64, usize)>,
    /// A candidate partition and its factors, while it is compared with the current one.
    spare: FactoredPhiU,
    cand_dep: Vec<usize>,
    cand_ind: Vec<usize>,
    /// M permuted to the order (u, v), column-major n x n, so that its blocks are contiguous.
    perm: Vec<usize>,
    mp: Vec<f64>,
    /// B = Phi_u^-1 Phi_v and T = M_uv - M_uu B (m x k column-major), a = Phi_u^-1 gamma.
    b: Vec<f64>,
    t_mk: Vec<f64>,
    a: Vec<f64>,
    r_m: Vec<f64>,
    /// Cholesky factor of M~ (k x k, lower triangle).
    chol: Vec<f64>,
    /// What P^T M P, B, T, M~ and its factor were made from ([`Reducer::factors_key`], as
    /// `lu_key`): they depend on the positions alone, and a Jacobian's rate columns change only
    /// the rates.
    positions_key: Option<(u64, u64, usize)>,
    vdd: Vec<f64>,
    rhs_m: Vec<f64>,
    q_backup: Vec<f64>,
    /// `positions_generation` of the last state Newton converged to (the tangent predictor's
    /// base).
    converged_generation: Option<u64>,
    zeros_n: Vec<f64>,
    /// External generalised forces added to Q, and Q - bias + extra.
    extra: Vec<f64>,
    q_total: Vec<f64>,
    /// M~ and Q~ buffers for every other count of active rows (index: active rows), swapped
    /// into `out` when the count changes.
    pool: Vec<(DMatrix<f64>, DVector<f64>)>,
    /// The state-dependent part of the accelerations is ready for `resolve_with`.
    prepared: bool,
    out: Reduced,
    stats: ReducerStats,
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
        let k = n - m;
        let with_capacity = |len: usize, range: std::ops::Range<usize>| {
            let mut v = Vec::with_capacity(n);
            v.extend(range);
            debug_assert_eq!(v.len(), len);
            v
        };
        let mut pool: Vec<(DMatrix<f64>, DVector<f64>)> = (0..=m)
            .map(|ma| (DMatrix::zeros(n - ma, n - ma), DVector::zeros(n - ma)))
            .collect();
        // `out` holds the buffers of the current count (all rows); the pool keeps the others
        let (m_reduced, q_reduced) =
            std::mem::replace(&mut pool[m], (DMatrix::zeros(0, 0), DVector::zeros(0)));
        Ok(Reducer {
            options,
            n,
            stack: ConstraintStack::new(sys),
            mf: MassAndForces::new(n),
            active: vec![true; m],
            layout: 0,
            jac: ScaledJacobian::new(m, n),
            jac_key: None,
            partition: Partition {
                dependent: with_capacity(m, 0..m),
                independent: with_capacity(k, m..n),
                condition_at_choice: f64::INFINITY,
                chosen_at: 0.0,
                choices: 0,
            },
            measured: None,
            pinned: vec![false; n],
            chooser: Chooser::new(m, n),
            phi_u: FactoredPhiU::new(m),
            lu_key: None,
            positions_key: None,
            spare: FactoredPhiU::new(m),
            cand_dep: Vec::with_capacity(n),
            cand_ind: Vec::with_capacity(n),
            perm: Vec::with_capacity(n),
            mp: vec![0.0; n * n],
            b: vec![0.0; m * n],
            t_mk: vec![0.0; m * n],
            a: vec![0.0; m],
            r_m: vec![0.0; m],
            chol: vec![0.0; n * n],
            vdd: vec![0.0; n],
            rhs_m: vec![0.0; m],
            q_backup: vec![0.0; n],
            converged_generation: None,
            zeros_n: vec![0.0; n],
            extra: vec![0.0; n],
            q_total: vec![0.0; n],
            pool,
            prepared: false,
            out: Reduced {
                qdd: DVector::zeros(n),
                lambda: DVector::zeros(m),
                m_reduced,
                q_reduced,
                condition: f64::INFINITY,
            },
            stats: ReducerStats::default(),
        })
    }

    pub fn options(&self) -> &ReducerOptions {
        &self.options
    }
    pub fn partition(&self) -> &Partition {
        &self.partition
    }
    pub fn independent(&self) -> &[usize] {
        &self.partition.independent
    }
    pub fn dependent(&self) -> &[usize] {
        &self.partition.dependent
    }
    pub fn stats(&self) -> ReducerStats {
        self.stats
    }
    /// The last outputs of [`Reducer::accelerations`].
    pub fn reduced(&self) -> &Reduced {
        &self.out
    }
    /// The constraint rows (all of them, active or not) at the last evaluated state.
    pub fn constraints(&self) -> &ConstraintStack {
        &self.stack
    }
    /// The constraint rows (and the sensors they read) at `x`, kept for the reduction there
    /// ([`Reducer::accelerations`] at the same `x` evaluates nothing again).
    pub fn evaluate_constraints(
        &mut self,
        sys: &ConstrainedSystem,
        x: &Inputs,
    ) -> Result<&ConstraintStack, ConstraintError> {
        self.stack.evaluate(sys, x)?;
        Ok(&self.stack)
    }
    /// Which constraint rows take part (all rows, model rows first).
    pub fn active_rows(&self) -> &[bool] {
        &self.active
    }

    /// Free coordinates left by the active rows.
    fn k(&self) -> usize {
        self.n - self.jac.m
    }

    /// Keep these coordinates independent in every future choice (e.g. a driven crank angle).
    /// Forces a new choice at the next call. More pins than free coordinates is an input error.
    pub fn pin_independent(&mut self, coords: &[usize]) -> Result<(), ConstraintError> {
        if let Some(&c) = coords.iter().find(|&&c| c >= self.n) {
            return Err(ConstraintError::InvalidInput {
                what: format!(
                    "pinned coordinate {c} out of range: the model has {}",
                    self.n
                ),
            });
        }
        let distinct = (0..self.n).filter(|j| coords.contains(j)).count();
        if distinct > self.k() {
            return Err(ConstraintError::InvalidInput {
                what: format!(
                    "{distinct} coordinates pinned independent but only {} are free ({} coordinates, {} active constraint rows)",
                    self.k(),
                    self.n,
                    self.jac.m
                ),
            });
        }
        self.pinned.iter_mut().for_each(|p| *p = false);
        for &c in coords {
            self.pinned[c] = true;
        }
        self.measured = None;
        Ok(())
    }

    /// Impose a partition (independent coordinates, k of them). It is kept while its Phi_u stays
    /// within the bounds and replaced automatically afterwards, like a chosen one.
    pub fn set_partition(&mut self, independent: &[usize]) -> Result<(), ConstraintError> {
        let k = self.k();
        let distinct = (0..self.n).filter(|j| independent.contains(j)).count();
        if independent.len() != k || distinct != k || independent.iter().any(|&c| c >= self.n) {
            return Err(ConstraintError::InvalidInput {
                what: format!(
                    "set_partition needs {k} distinct coordinates below {}",
                    self.n
                ),
            });
        }
        let p = &mut self.partition;
        p.dependent.clear();
        p.independent.clear();
        for j in 0..self.n {
            if independent.contains(&j) {
                p.independent.push(j);
            } else {
                p.dependent.push(j);
            }
        }
        // an imposed partition is not a re-partition: `stats.repartitions` counts only the
        // automatic re-choices forced by degrading conditioning
        p.choices += 1;
        self.measured = Some(false);
        Ok(())
    }

    /// Switch constraint rows on and off (`active[i]` for every row, model rows then runtime
    /// rows): a lifted wheel's tread row, a flange row that is not in contact. The buffers were
    /// sized for all rows, so this allocates nothing. An inactive row is still evaluated (the
    /// stack evaluates whole constraints) but takes no part in the reduction, and its
    /// multiplier is 0. Forces a new choice of u at the next call.
    pub fn set_active_rows(&mut self, active: &[bool]) -> Result<(), ConstraintError> {
        let count = active.iter().filter(|&&a| a).count();
        let pins = self.pinned.iter().filter(|&&p| p).count();
        if active.len() != self.active.len() || pins > self.n - count {
            return Err(ConstraintError::InvalidInput {
                what: format!(
                    "set_active_rows needs one flag per row ({} rows, got {}) and must leave room for the {pins} pinned coordinates",
                    self.active.len(),
                    active.len()
                ),
            });
        }
        if active == self.active.as_slice() {
            return Ok(());
        }
        let (old, new) = (self.jac.m, count);
        std::mem::swap(&mut self.out.m_reduced, &mut self.pool[old].0);
        std::mem::swap(&mut self.out.q_reduced, &mut self.pool[old].1);
        std::mem::swap(&mut self.out.m_reduced, &mut self.pool[new].0);
        std::mem::swap(&mut self.out.q_reduced, &mut self.pool[new].1);
        self.active.copy_from_slice(active);
        self.jac.set_active(active);
        self.layout += 1;
        self.measured = None;
        self.prepared = false;
        Ok(())
    }

    /// Characteristic scales of the coordinates: the change of each, in its own units, that
    /// counts as one unit of motion (default 1: a metre, a radian; 1000 for an angle in
    /// milliradians; 1 / L for an angle whose lever arm L turns its rows' metres into radians).
    /// They scale the columns of the Jacobian for the conditioning measure and the choice of u
    /// (docs/constraints.md), so that these do not depend on the coordinates' units.
    pub fn set_coordinate_scales(&mut self, lengths: &[f64]) -> Result<(), ConstraintError> {
        if lengths.len() != self.n || !lengths.iter().all(|l| l.is_finite() && *l > 0.0) {
            return Err(ConstraintError::InvalidInput {
                what: format!(
                    "coordinate scales: {} positive lengths needed, got {lengths:?}",
                    self.n
                ),
            });
        }
        self.jac.col_scale.copy_from_slice(lengths);
        self.layout += 1;
        self.measured = None;
        self.prepared = false;
        Ok(())
    }

    /// What the factors of Phi_u and the position-only parts of the reduction are made from:
    /// (Phi_q's generation, layout, partition choice).
    fn factors_key(&self) -> (u64, u64, usize) {
        (
            self.stack.positions_generation,
            self.layout,
            self.partition.choices,
        )
    }

    /// The scaled Jacobian of the evaluated Phi_q (kept while the positions and the layout are).
    fn load_jacobian(&mut self) {
        let key = (self.stack.positions_generation, self.layout);
        if self.jac_key != Some(key) {
            self.jac.load(&self.stack.phi_q);
            self.jac_key = Some(key);
        }
    }

    /// Factor Phi_u of the current partition (kept while Phi_q, the layout and the partition
    /// are); returns kappa.
    fn factor_current(&mut self) -> f64 {
        self.load_jacobian();
        let key = self.factors_key();
        if self.lu_key != Some(key) {
            self.phi_u.factor(&self.jac, &self.partition.dependent);
            self.lu_key = Some(key);
        }
        self.phi_u.condition
    }

    /// The pivoted elimination of the scaled Jacobian into the candidate buffers.
    fn search(&mut self, t: f64) -> Result<(), ConstraintError> {
        self.stats.searches += 1;
        let rank_tol = 1.0 / self.options.singular_condition;
        let jac = &self.jac;
        self.chooser
            .choose(
                jac,
                &self.pinned,
                rank_tol,
                &mut self.cand_dep,
                &mut self.cand_ind,
            )
            .map_err(|d| ConstraintError::Singular {
                t,
                equations: d.equations.iter().map(|&i| jac.rows[i]).collect(),
                condition: d.condition,
            })
    }

    /// Make the candidate the partition, with its factors (already in `spare` if `factored`).
    fn adopt_candidate(&mut self, factored: bool) -> f64 {
        let changed = self.partition.choices > 0 && self.cand_dep != self.partition.dependent;
        std::mem::swap(&mut self.partition.dependent, &mut self.cand_dep);
        std::mem::swap(&mut self.partition.independent, &mut self.cand_ind);
        self.partition.choices += 1;
        if changed {
            self.stats.repartitions += 1;
        }
        if factored {
            std::mem::swap(&mut self.phi_u, &mut self.spare);
            self.lu_key = Some(self.factors_key());
        }
        self.factor_current()
    }

    /// Record `cond` as the baseline of the partition in use, unless it is singular.
    fn settle(&mut self, t: f64, cond: f64) -> Result<f64, ConstraintError> {
        if cond > self.options.singular_condition {
            return Err(self.singular_error(t, cond));
        }
        self.partition.condition_at_choice = cond;
        self.partition.chosen_at = t;
        self.measured = Some(true);
        Ok(cond)
    }

    /// A first (or forced) choice of u.
    fn choose(&mut self, t: f64) -> Result<f64, ConstraintError> {
        self.load_jacobian();
        self.search(t)?;
        let cond = self.adopt_candidate(false);
        self.settle(t, cond)
    }

    /// The current partition has degraded to `cond`: switch only to a better one.
    fn improve(&mut self, t: f64, cond: f64) -> Result<f64, ConstraintError> {
        self.search(t)?;
        if self.cand_dep == self.partition.dependent {
            // the current partition is the best the chooser knows: a new baseline, no change
            return self.settle(t, cond);
        }
        let candidate = self.spare.factor(&self.jac, &self.cand_dep);
        if candidate < cond {
            let cond = self.adopt_candidate(true);
            self.settle(t, cond)
        } else {
            self.settle(t, cond)
        }
    }

    /// Cold path: name the rows of an ill-conditioned Phi_u.
    fn singular_error(&self, t: f64, condition: f64) -> ConstraintError {
        ConstraintError::Singular {
            t,
            equations: self.phi_u.dependent_rows(&self.jac),
            condition,
        }
    }

    /// Keep the partition or look for a better one (physics.md 4.3; bounds in
    /// [`ReducerOptions`]), leaving Phi_u factored. Needs `self.stack` evaluated at the current
    /// state.
    fn refresh_partition(&mut self, t: f64) -> Result<f64, ConstraintError> {
        let measured = match self.measured {
            None => return self.choose(t),
            Some(measured) => measured,
        };
        let cond = self.factor_current();
        let o = &self.options;
        let bound = if !measured {
            // a user-imposed partition: accept it unless it is already poor
            o.repartition_condition
        } else if self.partition.condition_at_choice < o.repartition_condition {
            (o.repartition_growth * self.partition.condition_at_choice).min(o.repartition_condition)
        } else {
            // the best partition is above the absolute bound: only further growth counts
            o.repartition_growth * self.partition.condition_at_choice
        };
        if cond <= bound {
            if !measured {
                return self.settle(t, cond);
            }
            return Ok(cond);
        }
        self.improve(t, cond)
    }

    /// max |Phi_i| over the active rows.
    fn residual(&self) -> f64 {
        let phi = &self.stack.phi;
        self.jac
            .rows
            .iter()
            .fold(0.0f64, |a, &r| a.max(phi[r].abs()))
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
        let zeros = std::mem::take(&mut self.zeros_n);
        let result = self.newton(sys, q, &zeros, at);
        self.zeros_n = zeros;
        result
    }

    /// Newton with the constraints evaluated at (q, qd): the rates do not change Phi or Phi_q,
    /// and evaluating with the caller's rates lets the velocity assembly reuse the last
    /// evaluation (one constraint evaluation per state).
    fn newton(
        &mut self,
        sys: &ConstrainedSystem,
        q: &mut [f64],
        qd: &[f64],
        at: &TimeInputs,
    ) -> Result<Assembly, ConstraintError> {
        self.prepared = false;
        self.q_backup.copy_from_slice(q);
        self.predict_dependent(q, at.t, at.params);
        let result = self.newton_iterations(sys, q, qd, at);
        match result {
            Ok(_) => self.converged_generation = Some(self.stack.positions_generation),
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
    fn predict_dependent(&mut self, q: &mut [f64], t: f64, params: &[f64]) {
        let key = (self.stack.positions_generation, self.layout);
        if self.converged_generation != Some(key.0)
            || self.jac_key != Some(key)
            || self.lu_key != Some(self.factors_key())
        {
            return;
        }
        let Some((q0, t0)) = self.stack.evaluated_positions(params) else {
            return;
        };
        let (ma, st, dt) = (self.jac.m, &self.stack, t - t0);
        for (v, &r) in self.rhs_m[..ma].iter_mut().zip(&self.jac.rows) {
            let mut s = -st.phi_t[r] * dt;
            for &j in &self.partition.independent {
                s -= st.phi_q[(r, j)] * (q[j] - q0[j]);
            }
            *v = s;
        }
        let dep = &self.partition.dependent;
        self.phi_u.solve(&self.jac, dep, &mut self.rhs_m);
        let scales = &self.jac.col_scale;
        let reach = dep
            .iter()
            .zip(&self.rhs_m[..ma])
            .fold(0.0f64, |a, (&j, du)| a.max((du / scales[j]).abs()));
        if reach <= PREDICTION_REACH {
            for (du, &j) in self.rhs_m[..ma].iter().zip(dep) {
                q[j] = q0[j] + du;
            }
        }
    }

    fn newton_iterations(
        &mut self,
        sys: &ConstrainedSystem,
        q: &mut [f64],
        qd: &[f64],
        at: &TimeInputs,
    ) -> Result<Assembly, ConstraintError> {
        let t = at.t;
        let mut watch = DivergenceWatch::default();
        for it in 0..=self.options.max_iterations {
            self.stack.evaluate_to_velocity(sys, &at.at(&*q, qd))?;
            let residual = self.residual();
            if residual <= self.options.position_tol {
                return Ok(Assembly {
                    iterations: it,
                    residual_norm: residual,
                });
            }
            if it == self.options.max_iterations {
                return Err(ConstraintError::not_converged(t, residual, it));
            }
            let cond = if it == 0 {
                self.refresh_partition(t)?
            } else {
                self.factor_current()
            };
            if !cond.is_finite() {
                return Err(self.singular_error(t, cond));
            }
            let step = self.newton_step(q);
            self.stats.newton_iterations += 1;
            if watch.diverging(step) || !q.iter().all(|v| v.is_finite()) {
                return Err(ConstraintError::diverged(t, residual, it + 1));
            }
        }
        unreachable!("the loop returns at its last iteration")
    }

    /// One Newton correction `Phi_u du = -Phi` applied to q; returns its size in units of the
    /// coordinates' characteristic lengths.
    fn newton_step(&mut self, q: &mut [f64]) -> f64 {
        let ma = self.jac.m;
        for (v, &r) in self.rhs_m[..ma].iter_mut().zip(&self.jac.rows) {
            *v = -self.stack.phi[r];
        }
        let dep = &self.partition.dependent;
        self.phi_u.solve(&self.jac, dep, &mut self.rhs_m);
        let mut step = 0.0f64;
        for (du, &j) in self.rhs_m[..ma].iter().zip(dep) {
            q[j] += du;
            step = step.max((du / self.jac.col_scale[j]).abs());
        }
        step
    }

    /// Dependent rates from `Phi_u u' = -Phi_v v' - Phi_t`, the independent rates held fixed.
    pub fn assemble_velocities(
        &mut self,
        sys: &ConstrainedSystem,
        q: &[f64],
        qd: &mut [f64],
        at: &TimeInputs,
    ) -> Result<(), ConstraintError> {
        self.prepared = false;
        self.stack.evaluate_to_velocity(sys, &at.at(q, qd))?;
        let cond = self.refresh_partition(at.t)?;
        if !cond.is_finite() {
            return Err(self.singular_error(at.t, cond));
        }
        let ma = self.jac.m;
        let st = &self.stack;
        for (v, &r) in self.rhs_m[..ma].iter_mut().zip(&self.jac.rows) {
            let mut s = -st.phi_t[r];
            for &j in &self.partition.independent {
                s -= st.phi_q[(r, j)] * qd[j];
            }
            *v = s;
        }
        let dep = &self.partition.dependent;
        self.phi_u.solve(&self.jac, dep, &mut self.rhs_m);
        for (v, &j) in self.rhs_m[..ma].iter().zip(dep) {
            qd[j] = *v;
        }
        Ok(())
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
        let a = self.newton(sys, q, qd, at)?;
        self.assemble_velocities(sys, q, qd, at)?;
        Ok(a)
    }

    /// Accelerations at an assembled state: M~ v'' = Q~ (physics.md 4.3), u'' from gamma and the
    /// multipliers from the u-rows, `Phi_u^T lambda = Q_u - M_uu u'' - M_uv v''`.
    pub fn accelerations(
        &mut self,
        sys: &ConstrainedSystem,
        x: &Inputs,
    ) -> Result<&Reduced, ConstraintError> {
        self.prepare(sys, x)?;
        self.extra.fill(0.0);
        self.solve(x.t)
    }

    /// [`Reducer::accelerations`] with `extra` generalised forces added to Q: external loads
    /// the model does not hold, such as wheel-rail contact forces mapped as J^T F.
    pub fn accelerations_with(
        &mut self,
        sys: &ConstrainedSystem,
        x: &Inputs,
        extra: &[f64],
    ) -> Result<&Reduced, ConstraintError> {
        self.prepare(sys, x)?;
        self.resolve_with(x.t, extra)
    }

    /// Solve the last state's equations again for other `extra` forces. M, Phi, the partition
    /// and every factorisation depend on the state only and are kept, so this costs O(n m + k^2)
    /// rather than a new reduction: what a loop between contact forces and multipliers needs.
    /// Call after [`Reducer::accelerations`] or [`Reducer::accelerations_with`].
    pub fn resolve_with(&mut self, t: f64, extra: &[f64]) -> Result<&Reduced, ConstraintError> {
        if extra.len() != self.n || !self.prepared {
            return Err(ConstraintError::InvalidInput {
                what: format!(
                    "resolve_with needs {} extra forces after a prepared state (got {}, prepared: {})",
                    self.n,
                    extra.len(),
                    self.prepared
                ),
            });
        }
        self.extra.copy_from_slice(extra);
        self.solve(t)
    }

    /// The state-dependent part: constraints, M and Q, partition, B = Phi_u^-1 Phi_v,
    /// a = Phi_u^-1 gamma, T = M_uv - M_uu B, M~ and its Cholesky factor (all but a and Q kept
    /// while the positions are).
    fn prepare(&mut self, sys: &ConstrainedSystem, x: &Inputs) -> Result<(), ConstraintError> {
        let t = x.t;
        self.prepared = false;
        self.stack.evaluate(sys, x)?;
        self.mf.evaluate(sys.model, x)?;
        let cond = self.refresh_partition(t)?;
        if !cond.is_finite() {
            return Err(self.singular_error(t, cond));
        }
        self.out.condition = cond;
        let key = self.factors_key();
        if self.positions_key != Some(key) {
            self.positions_key = None;
            self.permute_mass();
            self.eliminate();
            self.reduce_mass();
            let k = self.k();
            if let Err(pivot) = dense::cholesky(&mut self.chol[..k * k], k) {
                return Err(ConstraintError::MassNotPositiveDefinite { t, pivot });
            }
            self.positions_key = Some(key);
            self.stats.mass_reductions += 1;
        }
        self.eliminate_gamma();
        self.prepared = true;
        Ok(())
    }

    /// `mp = P^T M P` with P ordering the coordinates as (u, v).
    fn permute_mass(&mut self) {
        let n = self.n;
        self.perm.clear();
        self.perm.extend_from_slice(&self.partition.dependent);
        self.perm.extend_from_slice(&self.partition.independent);
        let mass = self.mf.mass.as_slice();
        for (c, &pc) in self.perm.iter().enumerate() {
            let src = &mass[pc * n..(pc + 1) * n];
            for (dst, &pr) in self.mp[c * n..(c + 1) * n].iter_mut().zip(&self.perm) {
                *dst = src[pr];
            }
        }
    }

    /// a = Phi_u^-1 gamma (the rates' part of the elimination).
    fn eliminate_gamma(&mut self) {
        let ma = self.jac.m;
        for (v, &r) in self.a[..ma].iter_mut().zip(&self.jac.rows) {
            *v = self.stack.gamma[r];
        }
        self.phi_u
            .solve(&self.jac, &self.partition.dependent, &mut self.a);
    }

    /// B = Phi_u^-1 Phi_v and T = M_uv - M_uu B (both m x k column-major).
    fn eliminate(&mut self) {
        let (n, ma, k) = (self.n, self.jac.m, self.k());
        let (jac, dep) = (&self.jac, &self.partition.dependent);
        for (c, &j) in self.partition.independent.iter().enumerate() {
            // the column of Phi_v in constraint units, then Phi_u^-1 of it
            let col = &mut self.b[c * ma..(c + 1) * ma];
            for (v, &r) in col.iter_mut().zip(&jac.rows) {
                *v = self.stack.phi_q[(r, j)];
            }
            self.phi_u.solve(jac, dep, col);
        }
        for c in 0..k {
            let tc = &mut self.t_mk[c * ma..(c + 1) * ma];
            tc.copy_from_slice(&self.mp[(ma + c) * n..(ma + c) * n + ma]);
            for j in 0..ma {
                let bjc = self.b[c * ma + j];
                dense::axpy_neg(tc, bjc, &self.mp[j * n..j * n + ma]);
            }
        }
    }

    /// M~ = M_vv - M_vu B - B^T T, the lower triangle into the Cholesky buffer and the whole
    /// (symmetric) matrix into the output.
    fn reduce_mass(&mut self) {
        let (n, ma, k) = (self.n, self.jac.m, self.k());
        for c in 0..k {
            let (bc, tc) = (
                &self.b[c * ma..(c + 1) * ma],
                &self.t_mk[c * ma..(c + 1) * ma],
            );
            for r in c..k {
                // M_vu[r, :] is column (m + r) of the permuted M read over its u rows
                let mvu_r = &self.mp[(ma + r) * n..(ma + r) * n + ma];
                let br = &self.b[r * ma..(r + 1) * ma];
                let s = self.mp[(ma + c) * n + ma + r] - dense::dot(mvu_r, bc) - dense::dot(br, tc);
                self.chol[c * k + r] = s;
                self.out.m_reduced[(r, c)] = s;
                self.out.m_reduced[(c, r)] = s;
            }
        }
    }

    /// The Q-dependent part, for Q = forces - bias + extra: r = Q_u - M_uu a,
    /// Q~ = Q_v - M_vu a - B^T r, v'' from the Cholesky factor, u'' = a - B v'', and lambda.
    fn solve(&mut self, t: f64) -> Result<&Reduced, ConstraintError> {
        let (n, ma, k) = (self.n, self.jac.m, self.k());
        for ((qt, f), e) in self
            .q_total
            .iter_mut()
            .zip(self.mf.rhs.iter())
            .zip(&self.extra)
        {
            *qt = f + e;
        }
        let (mp, perm, a) = (&self.mp, &self.perm, &self.a[..ma]);
        // r = Q_u - M_uu a (M_uu is symmetric: row i is column i)
        for i in 0..ma {
            self.r_m[i] = self.q_total[perm[i]] - dense::dot(&mp[i * n..i * n + ma], a);
        }
        for r in 0..k {
            let mvu_r = &mp[(ma + r) * n..(ma + r) * n + ma];
            let br = &self.b[r * ma..(r + 1) * ma];
            let s =
                self.q_total[perm[ma + r]] - dense::dot(mvu_r, a) - dense::dot(br, &self.r_m[..ma]);
            self.out.q_reduced[r] = s;
            self.vdd[r] = s;
        }
        dense::cholesky_solve(&self.chol[..k * k], k, &mut self.vdd);
        // u'' = a - B v''.
        self.rhs_m[..ma].copy_from_slice(a);
        for c in 0..k {
            dense::axpy_neg(
                &mut self.rhs_m[..ma],
                self.vdd[c],
                &self.b[c * ma..(c + 1) * ma],
            );
        }
        for (i, &j) in perm.iter().enumerate() {
            self.out.qdd[j] = if i < ma {
                self.rhs_m[i]
            } else {
                self.vdd[i - ma]
            };
        }
        // Phi_u^T lambda = Q_u - M_u. q'' (M symmetric: row u_i is column u_i).
        let mass = self.mf.mass.as_slice();
        for (i, &u) in self.partition.dependent.iter().enumerate() {
            self.rhs_m[i] =
                self.q_total[u] - dense::dot(&mass[u * n..(u + 1) * n], self.out.qdd.as_slice());
        }
        self.phi_u
            .solve_transpose(&self.jac, &self.partition.dependent, &mut self.rhs_m);
        self.out.lambda.fill(0.0);
        for (v, &r) in self.rhs_m[..ma].iter().zip(&self.jac.rows) {
            self.out.lambda[r] = *v;
        }
        if !(dense::all_finite(self.out.qdd.as_slice())
            && dense::all_finite(self.out.lambda.as_slice()))
        {
            return Err(ConstraintError::NonFinite {
                t,
                what: "reduced accelerations",
            });
        }
        Ok(&self.out)
    }
}
