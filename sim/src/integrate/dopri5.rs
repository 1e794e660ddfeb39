//! Dormand-Prince 5(4) with embedded error estimate, FSAL, PI step-size control and Shampine's
//! dense output of order 4 (Hairer, Norsett, Wanner, Solving ODE I, 2nd ed., Table II.5.2,
//! sections II.4 and II.6; the coefficients of their DOPRI5 code's CONTD5).

use super::{
    IntegrateError, Integrator, OdeSystem, Stats, StepControl, StepState, Stepper,
    integrate_in_pieces, rhs_checked,
};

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

// Dense output (Shampine 1986, as in DOPRI5's CONTD5).
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;
/// The PI controller's weight of the previous error (Lund stabilisation, DOPRI5's BETA).
const BETA: f64 = 0.04;
const EXPO1: f64 = 0.2 - BETA * 0.75;

/// Adaptive Dormand-Prince 5(4). The error test per component is
/// `|err_i| <= atol w_i + rtol * max(|y_i|, |y_new_i|)` in the root-mean-square norm, w the
/// system's [`OdeSystem::absolute_tolerance_weights`].
/// Integrates forwards. [`Integrator::integrate`] lands on its end time (CVODE's stop time):
/// the dense output is an order below the steps', and the output evaluations of a run at the
/// 5th-order solution. Each call starts again from f(t0, y) with the step size the last one
/// proposed.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Dopri5 {
    pub(crate) control: StepControl,
}

impl Dopri5 {
    pub fn new(control: StepControl) -> Self {
        Dopri5 { control }
    }
    pub fn with_tolerances(rtol: f64, atol: f64) -> Self {
        Self::new(StepControl::with_tolerances(rtol, atol))
    }
}

/// The state of a [`Dopri5`] integration: the last step's stages, the state, the step size
/// carried between steps and calls, counters.
pub struct Dopri5Workspace {
    /// The stages of the last step; after it was accepted k[0] is f at its end (FSAL) and
    /// k[6] its first stage.
    k: [Vec<f64>; 7],
    stage: Vec<f64>,
    /// A trial's new state; once it is accepted, the state before it (the dense output's start).
    y_new: Vec<f64>,
    y: Vec<f64>,
    t: f64,
    /// The step the next one tries; NaN: none yet (the starting-step heuristic picks one).
    h: f64,
    /// The start and length of the last accepted step (length 0: none since the start).
    t_last: f64,
    h_last: f64,
    fac_old: f64,
    /// No step ends past this ([`Integrator::integrate`]'s end time; infinity: none).
    t_stop: f64,
    /// The last step's seventh stage, where the after-step hook changed the state and k[0] is
    /// f there instead.
    k_end: Vec<f64>,
    end_reevaluated: bool,
    /// The system's weights of atol per component.
    atol_weights: Vec<f64>,
    steps_at_start: usize,
    stats: Stats,
}

impl Dopri5 {
    fn norm(&self, weights: &[f64], y0: &[f64], y1: &[f64], v: &[f64]) -> f64 {
        let (atol, rtol) = (self.control.atol, self.control.rtol);
        let mut s = 0.0;
        for i in 0..v.len() {
            let sk = atol * weights[i] + rtol * y0[i].abs().max(y1[i].abs());
            s += (v[i] / sk).powi(2);
        }
        (s / v.len().max(1) as f64).sqrt()
    }

