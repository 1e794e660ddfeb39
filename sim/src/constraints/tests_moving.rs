//! Constraints whose targets move (non-zero Phi_t, moving and turning directions) against
//! exact solutions, and constraint rows switched off and on.

use super::ode::{AugmentedOde, ReducedOde};
use super::test_models::{DrivenWire, RigidBody2d};
use super::*;
use crate::integrate::{Dopri5, Integrator, OdeSystem};
use model_api::Inputs;
use std::convert::Infallible;

fn inputs<'a>(q: &'a [f64], qd: &'a [f64], driven: &'a [[f64; 3]], t: f64) -> Inputs<'a> {
    Inputs {
        q,
        qd,
        driven,
        t,
        params: &[],
    }
}

/// A wire through the origin of the x-z plane turning at `omega`: one direction, the wire's
/// normal n(t) = (-sin wt, 0, cos wt).
struct TurningWire {
    omega: f64,
}

impl TargetMotion for TurningWire {
    fn count(&self) -> usize {
        1
    }
    fn point(&self, _x: &Inputs) -> Motion3 {
        [[0.0; 3]; 3]
    }
    fn direction(&self, _i: usize, x: &Inputs) -> Motion3 {
        let w = self.omega;
        let (s, c) = (w * x.t).sin_cos();
        [
            [-s, 0.0, c],
            [-w * c, 0.0, -w * s],
            [w * w * s, 0.0, -w * w * c],
        ]
    }
}

/// A pivot shaken along x and z, with two directions turning at `spin`; the second has length
/// `second_length` (its multiplier then scales as 1 / length).
struct ShakenPivot {
    amplitude: [f64; 2],
    freq: [f64; 2],
    spin: f64,
    second_length: f64,
}

impl ShakenPivot {
    fn new() -> Self {
        ShakenPivot {
            amplitude: [0.05, 0.08],
            freq: [7.0, 5.0],
            spin: 1.3,
            second_length: 2.0,
        }
    }
    /// Pivot acceleration at t.
    fn acceleration(&self, t: f64) -> [f64; 2] {
        let [a, b] = self.amplitude;
        let [f, g] = self.freq;
        [-a * f * f * (f * t).sin(), -b * g * g * (g * t).sin()]
    }
}

impl TargetMotion for ShakenPivot {
    fn count(&self) -> usize {
        2
    }
    fn point(&self, x: &Inputs) -> Motion3 {
        let t = x.t;
        let [a, b] = self.amplitude;
        let [f, g] = self.freq;
        let acc = self.acceleration(t);
        [
            [a * (f * t).sin(), 0.0, b * (g * t).sin()],
            [a * f * (f * t).cos(), 0.0, b * g * (g * t).cos()],
            [acc[0], 0.0, acc[1]],
        ]
    }
    fn direction(&self, i: usize, x: &Inputs) -> Motion3 {
        let w = self.spin;
        let (s, c) = (w * x.t).sin_cos();
        // e1 = (c, s), e2 = (-s, c) in the x-z plane, e2 scaled
        let (k, base) = if i == 0 {
            (1.0, [c, s, -s, c, -c, -s])
        } else {
            (self.second_length, [-s, c, -c, -s, s, -c])
        };
        [
            [k * base[0], 0.0, k * base[1]],
            [k * w * base[2], 0.0, k * w * base[3]],
            [k * w * w * base[4], 0.0, k * w * w * base[5]],
        ]
    }
}

/// Phi of all rows at (q, t).
fn phi_at(sys: &ConstrainedSystem, q: &[f64], qd: &[f64], t: f64) -> Vec<f64> {
    let mut stack = ConstraintStack::new(sys);
    stack.evaluate(sys, &inputs(q, qd, &[], t)).unwrap();
    stack.phi.as_slice().to_vec()
}

