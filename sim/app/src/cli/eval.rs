//! `tram eval MODEL --state STATE.json [--engine ...] [--bench N] [--reduced [--independent ...]]`:
//! the equations of a model at a state, as JSON.
//!
//! For a model with loop-closure constraints the output adds `phi`, `phi_q` (rows), `phi_t` and
//! `gamma`. `--reduced` first assembles the state with the coordinate-partitioning [`Reducer`]
//! (the dependent coordinates and rates solved from the independent ones given) and adds the
//! reduced equations: `independent`, `dependent`, `M_reduced`, `Q_reduced`, `lambda`, `qdd`.
use super::CliError;
use super::models::ModelArg;
use codegen::{InterpretedModel, NumericModel};
use model_api::ConstraintEval;
use model_api::{Dynamics, Inputs, SensorKinematics};
use serde::Deserialize;
use serde_json::{Map, Value, json};
use sim::constraints::{ConstrainedSystem, Reducer, ReducerOptions, TimeInputs};
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::time::Instant;

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Engine {
    /// The code generated at build time (compiled-in models only).
    Generated,
    /// The numeric recursive Newton-Euler, interpreting the spec.
    Numeric,
    /// The interpreter of the symbolic expression graph.
    Interpreted,
}

#[derive(Debug, clap::Args)]
pub struct EvalArgs {
    /// A compiled-in model name (see `tram models`) or a spec file path.
    pub model: String,
    /// JSON state: {"q", "qd", "t", "params": {name: value}, "driven": [[value, rate, acc]]},
    /// every field optional (zeros and defaults).
    #[arg(long)]
    pub state: Option<PathBuf>,
    /// Default: generated for a compiled-in model, numeric for a spec file.
    #[arg(long, value_enum)]
    pub engine: Option<Engine>,
    /// Time M and bias together over N evaluations (N >= 1) with every available engine, and
    /// for a tree model `forward_dynamics` too (in the form of the spec's `[model] dynamics`).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    pub bench: Option<u64>,
    /// Assemble the state (solve the dependent coordinates and rates from the independent ones)
    /// and print the reduced equations M~ v'' = Q~, the multipliers and q''.
    #[arg(long)]
    pub reduced: bool,
    /// With --reduced: coordinates to keep independent (comma-separated names, e.g. a crank
    /// angle); the others are chosen by pivoting on Phi_q.
    #[arg(long, value_delimiter = ',', requires = "reduced")]
    pub independent: Vec<String>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct StateFile {
    q: Option<Vec<f64>>,
    qd: Option<Vec<f64>>,
    t: Option<f64>,
    params: Option<BTreeMap<String, f64>>,
    driven: Option<Vec<[f64; 3]>>,
}

/// A state resolved against a model's sizes and parameter names.
pub struct State {
    pub q: Vec<f64>,
    pub qd: Vec<f64>,
    pub t: f64,
    pub params: Vec<f64>,
    pub driven: Vec<[f64; 3]>,
}

impl State {
    pub fn inputs(&self) -> Inputs<'_> {
        Inputs {
            q: &self.q,
            qd: &self.qd,
            driven: &self.driven,
            t: self.t,
            params: &self.params,
        }
    }
}

pub fn run(args: &EvalArgs) -> Result<(), CliError> {
    let arg = ModelArg::parse(&args.model)?;
    let engine = args.engine.unwrap_or(match arg {
        ModelArg::Compiled(_) => Engine::Generated,
        ModelArg::File(_) => Engine::Numeric,
    });
    let model = make_engine(&arg, engine)?;
    let mut state = read_state(args.state.as_ref(), model.as_ref(), &arg)?;
    let reduced = if args.reduced {
        Some(reduce(model.as_ref(), &mut state, &args.independent)?)
    } else {
        None
    };
    let mut out = evaluate(model.as_ref(), &state)?;
    if let Some(reduced) = reduced {
        out.extend(reduced);
    }
    if let Some(n) = args.bench {
        out.insert("bench".into(), bench(&arg, &state, n as usize)?);
    }
    println!(
        "{}",
        serde_json::to_string_pretty(&Value::Object(out)).expect("JSON of numbers")
    );
    Ok(())
}

