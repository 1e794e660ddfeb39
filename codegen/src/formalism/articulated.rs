//! Forward dynamics by the articulated-body algorithm (Featherstone, Rigid Body Dynamics
//! Algorithms, 2008, ch. 7, Table 7.1): q'' = M^-1 (tau - bias) in three passes over the frames,
//! O(N) where the dense route (composite-rigid-body M, recursive Newton-Euler bias, Cholesky)
//! is O(N^2) to build and O(N^3) to solve. Only for trees: a closed loop has no such recursion.
//!
//! Spatial vectors in frame-local coordinates, about the frame's origin, (angular; linear) for
//! motions and (moment; force) for forces, as in `dynamics.rs`; but the accelerations here are
//! spatial ones (RBDA 2.11), not the classical accelerations of `dynamics::forward`.
//! Driven coordinates are prescribed motions: their acceleration enters the bias acceleration
//! and their joint passes the whole articulated inertia on, as a weld would.
use super::dynamics::{JointValues, SpatialInertia, placement, upper_mirrored};
use super::mechanism::{FrameMotion, Mechanism, Slot};
use super::real::Real;
use super::spatial::{Mat3, Vec3};

/// A spatial motion (angular velocity; velocity of the origin) or force (moment about the
/// origin; force).
#[derive(Debug, Clone, Copy)]
struct Spatial<S> {
    angular: Vec3<S>,
    linear: Vec3<S>,
}

#[allow(clippy::should_implement_trait)]
impl<S: Real> Spatial<S> {
    fn zero() -> Self {
        Spatial {
            angular: Vec3::zero(),
            linear: Vec3::zero(),
        }
    }
    fn add(self, o: Self) -> Self {
        Spatial {
            angular: self.angular.add(o.angular),
            linear: self.linear.add(o.linear),
        }
    }
    fn scale(self, s: S) -> Self {
        Spatial {
            angular: self.angular.scale(s),
            linear: self.linear.scale(s),
        }
    }
    fn dot(self, o: Self) -> S {
        self.angular.dot(o.angular) + self.linear.dot(o.linear)
    }
    /// self x m for a motion m (RBDA 2.31, `crm`).
    fn cross_motion(self, m: Self) -> Self {
        Spatial {
            angular: self.angular.cross(m.angular),
            linear: self
                .angular
                .cross(m.linear)
                .add(self.linear.cross(m.angular)),
        }
    }
    /// self x* f for a force f (RBDA 2.32, `crf`).
    fn cross_force(self, f: Self) -> Self {
        Spatial {
            angular: self
                .angular
                .cross(f.angular)
                .add(self.linear.cross(f.linear)),
            linear: self.angular.cross(f.linear),
        }
    }
    /// A motion of the parent seen in the frame placed at (r, p) in it: X m.
    fn motion_to_child(self, r: &Mat3<S>, p: Vec3<S>) -> Self {
        Spatial {
            angular: r.tr_mul_vec(self.angular),
            linear: r.tr_mul_vec(self.linear.sub(p.cross(self.angular))),
        }
    }
    /// A force of the frame placed at (r, p) seen in its parent: X^T f.
    fn force_to_parent(self, r: &Mat3<S>, p: Vec3<S>) -> Self {
        let force = r.mul_vec(self.linear);
        Spatial {
            angular: r.mul_vec(self.angular).add(p.cross(force)),
            linear: force,
        }
    }
}

/// A symmetric 6 x 6 (articulated) inertia [[a, b], [b^T, c]], a and c symmetric: force =
/// inertia * acceleration.
#[derive(Debug, Clone, Copy)]
struct Articulated<S> {
    a: Mat3<S>,
    b: Mat3<S>,
    c: Mat3<S>,
}

