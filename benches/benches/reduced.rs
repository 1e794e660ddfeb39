//! The reduced (coordinate-partitioning) dynamics of each loop model: assembly of the dependent
//! positions and rates (Newton on Phi, warm-started a small step away), Phi_q, the factorisation
//! of Phi_u, M~ and Q~, and q'' and lambda, with the generated equations against the numeric
//! engine and the interpreter, in one run so the ratios are comparable.
use benches::engines;
use criterion::{Criterion, criterion_group, criterion_main};
use sim::constraints::ode::ReducedOde;
use sim::constraints::test_models::DenseSynthetic;
use sim::constraints::{
    Augmented, AugmentedOptions, ConstrainedSystem, Reducer, ReducerOptions, TimeInputs,
};
use sim::integrate::{Dopri5, Integrator};
use std::hint::black_box;

/// An assembled configuration of each loop model (crank angle 0.3 rad, rates from q'_0 = 2;
/// the pendulum tilted), found by the reducer from a rough guess.
fn guess(name: &str) -> Option<(Vec<f64>, Vec<f64>, Vec<usize>)> {
    Some(match name {
        "four_bar" => (vec![0.3, -0.947, -1.895], vec![2.0, 0.0, 0.0], vec![0]),
        "slider_crank" => (vec![0.3, 0.0, 0.4], vec![2.0, 0.0, 0.0], vec![0]),
        "spatial_loop" => (
            vec![0.3, -1.427, 0.647, 0.139],
            vec![2.0, 0.0, 0.0, 0.0],
            vec![0],
        ),
        "ball_pendulum" => (
            vec![0.0, 0.0, -0.5, 0.3, 0.6, 0.4],
            vec![0.0, 0.0, 0.0, 2.0, -1.0, 1.5],
            vec![3, 4, 5],
        ),
        _ => return None,
    })
}

fn reduced(c: &mut Criterion) {
    for name in generated::names() {
        let Some((q_guess, qd_guess, pins)) = guess(name) else {
            continue;
        };
        let mut group = c.benchmark_group(format!("reduced/{name}"));
        for (engine, model) in engines(name) {
            let params = model.info().default_parameters();
            let sys = ConstrainedSystem::new(model.as_ref());
            let mut red = Reducer::new(&sys, ReducerOptions::default()).unwrap();
            red.pin_independent(&pins).unwrap();
            let at = TimeInputs {
                t: 0.0,
                driven: &[],
                params: &params,
            };
            let (mut q0, mut qd0) = (q_guess.clone(), qd_guess.clone());
            red.assemble(&sys, &mut q0, &mut qd0, &at)
                .expect("assembles");
            // The independent coordinates step on by 1e-3 (a typical integration step): the
            // assembly then takes one or two Newton iterations, as in a ReducedOde evaluation.
            let (mut q, mut qd) = (q0.clone(), qd0.clone());
            let independent = red.independent().to_vec();
            group.bench_function(format!("{engine}/assemble_and_accelerations"), |b| {
                b.iter(|| {
                    q.copy_from_slice(&q0);
                    qd.copy_from_slice(&qd0);
                    for &k in &independent {
                        q[k] += 1e-3 * qd0[k];
                    }
                    red.assemble(&sys, &mut q, &mut qd, black_box(&at)).unwrap();
                    black_box(red.accelerations(&sys, &at.at(&q, &qd)).unwrap().qdd[0])
                })
            });
            group.bench_function(format!("{engine}/accelerations"), |b| {
                b.iter(|| {
                    black_box(
                        red.accelerations(&sys, black_box(&at.at(&q0, &qd0)))
                            .unwrap()
                            .qdd[0],
                    )
                })
            });
        }
        group.finish();
    }
}

/// The synthetic dense systems of issue 13 (20 coordinates and 4 rows, 30 and 12): the linear
/// algebra of the constraint layer alone (the model's own equations cost O(n^2)). Also prints
/// the constraint evaluations per right-hand side of a short DOPRI5 run.
fn dense(c: &mut Criterion) {
    for (n, m) in [(20, 4), (30, 12)] {
        let model = DenseSynthetic::new(n, m);
        let sys = ConstrainedSystem::new(&model);
        let at = TimeInputs {
            t: 0.0,
            driven: &[],
            params: &[],
        };
        let mut red = Reducer::new(&sys, ReducerOptions::default()).unwrap();
        let (mut q0, mut qd0) = (
            vec![0.1; n],
            (0..n).map(|j| 0.3 - 0.02 * j as f64).collect::<Vec<_>>(),
        );
        red.assemble(&sys, &mut q0, &mut qd0, &at)
            .expect("assembles");
        let (mut q, mut qd) = (q0.clone(), qd0.clone());
        let independent = red.independent().to_vec();
        let mut group = c.benchmark_group(format!("reduced/dense_{n}x{m}"));
        group.bench_function("assemble_and_accelerations", |b| {
            b.iter(|| {
                q.copy_from_slice(&q0);
                qd.copy_from_slice(&qd0);
                for &k in &independent {
                    q[k] += 1e-3 * qd0[k];
                }
                red.assemble(&sys, &mut q, &mut qd, black_box(&at)).unwrap();
                black_box(red.accelerations(&sys, &at.at(&q, &qd)).unwrap().qdd[0])
            })
        });
        let mut aug = Augmented::new(&sys, AugmentedOptions::default()).unwrap();
        group.bench_function("augmented_accelerations", |b| {
            b.iter(|| {
                // a new state each time (no cache hit): the rates move by rounding-level steps
                qd[0] += 1e-12;
                black_box(
                    aug.accelerations(&sys, black_box(&at.at(&q0, &qd)))
                        .unwrap()
                        .0[0],
                )
            })
        });
        group.finish();
        let mut ode = ReducedOde::new(sys, Reducer::new(&sys, ReducerOptions::default()).unwrap());
        let mut y = [q0.clone(), qd0.clone()].concat();
        ode.assemble(0.0, &mut y).unwrap();
        let solver = Dopri5::with_tolerances(1e-8, 1e-10);
        let mut ws = solver.workspace(2 * n);
        let before = model.constraint_calls();
        let stats = solver
            .integrate(&mut ode, 0.0, 0.5, &mut y, &mut ws)
            .unwrap();
        eprintln!(
            "dense_{n}x{m}: {:.2} constraint evaluations per right-hand side ({} right-hand sides, {} steps)",
            (model.constraint_calls() - before) as f64 / stats.evaluations as f64,
            stats.evaluations,
            stats.accepted
        );
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().warm_up_time(std::time::Duration::from_millis(300)).measurement_time(std::time::Duration::from_secs(1));
    targets = reduced, dense
}
criterion_main!(benches);
