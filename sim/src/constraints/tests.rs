//! Tests of the constraint layer on the hand-written models of [`super::test_models`].

use super::ode::{AugmentedOde, ReducedOde};
use super::test_models::{
    AtanConstraint, DenseSynthetic, FourBar, PointPendulum, RigidBody2d, TwinSphere,
};
use super::*;
use crate::integrate::{Dopri5, Integrator, StepControl};
use model_api::{ConstraintEval, Dynamics, Inputs};

const AT0: TimeInputs<'static> = TimeInputs {
    t: 0.0,
    driven: &[],
    params: &[],
};

fn at(t: f64) -> TimeInputs<'static> {
    TimeInputs { t, ..AT0 }
}

fn inputs<'a>(q: &'a [f64], qd: &'a [f64], t: f64) -> Inputs<'a> {
    Inputs {
        q,
        qd,
        driven: &[],
        t,
        params: &[],
    }
}

/// Deterministic generator for "random" states (xorshift64*).
struct Rng(u64);
impl Rng {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let u = (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64;
        lo + (hi - lo) * u
    }
}

fn eval_all(sys: &ConstrainedSystem, q: &[f64], qd: &[f64]) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let mut stack = ConstraintStack::new(sys);
    stack.evaluate(sys, &inputs(q, qd, 0.0)).unwrap();
    // Row-major Phi_q.
    let (m, n) = stack.phi_q.shape();
    let pq: Vec<f64> = (0..m * n).map(|k| stack.phi_q[(k / n, k % n)]).collect();
    (
        stack.phi.as_slice().to_vec(),
        pq,
        stack.gamma.as_slice().to_vec(),
    )
}

/// Phi_q against central differences of Phi, and gamma = -(Phi_q q')_q q' against central
/// differences of Phi_q q' along q'.
fn check_derivatives(sys: &ConstrainedSystem, q: &[f64], qd: &[f64], tol: f64) {
    let n = q.len();
    let (_, pq, gamma) = eval_all(sys, q, qd);
    let m = gamma.len();
    let eps = 1e-6;
    for j in 0..n {
        let (mut qp, mut qm) = (q.to_vec(), q.to_vec());
        qp[j] += eps;
        qm[j] -= eps;
        let (fp, _, _) = eval_all(sys, &qp, qd);
        let (fm, _, _) = eval_all(sys, &qm, qd);
        for i in 0..m {
            let fd = (fp[i] - fm[i]) / (2.0 * eps);
            assert!(
                (fd - pq[i * n + j]).abs() < tol,
                "Phi_q[{i},{j}] = {} vs fd {fd}",
                pq[i * n + j]
            );
        }
    }
    let shifted = |s: f64| {
        let qs: Vec<f64> = (0..n).map(|j| q[j] + s * qd[j]).collect();
        let (_, p, _) = eval_all(sys, &qs, qd);
        (0..m)
            .map(|i| (0..n).map(|j| p[i * n + j] * qd[j]).sum::<f64>())
            .collect::<Vec<f64>>()
    };
    let (rp, rm) = (shifted(eps), shifted(-eps));
    for i in 0..m {
        let fd = -(rp[i] - rm[i]) / (2.0 * eps);
        assert!(
            (fd - gamma[i]).abs() < tol * (1.0 + gamma[i].abs()),
            "gamma[{i}] = {} vs fd {fd}",
            gamma[i]
        );
    }
}

#[test]
fn four_bar_jacobian_and_gamma_match_finite_differences() {
    let fb = FourBar::standard(9.81);
    let sys = ConstrainedSystem::new(&fb);
    let mut rng = Rng(7);
    for _ in 0..5 {
        let q: Vec<f64> = (0..9).map(|_| rng.uniform(-1.0, 1.0)).collect();
        let qd: Vec<f64> = (0..9).map(|_| rng.uniform(-3.0, 3.0)).collect();
        check_derivatives(&sys, &q, &qd, 1e-7);
    }
}

#[test]
fn sensor_fixed_rows_match_finite_differences() {
    let body = RigidBody2d::new(3.0, 0.2, 0.5, 9.81);
    let pin = SensorFixed {
        sensor: 0,
        ground_point: [0.1, 0.0, -0.2],
        directions: vec![[1.0, 0.0, 0.0], [0.6, 0.0, 0.8]],
    };
    let rt: [&dyn RuntimeConstraint; 1] = [&pin];
    let sys = ConstrainedSystem::with_runtime(&body, &rt);
    check_derivatives(&sys, &[0.3, -0.4, 0.7], &[1.0, -2.0, 3.0], 1e-7);
}

#[test]
fn four_bar_assembly_matches_closed_form_over_a_revolution() {
    let fb = FourBar::standard(9.81);
    let sys = ConstrainedSystem::new(&fb);
    let mut red = Reducer::new(&sys, ReducerOptions::default()).unwrap();
    red.pin_independent(&[2]).unwrap(); // drive the crank angle
    let mut q = fb.configuration(0.0).to_vec();
    let mut worst: f64 = 0.0;
    for k in 0..=72 {
        let theta1 = k as f64 * std::f64::consts::TAU / 72.0;
        q[2] = theta1; // the previous configuration is the Newton guess
        let a = red.assemble_positions(&sys, &mut q, &AT0).unwrap();
        assert!(a.residual_norm <= 1e-12 && a.iterations <= 6, "{a:?}");
        let exact = fb.configuration(theta1);
        for j in 0..9 {
            let d = if j % 3 == 2 {
                // angles modulo 2 pi
                ((q[j] - exact[j] + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU))
                    - std::f64::consts::PI
            } else {
                q[j] - exact[j]
            };
            worst = worst.max(d.abs());
        }
    }
    assert_eq!(red.independent(), &[2]);
    assert!(worst < 1e-10, "output angle error {worst:e}");
}

#[test]
fn point_pendulum_tension_along_a_swing() {
    let (m, l, g, theta0) = (2.0, 1.5, 9.81, 1.0f64);
    let p = PointPendulum::new(m, l, g);
    let sys = ConstrainedSystem::new(&p);
    let red = Reducer::new(&sys, ReducerOptions::default()).unwrap();
    let mut ode = ReducedOde::new(sys, red);
    let mut y = vec![l * theta0.sin(), -l * theta0.cos(), 0.0, 0.0];
    ode.assemble(0.0, &mut y).unwrap();
    let solver = Dopri5::with_tolerances(1e-12, 1e-13);
    let mut ws = solver.workspace(4);
    let mut worst: f64 = 0.0;
    let mut t = 0.0;
    for k in 1..=200 {
        let t1 = 0.025 * k as f64;
        solver.integrate(&mut ode, t, t1, &mut y, &mut ws).unwrap();
        t = t1;
        let lambda = ode
            .formulation
            .accelerations(&ode.sys, &inputs(&y[..2], &y[2..], t))
            .unwrap()
            .lambda[0];
        // Phi = (x^2 + z^2 - l^2) / 2, so the rod tension is lambda l; energy gives
        // theta'^2 = 2 g (cos theta - cos theta0) / l, hence T = m g (3 cos theta - 2 cos theta0).
        let cos_theta = -y[1] / l;
        let exact = m * g * (3.0 * cos_theta - 2.0 * theta0.cos());
        worst = worst.max(((lambda * l - exact) / exact).abs());
    }
    assert!(worst < 1e-8, "relative tension error {worst:e}");
}

