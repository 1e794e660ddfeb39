//! The model lowered to what the recursions walk: a tree of frames, each moved from its
//! parent by at most one elementary motion (a multi-DOF joint becomes a chain of massless
//! intermediate frames), with every constant already a scalar of type `S`.
use super::real::Real;
use super::spatial::{Mat3, Vec3};
use model_spec::{Attachment, Axis, Expr, Func, Model, MotionKind, Placement};

/// Where a frame's coordinate lives in the arrays the recursions take: free coordinates
/// first (0..nq), then driven ones (nq..nq+nd).
pub type Slot = usize;

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FrameMotion {
    Fixed,
    Revolute { axis: [f64; 3], slot: Slot },
    Prismatic { axis: [f64; 3], slot: Slot },
}

impl FrameMotion {
    pub fn slot(&self) -> Option<Slot> {
        match self {
            FrameMotion::Fixed => None,
            FrameMotion::Revolute { slot, .. } | FrameMotion::Prismatic { slot, .. } => Some(*slot),
        }
    }
}

/// Mass properties in the frame: mass, centre of mass, inertia about the centre of mass.
#[derive(Debug, Clone, Copy)]
pub struct MassProperties<S> {
    pub mass: S,
    pub com: Vec3<S>,
    pub inertia: Mat3<S>,
}

#[derive(Debug, Clone)]
pub struct Frame<S> {
    pub parent: Option<usize>,
    /// Fixed placement in the parent frame, applied before the motion.
    pub offset_rotation: Mat3<S>,
    pub offset_position: Vec3<S>,
    pub motion: FrameMotion,
    pub mass: Option<MassProperties<S>>,
}

/// A frame fixed on a mechanism frame (`None`: the ground).
#[derive(Debug, Clone, Copy)]
pub struct Mount<S> {
    pub frame: Option<usize>,
    pub rotation: Mat3<S>,
    pub position: Vec3<S>,
}

#[derive(Debug, Clone)]
pub struct Mechanism<S> {
    pub frames: Vec<Frame<S>>,
    /// Frame index of each model body (the frame after all its joint's motions).
    pub body_frame: Vec<usize>,
    pub gravity: Vec3<S>,
    pub nq: usize,
    pub nd: usize,
    /// Slot of each model coordinate.
    pub coordinate_slot: Vec<Slot>,
    /// Every parameter's value as a scalar, in model order.
    pub parameters: Vec<S>,
}

impl<S: Real> Mechanism<S> {
    /// Lowers `model`; `runtime_param(k)` gives the scalar of the k-th runtime parameter
    /// (an input symbol for the generator, a number for the numeric engine).
    pub fn new(model: &Model, mut runtime_param: impl FnMut(usize) -> S) -> Self {
        let parameters = lower_parameters(model, &mut runtime_param);
        let lower = |e: &Expr| lower_expr(e, &parameters);
        let coordinate_slot = coordinate_slots(model);
        let mut frames: Vec<Frame<S>> = Vec::new();
        let mut body_frame = Vec::with_capacity(model.bodies.len());
        for body in &model.bodies {
            let mut parent = body.parent.map(|b| body_frame[b]);
            let (offset_rotation, offset_position) = placement(&body.joint.offset, &lower);
            let motions: Vec<FrameMotion> = body
                .joint
                .motions
                .iter()
                .map(|m| {
                    let (axis, slot) = (m.axis.vector(), coordinate_slot[m.coordinate]);
                    match m.kind {
                        MotionKind::Rotation => FrameMotion::Revolute { axis, slot },
                        MotionKind::Translation => FrameMotion::Prismatic { axis, slot },
                    }
                })
                .collect();
            let motions = if motions.is_empty() {
                vec![FrameMotion::Fixed]
            } else {
                motions
            };
            for (k, motion) in motions.iter().enumerate() {
                let first = k == 0;
                frames.push(Frame {
                    parent,
                    offset_rotation: if first {
                        offset_rotation
                    } else {
                        Mat3::identity()
                    },
                    offset_position: if first { offset_position } else { Vec3::zero() },
                    motion: *motion,
                    mass: None,
                });
                parent = Some(frames.len() - 1);
            }
            let i = &body.inertia;
            let [xx, yy, zz, xy, xz, yz] =
                [&i.ixx, &i.iyy, &i.izz, &i.ixy, &i.ixz, &i.iyz].map(lower);
            let last = frames.len() - 1;
            frames[last].mass = Some(MassProperties {
                mass: lower(&body.mass),
                com: Vec3(body.com.clone().map(|e| lower(&e))),
                inertia: Mat3([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]]),
            });
            body_frame.push(last);
        }
        let nd = model.driven_coordinates().len();
        Mechanism {
            frames,
            body_frame,
            gravity: Vec3(model.gravity.clone().map(|e| lower(&e))),
            nq: model.coordinates.len() - nd,
            nd,
            coordinate_slot,
            parameters,
        }
    }

    pub fn lower(&self, e: &Expr) -> S {
        lower_expr(e, &self.parameters)
    }

    /// A frame fixed on a body (or the ground).
    pub fn mount(&self, a: &Attachment) -> Mount<S> {
        let (rotation, position) = placement(&a.placement, &|e| self.lower(e));
        Mount {
            frame: a.body.map(|b| self.body_frame[b]),
            rotation,
            position,
        }
    }

    /// Frames from `frame` to the root (inclusive).
    pub fn ancestors(&self, frame: Option<usize>) -> impl Iterator<Item = usize> + '_ {
        std::iter::successors(frame, |&k| self.frames[k].parent)
    }
}

