//! Ground-frame kinematics of frames and mounted points: what sensors report and what force
//! elements need, and the transpose of point Jacobians (generalised forces of a wrench).
use super::dynamics::{JointValues, forward};
use super::mechanism::{FrameMotion, Mechanism, Mount};
use super::real::Real;
use super::spatial::{Mat3, Vec3};

/// A frame's kinematics in ground coordinates (velocities of its origin).
#[derive(Debug, Clone, Copy)]
pub struct WorldFrame<S> {
    pub rotation: Mat3<S>,
    pub origin: Vec3<S>,
    pub angular_velocity: Vec3<S>,
    pub velocity: Vec3<S>,
    pub angular_acceleration: Vec3<S>,
    pub acceleration: Vec3<S>,
}

impl<S: Real> WorldFrame<S> {
    fn ground() -> Self {
        let z = Vec3::zero();
        WorldFrame {
            rotation: Mat3::identity(),
            origin: z,
            angular_velocity: z,
            velocity: z,
            angular_acceleration: z,
            acceleration: z,
        }
    }
}

/// Ground-frame kinematics of every frame, without gravity (accelerations are those of
/// the given joint accelerations).
pub fn world_frames<S: Real>(mech: &Mechanism<S>, x: JointValues<S>) -> Vec<WorldFrame<S>> {
    let local = forward(mech, x, Vec3::zero());
    let mut out: Vec<WorldFrame<S>> = Vec::with_capacity(local.len());
    for (k, l) in local.iter().enumerate() {
        let parent = mech.frames[k]
            .parent
            .map_or(WorldFrame::ground(), |p| out[p]);
        let rotation = parent.rotation.mul(&l.rotation);
        out.push(WorldFrame {
            rotation,
            origin: parent.origin.add(parent.rotation.mul_vec(l.position)),
            angular_velocity: rotation.mul_vec(l.angular_velocity),
            velocity: rotation.mul_vec(l.velocity),
            angular_acceleration: rotation.mul_vec(l.angular_acceleration),
            acceleration: rotation.mul_vec(l.acceleration),
        });
    }
    out
}

/// Kinematics of a mounted frame: position, rotation, velocities and accelerations.
pub fn mounted<S: Real>(world: &[WorldFrame<S>], m: &Mount<S>) -> WorldFrame<S> {
    let f = m.frame.map_or(WorldFrame::ground(), |k| world[k]);
    let r = f.rotation.mul_vec(m.position);
    let w = f.angular_velocity;
    WorldFrame {
        rotation: f.rotation.mul(&m.rotation),
        origin: f.origin.add(r),
        angular_velocity: w,
        velocity: f.velocity.add(w.cross(r)),
        angular_acceleration: f.angular_acceleration,
        acceleration: f
            .acceleration
            .add(f.angular_acceleration.cross(r))
            .add(w.cross(w.cross(r))),
    }
}

/// Free coordinates that move `frame`, with their ground-frame axis and the point the axis
/// passes through: (slot, revolute?, axis, origin).
fn moving_joints<'a, S: Real>(
    mech: &'a Mechanism<S>,
    world: &'a [WorldFrame<S>],
    frame: Option<usize>,
) -> impl Iterator<Item = (usize, bool, Vec3<S>, Vec3<S>)> + 'a {
    mech.ancestors(frame).filter_map(move |k| {
        let w = &world[k];
        match mech.frames[k].motion {
            FrameMotion::Revolute { axis, slot } if slot < mech.nq => Some((
                slot,
                true,
                w.rotation.mul_vec(Vec3::from_f64(axis)),
                w.origin,
            )),
            FrameMotion::Prismatic { axis, slot } if slot < mech.nq => Some((
                slot,
                false,
                w.rotation.mul_vec(Vec3::from_f64(axis)),
                w.origin,
            )),
            _ => None,
        }
    })
}

/// The 6 x nq Jacobian (row-major, [linear; angular]) of a point at ground position `point`
/// moving with `frame`.
pub fn point_jacobian<S: Real>(
    mech: &Mechanism<S>,
    world: &[WorldFrame<S>],
    frame: Option<usize>,
    point: Vec3<S>,
) -> Vec<S> {
    let nq = mech.nq;
    let mut j = vec![S::zero(); 6 * nq];
    for (slot, revolute, axis, origin) in moving_joints(mech, world, frame) {
        let (lin, ang) = if revolute {
            (axis.cross(point.sub(origin)), axis)
        } else {
            (axis, Vec3::zero())
        };
        for r in 0..3 {
            j[r * nq + slot] = lin.0[r];
            j[(r + 3) * nq + slot] = ang.0[r];
        }
    }
    j
}

/// Adds to `q_forces` the generalised forces J^T [force; torque] of a wrench (ground
/// coordinates) applied at ground position `point` on `frame`.
pub fn apply_wrench<S: Real>(
    mech: &Mechanism<S>,
    world: &[WorldFrame<S>],
    frame: Option<usize>,
    point: Vec3<S>,
    force: Vec3<S>,
    torque: Vec3<S>,
    q_forces: &mut [S],
) {
    for (slot, revolute, axis, origin) in moving_joints(mech, world, frame) {
        let work = if revolute {
            axis.dot(point.sub(origin).cross(force).add(torque))
        } else {
            axis.dot(force)
        };
        q_forces[slot] = q_forces[slot] + work;
    }
}
