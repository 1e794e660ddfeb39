//! The loop models of docs/loops.md (four_bar, slider_crank, spatial_loop, ball_pendulum)
//! against finite differences, closed forms, conservation laws and each other.
//!
//! Every check is numeric with a stated tolerance; failures print the inputs, the expected and
//! the obtained values.
use codegen::{InterpretedModel, NumericModel};
use model_api::{ConstraintEval, Dynamics, Inputs};
use sim::constraints::{
    Augmented, AugmentedOptions, ConstrainedSystem, Reducer, ReducerOptions, TimeInputs,
    ode::ReducedOde,
};
use sim::integrate::{Dopri5, Integrator, StepControl};
use std::f64::consts::PI;

const LOOP_MODELS: [&str; 4] = ["four_bar", "slider_crank", "spatial_loop", "ball_pendulum"];

/// A rough configuration of each model near its assembled one at crank angle 0 (hanging at
/// rest for the pendulum); assembly polishes it.
fn nominal(name: &str) -> Vec<f64> {
    match name {
        "four_bar" => vec![0.0, -0.947, -1.895],
        "slider_crank" => vec![0.0, 0.0, 0.4],
        "spatial_loop" => vec![0.0, -1.427, 0.647, 0.139],
        "ball_pendulum" => vec![0.0, 0.0, -0.5, 0.0, 0.0, 0.0],
        _ => unreachable!(),
    }
}

/// xorshift64*: reproducible pseudo-random numbers without a dependency.
struct Rng(u64);
impl Rng {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let u = (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64;
        lo + (hi - lo) * u
    }
}

fn spec(name: &str) -> model_spec::Model {
    model_spec::load(generated::spec_path(name).unwrap().as_ref()).unwrap()
}

/// The three engines of a compiled-in model.
fn engines(name: &str) -> Vec<(&'static str, Box<dyn Dynamics>)> {
    let s = spec(name);
    vec![
        (
            "generated",
            generated::by_name(name).unwrap() as Box<dyn Dynamics>,
        ),
        ("numeric", Box::new(NumericModel::new(s.clone()))),
        ("interpreted", Box::new(InterpretedModel::new(&s))),
    ]
}

fn eval(model: &dyn Dynamics, q: &[f64], qd: &[f64]) -> ConstraintEval {
    let params = model.info().default_parameters();
    let mut c = ConstraintEval::new(model.constraint_count(), q.len());
    model.constraints(
        &Inputs {
            q,
            qd,
            driven: &[],
            t: 0.0,
            params: &params,
        },
        &mut c,
    );
    c
}

fn phi(model: &dyn Dynamics, q: &[f64]) -> Vec<f64> {
    eval(model, q, &vec![0.0; q.len()]).phi
}

fn amax(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |a, x| a.max(x.abs()))
}

/// Angle difference wrapped to (-pi, pi].
fn wrap(a: f64) -> f64 {
    let r = a.rem_euclid(2.0 * PI);
    if r > PI { r - 2.0 * PI } else { r }
}

// ---- Phi_q, Phi_t and gamma against finite differences of Phi --------------------------------

