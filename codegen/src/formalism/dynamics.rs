//! The recursive Newton-Euler formalism (physics.md 4.2), written once over a generic scalar:
//! forward kinematics from the ground, the backward force recursion projected on the joint
//! axes (bias), and the composite-rigid-body recursion for the mass matrix.
//!
//! Frame-local coordinates throughout: frame k's velocity (w, v) is that of its origin,
//! expressed in frame k, so inertias stay constant and elementary joints stay sparse.
use super::mechanism::{Frame, FrameMotion, Mechanism};
use super::real::Real;
use super::spatial::{Mat3, Vec3};

/// Joint-space values, indexed by slot (free coordinates, then driven ones).
#[derive(Debug, Clone, Copy)]
pub struct JointValues<'a, S> {
    pub q: &'a [S],
    pub qd: &'a [S],
    pub qdd: &'a [S],
}

/// Kinematics of one frame, in its own coordinates.
#[derive(Debug, Clone, Copy)]
pub struct FrameKinematics<S> {
    /// Placement in the parent: x_parent = rotation x_frame + position.
    pub rotation: Mat3<S>,
    pub position: Vec3<S>,
    pub angular_velocity: Vec3<S>,
    pub velocity: Vec3<S>,
    pub angular_acceleration: Vec3<S>,
    pub acceleration: Vec3<S>,
}

/// Placement of a frame in its parent at joint position `q`.
pub fn placement<S: Real>(frame: &Frame<S>, q: &[S]) -> (Mat3<S>, Vec3<S>) {
    let (r0, p0) = (frame.offset_rotation, frame.offset_position);
    match frame.motion {
        FrameMotion::Fixed => (r0, p0),
        FrameMotion::Revolute { axis, slot } => (r0.mul(&Mat3::rotation(axis, q[slot])), p0),
        FrameMotion::Prismatic { axis, slot } => {
            (r0, p0.add(r0.mul_vec(Vec3::from_f64(axis)).scale(q[slot])))
        }
    }
}

/// Forward recursion from the ground. `base_acceleration` is the ground's acceleration
/// (minus gravity gives the gravity terms of inverse dynamics; zero for sensor kinematics).
pub fn forward<S: Real>(
    mech: &Mechanism<S>,
    x: JointValues<S>,
    base_acceleration: Vec3<S>,
) -> Vec<FrameKinematics<S>> {
    let mut out: Vec<FrameKinematics<S>> = Vec::with_capacity(mech.frames.len());
    for frame in &mech.frames {
        let (rotation, position) = placement(frame, x.q);
        let (w_p, v_p, dw_p, a_p) = match frame.parent {
            None => (Vec3::zero(), Vec3::zero(), Vec3::zero(), base_acceleration),
            Some(p) => {
                let k = &out[p];
                (
                    k.angular_velocity,
                    k.velocity,
                    k.angular_acceleration,
                    k.acceleration,
                )
            }
        };
        let w_in = rotation.tr_mul_vec(w_p); // parent's angular velocity, in this frame
        let mut w = w_in;
        let mut v = rotation.tr_mul_vec(v_p.add(w_p.cross(position)));
        let mut dw = rotation.tr_mul_vec(dw_p);
        let mut a = rotation.tr_mul_vec(
            a_p.add(dw_p.cross(position))
                .add(w_p.cross(w_p.cross(position))),
        );
        match frame.motion {
            FrameMotion::Fixed => {}
            FrameMotion::Revolute { axis, slot } => {
                let axis = Vec3::from_f64(axis);
                let rate = axis.scale(x.qd[slot]);
                w = w.add(rate);
                dw = dw.add(axis.scale(x.qdd[slot])).add(w_in.cross(rate));
            }
            FrameMotion::Prismatic { axis, slot } => {
                let axis = Vec3::from_f64(axis);
                let rate = axis.scale(x.qd[slot]);
                v = v.add(rate);
                a = a
                    .add(axis.scale(x.qdd[slot]))
                    .add(w_in.cross(rate).scale(S::from_f64(2.0)));
            }
        }
        out.push(FrameKinematics {
            rotation,
            position,
            angular_velocity: w,
            velocity: v,
            angular_acceleration: dw,
            acceleration: a,
        });
    }
    out
}

/// Inverse dynamics: the joint forces that produce `x.qdd` under gravity, for the free slots
/// (length nq). With the free accelerations zero this is the bias vector c(q, q', t).
pub fn inverse_dynamics<S: Real>(mech: &Mechanism<S>, x: JointValues<S>) -> Vec<S> {
    let kin = forward(mech, x, mech.gravity.neg());
    let n = mech.frames.len();
    let mut force = vec![Vec3::<S>::zero(); n];
    let mut moment = vec![Vec3::<S>::zero(); n];
    let mut tau = vec![S::zero(); mech.nq];
    for k in (0..n).rev() {
        let frame = &mech.frames[k];
        let kk = &kin[k];
        if let Some(mp) = &frame.mass {
            let (w, c) = (kk.angular_velocity, mp.com);
            let a_com = kk
                .acceleration
                .add(kk.angular_acceleration.cross(c))
                .add(w.cross(w.cross(c)));
            let f = a_com.scale(mp.mass);
            let i = &mp.inertia;
            let n_com = i
                .mul_vec(kk.angular_acceleration)
                .add(w.cross(i.mul_vec(w)));
            force[k] = force[k].add(f);
            moment[k] = moment[k].add(n_com).add(c.cross(f));
        }
        if let Some((slot, t)) = project_wrench(frame.motion, moment[k], force[k])
            && slot < mech.nq
        {
            tau[slot] = t;
        }
        if let Some(p) = frame.parent {
            let f = kk.rotation.mul_vec(force[k]);
            let m = kk.rotation.mul_vec(moment[k]).add(kk.position.cross(f));
            force[p] = force[p].add(f);
            moment[p] = moment[p].add(m);
        }
    }
    tau
}

