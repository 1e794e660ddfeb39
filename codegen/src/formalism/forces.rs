//! Generalised forces of the force elements compiled into a model.
use super::dynamics::JointValues;
use super::kinematics::{WorldFrame, apply_wrench, mounted, world_frames};
use super::mechanism::Mechanism;
use super::real::Real;
use super::spatial::{Mat3, Vec3};
use model_spec::{ForceElement, Model};

/// Q of every force element (length nq).
pub fn generalized_forces<S: Real>(
    model: &Model,
    mech: &Mechanism<S>,
    x: JointValues<S>,
) -> Vec<S> {
    let world = world_frames(mech, x);
    let mut q = vec![S::zero(); mech.nq];
    for element in &model.forces {
        match element {
            ForceElement::SpringDamper {
                a,
                b,
                stiffness,
                damping,
                free_length,
                ..
            } => {
                let (ma, mb) = (mech.mount(a), mech.mount(b));
                let (pa, pb) = (mounted(&world, &ma), mounted(&world, &mb));
                let d = pb.origin.sub(pa.origin);
                let length = d.dot(d).sqrt();
                // At zero length the line of action is undefined: the unit vector is taken as
                // zero there (so is the force), in every engine alike. max(L, MIN_POSITIVE)
                // changes nothing for L >= 2.2e-308 m and keeps 1/L finite, so 0 * (1/L) is 0
                // in f64 as it is in the expression graph (which folds 0 * x to 0).
                let e = d.scale(S::one() / length.max(S::from_f64(f64::MIN_POSITIVE)));
                let rate = e.dot(pb.velocity.sub(pa.velocity));
                // tension positive; pulls b towards a (physics: F = k (L - L0) + c L')
                let tension = mech.lower(stiffness) * (length - mech.lower(free_length))
                    + mech.lower(damping) * rate;
                let on_b = e.scale(-tension);
                let zero = Vec3::zero();
                apply_wrench(mech, &world, mb.frame, pb.origin, on_b, zero, &mut q);
                apply_wrench(mech, &world, ma.frame, pa.origin, on_b.neg(), zero, &mut q);
            }
            ForceElement::Bushing {
                a,
                b,
                stiffness,
                damping,
                rotational_stiffness,
                rotational_damping,
                ..
            } => {
                let (ma, mb) = (mech.mount(a), mech.mount(b));
                let (fa, fb) = (mounted(&world, &ma), mounted(&world, &mb));
                let lower3 = |v: &[model_spec::Expr; 3]| Vec3([0, 1, 2].map(|i| mech.lower(&v[i])));
                let (force, torque) = bushing_wrench(
                    &fa,
                    &fb,
                    [
                        lower3(stiffness),
                        lower3(damping),
                        lower3(rotational_stiffness),
                        lower3(rotational_damping),
                    ],
                );
                // on b at its origin; on a at the same ground point (the point of a that
                // coincides with b's origin), which makes the translational part conservative
                apply_wrench(mech, &world, mb.frame, fb.origin, force, torque, &mut q);
                apply_wrench(
                    mech,
                    &world,
                    ma.frame,
                    fb.origin,
                    force.neg(),
                    torque.neg(),
                    &mut q,
                );
            }
            ForceElement::JointSpringDamper {
                coordinate,
                stiffness,
                damping,
                rest,
                ..
            } => {
                let slot = mech.coordinate_slot[*coordinate];
                if slot < mech.nq {
                    let f = -(mech.lower(stiffness) * (x.q[slot] - mech.lower(rest)))
                        - mech.lower(damping) * x.qd[slot];
                    q[slot] = q[slot] + f;
                }
            }
        }
    }
    q
}

/// Wrench on frame b of a linear bushing, in ground coordinates, exactly conservative for
/// its potential 1/2 (d^T K d + theta^T K_rot theta). Deflections: d, the position of b's origin
/// in frame a; theta = vee(skew(R_a^T R_b)), the rotation vector of b relative to a to first
/// order. Rates: their exact time derivatives, d' and theta' = A w (w the relative angular
/// velocity in frame b). The torque is the generalised force of theta, tau_b = -A^T (K_rot
/// theta + C_rot theta'), so the rotational part is the gradient of its potential at any angle
/// (to first order it is the familiar -K_rot theta). Gains: [k, c, k_rot, c_rot] per axis.
fn bushing_wrench<S: Real>(
    fa: &WorldFrame<S>,
    fb: &WorldFrame<S>,
    gains: [Vec3<S>; 4],
) -> (Vec3<S>, Vec3<S>) {
    let [k, c, kr, cr] = gains;
    let (ra, rb) = (&fa.rotation, &fb.rotation);
    let d = ra.tr_mul_vec(fb.origin.sub(fa.origin));
    let wa = ra.tr_mul_vec(fa.angular_velocity);
    let d_rate = ra.tr_mul_vec(fb.velocity.sub(fa.velocity)).sub(wa.cross(d));
    let rel: Mat3<S> = ra.transpose().mul(rb);
    let theta = rel.vee_skew();
    let rate = rel.vee_skew_rate();
    let theta_rate = rate.mul_vec(rb.tr_mul_vec(fb.angular_velocity.sub(fa.angular_velocity)));
    let per_axis = |g: Vec3<S>, x: Vec3<S>, h: Vec3<S>, y: Vec3<S>| {
        Vec3([0, 1, 2].map(|i| -(g.0[i] * x.0[i]) - h.0[i] * y.0[i]))
    };
    let force = ra.mul_vec(per_axis(k, d, c, d_rate));
    let torque = rb.mul_vec(rate.tr_mul_vec(per_axis(kr, theta, cr, theta_rate)));
    (force, torque)
}
