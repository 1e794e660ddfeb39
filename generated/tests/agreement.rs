//! The generated code against the numeric engine and the graph interpreter, on every
//! compiled-in model; sensor Jacobians against finite differences; determinism.
use codegen::{InterpretedModel, NumericModel};
use model_api::{Dynamics, Inputs, SensorKinematics};

struct Rng(u64);
impl Rng {
    /// Uniform in [-1, 1).
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }
}

/// A random state: coordinates within +-1.2 (rad or m), rates within +-2, driven inputs and
/// runtime parameters (within 20% of their defaults) random too.
#[derive(Clone)]
struct State {
    q: Vec<f64>,
    qd: Vec<f64>,
    driven: Vec<[f64; 3]>,
    params: Vec<f64>,
}

impl State {
    fn random(model: &dyn Dynamics, rng: &mut Rng) -> State {
        let info = model.info();
        let nq = info.nq();
        State {
            q: (0..nq).map(|_| 1.2 * rng.next()).collect(),
            qd: (0..nq).map(|_| 2.0 * rng.next()).collect(),
            driven: info
                .driven
                .iter()
                .map(|_| [rng.next(), rng.next(), rng.next()])
                .collect(),
            params: info
                .parameters
                .iter()
                .map(|p| p.1 * (1.0 + 0.2 * rng.next()))
                .collect(),
        }
    }
    fn inputs(&self) -> Inputs<'_> {
        Inputs {
            q: &self.q,
            qd: &self.qd,
            driven: &self.driven,
            t: 0.3,
            params: &self.params,
        }
    }
}

/// Everything a model computes at a state, flattened.
fn outputs(model: &dyn Dynamics, x: &Inputs) -> Vec<(&'static str, Vec<f64>)> {
    let info = model.info();
    let nq = info.nq();
    let (mut m, mut b, mut f) = (vec![0.0; nq * nq], vec![0.0; nq], vec![0.0; nq]);
    let (mut m2, mut b2) = (vec![0.0; nq * nq], vec![0.0; nq]);
    model.mass_matrix(x, &mut m);
    model.bias(x, &mut b);
    model.mass_matrix_and_bias(x, &mut m2, &mut b2);
    model.forces(x, &mut f);
    let mut qdd = vec![0.0; nq];
    model.forward_dynamics(x, &mut qdd);
    let mut s = vec![SensorKinematics::new(nq); info.sensors.len()];
    model.sensors(x, &mut s);
    let sensors = s.iter().flat_map(|k| {
        k.position
            .iter()
            .chain(&k.rotation)
            .chain(&k.velocity)
            .chain(&k.angular_velocity)
            .chain(&k.acceleration_bias)
            .chain(&k.jacobian)
            .copied()
            .collect::<Vec<_>>()
    });
    let mut c = model_api::ConstraintEval::new(model.constraint_count(), nq);
    model.constraints(x, &mut c);
    let constraints = c
        .phi
        .iter()
        .chain(&c.phi_q)
        .chain(&c.phi_t)
        .chain(&c.gamma)
        .copied()
        .collect();
    vec![
        ("M", m),
        ("bias", b),
        ("M (with bias)", m2),
        ("bias (with M)", b2),
        ("forces", f),
        ("forward_dynamics", qdd),
        ("sensors", sensors.collect()),
        ("constraints", constraints),
    ]
}

fn assert_close(a: &[f64], b: &[f64], rel: f64, what: &str) {
    let scale = b.iter().fold(1e-300f64, |s, x| s.max(x.abs()));
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        assert!(
            (x - y).abs() <= rel * scale,
            "{what}[{i}]: {x} vs {y} (scale {scale:e})"
        );
    }
}

fn engines(name: &str) -> (Box<dyn Dynamics>, NumericModel, InterpretedModel) {
    let spec = model_spec::load(generated::spec_path(name).unwrap().as_ref())
        .expect("compiled-in spec loads");
    (
        generated::by_name(name).unwrap(),
        NumericModel::new(spec.clone()),
        InterpretedModel::new(&spec),
    )
}

#[test]
fn every_model_is_compiled_in() {
    let names = generated::names();
    for expected in [
        "double_pendulum",
        "free_body",
        "spatial_chain",
        "bogie_tree",
    ] {
        assert!(
            names.contains(&expected),
            "{expected} missing from {names:?}"
        );
    }
}