/// Phi_q, Phi_t and gamma of a moving-target constraint against finite differences in q and t:
/// Phi_t = dPhi/dt at fixed q, and gamma = -d^2/ds^2 Phi(q + s q', t + s) at s = 0.
#[test]
fn moving_target_rows_match_finite_differences_in_q_and_t() {
    let body = RigidBody2d::new(2.0, 0.1, 0.4, 9.81);
    let pin = SensorOnTarget {
        sensor: 0,
        target: ShakenPivot::new(),
    };
    let rt: [&dyn RuntimeConstraint; 1] = [&pin];
    let sys = ConstrainedSystem::with_runtime(&body, &rt);
    let (q, qd, t) = ([0.3, -0.2, 0.9], [0.7, -1.1, 2.3], 0.37);
    let mut stack = ConstraintStack::new(&sys);
    stack.evaluate(&sys, &inputs(&q, &qd, &[], t)).unwrap();
    let h = 1e-6;
    for j in 0..3 {
        let (mut qp, mut qm) = (q, q);
        qp[j] += h;
        qm[j] -= h;
        let (fp, fm) = (phi_at(&sys, &qp, &qd, t), phi_at(&sys, &qm, &qd, t));
        for i in 0..2 {
            let fd = (fp[i] - fm[i]) / (2.0 * h);
            assert!((fd - stack.phi_q[(i, j)]).abs() < 1e-8, "Phi_q[{i},{j}]");
        }
    }
    let (fp, fm) = (phi_at(&sys, &q, &qd, t + h), phi_at(&sys, &q, &qd, t - h));
    for i in 0..2 {
        let fd = (fp[i] - fm[i]) / (2.0 * h);
        assert!(stack.phi_t[i].abs() > 0.01, "Phi_t[{i}] should not vanish");
        assert!(
            (fd - stack.phi_t[i]).abs() < 1e-8,
            "Phi_t[{i}] {} vs {fd}",
            stack.phi_t[i]
        );
    }
    let h = 1e-3;
    let line = |s: f64| {
        let qs: Vec<f64> = (0..3).map(|j| q[j] + s * qd[j]).collect();
        phi_at(&sys, &qs, &qd, t + s)
    };
    let (f2, f1, f0, g1, g2) = (line(2.0 * h), line(h), line(0.0), line(-h), line(-2.0 * h));
    for i in 0..2 {
        let d2 = (-f2[i] + 16.0 * f1[i] - 30.0 * f0[i] + 16.0 * g1[i] - g2[i]) / (12.0 * h * h);
        assert!(
            (stack.gamma[i] + d2).abs() < 1e-7,
            "gamma[{i}] = {} vs {}",
            stack.gamma[i],
            -d2
        );
    }
}