pub fn make_engine(arg: &ModelArg, engine: Engine) -> Result<Box<dyn Dynamics>, CliError> {
    Ok(match (engine, arg) {
        (Engine::Generated, ModelArg::Compiled(name)) => {
            generated::by_name(name).expect("listed model")
        }
        (Engine::Generated, ModelArg::File(p)) => {
            return Err(CliError::input(format!(
                "{} is not compiled in: use --engine numeric or --engine interpreted (or add it to model-spec/models/ and rebuild)",
                p.display()
            )));
        }
        (Engine::Numeric, a) => Box::new(NumericModel::new(a.spec()?)),
        (Engine::Interpreted, a) => Box::new(InterpretedModel::new(&a.spec()?)),
    })
}

fn read_state(
    path: Option<&PathBuf>,
    model: &dyn Dynamics,
    arg: &ModelArg,
) -> Result<State, CliError> {
    let file: StateFile = match path {
        None => StateFile::default(),
        Some(p) => {
            let text = std::fs::read_to_string(p)
                .map_err(|e| CliError::input(format!("cannot read {}: {e}", p.display())))?;
            serde_json::from_str(&text).map_err(|e| {
                CliError::input(format!(
                    "{}:{}:{}: {}",
                    p.display(),
                    e.line(),
                    e.column(),
                    json_message(&e)
                ))
            })?
        }
    };
    let info = model.info();
    let nq = info.nq();
    let vector = |v: Option<Vec<f64>>, what: &str| -> Result<Vec<f64>, CliError> {
        let v = v.unwrap_or_else(|| vec![0.0; nq]);
        if v.len() != nq {
            return Err(CliError::input(format!(
                "`{what}` has {} values but model `{}` has {nq} coordinates ({})",
                v.len(),
                info.name,
                info.coordinates.join(", ")
            )));
        }
        Ok(v)
    };
    let q = vector(file.q, "q")?;
    let qd = vector(file.qd, "qd")?;
    let mut params = info.default_parameters();
    for (name, value) in file.params.unwrap_or_default() {
        let Some(k) = info.parameters.iter().position(|p| p.0 == name) else {
            if let Ok(spec) = arg.spec()
                && spec.parameters.iter().any(|p| p.name == name && !p.runtime)
            {
                return Err(CliError::input(format!(
                    "parameter `{name}` of model `{}` is a constant, folded into the equations: \
                     it cannot be set from --state\n  help: `{name} = {{ value = ..., runtime = true }}` \
                     in the spec's [parameters] makes it a runtime input (then rebuild for the generated engine)",
                    info.name
                )));
            }
            let known: Vec<&str> = info.parameters.iter().map(|p| p.0.as_str()).collect();
            return Err(CliError::input(format!(
                "unknown runtime parameter `{name}` for model `{}` (runtime parameters: {})",
                info.name,
                if known.is_empty() {
                    "none".to_string()
                } else {
                    known.join(", ")
                }
            )));
        };
        params[k] = value;
    }
    let nd = info.driven.len();
    let driven = file.driven.unwrap_or_else(|| vec![[0.0; 3]; nd]);
    if driven.len() != nd {
        return Err(CliError::input(format!(
            "`driven` has {} entries but the model has {nd} driven coordinates",
            driven.len()
        )));
    }
    Ok(State {
        q,
        qd,
        t: file.t.unwrap_or(0.0),
        params,
        driven,
    })
}

