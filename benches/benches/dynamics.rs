//! Every function of the equations, per compiled-in model (the bogies bw, bi, ba included) and
//! per engine (generated, numeric, interpreted), measured in one run so the ratios are
//! comparable: M, bias, M with bias, the forces of the force elements, the sensors' kinematics
//! (position, rotation, velocities, Jacobian and acceleration bias of every sensor frame: the
//! rows of the runtime's constraints, e.g. the bogies' tread contacts) and, for the models that
//! close loops, the constraints (Phi, Phi_q, Phi_t, gamma).
use benches::{BenchState, engines};
use criterion::{
    BenchmarkGroup, Criterion, criterion_group, criterion_main, measurement::WallTime,
};
use model_api::{ConstraintEval, Dynamics, SensorKinematics};
use std::hint::black_box;

fn dynamics(c: &mut Criterion) {
    for name in generated::names() {
        let mut group = c.benchmark_group(name);
        for (engine, model) in engines(name) {
            equations_of_motion(&mut group, engine, model.as_ref());
            forces_and_rows(&mut group, engine, model.as_ref());
        }
        group.finish();
    }
}

/// M, bias, and both at once.
fn equations_of_motion(group: &mut BenchmarkGroup<WallTime>, engine: &str, model: &dyn Dynamics) {
    let state = BenchState::new(model);
    let x = state.inputs();
    let n = model.info().nq();
    let (mut m, mut b) = (vec![0.0; n * n], vec![0.0; n]);
    group.bench_function(format!("{engine}/mass_matrix"), |bench| {
        bench.iter(|| model.mass_matrix(black_box(&x), &mut m))
    });
    group.bench_function(format!("{engine}/bias"), |bench| {
        bench.iter(|| model.bias(black_box(&x), &mut b))
    });
    group.bench_function(format!("{engine}/mass_matrix_and_bias"), |bench| {
        bench.iter(|| model.mass_matrix_and_bias(black_box(&x), &mut m, &mut b))
    });
}

/// The forces, the sensors (where the model has some) and the loop constraints (where it has
/// some).
fn forces_and_rows(group: &mut BenchmarkGroup<WallTime>, engine: &str, model: &dyn Dynamics) {
    let state = BenchState::new(model);
    let x = state.inputs();
    let info = model.info();
    let n = info.nq();
    let mut q_forces = vec![0.0; n];
    group.bench_function(format!("{engine}/forces"), |bench| {
        bench.iter(|| model.forces(black_box(&x), &mut q_forces))
    });
    if !info.sensors.is_empty() {
        let mut sensors = vec![SensorKinematics::new(n); info.sensors.len()];
        group.bench_function(format!("{engine}/sensors"), |bench| {
            bench.iter(|| model.sensors(black_box(&x), &mut sensors))
        });
    }
    let rows = model.constraint_count();
    if rows > 0 {
        let mut eval = ConstraintEval::new(rows, n);
        group.bench_function(format!("{engine}/constraints"), |bench| {
            bench.iter(|| model.constraints(black_box(&x), &mut eval))
        });
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().warm_up_time(std::time::Duration::from_millis(300)).measurement_time(std::time::Duration::from_secs(1));
    targets = dynamics
}
criterion_main!(benches);
