//! Shared setup for the benchmarks: the compiled-in models and their engines at a
//! reproducible, generic state (all coordinates and rates non-zero, so no term vanishes).
use codegen::{InterpretedModel, NumericModel};
use model_api::Dynamics;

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