/// The bead on a turning wire (d' and d'' non-zero, Phi_t = -w r): distance along the wire,
/// its rate and the normal force against the closed form, through the reduced and the augmented
/// forms.
#[test]
fn bead_on_a_turning_wire_follows_the_closed_form() {
    let (m, g, w, r0) = (1.5, 9.81, 2.0, 0.3);
    // pin offset 0: the sensor is the centre of mass, and theta (free) is decoupled
    let body = RigidBody2d::new(m, 0.1, 0.0, g);
    let wire = SensorOnTarget {
        sensor: 0,
        target: TurningWire { omega: w },
    };
    let rt: [&dyn RuntimeConstraint; 1] = [&wire];
    let sys = ConstrainedSystem::with_runtime(&body, &rt);
    let exact = |t: f64| {
        let c = g / (2.0 * w * w);
        let wt = w * t;
        let r = r0 * wt.cosh() + c * (wt.sin() - wt.sinh());
        let rd = w * (r0 * wt.sinh() + c * (wt.cos() - wt.cosh()));
        (r, rd, -m * (2.0 * w * rd + g * wt.cos()))
    };
    let mut red = Reducer::new(&sys, ReducerOptions::default()).unwrap();
    red.pin_independent(&[0]).unwrap(); // x independent at the start: z follows the wire
    let mut ode = ReducedOde::new(sys, red);
    // at rest on the wire relative to it: the assembly gives the co-rotating z' = w r0
    let mut y = vec![r0, 0.1, 0.0, 0.0, 0.0, 0.0];
    ode.assemble(0.0, &mut y).unwrap();
    assert!(
        (y[1]).abs() < 1e-15 && (y[4] - w * r0).abs() < 1e-14,
        "{y:?}"
    );
    ode.formulation.pin_independent(&[]).unwrap();
    let solver = Dopri5::with_tolerances(1e-12, 1e-13);
    let mut ws = solver.workspace(6);
    let mut aug = Augmented::new(&sys, AugmentedOptions::default()).unwrap();
    let (mut t, mut worst) = (0.0, 0.0f64);
    for k in 1..=30 {
        let t1 = 0.05 * k as f64;
        solver.integrate(&mut ode, t, t1, &mut y, &mut ws).unwrap();
        t = t1;
        let (c, s) = ((w * t).cos(), (w * t).sin());
        let (q, qd) = (&y[..3], &y[3..]);
        let (r, rd, lambda) = exact(t);
        let r_num = q[0] * c + q[1] * s;
        let rd_num = qd[0] * c + qd[1] * s;
        let x = inputs(q, qd, &[], t);
        let out = ode.formulation.accelerations(&ode.sys, &x).unwrap();
        let scale = r.abs().max(1.0);
        worst = worst
            .max((r_num - r).abs() / scale)
            .max((rd_num - rd).abs() / (w * scale))
            .max((out.lambda[0] - lambda).abs() / (m * (g + w * w * scale)));
        assert_eq!(out.qdd[2], 0.0, "theta is decoupled");
        // the augmented form at the same state: same q'' and multiplier
        let reduced = (out.qdd.clone(), out.lambda[0]);
        let (qdd, lam) = aug.accelerations(&sys, &x).unwrap();
        assert!((qdd - &reduced.0).amax() < 1e-9 * reduced.0.amax().max(1.0));
        assert!((lam[0] - reduced.1).abs() < 1e-9 * reduced.1.abs().max(1.0));
    }
    assert!(
        worst < 1e-9,
        "relative error {worst:e} against the closed form"
    );
}

/// The same bead, the wire turned by a driven coordinate of a compiled constraint (Phi_t from
/// the driven rate): the closed form again, and the stack's cache keyed on the driven values.
#[test]
fn bead_on_a_driven_wire_follows_the_closed_form() {
    let (m, g, w, r0) = (0.8, 9.81, 1.5, 0.4);
    let model = DrivenWire::new(m, g);
    let sys = ConstrainedSystem::new(&model);
    let drive = move |t: f64, d: &mut [[f64; 3]]| d[0] = [w * t, w, 0.0];
    let red = Reducer::new(&sys, ReducerOptions::default()).unwrap();
    let mut ode = ReducedOde::new(sys, red);
    ode.set_drive(&drive);
    let mut y = vec![r0, 0.05, 0.0, 0.0];
    ode.formulation.set_partition(&[0]).unwrap();
    ode.assemble(0.0, &mut y).unwrap();
    assert!(y[1].abs() < 1e-15 && (y[3] - w * r0).abs() < 1e-14, "{y:?}");
    let solver = Dopri5::with_tolerances(1e-12, 1e-13);
    let mut ws = solver.workspace(4);
    let (mut t, mut worst) = (0.0, 0.0f64);
    for k in 1..=20 {
        let t1 = 0.06 * k as f64;
        solver.integrate(&mut ode, t, t1, &mut y, &mut ws).unwrap();
        t = t1;
        let c = g / (2.0 * w * w);
        let wt = w * t;
        let r = r0 * wt.cosh() + c * (wt.sin() - wt.sinh());
        let rd = w * (r0 * wt.sinh() + c * (wt.cos() - wt.cosh()));
        let driven = [[wt, w, 0.0]];
        let out = ode
            .formulation
            .accelerations(&ode.sys, &inputs(&y[..2], &y[2..], &driven, t))
            .unwrap();
        let lambda = -m * (2.0 * w * rd + g * wt.cos());
        let (cs, sn) = (wt.cos(), wt.sin());
        worst = worst
            .max((y[0] * cs + y[1] * sn - r).abs() / r.abs().max(1.0))
            .max((y[2] * cs + y[3] * sn - rd).abs() / rd.abs().max(1.0))
            .max((out.lambda[0] - lambda).abs() / lambda.abs().max(1.0));
    }
    assert!(
        worst < 1e-9,
        "relative error {worst:e} against the closed form"
    );
}