/// Every output at `state`, as JSON; a non-finite value anywhere is an input error naming the
/// output, its entry and the state (JSON has no NaN: it would print as `null`).
fn evaluate(model: &dyn Dynamics, state: &State) -> Result<Map<String, Value>, CliError> {
    let info = model.info();
    let nq = info.nq();
    let x = state.inputs();
    let (mut m, mut bias, mut forces) = (vec![0.0; nq * nq], vec![0.0; nq], vec![0.0; nq]);
    model.mass_matrix_and_bias(&x, &mut m, &mut bias);
    model.forces(&x, &mut forces);
    let mut sensors = vec![SensorKinematics::new(nq); info.sensors.len()];
    model.sensors(&x, &mut sensors);
    let mut checks: Vec<(String, &[f64], usize)> = vec![
        ("M".into(), &m, nq),
        ("bias".into(), &bias, 0),
        ("forces".into(), &forces, 0),
    ];
    for (name, s) in info.sensors.iter().zip(&sensors) {
        let field = |f: &str| format!("sensors.{name}.{f}");
        checks.extend([
            (field("position"), &s.position[..], 0),
            (field("rotation"), &s.rotation[..], 3),
            (field("velocity"), &s.velocity[..], 0),
            (field("angular_velocity"), &s.angular_velocity[..], 0),
            (field("jacobian"), &s.jacobian[..], nq),
            (field("acceleration_bias"), &s.acceleration_bias[..], 0),
        ]);
    }
    let nc = model.constraint_count();
    let mut c = ConstraintEval::new(nc, nq);
    if nc > 0 {
        model.constraints(&x, &mut c);
        checks.extend([
            ("phi".to_string(), &c.phi[..], 0),
            ("phi_q".to_string(), &c.phi_q[..], nq),
            ("phi_t".to_string(), &c.phi_t[..], 0),
            ("gamma".to_string(), &c.gamma[..], 0),
        ]);
    }
    check_finite(info, state, &checks)?;
    check_positive_definite(info, state, &m)?;
    let sensor_json: Map<String, Value> = info
        .sensors
        .iter()
        .zip(&sensors)
        .map(|(name, s)| {
            let rotation: Vec<&[f64]> = s.rotation.chunks(3).collect();
            let jacobian: Vec<&[f64]> = s.jacobian.chunks(nq.max(1)).collect();
            (
                name.clone(),
                json!({
                    "position": s.position,
                    "rotation": rotation,
                    "velocity": s.velocity,
                    "angular_velocity": s.angular_velocity,
                    "jacobian": jacobian,
                    "acceleration_bias": s.acceleration_bias,
                }),
            )
        })
        .collect();
    let rows: Vec<&[f64]> = m.chunks(nq.max(1)).collect();
    let mut out = Map::new();
    out.insert("model".into(), json!(info.name));
    out.insert("coordinates".into(), json!(info.coordinates));
    out.insert("q".into(), json!(state.q));
    out.insert("qd".into(), json!(state.qd));
    out.insert("t".into(), json!(state.t));
    out.insert("M".into(), json!(rows));
    out.insert("bias".into(), json!(bias));
    out.insert("forces".into(), json!(forces));
    out.insert("sensors".into(), Value::Object(sensor_json));
    if nc > 0 {
        let phi_q: Vec<&[f64]> = c.phi_q.chunks(nq.max(1)).collect();
        out.insert("phi".into(), json!(c.phi));
        out.insert("phi_q".into(), json!(phi_q));
        out.insert("phi_t".into(), json!(c.phi_t));
        out.insert("gamma".into(), json!(c.gamma));
    }
    Ok(out)
}

/// An input error unless M is positive definite: a zero or negative mass or inertia (a
/// parameter out of range, a massless body on a joint of its own) or a singular set of
/// coordinates leaves some coordinate without inertia, and no forward dynamics exists there.
fn check_positive_definite(
    info: &model_api::ModelInfo,
    state: &State,
    m: &[f64],
) -> Result<(), CliError> {
    let nq = info.nq();
    let mut factor = m.to_vec();
    let Err(j) = model_api::dense::cholesky(&mut factor, nq) else {
        return Ok(());
    };
    Err(CliError::input(format!(
        "the mass matrix of model `{}` is not positive definite at {}: coordinate `{}` has no positive inertia left (pivot {j} of its Cholesky factorisation)\n  \
         help: a mass or inertia of the model is zero or negative (check the parameters), a body without mass sits on a joint of its own, or the coordinates are singular there",
        info.name,
        describe_state(info, state),
        info.coordinates[j]
    )))
}