    /// Hairer's starting step (HINIT in DOPRI5), at most `span`. Uses k[1], stage and y_new as
    /// scratch.
    fn initial_step<S: OdeSystem + ?Sized>(
        &self,
        sys: &mut S,
        ws: &mut Dopri5Workspace,
        span: f64,
    ) -> Result<f64, IntegrateError<S::Error>> {
        let (t, y, n) = (ws.t, &ws.y, ws.y.len());
        let h_max = self.control.h_max;
        let d0 = self.norm(&ws.atol_weights, y, y, y);
        let d1 = self.norm(&ws.atol_weights, y, y, &ws.k[0]);
        let h0 = if d0 < 1e-10 || d1 < 1e-10 {
            1e-6
        } else {
            0.01 * d0 / d1
        };
        let h0 = h0.min(h_max).min(span);
        for i in 0..n {
            ws.stage[i] = y[i] + h0 * ws.k[0][i];
        }
        let (k0, rest) = ws.k.split_at_mut(1);
        if rhs_checked(sys, t + h0, &ws.stage, &mut rest[0], &mut ws.stats).is_err() {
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
        Ok((100.0 * h0).min(h1).min(h_max).min(span))
    }

    /// One trial step of size h from (ws.t, ws.y), with k1 = f there in `ws.k[0]`: the stages,
    /// the 5th-order solution in `ws.y_new` (and its derivative in `ws.k[6]`, FSAL), and the
    /// error norm. An error is a stage the system could not evaluate.
    fn trial<S: OdeSystem + ?Sized>(
        &self,
        sys: &mut S,
        h: f64,
        t_new: f64,
        ws: &mut Dopri5Workspace,
    ) -> Result<f64, IntegrateError<S::Error>> {
        let Dopri5Workspace {
            k,
            stage,
            y_new,
            y,
            t,
            stats,
            ..
        } = ws;
        let (t, n) = (*t, y.len());
        let [k1, k2, k3, k4, k5, k6, k7] = k;
        let st = stage;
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
        let yn = y_new;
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
        Ok(self.norm(&ws.atol_weights, &ws.y, &ws.y_new, &ws.stage))
    }

    /// Commits the accepted trial of size h ending at t_new (its state already through the after-step
    /// hook): the state, FSAL, the dense output's data.
    fn accept<S: OdeSystem + ?Sized>(
        &self,
        sys: &mut S,
        ws: &mut Dopri5Workspace,
        h: f64,
        t_new: f64,
        stale: bool,
    ) -> Result<(), IntegrateError<S::Error>> {
        std::mem::swap(&mut ws.y, &mut ws.y_new);
        ws.k.swap(0, 6);
        (ws.t_last, ws.h_last) = (ws.t, h);
        ws.t = t_new;
        ws.stats.accepted += 1;
        ws.end_reevaluated = stale;
        if stale {
            std::mem::swap(&mut ws.k[0], &mut ws.k_end);
            rhs_checked(sys, ws.t, &ws.y, &mut ws.k[0], &mut ws.stats)?;
        }
        Ok(())
    }
}

impl Integrator for Dopri5 {
    type Workspace = Dopri5Workspace;

    fn workspace(&self, dim: usize) -> Dopri5Workspace {
        Dopri5Workspace {
            k: std::array::from_fn(|_| vec![0.0; dim]),
            stage: vec![0.0; dim],
            y_new: vec![0.0; dim],
            y: vec![0.0; dim],
            t: 0.0,
            h: f64::NAN,
            t_last: 0.0,
            h_last: 0.0,
            fac_old: 1e-4,
            t_stop: f64::INFINITY,
            k_end: vec![0.0; dim],
            end_reevaluated: false,
            atol_weights: vec![1.0; dim],
            steps_at_start: 0,
            stats: Stats::default(),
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
        integrate_in_pieces(self, sys, t0, t1, y, ws)
    }
}

impl Stepper for Dopri5 {
    /// Starts at (t0, y0) with a step from the starting-step heuristic (or `h_init`).
    fn start<S: OdeSystem + ?Sized>(
        &self,
        sys: &mut S,
        t0: f64,
        y0: &[f64],
        ws: &mut Dopri5Workspace,
    ) -> Result<(), IntegrateError<S::Error>> {
        ws.h = f64::NAN;
        ws.fac_old = 1e-4;
        self.resume(sys, t0, f64::INFINITY, y0, ws)
    }

    /// Starts again at (t0, y) with the step size carried from the last step (if any), the
    /// steps ending at t1 at the latest.
    fn resume<S: OdeSystem + ?Sized>(
        &self,
        sys: &mut S,
        t0: f64,
        t1: f64,
        y: &[f64],
        ws: &mut Dopri5Workspace,
    ) -> Result<(), IntegrateError<S::Error>> {
        let c = &self.control;
        c.check_start("dopri5", sys.dim(), y.len(), ws.y.len())?;
        ws.t = t0;
        ws.y.copy_from_slice(y);
        ws.t_stop = t1;
        ws.h_last = 0.0;
        ws.steps_at_start = ws.stats.accepted + ws.stats.rejected;
        ws.atol_weights.fill(1.0);
        sys.absolute_tolerance_weights(&mut ws.atol_weights);
        rhs_checked(sys, t0, &ws.y, &mut ws.k[0], &mut ws.stats)?;
        let h = match (ws.h.is_nan(), c.h_init) {
            (false, _) => ws.h,
            (true, Some(h)) => h,
            (true, None) => self.initial_step(sys, ws, t1 - t0)?,
        };
        ws.h = h.min(c.h_max);
        Ok(())
    }