/// The driven values are inputs of the constraints: the cache must not serve one angle's rows
/// (or factors of Phi_u) for another.
#[test]
fn constraint_cache_and_factors_follow_the_driven_values() {
    let model = DrivenWire::new(1.0, 9.81);
    let sys = ConstrainedSystem::new(&model);
    let (q, qd) = ([0.3, 0.4], [0.5, -0.2]);
    let mut red = Reducer::new(&sys, ReducerOptions::default()).unwrap();
    for (s, sd) in [(0.2, 1.0), (0.9, 1.0), (0.9, 2.0)] {
        let driven = [[s, sd, 0.3]];
        let x = inputs(&q, &qd, &driven, 0.0);
        let got = red.accelerations(&sys, &x).unwrap().clone();
        let fresh = Reducer::new(&sys, ReducerOptions::default())
            .unwrap()
            .accelerations(&sys, &x)
            .unwrap()
            .clone();
        assert!((red.constraints().phi[0] - (-q[0] * s.sin() + q[1] * s.cos())).abs() < 1e-15);
        assert!(
            (&got.qdd - &fresh.qdd).amax() < 1e-14,
            "s = {s}: {got:?} vs {fresh:?}"
        );
        assert!((&got.lambda - &fresh.lambda).amax() < 1e-14);
    }
}

/// A compound pendulum hung from a shaken pivot, held along two turning directions (the second
/// twice unit length): theta against the hand-derived equation
/// `(I + m l^2) theta'' = -m l (p0x'' cos theta + (p0z'' + g) sin theta)`, integrated on its
/// own, and the multipliers against `lambda_i = -d_i . F / |d_i|^2` with `F = m (c'' + g e_z)`
/// the force on the body at the pin.
#[test]
fn pendulum_on_a_shaken_pivot_matches_the_hand_derivation() {
    let (m, inertia, l, g) = (2.0, 0.05, 0.4, 9.81);
    let body = RigidBody2d::new(m, inertia, l, g);
    let pivot = ShakenPivot::new();
    let pin = SensorOnTarget {
        sensor: 0,
        target: ShakenPivot::new(),
    };
    let rt: [&dyn RuntimeConstraint; 1] = [&pin];
    let sys = ConstrainedSystem::with_runtime(&body, &rt);
    struct Theta<'a>(&'a ShakenPivot, f64, f64, f64, f64);
    impl OdeSystem for Theta<'_> {
        type Error = Infallible;
        fn dim(&self) -> usize {
            2
        }
        fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), Infallible> {
            let Theta(p, m, inertia, l, g) = *self;
            let a = p.acceleration(t);
            dy[0] = y[1];
            dy[1] = -m * l * (a[0] * y[0].cos() + (a[1] + g) * y[0].sin()) / (inertia + m * l * l);
            Ok(())
        }
    }
    let (theta0, w0) = (0.8, -1.0);
    let mut reference = Theta(&pivot, m, inertia, l, g);
    let mut yr = [theta0, w0];
    let red = Reducer::new(&sys, ReducerOptions::default()).unwrap();
    let mut ode = ReducedOde::new(sys, red);
    let mut y = vec![0.0, 0.0, theta0, 0.0, 0.0, w0];
    ode.assemble(0.0, &mut y).unwrap();
    let solver = Dopri5::with_tolerances(1e-12, 1e-13);
    let (mut ws, mut wr) = (solver.workspace(6), solver.workspace(2));
    let (mut t, mut worst_theta, mut worst_lambda) = (0.0, 0.0f64, 0.0f64);
    for k in 1..=40 {
        let t1 = 0.05 * k as f64;
        solver.integrate(&mut ode, t, t1, &mut y, &mut ws).unwrap();
        solver
            .integrate(&mut reference, t, t1, &mut yr, &mut wr)
            .unwrap();
        t = t1;
        worst_theta = worst_theta
            .max((y[2] - yr[0]).abs())
            .max((y[5] - yr[1]).abs() / 10.0);
        let x = inputs(&y[..3], &y[3..], &[], t);
        let out = ode.formulation.accelerations(&ode.sys, &x).unwrap();
        // centre of mass c = p0 + l (sin th, -cos th): c'' from theta'', theta' and p0''
        let (th, w) = (y[2], y[5]);
        let thdd = out.qdd[2];
        let a0 = pivot.acceleration(t);
        let cxx = a0[0] + l * (th.cos() * thdd - th.sin() * w * w);
        let czz = a0[1] + l * (th.sin() * thdd + th.cos() * w * w);
        let force = [m * cxx, 0.0, m * (czz + g)];
        for i in 0..2 {
            let d = pivot.direction(i, &x)[0];
            let d2: f64 = d.iter().map(|v| v * v).sum();
            let expected = -(d[0] * force[0] + d[2] * force[2]) / d2;
            worst_lambda = worst_lambda.max((out.lambda[i] - expected).abs() / (m * g));
        }
    }
    assert!(worst_theta < 1e-9, "theta error {worst_theta:e} rad");
    assert!(
        worst_lambda < 1e-9,
        "multiplier error {worst_lambda:e} (of m g)"
    );
}

