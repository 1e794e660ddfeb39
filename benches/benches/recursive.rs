//! Forward dynamics q'' = M^-1 (forces - bias) per compiled-in tree model, in one run: the
//! generated `forward_dynamics` (the form its spec chose), the generated dense route called
//! explicitly (M with bias, forces, Cholesky: what `dynamics = "dense"` runs), and the numeric
//! engine in both forms. A model compiled in both forms (`chain8` and `chain8_recursive`, from
//! `scripts/forward-dynamics-chains.sh`) shows the crossover (docs/performance.md).
use benches::BenchState;
use codegen::NumericModel;
use criterion::{Criterion, criterion_group, criterion_main};
use model_api::Dynamics;
use model_spec::DynamicsForm;
use std::hint::black_box;

fn numeric(name: &str, form: DynamicsForm) -> NumericModel {
    let path = generated::spec_path(name).expect("compiled-in");
    let mut spec = model_spec::load(path.as_ref()).expect("spec loads");
    spec.dynamics = form;
    NumericModel::new(spec)
}

fn forward_dynamics(c: &mut Criterion) {
    for name in generated::names() {
        let model = generated::by_name(name).expect("compiled-in");
        if model.constraint_count() > 0 {
            continue;
        }
        let state = BenchState::new(model.as_ref());
        let x = state.inputs();
        let n = model.info().nq();
        let (mut m, mut bias, mut qdd) = (vec![0.0; n * n], vec![0.0; n], vec![0.0; n]);
        let mut group = c.benchmark_group(name);
        group.bench_function("generated/forward_dynamics", |b| {
            b.iter(|| model.forward_dynamics(black_box(&x), &mut qdd))
        });
        group.bench_function("generated/dense", |b| {
            b.iter(|| {
                model_api::dense_forward_dynamics_in(
                    model.as_ref(),
                    black_box(&x),
                    &mut m,
                    &mut bias,
                    &mut qdd,
                )
            })
        });
        for (label, form) in [
            ("numeric/dense", DynamicsForm::Dense),
            ("numeric/recursive", DynamicsForm::Recursive),
        ] {
            let engine = numeric(name, form);
            group.bench_function(label, |b| {
                b.iter(|| engine.forward_dynamics(black_box(&x), &mut qdd))
            });
        }
        group.finish();
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .warm_up_time(std::time::Duration::from_millis(300))
        .measurement_time(std::time::Duration::from_secs(1));
    targets = forward_dynamics
}
criterion_main!(benches);
