//! Dormand-Prince 5(4) with embedded error estimate, FSAL, and PI step-size control
//! (Hairer, Norsett, Wanner, Solving ODE I, 2nd ed., Table II.5.2 and section II.4).

use super::{IntegrateError, Integrator, OdeSystem, Stats, rhs_checked};

const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
// Fifth minus fourth order weights.
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;

/// Adaptive Dormand-Prince 5(4). The error test per component is
/// `|err_i| <= atol w_i + rtol * max(|y_i|, |y_new_i|)` in the root-mean-square norm, w the
/// system's [`OdeSystem::absolute_tolerance_weights`].
/// Integrates forwards (`t1 >= t0`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dopri5 {
    pub rtol: f64,
    pub atol: f64,
    /// Accepted plus rejected steps allowed in one `integrate` call.
    pub max_steps: usize,
    /// Smallest step allowed, s.
    pub h_min: f64,
    /// Largest step allowed, s.
    pub h_max: f64,
    /// First step; `None` picks one (Hairer's starting-step heuristic).
    pub h_init: Option<f64>,
}

impl Default for Dopri5 {
    fn default() -> Self {
        Dopri5 {
            rtol: 1e-6,
            atol: 1e-9,
            max_steps: 100_000,
            h_min: 1e-12,
            h_max: f64::INFINITY,
            h_init: None,
        }
    }
}

impl Dopri5 {
    pub fn with_tolerances(rtol: f64, atol: f64) -> Self {
        Dopri5 {
            rtol,
            atol,
            ..Default::default()
        }
    }
}

/// Buffers of [`Dopri5`]; also carries the step size between calls.
pub struct Dopri5Workspace {
    k: [Vec<f64>; 7],
    stage: Vec<f64>,
    y_new: Vec<f64>,
    h_next: Option<f64>,
    fac_old: f64,
    /// The system's weights of atol per component.
    atol_weights: Vec<f64>,
}

impl Dopri5Workspace {
    /// Step size proposed for the next step (after a call).
    pub fn next_step(&self) -> Option<f64> {
        self.h_next
    }
    /// Forget the carried step size (after a discontinuity, for instance).
    pub fn reset(&mut self) {
        self.h_next = None;
        self.fac_old = 1e-4;
    }
}

impl Dopri5 {
    fn norm(&self, weights: &[f64], y0: &[f64], y1: &[f64], v: &[f64]) -> f64 {
        let mut s = 0.0;
        for i in 0..v.len() {
            let sk = self.atol * weights[i] + self.rtol * y0[i].abs().max(y1[i].abs());
            s += (v[i] / sk).powi(2);
        }
        (s / v.len().max(1) as f64).sqrt()
    }

    /// Hairer's starting step (HINIT in DOPRI5). Uses k[1] and stage as scratch.
    fn initial_step<S: OdeSystem + ?Sized>(
        &self,
        sys: &mut S,
        t: f64,
        y: &[f64],
        ws: &mut Dopri5Workspace,
        stats: &mut Stats,
        span: f64,
    ) -> Result<f64, IntegrateError<S::Error>> {
        let n = y.len();
        let d0 = self.norm(&ws.atol_weights, y, y, y);
        let d1 = self.norm(&ws.atol_weights, y, y, &ws.k[0]);
        let h0 = if d0 < 1e-10 || d1 < 1e-10 {
            1e-6
        } else {
            0.01 * d0 / d1
        };
        let h0 = h0.min(self.h_max).min(span);
        for i in 0..n {
            ws.stage[i] = y[i] + h0 * ws.k[0][i];
        }
        let (k0, rest) = ws.k.split_at_mut(1);
        if rhs_checked(sys, t + h0, &ws.stage, &mut rest[0], stats).is_err() {
            // the trial point cannot be evaluated: start small and let the step control retry
            return Ok(h0);
        }
        for i in 0..n {
            ws.y_new[i] = rest[0][i] - k0[0][i];
        }
        let d2 = self.norm(&ws.atol_weights, y, y, &ws.y_new) / h0;
        let dm = d1.max(d2);
        let h1 = if dm <= 1e-15 {
            (h0 * 1e-3).max(1e-6)
        } else {
            (0.01 / dm).powf(0.2)
        };
        Ok((100.0 * h0).min(h1).min(self.h_max).min(span))
    }
}