/// With a moving target the Baumgarte rate is `Phi_q q' + Phi_t`: at an assembled state it
/// vanishes, so the stabilised augmented form equals the reducer; and the velocity projection
/// lands on `Phi_q q' + Phi_t = 0`, not on `Phi_q q' = 0`.
#[test]
fn moving_targets_in_the_augmented_form() {
    let body = RigidBody2d::new(2.0, 0.05, 0.4, 9.81);
    let pin = SensorOnTarget {
        sensor: 0,
        target: ShakenPivot::new(),
    };
    let rt: [&dyn RuntimeConstraint; 1] = [&pin];
    let sys = ConstrainedSystem::with_runtime(&body, &rt);
    let t = 0.3;
    let at = TimeInputs {
        t,
        driven: &[],
        params: &[],
    };
    let mut red = Reducer::new(&sys, ReducerOptions::default()).unwrap();
    let (mut q, mut qd) = (vec![0.1, -0.3, 0.7], vec![0.0, 0.0, 1.5]);
    red.assemble(&sys, &mut q, &mut qd, &at).unwrap();
    let st = red.constraints();
    for i in 0..2 {
        let rate = st.phi_t[i] + (0..3).map(|j| st.phi_q[(i, j)] * qd[j]).sum::<f64>();
        assert!(
            st.phi_t[i].abs() > 0.05 && rate.abs() < 1e-14,
            "row {i}: rate {rate:e}"
        );
    }
    let reduced = red.accelerations(&sys, &at.at(&q, &qd)).unwrap().clone();
    let mut aug = Augmented::new(
        &sys,
        AugmentedOptions {
            baumgarte: Baumgarte {
                alpha: 50.0,
                beta: 50.0,
            },
            ..Default::default()
        },
    )
    .unwrap();
    let (qdd, lambda) = aug.accelerations(&sys, &at.at(&q, &qd)).unwrap();
    assert!((qdd - &reduced.qdd).amax() < 1e-10 * reduced.qdd.amax());
    assert!((lambda - &reduced.lambda).amax() < 1e-10 * reduced.lambda.amax());
    for metric in [
        VelocityProjection::MassWeighted,
        VelocityProjection::LeastSquares,
    ] {
        let mut aug = Augmented::new(
            &sys,
            AugmentedOptions {
                velocity_projection: metric,
                ..Default::default()
            },
        )
        .unwrap();
        let mut v = vec![0.3, -0.2, 0.1];
        aug.project_velocities(&sys, &q, &mut v, &at).unwrap();
        let st = aug.constraints();
        for i in 0..2 {
            let rate = st.phi_t[i] + (0..3).map(|j| st.phi_q[(i, j)] * v[j]).sum::<f64>();
            assert!(rate.abs() < 1e-13, "{metric:?} row {i}: rate {rate:e}");
        }
    }
    // and integrated with projection: the pin stays on the moving pivot
    let mut ode = AugmentedOde::new(
        sys,
        Augmented::new(&sys, AugmentedOptions::default()).unwrap(),
    );
    let mut y = [q.clone(), qd.clone()].concat();
    let solver = Dopri5::with_tolerances(1e-10, 1e-12);
    let mut ws = solver.workspace(6);
    solver.integrate(&mut ode, t, 1.0, &mut y, &mut ws).unwrap();
    let phi = phi_at(&ode.sys, &y[..3], &y[3..], 1.0);
    assert!(phi.iter().all(|p| p.abs() < 1e-11), "{phi:?}");
}

