//! Shared setup for the benchmarks: the compiled-in models and their engines at a
//! reproducible, generic state (all coordinates and rates non-zero, so no term vanishes).
use codegen::{InterpretedModel, NumericModel};
use model_api::Dynamics;
use std::time::Instant;

/// The three engines of one compiled-in model.
pub fn engines(name: &str) -> Vec<(&'static str, Box<dyn Dynamics>)> {
    let spec = model_spec::load(generated::spec_path(name).expect("compiled-in").as_ref())
        .expect("spec loads");
    vec![
        (
            "generated",
            generated::by_name(name).expect("compiled-in") as Box<dyn Dynamics>,
        ),
        ("numeric", Box::new(NumericModel::new(spec.clone()))),
        ("interpreted", Box::new(InterpretedModel::new(&spec))),
    ]
}

/// A state with every entry non-zero: q_i = 0.1 + 0.05 i, q'_i = 0.3 - 0.07 i.
pub struct BenchState {
    pub q: Vec<f64>,
    pub qd: Vec<f64>,
    pub driven: Vec<[f64; 3]>,
    pub params: Vec<f64>,
}

impl BenchState {
    pub fn new(model: &dyn Dynamics) -> BenchState {
        let info = model.info();
        let n = info.nq();
        BenchState {
            q: (0..n).map(|i| 0.1 + 0.05 * i as f64).collect(),
            qd: (0..n).map(|i| 0.3 - 0.07 * i as f64).collect(),
            driven: info.driven.iter().map(|_| [0.2, 0.1, 0.05]).collect(),
            params: info.default_parameters(),
        }
    }
    pub fn inputs(&self) -> model_api::Inputs<'_> {
        model_api::Inputs {
            q: &self.q,
            qd: &self.qd,
            driven: &self.driven,
            t: 0.0,
            params: &self.params,
        }
    }
}

/// CPU time of this thread so far (s), from `/proc/thread-self/schedstat` (its first field is
/// the time on the CPU in ns); `None` where there is no such file.
pub fn thread_cpu_seconds() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: f64 = text.split_whitespace().next()?.parse().ok()?;
    Some(ns * 1e-9)
}

/// Seconds `work` takes: this thread's CPU time, or the wall time without schedstat.
pub fn timed(work: impl FnOnce()) -> f64 {
    let (cpu, wall) = (thread_cpu_seconds(), Instant::now());
    work();
    match (cpu, thread_cpu_seconds()) {
        (Some(a), Some(b)) => b - a,
        _ => wall.elapsed().as_secs_f64(),
    }
}