#[test]
fn compound_pendulum_through_runtime_sensor_constraint() {
    let (m, inertia, l, g) = (3.0, 0.2, 0.5, 9.81);
    let body = RigidBody2d::new(m, inertia, l, g);
    let pin = SensorFixed {
        sensor: 0,
        ground_point: [0.0; 3],
        directions: vec![[1.0, 0.0, 0.0], [0.0, 0.0, 1.0]],
    };
    let rt: [&dyn RuntimeConstraint; 1] = [&pin];
    let sys = ConstrainedSystem::with_runtime(&body, &rt);
    let red = Reducer::new(&sys, ReducerOptions::default()).unwrap();
    let mut ode = ReducedOde::new(sys, red);
    let theta0 = 2.0f64;
    // Rough start; assembly puts the pin on the ground point.
    let mut y = vec![0.0, 0.0, theta0, 0.0, 0.0, 0.5];
    ode.assemble(0.0, &mut y).unwrap();
    assert!((y[0] - l * y[2].sin()).abs() < 1e-12 && (y[1] + l * y[2].cos()).abs() < 1e-12);
    let e0 = body.energy(&y[..3], &y[3..]);
    let solver = Dopri5::with_tolerances(1e-12, 1e-13);
    let mut ws = solver.workspace(6);
    let (mut t, mut worst_l, mut worst_e): (f64, f64, f64) = (0.0, 0.0, 0.0);
    for k in 1..=60 {
        let t1 = 0.05 * k as f64;
        solver.integrate(&mut ode, t, t1, &mut y, &mut ws).unwrap();
        t = t1;
        let out = ode
            .formulation
            .accelerations(&ode.sys, &inputs(&y[..3], &y[3..], t))
            .unwrap();
        let (th, w) = (y[2], y[5]);
        let thdd = -m * g * l * th.sin() / (inertia + m * l * l);
        let ax = l * (th.cos() * thdd - th.sin() * w * w);
        let az = l * (th.sin() * thdd + th.cos() * w * w);
        let (lx, lz) = (-m * ax, -m * (az + g));
        let scale = m * g;
        worst_l = worst_l
            .max((out.lambda[0] - lx).abs() / scale)
            .max((out.lambda[1] - lz).abs() / scale);
        assert!((out.qdd[2] - thdd).abs() < 1e-9 * thdd.abs().max(1.0));
        worst_e = worst_e.max(((body.energy(&y[..3], &y[3..]) - e0) / e0).abs());
    }
    assert!(
        worst_l < 1e-10,
        "pin force error {worst_l:e} (relative to m g)"
    );
    assert!(worst_e < 1e-9, "energy drift {worst_e:e}");
}

fn four_bar_state(
    fb: &FourBar,
    red: &mut Reducer,
    theta1: f64,
    omega: f64,
) -> (Vec<f64>, Vec<f64>) {
    let sys = ConstrainedSystem::new(fb);
    let q = fb.configuration(theta1).to_vec();
    let mut qd = vec![0.0; 9];
    qd[2] = omega;
    red.pin_independent(&[2]).unwrap();
    red.assemble_velocities(&sys, &q, &mut qd, &AT0).unwrap();
    red.pin_independent(&[]).unwrap();
    (q, qd)
}

/// A change of the rates alone keeps the reduced mass matrix and its factors (they depend on
/// the positions): the accelerations and multipliers are a fresh reducer's, bit for bit, and
/// new positions form them again.
#[test]
fn the_reduced_mass_is_kept_while_only_the_rates_change() {
    let fb = FourBar::standard(9.81);
    let sys = ConstrainedSystem::new(&fb);
    let mut red = Reducer::new(&sys, ReducerOptions::default()).unwrap();
    let (q, qd) = four_bar_state(&fb, &mut red, 0.7, 3.0);
    let (q2, _) = four_bar_state(&fb, &mut red, 1.9, 3.0);
    let bits = |r: &Reduced| -> Vec<u64> {
        let values = r.qdd.iter().chain(r.lambda.iter());
        values.map(|v| v.to_bits()).collect()
    };
    let fresh = |q: &[f64], qd: &[f64]| {
        let mut other = Reducer::new(&sys, ReducerOptions::default()).unwrap();
        bits(other.accelerations(&sys, &inputs(q, qd, 0.0)).unwrap())
    };
    red.accelerations(&sys, &inputs(&q, &qd, 0.0)).unwrap();
    let before = red.stats().mass_reductions;
    let faster: Vec<f64> = qd.iter().map(|v| 2.5 * v).collect();
    let r = bits(red.accelerations(&sys, &inputs(&q, &faster, 0.0)).unwrap());
    assert_eq!(red.stats().mass_reductions, before, "kept for new rates");
    assert_eq!(r, fresh(&q, &faster));
    let r = bits(red.accelerations(&sys, &inputs(&q2, &faster, 0.0)).unwrap());
    assert_eq!(
        red.stats().mass_reductions,
        before + 1,
        "formed for new positions"
    );
    assert_eq!(r, fresh(&q2, &faster));
}

/// Each cached quantity is kept until an input it depends on moves (cache.rs): the same state
/// and a re-solve form and search nothing; the same coordinate scales set again are a new
/// layout (a new choice and a new mass reduction), an imposed partition a new partition (a new
/// mass reduction, no search), both giving the same numbers; a new time is new positions' inputs.
/// A re-solve is refused once the layout or the partition has moved.
#[test]
fn each_cached_quantity_is_kept_until_an_input_it_depends_on_moves() {
    let fb = FourBar::standard(9.81);
    let sys = ConstrainedSystem::new(&fb);
    let mut red = Reducer::new(&sys, ReducerOptions::default()).unwrap();
    let (q, qd) = four_bar_state(&fb, &mut red, 0.7, 3.0);
    let x = inputs(&q, &qd, 0.0);
    let bits = |r: &Reduced| -> Vec<u64> {
        let values = r.qdd.iter().chain(r.lambda.iter());
        values.map(|v| v.to_bits()).collect()
    };
    let counts = |red: &Reducer| (red.stats().mass_reductions, red.stats().searches);
    let first = bits(red.accelerations(&sys, &x).unwrap());
    let (formed, searched) = counts(&red);
    assert_eq!(bits(red.accelerations(&sys, &x).unwrap()), first);
    assert_eq!(bits(red.resolve_with(0.0, &[0.0; 9]).unwrap()), first);
    assert_eq!(counts(&red), (formed, searched), "the same state");

    red.set_coordinate_scales(&[1.0; 9]).unwrap();
    assert!(red.resolve_with(0.0, &[0.0; 9]).is_err(), "a new layout");
    assert_eq!(bits(red.accelerations(&sys, &x).unwrap()), first);
    assert_eq!(counts(&red), (formed + 1, searched + 1), "a new layout");

    let independent = red.independent().to_vec();
    red.set_partition(&independent).unwrap();
    assert!(red.resolve_with(0.0, &[0.0; 9]).is_err(), "a new partition");
    assert_eq!(bits(red.accelerations(&sys, &x).unwrap()), first);
    assert_eq!(counts(&red), (formed + 2, searched + 1), "a new partition");

    red.accelerations(&sys, &inputs(&q, &qd, 0.5)).unwrap();
    assert_eq!(counts(&red), (formed + 3, searched + 1), "a new time");
}

