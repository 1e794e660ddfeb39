//! Simplifying constructors: every rule here keeps a term known to be zero out of the graph.
use super::{Fn1, Fn2, Graph, Node, Sym, with_graph};
use std::ops::{Add, Div, Mul, Neg, Sub};

impl Graph {
    pub(crate) fn constant_node(&mut self, x: f64) -> Sym {
        assert!(!x.is_nan(), "NaN constant in the expression graph");
        let x = if x == 0.0 { 0.0 } else { x }; // one zero, not two
        self.intern(Node::Const(x.to_bits()))
    }

    fn is(&self, s: Sym, x: f64) -> bool {
        self.constant(s) == Some(x)
    }

    /// `a` as (coefficient, rest): `c * x` -> (c, x), `-x` -> (-1, x), otherwise (1, a).
    fn split_coefficient(&self, a: Sym) -> (f64, Option<Sym>) {
        match self.node(a) {
            Node::Const(b) => (f64::from_bits(b), None),
            Node::Neg(x) => {
                let (c, r) = self.split_coefficient(x);
                (-c, r)
            }
            Node::Mul(x, y) => match self.constant(x) {
                Some(c) => (c, Some(y)),
                None => (1.0, Some(a)),
            },
            _ => (1.0, Some(a)),
        }
    }

    /// `a` as (constant term, rest): `c` -> (c, None), `x + c` -> (c, x), `-(x + c)` ->
    /// (-c, -x), otherwise (0, a).
    fn split_constant_term(&mut self, a: Sym) -> (f64, Option<Sym>) {
        match self.node(a) {
            Node::Const(b) => (f64::from_bits(b), None),
            Node::Add(x, y) => match (self.constant(x), self.constant(y)) {
                (Some(c), _) => (c, Some(y)),
                (_, Some(c)) => (c, Some(x)),
                _ => (0.0, Some(a)),
            },
            Node::Neg(n) => match self.node(n) {
                Node::Add(x, y) => match (self.constant(x), self.constant(y)) {
                    (Some(c), _) => (-c, Some(self.neg(y))),
                    (_, Some(c)) => (-c, Some(self.neg(x))),
                    _ => (0.0, Some(a)),
                },
                _ => (0.0, Some(a)),
            },
            _ => (0.0, Some(a)),
        }
    }

    pub(crate) fn add(&mut self, a: Sym, b: Sym) -> Sym {
        if self.is(a, 0.0) {
            return b;
        }
        if self.is(b, 0.0) {
            return a;
        }
        if let (Some(x), Some(y)) = (self.constant(a), self.constant(b)) {
            return self.constant_node(x + y);
        }
        // (x + c1) + (y + c2) = (x + y) + (c1 + c2), and (x + c1) + c2 = x + (c1 + c2): the
        // constants of an associative chain end up in one term (rounding as f64 addition in
        // another order, which is within the rounding of the outputs)
        let (ca, ra) = self.split_constant_term(a);
        let (cb, rb) = self.split_constant_term(b);
        if ca != 0.0 && cb != 0.0 {
            let rest = match (ra, rb) {
                (Some(x), Some(y)) => self.add(x, y),
                (Some(x), None) | (None, Some(x)) => x,
                (None, None) => unreachable!("two constants are folded above"),
            };
            let c = self.constant_node(ca + cb);
            return self.add(rest, c);
        }
        // c1 x + c2 x = (c1 + c2) x, which also gives x - x = 0
        let (ca, ra) = self.split_coefficient(a);
        let (cb, rb) = self.split_coefficient(b);
        if let Some(x) = ra
            && ra == rb
        {
            let c = self.constant_node(ca + cb);
            return self.mul(c, x);
        }
        if let Some(one) = self.pythagoras(a, b) {
            return one;
        }
        // -x + -y = -(x + y): keeps signs outside so that sums share
        if let (Node::Neg(x), Node::Neg(y)) = (self.node(a), self.node(b)) {
            let s = self.add(x, y);
            return self.neg(s);
        }
        let (a, b) = if a <= b { (a, b) } else { (b, a) };
        self.intern(Node::Add(a, b))
    }