fn project_wrench<S: Real>(
    motion: FrameMotion,
    moment: Vec3<S>,
    force: Vec3<S>,
) -> Option<(usize, S)> {
    match motion {
        FrameMotion::Fixed => None,
        FrameMotion::Revolute { axis, slot } => Some((slot, Vec3::from_f64(axis).dot(moment))),
        FrameMotion::Prismatic { axis, slot } => Some((slot, Vec3::from_f64(axis).dot(force))),
    }
}

/// Rigid-body inertia about a frame's origin: mass, first moment h = m c, inertia I_o.
#[derive(Debug, Clone, Copy)]
pub(super) struct SpatialInertia<S> {
    pub(super) mass: S,
    pub(super) first_moment: Vec3<S>,
    pub(super) inertia: Mat3<S>,
}

impl<S: Real> SpatialInertia<S> {
    fn zero() -> Self {
        SpatialInertia {
            mass: S::zero(),
            first_moment: Vec3::zero(),
            inertia: Mat3([[S::zero(); 3]; 3]),
        }
    }
    /// I_o = I_c - m [c]x^2 (parallel axes).
    pub(super) fn from_mass(m: S, c: Vec3<S>, i_com: Mat3<S>) -> Self {
        let cx = c.skew();
        SpatialInertia {
            mass: m,
            first_moment: c.scale(m),
            inertia: upper_mirrored(i_com.sub(&cx.mul(&cx).scale(m))),
        }
    }
    fn add(&self, o: &Self) -> Self {
        SpatialInertia {
            mass: self.mass + o.mass,
            first_moment: self.first_moment.add(o.first_moment),
            inertia: self.inertia.add(&o.inertia),
        }
    }
    /// The same inertia seen from the parent frame (x_parent = r x + p):
    /// I' = R I R^T - [p]x[Rh]x - [Rh]x[p]x - m [p]x^2.
    fn seen_from_parent(&self, r: &Mat3<S>, p: Vec3<S>) -> Self {
        let rh = r.mul_vec(self.first_moment);
        let (px, rhx) = (p.skew(), rh.skew());
        let rot = r.mul(&self.inertia).mul(&r.transpose());
        let inertia = rot
            .sub(&px.mul(&rhx))
            .sub(&rhx.mul(&px))
            .sub(&px.mul(&px).scale(self.mass));
        SpatialInertia {
            mass: self.mass,
            first_moment: rh.add(p.scale(self.mass)),
            inertia: upper_mirrored(inertia),
        }
    }
    /// Momentum (moment about the origin, linear) of a unit motion of the joint.
    fn momentum(&self, motion: FrameMotion) -> (Vec3<S>, Vec3<S>) {
        match motion {
            FrameMotion::Fixed => (Vec3::zero(), Vec3::zero()),
            FrameMotion::Revolute { axis, .. } => {
                let a = Vec3::from_f64(axis);
                (self.inertia.mul_vec(a), a.cross(self.first_moment))
            }
            FrameMotion::Prismatic { axis, .. } => {
                let a = Vec3::from_f64(axis);
                (self.first_moment.cross(a), a.scale(self.mass))
            }
        }
    }
}

/// A symmetric matrix from its upper triangle: the lower entries, equal in exact arithmetic but
/// written differently, are then not computed at all (a third of an inertia transform).
pub(super) fn upper_mirrored<S: Real>(m: Mat3<S>) -> Mat3<S> {
    let u = m.0;
    Mat3([
        [u[0][0], u[0][1], u[0][2]],
        [u[0][1], u[1][1], u[1][2]],
        [u[0][2], u[1][2], u[2][2]],
    ])
}

/// The mass matrix by the composite-rigid-body recursion: nq x nq, row-major, symmetric;
/// each entry is computed once (for an ancestor-descendant pair) and stored in both places.
pub fn mass_matrix<S: Real>(mech: &Mechanism<S>, q: &[S]) -> Vec<S> {
    let n = mech.frames.len();
    let placements: Vec<(Mat3<S>, Vec3<S>)> = mech.frames.iter().map(|f| placement(f, q)).collect();
    let mut composite: Vec<SpatialInertia<S>> = mech
        .frames
        .iter()
        .map(|f| {
            f.mass.map_or(SpatialInertia::zero(), |m| {
                SpatialInertia::from_mass(m.mass, m.com, m.inertia)
            })
        })
        .collect();
    for k in (0..n).rev() {
        if let Some(p) = mech.frames[k].parent {
            let (r, pos) = &placements[k];
            let seen = composite[k].seen_from_parent(r, *pos);
            composite[p] = composite[p].add(&seen);
        }
    }
    let nq = mech.nq;
    let mut m = vec![S::zero(); nq * nq];
    for (j, frame) in mech.frames.iter().enumerate() {
        let col = match frame.motion.slot() {
            Some(s) if s < nq => s,
            _ => continue,
        };
        let (mut moment, mut force) = composite[j].momentum(frame.motion);
        let mut k = j;
        loop {
            if let Some((row, value)) = project_wrench(mech.frames[k].motion, moment, force)
                && row < nq
            {
                m[row * nq + col] = value;
                m[col * nq + row] = value;
            }
            let Some(p) = mech.frames[k].parent else {
                break;
            };
            let (r, pos) = &placements[k];
            force = r.mul_vec(force);
            moment = r.mul_vec(moment).add(pos.cross(force));
            k = p;
        }
    }
    m
}