/// The tangent predictor needs Phi_u's factors at the converged state: after a layout change
/// at the same positions they are stale, and Newton starts from the caller's guess (4
/// corrections from z = -0.95, none from the tangent; see the test before).
#[test]
fn the_tangent_predictor_needs_the_factors_of_the_converged_state() {
    let p = PointPendulum::new(1.0, 1.0, 9.81);
    let sys = ConstrainedSystem::new(&p);
    let mut red = Reducer::new(&sys, ReducerOptions::default()).unwrap();
    red.set_partition(&[0]).unwrap();
    let mut q = [0.6, -0.9];
    red.assemble_positions(&sys, &mut q, &AT0).unwrap();
    red.accelerations(&sys, &inputs(&q, &[0.0, 0.0], 0.0))
        .unwrap();
    red.set_coordinate_scales(&[1.0, 1.0]).unwrap();
    let mut moved = [q[0] + 1e-7, -0.95];
    let a = red.assemble_positions(&sys, &mut moved, &AT0).unwrap();
    assert_eq!((a.iterations, red.dependent()), (4, &[1][..]));
}

#[test]
fn partitioning_and_augmented_agree_at_random_states() {
    let fb = FourBar::standard(9.81);
    let sys = ConstrainedSystem::new(&fb);
    let mut red = Reducer::new(&sys, ReducerOptions::default()).unwrap();
    let mut aug = Augmented::new(&sys, AugmentedOptions::default()).unwrap();
    let mut rng = Rng(42);
    let mut worst: f64 = 0.0;
    for _ in 0..25 {
        let (q, qd) = four_bar_state(
            &fb,
            &mut red,
            rng.uniform(0.0, 6.3),
            rng.uniform(-20.0, 20.0),
        );
        let x = inputs(&q, &qd, 0.0);
        let r = red.accelerations(&sys, &x).unwrap().clone();
        let (qdd, lambda) = aug.accelerations(&sys, &x).unwrap();
        let sa = qdd.amax().max(1.0);
        let sl = lambda.amax().max(1.0);
        worst = worst
            .max((&r.qdd - qdd).amax() / sa)
            .max((&r.lambda - lambda).amax() / sl);
        // The reduced accelerations satisfy the acceleration constraint and the equations of motion.
        let stack = red.constraints();
        assert!((&stack.phi_q * &r.qdd - &stack.gamma).amax() < 1e-9 * sa);
    }
    assert!(worst < 1e-9, "relative disagreement {worst:e}");
}

#[test]
fn four_bar_integration_repartitions_and_conserves_energy() {
    let fb = FourBar::standard(9.81);
    let sys = ConstrainedSystem::new(&fb);
    let mut red = Reducer::new(&sys, ReducerOptions::default()).unwrap();
    let (q, qd) = four_bar_state(&fb, &mut red, 0.3, 30.0);
    // Start with the rocker angle independent: it cannot parametrise the motion at the rocker's
    // extreme positions, so this partition must be replaced during the first revolution.
    red.set_partition(&[8]).unwrap();
    let mut ode = ReducedOde::new(sys, red);
    let mut y = [q, qd].concat();
    ode.assemble(0.0, &mut y).unwrap();
    let e0 = fb.energy(&y[..9], &y[9..]);
    let solver = Dopri5::with_tolerances(1e-11, 1e-12);
    let mut ws = solver.workspace(18);
    let (mut t, mut worst_e, mut worst_phi, mut worst_rate): (f64, f64, f64, f64) =
        (0.0, 0.0, 0.0, 0.0);
    let t_end = 10.0;
    let mut eval = ConstraintEval::new(8, 9);
    let mut crank_turn = 0.0;
    let mut last_crank = y[2];
    let mut evaluations = 0;
    while t < t_end {
        let t1 = t + 0.05;
        evaluations += solver
            .integrate(&mut ode, t, t1, &mut y, &mut ws)
            .unwrap()
            .evaluations;
        t = t1;
        worst_e = worst_e.max(((fb.energy(&y[..9], &y[9..]) - e0) / e0).abs());
        fb.constraints(&inputs(&y[..9], &y[9..], t), &mut eval);
        worst_phi = worst_phi.max(eval.phi.iter().fold(0.0, |a, v| a.max(v.abs())));
        for i in 0..8 {
            let rate: f64 = (0..9).map(|j| eval.phi_q[i * 9 + j] * y[9 + j]).sum();
            worst_rate = worst_rate.max(rate.abs());
        }
        crank_turn += (y[2] - last_crank).abs();
        last_crank = y[2];
    }
    let stats = ode.formulation.stats();
    assert!(stats.repartitions >= 1, "no re-partition: {stats:?}");
    assert_ne!(
        ode.formulation.independent(),
        &[8],
        "still on the first partition"
    );
    assert!(
        crank_turn > 10.0 * std::f64::consts::TAU,
        "crank turned only {crank_turn} rad"
    );
    assert!(worst_phi < 1e-10, "position residual {worst_phi:e}");
    assert!(worst_rate < 1e-10, "velocity residual {worst_rate:e}");
    assert!(worst_e < 1e-8, "relative energy drift {worst_e:e}");
    eprintln!(
        "four-bar: {stats:?}, {evaluations} evaluations, {:.1} revolutions, energy drift {worst_e:e}, residuals {worst_phi:e} {worst_rate:e}",
        crank_turn / std::f64::consts::TAU
    );
}

#[test]
fn augmented_integration_with_projection_stays_on_manifold() {
    let fb = FourBar::standard(9.81);
    let sys = ConstrainedSystem::new(&fb);
    let mut red = Reducer::new(&sys, ReducerOptions::default()).unwrap();
    let (q, qd) = four_bar_state(&fb, &mut red, 0.3, 30.0);
    let aug = Augmented::new(&sys, AugmentedOptions::default()).unwrap();
    let mut ode = AugmentedOde::new(sys, aug);
    let mut y = [q, qd].concat();
    let e0 = fb.energy(&y[..9], &y[9..]);
    let solver = Dopri5::with_tolerances(1e-11, 1e-12);
    let mut ws = solver.workspace(18);
    let mut eval = ConstraintEval::new(8, 9);
    let (mut t, mut worst_e, mut worst_phi): (f64, f64, f64) = (0.0, 0.0, 0.0);
    while t < 2.0 {
        let t1 = t + 0.05;
        solver.integrate(&mut ode, t, t1, &mut y, &mut ws).unwrap();
        t = t1;
        worst_e = worst_e.max(((fb.energy(&y[..9], &y[9..]) - e0) / e0).abs());
        fb.constraints(&inputs(&y[..9], &y[9..], t), &mut eval);
        worst_phi = worst_phi.max(eval.phi.iter().fold(0.0, |a, v| a.max(v.abs())));
    }
    assert!(worst_phi < 1e-10, "position residual {worst_phi:e}");
    assert!(worst_e < 1e-8, "relative energy drift {worst_e:e}");
}

