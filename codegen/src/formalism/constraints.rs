//! Loop-closure constraints (physics.md 4.3): Phi(q, t), Phi_q, Phi_t and
//! gamma = -(Phi_q q')_q q' - 2 Phi_qt q' - Phi_tt, from the ground-frame kinematics.
//!
//! Each constraint is a function of the relative kinematics of two mounted frames a and b.
//! Its rate is linear in the free rates through the point Jacobians (giving Phi_q), plus the
//! part due to the driven rates (Phi_t, from kinematics with the free rates set to zero); its
//! second derivative at q'' = 0 (with the driven accelerations) is -gamma. No symbolic
//! differentiation is needed, so the numeric engine evaluates exactly the same equations.
use super::dynamics::JointValues;
use super::kinematics::{mounted, point_jacobian, world_frames, WorldFrame};
use super::mechanism::Mechanism;
use super::real::Real;
use super::spatial::Vec3;
use model_spec::{Constraint, Model};

/// Constraint values, flattened like `model_api::ConstraintEval`.
#[derive(Debug, Clone)]
pub struct ConstraintOutputs<S> {
    pub phi: Vec<S>,
    /// m x nq, row-major.
    pub phi_q: Vec<S>,
    pub phi_t: Vec<S>,
    pub gamma: Vec<S>,
}

/// The two frames of a constraint, as seen in three kinematic passes.
struct Pair<S> {
    a: WorldFrame<S>,
    b: WorldFrame<S>,
    /// With only the driven rates (the explicit time dependence).
    a_t: WorldFrame<S>,
    b_t: WorldFrame<S>,
    /// 6 x nq Jacobians: of a at its own origin, of a at b's origin (the point of a that
    /// coincides with b, for relative motion seen from a), and of b at its origin.
    ja: Vec<S>,
    ja_at_b: Vec<S>,
    jb: Vec<S>,
}

impl<S: Real> Pair<S> {
    fn delta(&self) -> Vec3<S> {
        self.b.origin.sub(self.a.origin)
    }
    /// Row r (0..6) of J_b - J_a: the velocity of b's origin relative to a's.
    fn relative_row(&self, r: usize, nq: usize) -> Vec<S> {
        (0..nq).map(|c| self.jb[r * nq + c] - self.ja[r * nq + c]).collect()
    }
    /// Row r of J_b - J_a@b: b's velocity relative to the point of a where b is.
    fn relative_row_at_b(&self, r: usize, nq: usize) -> Vec<S> {
        (0..nq).map(|c| self.jb[r * nq + c] - self.ja_at_b[r * nq + c]).collect()
    }
}

/// Every constraint of the model. `x.qdd` holds zero free accelerations and the driven ones.
pub fn loop_constraints<S: Real>(model: &Model, mech: &Mechanism<S>, x: JointValues<S>) -> ConstraintOutputs<S> {
    let nq = mech.nq;
    let world = world_frames(mech, x);
    let zero_free: Vec<S> = (0..x.qd.len()).map(|i| if i < nq { S::zero() } else { x.qd[i] }).collect();
    let world_t = world_frames(mech, JointValues { q: x.q, qd: &zero_free, qdd: x.qdd });
    let mut out = ConstraintOutputs { phi: vec![], phi_q: vec![], phi_t: vec![], gamma: vec![] };
    for c in &model.constraints {
        let (a, b) = match c {
            Constraint::Rod { a, b, .. } | Constraint::Ball { a, b, .. } | Constraint::Cut { a, b, .. } => (a, b),
        };
        let (ma, mb) = (mech.mount(a), mech.mount(b));
        let (fa, fb) = (mounted(&world, &ma), mounted(&world, &mb));
        let pair = Pair {
            a: fa,
            b: fb,
            a_t: mounted(&world_t, &ma),
            b_t: mounted(&world_t, &mb),
            ja: point_jacobian(mech, &world, ma.frame, fa.origin),
            ja_at_b: point_jacobian(mech, &world, ma.frame, fb.origin),
            jb: point_jacobian(mech, &world, mb.frame, fb.origin),
        };
        match c {
            Constraint::Rod { length, .. } => rod(&pair, mech.lower(length), nq, &mut out),
            Constraint::Ball { .. } => ball(&pair, nq, &mut out),
            Constraint::Cut { components, .. } => cut(&pair, components, nq, &mut out),
        }
    }
    out
}

