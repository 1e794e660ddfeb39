//! The articulated-body algorithm against the dense route it replaces (M q'' = forces - bias
//! solved by Cholesky), at random states, in f64 and through the symbolic graph; and against
//! closed forms (a pendulum, a free body's Euler equations).
use codegen::formalism::{JointValues, Mechanism, articulated, dynamics, forces, kinematics};
use codegen::{InterpretedModel, NumericModel};
use model_api::{Dynamics, Inputs, dense};
use model_spec::{DynamicsForm, Model, test_models::dense_chain};
use std::path::Path;

mod common;
use common::Rng;

/// The agreement asked of the two routes, relative to the largest |q''|. Both are exact up to
/// rounding, which the solve multiplies by cond(M) (at these states: below 3e-13 on the library
/// models, about 1e-12 on the 24-coordinate chain).
const RELATIVE: f64 = 3e-12;

/// The backward error asked of the articulated q'': |M q'' - (forces - bias)| relative to
/// |M| |q''| + |forces - bias| (max norms), which conditioning does not enter.
const BACKWARD: f64 = 1e-14;

fn library(name: &str) -> Model {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../model-spec/models/{name}.toml"));
    model_spec::load(&path).expect("library model loads")
}

fn chain(bodies: usize) -> Model {
    let text = dense_chain(bodies, DynamicsForm::Dense);
    model_spec::parse(&text, "chain.toml", Path::new(".")).expect("chain parses")
}

/// The models of the agreement checks: from the pendulum to the 19-coordinate bogie tree,
/// with prismatic, oblique, driven and offset-rotated joints and every force element.
fn models() -> Vec<Model> {
    let mut out: Vec<Model> = [
        "double_pendulum",
        "spatial_chain",
        "bogie_tree",
        "free_body",
    ]
    .into_iter()
    .map(library)
    .collect();
    out.push(chain(4));
    out.push(chain(8));
    out
}

/// A random state by slot: q in [-1, 1) rad or m, q' in [-3, 3), driven q'' in [-1, 1), free
/// q'' zero. |q| < 1 keeps the middle rotation of a z-y-x joint away from pi / 2, where the
/// outer two align and cond(M) (so the dense route's error) grows without bound.
fn random_slots(mech: &Mechanism<f64>, rng: &mut Rng) -> [Vec<f64>; 3] {
    let n = mech.nq + mech.nd;
    let q = rng.vec(n, 1.0);
    let qd = rng.vec(n, 3.0);
    let mut qdd = rng.vec(n, 1.0);
    qdd[..mech.nq].fill(0.0);
    [q, qd, qdd]
}

/// M and forces - bias at a state.
fn dense_terms(mech: &Mechanism<f64>, model: &Model, x: JointValues<f64>) -> (Vec<f64>, Vec<f64>) {
    let bias = dynamics::inverse_dynamics(mech, x);
    let mut rhs = forces::generalized_forces(model, mech, x);
    for (r, b) in rhs.iter_mut().zip(&bias) {
        *r -= b;
    }
    (dynamics::mass_matrix(mech, x.q), rhs)
}

fn cholesky_solve(mut m: Vec<f64>, mut rhs: Vec<f64>) -> Vec<f64> {
    let n = rhs.len();
    dense::cholesky(&mut m, n).expect("M positive definite");
    dense::cholesky_solve(&m, n, &mut rhs);
    rhs
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |s, x| s.max(x.abs()))
}

/// |M qdd - rhs| / (|M| |qdd| + |rhs|), max norms (|M| the largest row sum).
fn backward_error(m: &[f64], qdd: &[f64], rhs: &[f64]) -> f64 {
    let n = qdd.len();
    let rows = (0..n).map(|i| &m[i * n..(i + 1) * n]);
    let residual: Vec<f64> = rows
        .clone()
        .zip(rhs)
        .map(|(row, r)| row.iter().zip(qdd).map(|(a, b)| a * b).sum::<f64>() - r)
        .collect();
    let norm_m = rows.map(max_abs_sum).fold(0.0, f64::max);
    max_abs(&residual) / (norm_m * max_abs(qdd) + max_abs(rhs))
}

fn max_abs_sum(row: &[f64]) -> f64 {
    row.iter().map(|v| v.abs()).sum()
}

/// max |a - b| / max |b| (b the reference; at least 1, for a b of zeros).
fn relative_error(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    let scale = max_abs(b).max(1.0);
    a.iter()
        .zip(b)
        .fold(0.0f64, |e, (x, y)| e.max((x - y).abs()))
        / scale
}

#[test]
fn articulated_body_matches_the_dense_solve_in_f64() {
    let mut rng = Rng(7);
    for model in models() {
        let params = model.parameter_values(None);
        let runtime: Vec<usize> = (0..params.len())
            .filter(|&i| model.parameters[i].runtime)
            .collect();
        let mech = Mechanism::<f64>::new(&model, |k| params[runtime[k]]);
        for _ in 0..5 {
            let [q, qd, qdd] = random_slots(&mech, &mut rng);
            let x = JointValues {
                q: &q,
                qd: &qd,
                qdd: &qdd,
            };
            let tau = forces::generalized_forces(&model, &mech, x);
            let aba = articulated::forward_dynamics(&mech, x, &tau);
            let (m, rhs) = dense_terms(&mech, &model, x);
            let backward = backward_error(&m, &aba, &rhs);
            assert!(
                backward < BACKWARD,
                "{}: backward error {backward:e}",
                model.name
            );
            let e = relative_error(&aba, &cholesky_solve(m, rhs));
            assert!(
                e < RELATIVE,
                "{}: relative error {e:e} at q = {q:?}",
                model.name
            );
        }
    }
}