    /// c sin(x)^2 + c cos(x)^2 = c, as rotation products produce it.
    fn pythagoras(&mut self, a: Sym, b: Sym) -> Option<Sym> {
        let (ca, ra) = self.split_coefficient(a);
        let (cb, rb) = self.split_coefficient(b);
        if ca != cb {
            return None;
        }
        let square_of = |g: &Graph, s: Option<Sym>| match s.map(|s| g.node(s)) {
            Some(Node::Mul(x, y)) if x == y => match g.node(x) {
                Node::F1(f @ (Fn1::Sin | Fn1::Cos), arg) => Some((f, arg)),
                _ => None,
            },
            _ => None,
        };
        match (square_of(self, ra), square_of(self, rb)) {
            (Some((fa, xa)), Some((fb, xb))) if xa == xb && fa != fb => {
                Some(self.constant_node(ca))
            }
            _ => None,
        }
    }

    pub(crate) fn neg(&mut self, a: Sym) -> Sym {
        match self.node(a) {
            Node::Const(b) => self.constant_node(-f64::from_bits(b)),
            Node::Neg(x) => x,
            Node::Mul(x, y) if self.constant(x).is_some() => {
                let c = self.constant_node(-self.constant(x).unwrap());
                self.mul(c, y)
            }
            _ => self.intern(Node::Neg(a)),
        }
    }

    pub(crate) fn mul(&mut self, a: Sym, b: Sym) -> Sym {
        let (ca, ra) = self.split_coefficient(a);
        let (cb, rb) = self.split_coefficient(b);
        let c = ca * cb;
        if c == 0.0 {
            return self.constant_node(0.0);
        }
        let rest = match (ra, rb) {
            (None, None) => return self.constant_node(c),
            (Some(x), None) | (None, Some(x)) => x,
            (Some(x), Some(y)) => {
                let (x, y) = if x <= y { (x, y) } else { (y, x) };
                self.intern(Node::Mul(x, y))
            }
        };
        self.scaled(c, rest)
    }

    /// c * x, with c = 1 and c = -1 written without a multiplication.
    fn scaled(&mut self, c: f64, x: Sym) -> Sym {
        if c == 1.0 {
            x
        } else if c == -1.0 {
            self.intern(Node::Neg(x))
        } else {
            let k = self.constant_node(c);
            self.intern(Node::Mul(k, x))
        }
    }

    pub(crate) fn div(&mut self, a: Sym, b: Sym) -> Sym {
        if self.is(b, 1.0) {
            return a;
        }
        if self.is(a, 0.0) {
            return a;
        }
        if let Some(y) = self.constant(b)
            && y != 0.0
        {
            let inv = self.constant_node(1.0 / y);
            return self.mul(inv, a);
        }
        if a == b {
            return self.constant_node(1.0);
        }
        self.intern(Node::Div(a, b))
    }

    pub(crate) fn f1(&mut self, f: Fn1, a: Sym) -> Sym {
        if let Some(x) = self.constant(a) {
            let y = f.apply(x);
            if !y.is_nan() {
                return self.constant_node(y);
            }
        }
        self.intern(Node::F1(f, a))
    }

    pub(crate) fn f2(&mut self, f: Fn2, a: Sym, b: Sym) -> Sym {
        if let (Some(x), Some(y)) = (self.constant(a), self.constant(b)) {
            let z = f.apply(x, y);
            if !z.is_nan() {
                return self.constant_node(z);
            }
        }
        self.intern(Node::F2(f, a, b))
    }

    /// Small integer powers become products (cheaper, and they share with x * x elsewhere).
    pub(crate) fn pow(&mut self, a: Sym, e: Sym) -> Sym {
        match self.constant(e) {
            Some(0.0) => self.constant_node(1.0),
            Some(1.0) => a,
            Some(2.0) => self.mul(a, a),
            Some(3.0) => {
                let sq = self.mul(a, a);
                self.mul(sq, a)
            }
            Some(0.5) => self.f1(Fn1::Sqrt, a),
            _ => self.f2(Fn2::Pow, a, e),
        }
    }
}