impl<S: Real> Articulated<S> {
    fn zero() -> Self {
        let z = Mat3([[S::zero(); 3]; 3]);
        Articulated { a: z, b: z, c: z }
    }
    /// A rigid body about the frame's origin: [[I_o, [h]x], [-[h]x, m 1]] (RBDA 2.63).
    fn rigid(body: &SpatialInertia<S>) -> Self {
        Articulated {
            a: body.inertia,
            b: body.first_moment.skew(),
            c: Mat3::identity().scale(body.mass),
        }
    }
    fn add(&self, o: &Self) -> Self {
        Articulated {
            a: self.a.add(&o.a),
            b: self.b.add(&o.b),
            c: self.c.add(&o.c),
        }
    }
    fn mul(&self, m: Spatial<S>) -> Spatial<S> {
        Spatial {
            angular: self.a.mul_vec(m.angular).add(self.b.mul_vec(m.linear)),
            linear: self.b.tr_mul_vec(m.angular).add(self.c.mul_vec(m.linear)),
        }
    }
    /// self - u u^T / d, given u / d: the inertia the joint's free motion no longer carries.
    fn minus_outer(&self, u: Spatial<S>, u_over_d: Spatial<S>) -> Self {
        let outer =
            |x: Vec3<S>, y: Vec3<S>| Mat3([0, 1, 2].map(|i| [0, 1, 2].map(|j| x.0[i] * y.0[j])));
        Articulated {
            a: upper_mirrored(self.a.sub(&outer(u_over_d.angular, u.angular))),
            b: self.b.sub(&outer(u_over_d.angular, u.linear)),
            c: upper_mirrored(self.c.sub(&outer(u_over_d.linear, u.linear))),
        }
    }
    /// X^T I X for the frame placed at (r, p) in its parent: rotated to the parent's axes, then
    /// shifted to its origin, [[a - k - k^T - [p]x c [p]x, b + [p]x c], [.., c]] with
    /// k = b [p]x (only the upper triangles of the symmetric blocks are computed).
    fn seen_from_parent(&self, r: &Mat3<S>, p: Vec3<S>) -> Self {
        let rotate = |m: &Mat3<S>| r.mul(m).mul(&r.transpose());
        let (a, b, c) = (rotate(&self.a), rotate(&self.b), rotate(&self.c));
        let px = p.skew();
        let k = b.mul(&px);
        Articulated {
            a: upper_mirrored(a.sub(&k).sub(&k.transpose()).sub(&px.mul(&c).mul(&px))),
            b: b.add(&px.mul(&c)),
            c: upper_mirrored(c),
        }
    }
}

/// The motion subspace S of a frame's joint (its unit motion) and the slot it moves.
fn joint_axis<S: Real>(motion: FrameMotion) -> Option<(Slot, Spatial<S>)> {
    let (slot, angular, linear) = match motion {
        FrameMotion::Fixed => return None,
        FrameMotion::Revolute { axis, slot } => (slot, Vec3::from_f64(axis), Vec3::zero()),
        FrameMotion::Prismatic { axis, slot } => (slot, Vec3::zero(), Vec3::from_f64(axis)),
    };
    Some((slot, Spatial { angular, linear }))
}

/// What the backward pass keeps of a free joint for the last pass: U = I^A S, 1 / D with
/// D = S^T U, and u = tau - S^T p^A.
#[derive(Debug, Clone, Copy)]
struct FreeJoint<S> {
    slot: Slot,
    axis: Spatial<S>,
    u_vec: Spatial<S>,
    d_inv: S,
    u: S,
}

/// q'' of the free slots (length nq) under the generalised forces `tau` (length nq), gravity
/// and the driven coordinates' prescribed motion (`x.qdd` beyond nq; the free entries of
/// `x.qdd` are not read). For a tree mechanism; a coordinate that moves no mass gives a
/// non-finite q'' (D = 0), as the dense M is then singular.
pub fn forward_dynamics<S: Real>(mech: &Mechanism<S>, x: JointValues<S>, tau: &[S]) -> Vec<S> {
    let place: Vec<(Mat3<S>, Vec3<S>)> = mech.frames.iter().map(|f| placement(f, x.q)).collect();
    let FirstPass {
        bias_acc,
        mut inertia,
        mut bias_force,
    } = velocity_pass(mech, x, &place);
    let mut free: Vec<Option<FreeJoint<S>>> = vec![None; mech.frames.len()];
    for k in (0..mech.frames.len()).rev() {
        let frame = &mech.frames[k];
        let (ia, pa, joint) = articulate(
            mech.nq,
            frame.motion,
            inertia[k],
            bias_force[k],
            bias_acc[k],
            tau,
        );
        free[k] = joint;
        if let Some(p) = frame.parent {
            let (r, pos) = &place[k];
            inertia[p] = inertia[p].add(&ia.seen_from_parent(r, *pos));
            bias_force[p] = bias_force[p].add(pa.force_to_parent(r, *pos));
        }
    }
    acceleration_pass(mech, &place, &bias_acc, &free)
}

