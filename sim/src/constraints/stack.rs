//! The full constraint set of a run: the model's compiled constraints followed by the runtime
//! ones, evaluated into one set of nalgebra buffers sized once.

use super::dense::all_finite;
use super::error::ConstraintError;
use super::runtime::{ConstraintContext, ConstraintRows, Level, RuntimeConstraint};
use model_api::{ConstraintEval, Dynamics, Inputs, SensorKinematics};
use nalgebra::{DMatrix, DVector};

/// The immutable part of a constrained run: the model and the runtime constraints appended to its
/// own (the "Model" of the Model/Data split; the reducer's buffers are the "Data").
#[derive(Clone, Copy)]
pub struct ConstrainedSystem<'a> {
    pub(crate) model: &'a dyn Dynamics,
    pub(crate) runtime: &'a [&'a dyn RuntimeConstraint],
}

impl<'a> ConstrainedSystem<'a> {
    pub fn new(model: &'a dyn Dynamics) -> Self {
        ConstrainedSystem {
            model,
            runtime: &[],
        }
    }
    pub fn with_runtime(model: &'a dyn Dynamics, runtime: &'a [&'a dyn RuntimeConstraint]) -> Self {
        ConstrainedSystem { model, runtime }
    }
    pub(crate) fn nq(&self) -> usize {
        self.model.info().nq()
    }
    /// Checks the runtime constraints against the model (see [`RuntimeConstraint::check`]).
    pub(crate) fn check(&self) -> Result<(), ConstraintError> {
        let info = self.model.info();
        for c in self.runtime {
            c.check(info)
                .map_err(|what| ConstraintError::InvalidInput { what })?;
        }
        Ok(())
    }
    /// Total number of constraint equations: model rows, then runtime rows.
    pub(crate) fn constraint_count(&self) -> usize {
        self.model.constraint_count() + self.runtime.iter().map(|c| c.count()).sum::<usize>()
    }
}

/// The inputs of the last evaluation, in buffers sized once: the equations are pure functions
/// of their inputs, so an evaluation at the same inputs is skipped, and a change that leaves
/// the positions alone (q, t, driven values, parameters) leaves Phi_q and its factors valid.
#[derive(Debug)]
struct LastInputs {
    valid: bool,
    /// How far the evaluation at these inputs went.
    level: Level,
    q: Vec<f64>,
    qd: Vec<f64>,
    t: f64,
    driven: Vec<[f64; 3]>,
    params: Vec<f64>,
}

impl LastInputs {
    fn with_capacity(n: usize, nd: usize, np: usize) -> Self {
        let (q, qd) = (Vec::with_capacity(n), Vec::with_capacity(n));
        LastInputs {
            valid: false,
            level: Level::Velocity,
            q,
            qd,
            t: 0.0,
            driven: Vec::with_capacity(nd),
            params: Vec::with_capacity(np),
        }
    }
    fn same_positions(&self, x: &Inputs) -> bool {
        let driven_values = self.driven.len() == x.driven.len()
            && self.driven.iter().zip(x.driven).all(|(a, b)| a[0] == b[0]);
        self.valid && self.q == x.q && self.t == x.t && driven_values && self.params == x.params
    }
    /// The same positions and the same rates of the prescribed motion: Phi, Phi_q and Phi_t
    /// do not depend on anything else.
    fn same_configuration(&self, x: &Inputs) -> bool {
        let driven_rates = self.driven.iter().zip(x.driven).all(|(a, b)| a[1] == b[1]);
        self.same_positions(x) && driven_rates
    }
    fn same(&self, x: &Inputs) -> bool {
        self.same_positions(x) && self.qd == x.qd && self.driven == x.driven
    }
    /// The last evaluation was at `x` and went to `level` at least.
    fn covers(&self, x: &Inputs, level: Level) -> bool {
        self.level >= level && self.same(x)
    }
    fn store(&mut self, x: &Inputs, level: Level) {
        let refill = |v: &mut Vec<f64>, s: &[f64]| {
            v.clear();
            v.extend_from_slice(s);
        };
        refill(&mut self.q, x.q);
        refill(&mut self.qd, x.qd);
        refill(&mut self.params, x.params);
        self.driven.clear();
        self.driven.extend_from_slice(x.driven);
        self.t = x.t;
        self.level = level;
        self.valid = true;
    }
}

/// Evaluated constraints `Phi, Phi_q, Phi_t, gamma` of a [`ConstrainedSystem`] (all rows).
pub struct ConstraintStack {
    pub(crate) n: usize,
    pub(crate) m: usize,
    m_model: usize,
    model_eval: ConstraintEval,
    rt_phi: Vec<f64>,
    rt_phi_q: Vec<f64>,
    rt_phi_t: Vec<f64>,
    rt_gamma: Vec<f64>,
    sensors: Vec<SensorKinematics>,
    pub phi: DVector<f64>,
    pub phi_q: DMatrix<f64>,
    pub(crate) phi_t: DVector<f64>,
    pub(crate) gamma: DVector<f64>,
    last: LastInputs,
    /// Changes whenever Phi_q may have changed (new positions, or a failed evaluation): what a
    /// factorisation of Phi_q's columns is keyed on.
    pub(crate) positions_generation: u64,
}

impl ConstraintStack {
    pub(crate) fn new(sys: &ConstrainedSystem) -> Self {
        let n = sys.nq();
        let m_model = sys.model.constraint_count();
        let m = sys.constraint_count();
        let m_rt = m - m_model;
        let needs_sensors = sys.runtime.iter().any(|c| c.uses_sensors());
        let ns = if needs_sensors {
            sys.model.info().sensors.len()
        } else {
            0
        };
        ConstraintStack {
            n,
            m,
            m_model,
            model_eval: ConstraintEval::new(m_model, n),
            rt_phi: vec![0.0; m_rt],
            rt_phi_q: vec![0.0; m_rt * n],
            rt_phi_t: vec![0.0; m_rt],
            rt_gamma: vec![0.0; m_rt],
            sensors: (0..ns).map(|_| SensorKinematics::new(n)).collect(),
            phi: DVector::zeros(m),
            phi_q: DMatrix::zeros(m, n),
            phi_t: DVector::zeros(m),
            gamma: DVector::zeros(m),
            last: LastInputs::with_capacity(
                n,
                sys.model.info().driven.len(),
                sys.model.info().parameters.len(),
            ),
            positions_generation: 0,
        }
    }