#[test]
fn jacobian_and_gamma_match_finite_differences_in_every_engine() {
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    for name in LOOP_MODELS {
        let all = engines(name);
        let n = all[0].1.info().nq();
        let m = all[0].1.constraint_count();
        assert!(m > 0, "{name}: no constraint equations compiled");
        for trial in 0..4 {
            // random states around the nominal configuration (Phi need not vanish)
            let q: Vec<f64> = nominal(name)
                .iter()
                .map(|v| v + rng.uniform(-1.0, 1.0))
                .collect();
            let qd: Vec<f64> = (0..n).map(|_| rng.uniform(-2.0, 2.0)).collect();
            let reference = eval(all[0].1.as_ref(), &q, &qd);
            for (engine, model) in &all {
                let c = eval(model.as_ref(), &q, &qd);
                let ctx = format!("{name} [{engine}] trial {trial} at q = {q:?}, qd = {qd:?}");
                // engines agree with the generated code
                for (what, a, b) in [
                    ("phi", &c.phi, &reference.phi),
                    ("phi_q", &c.phi_q, &reference.phi_q),
                    ("gamma", &c.gamma, &reference.gamma),
                ] {
                    for (k, (x, y)) in a.iter().zip(b.iter()).enumerate() {
                        assert!(
                            (x - y).abs() <= 1e-12 * (1.0 + y.abs()),
                            "{ctx}: {what}[{k}] = {x}, generated gives {y}"
                        );
                    }
                }
                // Phi_q by central differences, h = 1e-6: truncation ~1e-13, rounding ~1e-10
                let h = 1e-6;
                for j in 0..n {
                    let (mut qp, mut qm) = (q.clone(), q.clone());
                    qp[j] += h;
                    qm[j] -= h;
                    let (pp, pm) = (phi(model.as_ref(), &qp), phi(model.as_ref(), &qm));
                    for i in 0..m {
                        let fd = (pp[i] - pm[i]) / (2.0 * h);
                        let got = c.phi_q[i * n + j];
                        assert!(
                            (got - fd).abs() <= 1e-8,
                            "{ctx}: Phi_q[{i}][{j}] = {got}, finite difference {fd}"
                        );
                    }
                }
                // no explicit time dependence (no driven coordinates)
                assert!(
                    amax(&c.phi_t) <= 1e-15,
                    "{ctx}: Phi_t = {:?}, expected 0",
                    c.phi_t
                );
                // gamma = -d^2/dt^2 Phi(q + t q') at t = 0, five-point stencil, h = 1e-3:
                // truncation ~h^4 |Phi''''| ~ 1e-11, rounding ~16 eps / (12 h^2) ~ 3e-10
                let h = 1e-3;
                let at = |s: f64| {
                    phi(
                        model.as_ref(),
                        &q.iter()
                            .zip(&qd)
                            .map(|(a, b)| a + s * b)
                            .collect::<Vec<_>>(),
                    )
                };
                let (f2, f1, f0, g1, g2) = (at(2.0 * h), at(h), at(0.0), at(-h), at(-2.0 * h));
                for i in 0..m {
                    let d2 = (-f2[i] + 16.0 * f1[i] - 30.0 * f0[i] + 16.0 * g1[i] - g2[i])
                        / (12.0 * h * h);
                    assert!(
                        (c.gamma[i] + d2).abs() <= 1e-7,
                        "{ctx}: gamma[{i}] = {}, -d2Phi/dt2 = {}",
                        c.gamma[i],
                        -d2
                    );
                }
            }
        }
    }
}

// ---- assembly ---------------------------------------------------------------------------------

/// A reducer with the crank angle (coordinate 0) kept independent, and the assembled
/// configuration at crank angle `theta`, reached by marching from the nominal one in steps of
/// at most 0.1 rad (each assembly warm-started from the last).
fn assemble_at_crank(name: &str, model: &dyn Dynamics, theta: f64) -> (Reducer, Vec<f64>) {
    let sys = ConstrainedSystem::new(model);
    let mut red = Reducer::new(&sys, ReducerOptions::default()).unwrap();
    red.pin_independent(&[0]).unwrap();
    let params = model.info().default_parameters();
    let at = TimeInputs {
        t: 0.0,
        driven: &[],
        params: &params,
    };
    let mut q = nominal(name);
    let steps = (theta.abs() / 0.1).ceil().max(1.0) as usize;
    for s in 0..=steps {
        q[0] = theta * s as f64 / steps as f64;
        red.assemble_positions(&sys, &mut q, &at)
            .unwrap_or_else(|e| panic!("{name} at crank angle {}: {e}", q[0]));
    }
    (red, q)
}