impl Add for Sym {
    type Output = Sym;
    fn add(self, o: Sym) -> Sym {
        with_graph(|g| g.add(self, o))
    }
}
impl Sub for Sym {
    type Output = Sym;
    fn sub(self, o: Sym) -> Sym {
        with_graph(|g| {
            let n = g.neg(o);
            g.add(self, n)
        })
    }
}
impl Mul for Sym {
    type Output = Sym;
    fn mul(self, o: Sym) -> Sym {
        with_graph(|g| g.mul(self, o))
    }
}
impl Div for Sym {
    type Output = Sym;
    fn div(self, o: Sym) -> Sym {
        with_graph(|g| g.div(self, o))
    }
}
impl Neg for Sym {
    type Output = Sym;
    fn neg(self) -> Sym {
        with_graph(|g| g.neg(self))
    }
}

#[cfg(test)]
mod tests {
    use super::super::{Graph, Input, Node, Sym};

    #[test]
    fn zero_one_and_folding_rules() {
        let (g, (a, b, c, d, e)) = Graph::build(|| {
            let x = Sym::input(Input::Q(0));
            let zero = Sym::constant(0.0);
            let one = Sym::constant(1.0);
            (
                x * zero + x * one,
                x - x,
                Sym::constant(2.0) * Sym::constant(3.0),
                x + x,
                -(-x),
            )
        });
        let x = Sym(g
            .nodes()
            .iter()
            .position(|n| *n == Node::Input(Input::Q(0)))
            .unwrap() as u32);
        assert_eq!(a, x);
        assert_eq!(g.constant(b), Some(0.0));
        assert_eq!(g.constant(c), Some(6.0));
        assert_eq!(
            g.node(d),
            Node::Mul(
                Sym(g
                    .nodes()
                    .iter()
                    .position(|n| *n == Node::Const(2f64.to_bits()))
                    .unwrap() as u32),
                x
            )
        );
        assert_eq!(e, x);
    }

    #[test]
    fn sharing_and_commutativity() {
        let (g, (a, b)) = Graph::build(|| {
            let x = Sym::input(Input::Q(0));
            let y = Sym::input(Input::Q(1));
            (x * y + y, y + y * x)
        });
        assert_eq!(a, b);
        assert_eq!(g.len(), 4); // x, y, x*y, x*y + y
    }

    #[test]
    fn constants_fold_through_chains_of_sums_and_products() {
        let (g, (sum, reversed, two_chains, cancel, negated, product, products)) =
            Graph::build(|| {
                let p = Sym::input(Input::Param(0));
                let x = Sym::input(Input::Q(0));
                let y = Sym::input(Input::Q(1));
                let k = Sym::constant;
                (
                    ((p + k(20.0)) + k(20.0)) + k(20.0),
                    k(20.0) + (k(20.0) + (k(20.0) + p)),
                    (x + k(1.0)) + (y + k(2.5)),
                    (x - k(3.0)) + k(3.0),
                    -(x + k(2.0)) + k(5.0),
                    (k(2.0) * x) * k(3.0),
                    (x * k(2.0)) * (y * k(3.0)),
                )
            });
        let find = |n: Node| Sym(g.nodes().iter().position(|m| *m == n).unwrap() as u32);
        let id = |i: Input| find(Node::Input(i));
        let c = |v: f64| find(Node::Const(v.to_bits()));
        let (p, x, y) = (id(Input::Param(0)), id(Input::Q(0)), id(Input::Q(1)));
        // sums keep their operands in id order
        let sum_of = |a: Sym, b: Sym| Node::Add(a.min(b), a.max(b));
        assert_eq!(g.node(sum), sum_of(p, c(60.0)));
        assert_eq!(reversed, sum);
        assert_eq!(g.node(two_chains), sum_of(find(Node::Add(x, y)), c(3.5)));
        assert_eq!(cancel, x);
        // -(x + 2) + 5 = -x + 3
        assert_eq!(g.node(negated), sum_of(find(Node::Neg(x)), c(3.0)));
        assert_eq!(g.node(product), Node::Mul(c(6.0), x));
        assert_eq!(g.node(products), Node::Mul(c(6.0), find(Node::Mul(x, y))));
    }

    #[test]
    fn sin_squared_plus_cos_squared_is_one() {
        let (g, (one, k)) = Graph::build(|| {
            let x = Sym::input(Input::Q(0));
            let (s, c) = (x.sin(), x.cos());
            let k = Sym::constant(2.5);
            (s * s + c * c, k * (s * s) + k * (c * c))
        });
        assert_eq!(g.constant(one), Some(1.0));
        assert_eq!(g.constant(k), Some(2.5));
    }
}
