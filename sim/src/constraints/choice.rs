//! The first of the reducer's three parts: the choice of the dependent coordinates u and when
//! to choose them again (physics.md 4.3, docs/constraints.md). It owns the scaled Jacobian of
//! the active rows and the factors of its Phi_u, which the assembly and the reduction solve
//! with; every conditioning measure and rank decision is taken on them.

use super::cache::{Cached, Depends, Generation};
use super::error::ConstraintError;
use super::partition::{Chooser, Partition};
use super::reducer::ReducerOptions;
use super::scaled::{FactoredPhiU, ScaledJacobian};
use super::stack::ConstraintStack;

/// The bounds of [`ReducerOptions`] the choice applies.
#[derive(Debug, Clone, Copy)]
struct Bounds {
    growth: f64,
    condition: f64,
    singular: f64,
}

/// What the current partition's conditioning is compared with.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Baseline {
    /// No partition yet, or a new choice forced (pins, rows or scales changed).
    Unchosen,
    /// Imposed by the caller, its kappa not measured yet.
    Imposed,
    /// `condition_at_choice` is the kappa of this partition when it was chosen or confirmed.
    Measured,
}

/// The partition, its pins, the Jacobian's layout (active rows and coordinate scales), and the
/// factors of Phi_u. Sized once for every row active; allocates nothing after.
pub(super) struct PartitionChoice {
    bounds: Bounds,
    n: usize,
    partition: Partition,
    baseline: Baseline,
    pinned: Vec<bool>,
    active: Vec<bool>,
    /// Counts the changes of the rows or the coordinate scales ([`Generation::layout`]).
    layout: u64,
    chooser: Chooser,
    jac: Cached<ScaledJacobian>,
    phi_u: Cached<FactoredPhiU>,
    /// A candidate partition and its factors, while it is compared with the current one.
    spare: FactoredPhiU,
    candidate_dependent: Vec<usize>,
    candidate_independent: Vec<usize>,
    /// [`super::ReducerStats::searches`] and [`super::ReducerStats::repartitions`].
    pub(crate) searches: usize,
    pub(crate) repartitions: usize,
}

impl PartitionChoice {
    /// For `m` rows over `n` coordinates (m < n), every row active.
    pub(crate) fn new(m: usize, n: usize, options: &ReducerOptions) -> Self {
        let with_capacity = |range: std::ops::Range<usize>| {
            let mut v = Vec::with_capacity(n);
            v.extend(range);
            v
        };
        PartitionChoice {
            bounds: Bounds {
                growth: options.repartition_growth,
                condition: options.repartition_condition,
                singular: options.singular_condition,
            },
            n,
            partition: Partition {
                dependent: with_capacity(0..m),
                independent: with_capacity(m..n),
                condition_at_choice: f64::INFINITY,
                chosen_at: 0.0,
                choices: 0,
            },
            baseline: Baseline::Unchosen,
            pinned: vec![false; n],
            active: vec![true; m],
            layout: 0,
            chooser: Chooser::new(m, n),
            jac: Cached::new(ScaledJacobian::new(m, n), Depends::Layout),
            phi_u: Cached::new(FactoredPhiU::new(m), Depends::Partition),
            spare: FactoredPhiU::new(m),
            candidate_dependent: Vec::with_capacity(n),
            candidate_independent: Vec::with_capacity(n),
            searches: 0,
            repartitions: 0,
        }
    }

    pub(crate) fn partition(&self) -> &Partition {
        &self.partition
    }
    /// The scaled Jacobian: its active rows and coordinate scales at any time, its entries
    /// those of the last factorisation.
    pub(crate) fn jac(&self) -> &ScaledJacobian {
        &self.jac
    }
    /// Active rows.
    pub(crate) fn rows(&self) -> usize {
        self.jac.m
    }
    /// Free coordinates left by the active rows.
    pub(crate) fn free(&self) -> usize {
        self.n - self.jac.m
    }
    /// The current inputs of the cache: the stack's positions, the layout, the partition.
    pub(crate) fn now(&self, stack: &ConstraintStack) -> Generation {
        Generation {
            positions: stack.positions_generation,
            layout: self.layout,
            partition: self.partition.choices,
        }
    }
    /// Phi_u is factored at the stack's last evaluation, for the current partition.
    pub(crate) fn factors_current(&self, stack: &ConstraintStack) -> bool {
        let now = self.now(stack);
        self.jac.is_current(now) && self.phi_u.is_current(now)
    }
    /// `Phi_u x = b` in place (`b` in active-row order, `x` in the order of the dependent
    /// coordinates).
    pub(crate) fn solve(&self, b: &mut [f64]) {
        self.phi_u.solve(&self.jac, &self.partition.dependent, b);
    }
    /// `Phi_u^T x = b` in place (`b` in the order of the dependent coordinates, `x` in
    /// active-row order).
    pub(crate) fn solve_transpose(&self, b: &mut [f64]) {
        self.phi_u
            .solve_transpose(&self.jac, &self.partition.dependent, b);
    }

