//! M, bias, and M with bias, per compiled-in model and per engine (generated, numeric,
//! interpreted), measured in one run so the ratios are comparable.
use benches::{BenchState, engines};
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

fn dynamics(c: &mut Criterion) {
    for name in generated::names() {
        let mut group = c.benchmark_group(name);
        for (engine, model) in engines(name) {
            let state = BenchState::new(model.as_ref());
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
        group.finish();
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().warm_up_time(std::time::Duration::from_millis(300)).measurement_time(std::time::Duration::from_secs(1));
    targets = dynamics
}
criterion_main!(benches);
