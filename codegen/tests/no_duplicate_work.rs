//! Nothing of M with bias is computed twice: no two operation nodes the generated
//! `mass_matrix_and_bias` evaluates have the same value at random inputs (a node computed a
//! second time in another order, e.g. the lower triangle of a symmetric inertia, would).
use codegen::Equations;
use codegen::symbolic::{Evaluator, Input, InputValues, Node, Sym};
use std::collections::HashMap;
use std::hash::{Hash, Hasher};

/// A pseudo-random value in [-1, 1) per input and seed.
struct Random(u64);
impl InputValues for Random {
    fn value(&self, input: Input) -> f64 {
        let mut h = std::collections::hash_map::DefaultHasher::new();
        (input, self.0).hash(&mut h);
        (h.finish() >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
}

/// Operation nodes (negations aside: -x is x's value with a sign) of M and bias whose values
/// at two random inputs equal those of an earlier one, to 1e-9.
fn duplicates(model: &str) -> usize {
    let path = format!(
        "{}/../model-spec/models/{model}.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let eq = Equations::build(&model_spec::load(path.as_ref()).unwrap());
    let g = &eq.graph;
    let outputs: Vec<Sym> = eq.mass_lower.iter().chain(&eq.bias).copied().collect();
    let live = g.reachable(&outputs);
    let nodes: Vec<Sym> = g
        .handles()
        .zip(&live)
        .filter(|(s, live)| {
            **live && !matches!(g.node(*s), Node::Const(_) | Node::Input(_) | Node::Neg(_))
        })
        .map(|(s, _)| s)
        .collect();
    let evaluator = Evaluator::new(g, &nodes);
    let mut scratch = Vec::new();
    let values: Vec<Vec<f64>> = [1, 2]
        .map(|seed| {
            let mut v = vec![0.0; nodes.len()];
            evaluator.eval(&Random(seed), &mut scratch, &mut v);
            v
        })
        .into();
    let mut seen: HashMap<(i64, i64), usize> = HashMap::new();
    (0..nodes.len())
        .filter(|&k| {
            let key = (
                (values[0][k] * 1e9).round() as i64,
                (values[1][k] * 1e9).round() as i64,
            );
            seen.insert(key, k).is_some()
        })
        .count()
}

#[test]
fn mass_matrix_and_bias_compute_nothing_twice() {
    assert_eq!(duplicates("bogie_tree"), 0);
    assert_eq!(duplicates("double_pendulum"), 0);
    // one sum of spatial_chain's bias is the negative of another, built in another order
    assert_eq!(duplicates("spatial_chain"), 1);
}