/// `[model] build = false` leaves a model out of the crate and lists it in `LEFT_OUT`; every
/// other model file is compiled in. (Unless the build asked for more with TRAM_MODELS.)
#[test]
fn models_with_build_false_are_left_out_and_the_others_compiled_in() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../model-spec/models");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    let left_out: Vec<&str> = generated::LEFT_OUT.iter().map(|m| m.0).collect();
    assert!(left_out.contains(&"left_out"), "{left_out:?}");
    assert!(!generated::names().contains(&"left_out"));
    if option_env!("TRAM_MODELS").is_some_and(|s| !s.trim().is_empty()) {
        return;
    }
    for file in files {
        let m = model_spec::load(&file).unwrap();
        let compiled = generated::names().contains(&m.name.as_str());
        assert_eq!(compiled, m.build, "{}", file.display());
        assert_eq!(
            left_out.contains(&m.name.as_str()),
            !m.build,
            "{}",
            file.display()
        );
    }
}

/// Models left out of the build are not generated, but their spec must still mean the same to
/// the two engines that read it: numeric against interpreted.
#[test]
fn numeric_and_interpreted_agree_on_the_models_left_out() {
    for &(name, spec) in generated::LEFT_OUT {
        let spec = model_spec::load(spec.as_ref()).expect("left-out spec loads");
        let numeric = NumericModel::new(spec.clone());
        let interpreted = InterpretedModel::new(&spec);
        let mut rng = Rng(7);
        for _ in 0..20 {
            let s = State::random(&numeric, &mut rng);
            let x = s.inputs();
            let reference = outputs(&numeric, &x);
            for ((what, a), (_, b)) in outputs(&interpreted, &x).iter().zip(&reference) {
                assert_close(a, b, 1e-10, &format!("{name}: interpreted {what}"));
            }
        }
    }
}

#[test]
fn generated_numeric_and_interpreted_agree_on_every_model() {
    for name in generated::names() {
        let (generated, numeric, interpreted) = engines(name);
        let mut rng = Rng(42);
        for _ in 0..100 {
            let s = State::random(generated.as_ref(), &mut rng);
            let x = s.inputs();
            let reference = outputs(&numeric, &x);
            for (engine, out) in [
                ("generated", outputs(generated.as_ref(), &x)),
                ("interpreted", outputs(&interpreted, &x)),
            ] {
                for ((what, a), (_, b)) in out.iter().zip(&reference) {
                    assert_close(a, b, 1e-10, &format!("{name}: {engine} {what}"));
                }
            }
        }
    }
}

/// The generated `forward_dynamics`, in the form its spec chose, against the numeric engine in
/// the other form (the dense Cholesky route against the articulated-body algorithm), on every
/// compiled-in tree model.
#[test]
fn generated_forward_dynamics_matches_the_other_form() {
    use model_spec::DynamicsForm;
    for name in generated::names() {
        let (generated, _, _) = engines(name);
        let mut spec = model_spec::load(generated::spec_path(name).unwrap().as_ref()).unwrap();
        if !spec.constraints.is_empty() {
            continue;
        }
        spec.dynamics = match spec.dynamics {
            DynamicsForm::Dense => DynamicsForm::Recursive,
            DynamicsForm::Recursive => DynamicsForm::Dense,
        };
        let other = NumericModel::new(spec);
        let mut rng = Rng(5);
        for _ in 0..20 {
            let s = State::random(generated.as_ref(), &mut rng);
            let nq = s.q.len();
            let (mut a, mut b) = (vec![f64::NAN; nq], vec![f64::NAN; nq]);
            generated.forward_dynamics(&s.inputs(), &mut a);
            other.forward_dynamics(&s.inputs(), &mut b);
            assert_close(&a, &b, 1e-10, &format!("{name}: forward_dynamics"));
        }
    }
}

fn sensors_at(model: &dyn Dynamics, s: &State) -> Vec<SensorKinematics> {
    let mut out = vec![SensorKinematics::new(model.info().nq()); model.info().sensors.len()];
    model.sensors(&s.inputs(), &mut out);
    out
}

