//! Loop-closure constraints of every kind (rod, ball, cut in all six components) against
//! finite differences, in the numeric engine and the graph interpreter, with a driven
//! coordinate so that the explicit time dependence (Phi_t, Phi_tt) is exercised.
use codegen::{InterpretedModel, NumericModel};
use model_api::{ConstraintEval, Dynamics, Inputs};

const SPEC: &str = r#"
[model]
name = "constraint_zoo"
[[body]]
name = "arm"
parent = "ground"
mass = 1.0
inertia = { ixx = 0.1, iyy = 0.1, izz = 0.1 }
joint = { position = [0.1, 0.2, 0.0], motions = [{ rotate = "z", coordinate = "drive", driven = true }, { rotate = "y", coordinate = "a1" }] }
[[body]]
name = "forearm"
parent = "arm"
mass = 1.0
inertia = { ixx = 0.1, iyy = 0.1, izz = 0.1 }
joint = { position = [0.5, 0.0, 0.1], rotation = [{ axis = "x", angle = 0.3 }], motions = [{ rotate = [0.6, 0.0, 0.8], coordinate = "a2" }, { translate = "x", coordinate = "s" }, { rotate = "z", coordinate = "a3" }] }
[[body]]
name = "free"
parent = "ground"
mass = 1.0
inertia = { ixx = 0.1, iyy = 0.1, izz = 0.1 }
joint = { motions = [{ translate = "x", coordinate = "x" }, { translate = "y", coordinate = "y" }, { translate = "z", coordinate = "z" }, { rotate = "z", coordinate = "yaw" }, { rotate = "y", coordinate = "pitch" }, { rotate = "x", coordinate = "roll" }] }
[[constraint]]
name = "rod"
type = "rod"
a = { body = "forearm", position = [0.2, 0.1, 0.0] }
b = { body = "free", position = [0.0, 0.1, -0.2] }
length = 0.7
[[constraint]]
name = "ball"
type = "ball"
a = { body = "arm", position = [0.3, 0.0, 0.1] }
b = { body = "free", position = [0.1, 0.0, 0.0] }
[[constraint]]
name = "cut"
type = "cut"
a = { body = "forearm", position = [0.1, 0.0, 0.2], rotation = [{ axis = "y", angle = 0.4 }] }
b = { body = "free", position = [0.0, 0.2, 0.0], rotation = [{ axis = "z", angle = -0.2 }] }
components = ["x", "y", "z", "rx", "ry", "rz"]
"#;

mod common;
use common::Rng;

fn eval(model: &dyn Dynamics, q: &[f64], qd: &[f64], driven: [f64; 3]) -> ConstraintEval {
    let mut out = ConstraintEval::new(model.constraint_count(), q.len());
    model.constraints(
        &Inputs {
            q,
            qd,
            driven: &[driven],
            t: 0.0,
            params: &[],
        },
        &mut out,
    );
    out
}

#[test]
fn constraint_derivatives_match_finite_differences() {
    let spec = model_spec::parse(SPEC, "zoo.toml", std::path::Path::new(".")).expect("valid spec");
    let engines: Vec<Box<dyn Dynamics>> = vec![
        Box::new(NumericModel::new(spec.clone())),
        Box::new(InterpretedModel::new(&spec)),
    ];
    let (m, n) = (1 + 3 + 6, 10);
    let mut rng = Rng(3);
    for _ in 0..20 {
        let q: Vec<f64> = (0..n).map(|_| rng.next()).collect();
        let qd: Vec<f64> = (0..n).map(|_| 2.0 * rng.next()).collect();
        let drive = [rng.next(), 2.0 * rng.next(), 3.0 * rng.next()];
        let reference = eval(engines[0].as_ref(), &q, &qd, drive);
        for e in &engines {
            assert_eq!(e.constraint_count(), m);
            let c = eval(e.as_ref(), &q, &qd, drive);
            for (a, b) in c
                .phi
                .iter()
                .chain(&c.phi_q)
                .chain(&c.phi_t)
                .chain(&c.gamma)
                .zip(
                    reference
                        .phi
                        .iter()
                        .chain(&reference.phi_q)
                        .chain(&reference.phi_t)
                        .chain(&reference.gamma),
                )
            {
                assert!(
                    (a - b).abs() < 1e-12 * (1.0 + b.abs()),
                    "engines differ: {a} vs {b}"
                );
            }
            let h = 1e-6;
            // Phi_q: central differences in each free coordinate
            for j in 0..n {
                let shifted = |d: f64| {
                    let mut qs = q.clone();
                    qs[j] += d;
                    eval(e.as_ref(), &qs, &qd, drive).phi
                };
                let (p, mm) = (shifted(h), shifted(-h));
                for i in 0..m {
                    let fd = (p[i] - mm[i]) / (2.0 * h);
                    let an = c.phi_q[i * n + j];
                    assert!(
                        (an - fd).abs() < 1e-7 * (1.0 + fd.abs()),
                        "Phi_q[{i}][{j}]: {an} vs FD {fd}"
                    );
                }
            }
            // Phi_t and gamma: along the motion q(t) = q + t q' (q'' = 0), drive(t) quadratic in t
            let along = |t: f64| {
                let qs: Vec<f64> = q.iter().zip(&qd).map(|(q, v)| q + t * v).collect();
                let d = [
                    drive[0] + drive[1] * t + 0.5 * drive[2] * t * t,
                    drive[1] + drive[2] * t,
                    drive[2],
                ];
                eval(e.as_ref(), &qs, &qd, d).phi
            };
            // first derivative with h = 1e-5 (truncation h^2 Phi'''/6), second with h = 1e-4
            let (p1, m1) = (along(1e-5), along(-1e-5));
            let (p, z, mm) = (along(1e-4), along(0.0), along(-1e-4));
            for i in 0..m {
                let rate_fd = (p1[i] - m1[i]) / 2e-5;
                let rate = (0..n).map(|j| c.phi_q[i * n + j] * qd[j]).sum::<f64>() + c.phi_t[i];
                assert!(
                    (rate - rate_fd).abs() < 1e-7 * (1.0 + rate_fd.abs()),
                    "Phi' [{i}]: {rate} vs FD {rate_fd}"
                );
                let acc_fd = (p[i] - 2.0 * z[i] + mm[i]) / 1e-8;
                assert!(
                    (-c.gamma[i] - acc_fd).abs() < 1e-5 * (1.0 + acc_fd.abs()),
                    "gamma[{i}]: {} vs FD {}",
                    -c.gamma[i],
                    acc_fd
                );
            }
        }
    }
}
