//! Errors of the constraint layer, as values (never a NaN in a result).

use std::fmt;

/// What went wrong while assembling or reducing a constrained model.
#[derive(Debug, Clone, PartialEq)]
pub enum ConstraintError {
    /// The constraint Jacobian is (numerically) rank deficient at this configuration: no choice of
    /// dependent coordinates gives a usable Phi_u. `equations` are the constraint rows that are
    /// linearly dependent on each other (model rows first, then runtime rows, physics.md 4.3);
    /// `condition` is the estimated condition number (infinite for an exact rank loss).
    Singular {
        t: f64,
        equations: Vec<usize>,
        condition: f64,
    },
    /// Newton iteration on Phi (position assembly or projection) did not reach the tolerance
    /// within its iteration limit (`iterations` done, `residual_norm` = max |Phi_i| at the last
    /// iterate). The coordinates are left as they were before the iteration.
    NotConverged {
        t: f64,
        residual_norm: f64,
        iterations: usize,
    },
    /// Newton iteration on Phi moved away from a solution (a step larger than the last from a
    /// point with a larger residual, or a non-finite iterate) and was stopped early. The
    /// coordinates are left as they were before the iteration.
    Diverged {
        t: f64,
        residual_norm: f64,
        iterations: usize,
    },
    /// No independent coordinate is left: as many (or more) constraint equations as coordinates.
    Locked {
        constraints: usize,
        coordinates: usize,
    },
    /// The reduced mass matrix M~ (or M itself) is not positive definite.
    MassNotPositiveDefinite { t: f64, pivot: usize },
    /// The model returned a non-finite number.
    NonFinite { t: f64, what: &'static str },
    /// Buffer or option mismatch at the call site.
    InvalidInput { what: String },
}

impl ConstraintError {
    /// Newton did not converge; a non-finite residual is reported as infinite.
    pub(crate) fn not_converged(t: f64, residual: f64, iterations: usize) -> Self {
        ConstraintError::NotConverged {
            t,
            residual_norm: finite_or_infinite(residual),
            iterations,
        }
    }
    /// Newton diverged; a non-finite residual is reported as infinite.
    pub(crate) fn diverged(t: f64, residual: f64, iterations: usize) -> Self {
        ConstraintError::Diverged {
            t,
            residual_norm: finite_or_infinite(residual),
            iterations,
        }
    }
}

/// A non-finite residual is reported as infinite.
fn finite_or_infinite(residual: f64) -> f64 {
    if residual.is_finite() {
        residual
    } else {
        f64::INFINITY
    }
}

impl fmt::Display for ConstraintError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ConstraintError::Singular {
                t,
                equations,
                condition,
            } => write!(
                f,
                "singular constraint configuration at t = {t} s: equations {equations:?} are dependent \
                 (condition number {condition:.3e})"
            ),
            ConstraintError::NotConverged {
                t,
                residual_norm,
                iterations,
            } => write!(
                f,
                "constraint assembly did not converge at t = {t} s: residual norm {residual_norm:.3e} \
                 after {iterations} iterations"
            ),
            ConstraintError::Diverged {
                t,
                residual_norm,
                iterations,
            } => write!(
                f,
                "constraint assembly diverged at t = {t} s: residual norm {residual_norm:.3e} \
                 after {iterations} iterations (coordinates left as they were)"
            ),
            ConstraintError::Locked {
                constraints,
                coordinates,
            } => write!(
                f,
                "locked mechanism: {constraints} constraint equations for {coordinates} coordinates \
                 leave no independent coordinate"
            ),
            ConstraintError::MassNotPositiveDefinite { t, pivot } => write!(
                f,
                "reduced mass matrix not positive definite at t = {t} s (pivot {pivot})"
            ),
            ConstraintError::NonFinite { t, what } => {
                write!(f, "non-finite value in {what} at t = {t} s")
            }
            ConstraintError::InvalidInput { what } => write!(f, "invalid input: {what}"),
        }
    }
}

impl std::error::Error for ConstraintError {}