    /// Keep these coordinates independent in every future choice; forces a new choice.
    pub(crate) fn pin_independent(&mut self, coords: &[usize]) -> Result<(), ConstraintError> {
        if let Some(&c) = coords.iter().find(|&&c| c >= self.n) {
            return Err(ConstraintError::InvalidInput {
                what: format!(
                    "pinned coordinate {c} out of range: the model has {}",
                    self.n
                ),
            });
        }
        let distinct = (0..self.n).filter(|j| coords.contains(j)).count();
        if distinct > self.free() {
            return Err(ConstraintError::InvalidInput {
                what: format!(
                    "{distinct} coordinates pinned independent but only {} are free ({} coordinates, {} active constraint rows)",
                    self.free(),
                    self.n,
                    self.jac.m
                ),
            });
        }
        self.pinned.iter_mut().for_each(|p| *p = false);
        for &c in coords {
            self.pinned[c] = true;
        }
        self.baseline = Baseline::Unchosen;
        Ok(())
    }

    /// Impose a partition (its independent coordinates).
    pub(crate) fn set_partition(&mut self, independent: &[usize]) -> Result<(), ConstraintError> {
        let k = self.free();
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
        // an imposed partition is not a re-partition: `repartitions` counts only the automatic
        // re-choices forced by degrading conditioning
        p.choices += 1;
        self.baseline = Baseline::Imposed;
        Ok(())
    }