/// A row switched off leaves the other rows' system exactly (the pendulum's x row off: the pin
/// holds z only), its multiplier is 0, and switching it on again restores the first result.
#[test]
fn rows_switched_off_and_on() {
    let body = RigidBody2d::new(3.0, 0.2, 0.5, 9.81);
    let both = SensorFixed {
        sensor: 0,
        ground_point: [0.0; 3],
        directions: vec![[1.0, 0.0, 0.0], [0.0, 0.0, 1.0]],
    };
    let z_only = SensorFixed {
        directions: vec![[0.0, 0.0, 1.0]],
        ..both.clone()
    };
    let (rt2, rt1): ([&dyn RuntimeConstraint; 1], [&dyn RuntimeConstraint; 1]) =
        ([&both], [&z_only]);
    let (sys2, sys1) = (
        ConstrainedSystem::with_runtime(&body, &rt2),
        ConstrainedSystem::with_runtime(&body, &rt1),
    );
    let th: f64 = 0.6;
    let (q, qd) = (
        [0.5 * th.sin(), -0.5 * th.cos(), th],
        [0.5 * th.cos() * 1.2, 0.5 * th.sin() * 1.2, 1.2],
    );
    let x = inputs(&q, &qd, &[], 0.0);
    let mut red = Reducer::new(&sys2, ReducerOptions::default()).unwrap();
    let full = red.accelerations(&sys2, &x).unwrap().clone();
    assert!(red.set_active_rows(&[true]).is_err(), "one flag per row");
    red.set_active_rows(&[false, true]).unwrap();
    let off = red.accelerations(&sys2, &x).unwrap().clone();
    let one = Reducer::new(&sys1, ReducerOptions::default())
        .unwrap()
        .accelerations(&sys1, &x)
        .unwrap()
        .clone();
    assert_eq!(red.dependent().len(), 1);
    assert_eq!(off.m_reduced.shape(), (2, 2));
    assert_eq!(off.lambda[0], 0.0);
    assert!((off.lambda[1] - one.lambda[0]).abs() < 1e-12 * one.lambda[0].abs());
    assert!((&off.qdd - &one.qdd).amax() < 1e-12 * one.qdd.amax());
    // with the x row off the body swings free in x: a different motion from the pinned one
    assert!((&off.qdd - &full.qdd).amax() > 0.1);
    red.set_active_rows(&[true, true]).unwrap();
    let again = red.accelerations(&sys2, &x).unwrap().clone();
    assert_eq!(again.m_reduced.shape(), (1, 1));
    assert!((&again.qdd - &full.qdd).amax() < 1e-13 * full.qdd.amax());
    assert!((&again.lambda - &full.lambda).amax() < 1e-13 * full.lambda.amax());
    // all rows off: the free body, M~ = M
    red.set_active_rows(&[false, false]).unwrap();
    let free = red.accelerations(&sys2, &x).unwrap();
    assert!((free.qdd[1] + 9.81).abs() < 1e-14 && free.qdd[0] == 0.0 && free.lambda.amax() == 0.0);
}
