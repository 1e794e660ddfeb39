//! Conservation: conservative models (gravity, no dampers) integrated at tight tolerance with
//! the generated equations keep their mechanical energy (computed independently, from the
//! numeric engine's kinetic and potential energy) to 1e-8 relative over 10 s.
use codegen::NumericModel;
use model_api::Inputs;
use sim::constraints::{ConstrainedSystem, Reducer, ReducerOptions, ode::ReducedOde};
use sim::integrate::{Dopri5, Integrator, StepControl};

fn total_energy(numeric: &NumericModel, y: &[f64], params: &[f64]) -> f64 {
    let n = y.len() / 2;
    numeric
        .energy(&Inputs {
            q: &y[..n],
            qd: &y[n..],
            driven: &[],
            t: 0.0,
            params,
        })
        .total()
}

fn energy_drift(name: &str, q0: &[f64], qd0: &[f64]) -> f64 {
    let model = generated::by_name(name).unwrap();
    let spec = model_spec::load(generated::spec_path(name).unwrap().as_ref()).unwrap();
    let numeric = NumericModel::new(spec);
    let params = model.info().default_parameters();
    let sys = ConstrainedSystem::new(model.as_ref());
    let reducer = Reducer::new(&sys, ReducerOptions::default()).unwrap();
    let mut ode = ReducedOde::new(sys, reducer);
    let mut y: Vec<f64> = q0.iter().chain(qd0).copied().collect();
    let e0 = total_energy(&numeric, &y, &params);
    let solver = Dopri5::new(StepControl {
        max_steps: 1_000_000,
        ..StepControl::with_tolerances(1e-12, 1e-12)
    });
    let mut ws = solver.workspace(y.len());
    let mut worst: f64 = 0.0;
    for k in 1..=100 {
        solver
            .integrate(
                &mut ode,
                (k - 1) as f64 * 0.1,
                k as f64 * 0.1,
                &mut y,
                &mut ws,
            )
            .expect("integrates");
        worst = worst.max((total_energy(&numeric, &y, &params) - e0).abs());
    }
    worst / e0.abs().max(1e-300)
}

#[test]
fn double_pendulum_conserves_energy_over_10_s() {
    // chaotic regime: large swing with both links
    let drift = energy_drift("double_pendulum", &[1.2, -0.7], &[0.5, 2.0]);
    assert!(drift < 1e-8, "relative energy drift {drift:e}");
}

#[test]
fn tumbling_free_body_conserves_energy_over_10_s() {
    // a throw with spin about all three axes: gyroscopic terms and the Euler-angle rates
    let drift = energy_drift(
        "free_body",
        &[0.0, 0.0, 1.0, 0.2, 0.3, -0.1],
        &[1.0, 0.5, 3.0, 0.7, -1.1, 2.3],
    );
    assert!(drift < 1e-8, "relative energy drift {drift:e}");
}