#[test]
fn baumgarte_damps_constraint_drift() {
    let p = PointPendulum::new(1.0, 1.0, 9.81);
    let sys = ConstrainedSystem::new(&p);
    let drift_after = |b: Baumgarte| {
        let aug = Augmented::new(
            &sys,
            AugmentedOptions {
                baumgarte: b,
                project_after_step: false,
                ..Default::default()
            },
        )
        .unwrap();
        let mut ode = AugmentedOde::new(sys, aug);
        // 1 % too long, moving tangentially.
        let mut y = [1.01, 0.0, 0.0, 1.0];
        let solver = Dopri5::with_tolerances(1e-10, 1e-12);
        let mut ws = solver.workspace(4);
        solver
            .integrate(&mut ode, 0.0, 3.0, &mut y, &mut ws)
            .unwrap();
        (0.5 * (y[0] * y[0] + y[1] * y[1] - 1.0)).abs()
    };
    let initial = 0.5 * (1.01f64 * 1.01 - 1.0);
    let none = drift_after(Baumgarte::default());
    let damped = drift_after(Baumgarte {
        alpha: 5.0,
        beta: 5.0,
    });
    // Unstabilised: the violation is an invariant of the index-1 form (Phi'' = 0, Phi' = 0 here).
    assert!(
        (none - initial).abs() < 1e-6 * initial,
        "{none} vs {initial}"
    );
    // alpha = beta: critically damped, Phi ~ (1 + 5 t) exp(-5 t) Phi0 ~ 5e-6 Phi0 at 3 s.
    assert!(damped < 1e-5 * initial, "damped drift {damped:e}");
}

#[test]
fn velocity_projection_metrics() {
    let fb = FourBar::standard(0.0);
    let sys = ConstrainedSystem::new(&fb);
    let q = fb.configuration(1.0).to_vec();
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
        let mut qd: Vec<f64> = (0..9).map(|j| 0.3 * j as f64 - 1.0).collect();
        let qd0 = qd.clone();
        aug.project_velocities(&sys, &q, &mut qd, &AT0).unwrap();
        let st = aug.constraints();
        let pq = &st.phi_q;
        let rate = pq * nalgebra::DVector::from_column_slice(&qd);
        assert!(
            rate.amax() < 1e-12,
            "{metric:?}: residual rate {}",
            rate.amax()
        );
        // The correction lies in the range of W Phi_q^T (W = M^-1 or I): orthogonal, in that
        // metric, to every admissible velocity, e.g. the projected one.
        let dq =
            nalgebra::DVector::from_column_slice(&qd0) - nalgebra::DVector::from_column_slice(&qd);
        let mut mdq = dq.clone();
        if metric == VelocityProjection::MassWeighted {
            for i in 0..3 {
                mdq[3 * i] *= fb.masses[i];
                mdq[3 * i + 1] *= fb.masses[i];
                mdq[3 * i + 2] *= fb.inertia(i);
            }
        }
        let ortho = mdq.dot(&nalgebra::DVector::from_column_slice(&qd));
        assert!(
            ortho.abs() < 1e-12 * mdq.norm() * 10.0,
            "{metric:?}: not orthogonal ({ortho:e})"
        );
    }
    // Positions: Gauss-Newton onto the manifold from a perturbed configuration.
    let mut aug = Augmented::new(&sys, AugmentedOptions::default()).unwrap();
    let mut qp = q.clone();
    for (j, v) in qp.iter_mut().enumerate() {
        *v += 1e-3 * (j as f64 - 4.0);
    }
    let a = aug.project_positions(&sys, &mut qp, &AT0).unwrap();
    assert!(a.residual_norm <= 1e-12 && a.iterations <= 5, "{a:?}");
}

#[test]
fn redundant_constraints_are_a_singular_error() {
    let m = TwinSphere::default();
    let sys = ConstrainedSystem::new(&m);
    let q = [0.6, 0.0, -0.8];
    let qd = [0.0, 1.0, 0.0];
    let mut red = Reducer::new(&sys, ReducerOptions::default()).unwrap();
    let err = red.accelerations(&sys, &inputs(&q, &qd, 1.5)).unwrap_err();
    match &err {
        ConstraintError::Singular {
            t,
            equations,
            condition,
        } => {
            assert_eq!(*t, 1.5);
            assert_eq!(equations, &vec![0, 1]);
            assert!(
                !condition.is_nan() && *condition > 1e12,
                "condition {condition}"
            );
        }
        e => panic!("unexpected {e}"),
    }
    let msg = err.to_string();
    assert!(msg.contains("t = 1.5") && msg.contains("[0, 1]"), "{msg}");
    let mut aug = Augmented::new(&sys, AugmentedOptions::default()).unwrap();
    let err = aug.accelerations(&sys, &inputs(&q, &qd, 2.5)).unwrap_err();
    assert!(
        matches!(err, ConstraintError::Singular { t: 2.5, ref equations, .. } if equations == &[0, 1]),
        "{err}"
    );
}

#[test]
fn nearly_dependent_constraints_report_a_finite_condition() {
    // Two pins of a compound pendulum at almost the same point: the two x rows nearly coincide.
    let body = RigidBody2d::new(1.0, 0.1, 0.5, 9.81);
    let a = SensorFixed {
        sensor: 0,
        ground_point: [0.0; 3],
        directions: vec![[1.0, 0.0, 0.0], [0.0, 0.0, 1.0]],
    };
    let b = SensorFixed {
        sensor: 0,
        ground_point: [0.0; 3],
        directions: vec![[1.0, 0.0, 1e-14]],
    };
    let rt: [&dyn RuntimeConstraint; 2] = [&a, &b];
    let sys = ConstrainedSystem::with_runtime(&body, &rt);
    // Three equations, three coordinates: locked.
    assert!(matches!(
        Reducer::new(&sys, ReducerOptions::default()),
        Err(ConstraintError::Locked {
            constraints: 3,
            coordinates: 3
        })
    ));
    let rt1: [&dyn RuntimeConstraint; 2] = [
        &b,
        &SensorFixed {
            directions: vec![[1.0, 0.0, 0.0]],
            ..a.clone()
        },
    ];
    let sys = ConstrainedSystem::with_runtime(&body, &rt1);
    let mut red = Reducer::new(&sys, ReducerOptions::default()).unwrap();
    let q = [0.5 * 0.3f64.sin(), -0.5 * 0.3f64.cos(), 0.3];
    let err = red
        .accelerations(&sys, &inputs(&q, &[0.0; 3], 0.25))
        .unwrap_err();
    match err {
        ConstraintError::Singular {
            t,
            equations,
            condition,
        } => {
            assert_eq!(t, 0.25);
            assert_eq!(equations, vec![0, 1]);
            assert!(
                condition.is_finite() && condition > 1e12,
                "condition {condition:e}"
            );
        }
        e => panic!("unexpected {e}"),
    }
}