impl Dopri5 {
    /// One trial step of size h from (t, y), with k1 = f(t, y) in `ws.k[0]`: the stages, the
    /// 5th-order solution in `ws.y_new` (and its derivative in `ws.k[6]`, FSAL), and the error
    /// norm. An error is a stage the system could not evaluate.
    #[allow(clippy::too_many_arguments)]
    fn trial<S: OdeSystem + ?Sized>(
        &self,
        sys: &mut S,
        t: f64,
        h: f64,
        t_new: f64,
        y: &[f64],
        ws: &mut Dopri5Workspace,
        stats: &mut Stats,
    ) -> Result<f64, IntegrateError<S::Error>> {
        let n = y.len();
        let [k1, k2, k3, k4, k5, k6, k7] = &mut ws.k;
        let st = &mut ws.stage;
        for i in 0..n {
            st[i] = y[i] + h * A21 * k1[i];
        }
        rhs_checked(sys, t + C2 * h, st, k2, stats)?;
        for i in 0..n {
            st[i] = y[i] + h * (A31 * k1[i] + A32 * k2[i]);
        }
        rhs_checked(sys, t + C3 * h, st, k3, stats)?;
        for i in 0..n {
            st[i] = y[i] + h * (A41 * k1[i] + A42 * k2[i] + A43 * k3[i]);
        }
        rhs_checked(sys, t + C4 * h, st, k4, stats)?;
        for i in 0..n {
            st[i] = y[i] + h * (A51 * k1[i] + A52 * k2[i] + A53 * k3[i] + A54 * k4[i]);
        }
        rhs_checked(sys, t + C5 * h, st, k5, stats)?;
        for i in 0..n {
            st[i] =
                y[i] + h * (A61 * k1[i] + A62 * k2[i] + A63 * k3[i] + A64 * k4[i] + A65 * k5[i]);
        }
        rhs_checked(sys, t_new, st, k6, stats)?;
        let yn = &mut ws.y_new;
        for i in 0..n {
            yn[i] =
                y[i] + h * (A71 * k1[i] + A73 * k3[i] + A74 * k4[i] + A75 * k5[i] + A76 * k6[i]);
        }
        rhs_checked(sys, t_new, yn, k7, stats)?;
        // Error estimate into the stage buffer.
        for i in 0..n {
            st[i] =
                h * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i]);
        }
        Ok(self.norm(&ws.atol_weights, y, yn, st))
    }
}

impl Integrator for Dopri5 {
    type Workspace = Dopri5Workspace;

    fn workspace(&self, dim: usize) -> Dopri5Workspace {
        Dopri5Workspace {
            k: std::array::from_fn(|_| vec![0.0; dim]),
            stage: vec![0.0; dim],
            y_new: vec![0.0; dim],
            h_next: None,
            fac_old: 1e-4,
            atol_weights: vec![1.0; dim],
        }
    }