#[test]
fn sensor_velocities_are_jacobian_times_rates_plus_the_driven_part() {
    for name in generated::names() {
        let model = generated::by_name(name).unwrap();
        let nq = model.info().nq();
        let mut rng = Rng(7);
        for _ in 0..20 {
            let s = State::random(model.as_ref(), &mut rng);
            let moving = sensors_at(model.as_ref(), &s);
            let still = sensors_at(
                model.as_ref(),
                &State {
                    qd: vec![0.0; nq],
                    ..s.clone()
                },
            );
            for (k, (a, b)) in moving.iter().zip(&still).enumerate() {
                let jq: Vec<f64> = (0..6)
                    .map(|r| (0..nq).map(|c| a.jacobian[r * nq + c] * s.qd[c]).sum())
                    .collect();
                let twist: Vec<f64> = a
                    .velocity
                    .iter()
                    .chain(&a.angular_velocity)
                    .copied()
                    .collect();
                let driven: Vec<f64> = b
                    .velocity
                    .iter()
                    .chain(&b.angular_velocity)
                    .copied()
                    .collect();
                let expected: Vec<f64> = jq.iter().zip(&driven).map(|(j, d)| j + d).collect();
                assert_close(
                    &twist,
                    &expected,
                    1e-12,
                    &format!("{name}: sensor {k} twist"),
                );
            }
        }
    }
}

