//! Constraints supplied at run time (not compiled into the model): the hook wheel-rail contact
//! uses. Their rows are appended after the model's own constraint rows.

use model_api::{Dynamics, Inputs, SensorKinematics};

/// How far an evaluation of the constraints goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Level {
    /// `Phi`, `Phi_q` and `Phi_t`: what the assembly of positions and rates reads.
    Velocity,
    /// `gamma` too: what the accelerations need.
    Acceleration,
}

/// What a runtime constraint sees when it is evaluated.
pub struct ConstraintContext<'a> {
    pub model: &'a dyn Dynamics,
    pub x: &'a Inputs<'a>,
    /// Every sensor of the model at `x`, evaluated once per state and shared by all runtime
    /// constraints (empty when none of them asks for sensors). At [`Level::Velocity`] their
    /// acceleration biases are not those of `x`.
    pub sensors: &'a [SensorKinematics],
    /// At [`Level::Velocity`] the rows' `gamma` is not read and need not be written.
    pub level: Level,
    /// Only the rates differ from the last evaluation's inputs (the same positions, time,
    /// prescribed motion and parameters): the rows' `Phi`, `Phi_q` and `Phi_t` in the buffers
    /// are still those of this state, and `gamma` is all that must be written.
    pub rates_only: bool,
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

/// Value and first and second time derivatives of a vector: `[v, v', v'']`.
pub type Motion3 = [[f64; 3]; 3];

/// One row `Phi = d . (p - p0)` of a sensor point p on a target point p0 along a direction d,
/// both moving (`p0`, `d` as [`Motion3`]), written into `phi_q_row`; returns `(Phi, Phi_t,
/// gamma)`. With v = J q' + (driven part) and a = J q'' + bias (model_api::SensorKinematics):
///
/// ```text
/// Phi_q = d^T J_linear
/// Phi_t = d' . (p - p0) + d . (v - J q' - p0')
/// gamma = -[d'' . (p - p0) + 2 d' . (v - p0') + d . (bias - p0'')]
/// ```
///
/// from `Phi' = d' . (p - p0) + d . (v - p0')` and its derivative at q'' = 0.
fn target_row(
    s: &SensorKinematics,
    qd: &[f64],
    p0: &Motion3,
    d: &Motion3,
    phi_q_row: &mut [f64],
) -> (f64, f64, f64) {
    let nq = qd.len();
    let dot3 = |a: &[f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let sub = |a: &[f64], b: &[f64; 3]| [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    let rel = sub(&s.position, &p0[0]);
    let rel_rate = sub(&s.velocity, &p0[1]);
    let rel_bias = sub(&s.acceleration_bias[..3], &p0[2]);
    let mut jqd = 0.0;
    for (j, r) in phi_q_row.iter_mut().enumerate() {
        *r = d[0][0] * s.jacobian[j]
            + d[0][1] * s.jacobian[nq + j]
            + d[0][2] * s.jacobian[2 * nq + j];
        jqd += *r * qd[j];
    }
    let phi = dot3(&d[0], rel);
    let phi_t = dot3(&d[1], rel) + dot3(&d[0], rel_rate) - jqd;
    let gamma = -(dot3(&d[2], rel) + 2.0 * dot3(&d[1], rel_rate) + dot3(&d[0], rel_bias));
    (phi, phi_t, gamma)
}

/// A sensor point held at a ground point along chosen ground-fixed directions:
/// `Phi_i = d_i . (p_sensor(q, t) - p_ground) = 0`.
///
/// From [`SensorKinematics`]: `Phi_q` rows are `d_i^T J_linear`, `Phi_t = d_i . (v - J_linear q')`
/// (the driven part of the velocity), and since `a = J q'' + acceleration_bias`,
/// `gamma_i = -d_i . acceleration_bias_linear`. The special case of [`SensorOnTarget`] with a
/// fixed target.
#[derive(Debug, Clone, PartialEq)]
pub struct SensorFixed {
    pub sensor: usize,
    pub ground_point: [f64; 3],
    /// Unit (or any non-zero) directions in the ground frame, one equation each.
    pub directions: Vec<[f64; 3]>,
}

/// The sensor index against the model's sensors (shared by the sensor constraints).
fn check_sensor(sensor: usize, model: &model_api::ModelInfo) -> Result<(), String> {
    if sensor >= model.sensors.len() {
        return Err(format!(
            "sensor index {sensor} out of range: model `{}` has {} sensors",
            model.name,
            model.sensors.len()
        ));
    }
    Ok(())
}

impl RuntimeConstraint for SensorFixed {
    fn check(&self, model: &model_api::ModelInfo) -> Result<(), String> {
        check_sensor(self.sensor, model)?;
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
        let p0 = [self.ground_point, [0.0; 3], [0.0; 3]];
        for (i, d) in self.directions.iter().enumerate() {
            let d = [*d, [0.0; 3], [0.0; 3]];
            let row = &mut out.phi_q[i * nq..(i + 1) * nq];
            (out.phi[i], out.phi_t[i], out.gamma[i]) = target_row(s, ctx.x.qd, &p0, &d, row);
        }
    }
}

/// The motion of a target: a point p0 and directions d_i, each with its first and second
/// total time derivatives. They may depend on time and on the driven coordinates (their values,
/// rates and accelerations are in the inputs, and the derivatives must include them), not on q
/// or q': a q-dependence would be missing from Phi_q.
pub trait TargetMotion {
    /// Number of directions, one equation each (fixed for the target's life).
    fn count(&self) -> usize;
    /// `[p0, p0', p0'']` in the ground frame.
    fn point(&self, x: &Inputs) -> Motion3;
    /// `[d_i, d_i', d_i'']` in the ground frame. A direction of length |d| scales its row by
    /// |d|, and so its multiplier by 1 / |d|.
    fn direction(&self, i: usize, x: &Inputs) -> Motion3;
}

/// A sensor point held on a moving target point along moving directions (a wheel on a curved,
/// driven track; a pin following a prescribed path): `Phi_i = d_i(t) . (p_sensor(q, t) - p0(t))`,
/// with `Phi_t` and `gamma` as in [`target_row`] (docs/constraints.md).
#[derive(Debug, Clone, PartialEq)]
pub struct SensorOnTarget<T> {
    pub sensor: usize,
    pub target: T,
}

impl<T: TargetMotion> RuntimeConstraint for SensorOnTarget<T> {
    fn check(&self, model: &model_api::ModelInfo) -> Result<(), String> {
        check_sensor(self.sensor, model)
    }
    fn count(&self) -> usize {
        self.target.count()
    }
    fn eval(&self, ctx: &ConstraintContext, out: ConstraintRows<'_>) {
        let s = &ctx.sensors[self.sensor];
        let nq = ctx.x.q.len();
        let p0 = self.target.point(ctx.x);
        for i in 0..self.target.count() {
            let d = self.target.direction(i, ctx.x);
            let row = &mut out.phi_q[i * nq..(i + 1) * nq];
            (out.phi[i], out.phi_t[i], out.gamma[i]) = target_row(s, ctx.x.qd, &p0, &d, row);
        }
    }
}