#[test]
fn assembly_failure_reports_residual_and_iterations() {
    let p = PointPendulum::new(1.0, 1.0, 9.81);
    let sys = ConstrainedSystem::new(&p);
    let mut red = Reducer::new(
        &sys,
        ReducerOptions {
            max_iterations: 15,
            ..Default::default()
        },
    )
    .unwrap();
    red.set_partition(&[0]).unwrap(); // x independent, held at 2 > l: no solution for z
    let mut q = [2.0, 0.3];
    let err = red.assemble_positions(&sys, &mut q, &at(0.75)).unwrap_err();
    let (t, residual_norm, iterations) = match err {
        ConstraintError::NotConverged {
            t,
            residual_norm,
            iterations,
        }
        | ConstraintError::Diverged {
            t,
            residual_norm,
            iterations,
        } => (t, residual_norm, iterations),
        e => panic!("unexpected {e}"),
    };
    assert_eq!(t, 0.75);
    assert!((1..=15).contains(&iterations), "{iterations}");
    assert_eq!(red.stats().newton_iterations, iterations, "the true count");
    // min over z of |(4 + z^2 - 1) / 2| is 1.5.
    assert!(
        residual_norm.is_finite() && residual_norm >= 1.5,
        "{residual_norm}"
    );
    assert_eq!(q, [2.0, 0.3], "q left as it was");
}

/// Newton on `atan z = 1.5` from z = -5 runs away (steps 75, 274, 1.3e5): stopped as divergent
/// after three steps, with the residual there, and z left at -5 (it used to end at 6.9e288
/// with a `Singular { condition: inf }`).
#[test]
fn a_diverging_newton_iteration_is_stopped_and_q_restored() {
    let model = AtanConstraint::default();
    let sys = ConstrainedSystem::new(&model);
    let mut red = Reducer::new(&sys, ReducerOptions::default()).unwrap();
    let mut q = [0.0, -5.0];
    let err = red.assemble_positions(&sys, &mut q, &at(2.0)).unwrap_err();
    match err {
        ConstraintError::Diverged {
            t,
            residual_norm,
            iterations,
        } => {
            assert_eq!((t, iterations), (2.0, 3));
            // the iterate before the third step: z = -5 + 74.7 - 274.0 = -204.3
            let z2: f64 = -204.3;
            assert!(
                (residual_norm - (1.5 - z2.atan())).abs() < 1e-3,
                "{residual_norm}"
            );
        }
        e => panic!("unexpected {e}"),
    }
    assert_eq!(q, [0.0, -5.0]);
    // from z = 1 Newton converges to tan 1.5 = 14.1014...
    let mut q = [0.0, 1.0];
    let a = red.assemble_positions(&sys, &mut q, &at(2.0)).unwrap();
    assert!(
        (q[1] - 1.5f64.tan()).abs() < 1e-9 && a.iterations > 3,
        "{q:?} {a:?}"
    );
}

/// Newton starts from the tangent of the last converged state whose accelerations were solved
/// (the integrator's sequence of trial states): on the pendulum assembled at x = 0.6
/// (z = -0.8), a move of x by 1e-7 is predicted to O(1e-14) and needs no correction, by 1e-4
/// one, whatever the caller's guess (from z = -0.95 Newton alone needs 4). A long jump is not
/// extrapolated: from x = 0.6 to -0.6 the tangent would move z by 0.9, so the caller's guess
/// (here the other branch, z = +0.8) is kept.
#[test]
fn newton_starts_from_the_tangent_of_the_last_converged_state() {
    let p = PointPendulum::new(1.0, 1.0, 9.81);
    let sys = ConstrainedSystem::new(&p);
    let mut red = Reducer::new(&sys, ReducerOptions::default()).unwrap();
    red.set_partition(&[0]).unwrap();
    let mut q = [0.6, -0.9];
    red.assemble_positions(&sys, &mut q, &AT0).unwrap();
    assert!((q[1] + 0.8).abs() < 1e-12);
    let exact = |x: f64| -(1.0 - x * x).sqrt();
    for (dx, iterations) in [(1e-7, 0), (1e-4, 1)] {
        red.accelerations(&sys, &inputs(&q, &[0.0, 0.0], 0.0))
            .unwrap();
        let x = q[0] + dx;
        let mut moved = [x, -0.95];
        let a = red.assemble_positions(&sys, &mut moved, &AT0).unwrap();
        assert_eq!(a.iterations, iterations, "dx {dx}");
        assert!((moved[1] - exact(x)).abs() < 1e-12, "dx {dx}: {moved:?}");
        q = moved;
    }
    red.accelerations(&sys, &inputs(&q, &[0.0, 0.0], 0.0))
        .unwrap();
    let mut far = [-0.6, 0.85];
    red.assemble_positions(&sys, &mut far, &AT0).unwrap();
    // Newton stops at |Phi| <= 1e-12, that is |dz| <= 1e-12 / 0.8
    assert!((far[1] - 0.8).abs() < 2e-12, "{far:?}");
}

/// The iteration count is exact: Newton on the pendulum from this guess needs 4 steps, so a
/// limit of 4 converges and a limit of 3 does not (and says 3).
#[test]
fn newton_iteration_limit_is_exact() {
    let p = PointPendulum::new(1.0, 1.0, 9.81);
    let sys = ConstrainedSystem::new(&p);
    let with_limit = |max_iterations: usize| {
        let mut red = Reducer::new(
            &sys,
            ReducerOptions {
                max_iterations,
                ..Default::default()
            },
        )
        .unwrap();
        red.set_partition(&[0]).unwrap();
        let mut q = [0.6, -0.95];
        (red.assemble_positions(&sys, &mut q, &AT0), q)
    };
    let (ok, q) = with_limit(4);
    assert_eq!(ok.unwrap().iterations, 4);
    assert!((q[1] + 0.8).abs() < 1e-12);
    match with_limit(3) {
        (
            Err(ConstraintError::NotConverged {
                iterations,
                residual_norm,
                ..
            }),
            q,
        ) => {
            assert_eq!(iterations, 3);
            assert!(
                residual_norm > 1e-12 && residual_norm < 1e-6,
                "{residual_norm}"
            );
            assert_eq!(q, [0.6, -0.95]);
        }
        (other, _) => panic!("unexpected {other:?}"),
    }
}

#[test]
fn a_singular_partition_is_replaced_not_used() {
    // At the bottom of the swing z is the only usable dependent coordinate; x is not.
    let p = PointPendulum::new(1.0, 1.0, 9.81);
    let sys = ConstrainedSystem::new(&p);
    let mut red = Reducer::new(&sys, ReducerOptions::default()).unwrap();
    red.set_partition(&[1]).unwrap(); // x dependent: Phi_u = x = 0 below the pivot
    let out = red
        .accelerations(&sys, &inputs(&[0.0, -1.0], &[2.0, 0.0], 0.0))
        .unwrap();
    // lambda l = T = m (g cos 0 + l w^2) = 9.81 + 4.
    assert!((out.lambda[0] - 13.81).abs() < 1e-12, "{}", out.lambda[0]);
    assert_eq!(red.dependent(), &[1]);
    assert_eq!(red.partition().choices, 2);
}

#[path = "../../tests/support/counting_allocator.rs"]
mod allocation;