/// A state of the model's `Inputs` as [`random_slots`] (driven: value, rate, acceleration).
fn random_inputs(
    info: &model_api::ModelInfo,
    rng: &mut Rng,
) -> (Vec<f64>, Vec<f64>, Vec<[f64; 3]>) {
    let n = info.nq();
    let driven = info
        .driven
        .iter()
        .map(|_| [rng.next(), 3.0 * rng.next(), rng.next()])
        .collect();
    (rng.vec(n, 1.0), rng.vec(n, 3.0), driven)
}

/// An engine's name, then the engine in the recursive form and in the dense one.
type EnginePair = (&'static str, Box<dyn Dynamics>, Box<dyn Dynamics>);

/// Through the trait: the numeric engine and the graph interpreter with `dynamics =
/// "recursive"` against the same engine's dense route.
#[test]
fn recursive_engines_match_their_dense_route() {
    let mut rng = Rng(11);
    for mut dense_model in models() {
        dense_model.dynamics = DynamicsForm::Dense;
        let mut recursive_model = dense_model.clone();
        recursive_model.dynamics = DynamicsForm::Recursive;
        let pairs: [EnginePair; 2] = [
            (
                "numeric",
                Box::new(NumericModel::new(recursive_model.clone())),
                Box::new(NumericModel::new(dense_model.clone())),
            ),
            (
                "interpreted",
                Box::new(InterpretedModel::new(&recursive_model)),
                Box::new(InterpretedModel::new(&dense_model)),
            ),
        ];
        for (engine, recursive, dense) in &pairs {
            let info = dense.info();
            let params = info.default_parameters();
            for _ in 0..3 {
                let (q, qd, driven) = random_inputs(info, &mut rng);
                let x = Inputs {
                    q: &q,
                    qd: &qd,
                    driven: &driven,
                    t: 0.3,
                    params: &params,
                };
                let (mut a, mut b) = (vec![f64::NAN; q.len()], vec![f64::NAN; q.len()]);
                recursive.forward_dynamics(&x, &mut a);
                dense.forward_dynamics(&x, &mut b);
                let e = relative_error(&a, &b);
                assert!(e < RELATIVE, "{} {engine}: relative error {e:e}", info.name);
            }
        }
    }
}

fn parse(text: &str) -> Model {
    model_spec::parse(text, "analytic.toml", Path::new(".")).expect("test spec parses")
}

/// A point mass on a massless rod of length l about y: q'' = -(g / l) sin q, at any q and q'.
#[test]
fn pendulum_obeys_its_closed_form() {
    let model = parse(
        "[model]\ndynamics = \"recursive\"\n[[body]]\nname = \"bob\"\nparent = \"ground\"\n\
         mass = 2.0\ncom = [0, 0, -0.8]\njoint = { motions = [{ rotate = \"y\", coordinate = \"q\" }] }\n",
    );
    let engine = NumericModel::new(model);
    for (q, qd) in [(0.3, 0.0), (-1.2, 2.5), (2.9, -4.0)] {
        let mut qdd = [f64::NAN];
        let x = Inputs {
            q: &[q],
            qd: &[qd],
            driven: &[],
            t: 0.0,
            params: &[],
        };
        engine.forward_dynamics(&x, &mut qdd);
        let expected = -9.81 / 0.8 * f64::sin(q);
        assert!(
            (qdd[0] - expected).abs() < 1e-13 * expected.abs().max(1.0),
            "{} vs {expected}",
            qdd[0]
        );
    }
}

/// A free body (library `free_body`: com at the origin, full inertia tensor, 3 translations
/// then yaw, pitch, roll): its centre falls at g, and its body-frame angular acceleration obeys
/// Euler's equations I w' + w x I w = 0, read back through the forward kinematics.
#[test]
fn free_body_obeys_newton_and_euler() {
    let model = library("free_body");
    let mech = Mechanism::<f64>::new(&model, |_| 0.0);
    let inertia = mech.frames[mech.body_frame[0]]
        .mass
        .expect("a body")
        .inertia;
    let mut rng = Rng(3);
    for _ in 0..5 {
        let [q, qd, _] = random_slots(&mech, &mut rng);
        let zero = vec![0.0; 6];
        let x = JointValues {
            q: &q,
            qd: &qd,
            qdd: &zero,
        };
        let tau = vec![0.0; 6];
        let qdd = articulated::forward_dynamics(&mech, x, &tau);
        for (k, g) in [0.0, 0.0, -9.81].iter().enumerate() {
            assert!((qdd[k] - g).abs() < 1e-12, "translation {k}: {}", qdd[k]);
        }
        let moved = JointValues {
            q: &q,
            qd: &qd,
            qdd: &qdd,
        };
        let body = kinematics::world_frames(&mech, moved)[mech.body_frame[0]];
        let w = body.rotation.tr_mul_vec(body.angular_velocity);
        let dw = body.rotation.tr_mul_vec(body.angular_acceleration);
        let residual = inertia.mul_vec(dw).add(w.cross(inertia.mul_vec(w)));
        let scale = max_abs(&inertia.mul_vec(dw).0).max(1.0);
        for r in residual.0 {
            assert!(
                r.abs() < 1e-12 * scale,
                "Euler residual {r:e} (scale {scale})"
            );
        }
    }
}
