//! Cost of one wheel's contact evaluation (kinematics, Hertz, Kalker coefficients, tangential
//! law, flange and groove) per tangential model, and of the force laws alone (FASTSIM against
//! the saturated linear model). Run: `cargo bench -p benches --bench contact`.
use criterion::{Criterion, criterion_group, criterion_main};
use sim::contact::{
    CreepModel, Creepage, WheelGeometry, WheelRailModel, WheelSide, WheelState, evaluate_wheel,
    tread_forces, tread_patch,
};
use sim::track::Track;
use std::hint::black_box;

/// The outer (right) front wheel in the 50 m arc: 7 m/s, 8 mrad angle of attack towards the
/// outer rail, pushed 0.5 mm past its flange clearance, with some slip and the curve's yaw rate.
fn curving_wheel(track: &Track) -> WheelState {
    let s = 40.0;
    let frame = track.frame(s);
    let r0 = 0.32;
    let (sin, cos) = (frame.heading - 0.008).sin_cos();
    let rotation = [cos, -sin, 0.0, sin, cos, 0.0, 0.0, 0.0, 1.0];
    let axle = [-sin, cos, 0.0];
    let position = track.rail_crown(s, WheelSide::Right) + frame.up * r0 - frame.lateral * 0.004;
    let velocity = frame.tangent * 7.0 + frame.lateral * 0.02;
    let spin = 7.0 * 0.999 / r0;
    let omega = [spin * axle[0], spin * axle[1], 7.0 / 50.0];
    WheelState::from_arrays(position.into(), rotation, velocity.into(), omega)
}

fn bench_wheel(c: &mut Criterion) {
    let track = Track::study();
    let wheel = curving_wheel(&track);
    let geometry = WheelGeometry::study(0.32, WheelSide::Right);
    let mut group = c.benchmark_group("wheel_evaluation");
    for (name, creep_model) in [
        ("linear", CreepModel::Linear),
        ("saturated", CreepModel::Saturated),
        ("she", CreepModel::ShenHedrickElkins),
        ("fastsim", CreepModel::Fastsim),
    ] {
        let model = WheelRailModel {
            creep_model,
            ..Default::default()
        };
        let check = evaluate_wheel(&model, &geometry, &track, &wheel, 40e3).unwrap();
        assert!(
            check.flange.normal_force > 0.0,
            "the benchmark wheel should be in flange contact"
        );
        group.bench_function(name, |b| {
            b.iter(|| {
                evaluate_wheel(
                    black_box(&model),
                    &geometry,
                    &track,
                    black_box(&wheel),
                    black_box(40e3),
                )
            })
        });
    }
    group.finish();

    let mut group = c.benchmark_group("force_law");
    let creepage = Creepage::new(0.002, -0.003, 0.2);
    for (name, creep_model) in [
        ("saturated", CreepModel::Saturated),
        ("fastsim", CreepModel::Fastsim),
    ] {
        let model = WheelRailModel {
            creep_model,
            ..Default::default()
        };
        let patch = tread_patch(&model, 0.32, 0.2, 40e3).unwrap();
        group.bench_function(name, |b| {
            b.iter(|| tread_forces(black_box(&model), black_box(&patch), black_box(creepage)))
        });
    }
    group.finish();
}

criterion_group!(benches, bench_wheel);
criterion_main!(benches);