#[test]
fn per_step_path_allocates_nothing() {
    let fb = FourBar::standard(9.81);
    let sys = ConstrainedSystem::new(&fb);
    let mut red = Reducer::new(&sys, ReducerOptions::default()).unwrap();
    let (q, qd) = four_bar_state(&fb, &mut red, 0.7, 5.0);
    let mut aug = Augmented::new(&sys, AugmentedOptions::default()).unwrap();
    let (mut qw, mut qdw) = (q.clone(), qd.clone());
    let ptr_before = red.reduced().m_reduced.as_ptr();
    let step = |red: &mut Reducer, aug: &mut Augmented, qw: &mut Vec<f64>, qdw: &mut Vec<f64>| {
        qw[2] += 1e-3;
        red.assemble(&sys, qw, qdw, &AT0).unwrap();
        red.accelerations(&sys, &inputs(qw, qdw, 0.0)).unwrap();
        aug.accelerations(&sys, &inputs(qw, qdw, 0.0)).unwrap();
        aug.project(&sys, qw, qdw, &AT0).unwrap();
    };
    step(&mut red, &mut aug, &mut qw, &mut qdw);
    let before = allocation::allocations();
    step(&mut red, &mut aug, &mut qw, &mut qdw);
    step(&mut red, &mut aug, &mut qw, &mut qdw);
    assert_eq!(
        allocation::allocations() - before,
        0,
        "allocations in the per-step path"
    );
    assert_eq!(red.reduced().m_reduced.as_ptr(), ptr_before);

    // And a whole integrator call over the reduced equations, workspace reused.
    let mut ode = ReducedOde::new(sys, red);
    let mut y = [q, qd].concat();
    let solver = Dopri5::with_tolerances(1e-9, 1e-10);
    let mut ws = solver.workspace(18);
    solver
        .integrate(&mut ode, 0.0, 0.01, &mut y, &mut ws)
        .unwrap();
    let before = allocation::allocations();
    let stats = solver
        .integrate(&mut ode, 0.01, 0.2, &mut y, &mut ws)
        .unwrap();
    assert!(stats.accepted > 3);
    assert_eq!(
        allocation::allocations() - before,
        0,
        "allocations while integrating"
    );
}

#[test]
fn a_runtime_constraint_on_a_missing_sensor_is_an_input_error_not_a_panic() {
    let body = RigidBody2d::new(2.0, 0.1, 0.5, 9.81);
    let pin = SensorFixed {
        sensor: 7,
        ground_point: [0.0; 3],
        directions: vec![[1.0, 0.0, 0.0]],
    };
    let rt: [&dyn RuntimeConstraint; 1] = [&pin];
    let sys = ConstrainedSystem::with_runtime(&body, &rt);
    for err in [
        Reducer::new(&sys, ReducerOptions::default()).err(),
        Augmented::new(&sys, AugmentedOptions::default()).err(),
    ] {
        match err {
            Some(ConstraintError::InvalidInput { what }) => {
                assert!(what.contains("sensor index 7 out of range"), "{what}")
            }
            other => panic!("expected InvalidInput, got {other:?}"),
        }
    }
}

/// Extra generalised forces enter Q exactly like the model's own, and a re-solve for other
/// forces at the same state equals a full evaluation with them.
#[test]
fn extra_forces_match_a_full_evaluation_and_resolve() {
    let model = generated::by_name("four_bar").unwrap();
    let sys = ConstrainedSystem::new(model.as_ref());
    let n = sys.nq();
    let mut red = Reducer::new(&sys, ReducerOptions::default()).unwrap();
    let params = model.info().default_parameters();
    let at = TimeInputs {
        t: 0.0,
        driven: &[],
        params: &params,
    };
    let (mut q, mut qd) = (vec![0.3; n], vec![0.7; n]);
    q[0] = 0.4;
    red.assemble(&sys, &mut q, &mut qd, &at).unwrap();
    let x = at.at(&q, &qd);
    let base = red.accelerations(&sys, &x).unwrap().clone();
    let extra: Vec<f64> = (0..n).map(|i| 3.0 * (i as f64 + 1.0)).collect();
    let with = red.accelerations_with(&sys, &x, &extra).unwrap().clone();
    // The extra forces change the motion, and M q'' + Phi_q^T lambda = Q + extra holds.
    assert!((with.qdd.clone() - base.qdd.clone()).amax() > 1e-3);
    let mut m = vec![0.0; n * n];
    let (mut bias, mut forces) = (vec![0.0; n], vec![0.0; n]);
    model.mass_matrix(&x, &mut m);
    model.bias(&x, &mut bias);
    model.forces(&x, &mut forces);
    let phi_q = &red.constraints().phi_q;
    for i in 0..n {
        let inertia: f64 = (0..n).map(|j| m[i * n + j] * with.qdd[j]).sum();
        let reaction: f64 = (0..phi_q.nrows())
            .map(|r| phi_q[(r, i)] * with.lambda[r])
            .sum();
        let q_total = forces[i] - bias[i] + extra[i];
        assert!((inertia + reaction - q_total).abs() < 1e-9 * (1.0 + q_total.abs()));
    }
    // Back to no extra forces by a re-solve: the first result again, to rounding.
    let again = red.resolve_with(0.0, &vec![0.0; n]).unwrap();
    assert!((again.qdd.clone() - base.qdd).amax() < 1e-12);
    assert!((again.lambda.clone() - base.lambda).amax() < 1e-9);
    // A re-solve after the state moved on is refused, not silently stale.
    red.assemble(&sys, &mut q, &mut qd, &at).unwrap();
    assert!(red.resolve_with(0.0, &extra).is_err());
}

/// The compound pendulum pinned along x and z with rows written along directions of lengths
/// `sx` and `sz`.
fn pin_rows(sx: f64, sz: f64) -> SensorFixed {
    SensorFixed {
        sensor: 0,
        ground_point: [0.0; 3],
        directions: vec![[sx, 0.0, 0.0], [0.0, 0.0, sz]],
    }
}