/// An input error for the first non-finite entry of the named outputs (`columns` > 0: a
/// row-major matrix of that width, named by row and column).
fn check_finite(
    info: &model_api::ModelInfo,
    state: &State,
    outputs: &[(String, &[f64], usize)],
) -> Result<(), CliError> {
    for (what, values, columns) in outputs {
        if let Some(k) = values.iter().position(|v| !v.is_finite()) {
            let entry = if *columns > 0 {
                format!("{what}[{}][{}]", k / columns, k % columns)
            } else {
                format!("{what}[{k}]")
            };
            return Err(CliError::input(format!(
                "model `{}`: {entry} is {} at the state {}\n  \
                 help: the model or the state is out of the range of f64 (check masses, \
                 lengths and stiffnesses of the spec, and the --state values)",
                info.name,
                values[k],
                describe_state(info, state)
            )));
        }
    }
    Ok(())
}

/// `q = [..], qd = [..], t = .., params {..}` (and the driven inputs), for error messages.
fn describe_state(info: &model_api::ModelInfo, state: &State) -> String {
    let mut s = format!("q = {:?}, qd = {:?}, t = {}", state.q, state.qd, state.t);
    if !info.parameters.is_empty() {
        let params: Vec<String> = info
            .parameters
            .iter()
            .zip(&state.params)
            .map(|((name, _), v)| format!("{name} = {v}"))
            .collect();
        s += &format!(", params {{{}}}", params.join(", "));
    }
    if !state.driven.is_empty() {
        s += &format!(", driven = {:?}", state.driven);
    }
    s
}

/// serde_json's message without its trailing " at line L column C" (printed in front already).
fn json_message(e: &serde_json::Error) -> String {
    let text = e.to_string();
    let tail = format!(" at line {} column {}", e.line(), e.column());
    text.strip_suffix(&tail).unwrap_or(&text).to_string()
}

/// Assembles `state` in place (positions, then rates) and returns the reduced equations there.
/// A model without constraints has every coordinate independent: M~ = M, Q~ = forces - bias.
fn reduce(
    model: &dyn Dynamics,
    state: &mut State,
    pinned: &[String],
) -> Result<Map<String, Value>, CliError> {
    let info = model.info();
    let (nq, nc) = (info.nq(), model.constraint_count());
    let pins = coordinate_indices(info, pinned)?;
    if pins.len() > nq.saturating_sub(nc) {
        return Err(CliError::input(format!(
            "--independent: {} coordinates given but model `{}` has only {} degrees of freedom",
            pins.len(),
            info.name,
            nq.saturating_sub(nc)
        )));
    }
    let sys = ConstrainedSystem::new(model);
    let mut red = Reducer::new(&sys, ReducerOptions::default())
        .map_err(|e| CliError::failure(format!("model `{}`: {e}", info.name)))?;
    red.pin_independent(&pins)
        .map_err(|e| CliError::input(e.to_string()))?;
    let given_residual = max_residual(model, state, &state.q);
    let (mut q, mut qd) = (state.q.clone(), state.qd.clone());
    let at = TimeInputs {
        t: state.t,
        driven: &state.driven,
        params: &state.params,
    };
    let assembly = red.assemble(&sys, &mut q, &mut qd, &at).map_err(|e| {
        CliError::failure(format!(
            "cannot assemble model `{}` from the given state (max |Phi| = {given_residual:.3e} there; after Newton: {:.3e}): {e}\n  \
             help: give --state coordinates near a closed configuration (the loop's dependent coordinates are solved from there), \
             and --independent for the coordinates to keep as given",
            info.name,
            max_residual(model, state, &q)
        ))
    })?;
    red.accelerations(&sys, &at.at(&q, &qd)).map_err(|e| {
        CliError::failure(format!("model `{}` at the assembled state: {e}", info.name))
    })?;
    let names = |idx: &[usize]| -> Vec<String> {
        idx.iter().map(|&k| info.coordinates[k].clone()).collect()
    };
    let r = red.reduced();
    let k = r.m_reduced.nrows();
    let m_reduced: Vec<Vec<f64>> = (0..k)
        .map(|i| (0..k).map(|j| r.m_reduced[(i, j)]).collect())
        .collect();
    let mut out = Map::new();
    out.insert("independent".into(), json!(names(red.independent())));
    out.insert("dependent".into(), json!(names(red.dependent())));
    out.insert("M_reduced".into(), json!(m_reduced));
    out.insert("Q_reduced".into(), json!(r.q_reduced.as_slice()));
    out.insert("lambda".into(), json!(r.lambda.as_slice()));
    out.insert("qdd".into(), json!(r.qdd.as_slice()));
    out.insert("condition".into(), json!(r.condition));
    out.insert(
        "assembly".into(),
        json!({"iterations": assembly.iterations, "residual": assembly.residual_norm, "given_residual": given_residual}),
    );
    state.q = q;
    state.qd = qd;
    Ok(out)
}

