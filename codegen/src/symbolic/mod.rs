//! The symbolic engine: a hash-consed expression graph.
//!
//! Every node is built once (structurally equal expressions share one node), simplified at
//! construction (zero and one rules, constant folding, sign normalisation, sin^2 + cos^2 = 1),
//! and identified by a [`Sym`] handle. Operands always have smaller ids than the node using
//! them, so id order is a topological order; emission keeps only what the outputs reach.
//!
//! The graph under construction is thread-local, so that `Sym` can implement the arithmetic
//! operators and the formalism can be written once over a generic scalar (see
//! `formalism::real`). [`Graph::build`] gives a fresh graph for the duration of a closure.
mod eval;
mod ops;

pub use eval::{Evaluator, InputValues};

use std::cell::RefCell;
use std::collections::HashMap;

/// A node of the current thread's graph.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Sym(pub(crate) u32);

/// The independent variables of the generated functions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Input {
    /// Free coordinate i.
    Q(u16),
    /// Rate of free coordinate i.
    Qd(u16),
    /// Driven coordinate i: value, rate, acceleration.
    Driven(u16),
    DrivenRate(u16),
    DrivenAcc(u16),
    /// Runtime parameter i.
    Param(u16),
    Time,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Fn1 {
    Sin,
    Cos,
    Tan,
    Asin,
    Acos,
    Atan,
    Sqrt,
    Abs,
    Exp,
    Ln,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Fn2 {
    Atan2,
    Pow,
    Min,
    Max,
}

impl Fn1 {
    pub fn apply(self, x: f64) -> f64 {
        match self {
            Fn1::Sin => x.sin(),
            Fn1::Cos => x.cos(),
            Fn1::Tan => x.tan(),
            Fn1::Asin => x.asin(),
            Fn1::Acos => x.acos(),
            Fn1::Atan => x.atan(),
            Fn1::Sqrt => x.sqrt(),
            Fn1::Abs => x.abs(),
            Fn1::Exp => x.exp(),
            Fn1::Ln => x.ln(),
        }
    }
    pub fn method(self) -> &'static str {
        match self {
            Fn1::Sin => "sin",
            Fn1::Cos => "cos",
            Fn1::Tan => "tan",
            Fn1::Asin => "asin",
            Fn1::Acos => "acos",
            Fn1::Atan => "atan",
            Fn1::Sqrt => "sqrt",
            Fn1::Abs => "abs",
            Fn1::Exp => "exp",
            Fn1::Ln => "ln",
        }
    }
}

impl Fn2 {
    pub fn apply(self, a: f64, b: f64) -> f64 {
        match self {
            Fn2::Atan2 => a.atan2(b),
            Fn2::Pow => a.powf(b),
            Fn2::Min => a.min(b),
            Fn2::Max => a.max(b),
        }
    }
    pub fn method(self) -> &'static str {
        match self {
            Fn2::Atan2 => "atan2",
            Fn2::Pow => "powf",
            Fn2::Min => "min",
            Fn2::Max => "max",
        }
    }
}

/// One node. Subtraction is `Add(a, Neg(b))`; commutative operands are ordered by id.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Node {
    /// A constant, by its bits (never NaN, -0.0 normalised to 0.0).
    Const(u64),
    Input(Input),
    Add(Sym, Sym),
    Mul(Sym, Sym),
    Div(Sym, Sym),
    Neg(Sym),
    F1(Fn1, Sym),
    F2(Fn2, Sym, Sym),
}

#[derive(Debug, Default, Clone)]
pub struct Graph {
    nodes: Vec<Node>,
    index: HashMap<Node, Sym>,
}

thread_local! {
    static CURRENT: RefCell<Graph> = RefCell::new(Graph::default());
}

impl Graph {
    /// Runs `f` with a fresh thread-local graph, and returns the graph with `f`'s result.
    pub fn build<T>(f: impl FnOnce() -> T) -> (Graph, T) {
        let previous = CURRENT.with(|g| std::mem::take(&mut *g.borrow_mut()));
        let out = f();
        let graph = CURRENT.with(|g| std::mem::replace(&mut *g.borrow_mut(), previous));
        (graph, out)
    }

    pub fn node(&self, s: Sym) -> Node {
        self.nodes[s.0 as usize]
    }
    pub fn len(&self) -> usize {
        self.nodes.len()
    }
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }
    pub fn nodes(&self) -> &[Node] {
        &self.nodes
    }
    /// The handle of every node, in id order (as [`Graph::nodes`]).
    pub fn handles(&self) -> impl Iterator<Item = Sym> + use<> {
        (0..self.nodes.len() as u32).map(Sym)
    }

    /// The constant value of `s`, if it is a constant.
    pub fn constant(&self, s: Sym) -> Option<f64> {
        match self.node(s) {
            Node::Const(bits) => Some(f64::from_bits(bits)),
            _ => None,
        }
    }

    /// Marks every node reachable from `roots` (dead-code elimination before emission).
    pub fn reachable(&self, roots: &[Sym]) -> Vec<bool> {
        let mut live = vec![false; self.nodes.len()];
        for r in roots {
            live[r.0 as usize] = true;
        }
        for i in (0..self.nodes.len()).rev() {
            if !live[i] {
                continue;
            }
            for op in operands(self.nodes[i]) {
                live[op.0 as usize] = true;
            }
        }
        live
    }

    fn intern(&mut self, node: Node) -> Sym {
        if let Some(&s) = self.index.get(&node) {
            return s;
        }
        let s = Sym(u32::try_from(self.nodes.len()).expect("expression graph exceeds 2^32 nodes"));
        self.nodes.push(node);
        self.index.insert(node, s);
        s
    }
}

/// The operands of a node, in order.
pub fn operands(node: Node) -> impl Iterator<Item = Sym> {
    let (a, b) = match node {
        Node::Const(_) | Node::Input(_) => (None, None),
        Node::Neg(a) | Node::F1(_, a) => (Some(a), None),
        Node::Add(a, b) | Node::Mul(a, b) | Node::Div(a, b) | Node::F2(_, a, b) => {
            (Some(a), Some(b))
        }
    };
    a.into_iter().chain(b)
}

fn with_graph<T>(f: impl FnOnce(&mut Graph) -> T) -> T {
    CURRENT.with(|g| f(&mut g.borrow_mut()))
}

impl Sym {
    pub fn constant(x: f64) -> Sym {
        with_graph(|g| g.constant_node(x))
    }
    pub fn input(i: Input) -> Sym {
        with_graph(|g| g.intern(Node::Input(i)))
    }
    pub fn sin(self) -> Sym {
        with_graph(|g| g.f1(Fn1::Sin, self))
    }
    pub fn cos(self) -> Sym {
        with_graph(|g| g.f1(Fn1::Cos, self))
    }
    pub fn sqrt(self) -> Sym {
        with_graph(|g| g.f1(Fn1::Sqrt, self))
    }
    pub fn func(f: Fn1, a: Sym) -> Sym {
        with_graph(|g| g.f1(f, a))
    }
    pub fn func2(f: Fn2, a: Sym, b: Sym) -> Sym {
        with_graph(|g| g.f2(f, a, b))
    }
    pub fn powf(self, e: Sym) -> Sym {
        with_graph(|g| g.pow(self, e))
    }
    /// The constant value, if this node is a constant of the current graph.
    pub fn as_constant(self) -> Option<f64> {
        with_graph(|g| g.constant(self))
    }
}
