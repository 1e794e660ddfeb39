//! The reducer's cache: which derived quantities are those of the current inputs.
//!
//! The model is RigidBodyDynamics.jl's `MechanismState`, whose cached quantities each carry a
//! flag that setting q or v marks dirty. Here every kind of input has a counter that moves
//! whenever that input may have changed ([`Generation`]), and each cached quantity carries the
//! counters it was computed at, over the inputs it depends on ([`Stamp`], [`Cached`]): it is
//! current when they equal the present ones. Nothing is marked dirty by hand, and a quantity
//! whose computation failed is left unstamped.
//!
//! | quantity | depends on |
//! |---|---|
//! | the base of the tangent predictor (the state Newton last converged to) | positions |
//! | the scaled Jacobian A | positions, layout |
//! | the factors of A_u and their conditioning measure | positions, layout, partition |
//! | P^T M P, B, T, M~ and its Cholesky factor | positions, layout, partition |
//! | the prepared state that `resolve_with` solves again | positions, layout, partition |
//!
//! The rates are not among the inputs: only the prepared state depends on them, and an
//! assembly (which may change them at the same positions) clears its stamp. That is what lets
//! a Jacobian's rate columns and the contact loop's re-solves reuse every factorisation.

use std::ops::Deref;

/// Counters of the inputs, one per kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) struct Generation {
    /// q, t, the driven values and the parameters: what Phi_q is a function of
    /// ([`super::ConstraintStack::positions_generation`]).
    pub(crate) positions: u64,
    /// The active rows and the coordinates' scales: the shape and scaling of the Jacobian.
    pub(crate) layout: u64,
    /// The partition ([`super::Partition::choices`]).
    pub(crate) partition: usize,
}

/// What a cached quantity is a function of; each level includes the ones before it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Depends {
    Positions,
    Layout,
    Partition,
}

impl Generation {
    /// The counters of the inputs `depends` names, the others zeroed.
    fn over(self, depends: Depends) -> Generation {
        let layout = if depends == Depends::Positions {
            0
        } else {
            self.layout
        };
        let partition = if depends == Depends::Partition {
            self.partition
        } else {
            0
        };
        Generation {
            positions: self.positions,
            layout,
            partition,
        }
    }
}

/// The generation a cached quantity was computed at (none: not computed, or failed).
#[derive(Debug)]
pub(super) struct Stamp {
    depends: Depends,
    at: Option<Generation>,
}

impl Stamp {
    pub(crate) fn new(depends: Depends) -> Self {
        Stamp { depends, at: None }
    }
    /// Computed at the inputs of `now`.
    pub(crate) fn is_current(&self, now: Generation) -> bool {
        self.at == Some(now.over(self.depends))
    }
    /// Record a computation at the inputs of `now`.
    pub(crate) fn mark(&mut self, now: Generation) {
        self.at = Some(now.over(self.depends));
    }
    /// Before a computation that may fail half-way.
    pub(crate) fn clear(&mut self) {
        self.at = None;
    }
}

/// A cached value and its [`Stamp`]. Reads go through [`Deref`]; a write is a recomputation and
/// goes through [`Cached::update`] or [`Cached::stale_mut`].
#[derive(Debug)]
pub(super) struct Cached<T> {
    value: T,
    stamp: Stamp,
}

impl<T> Cached<T> {
    pub(crate) fn new(value: T, depends: Depends) -> Self {
        Cached {
            value,
            stamp: Stamp::new(depends),
        }
    }
    pub(crate) fn is_current(&self, now: Generation) -> bool {
        self.stamp.is_current(now)
    }
    /// Recompute with `compute` unless current at `now`.
    pub(crate) fn update(&mut self, now: Generation, compute: impl FnOnce(&mut T)) {
        if !self.is_current(now) {
            compute(&mut self.value);
            self.stamp.mark(now);
        }
    }
    /// Swap values with `other` (computed at `now`): a candidate factorisation adopted.
    pub(crate) fn replace(&mut self, other: &mut T, now: Generation) {
        std::mem::swap(&mut self.value, other);
        self.stamp.mark(now);
    }
    /// The value, to change an input it holds or to recompute it where that may fail:
    /// unstamped until [`Cached::mark`].
    pub(crate) fn stale_mut(&mut self) -> &mut T {
        self.stamp.clear();
        &mut self.value
    }
    pub(crate) fn mark(&mut self, now: Generation) {
        self.stamp.mark(now);
    }
}

impl<T> Deref for Cached<T> {
    type Target = T;
    fn deref(&self) -> &T {
        &self.value
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const NOW: Generation = Generation {
        positions: 4,
        layout: 2,
        partition: 3,
    };

    /// Each level is current until an input it depends on moves, and only then.
    #[test]
    fn a_stamp_follows_the_inputs_it_depends_on() {
        let moved = [
            Generation {
                positions: 5,
                ..NOW
            },
            Generation { layout: 3, ..NOW },
            Generation {
                partition: 4,
                ..NOW
            },
        ];
        for (depends, stale) in [
            (Depends::Positions, [true, false, false]),
            (Depends::Layout, [true, true, false]),
            (Depends::Partition, [true, true, true]),
        ] {
            let mut stamp = Stamp::new(depends);
            assert!(!stamp.is_current(NOW), "{depends:?} never computed");
            stamp.mark(NOW);
            assert!(stamp.is_current(NOW));
            for (g, stale) in moved.iter().zip(stale) {
                assert_eq!(stamp.is_current(*g), !stale, "{depends:?} at {g:?}");
            }
            stamp.clear();
            assert!(!stamp.is_current(NOW));
        }
    }

    /// `update` computes once per generation; a failed recomputation stays stale.
    #[test]
    fn a_cached_value_is_computed_once_per_generation() {
        let mut runs = Cached::new(0, Depends::Layout);
        runs.update(NOW, |v| *v += 1);
        runs.update(NOW, |v| *v += 1);
        assert_eq!(*runs, 1, "once at NOW");
        let next = Generation { layout: 3, ..NOW };
        runs.update(next, |v| *v += 1);
        assert_eq!(*runs, 2);
        *runs.stale_mut() = 7;
        assert!(!runs.is_current(next), "unstamped until marked");
        runs.mark(next);
        assert!(runs.is_current(next));
        let mut other = 9;
        runs.replace(&mut other, NOW);
        assert_eq!((*runs, other), (9, 7));
        assert!(runs.is_current(NOW) && !runs.is_current(next));
    }
}