    /// The sensors of the last evaluation if it was a whole one at `x` (empty when no runtime
    /// constraint reads sensors): a caller that needs them at that state need not evaluate them
    /// again.
    pub(crate) fn sensors_at(&self, x: &Inputs) -> Option<&[SensorKinematics]> {
        (self.last.covers(x, Level::Acceleration) && !self.sensors.is_empty())
            .then_some(&self.sensors[..])
    }

    /// Positions and time of the last evaluation, if it succeeded and had these parameters:
    /// the state that `phi_q` and `phi_t` belong to.
    pub(crate) fn evaluated_positions(&self, params: &[f64]) -> Option<(&[f64], f64)> {
        (self.last.valid && self.last.params == params).then_some((&self.last.q[..], self.last.t))
    }

    /// Evaluate every row at `x`, `gamma` too (nothing to do if `x` is the last evaluation's
    /// inputs). Allocates nothing.
    pub(crate) fn evaluate(
        &mut self,
        sys: &ConstrainedSystem,
        x: &Inputs,
    ) -> Result<(), ConstraintError> {
        self.evaluate_to(sys, x, Level::Acceleration)
    }

    /// Evaluate `Phi`, `Phi_q` and `Phi_t` at `x`, what an assembly reads; `gamma` is NaN
    /// after it unless the last evaluation was a whole one at `x`. The generated kernels of
    /// this level leave out the velocity products (a third to a half of the work).
    pub(crate) fn evaluate_to_velocity(
        &mut self,
        sys: &ConstrainedSystem,
        x: &Inputs,
    ) -> Result<(), ConstraintError> {
        self.evaluate_to(sys, x, Level::Velocity)
    }

    fn evaluate_to(
        &mut self,
        sys: &ConstrainedSystem,
        x: &Inputs,
        level: Level,
    ) -> Result<(), ConstraintError> {
        if self.last.covers(x, level) {
            return Ok(());
        }
        // Only the rates changed: Phi, Phi_q and Phi_t stand, the rest follows the rates.
        let rates_only = self.last.same_configuration(x);
        if rates_only && level == Level::Velocity {
            self.gamma.fill(f64::NAN);
            self.last.store(x, level);
            return Ok(());
        }
        if !self.last.same_positions(x) {
            self.positions_generation += 1;
        }
        self.last.valid = false;
        let result = self.compute(sys, x, level, rates_only);
        match result {
            Ok(()) => self.last.store(x, level),
            Err(_) => self.positions_generation += 1,
        }
        result
    }