    /// Switch rows on and off (one flag per row); forces a new choice. Returns whether the
    /// rows changed.
    pub fn set_active_rows(&mut self, active: &[bool]) -> Result<bool, ConstraintError> {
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
            return Ok(false);
        }
        self.active.copy_from_slice(active);
        self.jac.stale_mut().set_active(active);
        self.layout_changed();
        Ok(true)
    }

    #[cfg(test)]
    /// The coordinates' characteristic scales (columns of the scaled Jacobian); forces a new
    /// choice.
    pub(crate) fn set_coordinate_scales(&mut self, lengths: &[f64]) -> Result<(), ConstraintError> {
        if lengths.len() != self.n || !lengths.iter().all(|l| l.is_finite() && *l > 0.0) {
            return Err(ConstraintError::InvalidInput {
                what: format!(
                    "coordinate scales: {} positive lengths needed, got {lengths:?}",
                    self.n
                ),
            });
        }
        self.jac.stale_mut().col_scale.copy_from_slice(lengths);
        self.layout_changed();
        Ok(())
    }

    fn layout_changed(&mut self) {
        self.layout += 1;
        self.baseline = Baseline::Unchosen;
    }

    /// Keep the partition or look for a better one (physics.md 4.3; bounds in
    /// [`ReducerOptions`]), leaving Phi_u factored at the stack's evaluation; returns kappa.
    pub(crate) fn refresh(
        &mut self,
        stack: &ConstraintStack,
        t: f64,
    ) -> Result<f64, ConstraintError> {
        let cond = self.kept_or_improved(stack, t)?;
        self.usable(t, cond)
    }

    /// Phi_u of the current partition factored at the stack's evaluation; returns kappa.
    pub(crate) fn factored(
        &mut self,
        stack: &ConstraintStack,
        t: f64,
    ) -> Result<f64, ConstraintError> {
        let cond = self.factor_current(stack);
        self.usable(t, cond)
    }

    /// A factored Phi_u with an infinite kappa (an exactly zero pivot) is singular.
    fn usable(&self, t: f64, cond: f64) -> Result<f64, ConstraintError> {
        if cond.is_finite() {
            Ok(cond)
        } else {
            Err(self.singular_error(t, cond))
        }
    }

    /// The current partition if it is within its bounds, else the best the search finds.
    fn kept_or_improved(
        &mut self,
        stack: &ConstraintStack,
        t: f64,
    ) -> Result<f64, ConstraintError> {
        let measured = match self.baseline {
            Baseline::Unchosen => return self.choose(stack, t),
            Baseline::Imposed => false,
            Baseline::Measured => true,
        };
        let cond = self.factor_current(stack);
        let (b, at_choice) = (&self.bounds, self.partition.condition_at_choice);
        let bound = if !measured {
            // a user-imposed partition: accept it unless it is already poor
            b.condition
        } else if at_choice < b.condition {
            (b.growth * at_choice).min(b.condition)
        } else {
            // the best partition is above the absolute bound: only further growth counts
            b.growth * at_choice
        };
        if cond <= bound {
            if !measured {
                return self.settle(t, cond);
            }
            return Ok(cond);
        }
        self.improve(stack, t, cond)
    }

    /// The scaled Jacobian of the evaluated Phi_q (kept while the positions and the layout are).
    fn load_jacobian(&mut self, stack: &ConstraintStack) {
        let now = self.now(stack);
        self.jac.update(now, |jac| jac.load(&stack.phi_q));
    }

    /// Factor Phi_u of the current partition (kept while Phi_q, the layout and the partition
    /// are); returns kappa.
    fn factor_current(&mut self, stack: &ConstraintStack) -> f64 {
        self.load_jacobian(stack);
        let now = self.now(stack);
        let (jac, dependent) = (&*self.jac, &self.partition.dependent);
        self.phi_u.update(now, |phi_u| {
            phi_u.factor(jac, dependent);
        });
        self.phi_u.condition
    }

    /// The pivoted elimination of the scaled Jacobian into the candidate buffers.
    fn search(&mut self, t: f64) -> Result<(), ConstraintError> {
        self.searches += 1;
        let rank_tol = 1.0 / self.bounds.singular;
        let jac = &*self.jac;
        self.chooser
            .choose(
                jac,
                &self.pinned,
                rank_tol,
                &mut self.candidate_dependent,
                &mut self.candidate_independent,
            )
            .map_err(|d| ConstraintError::Singular {
                t,
                equations: d.equations.iter().map(|&i| jac.rows[i]).collect(),
                condition: d.condition,
            })
    }

    /// Make the candidate the partition, with its factors (already in `spare` if `factored`).
    fn adopt_candidate(&mut self, stack: &ConstraintStack, factored: bool) -> f64 {
        let p = &mut self.partition;
        let changed = p.choices > 0 && self.candidate_dependent != p.dependent;
        std::mem::swap(&mut p.dependent, &mut self.candidate_dependent);
        std::mem::swap(&mut p.independent, &mut self.candidate_independent);
        p.choices += 1;
        if changed {
            self.repartitions += 1;
        }
        if factored {
            let now = self.now(stack);
            self.phi_u.replace(&mut self.spare, now);
        }
        self.factor_current(stack)
    }

    /// Record `cond` as the baseline of the partition in use, unless it is singular.
    fn settle(&mut self, t: f64, cond: f64) -> Result<f64, ConstraintError> {
        if cond > self.bounds.singular {
            return Err(self.singular_error(t, cond));
        }
        self.partition.condition_at_choice = cond;
        self.partition.chosen_at = t;
        self.baseline = Baseline::Measured;
        Ok(cond)
    }

    /// A first (or forced) choice of u.
    fn choose(&mut self, stack: &ConstraintStack, t: f64) -> Result<f64, ConstraintError> {
        self.load_jacobian(stack);
        self.search(t)?;
        let cond = self.adopt_candidate(stack, false);
        self.settle(t, cond)
    }

    /// The current partition has degraded to `cond`: switch only to a better one.
    fn improve(
        &mut self,
        stack: &ConstraintStack,
        t: f64,
        cond: f64,
    ) -> Result<f64, ConstraintError> {
        self.search(t)?;
        if self.candidate_dependent == self.partition.dependent {
            // the current partition is the best the chooser knows: a new baseline, no change
            return self.settle(t, cond);
        }
        let candidate = self.spare.factor(&self.jac, &self.candidate_dependent);
        if candidate < cond {
            let cond = self.adopt_candidate(stack, true);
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
}
