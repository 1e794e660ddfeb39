//! Classical fixed-step Runge-Kutta of order 4.

use super::{IntegrateError, Integrator, OdeSystem, Stats, rhs_checked};

/// Fixed step `h` (the last step of an interval is shortened so that `t1` is hit exactly: the
/// interval is split into `ceil((t1 - t0) / h)` equal steps).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rk4 {
    pub h: f64,
}

pub struct Rk4Workspace {
    k1: Vec<f64>,
    k2: Vec<f64>,
    k3: Vec<f64>,
    k4: Vec<f64>,
    stage: Vec<f64>,
}

impl Integrator for Rk4 {
    type Workspace = Rk4Workspace;

    fn workspace(&self, dim: usize) -> Rk4Workspace {
        Rk4Workspace {
            k1: vec![0.0; dim],
            k2: vec![0.0; dim],
            k3: vec![0.0; dim],
            k4: vec![0.0; dim],
            stage: vec![0.0; dim],
        }
    }

    fn integrate<S: OdeSystem + ?Sized>(
        &self,
        sys: &mut S,
        t0: f64,
        t1: f64,
        y: &mut [f64],
        ws: &mut Rk4Workspace,
    ) -> Result<Stats, IntegrateError<S::Error>> {
        let n = y.len();
        if ws.k1.len() != n
            || sys.dim() != n
            || !self.h.is_finite()
            || self.h <= 0.0
            || !(t1 - t0).is_finite()
        {
            return Err(IntegrateError::InvalidInput {
                what: "rk4: dimension mismatch, a step that is not a positive number, or an infinite span".into(),
            });
        }
        let mut stats = Stats::default();
        let span = t1 - t0;
        if span == 0.0 {
            return Ok(stats);
        }
        let steps = (span.abs() / self.h).ceil().max(1.0) as usize;
        let h = span / steps as f64;
        for s in 0..steps {
            let t = t0 + s as f64 * h;
            rhs_checked(sys, t, y, &mut ws.k1, &mut stats)?;
            for i in 0..n {
                ws.stage[i] = y[i] + 0.5 * h * ws.k1[i];
            }
            rhs_checked(sys, t + 0.5 * h, &ws.stage, &mut ws.k2, &mut stats)?;
            for i in 0..n {
                ws.stage[i] = y[i] + 0.5 * h * ws.k2[i];
            }
            rhs_checked(sys, t + 0.5 * h, &ws.stage, &mut ws.k3, &mut stats)?;
            for i in 0..n {
                ws.stage[i] = y[i] + h * ws.k3[i];
            }
            rhs_checked(sys, t + h, &ws.stage, &mut ws.k4, &mut stats)?;
            for i in 0..n {
                y[i] += h / 6.0 * (ws.k1[i] + 2.0 * ws.k2[i] + 2.0 * ws.k3[i] + ws.k4[i]);
            }
            let tn = if s + 1 == steps { t1 } else { t + h };
            sys.after_step(tn, y)
                .map_err(|source| IntegrateError::System { t: tn, source })?;
            stats.accepted += 1;
        }
        Ok(stats)
    }
}