/// Indices of named coordinates, or an input error naming the unknown one.
fn coordinate_indices(
    info: &model_api::ModelInfo,
    names: &[String],
) -> Result<Vec<usize>, CliError> {
    if let Some(name) = names
        .iter()
        .enumerate()
        .find_map(|(k, n)| names[..k].contains(n).then_some(n))
    {
        return Err(CliError::input(format!(
            "--independent: coordinate `{name}` is listed twice"
        )));
    }
    names
        .iter()
        .map(|name| {
            info.coordinates.iter().position(|c| c == name).ok_or_else(|| {
                CliError::input(format!(
                    "--independent: unknown coordinate `{name}` of model `{}` (coordinates: {})",
                    info.name,
                    info.coordinates.join(", ")
                ))
            })
        })
        .collect()
}

/// max |Phi| of the model's constraints at positions `q` (other inputs from `state`).
fn max_residual(model: &dyn Dynamics, state: &State, q: &[f64]) -> f64 {
    let mut c = ConstraintEval::new(model.constraint_count(), q.len());
    model.constraints(
        &Inputs {
            q,
            ..state.inputs()
        },
        &mut c,
    );
    c.phi.iter().fold(0.0f64, |a, v| a.max(v.abs()))
}

/// Nanoseconds per evaluation of M and bias together, for each engine available, in one run;
/// for a tree model also per `forward_dynamics` (q'', in the form of the spec's `[model]
/// dynamics`: `<engine>_forward_dynamics_ns`).
fn bench(arg: &ModelArg, state: &State, n: usize) -> Result<Value, CliError> {
    let mut out = Map::new();
    for (key, engine) in [
        ("generated", Engine::Generated),
        ("numeric", Engine::Numeric),
        ("interpreted", Engine::Interpreted),
    ] {
        let model = make_engine(arg, engine).ok();
        let timed = |f: &dyn Fn(&dyn Dynamics) -> f64| {
            model.as_deref().map_or(Value::Null, |m| json!(f(m)))
        };
        out.insert(
            format!("{key}_ns"),
            timed(&|m| time_mass_and_bias(m, state, n)),
        );
        if model.as_ref().is_some_and(|m| m.constraint_count() == 0) {
            let value = timed(&|m| time_forward_dynamics(m, state, n));
            out.insert(format!("{key}_forward_dynamics_ns"), value);
        }
    }
    Ok(Value::Object(out))
}

/// Mean nanoseconds per call of `f` over n calls, after one warm-up call.
fn time_per_call(n: usize, mut f: impl FnMut()) -> f64 {
    f();
    let start = Instant::now();
    for _ in 0..n {
        f();
    }
    start.elapsed().as_nanos() as f64 / n as f64
}

fn time_mass_and_bias(model: &dyn Dynamics, state: &State, n: usize) -> f64 {
    let nq = model.info().nq();
    let x = state.inputs();
    let (mut m, mut b) = (vec![0.0; nq * nq], vec![0.0; nq]);
    time_per_call(n, || {
        model.mass_matrix_and_bias(std::hint::black_box(&x), &mut m, &mut b);
        std::hint::black_box(&m);
    })
}

fn time_forward_dynamics(model: &dyn Dynamics, state: &State, n: usize) -> f64 {
    let x = state.inputs();
    let mut qdd = vec![0.0; model.info().nq()];
    time_per_call(n, || {
        model.forward_dynamics(std::hint::black_box(&x), &mut qdd);
        std::hint::black_box(&qdd);
    })
}