/// Conditioning does not depend on the units or lengths of the rows: a regular pin written
/// with directions 1e6 and 1e-6 (it used to be a false `Singular ... condition 1e12`) or 1e4
/// and 1e-3 (5468 re-partitions in 247 steps) has the condition, the partition and the motion
/// of the unit-direction pin, and its multipliers scale as 1 / |d|.
#[test]
fn conditioning_does_not_depend_on_the_units_of_the_rows() {
    let body = RigidBody2d::new(3.0, 0.2, 0.5, 9.81);
    let run = |sx: f64, sz: f64| {
        let pin = pin_rows(sx, sz);
        let rt: [&dyn RuntimeConstraint; 1] = [&pin];
        let sys = ConstrainedSystem::with_runtime(&body, &rt);
        let red = Reducer::new(&sys, ReducerOptions::default()).unwrap();
        let mut ode = ReducedOde::new(sys, red);
        let mut y = vec![0.0, 0.0, 2.0, 0.0, 0.0, 0.5];
        ode.assemble(0.0, &mut y).unwrap();
        let solver = Dopri5::with_tolerances(1e-10, 1e-12);
        let mut ws = solver.workspace(6);
        let stats = solver
            .integrate(&mut ode, 0.0, 3.0, &mut y, &mut ws)
            .unwrap();
        let out = ode
            .formulation
            .accelerations(&ode.sys, &inputs(&y[..3], &y[3..], 3.0))
            .unwrap()
            .clone();
        (y, out, ode.formulation.stats(), stats)
    };
    let (y1, unit, s1, i1) = run(1.0, 1.0);
    for (sx, sz) in [(1e6, 1e-6), (1e4, 1e-3)] {
        let (y, out, s, i) = run(sx, sz);
        assert!(
            (out.condition - unit.condition).abs() <= 1e-12 * unit.condition,
            "kappa {} vs {}",
            out.condition,
            unit.condition
        );
        assert_eq!((s.repartitions, s.searches), (s1.repartitions, s1.searches));
        assert_eq!((s.repartitions, s.searches), (0, 1), "{s:?}");
        assert_eq!(i.evaluations, i1.evaluations);
        for j in 0..6 {
            assert!((y[j] - y1[j]).abs() < 1e-12, "y[{j}] {} vs {}", y[j], y1[j]);
        }
        assert!((out.lambda[0] * sx - unit.lambda[0]).abs() < 1e-9 * unit.lambda.amax());
        assert!((out.lambda[1] * sz - unit.lambda[1]).abs() < 1e-9 * unit.lambda.amax());
    }
}

/// A body whose angle is measured in milliradians: the same mechanism in other units.
struct Milliradians(RigidBody2d);

impl Milliradians {
    fn inner<R>(&self, x: &Inputs, f: impl FnOnce(&Inputs) -> R) -> R {
        let (mut q, mut qd) = (x.q.to_vec(), x.qd.to_vec());
        q[2] *= 1e-3;
        qd[2] *= 1e-3;
        f(&Inputs {
            q: &q,
            qd: &qd,
            ..*x
        })
    }
}

impl Dynamics for Milliradians {
    fn info(&self) -> &model_api::ModelInfo {
        self.0.info()
    }
    fn mass_matrix(&self, x: &Inputs, m: &mut [f64]) {
        self.inner(x, |x| self.0.mass_matrix(x, m));
        m[8] *= 1e-6;
    }
    fn bias(&self, x: &Inputs, bias: &mut [f64]) {
        self.inner(x, |x| self.0.bias(x, bias));
        bias[2] *= 1e-3;
    }
    fn forces(&self, x: &Inputs, q_forces: &mut [f64]) {
        self.inner(x, |x| self.0.forces(x, q_forces));
        q_forces[2] *= 1e-3;
    }
    fn sensors(&self, x: &Inputs, sensors: &mut [model_api::SensorKinematics]) {
        self.inner(x, |x| self.0.sensors(x, sensors));
        for r in 0..6 {
            sensors[0].jacobian[r * 3 + 2] *= 1e-3;
        }
    }
}

/// Coordinate units enter through the characteristic scales: the angle in milliradians with a
/// scale of 1000 (units per radian) gives the scaled Jacobian, the condition and the choice of u
/// of the angle in radians with the default scale 1.
#[test]
fn coordinate_scales_make_the_choice_independent_of_coordinate_units() {
    let body = RigidBody2d::new(3.0, 0.2, 2.5, 9.81);
    let milli = Milliradians(RigidBody2d::new(3.0, 0.2, 2.5, 9.81));
    let pin = pin_rows(1.0, 1.0);
    let rt: [&dyn RuntimeConstraint; 1] = [&pin];
    let th: f64 = 0.3;
    let q = [2.5 * th.sin(), -2.5 * th.cos(), th];
    let qd = [0.0, 0.0, 0.0];
    let sys = ConstrainedSystem::with_runtime(&body, &rt);
    let mut red = Reducer::new(&sys, ReducerOptions::default()).unwrap();
    let rad = red
        .accelerations(&sys, &inputs(&q, &qd, 0.0))
        .unwrap()
        .clone();
    // a pin offset of 2.5 m makes the angle's column the largest: theta is dependent
    let rad_dependent = red.dependent().to_vec();
    assert!(rad_dependent.contains(&2), "{rad_dependent:?}");
    let sys_m = ConstrainedSystem::with_runtime(&milli, &rt);
    let mut red_m = Reducer::new(&sys_m, ReducerOptions::default()).unwrap();
    let qm = [q[0], q[1], 1e3 * th];
    let unscaled = red_m
        .accelerations(&sys_m, &inputs(&qm, &qd, 0.0))
        .unwrap()
        .clone();
    // in milliradians without scales the angle's column is tiny and is not chosen
    assert_eq!(red_m.dependent(), &[0, 1]);
    red_m.set_coordinate_scales(&[1.0, 1.0, 1e3]).unwrap();
    let scaled = red_m
        .accelerations(&sys_m, &inputs(&qm, &qd, 0.0))
        .unwrap()
        .clone();
    assert_eq!(red_m.dependent(), rad_dependent.as_slice());
    assert!((scaled.condition - rad.condition).abs() < 1e-12 * rad.condition);
    assert!((unscaled.condition - rad.condition).abs() > 0.1 * rad.condition);
    // the motion is the same in either unit
    assert!((scaled.qdd[2] * 1e-3 - rad.qdd[2]).abs() < 1e-12 * rad.qdd[2].abs());
    assert!((scaled.lambda.clone() - &rad.lambda).amax() < 1e-12 * rad.lambda.amax());
    assert!(red_m.set_coordinate_scales(&[1.0, 0.0, 1.0]).is_err());
}

/// When the best partition's kappa is above the absolute bound, the search runs when kappa has
/// grown by the growth factor, not on every call, and a search that finds the current partition
/// best changes nothing (no re-partition, no stale derivative for DOPRI5's first stage).
#[test]
fn the_partition_is_searched_only_when_it_may_have_degraded() {
    let body = RigidBody2d::new(3.0, 0.2, 0.5, 9.81);
    let pin = pin_rows(1.0, 1.0);
    let rt: [&dyn RuntimeConstraint; 1] = [&pin];
    let sys = ConstrainedSystem::with_runtime(&body, &rt);
    // kappa of this pin is about 1 at every angle: a bound of 0.5 is below the best partition
    let options = ReducerOptions {
        repartition_condition: 0.5,
        ..Default::default()
    };
    let red = Reducer::new(&sys, options).unwrap();
    let mut ode = ReducedOde::new(sys, red);
    let mut y = vec![0.0, 0.0, 2.0, 0.0, 0.0, 0.5];
    ode.assemble(0.0, &mut y).unwrap();
    let solver = Dopri5::with_tolerances(1e-10, 1e-12);
    let mut ws = solver.workspace(6);
    let stats = solver
        .integrate(&mut ode, 0.0, 3.0, &mut y, &mut ws)
        .unwrap();
    let r = ode.formulation.stats();
    assert_eq!(r.repartitions, 0, "{r:?}");
    assert!(r.searches <= 2, "{r:?} in {} steps", stats.accepted);
    // FSAL kept: 6 new evaluations per step, plus the initial ones
    assert!(
        stats.evaluations <= 6 * (stats.accepted + stats.rejected) + 2,
        "{stats:?}"
    );
    assert_eq!(ode.formulation.partition().choices, 1);
}