    /// The rows at `x` to `level`; with `rates_only` (the last evaluation had x's
    /// configuration) only what depends on the rates.
    fn compute(
        &mut self,
        sys: &ConstrainedSystem,
        x: &Inputs,
        level: Level,
        rates_only: bool,
    ) -> Result<(), ConstraintError> {
        let whole = level == Level::Acceleration;
        let (n, mm) = (self.n, self.m_model);
        if sys.constraint_count() != self.m || sys.nq() != n {
            return Err(ConstraintError::InvalidInput {
                what: format!(
                    "constraint set changed size: workspace {} x {}, system {} x {}",
                    self.m,
                    n,
                    sys.constraint_count(),
                    sys.nq()
                ),
            });
        }
        if mm > 0 {
            match (whole, rates_only) {
                (true, true) => sys.model.constraint_gamma(x, &mut self.model_eval),
                (true, false) => sys.model.constraints(x, &mut self.model_eval),
                (false, _) => sys.model.constraints_to_velocity(x, &mut self.model_eval),
            }
            let e = &self.model_eval;
            if !rates_only {
                self.phi.as_mut_slice()[..mm].copy_from_slice(&e.phi[..mm]);
                self.phi_t.as_mut_slice()[..mm].copy_from_slice(&e.phi_t[..mm]);
                rows_into(&mut self.phi_q, 0, &e.phi_q[..mm * n]);
            }
            self.gamma.as_mut_slice()[..mm].copy_from_slice(&e.gamma[..mm]);
        }
        if !sys.runtime.is_empty() {
            if !self.sensors.is_empty() {
                match (whole, rates_only) {
                    (true, true) => sys.model.sensor_rates(x, &mut self.sensors),
                    (true, false) => sys.model.sensors(x, &mut self.sensors),
                    (false, _) => sys.model.sensors_to_velocity(x, &mut self.sensors),
                }
            }
            let ctx = ConstraintContext {
                model: sys.model,
                x,
                sensors: &self.sensors,
                level,
                rates_only,
            };
            let mut r0 = 0;
            for c in sys.runtime {
                let k = c.count();
                c.eval(
                    &ctx,
                    ConstraintRows {
                        phi: &mut self.rt_phi[r0..r0 + k],
                        phi_q: &mut self.rt_phi_q[r0 * n..(r0 + k) * n],
                        phi_t: &mut self.rt_phi_t[r0..r0 + k],
                        gamma: &mut self.rt_gamma[r0..r0 + k],
                    },
                );
                r0 += k;
            }
            let rows = mm..mm + r0;
            if !rates_only {
                self.phi.as_mut_slice()[rows.clone()].copy_from_slice(&self.rt_phi[..r0]);
                self.phi_t.as_mut_slice()[rows.clone()].copy_from_slice(&self.rt_phi_t[..r0]);
                rows_into(&mut self.phi_q, mm, &self.rt_phi_q[..r0 * n]);
            }
            self.gamma.as_mut_slice()[rows].copy_from_slice(&self.rt_gamma[..r0]);
        }
        if !whole {
            // Not of this state: a reader that should have asked for a whole evaluation sees NaN.
            self.gamma.fill(f64::NAN);
        }
        let rows_finite = rates_only
            || (all_finite(self.phi.as_slice())
                && all_finite(self.phi_q.as_slice())
                && all_finite(self.phi_t.as_slice()));
        if !(rows_finite && (!whole || all_finite(self.gamma.as_slice()))) {
            return Err(ConstraintError::NonFinite {
                t: x.t,
                what: "constraints",
            });
        }
        Ok(())
    }
}

/// Rows of `src` (row-major, `dst.ncols()` wide) into `dst` from row `first` on.
fn rows_into(dst: &mut DMatrix<f64>, first: usize, src: &[f64]) {
    let (m, n) = dst.shape();
    let dst = dst.as_mut_slice();
    for (r, row) in src.chunks_exact(n).enumerate() {
        // column-major: entry (i, j) at j m + i
        for (j, &v) in row.iter().enumerate() {
            dst[j * m + first + r] = v;
        }
    }
}

/// Mass matrix and right-hand side `Q - bias` of a model at a state, in nalgebra buffers.
pub struct MassAndForces {
    pub(crate) mass: DMatrix<f64>,
    /// `Q - bias` (physics.md 4.3 calls it Q).
    pub(crate) rhs: DVector<f64>,
    bias: Vec<f64>,
    forces: Vec<f64>,
}

impl MassAndForces {
    pub(crate) fn new(n: usize) -> Self {
        MassAndForces {
            mass: DMatrix::zeros(n, n),
            rhs: DVector::zeros(n),
            bias: vec![0.0; n],
            forces: vec![0.0; n],
        }
    }

    pub(crate) fn evaluate(
        &mut self,
        model: &dyn Dynamics,
        x: &Inputs,
    ) -> Result<(), ConstraintError> {
        // M is symmetric with both triangles written, so its row-major layout is nalgebra's
        // column-major one: the model writes straight into the matrix.
        model.mass_matrix_and_bias(x, self.mass.as_mut_slice(), &mut self.bias);
        model.forces(x, &mut self.forces);
        for ((r, f), b) in self.rhs.iter_mut().zip(&self.forces).zip(&self.bias) {
            *r = f - b;
        }
        if !(all_finite(self.mass.as_slice()) && all_finite(self.rhs.as_slice())) {
            return Err(ConstraintError::NonFinite {
                t: x.t,
                what: "mass matrix or forces",
            });
        }
        Ok(())
    }
}