fn coordinate_slots(model: &Model) -> Vec<Slot> {
    let (mut free, mut driven) = (0, model.free_coordinates().len());
    model
        .coordinates
        .iter()
        .map(|c| {
            let counter = if c.driven { &mut driven } else { &mut free };
            *counter += 1;
            *counter - 1
        })
        .collect()
}

fn lower_parameters<S: Real>(model: &Model, runtime_param: &mut impl FnMut(usize) -> S) -> Vec<S> {
    let mut values: Vec<S> = Vec::with_capacity(model.parameters.len());
    let mut k = 0;
    for p in &model.parameters {
        let v = if p.runtime {
            k += 1;
            runtime_param(k - 1)
        } else {
            lower_expr(&p.expr, &values)
        };
        values.push(v);
    }
    values
}

pub fn lower_expr<S: Real>(e: &Expr, params: &[S]) -> S {
    let l = |x: &Expr| lower_expr(x, params);
    match e {
        Expr::Num(x) => S::from_f64(*x),
        Expr::Param(i) => params[*i],
        Expr::Neg(a) => -l(a),
        Expr::Add(a, b) => l(a) + l(b),
        Expr::Sub(a, b) => l(a) - l(b),
        Expr::Mul(a, b) => l(a) * l(b),
        Expr::Div(a, b) => l(a) / l(b),
        Expr::Pow(a, b) => l(a).powf(l(b)),
        Expr::Call(f, args) => {
            let a: Vec<S> = args.iter().map(l).collect();
            match f {
                Func::Sin => a[0].sin(),
                Func::Cos => a[0].cos(),
                Func::Tan => a[0].tan(),
                Func::Asin => a[0].asin(),
                Func::Acos => a[0].acos(),
                Func::Atan => a[0].atan(),
                Func::Atan2 => a[0].atan2(a[1]),
                Func::Sqrt => a[0].sqrt(),
                Func::Abs => a[0].abs(),
                Func::Exp => a[0].exp(),
                Func::Ln => a[0].ln(),
                Func::Min => a[0].min(a[1]),
                Func::Max => a[0].max(a[1]),
            }
        }
    }
}

/// Rotation (intrinsic sequence) and position of a placement.
fn placement<S: Real>(p: &Placement, lower: &impl Fn(&Expr) -> S) -> (Mat3<S>, Vec3<S>) {
    let rotation = p
        .rotations
        .iter()
        .fold(Mat3::identity(), |r, (axis, angle): &(Axis, Expr)| {
            r.mul(&Mat3::rotation(axis.vector(), lower(angle)))
        });
    (rotation, Vec3(p.position.clone().map(|e| lower(&e))))
}
