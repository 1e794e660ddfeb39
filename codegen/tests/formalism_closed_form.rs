//! The formalism against closed-form equations, on hand-built models (independent of the
//! spec parser): the numeric engine and the graph interpreter must both match.
use codegen::{InterpretedModel, NumericModel};
use model_api::{Dynamics, Inputs};
use model_spec::*;

fn n(x: f64) -> Expr {
    Expr::Num(x)
}

fn link(name: &str, parent: Option<usize>, at: f64, coord: usize, m: f64, l: f64, ixx: f64, izz: f64) -> Body {
    Body {
        name: name.into(),
        parent,
        mass: n(m),
        com: [n(0.0), n(0.0), n(-l / 2.0)],
        inertia: Inertia { ixx: n(ixx), iyy: n(m * l * l / 12.0), izz: n(izz), ixy: n(0.0), ixz: n(0.0), iyz: n(0.0) },
        joint: Joint {
            offset: Placement { position: [n(0.0), n(0.0), n(at)], rotations: vec![] },
            motions: vec![Motion { kind: MotionKind::Rotation, axis: Axis::Y, coordinate: coord }],
        },
    }
}

fn double_pendulum() -> Model {
    Model {
        name: "dp".into(),
        gravity: [n(0.0), n(0.0), n(-9.81)],
        parameters: vec![],
        coordinates: vec![
            Coordinate { name: "q1".into(), driven: false, body: 0 },
            Coordinate { name: "q2".into(), driven: false, body: 1 },
        ],
        bodies: vec![link("link1", None, 0.0, 0, 2.0, 1.0, 0.2, 0.01), link("link2", Some(0), -1.0, 1, 1.5, 0.7, 0.1, 0.005)],
        sensors: vec![],
        forces: vec![],
        constraints: vec![],
    }
}

/// Closed form (relative angles, links along -z at rest, rotation about +y).
fn closed_form(q: [f64; 2], qd: [f64; 2]) -> ([f64; 4], [f64; 2]) {
    let (m1, m2, l1, l2, g) = (2.0, 1.5, 1.0, 0.7, 9.81);
    let (i1, i2, lc1, lc2) = (m1 * l1 * l1 / 12.0, m2 * l2 * l2 / 12.0, l1 / 2.0, l2 / 2.0);
    let c2 = q[1].cos();
    let m11 = i1 + m1 * lc1 * lc1 + i2 + m2 * (l1 * l1 + lc2 * lc2 + 2.0 * l1 * lc2 * c2);
    let m12 = i2 + m2 * (lc2 * lc2 + l1 * lc2 * c2);
    let m22 = i2 + m2 * lc2 * lc2;
    let h = m2 * l1 * lc2 * q[1].sin();
    let (s1, s12) = (q[0].sin(), (q[0] + q[1]).sin());
    let g1 = m1 * g * lc1 * s1 + m2 * g * (l1 * s1 + lc2 * s12);
    let g2 = m2 * g * lc2 * s12;
    let b1 = -h * (2.0 * qd[0] * qd[1] + qd[1] * qd[1]) + g1;
    let b2 = h * qd[0] * qd[0] + g2;
    ([m11, m12, m12, m22], [b1, b2])
}

fn lcg(seed: &mut u64) -> f64 {
    *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    ((*seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
}

fn assert_close(a: &[f64], b: &[f64], rel: f64, what: &str) {
    let scale = b.iter().fold(1.0f64, |s, x| s.max(x.abs()));
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        assert!((x - y).abs() <= rel * scale, "{what}[{i}]: {x} vs {y}");
    }
}

#[test]
fn double_pendulum_matches_closed_form_in_both_engines() {
    let model = double_pendulum();
    let engines: Vec<Box<dyn Dynamics>> = vec![Box::new(NumericModel::new(model.clone())), Box::new(InterpretedModel::new(&model))];
    let mut seed = 7;
    for _ in 0..20 {
        let q = [3.0 * lcg(&mut seed), 3.0 * lcg(&mut seed)];
        let qd = [2.0 * lcg(&mut seed), 2.0 * lcg(&mut seed)];
        let (m_ref, b_ref) = closed_form(q, qd);
        for e in &engines {
            let x = Inputs { q: &q, qd: &qd, driven: &[], t: 0.0, params: &[] };
            let (mut m, mut b) = ([0.0; 4], [0.0; 2]);
            e.mass_matrix(&x, &mut m);
            e.bias(&x, &mut b);
            assert_close(&m, &m_ref, 1e-12, "M");
            assert_close(&b, &b_ref, 1e-12, "bias");
        }
    }
}