#[test]
fn four_bar_rocker_and_coupler_follow_the_closed_form_over_a_revolution() {
    let model = generated::by_name("four_bar").unwrap();
    let (a, b, c, d) = (0.1, 0.35, 0.3, 0.4);
    let sys = ConstrainedSystem::new(model.as_ref());
    let (mut red, mut q) = assemble_at_crank("four_bar", model.as_ref(), 0.0);
    let params = model.info().default_parameters();
    let at = TimeInputs {
        t: 0.0,
        driven: &[],
        params: &params,
    };
    let mut worst: f64 = 0.0;
    for k in 0..=720 {
        let theta = 2.0 * PI * k as f64 / 720.0;
        q[0] = theta;
        red.assemble_positions(&sys, &mut q, &at)
            .unwrap_or_else(|e| panic!("theta = {theta}: {e}"));
        // Planar angles beta = -angle (rotations about +y turn x toward -z). Freudenstein:
        // P cos(beta) + Q sin(beta) = R, the rocker above the ground link (+ branch).
        let alpha = -theta;
        let p = 2.0 * c * (d - a * alpha.cos());
        let qq = -2.0 * a * c * alpha.sin();
        let r = b * b - a * a - c * c - d * d + 2.0 * a * d * alpha.cos();
        let beta = qq.atan2(p) + (r / p.hypot(qq)).acos();
        let psi = -beta;
        // coupler: absolute planar angle from crank pin A to rocker pin B
        let (ax, az) = (a * alpha.cos(), a * alpha.sin());
        let (bx, bz) = (d + c * beta.cos(), c * beta.sin());
        let phi = -(bz - az).atan2(bx - ax) - theta;
        let (e_psi, e_phi) = (wrap(q[2] - psi), wrap(q[1] - phi));
        assert!(
            e_psi.abs() < 1e-10,
            "theta = {theta}: rocker angle {} , closed form {psi} (error {e_psi:e})",
            q[2]
        );
        assert!(
            e_phi.abs() < 1e-10,
            "theta = {theta}: coupler angle {} , closed form {phi} (error {e_phi:e})",
            q[1]
        );
        worst = worst.max(e_psi.abs()).max(e_phi.abs());
    }
    eprintln!("four_bar: worst angle error over a revolution {worst:e} rad");
}

#[test]
fn slider_position_follows_the_closed_form_over_a_revolution() {
    let model = generated::by_name("slider_crank").unwrap();
    let (r, l) = (0.1f64, 0.3f64);
    let sys = ConstrainedSystem::new(model.as_ref());
    let (mut red, mut q) = assemble_at_crank("slider_crank", model.as_ref(), 0.0);
    let params = model.info().default_parameters();
    let at = TimeInputs {
        t: 0.0,
        driven: &[],
        params: &params,
    };
    for k in 0..=720 {
        let theta = 2.0 * PI * k as f64 / 720.0;
        q[0] = theta;
        red.assemble_positions(&sys, &mut q, &at)
            .unwrap_or_else(|e| panic!("theta = {theta}: {e}"));
        let s = r * theta.cos() + (l * l - r * r * theta.sin().powi(2)).sqrt();
        // the conrod's absolute angle: its end at height 0 from the crank pin at -r sin(theta)
        let rod_angle = (r * theta.sin() / l).asin(); // planar, x toward z
        let phi = -rod_angle - theta;
        assert!(
            (q[2] - s).abs() < 1e-10,
            "theta = {theta}: slider at {}, closed form {s}",
            q[2]
        );
        assert!(
            wrap(q[1] - phi).abs() < 1e-10,
            "theta = {theta}: conrod angle {}, closed form {phi}",
            q[1]
        );
    }
}

