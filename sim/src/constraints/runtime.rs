//! Constraints supplied at run time (not compiled into the model): the hook wheel-rail contact
//! uses. Their rows are appended after the model's own constraint rows.

use model_api::{Dynamics, Inputs, SensorKinematics};

/// What a runtime constraint sees when it is evaluated.
pub struct ConstraintContext<'a> {
    pub model: &'a dyn Dynamics,
    pub x: &'a Inputs<'a>,
    /// Every sensor of the model at `x`, evaluated once per state and shared by all runtime
    /// constraints (empty when none of them asks for sensors).
    pub sensors: &'a [SensorKinematics],
}

/// The rows a runtime constraint writes: `count` equations over the model's nq coordinates.
/// Same meaning as [`model_api::ConstraintEval`]: `Phi_q q'' = gamma` (physics.md 4.3).
pub struct ConstraintRows<'a> {
    pub phi: &'a mut [f64],
    /// count x nq, row-major.
    pub phi_q: &'a mut [f64],
    pub phi_t: &'a mut [f64],
    pub gamma: &'a mut [f64],
}

/// A constraint evaluated at run time. `count` must not change after a reducer has been built
/// for it (the workspace is sized once).
pub trait RuntimeConstraint {
    fn count(&self) -> usize;
    /// Whether `eval` reads [`ConstraintContext::sensors`].
    fn uses_sensors(&self) -> bool {
        true
    }
    /// Write every entry of `out` (the buffers are not cleared beforehand).
    fn eval(&self, ctx: &ConstraintContext, out: ConstraintRows<'_>);
    /// Checks the constraint against the model once, before any evaluation (e.g. that the
    /// sensors it reads exist), so that `eval` cannot fail on a bad set-up.
    fn check(&self, _model: &model_api::ModelInfo) -> Result<(), String> {
        Ok(())
    }
}

/// A sensor point held at a ground point along chosen ground-fixed directions:
/// `Phi_i = d_i . (p_sensor(q, t) - p_ground) = 0`.
///
/// From [`SensorKinematics`]: `Phi_q` rows are `d_i^T J_linear`, `Phi_t = d_i . (v - J_linear q')`
/// (the driven part of the velocity), and since `a = J q'' + acceleration_bias`,
/// `gamma_i = -d_i . acceleration_bias_linear`.
#[derive(Debug, Clone, PartialEq)]
pub struct SensorFixed {
    pub sensor: usize,
    pub ground_point: [f64; 3],
    /// Unit (or any non-zero) directions in the ground frame, one equation each.
    pub directions: Vec<[f64; 3]>,
}

impl RuntimeConstraint for SensorFixed {
    fn check(&self, model: &model_api::ModelInfo) -> Result<(), String> {
        if self.sensor >= model.sensors.len() {
            return Err(format!(
                "sensor index {} out of range: model `{}` has {} sensors",
                self.sensor,
                model.name,
                model.sensors.len()
            ));
        }
        let bad = |d: &[f64; 3]| !d.iter().all(|v| v.is_finite()) || d.iter().all(|v| *v == 0.0);
        if !self.ground_point.iter().all(|v| v.is_finite()) || self.directions.iter().any(bad) {
            return Err(format!(
                "sensor `{}` fixed: the ground point and directions must be finite, the directions non-zero",
                model.sensors[self.sensor]
            ));
        }
        Ok(())
    }
    fn count(&self) -> usize {
        self.directions.len()
    }

    fn eval(&self, ctx: &ConstraintContext, out: ConstraintRows<'_>) {
        let s = &ctx.sensors[self.sensor];
        let nq = ctx.x.q.len();
        for (i, d) in self.directions.iter().enumerate() {
            let dot3 = |a: &[f64]| d[0] * a[0] + d[1] * a[1] + d[2] * a[2];
            let rel = [
                s.position[0] - self.ground_point[0],
                s.position[1] - self.ground_point[1],
                s.position[2] - self.ground_point[2],
            ];
            out.phi[i] = dot3(&rel);
            let row = &mut out.phi_q[i * nq..(i + 1) * nq];
            let mut jqd = 0.0;
            for (j, r) in row.iter_mut().enumerate() {
                *r = d[0] * s.jacobian[j]
                    + d[1] * s.jacobian[nq + j]
                    + d[2] * s.jacobian[2 * nq + j];
                jqd += *r * ctx.x.qd[j];
            }
            out.phi_t[i] = dot3(&s.velocity) - jqd;
            out.gamma[i] = -dot3(&s.acceleration_bias[..3]);
        }
    }
}