/// Phi = |p_b - p_a| - length.
fn rod<S: Real>(p: &Pair<S>, length: S, nq: usize, out: &mut ConstraintOutputs<S>) {
    let d = p.delta();
    let l = d.dot(d).sqrt();
    let e = d.scale(S::one() / l);
    let v = p.b.velocity.sub(p.a.velocity);
    let acc = p.b.acceleration.sub(p.a.acceleration);
    let rows: Vec<Vec<S>> = (0..3).map(|r| p.relative_row(r, nq)).collect();
    out.phi.push(l - length);
    out.phi_q.extend((0..nq).map(|c| e.0[0] * rows[0][c] + e.0[1] * rows[1][c] + e.0[2] * rows[2][c]));
    out.phi_t.push(e.dot(p.b_t.velocity.sub(p.a_t.velocity)));
    let ev = e.dot(v);
    out.gamma.push(-(e.dot(acc) + (v.dot(v) - ev * ev) / l));
}

/// Phi = p_b - p_a (ground coordinates).
fn ball<S: Real>(p: &Pair<S>, nq: usize, out: &mut ConstraintOutputs<S>) {
    let d = p.delta();
    let v_t = p.b_t.velocity.sub(p.a_t.velocity);
    let acc = p.b.acceleration.sub(p.a.acceleration);
    for r in 0..3 {
        out.phi.push(d.0[r]);
        out.phi_q.extend(p.relative_row(r, nq));
        out.phi_t.push(v_t.0[r]);
        out.gamma.push(-acc.0[r]);
    }
}

/// b's origin in frame a (x, y, z) and the skew part of Ra^T Rb (rx, ry, rz), as chosen.
fn cut<S: Real>(p: &Pair<S>, components: &[bool; 6], nq: usize, out: &mut ConstraintOutputs<S>) {
    let ra = &p.a.rotation;
    let d = p.delta();
    // position: r = Ra^T d, r' = Ra^T (v_b - v_a@b), r'' = Ra^T (d'' - alpha_a x d - 2 w_a x d' + w_a x (w_a x d))
    let relative_rate = |a: &WorldFrame<S>, b: &WorldFrame<S>| b.velocity.sub(a.velocity).sub(a.angular_velocity.cross(d));
    let (wa, dd) = (p.a.angular_velocity, p.b.velocity.sub(p.a.velocity));
    let acc = p.b.acceleration.sub(p.a.acceleration).sub(p.a.angular_acceleration.cross(d)).sub(wa.cross(dd).scale(S::from_f64(2.0))).add(wa.cross(wa.cross(d)));
    let r = ra.tr_mul_vec(d);
    let r_t = ra.tr_mul_vec(relative_rate(&p.a_t, &p.b_t));
    let r_dd = ra.tr_mul_vec(acc);
    let lin: Vec<Vec<S>> = (0..3).map(|i| p.relative_row_at_b(i, nq)).collect();
    for k in 0..3 {
        if components[k] {
            out.phi.push(r.0[k]);
            out.phi_q.extend((0..nq).map(|c| ra.0[0][k] * lin[0][c] + ra.0[1][k] * lin[1][c] + ra.0[2][k] * lin[2][c]));
            out.phi_t.push(r_t.0[k]);
            out.gamma.push(-r_dd.0[k]);
        }
    }
    if !components[3..].iter().any(|c| *c) {
        return;
    }
    // orientation: R = Ra^T Rb, R' = R [w]x with w = Rb^T (w_b - w_a), R'' = R ([w]x^2 + [w']x),
    // w' = Rb^T (alpha_b - alpha_a - w_b x (w_b - w_a)); phi = vee(skew(R)) is linear in R
    let rb = &p.b.rotation;
    let rel = ra.transpose().mul(rb);
    let omega = p.b.angular_velocity.sub(p.a.angular_velocity);
    let w = rb.tr_mul_vec(omega);
    let w_t = rb.tr_mul_vec(p.b_t.angular_velocity.sub(p.a_t.angular_velocity));
    let w_dot = rb.tr_mul_vec(p.b.angular_acceleration.sub(p.a.angular_acceleration).sub(p.b.angular_velocity.cross(omega)));
    let phi = rel.vee_skew();
    let rate = rel.vee_skew_rate(); // phi' = A w
    let ang: Vec<Vec<S>> = (3..6).map(|i| p.relative_row(i, nq)).collect();
    // J_w = Rb^T (J_b,ang - J_a,ang); phi_q = A J_w
    let j_w: Vec<Vec<S>> = (0..3).map(|i| (0..nq).map(|c| rb.0[0][i] * ang[0][c] + rb.0[1][i] * ang[1][c] + rb.0[2][i] * ang[2][c]).collect()).collect();
    let wx = w.skew();
    let phi_dd = rel.mul(&wx.mul(&wx).add(&w_dot.skew())).vee_skew();
    let phi_t = rate.mul_vec(w_t);
    for k in 0..3 {
        if components[3 + k] {
            out.phi.push(phi.0[k]);
            let a = &rate.0[k];
            out.phi_q.extend((0..nq).map(|c| a[0] * j_w[0][c] + a[1] * j_w[1][c] + a[2] * j_w[2][c]));
            out.phi_t.push(phi_t.0[k]);
            out.gamma.push(-phi_dd.0[k]);
        }
    }
}