/// Two rows nearly parallel (a difference of 1.5e-12): the full-pivoting pivot ratio 1.5e-12
/// passes the rank test, but kappa of the chosen Phi_u, about 1.3e12, is singular.
#[test]
fn a_fresh_choice_with_a_singular_kappa_is_refused() {
    let body = RigidBody2d::new(1.0, 0.1, 0.5, 9.81);
    let pin = SensorFixed {
        sensor: 0,
        ground_point: [0.0; 3],
        directions: vec![[1.0, 0.0, 0.0], [1.0, 0.0, 1.5e-12]],
    };
    let rt: [&dyn RuntimeConstraint; 1] = [&pin];
    let sys = ConstrainedSystem::with_runtime(&body, &rt);
    let mut red = Reducer::new(&sys, ReducerOptions::default()).unwrap();
    let q = [0.5 * 0.3f64.sin(), -0.5 * 0.3f64.cos(), 0.3];
    match red.accelerations(&sys, &inputs(&q, &[0.0; 3], 0.5)) {
        Err(ConstraintError::Singular {
            t,
            equations,
            condition,
        }) => {
            assert_eq!((t, equations), (0.5, vec![0, 1]));
            assert!(condition > 1e12 && condition < 2e12, "{condition:e}");
        }
        other => panic!("unexpected {other:?}"),
    }
}

/// The augmented form has only the rank test of the elimination against near-dependent rows:
/// with singular_condition 1e4 a difference of 1e-5 between two rows is singular, although the
/// Schur complement (pivot about 1e-10) would still factor.
#[test]
fn the_augmented_form_refuses_nearly_dependent_rows() {
    let body = RigidBody2d::new(1.0, 0.1, 0.5, 9.81);
    let pin = SensorFixed {
        sensor: 0,
        ground_point: [0.0; 3],
        directions: vec![[1.0, 0.0, 0.0], [1.0, 0.0, 1e-5]],
    };
    let rt: [&dyn RuntimeConstraint; 1] = [&pin];
    let sys = ConstrainedSystem::with_runtime(&body, &rt);
    let q = [0.5 * 0.3f64.sin(), -0.5 * 0.3f64.cos(), 0.3];
    let x = inputs(&q, &[0.0; 3], 0.5);
    let strict = AugmentedOptions {
        singular_condition: 1e4,
        ..Default::default()
    };
    let err = Augmented::new(&sys, strict)
        .unwrap()
        .accelerations(&sys, &x)
        .unwrap_err();
    assert!(
        matches!(err, ConstraintError::Singular { t: 0.5, ref equations, condition }
            if equations == &[0, 1] && condition > 5e4 && condition < 2e5),
        "{err}"
    );
    // the default bound accepts it, and the answer is the reducer's
    let mut aug = Augmented::new(&sys, AugmentedOptions::default()).unwrap();
    let (qdd, _) = aug.accelerations(&sys, &x).unwrap();
    let mut red = Reducer::new(&sys, ReducerOptions::default()).unwrap();
    let r = red.accelerations(&sys, &x).unwrap();
    let gap = (qdd - &r.qdd).amax() / r.qdd.amax();
    assert!(
        gap < 1e-4,
        "relative gap {gap:e} at kappa {:e}",
        r.condition
    );
}

#[test]
fn more_pins_than_free_coordinates_is_an_input_error() {
    let fb = FourBar::standard(9.81);
    let sys = ConstrainedSystem::new(&fb);
    let mut red = Reducer::new(&sys, ReducerOptions::default()).unwrap();
    match red.pin_independent(&[2, 5]) {
        Err(ConstraintError::InvalidInput { what }) => {
            assert!(
                what.contains("2 coordinates pinned") && what.contains("only 1"),
                "{what}"
            )
        }
        other => panic!("unexpected {other:?}"),
    }
    red.pin_independent(&[2, 2]).unwrap(); // the same coordinate twice is one pin
}

/// The pendulum with x pinned independent from an initial step of 0.5 s: the trial stages put
/// x beyond the rod's reach, where z cannot be assembled. Those steps are rejected and retried
/// shorter (it used to stop with "did not converge at t = 0.1 s"), and the run matches one
/// started with a small step.
#[test]
fn a_stage_that_cannot_be_assembled_rejects_the_step() {
    let p = PointPendulum::new(1.0, 1.0, 9.81);
    let run = |h0: f64| {
        let sys = ConstrainedSystem::new(&p);
        let mut red = Reducer::new(&sys, ReducerOptions::default()).unwrap();
        red.pin_independent(&[0]).unwrap();
        let mut ode = ReducedOde::new(sys, red);
        let mut y = vec![0.0, -1.0, 3.0, 0.0];
        ode.assemble(0.0, &mut y).unwrap();
        let solver = Dopri5::new(StepControl {
            h_init: Some(h0),
            ..StepControl::with_tolerances(1e-10, 1e-12)
        });
        let mut ws = solver.workspace(4);
        let stats = solver
            .integrate(&mut ode, 0.0, 2.0, &mut y, &mut ws)
            .unwrap();
        (y, stats)
    };
    let (y_big, big) = run(0.5);
    let (y_small, _) = run(0.01);
    assert!(big.failed_stages >= 1, "{big:?}");
    for j in 0..4 {
        assert!(
            (y_big[j] - y_small[j]).abs() < 1e-8,
            "{y_big:?} vs {y_small:?}"
        );
    }
}

/// Constraint evaluations per right-hand side inside DOPRI5 (the assembly after a step reuses
/// the right-hand side's): one per Newton iterate and one at the assembled rates.
#[test]
fn constraint_evaluations_per_right_hand_side() {
    let model = DenseSynthetic::new(20, 4);
    let sys = ConstrainedSystem::new(&model);
    let mut ode = ReducedOde::new(sys, Reducer::new(&sys, ReducerOptions::default()).unwrap());
    let mut y = [
        vec![0.1; 20],
        (0..20).map(|j| 0.3 - 0.02 * j as f64).collect(),
    ]
    .concat();
    ode.assemble(0.0, &mut y).unwrap();
    let solver = Dopri5::with_tolerances(1e-8, 1e-10);
    let mut ws = solver.workspace(40);
    let (calls, newton) = (
        model.constraint_calls(),
        ode.formulation.stats().newton_iterations,
    );
    let stats = solver
        .integrate(&mut ode, 0.0, 0.5, &mut y, &mut ws)
        .unwrap();
    let calls = model.constraint_calls() - calls;
    let newton = ode.formulation.stats().newton_iterations - newton;
    // each right-hand side: Newton iterates 0..=N (N + 1) and the assembled rates (1), fewer
    // when a state was evaluated last already
    assert!(
        calls <= newton + 2 * stats.evaluations,
        "{calls} calls, {newton} Newton steps, {stats:?}"
    );
    let per_rhs = calls as f64 / stats.evaluations as f64;
    eprintln!("dense 20 x 4: {per_rhs:.2} constraint evaluations per right-hand side ({stats:?})");
    assert!(per_rhs < 3.5, "{per_rhs}");
}