#[test]
fn sensor_jacobians_match_finite_differences_of_poses() {
    let h = 1e-6;
    for name in generated::names() {
        let model = generated::by_name(name).unwrap();
        let nq = model.info().nq();
        let mut rng = Rng(9);
        for _ in 0..10 {
            let s = State::random(model.as_ref(), &mut rng);
            let at = sensors_at(model.as_ref(), &s);
            for c in 0..nq {
                let shifted = |d: f64| {
                    let mut q = s.q.clone();
                    q[c] += d;
                    sensors_at(model.as_ref(), &State { q, ..s.clone() })
                };
                let (plus, minus) = (shifted(h), shifted(-h));
                for k in 0..at.len() {
                    let dp: Vec<f64> = (0..3)
                        .map(|r| (plus[k].position[r] - minus[k].position[r]) / (2.0 * h))
                        .collect();
                    // angular: vee(dR/dq R^T)
                    let dr = |i: usize, j: usize| {
                        (plus[k].rotation[3 * i + j] - minus[k].rotation[3 * i + j]) / (2.0 * h)
                    };
                    let r = |i: usize, j: usize| at[k].rotation[3 * i + j];
                    let w = |i: usize, j: usize| (0..3).map(|m| dr(i, m) * r(j, m)).sum::<f64>();
                    let dw = [w(2, 1), w(0, 2), w(1, 0)];
                    let col: Vec<f64> = (0..6).map(|row| at[k].jacobian[row * nq + c]).collect();
                    let fd: Vec<f64> = dp.iter().chain(&dw).copied().collect();
                    for (a, b) in col.iter().zip(&fd) {
                        assert!(
                            (a - b).abs() < 1e-7 * (1.0 + b.abs()),
                            "{name}: sensor {k} d/dq{c}: J {a} vs FD {b}"
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn sensor_acceleration_bias_is_the_derivative_of_velocity_along_the_motion() {
    // With q'' = 0 and driven accelerations zero, a = J' q' = d/dt v(q + t q', q').
    let h = 1e-6;
    for name in generated::names() {
        let model = generated::by_name(name).unwrap();
        let mut rng = Rng(13);
        for _ in 0..10 {
            let mut s = State::random(model.as_ref(), &mut rng);
            s.driven.iter_mut().for_each(|d| *d = [d[0], 0.0, 0.0]);
            let moved = |t: f64| {
                let q = s.q.iter().zip(&s.qd).map(|(q, v)| q + t * v).collect();
                sensors_at(model.as_ref(), &State { q, ..s.clone() })
            };
            let (at, plus, minus) = (sensors_at(model.as_ref(), &s), moved(h), moved(-h));
            for k in 0..at.len() {
                let twist = |x: &SensorKinematics| -> Vec<f64> {
                    x.velocity
                        .iter()
                        .chain(&x.angular_velocity)
                        .copied()
                        .collect()
                };
                let (tp, tm) = (twist(&plus[k]), twist(&minus[k]));
                for r in 0..6 {
                    let fd = (tp[r] - tm[r]) / (2.0 * h);
                    let a = at[k].acceleration_bias[r];
                    assert!(
                        (a - fd).abs() < 1e-6 * (1.0 + fd.abs()),
                        "{name}: sensor {k} bias[{r}]: {a} vs FD {fd}"
                    );
                }
            }
        }
    }
}

#[test]
fn generation_is_deterministic_and_matches_the_build() {
    for &(name, spec, _) in generated::MODELS {
        let model = model_spec::load(spec.as_ref()).unwrap();
        let file = std::path::Path::new(spec)
            .file_name()
            .unwrap()
            .to_string_lossy()
            .to_string();
        let source = format!("model-spec/models/{file}");
        let first = codegen::generate(&model, &source).code;
        let second = codegen::generate(&model, &source).code;
        assert_eq!(first, second, "{name}: two generations differ");
        let built = std::fs::read_to_string(format!(
            "{}/models/{}.rs",
            env!("OUT_DIR"),
            codegen::emit::module_name(name)
        ))
        .unwrap();
        assert_eq!(
            first, built,
            "{name}: the compiled code is not what the generator produces now"
        );
    }
}

#[test]
fn elastic_forces_are_the_gradient_of_the_elastic_energy() {
    // At rest (q' = 0 and driven rates 0) dampers do nothing, so Q = -dV_elastic/dq, with V
    // computed independently (codegen::formalism::energy) and differentiated numerically.
    let h = 1e-6;
    for name in generated::names() {
        let (model, numeric, _) = engines(name);
        let nq = model.info().nq();
        let mut rng = Rng(21);
        for _ in 0..10 {
            let mut s = State::random(model.as_ref(), &mut rng);
            s.qd.iter_mut().for_each(|v| *v = 0.0);
            s.driven.iter_mut().for_each(|d| *d = [d[0], 0.0, 0.0]);
            let mut q_forces = vec![0.0; nq];
            model.forces(&s.inputs(), &mut q_forces);
            let elastic = |q: &[f64]| numeric.energy(&Inputs { q, ..s.inputs() }).elastic;
            let scale = q_forces.iter().fold(1.0f64, |m, x| m.max(x.abs()));
            for i in 0..nq {
                let (mut qp, mut qm) = (s.q.clone(), s.q.clone());
                qp[i] += h;
                qm[i] -= h;
                let gradient = (elastic(&qp) - elastic(&qm)) / (2.0 * h);
                assert!(
                    (q_forces[i] + gradient).abs() < 1e-6 * scale,
                    "{name}: Q[{i}] = {} but -dV/dq = {}",
                    q_forces[i],
                    -gradient
                );
            }
        }
    }
}

/// Springs whose ends coincide (issue 10): the line of action is undefined at zero length and
/// every engine takes the force as zero there; before, the numeric engine gave NaN (0 / 0) where
/// the generated and interpreted ones gave 0 (the graph folds 0 * x). Away from zero length the
/// force is the closed form.
#[test]
fn springs_of_zero_length_give_zero_force_in_every_engine() {
    let (generated, numeric, interpreted) = engines("zero_length_spring");
    assert_eq!(
        generated.info().coordinates,
        ["x", "y", "yaw", "spin"],
        "the test's coordinates"
    );
    let forces = |model: &dyn Dynamics, q: [f64; 4], qd: [f64; 4]| {
        let x = Inputs {
            q: &q,
            qd: &qd,
            driven: &[],
            t: 0.0,
            params: &[],
        };
        let mut f = vec![f64::NAN; 4];
        model.forces(&x, &mut f);
        f
    };
    let engines: [(&str, &dyn Dynamics); 3] = [
        ("generated", generated.as_ref()),
        ("numeric", &numeric),
        ("interpreted", &interpreted),
    ];
    // Both puck springs at zero length, moving; the axle spring at zero length always.
    for (engine, model) in engines {
        let f = forces(model, [0.0, 0.0, 0.4, -0.7], [1.0, -2.0, 0.5, 3.0]);
        assert_eq!(f, [0.0; 4], "{engine}");
    }
    // L = 0.5 along (0.6, 0.8), L' = 0.6: centring tension 100 * 0.5 + 2 * 0.6 = 51.2, the
    // preloaded spring (L0 = 0.5) 2 * 0.6 = 1.2; Q = -(51.2 + 1.2) (0.6, 0.8).
    for (engine, model) in engines {
        let f = forces(model, [0.3, 0.4, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0]);
        let expected = [-31.44, -41.92, 0.0, 0.0];
        for (a, b) in f.iter().zip(expected) {
            assert!((a - b).abs() < 1e-12, "{engine}: {f:?} vs {expected:?}");
        }
    }
}

/// The generated functions write every entry of their buffers: called on buffers full of NaN
/// they leave the same values as on zeroed ones (M, bias and forces are zero-filled only when
/// some entry is structurally zero, so a dropped fill would leave a NaN here).
#[test]
fn every_entry_of_the_outputs_is_written() {
    for name in generated::names() {
        let model = generated::by_name(name).unwrap();
        let nq = model.info().nq();
        let s = State::random(model.as_ref(), &mut Rng(7));
        let x = s.inputs();
        let run = |fill: f64| {
            let (mut m, mut b, mut f) = (vec![fill; nq * nq], vec![fill; nq], vec![fill; nq]);
            let (mut m2, mut b2) = (vec![fill; nq * nq], vec![fill; nq]);
            model.mass_matrix(&x, &mut m);
            model.bias(&x, &mut b);
            model.mass_matrix_and_bias(&x, &mut m2, &mut b2);
            model.forces(&x, &mut f);
            let mut qdd = vec![fill; nq];
            model.forward_dynamics(&x, &mut qdd);
            let mut sensors = vec![SensorKinematics::new(nq); model.info().sensors.len()];
            for k in &mut sensors {
                k.jacobian.fill(fill);
                k.acceleration_bias = [fill; 6];
            }
            model.sensors(&x, &mut sensors);
            let mut c = model_api::ConstraintEval::new(model.constraint_count(), nq);
            for v in [&mut c.phi, &mut c.phi_q, &mut c.phi_t, &mut c.gamma] {
                v.fill(fill);
            }
            model.constraints(&x, &mut c);
            let sensors: Vec<f64> = sensors
                .iter()
                .flat_map(|k| k.jacobian.iter().chain(&k.acceleration_bias).copied())
                .collect();
            [
                m, b, m2, b2, f, qdd, sensors, c.phi, c.phi_q, c.phi_t, c.gamma,
            ]
        };
        let (from_nan, from_zero) = (run(f64::NAN), run(0.0));
        for (k, (a, b)) in from_nan.iter().zip(&from_zero).enumerate() {
            let same = a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits());
            assert!(
                same,
                "{name}: output {k} depends on the buffer's old contents: {a:?}"
            );
        }
    }
}

/// M of the double pendulum is dense: written entry by entry, without zero-filling it first.
#[test]
fn a_dense_mass_matrix_is_not_zero_filled_first() {
    let spec = generated::spec_path("double_pendulum").unwrap();
    let code = codegen::generate(
        &model_spec::load(spec.as_ref()).unwrap(),
        "model-spec/models/double_pendulum.toml",
    )
    .code;
    assert_eq!(code.matches("m.fill(0.0)").count(), 0);
    assert_eq!(
        code.matches("m[3] = ").count(),
        2,
        "M22 in mass_matrix and in M+bias"
    );
    // bogie_tree's M has structural zeros (the wheelsets do not couple): filled first
    let spec = generated::spec_path("bogie_tree").unwrap();
    let code = codegen::generate(
        &model_spec::load(spec.as_ref()).unwrap(),
        "model-spec/models/bogie_tree.toml",
    )
    .code;
    assert_eq!(code.matches("m.fill(0.0);").count(), 2);
}

/// The velocity-level kernels are the whole ones without the acceleration level: the same
/// bits in every position, rotation, velocity, Jacobian, Phi, Phi_q and Phi_t, whatever the
/// Jacobians and constraint rows held (NaN here), and the acceleration biases and gamma left
/// as they were. The rates' kernels are the whole ones' rates and gamma, bit for bit, and
/// leave the rest alone.
#[test]
fn partial_kernels_are_parts_of_the_whole_ones() {
    let mut checked = [0usize; 2];
    for name in generated::names() {
        let model = generated::by_name(name).unwrap();
        let (nq, ns, m) = (
            model.info().nq(),
            model.info().sensors.len(),
            model.constraint_count(),
        );
        let mut rng = Rng(11);
        for _ in 0..5 {
            let s = State::random(model.as_ref(), &mut rng);
            let x = s.inputs();
            let whole = sensors_at(model.as_ref(), &s);
            // Structural zeros of the pose and velocities are not written, by either kernel
            // (`SensorKinematics::new` has them); the Jacobian is.
            let sentinel = SensorKinematics {
                jacobian: vec![f64::NAN; 6 * nq],
                acceleration_bias: [7.0; 6],
                ..SensorKinematics::new(nq)
            };
            let mut first = vec![sentinel; ns];
            model.sensors_to_velocity(&x, &mut first);
            for (k, (a, b)) in first.iter().zip(&whole).enumerate() {
                let bits = |k: &SensorKinematics| -> Vec<u64> {
                    let fields = k.position.iter().chain(&k.rotation).chain(&k.velocity);
                    let fields = fields.chain(&k.angular_velocity).chain(&k.jacobian);
                    fields.map(|v| v.to_bits()).collect()
                };
                assert_eq!(bits(a), bits(b), "{name}: sensor {k}");
                assert_eq!(a.acceleration_bias, [7.0; 6], "{name}: sensor {k}'s bias");
            }
            // The rates' part on sensors posed at x: the rates' rows as the whole kernel's,
            // the pose and the Jacobian left as they were.
            let mut rates = first.clone();
            for k in &mut rates {
                (k.velocity, k.angular_velocity) = ([f64::NAN; 3], [f64::NAN; 3]);
                k.acceleration_bias = [f64::NAN; 6];
            }
            // Structural zeros of the velocities are not written (as in `sensors`).
            for (k, w) in rates.iter_mut().zip(&whole) {
                for (v, &wv) in k.velocity.iter_mut().zip(&w.velocity) {
                    if wv == 0.0 {
                        *v = 0.0;
                    }
                }
                for (v, &wv) in k.angular_velocity.iter_mut().zip(&w.angular_velocity) {
                    if wv == 0.0 {
                        *v = 0.0;
                    }
                }
            }
            model.sensor_rates(&x, &mut rates);
            for (k, (a, b)) in rates.iter().zip(&whole).enumerate() {
                let bits = |k: &SensorKinematics| -> Vec<u64> {
                    let rows = k.velocity.iter().chain(&k.angular_velocity);
                    let rows = rows.chain(&k.acceleration_bias);
                    rows.map(|v| v.to_bits()).collect()
                };
                assert_eq!(bits(a), bits(b), "{name}: sensor {k}'s rates");
                assert_eq!(
                    (a.position, a.rotation),
                    (b.position, b.rotation),
                    "{name}: {k}"
                );
                assert_eq!(a.jacobian, b.jacobian, "{name}: sensor {k}'s Jacobian");
            }
            checked[0] += ns;
            let mut c = model_api::ConstraintEval::new(m, nq);
            model.constraints(&x, &mut c);
            let mut v = model_api::ConstraintEval {
                phi: vec![f64::NAN; m],
                phi_q: vec![f64::NAN; m * nq],
                phi_t: vec![f64::NAN; m],
                gamma: vec![7.0; m],
            };
            model.constraints_to_velocity(&x, &mut v);
            let bits = |e: &model_api::ConstraintEval| -> Vec<u64> {
                let rows = e.phi.iter().chain(&e.phi_q).chain(&e.phi_t);
                rows.map(|v| v.to_bits()).collect()
            };
            assert_eq!(bits(&v), bits(&c), "{name}: constraints");
            assert_eq!(v.gamma, vec![7.0; m], "{name}: gamma");
            // And the rates' part: gamma alone, the velocity level left as it was.
            let mut g = model_api::ConstraintEval {
                gamma: vec![f64::NAN; m],
                ..v.clone()
            };
            model.constraint_gamma(&x, &mut g);
            let gamma_bits = |e: &model_api::ConstraintEval| -> Vec<u64> {
                e.gamma.iter().map(|v| v.to_bits()).collect()
            };
            assert_eq!(gamma_bits(&g), gamma_bits(&c), "{name}: gamma");
            assert_eq!(bits(&g), bits(&c), "{name}: gamma's call kept the rows");
            checked[1] += m;
        }
    }
    // Models with sensors and with loop constraints were among them.
    assert!(checked[0] > 0 && checked[1] > 0, "{checked:?}");
}