    fn integrate<S: OdeSystem + ?Sized>(
        &self,
        sys: &mut S,
        t0: f64,
        t1: f64,
        y: &mut [f64],
        ws: &mut Dopri5Workspace,
    ) -> Result<Stats, IntegrateError<S::Error>> {
        let n = y.len();
        let positive = |x: f64| x.is_finite() && x > 0.0;
        let problem = if ws.stage.len() != n || sys.dim() != n {
            Some("dimension mismatch between the system, the state and the workspace")
        } else if !(t0.is_finite() && t1.is_finite()) || t1 < t0 {
            Some("times must be finite with t1 >= t0")
        } else if self.rtol.is_nan() || self.atol.is_nan() || self.rtol < 0.0 || self.atol < 0.0 {
            Some("tolerances must be non-negative numbers")
        } else if self.h_init.is_some_and(|h| !positive(h))
            || self.h_min.is_nan()
            || self.h_min < 0.0
            || self.h_max.is_nan()
            || self.h_max <= 0.0
        {
            Some("steps must be positive (h_init finite, h_min >= 0, h_max > 0)")
        } else {
            None
        };
        if let Some(what) = problem {
            return Err(IntegrateError::InvalidInput {
                what: format!("dopri5: {what}"),
            });
        }
        let mut stats = Stats::default();
        if t1 == t0 {
            return Ok(stats);
        }
        ws.atol_weights.fill(1.0);
        sys.absolute_tolerance_weights(&mut ws.atol_weights);
        const SAFE: f64 = 0.9;
        const BETA: f64 = 0.04;
        const EXPO1: f64 = 0.2 - BETA * 0.75;
        const FAC_MIN: f64 = 0.2; // h shrinks at most by 5
        const FAC_MAX: f64 = 10.0; // and grows at most by 10
        let mut t = t0;
        rhs_checked(sys, t, y, &mut ws.k[0], &mut stats)?;
        let mut h = match (ws.h_next, self.h_init) {
            (Some(h), _) => h,
            (None, Some(h)) => h,
            (None, None) => self.initial_step(sys, t, y, ws, &mut stats, t1 - t0)?,
        };
        h = h.min(self.h_max);
        let mut last_rejected = false;
        let mut failure = None;
        loop {
            if stats.accepted + stats.rejected >= self.max_steps {
                if let Some(f) = failure {
                    return Err(f);
                }
                return Err(IntegrateError::MaxSteps {
                    t,
                    steps: self.max_steps,
                });
            }
            let remaining = t1 - t;
            // Stretch the last step slightly rather than leave a sliver.
            let last = h >= remaining * (1.0 - 1e-3);
            let h_proposed = h;
            if last {
                h = remaining;
            }
            if h < self.h_min || t + h == t {
                // after failed stages the cause is worth more than the step size
                return Err(failure.unwrap_or(IntegrateError::StepTooSmall { t, h }));
            }
            let t_new = if last { t1 } else { t + h };
            let err = match self.trial(sys, t, h, t_new, y, ws, &mut stats) {
                Ok(err) if err.is_finite() => err,
                // A trial point the system cannot evaluate (a stage whose constraint assembly
                // does not converge, a non-finite derivative) says the step is too long: reject
                // it and retry shorter, as for a failed error test, remembering the cause.
                outcome => {
                    failure = Some(outcome.err().unwrap_or(IntegrateError::NonFinite { t }));
                    stats.rejected += 1;
                    stats.failed_stages += 1;
                    last_rejected = true;
                    h *= FAC_MIN;
                    continue;
                }
            };
            let fac11 = err.powf(EXPO1);
            if err <= 1.0 {
                // PI controller (Lund stabilisation).
                let fac =
                    (fac11 / ws.fac_old.powf(BETA) / SAFE).clamp(1.0 / FAC_MAX, 1.0 / FAC_MIN);
                let mut h_new = h / fac;
                if last_rejected {
                    h_new = h_new.min(h);
                }
                // the hook (a projection, an assembly) runs on the new state before it is
                // committed, so that its failure rejects the step like a failed stage
                let stale = match sys.after_step(t_new, &mut ws.y_new) {
                    Ok(stale) => stale,
                    Err(source) => {
                        failure = Some(IntegrateError::System { t: t_new, source });
                        stats.rejected += 1;
                        stats.failed_stages += 1;
                        last_rejected = true;
                        h *= FAC_MIN;
                        continue;
                    }
                };
                ws.fac_old = err.max(1e-4);
                y.copy_from_slice(&ws.y_new);
                ws.k.swap(0, 6);
                t = t_new;
                stats.accepted += 1;
                last_rejected = false;
                failure = None;
                if stale {
                    rhs_checked(sys, t, y, &mut ws.k[0], &mut stats)?;
                }
                h = h_new.min(self.h_max);
                if last {
                    // Carry the step the controller wanted, not the clipped one.
                    ws.h_next = Some(if h_proposed > remaining {
                        h_proposed.max(h)
                    } else {
                        h
                    });
                    return Ok(stats);
                }
            } else {
                h /= (fac11 / SAFE).min(1.0 / FAC_MIN);
                stats.rejected += 1;
                last_rejected = true;
            }
        }
    }
}