    fn step<S: OdeSystem + ?Sized>(
        &self,
        sys: &mut S,
        ws: &mut Dopri5Workspace,
    ) -> Result<(), IntegrateError<S::Error>> {
        let c = &self.control;
        let mut last_rejected = false;
        let mut failure = None;
        loop {
            if c.steps_exhausted(&ws.stats, ws.steps_at_start) {
                if let Some(f) = failure {
                    return Err(f);
                }
                return Err(IntegrateError::MaxSteps {
                    t: ws.t,
                    steps: c.max_steps,
                });
            }
            let t = ws.t;
            let remaining = ws.t_stop - t;
            // Stretch the last step slightly rather than leave a sliver.
            let last = ws.h >= remaining * (1.0 - 1e-3);
            let h_proposed = ws.h;
            if last {
                ws.h = remaining;
            }
            let h = ws.h;
            if h < c.h_min || t + h == t {
                // after failed stages the cause is worth more than the step size
                return Err(failure.unwrap_or(IntegrateError::StepTooSmall { t, h }));
            }
            let t_new = if last { ws.t_stop } else { t + h };
            let err = match self.trial(sys, h, t_new, ws) {
                Ok(err) if err.is_finite() => err,
                // A trial point the system cannot evaluate (a stage whose constraint assembly
                // does not converge, a non-finite derivative) says the step is too long: reject
                // it and retry shorter, as for a failed error test, remembering the cause.
                outcome => {
                    failure = Some(outcome.err().unwrap_or(IntegrateError::NonFinite { t }));
                    ws.stats.rejected += 1;
                    ws.stats.failed_stages += 1;
                    last_rejected = true;
                    ws.h *= c.min_factor;
                    continue;
                }
            };
            let fac11 = err.powf(EXPO1);
            if err > 1.0 {
                ws.h /= (fac11 / c.safety).min(1.0 / c.min_factor);
                ws.stats.rejected += 1;
                last_rejected = true;
                continue;
            }
            // PI controller (Lund stabilisation).
            let fac = (fac11 / ws.fac_old.powf(BETA) / c.safety)
                .clamp(1.0 / c.max_factor, 1.0 / c.min_factor);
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
                    ws.stats.rejected += 1;
                    ws.stats.failed_stages += 1;
                    last_rejected = true;
                    ws.h *= c.min_factor;
                    continue;
                }
            };
            ws.fac_old = err.max(1e-4);
            self.accept(sys, ws, h, t_new, stale)?;
            ws.h = h_new.min(c.h_max);
            // At the stop time carry the step the controller wanted, not the clipped one.
            if last && h_proposed > remaining {
                ws.h = h_proposed.max(ws.h);
            }
            return Ok(());
        }
    }
}

impl StepState for Dopri5Workspace {
    fn t(&self) -> f64 {
        self.t
    }
    fn order(&self) -> usize {
        5
    }
    fn step_size(&self) -> f64 {
        self.h
    }
    /// The continuous extension of order 4 (Hairer's CONTD5) over the last step, of the step's
    /// own solution (before the after-step hook, if that changed it); before any step since
    /// the start, only the state at t().
    fn interpolate(&self, t: f64, out: &mut [f64]) {
        if t == self.t || self.h_last == 0.0 {
            out.copy_from_slice(&self.y);
            return;
        }
        let h = self.h_last;
        let theta = (t - self.t_last) / h;
        let theta1 = 1.0 - theta;
        let k7 = if self.end_reevaluated {
            &self.k_end
        } else {
            &self.k[0]
        };
        let (k1, k3, k4, k5, k6) = (&self.k[6], &self.k[2], &self.k[3], &self.k[4], &self.k[5]);
        for i in 0..out.len() {
            let ydiff = h * (A71 * k1[i] + A73 * k3[i] + A74 * k4[i] + A75 * k5[i] + A76 * k6[i]);
            let bspl = h * k1[i] - ydiff;
            let r4 = ydiff - h * k7[i] - bspl;
            let r5 =
                h * (D1 * k1[i] + D3 * k3[i] + D4 * k4[i] + D5 * k5[i] + D6 * k6[i] + D7 * k7[i]);
            out[i] = self.y_new[i] + theta * (ydiff + theta1 * (bspl + theta * (r4 + theta1 * r5)));
        }
    }
    fn stats(&self) -> &Stats {
        &self.stats
    }
}