/// One frame of the backward pass (RBDA Table 7.1): from its articulated inertia I^A, bias
/// force p^A and bias acceleration c, what it passes to its parent (I^a, p^a, in its own
/// coordinates) and, for a free joint, what the last pass needs. A driven or fixed joint passes
/// I^A whole.
fn articulate<S: Real>(
    nq: usize,
    motion: FrameMotion,
    ia: Articulated<S>,
    pa: Spatial<S>,
    c: Spatial<S>,
    tau: &[S],
) -> (Articulated<S>, Spatial<S>, Option<FreeJoint<S>>) {
    let Some((slot, axis)) = joint_axis(motion).filter(|(slot, _)| *slot < nq) else {
        return (ia, pa.add(ia.mul(c)), None);
    };
    let u_vec = ia.mul(axis);
    let d_inv = S::one() / axis.dot(u_vec);
    let u = tau[slot] - axis.dot(pa);
    let u_over_d = u_vec.scale(d_inv);
    let passed = ia.minus_outer(u_vec, u_over_d);
    let force = pa.add(passed.mul(c)).add(u_over_d.scale(u));
    let joint = FreeJoint {
        slot,
        axis,
        u_vec,
        d_inv,
        u,
    };
    (passed, force, Some(joint))
}

/// What the first pass gives per frame (the last two start the backward pass).
struct FirstPass<S> {
    /// c: velocity products and prescribed accelerations.
    bias_acc: Vec<Spatial<S>>,
    /// The rigid inertia of the frame's body (zero for a massless frame).
    inertia: Vec<Articulated<S>>,
    /// Its velocity-product force v x* I v (zero for a massless frame).
    bias_force: Vec<Spatial<S>>,
}

/// The first pass, from the ground: velocities, and from them [`FirstPass`].
fn velocity_pass<S: Real>(
    mech: &Mechanism<S>,
    x: JointValues<S>,
    place: &[(Mat3<S>, Vec3<S>)],
) -> FirstPass<S> {
    let n = mech.frames.len();
    let (mut vel, mut bias_acc) = (Vec::with_capacity(n), Vec::with_capacity(n));
    let (mut inertia, mut bias_force) = (Vec::with_capacity(n), Vec::with_capacity(n));
    for (k, frame) in mech.frames.iter().enumerate() {
        let (r, p) = &place[k];
        let mut v = frame
            .parent
            .map_or(Spatial::zero(), |i| vel[i])
            .motion_to_child(r, *p);
        let mut c = Spatial::zero();
        if let Some((slot, axis)) = joint_axis(frame.motion) {
            let joint = axis.scale(x.qd[slot]);
            v = v.add(joint);
            c = v.cross_motion(joint);
            if slot >= mech.nq {
                c = c.add(axis.scale(x.qdd[slot]));
            }
        }
        let body = frame
            .mass
            .map(|m| Articulated::rigid(&SpatialInertia::from_mass(m.mass, m.com, m.inertia)));
        inertia.push(body.unwrap_or(Articulated::zero()));
        bias_force.push(body.map_or(Spatial::zero(), |i| v.cross_force(i.mul(v))));
        vel.push(v);
        bias_acc.push(c);
    }
    FirstPass {
        bias_acc,
        inertia,
        bias_force,
    }
}

/// The last pass, from the ground (whose spatial acceleration is -gravity): q'' of each free
/// joint from its parent's acceleration, then its own.
fn acceleration_pass<S: Real>(
    mech: &Mechanism<S>,
    place: &[(Mat3<S>, Vec3<S>)],
    bias_acc: &[Spatial<S>],
    free: &[Option<FreeJoint<S>>],
) -> Vec<S> {
    let ground = Spatial {
        angular: Vec3::zero(),
        linear: mech.gravity.neg(),
    };
    let mut acc: Vec<Spatial<S>> = Vec::with_capacity(mech.frames.len());
    let mut qdd = vec![S::zero(); mech.nq];
    for (k, frame) in mech.frames.iter().enumerate() {
        let (r, p) = &place[k];
        let parent = frame.parent.map_or(ground, |i| acc[i]);
        let mut a = parent.motion_to_child(r, *p).add(bias_acc[k]);
        if let Some(j) = &free[k] {
            let q = (j.u - j.u_vec.dot(a)) * j.d_inv;
            qdd[j.slot] = q;
            a = a.add(j.axis.scale(q));
        }
        acc.push(a);
    }
    qdd
}