#[test]
fn spatial_loop_has_full_row_rank_and_one_dof_over_a_revolution() {
    let model = generated::by_name("spatial_loop").unwrap();
    let sys = ConstrainedSystem::new(model.as_ref());
    let (mut red, mut q) = assemble_at_crank("spatial_loop", model.as_ref(), 0.0);
    let params = model.info().default_parameters();
    let at = TimeInputs {
        t: 0.0,
        driven: &[],
        params: &params,
    };
    let (mut sigma_min, mut psi_lo, mut psi_hi) = (f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for k in 0..=360 {
        q[0] = 2.0 * PI * k as f64 / 360.0;
        red.assemble_positions(&sys, &mut q, &at).unwrap();
        let c = eval(model.as_ref(), &q, &[0.0; 4]);
        let jac = nalgebra::DMatrix::from_row_slice(3, 4, &c.phi_q);
        let sv = jac.singular_values();
        let s = sv.iter().fold(f64::INFINITY, |a, &b| a.min(b));
        assert!(
            s > 0.02,
            "theta = {}: smallest singular value of Phi_q {s} (q = {q:?})",
            q[0]
        );
        // the Jacobian of the spatial closure couples all three ground directions
        for i in 0..3 {
            assert!(
                c.phi_q[i * 4..i * 4 + 4].iter().any(|v| v.abs() > 1e-3),
                "row {i} vanishes at {q:?}"
            );
        }
        sigma_min = sigma_min.min(s);
        psi_lo = psi_lo.min(q[3]);
        psi_hi = psi_hi.max(q[3]);
    }
    eprintln!(
        "spatial_loop: smallest singular value of Phi_q {sigma_min:.4}, rocker in [{psi_lo:.4}, {psi_hi:.4}] rad"
    );
    // the range stated in spatial_loop.toml and docs/loops.md
    assert!(
        (psi_lo + 0.166).abs() < 2e-3 && (psi_hi - 0.749).abs() < 2e-3,
        "rocker range [{psi_lo}, {psi_hi}]"
    );
}

// ---- the ball pendulum's multiplier is the rod tension -------------------------------------

#[test]
fn ball_pendulum_multiplier_is_the_rod_tension_along_a_planar_swing() {
    let model = generated::by_name("ball_pendulum").unwrap();
    let (m, l, g) = (2.0, 0.5, 9.81);
    let sys = ConstrainedSystem::new(model.as_ref());
    let mut red = Reducer::new(&sys, ReducerOptions::default()).unwrap();
    red.pin_independent(&[3, 4, 5]).unwrap(); // yaw, pitch, roll independent: the translations follow
    let mut ode = ReducedOde::new(sys, red);
    // swing in the x-z plane: pitch 1.2 rad from hanging, at rest; translations assembled
    let mut y = vec![0.0, 0.0, -0.5, 0.0, 1.2, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    ode.assemble(0.0, &mut y).unwrap();
    let expected_com = [-l * 1.2f64.sin(), 0.0, -l * 1.2f64.cos()];
    for k in 0..3 {
        assert!(
            (y[k] - expected_com[k]).abs() < 1e-12,
            "assembled centre of mass {:?}, expected {expected_com:?}",
            &y[..3]
        );
    }
    let solver = Dopri5::new(StepControl {
        max_steps: 1_000_000,
        ..StepControl::with_tolerances(1e-11, 1e-11)
    });
    let mut ws = solver.workspace(y.len());
    let params = model.info().default_parameters();
    let at = TimeInputs {
        t: 0.0,
        driven: &[],
        params: &params,
    };
    let mut worst: f64 = 0.0;
    let mut seen_bottom = false;
    for k in 1..=60 {
        solver
            .integrate(
                &mut ode,
                (k - 1) as f64 * 0.05,
                k as f64 * 0.05,
                &mut y,
                &mut ws,
            )
            .unwrap();
        let (q, qd) = (&y[..6], &y[6..]);
        let r = ode
            .formulation
            .accelerations(&ode.sys, &at.at(q, qd))
            .unwrap();
        let (theta, rate) = (q[4], qd[4]);
        seen_bottom |= theta.abs() < 0.1;
        // n: unit vector from the pivot (origin) to the centre of mass
        let n = [q[0] / l, q[1] / l, q[2] / l];
        let tension = r.lambda[0] * n[0] + r.lambda[1] * n[1] + r.lambda[2] * n[2];
        let closed = m * (g * theta.cos() + l * rate * rate);
        let e = (tension - closed).abs();
        assert!(
            e < 1e-9 * m * g,
            "t = {}: pitch {theta}, rate {rate}: tension lambda.n = {tension}, closed form {closed}",
            k as f64 * 0.05
        );
        assert!(
            r.lambda[1].abs() < 1e-12,
            "out-of-plane multiplier {}",
            r.lambda[1]
        );
        assert!(
            q[1].abs() < 1e-12 && q[3].abs() < 1e-12 && q[5].abs() < 1e-12,
            "left the plane: {q:?}"
        );
        worst = worst.max(e);
    }
    assert!(seen_bottom, "the swing did not pass the bottom");
    eprintln!("ball_pendulum: worst tension error {worst:e} N");
}

// ---- integration: constraint residual and energy over 10 s ---------------------------------

struct Run {
    max_residual: f64,
    max_velocity_residual: f64,
    drift: f64,
    repartitions: usize,
    crank_travel: f64,
}

/// Integrates `[q0; qd0]` (assembled first with `pins` independent, then from `partition` if
/// given, with no pins) with ReducedOde and DOPRI5 at
/// rtol = atol = 1e-12, checking every 0.1 s. Energy drift relative to max(|E0|, K0).
fn run(
    name: &str,
    q0: &[f64],
    qd0: &[f64],
    pins: &[usize],
    partition: Option<&[usize]>,
    seconds: f64,
) -> Run {
    let model = generated::by_name(name).unwrap();
    let numeric = NumericModel::new(spec(name));
    let params = model.info().default_parameters();
    let n = q0.len();
    let sys = ConstrainedSystem::new(model.as_ref());
    let mut red = Reducer::new(&sys, ReducerOptions::default()).unwrap();
    red.pin_independent(pins).unwrap();
    let mut ode = ReducedOde::new(sys, red);
    let mut y: Vec<f64> = q0.iter().chain(qd0).copied().collect();
    ode.assemble(0.0, &mut y).unwrap();
    if let Some(p) = partition {
        // from here on the reducer chooses freely, starting from the imposed partition
        ode.formulation.pin_independent(&[]).unwrap();
        ode.formulation.set_partition(p).unwrap();
    }
    let energy = |y: &[f64]| {
        numeric.energy(&Inputs {
            q: &y[..n],
            qd: &y[n..],
            driven: &[],
            t: 0.0,
            params: &params,
        })
    };
    let e0 = energy(&y);
    let scale = e0.total().abs().max(e0.kinetic);
    let solver = Dopri5::new(StepControl {
        max_steps: 1_000_000,
        ..StepControl::with_tolerances(1e-12, 1e-12)
    });
    let mut ws = solver.workspace(y.len());
    let mut out = Run {
        max_residual: 0.0,
        max_velocity_residual: 0.0,
        drift: 0.0,
        repartitions: 0,
        crank_travel: 0.0,
    };
    let steps = (seconds / 0.1).round() as usize;
    for k in 1..=steps {
        let (t0, t1) = ((k - 1) as f64 * 0.1, k as f64 * 0.1);
        solver
            .integrate(&mut ode, t0, t1, &mut y, &mut ws)
            .unwrap_or_else(|e| panic!("{name} at t in [{t0}, {t1}]: {e}"));
        let c = eval(model.as_ref(), &y[..n], &y[n..]);
        let m = c.phi.len();
        let velocity: Vec<f64> = (0..m)
            .map(|i| (0..n).map(|j| c.phi_q[i * n + j] * y[n + j]).sum::<f64>() + c.phi_t[i])
            .collect();
        out.max_residual = out.max_residual.max(amax(&c.phi));
        out.max_velocity_residual = out.max_velocity_residual.max(amax(&velocity));
        out.drift = out
            .drift
            .max((energy(&y).total() - e0.total()).abs() / scale);
    }
    out.repartitions = ode.formulation.stats().repartitions;
    out.crank_travel = (y[0] - q0[0]).abs();
    out
}

#[test]
fn loop_models_stay_assembled_and_conserve_energy_over_10_s() {
    type Case = (&'static str, Vec<f64>, Vec<f64>, Vec<usize>);
    let cases: [Case; 4] = [
        (
            "four_bar",
            nominal("four_bar"),
            vec![12.0, 0.0, 0.0],
            vec![0],
        ),
        (
            "slider_crank",
            nominal("slider_crank"),
            vec![30.0, 0.0, 0.0],
            vec![0],
        ),
        (
            "spatial_loop",
            nominal("spatial_loop"),
            vec![30.0, 0.0, 0.0, 0.0],
            vec![0],
        ),
        // a spherical swing with spin: tilted by pitch 0.6 and roll 0.4, all three rates
        (
            "ball_pendulum",
            vec![0.0, 0.0, -0.5, 0.3, 0.6, 0.4],
            vec![0.0, 0.0, 0.0, 2.0, -1.0, 1.5],
            vec![3, 4, 5],
        ),
    ];
    for (name, q0, qd0, pins) in cases {
        let r = run(name, &q0, &qd0, &pins, None, 10.0);
        eprintln!(
            "{name}: 10 s, max |Phi| {:.2e}, max |Phi'| {:.2e}, energy drift {:.2e}, re-partitions {}, travel of q[0] {:.1}",
            r.max_residual, r.max_velocity_residual, r.drift, r.repartitions, r.crank_travel
        );
        assert!(
            r.max_residual < 1e-10,
            "{name}: constraint residual {:e}",
            r.max_residual
        );
        assert!(
            r.max_velocity_residual < 1e-10,
            "{name}: velocity constraint residual {:e}",
            r.max_velocity_residual
        );
        assert!(
            r.drift < 1e-8,
            "{name}: relative energy drift {:e}",
            r.drift
        );
    }
}

#[test]
fn four_bar_repartitions_when_the_rocker_angle_stops_being_a_valid_coordinate() {
    // psi (the rocker angle) imposed independent: at the rocker's dead points (crank and coupler
    // aligned) d psi / d theta = 0 and Phi_u over (theta, phi) becomes singular. At 25 rad/s the
    // crank turns fully, passing two dead points per revolution.
    let r = run(
        "four_bar",
        &nominal("four_bar"),
        &[25.0, 0.0, 0.0],
        &[0],
        Some(&[2]),
        2.0,
    );
    eprintln!(
        "four_bar from psi independent: 2 s, re-partitions {}, crank travel {:.1} rad, max |Phi| {:.2e}, drift {:.2e}",
        r.repartitions, r.crank_travel, r.max_residual, r.drift
    );
    assert!(
        r.crank_travel > 4.0 * PI,
        "crank turned only {} rad",
        r.crank_travel
    );
    assert!(r.repartitions >= 1, "re-partitions: {}", r.repartitions);
    assert!(
        r.max_residual < 1e-10,
        "constraint residual {:e}",
        r.max_residual
    );
    assert!(r.drift < 1e-8, "relative energy drift {:e}", r.drift);
}

// ---- coordinate partitioning against the augmented formulation -----------------------------

#[test]
fn partitioning_and_augmented_agree_at_random_assembled_states() {
    let mut rng = Rng(0xD1B5_4A32_D192_ED03);
    for name in LOOP_MODELS {
        let model = generated::by_name(name).unwrap();
        let n = model.info().nq();
        let params = model.info().default_parameters();
        let at = TimeInputs {
            t: 0.0,
            driven: &[],
            params: &params,
        };
        for trial in 0..6 {
            let (mut red, mut q) = if name == "ball_pendulum" {
                let sys = ConstrainedSystem::new(model.as_ref());
                let mut red = Reducer::new(&sys, ReducerOptions::default()).unwrap();
                red.pin_independent(&[3, 4, 5]).unwrap();
                let mut q = nominal(name);
                for v in &mut q[3..] {
                    *v = rng.uniform(-1.0, 1.0);
                }
                red.assemble_positions(&sys, &mut q, &at).unwrap();
                (red, q)
            } else {
                assemble_at_crank(name, model.as_ref(), rng.uniform(0.0, 2.0 * PI))
            };
            let sys = ConstrainedSystem::new(model.as_ref());
            let mut qd: Vec<f64> = (0..n).map(|_| rng.uniform(-3.0, 3.0)).collect();
            red.assemble(&sys, &mut q, &mut qd, &at).unwrap();
            let x = at.at(&q, &qd);
            let r = red.accelerations(&sys, &x).unwrap();
            let mut aug = Augmented::new(&sys, AugmentedOptions::default()).unwrap();
            let (qdd, lambda) = aug.accelerations(&sys, &x).unwrap();
            let ctx = format!("{name} trial {trial} at q = {q:?}, qd = {qd:?}");
            let s_qdd = 1.0 + amax(qdd.as_slice());
            let s_lambda = 1.0 + amax(lambda.as_slice());
            for j in 0..n {
                assert!(
                    (r.qdd[j] - qdd[j]).abs() <= 1e-9 * s_qdd,
                    "{ctx}: qdd[{j}] reduced {} augmented {}",
                    r.qdd[j],
                    qdd[j]
                );
            }
            for i in 0..lambda.len() {
                assert!(
                    (r.lambda[i] - lambda[i]).abs() <= 1e-9 * s_lambda,
                    "{ctx}: lambda[{i}] reduced {} augmented {}",
                    r.lambda[i],
                    lambda[i]
                );
            }
        }
    }
}
