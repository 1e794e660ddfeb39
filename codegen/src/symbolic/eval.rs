//! The graph interpreter: evaluates outputs without compiling, so a changed spec can be
//! evaluated before it is built. Only the nodes the outputs reach are visited.
use super::{Graph, Input, Node, Sym};

/// A compiled evaluation schedule for a set of outputs of one graph.
#[derive(Debug, Clone)]
pub struct Evaluator {
    /// Live nodes in topological (id) order, re-indexed densely.
    program: Vec<Op>,
    outputs: Vec<u32>,
}

#[derive(Debug, Clone, Copy)]
enum Op {
    Const(f64),
    Input(Input),
    Add(u32, u32),
    Mul(u32, u32),
    Div(u32, u32),
    Neg(u32),
    F1(super::Fn1, u32),
    F2(super::Fn2, u32, u32),
}

/// Values of the graph's inputs.
pub trait InputValues {
    fn value(&self, input: Input) -> f64;
}

impl Evaluator {
    pub fn new(graph: &Graph, outputs: &[Sym]) -> Evaluator {
        let live = graph.reachable(outputs);
        let mut slot = vec![u32::MAX; graph.len()];
        let mut program = Vec::new();
        for (i, node) in graph.nodes().iter().enumerate() {
            if !live[i] {
                continue;
            }
            let s = |x: Sym| slot[x.0 as usize];
            let op = match *node {
                Node::Const(b) => Op::Const(f64::from_bits(b)),
                Node::Input(inp) => Op::Input(inp),
                Node::Add(a, b) => Op::Add(s(a), s(b)),
                Node::Mul(a, b) => Op::Mul(s(a), s(b)),
                Node::Div(a, b) => Op::Div(s(a), s(b)),
                Node::Neg(a) => Op::Neg(s(a)),
                Node::F1(f, a) => Op::F1(f, s(a)),
                Node::F2(f, a, b) => Op::F2(f, s(a), s(b)),
            };
            slot[i] = program.len() as u32;
            program.push(op);
        }
        let outputs = outputs.iter().map(|o| slot[o.0 as usize]).collect();
        Evaluator { program, outputs }
    }

    /// Number of live nodes.
    pub fn len(&self) -> usize {
        self.program.len()
    }
    pub fn is_empty(&self) -> bool {
        self.program.is_empty()
    }

    /// Evaluates every output into `out`, using `scratch` (resized once) for the node values.
    pub fn eval(&self, inputs: &impl InputValues, scratch: &mut Vec<f64>, out: &mut [f64]) {
        scratch.resize(self.program.len(), 0.0);
        for i in 0..self.program.len() {
            let v = |k: u32| scratch[k as usize];
            scratch[i] = match self.program[i] {
                Op::Const(x) => x,
                Op::Input(inp) => inputs.value(inp),
                Op::Add(a, b) => v(a) + v(b),
                Op::Mul(a, b) => v(a) * v(b),
                Op::Div(a, b) => v(a) / v(b),
                Op::Neg(a) => -v(a),
                Op::F1(f, a) => f.apply(v(a)),
                Op::F2(f, a, b) => f.apply(v(a), v(b)),
            };
        }
        for (o, &k) in out.iter_mut().zip(&self.outputs) {
            *o = scratch[k as usize];
        }
    }
}
