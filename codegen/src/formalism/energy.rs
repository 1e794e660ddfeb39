//! Mechanical energy: kinetic, gravitational and elastic (the springs of the force elements).
//! Used to check conservation and that the force elements are the gradients of their
//! potentials.
use super::dynamics::{forward, JointValues};
use super::kinematics::{mounted, world_frames};
use super::mechanism::Mechanism;
use super::real::Real;
use super::spatial::Vec3;
use model_spec::{ForceElement, Model};

/// Mechanical energy at a state, J.
#[derive(Debug, Clone, Copy)]
pub struct Energy<S> {
    pub kinetic: S,
    pub gravity: S,
    /// Of the springs of the force elements.
    pub elastic: S,
}

impl<S: Real> Energy<S> {
    pub fn total(&self) -> S {
        self.kinetic + self.gravity + self.elastic
    }
}

pub fn energy<S: Real>(model: &Model, mech: &Mechanism<S>, x: JointValues<S>) -> Energy<S> {
    let local = forward(mech, x, Vec3::zero());
    let world = world_frames(mech, x);
    let half = S::from_f64(0.5);
    let (mut kinetic, mut gravity, mut elastic) = (S::zero(), S::zero(), S::zero());
    for (k, frame) in mech.frames.iter().enumerate() {
        let Some(mp) = &frame.mass else { continue };
        let (w, v) = (local[k].angular_velocity, local[k].velocity);
        let v_com = v.add(w.cross(mp.com));
        kinetic = kinetic + half * (mp.mass * v_com.dot(v_com) + w.dot(mp.inertia.mul_vec(w)));
        let p_com = world[k].origin.add(world[k].rotation.mul_vec(mp.com));
        gravity = gravity - mp.mass * mech.gravity.dot(p_com);
    }
    for element in &model.forces {
        elastic = elastic + elastic_energy(element, mech, &world, x) * half;
    }
    Energy { kinetic, gravity, elastic }
}

/// Twice the elastic energy of one force element.
fn elastic_energy<S: Real>(element: &ForceElement, mech: &Mechanism<S>, world: &[super::kinematics::WorldFrame<S>], x: JointValues<S>) -> S {
    match element {
        ForceElement::SpringDamper { a, b, stiffness, free_length, .. } => {
            let (pa, pb) = (mounted(world, &mech.mount(a)), mounted(world, &mech.mount(b)));
            let d = pb.origin.sub(pa.origin);
            let stretch = d.dot(d).sqrt() - mech.lower(free_length);
            mech.lower(stiffness) * stretch * stretch
        }
        ForceElement::Bushing { a, b, stiffness, rotational_stiffness, .. } => {
            let (fa, fb) = (mounted(world, &mech.mount(a)), mounted(world, &mech.mount(b)));
            let d = fa.rotation.tr_mul_vec(fb.origin.sub(fa.origin));
            let theta = fa.rotation.transpose().mul(&fb.rotation).vee_skew().0;
            (0..3).fold(S::zero(), |e, i| {
                e + mech.lower(&stiffness[i]) * d.0[i] * d.0[i] + mech.lower(&rotational_stiffness[i]) * theta[i] * theta[i]
            })
        }
        ForceElement::JointSpringDamper { coordinate, stiffness, rest, .. } => {
            let slot = mech.coordinate_slot[*coordinate];
            let s = x.q[slot] - mech.lower(rest);
            mech.lower(stiffness) * s * s
        }
    }
}
